// SPDX-License-Identifier: MIT OR Apache-2.0
//! `granbed stress`: the stiff and extreme cases of issue 6 for the contact-dynamics model,
//! one row per case in `results/stress/stress.csv` (and `stress.md`, the same table in
//! Markdown), each with what it checks:
//!
//! - **finite**: every position, velocity, angle and impulse finite after every step;
//! - **penetration**: the largest end-of-step overlap of any step (transient) at most
//!   [`PEN_TRANSIENT`] and the largest overlap of the final state (brute force over all
//!   pairs) at most [`PEN_FINAL`];
//! - **residual**: the steps whose solver stopped unconverged are counted (never silent);
//! - **energy** (measured, not a pass condition): the growth of the mechanical energy
//!   (kinetic + m g y of the mobile disks) of each step beyond its allowance ([`energy_bound`]
//!   for the push-out of overlaps, plus the solver tolerance; releases happen between steps),
//!   separately for converged steps without and with an impact and for unconverged ones
//!   (status `pass+E` when it grew beyond the allowance in some step);
//! - a refused definition must be refused with a clear `Error`, not run.
//!
//! Sizes are flags (`--disks`, `--width`, `--column-disks`, `--deep-disks`), so a tiny
//! configuration runs in seconds.

pub mod cases;

use crate::accuracy::Table;
use crate::error::CliError;
use clap::Parser;
use std::path::PathBuf;

/// Largest transient (end-of-step) overlap accepted (d): the contact-dynamics issue's bound
/// for hard contacts, "penetration below 1e-3 d" (issue 4), which the position projection
/// (`CdDef::projection`, `docs/cd.md` §3 step 6) is there to keep and
/// `kernel/tests/cd_projection.rs` asserts for depositions. (Before the projection it was
/// 0.1 d, a tenth of a diameter: transients reached ~0.1–0.4 d in unconverged runs.)
pub const PEN_TRANSIENT: f64 = 1e-3;
/// Largest overlap of a settled, final packing accepted (d): ten times the touch dead zone
/// (`CdDef::touch` = 1e-6 of r_a + r_b, i.e. 1e-6 d for two unit disks), within which the
/// projection leaves an overlap alone; every overlap beyond it is removed at the end of each
/// step.
pub const PEN_FINAL: f64 = 1e-5;

/// Largest growth of the mechanical energy accepted in one step, m̄ g d. The only input inside
/// a step is the push-out of overlaps (docs/cd.md §3): it may change the velocity of a disk
/// in a pushed contact by up to p = push_out · v_max, on a disk moving at up to
/// v_cap = v_max + g Δt, so it gives each such disk at most (m/m̄)(p v_cap + ½ p²) / g;
/// `mass` = Σ m_i/m̄ over the mobile disks of the contacts pushed in the step (detection gap
/// below −1e-6 (r_i + r_j)). The step's allowance adds the solver tolerance (velocity errors
/// up to e_max g Δt: Σ (m/m̄) v_cap e_max Δt over the mobile disks) and 1e-12 |E| of round-off.
pub fn energy_bound(mass: f64, push: f64, vcap: f64, g: f64) -> f64 {
    mass * (push * vcap + 0.5 * push * push) / g
}

/// Flags of `granbed stress`.
#[derive(Parser, Debug, Clone)]
pub struct StressArgs {
    /// Output folder.
    #[arg(long, default_value = "results/stress")]
    pub out: PathBuf,
    /// Cases to run (comma list of names; default all, see `granbed stress --list`).
    #[arg(long, value_delimiter = ',')]
    pub cases: Vec<String>,
    /// List the cases and exit.
    #[arg(long)]
    pub list: bool,
    /// Disks of the deposition cases.
    #[arg(long, default_value_t = 100)]
    pub disks: usize,
    /// Width of the deposition cases (d).
    #[arg(long, default_value_t = 16.0)]
    pub width: f64,
    /// Disks of the tall narrow columns (widths 2 and 3 d).
    #[arg(long, default_value_t = 500)]
    pub column_disks: usize,
    /// Disks of the deep bed (CA at θc 90° loaded by CD).
    #[arg(long, default_value_t = 20000)]
    pub deep_disks: usize,
    /// Worker threads (default: every core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// CD solver of every case: stall guard in sweeps (0 = off; default: the kernel's,
    /// `SolverDef::stall_sweeps`).
    #[arg(long = "cd-stall", value_name = "SWEEPS")]
    pub stall_sweeps: Option<u32>,
    /// CD solver of every case: growth of the interval between Krylov corrections (default:
    /// the kernel's, `SolverDef::krylov_growth`).
    #[arg(long = "cd-krylov-growth", value_name = "FACTOR")]
    pub krylov_growth: Option<u32>,
    /// CD solver of every case: gap-closing sweeps of the position projection (default: the
    /// kernel's, `SolverDef::projection_sweeps`).
    #[arg(long = "cd-projection-sweeps", value_name = "N")]
    pub projection_sweeps: Option<u32>,
    /// CD solver of every case: sleeping, quiet steps before a disk sleeps (0 = off; default:
    /// the kernel's, `SolverDef::sleep_steps`).
    #[arg(long = "cd-sleep", value_name = "STEPS")]
    pub sleep_steps: Option<u32>,
    /// CD solver of every case: sleeping, imbalance that wakes a sleeping disk, as a fraction
    /// of its load (default: the kernel's, `SolverDef::wake`).
    #[arg(long = "cd-wake", value_name = "FRACTION")]
    pub wake: Option<f64>,
    /// CD solver of every case: preconditioner of the Krylov correction (default: the
    /// kernel's, `SolverDef::preconditioner`).
    #[arg(long = "cd-precond", value_name = "KIND", value_enum)]
    pub preconditioner: Option<crate::cd::Precond>,
}

