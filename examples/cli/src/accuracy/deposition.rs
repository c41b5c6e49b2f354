// SPDX-License-Identifier: MIT OR Apache-2.0
//! CD deposition observables against run time.
//!
//! Beds of `--dep-disks` disks on a `--dep-width` periodic base row, at every angle of
//! `--angles`, seeds 1..=`--seeds`, for a tolerance scan (`--dep-tols` at the default dt) and a
//! time-step scan (`--dep-dts` × 0.003 s at tolerance 1e-6) at fixed α = v_max / (g Δt) = 1
//! (v_max scales with Δt), with the settle thresholds kept in physical units (speed · v_max
//! and steps · Δt constant, the settle cap likewise). The reference is the tightest setting:
//! the smallest tolerance at the smallest time step.
//!
//! Deposition is chaotic (a change of round-off sends a disk the other way round a pivot), so
//! single trajectories are not compared: the observable of a setting is the ensemble mean over
//! seeds, and its error is |⟨ρ⟩ − ⟨ρ_ref⟩| with the standard error
//! sqrt(se² + se_ref²) (the seeds are the same drop sequences in every setting, but the
//! trajectories decorrelate). ρ is measured in the bottom-70 % band (small beds), z is the
//! mean contact number of the deposited disks, a the fabric anisotropy.
//!
//! The variants (`--parts variants`) deposit the first angle at the default setting with each
//! solver variant of [`super::step::variants`].

use super::heapcd::{Cd, kerr};
use super::plot::{Curve, color, loglog_svg, write_figure};
use super::step::{Variant, variants};
use super::{AccuracyArgs, Table, f, mean_sd_se};
use crate::error::CliError;
use granbed::cd::SolverDef;
use granbed::metrics::{Band, measure};
use granbed::{BedDef, CdDef, MetricsDef};
use rayon::prelude::*;
use std::time::Instant;

/// What one deposition gave.
#[derive(Clone, Debug, Default)]
pub struct DepResult {
    /// Solid fraction (bottom-70 % band).
    pub rho: f64,
    /// Mean contact number of the deposited disks.
    pub z: f64,
    /// Fabric anisotropy.
    pub a: f64,
    /// Wall seconds.
    pub wall_s: f64,
    /// Steps.
    pub steps: u64,
    /// Sweeps.
    pub sweeps: u64,
    /// Unconverged steps.
    pub unconverged: u64,
    /// Settle-cap hits.
    pub cap_hits: u64,
    /// Largest end-of-step overlap of any step (d).
    pub pen_max: f64,
    /// Largest overlap of the final packing (d).
    pub pen_final: f64,
}

/// The CD definition of a (tolerance, Δt factor) setting (module docs).
pub fn cd_for(tol: f64, dtf: f64) -> CdDef {
    let d0 = CdDef::default();
    let mut d = d0;
    d.dt = d0.dt * dtf;
    d.v_max = d0.v_max * dtf;
    d.solver.tolerance = tol;
    d.settle.speed = (d0.settle.speed / dtf).min(1.0);
    d.settle.steps = ((d0.settle.steps as f64) / dtf).ceil().max(1.0) as u32;
    d.settle.max_steps = ((d0.settle.max_steps as f64) / dtf).ceil().max(1.0) as u32;
    d
}

