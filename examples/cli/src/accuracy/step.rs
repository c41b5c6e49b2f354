// SPDX-License-Identifier: MIT OR Apache-2.0
//! Work precision of one CD step.
//!
//! Scenes: **settled**, a CA deposition of `--step-disks` disks relaxed by CD until settled,
//! then 5 more steps (so a warm start exists); **fresh**, the settled bed with the next disk of
//! its drop sequence released and stepped up to the step in which it first makes an active
//! contact (a new contact with no warm start, the mid-deposition case). Each scene is solved
//! from a **cold** start (previous impulses forgotten) and a **warm** start (the previous
//! step's impulses), at every tolerance of `--tols` (max_factor 1, default caps) and at every
//! sweep cap of `--caps` (tolerance 1e-14, unreachable; stall guard off).
//!
//! Error measures per solve: E and e_max (the solver's own residual, `docs/cd.md` §5), the
//! velocity error against a reference solve of the same scene and start at tolerance 1e-12,
//! max_i max(|Δv_x|, |Δv_y|, |Δω| r_i) / (g Δt), the largest net force |F| (m̄ g) and net
//! torque |M| (m̄ g d) on a mobile disk (`CdRef::net_forces_into`: zero in equilibrium) and the
//! largest overlap. Time: the fastest of up to 10 repetitions of the step (each on a fresh
//! clone of the scene), wall clock.

use super::heapcd::{Cd, kerr};
use super::plot::{Curve, color, loglog_svg, write_figure};
use super::{AccuracyArgs, Table, f};
use crate::error::CliError;
use granbed::cd::{SolverDef, SweepOrder};
use granbed::{BedDef, CdDef};
use std::time::Instant;

/// A solver variant of the study: a name, a change of the default solver, warm start on/off.
#[derive(Clone, Copy, Debug)]
pub struct Variant {
    /// Name (CSV and legend).
    pub name: &'static str,
    /// The change applied to the default solver.
    pub apply: fn(&mut SolverDef),
    /// Warm start from the previous step's impulses.
    pub warm: bool,
}

/// The variants: the default; alternating and shuffled sweep order; relaxation 0.7 and 1.3;
/// the Krylov correction off; the warm start off.
pub fn variants() -> Vec<Variant> {
    vec![
        Variant {
            name: "default",
            apply: |_| {},
            warm: true,
        },
        Variant {
            name: "alternating",
            apply: |s| s.order = SweepOrder::Alternating,
            warm: true,
        },
        Variant {
            name: "shuffled",
            apply: |s| s.order = SweepOrder::Shuffled,
            warm: true,
        },
        Variant {
            name: "omega 0.7",
            apply: |s| s.relaxation = 0.7,
            warm: true,
        },
        Variant {
            name: "omega 1.3",
            apply: |s| s.relaxation = 1.3,
            warm: true,
        },
        Variant {
            name: "krylov off",
            apply: |s| s.krylov = 0,
            warm: true,
        },
        Variant {
            name: "warm start off",
            apply: |_| {},
            warm: false,
        },
    ]
}

/// Deposition-only variants: sleeping on (`SolverDef::sleep_steps` 10, docs/cd.md §11) with
/// wake thresholds 1e-3, 1e-2 and 1e-1. (In one step from a scene no disk has been quiet for
/// ten steps, so these would repeat the default in the one-step study.)
pub fn sleep_variants() -> Vec<Variant> {
    vec![
        Variant {
            name: "sleep, wake 1e-3",
            apply: |s| {
                s.sleep_steps = 10;
                s.wake = 1e-3;
            },
            warm: true,
        },
        Variant {
            name: "sleep, wake 1e-2",
            apply: |s| {
                s.sleep_steps = 10;
                s.wake = 1e-2;
            },
            warm: true,
        },
        Variant {
            name: "sleep, wake 1e-1",
            apply: |s| {
                s.sleep_steps = 10;
                s.wake = 1e-1;
            },
            warm: true,
        },
    ]
}