impl StressArgs {
    /// The kernel's default `CdDef` with this command's solver flags applied.
    pub fn cd(&self) -> granbed::cd::CdDef {
        self.tune(granbed::cd::CdDef::default())
    }

    /// `d` with this command's solver flags applied (the flags left out keep `d`'s values).
    pub fn tune(&self, mut d: granbed::cd::CdDef) -> granbed::cd::CdDef {
        if let Some(v) = self.stall_sweeps {
            d.solver.stall_sweeps = v;
        }
        if let Some(v) = self.krylov_growth {
            d.solver.krylov_growth = v;
        }
        if let Some(v) = self.projection_sweeps {
            d.solver.projection_sweeps = v;
        }
        if let Some(v) = self.sleep_steps {
            d.solver.sleep_steps = v;
        }
        if let Some(v) = self.wake {
            d.solver.wake = v;
        }
        if let Some(v) = self.preconditioner {
            d.solver.preconditioner = v.into();
        }
        d
    }
}

/// Runs `granbed stress`.
pub fn stress(a: &StressArgs) -> Result<(), CliError> {
    let all = cases::all();
    if a.list {
        for c in &all {
            println!("{:<16} {}", c.name, c.what);
        }
        return Ok(());
    }
    for n in &a.cases {
        if !all.iter().any(|c| c.name == n) {
            return Err(CliError::usage(format!("unknown case {n:?} (see --list)")));
        }
    }
    let pick: Vec<&cases::Case> = all
        .iter()
        .filter(|c| a.cases.is_empty() || a.cases.iter().any(|n| n == c.name))
        .collect();
    std::fs::create_dir_all(&a.out)
        .map_err(|e| CliError::runtime(format!("cannot create {}: {e}", a.out.display())))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::runtime(format!("thread pool: {e}")))?;
    use rayon::prelude::*;
    let rows: Vec<cases::Outcome> = pool.install(|| {
        pick.par_iter()
            .map(|c| {
                let t = std::time::Instant::now();
                let mut o = (c.run)(a);
                o.case = c.name.into();
                o.what = c.what.into();
                o.wall_s = t.elapsed().as_secs_f64();
                eprintln!(
                    "stress: {:<16} {:<8} {:.1} s {}",
                    o.case, o.status, o.wall_s, o.note
                );
                o
            })
            .collect()
    });
    let mut t = Table::new(&cases::Outcome::COLS);
    for o in &rows {
        t.rows.push(o.cells());
    }
    t.write(&a.out.join("stress.csv"))?;
    let mut md = String::from(
        "| case | status | disks | steps | sweeps/step | unconverged (stalled) | clamps | cap hits | pen. transient (d) | pen. final (d) | ΔE excess: all / converged no impact / converged impact (m̄gd) | time (s) | note |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for o in &rows {
        md.push_str(&o.md_row());
    }
    crate::accuracy::plot::write(&a.out.join("stress.md"), md.as_bytes())?;
    let failed = rows.iter().filter(|o| o.status == "FAIL").count();
    eprintln!(
        "stress: {} cases, {} failed; table in {}",
        rows.len(),
        failed,
        a.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_solver_flags_reach_every_case_definition() {
        let words = ["stress"].into_iter().chain(crate::cd::TEST_SOLVER_FLAGS);
        let a = StressArgs::try_parse_from(words).expect("flags parse");
        let d = a.cd();
        assert_eq!(d.solver.stall_sweeps, 50);
        assert_eq!(d.solver.krylov_growth, 3);
        assert_eq!(d.solver.projection_sweeps, 200);
        assert_eq!(d.solver.preconditioner, granbed::cd::Preconditioner::Tree);
        // A case's own definition keeps its other fields (the micrometre scene's dt).
        let tiny = granbed::scenes::micrometre();
        let t = a.tune(tiny);
        assert_eq!(t.dt, tiny.dt);
        assert_eq!(t.solver.krylov_growth, 3);
        let slept = StressArgs::try_parse_from(["stress", "--cd-sleep", "10", "--cd-wake", "0.2"])
            .expect("sleep flags parse")
            .cd();
        assert_eq!((slept.solver.sleep_steps, slept.solver.wake), (10, 0.2));
        // Without the flags every case runs the kernel's defaults.
        let bare = StressArgs::try_parse_from(["stress"]).expect("defaults parse");
        assert_eq!(bare.cd(), granbed::cd::CdDef::default());
        assert_eq!(bare.tune(tiny), tiny);
    }
}
