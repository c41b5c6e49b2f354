// SPDX-License-Identifier: MIT OR Apache-2.0
//! `granbed sweep`: many beds per critical angle, one CSV row per bed, a table of means.
//!
//! Seeds. Run k (0-based) at every angle uses the kernel seed `--seed + k` ([`run_seed`]), the
//! same at every theta_c. Runs with the same k therefore share their drop sequence (drop
//! positions come from the seed alone, `granbed::storage::next_drop`), so differences between
//! angles are not blurred by different drop sequences (common random numbers), and the `seed`
//! column of a row is directly the `--seed` of `granbed bed` that rebuilds that bed. The price:
//! sweeps with `--seed 1` and `--seed 2` share all but one of their drop sequences; use seeds
//! at least `--runs` apart for independent sweeps.
//!
//! Determinism. A row depends only on (model, theta_c, seed, width, particles); runs are spread
//! over a rayon pool of `--threads` workers (default: every core) and collected in job order,
//! so the CSV is written in a fixed order, sorted by theta_c and then by run, and is the same
//! for every thread count except the `wall_s` column.

use crate::cd::CdArgs;
use crate::error::CliError;
use crate::heap::kernel_err;
use crate::model::{Model, Row, RunSpec};
use crate::theta::{DEFAULT_THETAS, ThetaList, parse_theta_list};
use clap::Parser;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;

/// Flags of `granbed sweep` (every default is the paper's Fig. 2 sweep).
#[derive(Parser, Clone, Debug, PartialEq)]
#[command(about = "Sweep theta_c: one bed per (angle, run), CSV rows and a table of means")]
pub struct SweepArgs {
    /// Deposition model.
    #[arg(long, value_enum, default_value_t = Model::Ca)]
    pub model: Model,
    /// Critical angles in degrees: a list `0,30,90` and/or ranges `start:stop:step`
    /// (stop included when it lands on the grid).
    #[arg(long, value_name = "LIST", default_value = DEFAULT_THETAS, value_parser = parse_theta_list)]
    pub theta: ThetaList,
    /// Beds per angle (at least 1).
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..))]
    pub runs: u32,
    /// Disks deposited per bed (at least 1).
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..))]
    pub particles: u64,
    /// Bed width in diameters (a whole number, at least 2).
    #[arg(long, default_value_t = 32.0)]
    pub width: f64,
    /// Base seed: run k uses seed + k at every angle.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write one row per bed to this CSV file (`-` for standard output).
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
    /// Worker threads (default: every core). Results do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Contact-dynamics parameters (models `cd` and `ca-relax`).
    #[command(flatten)]
    pub cd: CdArgs,
}

impl Default for SweepArgs {
    /// The flags of a bare `granbed sweep` (from the clap defaults above, one source of truth).
    fn default() -> Self {
        SweepArgs::try_parse_from(["sweep"]).expect("defaults parse")
    }
}

/// A validated sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepConfig {
    /// Model of every run.
    pub model: Model,
    /// Angles, ascending, degrees.
    pub thetas: Vec<f64>,
    /// Runs per angle.
    pub runs: u32,
    /// Disks per bed.
    pub particles: usize,
    /// Width in diameters.
    pub width: f64,
    /// Base seed.
    pub seed: u64,
    /// CSV destination (`-` = standard output).
    pub csv: Option<PathBuf>,
    /// Worker threads (None: every core).
    pub threads: Option<usize>,
    /// Contact-dynamics parameters (used by the CD models).
    pub cd: granbed::cd::CdDef,
}

/// The kernel seed of run `k` of a sweep with base seed `base` (the same at every angle).
pub fn run_seed(base: u64, k: u32) -> u64 {
    base.wrapping_add(k as u64)
}