/// Deposits `n` disks on width `w` at `theta` (seed `seed`) with `cd`; `warm = false` forgets
/// the impulses before every step (the steps and release rule are otherwise those of
/// `CdMut::deposit`).
pub fn deposit(
    n: usize,
    w: f64,
    theta: f64,
    seed: u64,
    cd: &CdDef,
    warm: bool,
) -> Result<DepResult, CliError> {
    let def = BedDef {
        width: w,
        theta_c_deg: theta,
        seed,
        ..BedDef::default()
    };
    let mut c = Cd::new(&def, cd, n, 0, None).map_err(|e| kerr("CD bed", e))?;
    let t = Instant::now();
    let mut sum = granbed::cd::RunSummary::default();
    {
        let mut m = c.cd();
        if warm {
            sum = m.deposit(n).map_err(|e| kerr("deposition", e))?;
        } else {
            let need = cd.settle.steps;
            for _ in 0..n {
                m.release().map_err(|e| kerr("release", e))?;
                let mut settled = false;
                for _ in 0..cd.settle.max_steps {
                    m.clear_warm_start();
                    let s = m.step().map_err(|e| kerr("step", e))?;
                    sum.add(&s);
                    if m.state().quiet_steps() >= need {
                        settled = true;
                        break;
                    }
                }
                if !settled {
                    sum.settle_cap_hits += 1;
                }
            }
        }
    }
    let wall_s = t.elapsed().as_secs_f64();
    let md = MetricsDef {
        band: Band::Bottom70,
        ..MetricsDef::default()
    };
    let m = measure(&c.bed(), &md).map_err(|e| kerr("metrics", e))?;
    Ok(DepResult {
        rho: if m.band_valid { m.rho } else { f64::NAN },
        z: m.z,
        a: m.anisotropy,
        wall_s,
        steps: sum.steps,
        sweeps: sum.sweeps,
        unconverged: sum.unconverged_steps,
        cap_hits: sum.settle_cap_hits,
        pen_max: sum.penetration_max,
        pen_final: c.overlap_max(),
    })
}

#[derive(Clone, Debug)]
struct Setting {
    kind: &'static str,
    tol: f64,
    dtf: f64,
    variant: Option<Variant>,
}

impl Setting {
    fn label(&self) -> String {
        match &self.variant {
            Some(v) => v.name.to_string(),
            None => format!("{} tol {:e} dt x{}", self.kind, self.tol, self.dtf),
        }
    }
    fn cd(&self) -> CdDef {
        let mut d = cd_for(self.tol, self.dtf);
        if let Some(v) = &self.variant {
            (v.apply)(&mut d.solver);
            if !v.warm {
                // Every step is cold: bound it like a warm one (no 100 000-sweep cold cap).
                d.solver.cold_max_sweeps = d.solver.max_sweeps;
            }
        }
        d
    }
}

const RUN_COLS: [&str; 16] = [
    "theta_c",
    "kind",
    "setting",
    "tolerance",
    "dt_factor",
    "seed",
    "rho",
    "z",
    "a",
    "wall_s",
    "steps",
    "sweeps",
    "unconverged_steps",
    "settle_cap_hits",
    "penetration_max",
    "penetration_final",
];

const SUM_COLS: [&str; 20] = [
    "theta_c",
    "kind",
    "setting",
    "tolerance",
    "dt_factor",
    "runs",
    "wall_s_mean",
    "rho_mean",
    "rho_sd",
    "rho_se",
    "z_mean",
    "z_sd",
    "z_se",
    "a_mean",
    "drho",
    "drho_se",
    "dz",
    "dz_se",
    "unconverged_steps_mean",
    "penetration_max",
];