/// One solve of a scene.
#[derive(Clone, Debug, Default)]
pub struct Solve {
    /// Wall seconds (fastest repetition).
    pub wall_s: f64,
    /// Statistics of the step.
    pub stats: granbed::StepStats,
    /// Velocities (vx, vy, ω r) of every disk after the step.
    pub vel: Vec<(f64, f64, f64)>,
    /// Largest net force on a mobile disk (m̄ g).
    pub force_max: f64,
    /// Largest net torque on a mobile disk (m̄ g d).
    pub torque_max: f64,
}

/// Solves one step of `scene` with `solver`, from a cold start when `cold`.
pub fn solve(scene: &Cd, solver: SolverDef, cold: bool) -> Result<Solve, CliError> {
    let mut best = f64::INFINITY;
    let mut total = 0.0;
    let mut out = None;
    for _ in 0..10 {
        let mut c = scene.clone();
        c.set_solver(solver).map_err(|e| kerr("solver", e))?;
        let t = Instant::now();
        let s = {
            let mut m = c.cd();
            if cold {
                m.clear_warm_start();
            }
            m.step().map_err(|e| kerr("step", e))?
        };
        let dt = t.elapsed().as_secs_f64();
        best = best.min(dt);
        total += dt;
        out = Some((c, s));
        if total > 0.3 {
            break;
        }
    }
    let (c, s) = out.expect("at least one repetition");
    let v = c.view();
    let disks = c.bed().disks();
    let vel = v
        .bodies()
        .iter()
        .zip(disks)
        .map(|(b, d)| (b.vx, b.vy, b.w * d.r))
        .collect();
    let mut net = vec![[0.0f64; 3]; disks.len()];
    let n = v.net_forces_into(&mut net);
    let (mut fm, mut tm) = (0.0f64, 0.0f64);
    for (k, nf) in net[..n].iter().enumerate() {
        if v.bodies()[k].fixed == 0 {
            fm = fm.max(nf[0].hypot(nf[1]));
            tm = tm.max(nf[2].abs());
        }
    }
    Ok(Solve {
        wall_s: best,
        stats: s,
        vel,
        force_max: fm,
        torque_max: tm,
    })
}

/// Largest velocity difference of two solves, in units of `gh` (g Δt in d/s).
pub fn vel_err(a: &Solve, b: &Solve, gh: f64) -> f64 {
    a.vel
        .iter()
        .zip(&b.vel)
        .map(|(p, q)| {
            (p.0 - q.0)
                .abs()
                .max((p.1 - q.1).abs())
                .max((p.2 - q.2).abs())
        })
        .fold(0.0, f64::max)
        / gh
}

/// The settled scene and the fresh-contact scene of the study (module docs). `bed` is how the
/// settled bed is made (`AccuracyArgs::step_bed`): `relax` or `deposit`.
pub fn scenes(
    n: usize,
    width: f64,
    theta: f64,
    bed: &str,
) -> Result<Vec<(&'static str, Cd)>, CliError> {
    let def = BedDef {
        width,
        theta_c_deg: theta,
        seed: 1,
        ..BedDef::default()
    };
    let cd = CdDef::default();
    let ca = if bed == "deposit" { 0 } else { n };
    let mut c = Cd::new(&def, &cd, n + 1, ca, None).map_err(|e| kerr("scene", e))?;
    let t = Instant::now();
    if bed == "deposit" {
        // CD deposition with sleeping (the affordable setting of docs/performance-cd.md), then
        // every disk woken (the default solver, sleeping off) and stepped until settled.
        c.set_solver(SolverDef {
            tolerance: 1e-4,
            sleep_steps: 10,
            wake: 1e-1,
            ..SolverDef::default()
        })
        .map_err(|e| kerr("solver", e))?;
        let r = c.cd().deposit(n).map_err(|e| kerr("deposit", e))?;
        c.set_solver(SolverDef::default())
            .map_err(|e| kerr("solver", e))?;
        let mut sum = granbed::cd::RunSummary::default();
        for _ in 0..100 {
            sum.add(&c.cd().step().map_err(|e| kerr("step", e))?);
        }
        let settled = c
            .cd()
            .run_until_settled(cd.settle.relax_max_steps, &mut sum)
            .map_err(|e| kerr("settle", e))?;
        eprintln!(
            "accuracy: settled scene {n} disks, width {width}, theta_c {theta}: CD deposition with sleeping in {} steps, then {} steps awake, {:.1} s, settled {settled}",
            r.steps,
            sum.steps,
            t.elapsed().as_secs_f64(),
        );
    } else {
        let r = c.cd().relax(&mut []).map_err(|e| kerr("relax", e))?;
        for _ in 0..5 {
            c.cd().step().map_err(|e| kerr("step", e))?;
        }
        eprintln!(
            "accuracy: settled scene {n} disks, width {width}, theta_c {theta}: relaxed in {} steps, {:.1} s, settled {}",
            r.run.steps,
            t.elapsed().as_secs_f64(),
            r.settled
        );
    }
    let settled = c.clone();
    let k = c.cd().release().map_err(|e| kerr("release", e))? as u32;
    let mut fresh = None;
    for _ in 0..2000 {
        let before = c.clone();
        c.cd().step().map_err(|e| kerr("step", e))?;
        if c.view().contacts().iter().any(|q| q.i == k && q.pn > 0.0) {
            fresh = Some(before);
            break;
        }
    }
    let fresh =
        fresh.ok_or_else(|| CliError::runtime("the released disk never touched the bed"))?;
    Ok(vec![("settled", settled), ("fresh", fresh)])
}

