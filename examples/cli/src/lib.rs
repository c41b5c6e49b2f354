// SPDX-License-Identifier: MIT OR Apache-2.0
//! The `granbed` command-line driver (std; the kernel it drives stays `no_std`).
//!
//! - `granbed sweep` ([`sweep`]): a model ([`model`]: critical angle `ca`, contact-dynamics
//!   deposition `cd`, CA relaxed by CD `ca-relax`) over a list of theta_c, many runs
//!   each, spread over the cores; one CSV row per run and a table of means. Bare `granbed` or
//!   `granbed sweep` runs the paper's Fig. 2 sweep (0..90 degrees in 5 degree steps, 30 runs of
//!   1000 disks on a 32 d wide periodic bed).
//! - `granbed bed` ([`bed`]): one bed's disks and contacts (with normal forces for the CD
//!   models) as CSV and VTK, for pictures.
//! - `granbed paper` ([`paper`]): the paper's whole study: sweeps of every model, figures
//!   (SVG, PNG), the Fig. 5 beds as VTK ([`vtk`]) and `REPORT.md`; `--full`, `--resume`.
//!
//! Bed storage is on the heap ([`heap::HeapBed`]) and lent to the kernel as slices.
#![forbid(unsafe_code)]

pub mod accuracy;
pub mod bed;
pub mod cd;
pub mod error;
pub mod heap;
pub mod model;
pub mod paper;
pub mod stress;
pub mod sweep;
pub mod theta;
pub mod vtk;

use clap::{Parser, Subcommand};
pub use error::CliError;

/// Command line of `granbed`.
#[derive(Parser, Debug)]
#[command(
    name = "granbed",
    version,
    about = "Random deposition of 2D granular beds (granbed kernel)"
)]
pub struct Cli {
    /// What to do (default: `sweep` with its defaults).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Sweep theta_c: one bed per (angle, run), CSV rows and a table of means.
    Sweep(sweep::SweepArgs),
    /// Build one bed and write its disks and contacts as CSV.
    Bed(bed::BedArgs),
    /// Reproduce the paper's study: sweeps, figures, VTK beds, REPORT.md.
    Paper(paper::PaperArgs),
    /// Work-precision study: error against run time (CSV and plots in results/accuracy/).
    Accuracy(accuracy::AccuracyArgs),
    /// Stiff and extreme cases of CD (outcome table in results/stress/).
    Stress(stress::StressArgs),
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        None => sweep::sweep(&sweep::SweepArgs::default()),
        Some(Command::Sweep(a)) => sweep::sweep(&a),
        Some(Command::Bed(a)) => bed::bed(&a),
        Some(Command::Paper(a)) => paper::paper(&a),
        Some(Command::Accuracy(a)) => accuracy::accuracy(&a),
        Some(Command::Stress(a)) => stress::stress(&a),
    }
}