impl SweepConfig {
    /// Checks the flags as a whole (each bed definition, the seed range) before any work.
    pub fn from_args(a: &SweepArgs) -> Result<SweepConfig, CliError> {
        if a.theta.0.is_empty() {
            return Err(CliError::usage("no critical angle given"));
        }
        if a.runs == 0 || a.particles == 0 {
            return Err(CliError::usage("--runs and --particles must be at least 1"));
        }
        if a.seed.checked_add(a.runs as u64 - 1).is_none() {
            return Err(CliError::usage(
                "--seed + --runs - 1 overflows a 64-bit seed",
            ));
        }
        let particles =
            usize::try_from(a.particles).map_err(|_| CliError::usage("--particles too large"))?;
        let cfg = SweepConfig {
            model: a.model,
            thetas: a.theta.0.clone(),
            runs: a.runs,
            particles,
            width: a.width,
            seed: a.seed,
            csv: a.csv.clone(),
            threads: a.threads.map(|t| t as usize),
            cd: a.cd.def(),
        };
        for spec in [cfg.spec(0, 0), cfg.spec(cfg.thetas.len() - 1, 0)] {
            let def = spec.def();
            def.validate()
                .map_err(|e| kernel_err(&format!("--width {}", a.width), e))?;
            // Always, so that a bad CD flag is an error even when the model does not use it.
            a.cd.validate(&def)?;
            if cfg.model.is_cd() {
                crate::cd::layout(&def, &cfg.cd, particles)?;
            }
            granbed::Layout::for_def(&def, def.base_count().saturating_add(particles))
                .map_err(|e| kernel_err("--particles/--width", e))?;
        }
        Ok(cfg)
    }

    /// The run `k` at angle index `t`.
    pub fn spec(&self, t: usize, k: u32) -> RunSpec {
        RunSpec {
            model: self.model,
            theta_c: self.thetas[t],
            run: k,
            seed: run_seed(self.seed, k),
            width: self.width,
            particles: self.particles,
            cd: self.cd,
        }
    }

    /// Every run, sorted by angle and then by run index (the CSV order).
    pub fn jobs(&self) -> Vec<RunSpec> {
        (0..self.thetas.len())
            .flat_map(|t| (0..self.runs).map(move |k| (t, k)))
            .map(|(t, k)| self.spec(t, k))
            .collect()
    }
}

/// A progress bar on standard error, hidden when standard error is not a terminal.
pub fn progress_bar(len: u64, what: &str) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let pb = ProgressBar::with_draw_target(Some(len), target);
    if let Ok(style) =
        ProgressStyle::with_template("{msg} [{elapsed_precise}] {wide_bar} {pos}/{len} (eta {eta})")
    {
        pb.set_style(style);
    }
    pb.set_message(what.to_string());
    pb
}

/// Runs every bed of the sweep on `cfg.threads` workers; rows in [`SweepConfig::jobs`] order.
pub fn run_sweep(cfg: &SweepConfig, pb: &ProgressBar) -> Result<Vec<Row>, CliError> {
    let jobs = cfg.jobs();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(cfg.threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::runtime(format!("thread pool: {e}")))?;
    let results: Vec<Result<Row, CliError>> = pool.install(|| {
        jobs.par_iter()
            .map(|spec| {
                let r = spec.model.run(spec);
                pb.inc(1);
                r
            })
            .collect()
    });
    results.into_iter().collect()
}

/// Writes the header and one record per row.
pub fn write_csv<W: Write>(out: W, model: Model, rows: &[Row]) -> Result<(), CliError> {
    let err = |e: csv::Error| CliError::runtime(format!("writing CSV: {e}"));
    let mut w = csv::Writer::from_writer(out);
    w.write_record(model.header()).map_err(err)?;
    for r in rows {
        w.write_record(r.record()).map_err(err)?;
    }
    w.flush()
        .map_err(|e| CliError::runtime(format!("writing CSV: {e}")))
}

/// Mean and standard error of one quantity over the runs of one angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stat {
    /// Runs with a finite value (rho is NaN when a bed is too thin for its density band).
    pub n: usize,
    /// Mean over those runs.
    pub mean: f64,
    /// Standard error: sample standard deviation (n - 1 denominator) over sqrt(n); NaN for n < 2.
    pub se: f64,
}

impl Stat {
    /// Statistics of the finite values of `v`.
    pub fn of(v: impl Iterator<Item = f64>) -> Stat {
        let xs: Vec<f64> = v.filter(|x| x.is_finite()).collect();
        let n = xs.len();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let se = if n > 1 {
            let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64;
            (var / n as f64).sqrt()
        } else {
            f64::NAN
        };
        Stat { n, mean, se }
    }
}

/// One line of the summary table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Critical angle, degrees.
    pub theta_c: f64,
    /// Runs at this angle.
    pub runs: usize,
    /// Solid fraction.
    pub rho: Stat,
    /// Coordination number.
    pub z: Stat,
    /// Fabric anisotropy.
    pub a: Stat,
    /// Principal fabric direction, degrees.
    pub theta_f: Stat,
    /// Coordination over force-bearing contacts (CD models; `n = 0` for CA).
    pub z_force: Stat,
}

