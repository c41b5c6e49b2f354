// SPDX-License-Identifier: MIT OR Apache-2.0
//! `granbed accuracy`: the work-precision study of issue 6 (error against run time), written as
//! CSV and log–log plots (SVG and PNG) into `results/accuracy/`:
//!
//! - [`step`]: one CD step of a settled bed and of a bed with a freshly released disk, from a
//!   cold and a warm start, at tolerances and sweep caps (`step.csv`, `step_*.svg/png`); the
//!   solver variants (sweep order, relaxation, warm start, Krylov) on the same axes
//!   (`variants.csv`, `variants_*.svg/png`);
//! - [`deposition`]: CD depositions over seeds at several tolerances and time steps (fixed α),
//!   ensemble means against the tightest setting (`deposition_runs.csv`,
//!   `deposition.csv`, `deposition_*.svg/png`), and the variants' depositions;
//! - [`ca`]: the critical-angle model's standard errors of ρ, z, a against run time as disks and
//!   runs grow (`ca.csv`, `ca_error_time.svg/png`).
//!
//! Every size is a flag, so a tiny configuration runs in seconds (the tests do that).

pub mod ca;
pub mod deposition;
pub mod heapcd;
pub mod plot;
pub mod step;

use crate::error::CliError;
use clap::Parser;
use std::path::{Path, PathBuf};

/// Flags of `granbed accuracy`.
#[derive(Parser, Debug, Clone)]
pub struct AccuracyArgs {
    /// Output folder.
    #[arg(long, default_value = "results/accuracy")]
    pub out: PathBuf,
    /// Parts to run (comma list of step, variants, deposition, ca).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "step,variants,deposition,ca"
    )]
    pub parts: Vec<String>,
    /// One-step study: disks of the settled bed (CA deposition relaxed by CD).
    #[arg(long, default_value_t = 200)]
    pub step_disks: usize,
    /// One-step study: bed width (d).
    #[arg(long, default_value_t = 16.0)]
    pub step_width: f64,
    /// One-step study: critical angle (degrees).
    #[arg(long, default_value_t = 30.0)]
    pub step_theta: f64,
    /// One-step study: how the settled bed is made: `relax` (a CA deposition relaxed by CD)
    /// or `deposit` (a CD deposition with sleeping, wake 1e-1, then stepped awake until
    /// settled: affordable at 1000 disks and more, where the relaxation costs about N^2.7).
    #[arg(long, default_value = "relax", value_parser = ["relax", "deposit"])]
    pub step_bed: String,
    /// One-step study: tolerances.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1e-1,1e-2,1e-3,1e-4,1e-5,1e-6,1e-7,1e-8,1e-9,1e-10"
    )]
    pub tols: Vec<f64>,
    /// One-step study: sweep caps (at a tolerance the solver cannot reach).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1,3,10,30,100,300,1000,3000"
    )]
    pub caps: Vec<u32>,
    /// Deposition study: disks per bed.
    #[arg(long, default_value_t = 40)]
    pub dep_disks: usize,
    /// Deposition study: bed width (d).
    #[arg(long, default_value_t = 8.0)]
    pub dep_width: f64,
    /// Deposition study: critical angles (degrees).
    #[arg(long, value_delimiter = ',', default_value = "30,60")]
    pub angles: Vec<f64>,
    /// Deposition study: seeds 1..=N.
    #[arg(long, default_value_t = 6)]
    pub seeds: u64,
    /// Deposition study: tolerances (at the default dt).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1e-2,1e-3,1e-4,1e-6,1e-8"
    )]
    pub dep_tols: Vec<f64>,
    /// Deposition study: time steps as multiples of the default 0.003 s (at tolerance 1e-6,
    /// α = v_max / (g dt) fixed, settle thresholds kept in physical time and speed).
    #[arg(long, value_delimiter = ',', default_value = "0.25,0.5,1,2")]
    pub dep_dts: Vec<f64>,
    /// CA study: disks per bed.
    #[arg(long, value_delimiter = ',', default_value = "100,300,1000,3000")]
    pub ca_sizes: Vec<usize>,
    /// CA study: runs per size.
    #[arg(long, value_delimiter = ',', default_value = "4,16,64")]
    pub ca_runs: Vec<usize>,
    /// CA study: critical angle (degrees).
    #[arg(long, default_value_t = 30.0)]
    pub ca_theta: f64,
    /// Worker threads of the deposition and CA parts (default: every core).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Runs `granbed accuracy`.
pub fn accuracy(a: &AccuracyArgs) -> Result<(), CliError> {
    for p in &a.parts {
        if !["step", "variants", "deposition", "ca"].contains(&p.as_str()) {
            return Err(CliError::usage(format!("unknown part {p:?}")));
        }
    }
    if a.tols
        .iter()
        .chain(&a.dep_tols)
        .any(|t| !(*t > 0.0 && *t < 1.0))
    {
        return Err(CliError::usage("tolerances must be in (0, 1)"));
    }
    if a.dep_dts.iter().any(|t| !(*t > 0.0 && t.is_finite())) || a.dep_dts.is_empty() {
        return Err(CliError::usage("time-step factors must be positive"));
    }
    if a.seeds == 0 || a.angles.is_empty() || a.dep_tols.is_empty() || a.tols.is_empty() {
        return Err(CliError::usage("empty study"));
    }
    std::fs::create_dir_all(&a.out)
        .map_err(|e| CliError::runtime(format!("cannot create {}: {e}", a.out.display())))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::runtime(format!("thread pool: {e}")))?;
    let has = |p: &str| a.parts.iter().any(|q| q == p);
    if has("step") || has("variants") {
        step::run(a, has("step"), has("variants"))?;
    }
    if has("deposition") || has("variants") {
        pool.install(|| deposition::run(a, has("deposition"), has("variants")))?;
    }
    if has("ca") {
        pool.install(|| ca::run(a))?;
    }
    eprintln!("accuracy: results in {}", a.out.display());
    Ok(())
}

/// A CSV table: header and rows of already formatted cells.
#[derive(Clone, Debug, Default)]
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these columns.
    pub fn new(cols: &[&str]) -> Table {
        Table {
            header: cols.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }
    /// Writes it to `path`.
    pub fn write(&self, path: &Path) -> Result<(), CliError> {
        let mut w = csv::Writer::from_path(path)
            .map_err(|e| CliError::runtime(format!("cannot write {}: {e}", path.display())))?;
        let err = |e: csv::Error| CliError::runtime(format!("{}: {e}", path.display()));
        w.write_record(&self.header).map_err(err)?;
        for r in &self.rows {
            w.write_record(r).map_err(err)?;
        }
        w.flush()
            .map_err(|e| CliError::runtime(format!("{}: {e}", path.display())))
    }
}

/// A number as a CSV cell (shortest round-trip form).
pub fn f(v: f64) -> String {
    format!("{v:e}")
}

/// Mean, sample standard deviation and standard error of the finite values of `v`
/// (NaN when fewer than one / two values).
pub fn mean_sd_se(v: &[f64]) -> (f64, f64, f64) {
    let x: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    let n = x.len() as f64;
    if x.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let m = x.iter().sum::<f64>() / n;
    if x.len() < 2 {
        return (m, f64::NAN, f64::NAN);
    }
    let var = x.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / (n - 1.0);
    (m, var.sqrt(), (var / n).sqrt())
}
