// SPDX-License-Identifier: MIT OR Apache-2.0
//! `granbed bed`: one bed written out for pictures.
//!
//! Two CSV files: the disks (`i,x,y,r,base`: index in deposition order, centre, radius, 1 for a
//! fixed base disk) and the contacts (`i,j,nx,ny,theta_deg`: upper disk i resting on lower disk
//! j, unit normal j -> i, its angle from the vertical; every contact with a deposited disk at
//! the default tolerance 1e-6 of conventions.md). Periodic beds: x is in [0, width) and a
//! contact across the seam joins disks near x = 0 and x = width.

use crate::error::CliError;
use crate::heap::kernel_err;
use crate::model::{Model, RunSpec};
use crate::theta::parse_theta;
use clap::Parser;
use granbed::metrics::{self, MetricsDef};
use std::path::{Path, PathBuf};

/// Flags of `granbed bed`.
#[derive(Parser, Clone, Debug, PartialEq)]
#[command(about = "Build one bed and write its disks and contacts as CSV")]
pub struct BedArgs {
    /// Deposition model.
    #[arg(long, value_enum, default_value_t = Model::Ca)]
    pub model: Model,
    /// Critical angle in degrees, in [0, 90].
    #[arg(long, default_value = "30", value_parser = parse_theta)]
    pub theta: f64,
    /// Disks deposited (at least 1).
    #[arg(long, default_value_t = 500, value_parser = clap::value_parser!(u64).range(1..))]
    pub particles: u64,
    /// Bed width in diameters.
    #[arg(long, default_value_t = 32.0)]
    pub width: f64,
    /// Seed of the bed (a sweep's `seed` column rebuilds that run).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Disk file.
    #[arg(long, value_name = "PATH", default_value = "bed.csv")]
    pub out: PathBuf,
    /// Contact file (default: the disk file's name with `_contacts` before the extension).
    #[arg(long, value_name = "PATH")]
    pub contacts: Option<PathBuf>,
}

/// The default contact file next to `out`: `bed.csv` -> `bed_contacts.csv`.
pub fn contacts_path(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match out.extension() {
        Some(e) => format!("{stem}_contacts.{}", e.to_string_lossy()),
        None => format!("{stem}_contacts"),
    };
    out.with_file_name(name)
}

fn create(p: &Path) -> Result<csv::Writer<std::fs::File>, CliError> {
    csv::Writer::from_path(p)
        .map_err(|e| CliError::runtime(format!("cannot create {}: {e}", p.display())))
}

/// The whole `bed` command.
pub fn bed(a: &BedArgs) -> Result<(), CliError> {
    let particles =
        usize::try_from(a.particles).map_err(|_| CliError::usage("--particles too large"))?;
    let spec = RunSpec {
        model: a.model,
        theta_c: a.theta,
        run: 0,
        seed: a.seed,
        width: a.width,
        particles,
    };
    spec.def()
        .validate()
        .map_err(|e| kernel_err(&format!("--width {}", a.width), e))?;
    let mut hb = crate::heap::HeapBed::new(&spec.def(), particles)?;
    match a.model {
        Model::Ca => hb.deposit(particles)?,
    }
    let b = hb.bed();
    let cpath = a.contacts.clone().unwrap_or_else(|| contacts_path(&a.out));
    let werr = |e: csv::Error| CliError::runtime(format!("writing CSV: {e}"));

    let mut w = create(&a.out)?;
    w.write_record(["i", "x", "y", "r", "base"]).map_err(werr)?;
    let nb = b.state().base_count();
    for (i, d) in b.disks().iter().enumerate() {
        w.write_record([
            i.to_string(),
            format!("{}", d.x),
            format!("{}", d.y),
            format!("{}", d.r),
            ((i < nb) as u8).to_string(),
        ])
        .map_err(werr)?;
    }
    w.flush()
        .map_err(|e| CliError::runtime(format!("writing CSV: {e}")))?;

    let tol = MetricsDef::default().contact_tol;
    let mut rows = Vec::new();
    metrics::for_each_contact(&b, tol, |c| rows.push(c));
    let mut w = create(&cpath)?;
    w.write_record(["i", "j", "nx", "ny", "theta_deg"])
        .map_err(werr)?;
    for c in &rows {
        w.write_record([
            c.i.to_string(),
            c.j.to_string(),
            format!("{}", c.nx),
            format!("{}", c.ny),
            format!("{}", c.nx.atan2(c.ny).to_degrees()),
        ])
        .map_err(werr)?;
    }
    w.flush()
        .map_err(|e| CliError::runtime(format!("writing CSV: {e}")))?;

    let m = metrics::measure(&b, &MetricsDef::default()).map_err(|e| kernel_err("metrics", e))?;
    println!(
        "{} disks ({} base) -> {}; {} contacts -> {}",
        b.disks().len(),
        nb,
        a.out.display(),
        rows.len(),
        cpath.display()
    );
    println!(
        "theta_c {} seed {}: rho {:.4} z {:.3} a {:.3} theta_f {:.2} h_mean {:.2} state_hash {:016x}",
        a.theta,
        a.seed,
        m.rho,
        m.z,
        m.anisotropy,
        m.theta_f_deg,
        m.h_mean,
        b.state_hash()
    );
    Ok(())
}