/// Means and standard errors per angle, in the order of `thetas`.
pub fn summarize(thetas: &[f64], rows: &[Row]) -> Vec<Summary> {
    thetas
        .iter()
        .map(|&t| {
            let at: Vec<&Row> = rows.iter().filter(|r| r.spec.theta_c == t).collect();
            let st = |g: fn(&Row) -> f64| Stat::of(at.iter().map(|r| g(r)));
            Summary {
                theta_c: t,
                runs: at.len(),
                rho: st(|r| r.metrics.rho),
                z: st(|r| r.metrics.z),
                a: st(|r| r.metrics.anisotropy),
                theta_f: st(|r| r.metrics.theta_f_deg),
                z_force: Stat::of(at.iter().filter_map(|r| {
                    let i = r
                        .spec
                        .model
                        .extra_columns()
                        .iter()
                        .position(|c| *c == "z_force")?;
                    r.extra.get(i).copied()
                })),
            }
        })
        .collect()
}

/// Writes the summary table (plain text, one line per angle).
pub fn write_table<W: Write>(mut w: W, cfg: &SweepConfig, s: &[Summary]) -> std::io::Result<()> {
    writeln!(
        w,
        "model {}, {} runs x {} disks, width {}, seeds {}..{} (run k: seed {} + k); mean +- standard error",
        cfg.model.name(),
        cfg.runs,
        cfg.particles,
        cfg.width,
        cfg.seed,
        run_seed(cfg.seed, cfg.runs - 1),
        cfg.seed
    )?;
    let cd = cfg.model.is_cd();
    writeln!(
        w,
        "{:>8} {:>5} {:>17} {:>15} {:>15} {:>15}{}",
        "theta_c",
        "runs",
        "rho",
        "z",
        "a",
        "theta_f",
        if cd {
            format!(" {:>15}", "z_force")
        } else {
            String::new()
        }
    )?;
    let cell = |st: &Stat, p: usize, wd: usize| {
        let se = if st.se.is_finite() {
            format!("{:.p$}", st.se)
        } else {
            "-".into()
        };
        format!("{:>wd$}", format!("{:.p$} +- {se}", st.mean))
    };
    for x in s {
        let note = if x.rho.n == 0 {
            "  (rho: bed too thin for the density band in every run)".to_string()
        } else if x.rho.n < x.runs {
            format!("  (rho over {} runs: band empty in the others)", x.rho.n)
        } else {
            String::new()
        };
        let zf = if cd {
            format!(" {}", cell(&x.z_force, 3, 15))
        } else {
            String::new()
        };
        writeln!(
            w,
            "{:>8} {:>5} {} {} {} {}{zf}{note}",
            x.theta_c,
            x.runs,
            cell(&x.rho, 4, 17),
            cell(&x.z, 3, 15),
            cell(&x.a, 3, 15),
            cell(&x.theta_f, 2, 15),
        )?;
    }
    Ok(())
}

/// The whole `sweep` command.
pub fn sweep(a: &SweepArgs) -> Result<(), CliError> {
    let cfg = SweepConfig::from_args(a)?;
    let pb = progress_bar(
        cfg.thetas.len() as u64 * cfg.runs as u64,
        &format!("{} sweep", cfg.model.name()),
    );
    let rows = run_sweep(&cfg, &pb)?;
    pb.finish_and_clear();
    let to_stdout = cfg.csv.as_deref().is_some_and(|p| p.as_os_str() == "-");
    match &cfg.csv {
        Some(_) if to_stdout => write_csv(std::io::stdout().lock(), cfg.model, &rows)?,
        Some(p) => {
            let f = std::fs::File::create(p)
                .map_err(|e| CliError::runtime(format!("cannot create {}: {e}", p.display())))?;
            write_csv(std::io::BufWriter::new(f), cfg.model, &rows)?;
        }
        None => {}
    }
    let s = summarize(&cfg.thetas, &rows);
    let r = if to_stdout {
        write_table(std::io::stderr().lock(), &cfg, &s)
    } else {
        write_table(std::io::stdout().lock(), &cfg, &s)
    };
    r.map_err(|e| CliError::runtime(format!("writing table: {e}")))
}