fn reference(scene: &Cd, cold: bool, base: SolverDef) -> Result<Solve, CliError> {
    let s = SolverDef {
        tolerance: 1e-12,
        max_sweeps: 200_000,
        cold_max_sweeps: 200_000,
        stall_sweeps: 0,
        ..base
    };
    solve(scene, s, cold)
}

const COLS: [&str; 18] = [
    "scene",
    "start",
    "variant",
    "tolerance",
    "max_sweeps",
    "wall_s",
    "sweeps",
    "converged",
    "stalled",
    "residual",
    "residual_max",
    "vel_err",
    "force_max",
    "torque_max",
    "penetration_max",
    "contacts",
    "active",
    "ref_converged",
];

#[allow(clippy::too_many_arguments)]
fn row(
    scene: &str,
    cold: bool,
    variant: &str,
    tol: f64,
    cap: u32,
    s: &Solve,
    r: &Solve,
    gh: f64,
) -> Vec<String> {
    let st = &s.stats;
    vec![
        scene.into(),
        if cold { "cold" } else { "warm" }.into(),
        variant.into(),
        f(tol),
        cap.to_string(),
        f(s.wall_s),
        st.sweeps.to_string(),
        st.converged.to_string(),
        st.stalled.to_string(),
        f(st.residual),
        f(st.residual_max),
        f(vel_err(s, r, gh)),
        f(s.force_max),
        f(s.torque_max),
        f(st.penetration_max),
        st.contacts.to_string(),
        st.active.to_string(),
        r.stats.converged.to_string(),
    ]
}