/// Runs the deposition study (`main`) and the deposition variants (`var`).
pub fn run(a: &AccuracyArgs, main: bool, var: bool) -> Result<(), CliError> {
    let tmin = a.dep_tols.iter().copied().fold(f64::INFINITY, f64::min);
    let dmin = a.dep_dts.iter().copied().fold(f64::INFINITY, f64::min);
    let def_tol = SolverDef::default().tolerance;
    let mut settings = vec![Setting {
        kind: "ref",
        tol: tmin,
        dtf: dmin,
        variant: None,
    }];
    if main {
        for &t in &a.dep_tols {
            settings.push(Setting {
                kind: "tol",
                tol: t,
                dtf: 1.0,
                variant: None,
            });
        }
        for &d in &a.dep_dts {
            settings.push(Setting {
                kind: "dt",
                tol: def_tol,
                dtf: d,
                variant: None,
            });
        }
    }
    if var {
        for v in variants() {
            settings.push(Setting {
                kind: "variant",
                tol: def_tol,
                dtf: 1.0,
                variant: Some(v),
            });
        }
    }
    let mut jobs = Vec::new();
    for (ai, &th) in a.angles.iter().enumerate() {
        for (si, s) in settings.iter().enumerate() {
            if s.kind == "variant" && ai > 0 {
                continue;
            }
            for seed in 1..=a.seeds {
                jobs.push((th, si, seed));
            }
        }
    }
    // Most expensive first (small time steps), so the workers stay busy to the end.
    jobs.sort_by(|x, y| settings[x.1].dtf.total_cmp(&settings[y.1].dtf));
    let t0 = Instant::now();
    let results: Vec<Result<DepResult, CliError>> = jobs
        .par_iter()
        .map(|&(th, si, seed)| {
            let s = &settings[si];
            deposit(
                a.dep_disks,
                a.dep_width,
                th,
                seed,
                &s.cd(),
                s.variant.is_none_or(|v| v.warm),
            )
        })
        .collect();
    eprintln!(
        "accuracy: {} depositions of {} disks in {:.1} s",
        jobs.len(),
        a.dep_disks,
        t0.elapsed().as_secs_f64()
    );
    let mut runs = Table::new(&RUN_COLS);
    let mut by: std::collections::BTreeMap<(u64, usize), Vec<DepResult>> = Default::default();
    for (&(th, si, seed), r) in jobs.iter().zip(results) {
        let r = r?;
        let s = &settings[si];
        runs.rows.push(vec![
            f(th),
            s.kind.into(),
            s.label(),
            f(s.tol),
            f(s.dtf),
            seed.to_string(),
            f(r.rho),
            f(r.z),
            f(r.a),
            f(r.wall_s),
            r.steps.to_string(),
            r.sweeps.to_string(),
            r.unconverged.to_string(),
            r.cap_hits.to_string(),
            f(r.pen_max),
            f(r.pen_final),
        ]);
        by.entry((th.to_bits(), si)).or_default().push(r);
    }
    runs.rows.sort();
    runs.write(&a.out.join(if main {
        "deposition_runs.csv"
    } else {
        "deposition_variant_runs.csv"
    }))?;
    let mut sum = Table::new(&SUM_COLS);
    let mut rho_curves = Vec::new();
    let mut z_curves = Vec::new();
    let mut var_curves = Vec::new();
    for (ai, &th) in a.angles.iter().enumerate() {
        let Some(refr) = by.get(&(th.to_bits(), 0)) else {
            continue;
        };
        let col = |k: &dyn Fn(&DepResult) -> f64, v: &[DepResult]| {
            mean_sd_se(&v.iter().map(k).collect::<Vec<_>>())
        };
        let (rr, rsd, rse) = col(&|r| r.rho, refr);
        let (zr, _, zse) = col(&|r| r.z, refr);
        let mut tol_pts = (Vec::new(), Vec::new());
        let mut dt_pts = (Vec::new(), Vec::new());
        let mut tmax: f64 = 0.0;
        let mut tminv = f64::INFINITY;
        for (si, s) in settings.iter().enumerate() {
            let Some(v) = by.get(&(th.to_bits(), si)) else {
                continue;
            };
            let (rm, sd, se) = col(&|r| r.rho, v);
            let (zm, zsd, zse2) = col(&|r| r.z, v);
            let (am, _, _) = col(&|r| r.a, v);
            let (tm, _, _) = col(&|r| r.wall_s, v);
            let (um, _, _) = col(&|r| r.unconverged as f64, v);
            let pm = v.iter().map(|r| r.pen_max).fold(0.0, f64::max);
            let (dr, drse) = ((rm - rr).abs(), (se * se + rse * rse).sqrt());
            let (dz, dzse) = ((zm - zr).abs(), (zse2 * zse2 + zse * zse).sqrt());
            tmax = tmax.max(tm);
            tminv = tminv.min(tm);
            sum.rows.push(vec![
                f(th),
                s.kind.into(),
                s.label(),
                f(s.tol),
                f(s.dtf),
                v.len().to_string(),
                f(tm),
                f(rm),
                f(sd),
                f(se),
                f(zm),
                f(zsd),
                f(zse2),
                f(am),
                f(dr),
                f(drse),
                f(dz),
                f(dzse),
                f(um),
                f(pm),
            ]);
            match s.kind {
                "tol" => {
                    tol_pts.0.push((tm, dr));
                    tol_pts.1.push((tm, dz));
                }
                "dt" => {
                    dt_pts.0.push((tm, dr));
                    dt_pts.1.push((tm, dz));
                }
                "variant" => var_curves.push(Curve {
                    name: format!("{} (|Δρ| {:.3} ± {:.3})", s.label(), dr, drse),
                    color: color(var_curves.len()),
                    pts: vec![(tm, dr.max(1e-6))],
                    dashed: false,
                }),
                _ => {}
            }
        }
        let c0 = 3 * ai;
        let hl = |y: f64| vec![(tminv, y), (tmax, y)];
        rho_curves.push(Curve {
            name: format!("θc {th}: tolerance scan"),
            color: color(c0),
            pts: tol_pts.0,
            dashed: false,
        });
        rho_curves.push(Curve {
            name: format!("θc {th}: dt scan (α = 1)"),
            color: color(c0 + 1),
            pts: dt_pts.0,
            dashed: false,
        });
        rho_curves.push(Curve {
            name: format!("θc {th}: seed sd of ρ_ref"),
            color: color(c0 + 2),
            pts: hl(rsd),
            dashed: true,
        });
        z_curves.push(Curve {
            name: format!("θc {th}: tolerance scan"),
            color: color(c0),
            pts: tol_pts.1,
            dashed: false,
        });
        z_curves.push(Curve {
            name: format!("θc {th}: dt scan (α = 1)"),
            color: color(c0 + 1),
            pts: dt_pts.1,
            dashed: false,
        });
        z_curves.push(Curve {
            name: format!("θc {th}: standard error of ⟨z_ref⟩"),
            color: color(c0 + 2),
            pts: hl(zse),
            dashed: true,
        });
        let _ = rse;
    }
    if main {
        sum.write(&a.out.join("deposition.csv"))?;
        let sub = format!(
            "{} disks, width {}, {} seeds",
            a.dep_disks, a.dep_width, a.seeds
        );
        write_figure(
            &a.out,
            "deposition_rho_time",
            &loglog_svg(
                &format!("CD deposition: |⟨ρ⟩ − ⟨ρ_ref⟩| against run time ({sub})"),
                "mean wall time of one deposition (s)",
                "|⟨ρ⟩ − ⟨ρ_ref⟩|",
                &rho_curves,
            )?,
        )?;
        write_figure(
            &a.out,
            "deposition_z_time",
            &loglog_svg(
                &format!("CD deposition: |⟨z⟩ − ⟨z_ref⟩| against run time ({sub})"),
                "mean wall time of one deposition (s)",
                "|⟨z⟩ − ⟨z_ref⟩|",
                &z_curves,
            )?,
        )?;
    } else {
        sum.write(&a.out.join("deposition_variants.csv"))?;
    }
    if var && !var_curves.is_empty() {
        write_figure(
            &a.out,
            "variants_deposition",
            &loglog_svg(
                &format!(
                    "Solver variants, CD deposition θc {}° ({} disks, {} seeds)",
                    a.angles[0], a.dep_disks, a.seeds
                ),
                "mean wall time of one deposition (s)",
                "|⟨ρ⟩ − ⟨ρ_ref⟩|",
                &var_curves,
            )?,
        )?;
    }
    Ok(())
}
