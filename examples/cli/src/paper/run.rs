// SPDX-License-Identifier: MIT OR Apache-2.0
//! Runs the beds of a study that are not in the output folder yet, on every core, writing each
//! row as soon as it is done.
//!
//! The runs of every experiment and the CD picture beds ([`super::pictures`]) are one list of
//! jobs, the picture beds first, then the most expensive runs first (estimated by
//! [`bed_cost`]); a fixed set of worker threads (one per core) each take the next job of the
//! list when free, so the long beds start at once and the cores stay busy to the end. Each
//! finished row is appended to its model's file under a lock (one `write_all`, then flush):
//! killing the process at any moment leaves complete rows plus at most one cut line, which the
//! next `--resume` drops ([`super::store`]).

use super::config::StudyConfig;
use super::pictures::{self, PictureJob};
use super::store::{RunStore, key};
use crate::error::CliError;
use crate::model::{Model, RunSpec};
use indicatif::ProgressBar;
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

/// One job of the study's worker pool: a sweep run, or a CD picture bed.
#[derive(Clone, Debug, PartialEq)]
pub enum Job {
    /// Run `spec` of the experiment with index `experiment` in the study.
    Run {
        /// Index of the experiment in `StudyConfig::experiments`.
        experiment: usize,
        /// The run.
        spec: RunSpec,
    },
    /// Build a picture bed and store it in the output folder.
    Picture(PictureJob),
}

impl Job {
    /// Estimated seconds ([`bed_cost`]).
    pub fn cost(&self) -> f64 {
        match self {
            Job::Run { spec, .. } => bed_cost(spec),
            Job::Picture(p) => bed_cost(&p.run_spec()),
        }
    }

    /// Whether this is a picture bed.
    pub fn is_picture(&self) -> bool {
        matches!(self, Job::Picture(_))
    }
}

/// Sorts jobs into the order the workers take them: the picture beds first (each is larger
/// than any sweep bed of its model: Fig. 5 and Fig. 9 are the longest CD builds of the study),
/// then the sweep runs; within each, the most expensive first by [`Job::cost`] (ties in the
/// given order: the sort is stable). With the workers taking the next job of this list as they
/// become free, the long beds start at once and the cheap CA runs fill the end.
pub fn order(jobs: &mut [Job]) {
    jobs.sort_by(|a, b| {
        b.is_picture()
            .cmp(&a.is_picture())
            .then(b.cost().total_cmp(&a.cost()))
    });
}

/// Every job of `cfg` (none skipped), in the order the workers take them.
pub fn plan(cfg: &StudyConfig) -> Vec<Job> {
    let mut jobs: Vec<Job> = pictures::jobs(cfg).into_iter().map(Job::Picture).collect();
    for (i, e) in cfg.experiments.iter().enumerate() {
        jobs.extend(e.jobs().into_iter().map(|spec| Job::Run {
            experiment: i,
            spec,
        }));
    }
    order(&mut jobs);
    jobs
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
    /// Picture beds built now (their names).
    pub pictures_built: Vec<String>,
    /// Picture beds found complete in the folder and reused (their names).
    pub pictures_reused: Vec<String>,
    /// Bytes of cut last lines dropped on resume, per file.
    pub dropped: Vec<(PathBuf, usize)>,
    /// Wall seconds of the jobs done now.
    pub wall_s: f64,
    /// Worker threads used.
    pub threads: usize,
}

/// Runs every bed of `cfg` missing from `out` (creating it): the sweep runs and the CD picture
/// beds, in the order of [`order`], on `threads` workers (None: every core) that each take the
/// next job of the list when free; `pb` shows progress (its length is set here).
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
    // The picture beds first: a folder of another study is refused before any file is opened.
    let mut todo: Vec<Job> = Vec::new();
    for p in pictures::jobs(cfg) {
        if !resume && p.meta_path(out).exists() {
            return Err(CliError::usage(format!(
                "{} already holds a picture bed; pass --resume to continue that study (or to \
                 redraw its figures), or choose another --out",
                p.meta_path(out).display()
            )));
        }
        if resume && pictures::load_store(&p, out)?.is_some() {
            report.pictures_reused.push(p.name.to_string());
        } else {
            todo.push(Job::Picture(p));
        }
    }
    let mut stores = Vec::new();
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
                .map(|spec| Job::Run {
                    experiment: si,
                    spec,
                }),
        );
        stores.push(Mutex::new(store));
    }
    order(&mut todo);
    let total_cost: f64 = todo.iter().map(Job::cost).sum();
    let scale = 1000.0 / total_cost.max(1e-300);
    pb.set_length(1000);
    pb.set_position(0);
    let n = todo.len();
    let n_pic = todo.iter().filter(|j| j.is_picture()).count();
    let finished = AtomicUsize::new(0);
    let finished_pic = AtomicUsize::new(0);
    let message = |k: usize, kp: usize| {
        if n_pic > 0 {
            format!("paper: {k}/{n} beds (picture beds {kp}/{n_pic})")
        } else {
            format!("paper: {k}/{n} beds")
        }
    };
    pb.set_message(message(0, 0));
    let workers = threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |t| t.get()))
        .max(1);
    report.threads = workers;
    let t0 = std::time::Instant::now();
    let done_cost = Mutex::new(0.0f64);
    let next = AtomicUsize::new(0);
    let failed: Mutex<Option<CliError>> = Mutex::new(None);
    let built: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let exec = |job: &Job| -> Result<(), CliError> {
        match job {
            Job::Run { experiment, spec } => {
                let row = spec.model.run(spec)?;
                stores[*experiment]
                    .lock()
                    .map_err(|_| CliError::runtime("a worker failed while writing"))?
                    .append(&row)?;
            }
            Job::Picture(p) => {
                pictures::build_and_store(p, out)?;
                if let Ok(mut b) = built.lock() {
                    b.push(p.name.to_string());
                }
                finished_pic.fetch_add(1, Ordering::Relaxed);
            }
        }
        Ok(())
    };
    std::thread::scope(|s| {
        for _ in 0..workers.min(n.max(1)) {
            s.spawn(|| {
                loop {
                    if failed.lock().map_or(true, |f| f.is_some()) {
                        return;
                    }
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(job) = todo.get(i) else {
                        return;
                    };
                    if let Err(e) = exec(job) {
                        if let Ok(mut f) = failed.lock() {
                            f.get_or_insert(e);
                        }
                        return;
                    }
                    let k = finished.fetch_add(1, Ordering::Relaxed) + 1;
                    if let Ok(mut c) = done_cost.lock() {
                        *c += job.cost();
                        pb.set_position((*c * scale).round() as u64);
                    }
                    pb.set_message(message(k, finished_pic.load(Ordering::Relaxed)));
                }
            });
        }
    });
    if let Some(e) = failed.into_inner().ok().flatten() {
        return Err(e);
    }
    report.ran = n - n_pic;
    report.pictures_built = built.into_inner().unwrap_or_default();
    report.wall_s = t0.elapsed().as_secs_f64();
    for s in &stores {
        s.lock()
            .map_err(|_| CliError::runtime("a worker failed while writing"))?
            .normalize()?;
    }
    Ok(report)
}