/// Runs the one-step study (`tol_part`) and the one-step variants (`var_part`).
pub fn run(a: &AccuracyArgs, tol_part: bool, var_part: bool) -> Result<(), CliError> {
    let sc = scenes(a.step_disks, a.step_width, a.step_theta, &a.step_bed)?;
    let cd = CdDef::default();
    let gh = cd.gravity / cd.diameter_m * cd.dt;
    if tol_part {
        let mut t = Table::new(&COLS);
        let mut err_curves = Vec::new();
        let mut res_curves = Vec::new();
        let mut cap_curves = Vec::new();
        for (si, (name, scene)) in sc.iter().enumerate() {
            for cold in [true, false] {
                let start = if cold { "cold" } else { "warm" };
                let base = SolverDef::default();
                let r = reference(scene, cold, base)?;
                let (mut pe, mut pr, mut pc) = (Vec::new(), Vec::new(), Vec::new());
                for &tol in &a.tols {
                    let s = solve(
                        scene,
                        SolverDef {
                            tolerance: tol,
                            ..base
                        },
                        cold,
                    )?;
                    pe.push((s.wall_s, vel_err(&s, &r, gh)));
                    pr.push((s.wall_s, s.stats.residual));
                    // A cold step runs under `cold_max_sweeps` (the stall guard off): name the
                    // cap that applied.
                    let cap = if cold {
                        base.cold_max_sweeps
                    } else {
                        base.max_sweeps
                    };
                    t.rows
                        .push(row(name, cold, "default", tol, cap, &s, &r, gh));
                }
                for &cap in &a.caps {
                    let sv = SolverDef {
                        tolerance: 1e-14,
                        max_sweeps: cap.max(1),
                        cold_max_sweeps: cap.max(1),
                        stall_sweeps: 0,
                        ..base
                    };
                    let s = solve(scene, sv, cold)?;
                    pc.push((s.wall_s, vel_err(&s, &r, gh)));
                    t.rows.push(row(name, cold, "cap", 1e-14, cap, &s, &r, gh));
                }
                let k = si * 2 + cold as usize;
                let lab = format!("{name}, {start}");
                err_curves.push(Curve {
                    name: lab.clone(),
                    color: color(k),
                    pts: pe,
                    dashed: false,
                });
                res_curves.push(Curve {
                    name: lab.clone(),
                    color: color(k),
                    pts: pr,
                    dashed: false,
                });
                cap_curves.push(Curve {
                    name: lab,
                    color: color(k),
                    pts: pc,
                    dashed: false,
                });
            }
        }
        t.write(&a.out.join("step.csv"))?;
        let sub = format!(
            "{} disks, width {}, θc {}°",
            a.step_disks, a.step_width, a.step_theta
        );
        write_figure(
            &a.out,
            "step_error_time",
            &loglog_svg(
                &format!("One CD step, tolerance 1e-1 … 1e-10: velocity error ({sub})"),
                "wall time of the step (s)",
                "max velocity error vs reference (g Δt)",
                &err_curves,
            )?,
        )?;
        write_figure(
            &a.out,
            "step_residual_time",
            &loglog_svg(
                &format!("One CD step: relative residual E reached ({sub})"),
                "wall time of the step (s)",
                "relative residual E",
                &res_curves,
            )?,
        )?;
        write_figure(
            &a.out,
            "step_caps_time",
            &loglog_svg(
                &format!("One CD step, sweep caps 1 … 3000: velocity error ({sub})"),
                "wall time of the step (s)",
                "max velocity error vs reference (g Δt)",
                &cap_curves,
            )?,
        )?;
    }
    if var_part {
        let mut t = Table::new(&COLS);
        for (name, scene) in &sc {
            let mut curves = Vec::new();
            // One reference per start (variants change the path, not the solution).
            let rw = reference(scene, false, SolverDef::default())?;
            let rc = reference(scene, true, SolverDef::default())?;
            for (vi, v) in variants().iter().enumerate() {
                let cold = !v.warm;
                let r = if cold { &rc } else { &rw };
                let mut pts = Vec::new();
                for &tol in &a.tols {
                    let mut sv = SolverDef {
                        tolerance: tol,
                        ..SolverDef::default()
                    };
                    (v.apply)(&mut sv);
                    let s = solve(scene, sv, cold)?;
                    pts.push((s.wall_s, vel_err(&s, r, gh)));
                    let cap = if cold {
                        sv.cold_max_sweeps
                    } else {
                        sv.max_sweeps
                    };
                    t.rows.push(row(name, cold, v.name, tol, cap, &s, r, gh));
                }
                curves.push(Curve {
                    name: v.name.into(),
                    color: color(vi),
                    pts,
                    dashed: false,
                });
            }
            write_figure(
                &a.out,
                &format!("variants_{name}"),
                &loglog_svg(
                    &format!(
                        "Solver variants, one step of the {name} scene ({} disks), tol 1e-1 … 1e-10",
                        a.step_disks
                    ),
                    "wall time of the step (s)",
                    "max velocity error vs reference (g Δt)",
                    &curves,
                )?,
            )?;
        }
        t.write(&a.out.join("variants.csv"))?;
    }
    Ok(())
}
