// SPDX-License-Identifier: MIT OR Apache-2.0
//! Runs the beds of a study that are not in the output folder yet, on every core, writing each
//! row as soon as it is done.
//!
//! The runs of every experiment go into one rayon pool, the most expensive first (estimated by
//! [`bed_cost`]), each its own task, so the two cores stay busy to the end. Each
//! finished row is appended to its model's file under a lock (one `write_all`, then flush):
//! killing the process at any moment leaves complete rows plus at most one cut line, which the
//! next `--resume` drops ([`super::store`]).

use super::config::StudyConfig;
use super::store::{RunStore, key};
use crate::error::CliError;
use crate::model::{Model, RunSpec};
use indicatif::ProgressBar;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Measured CPU seconds of one 150-disk CD deposition (width 32, seed 1, default `CdDef`) at
/// theta_c = 0, 10, ..., 90 (docs/paper.md, "Wall time").
pub const CD_COST_150: [f64; 10] = [25.0, 30.3, 26.7, 16.4, 5.8, 8.2, 4.0, 5.4, 5.1, 1.6];

/// Measured CPU seconds of one CD relaxation of the 150-disk CA bed (the same conditions) at
/// theta_c = 0, 10, ..., 90: 0 at both ends (the CA bed is already stable), up to 28 s.
pub const RELAX_COST_150: [f64; 10] = [0.0, 4.5, 14.0, 4.4, 12.0, 28.2, 24.7, 14.4, 8.3, 0.0];

/// Estimated seconds of one bed (for the progress bar's ETA and the order of the runs, never
/// for a result): CA 5 us per disk; CD and CA relaxed by CD the measured [`CD_COST_150`],
/// [`RELAX_COST_150`] interpolated in theta_c and scaled as N^3 (the growth of a CD deposition
/// measured from 125 to 500 disks), at least 1 ms.
pub fn bed_cost(spec: &RunSpec) -> f64 {
    let n = spec.particles as f64;
    let ca = 5e-6 * n;
    let table = match spec.model {
        Model::Ca => return ca,
        Model::Cd => &CD_COST_150,
        Model::CaRelax => &RELAX_COST_150,
    };
    let x = (spec.theta_c / 10.0).clamp(0.0, 9.0);
    let i = (x.floor() as usize).min(8);
    let t = x - i as f64;
    let at150 = table[i] + t * (table[i + 1] - table[i]);
    ca + (at150 * (n / 150.0).powi(3)).max(1e-3)
}

/// The per-run CSV of the experiment tagged `tag` in `out`.
pub fn runs_path(out: &Path, tag: &str) -> PathBuf {
    out.join(format!("runs_{tag}.csv"))
}

/// What [`run_study`] did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunReport {
    /// Runs planned in all.
    pub planned: usize,
    /// Runs found done in the folder (skipped).
    pub skipped: usize,
    /// Runs done now.
    pub ran: usize,
    /// Bytes of cut last lines dropped on resume, per file.
    pub dropped: Vec<(PathBuf, usize)>,
    /// Wall seconds of the runs done now.
    pub wall_s: f64,
}

/// Runs every bed of `cfg` missing from `out` (creating it), `threads` workers (None: every
/// core); `pb` shows progress (its length is set here).
pub fn run_study(
    cfg: &StudyConfig,
    out: &Path,
    resume: bool,
    threads: Option<usize>,
    pb: &ProgressBar,
) -> Result<RunReport, CliError> {
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::runtime(format!("cannot create {}: {e}", out.display())))?;
    let mut report = RunReport::default();
    let mut stores = Vec::new();
    let mut todo: Vec<(usize, RunSpec)> = Vec::new();
    for (si, e) in cfg.experiments.iter().enumerate() {
        let planned = e.jobs();
        let path = runs_path(out, &e.tag);
        let (store, opened) = RunStore::open(&path, e.model, &planned, resume)?;
        if opened.dropped_bytes > 0 {
            report.dropped.push((path.clone(), opened.dropped_bytes));
        }
        report.planned += planned.len();
        report.skipped += opened.done.len();
        todo.extend(
            planned
                .into_iter()
                .filter(|s| !opened.done.contains_key(&key(s)))
                .map(|s| (si, s)),
        );
        stores.push(Mutex::new(store));
    }
    let cost = bed_cost;
    // Most expensive first; ties in study order (stable sort).
    todo.sort_by(|a, b| cost(&b.1).total_cmp(&cost(&a.1)));
    let total_cost: f64 = todo.iter().map(|(_, s)| cost(s)).sum();
    let scale = 1000.0 / total_cost.max(1e-300);
    pb.set_length(1000);
    pb.set_position(0);
    let n = todo.len();
    let finished = AtomicUsize::new(0);
    pb.set_message(format!("paper: 0/{n} runs"));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::runtime(format!("thread pool: {e}")))?;
    let t0 = std::time::Instant::now();
    let done_cost = Mutex::new(0.0f64);
    pool.install(|| {
        todo.par_iter()
            .with_max_len(1)
            .try_for_each(|(si, spec)| -> Result<(), CliError> {
                let row = spec.model.run(spec)?;
                stores[*si]
                    .lock()
                    .map_err(|_| CliError::runtime("a worker failed while writing"))?
                    .append(&row)?;
                let k = finished.fetch_add(1, Ordering::Relaxed) + 1;
                if let Ok(mut c) = done_cost.lock() {
                    *c += cost(spec);
                    pb.set_position((*c * scale).round() as u64);
                }
                pb.set_message(format!("paper: {k}/{n} runs"));
                Ok(())
            })
    })?;
    report.ran = n;
    report.wall_s = t0.elapsed().as_secs_f64();
    for s in &stores {
        s.lock()
            .map_err(|_| CliError::runtime("a worker failed while writing"))?
            .normalize()?;
    }
    Ok(report)
}
