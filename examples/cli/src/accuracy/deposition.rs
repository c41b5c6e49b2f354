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
use super::step::{Variant, sleep_variants, variants};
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
    /// CPU seconds of the depositing thread (NaN where not measurable).
    pub cpu_s: f64,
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
    // Contact capacity: the paper driver's 3 × capacity + 64 suits the default alert distance
    // (0.29 d); a larger Δt (2 Δt: alert 1.1 d) keeps many more pairs within the alert
    // distance, and the run was refused for capacity. Scale it by the ratio of the squared
    // contact ranges, and rerun a refused deposition with twice the needed capacity (the
    // capacity does not change the trajectory).
    let c = Cd::new(&def, cd, n, 0, None).map_err(|e| kerr("CD bed", e))?;
    let base_alert = c.state().alert_distance();
    let cd0 = CdDef::default();
    let alert0 = Cd::new(&def, &cd0, 0, 0, None)
        .map(|c0| c0.state().alert_distance())
        .unwrap_or(base_alert);
    let scale = ((1.0 + base_alert) / (1.0 + alert0)).powi(2);
    let mut cap =
        (scale > 1.0).then(|| (scale * c.state().contact_capacity() as f64).ceil() as usize);
    for _ in 0..CAPACITY_RETRIES {
        match deposit_once(&def, n, cd, warm, cap)? {
            Deposited::Done(r) => return Ok(r),
            Deposited::Refused(need) => cap = Some(2 * need),
        }
    }
    Err(CliError::runtime(format!(
        "deposition: contact capacity refused {CAPACITY_RETRIES} times"
    )))
}

/// Reruns of a deposition refused for contact capacity.
const CAPACITY_RETRIES: u32 = 4;

enum Deposited {
    Done(DepResult),
    /// Refused for contact capacity, with the contacts the refused step needed.
    Refused(usize),
}

/// Thread CPU time in seconds (Linux `/proc/thread-self/schedstat`, nanoseconds), NaN where
/// it cannot be read: unlike the wall time, not lengthened by other processes' load.
pub fn thread_cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

fn deposit_once(
    def: &BedDef,
    n: usize,
    cd: &CdDef,
    warm: bool,
    cap: Option<usize>,
) -> Result<Deposited, CliError> {
    let mut c = Cd::new(def, cd, n, 0, cap).map_err(|e| kerr("CD bed", e))?;
    let have = c.state().contact_capacity();
    let t = Instant::now();
    let c0 = thread_cpu_s();
    let mut sum = granbed::cd::RunSummary::default();
    let run: Result<(), granbed::Error> = (|| {
        let mut m = c.cd();
        if warm {
            sum = m.deposit(n)?;
        } else {
            let need = cd.settle.steps;
            for _ in 0..n {
                m.release()?;
                let mut settled = false;
                for _ in 0..cd.settle.max_steps {
                    m.clear_warm_start();
                    let s = m.step()?;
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
        Ok(())
    })();
    if let Err(e) = run {
        let need = c.state().contacts_needed();
        if e == granbed::Error::CapacityExceeded && need > have {
            return Ok(Deposited::Refused(need));
        }
        return Err(kerr("deposition", e));
    }
    let wall_s = t.elapsed().as_secs_f64();
    let cpu_s = thread_cpu_s() - c0;
    let md = MetricsDef {
        band: Band::Bottom70,
        ..MetricsDef::default()
    };
    let m = measure(&c.bed(), &md).map_err(|e| kerr("metrics", e))?;
    Ok(Deposited::Done(DepResult {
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
        cpu_s,
    }))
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

const RUN_COLS: [&str; 17] = [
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
    "cpu_s",
    "steps",
    "sweeps",
    "unconverged_steps",
    "settle_cap_hits",
    "penetration_max",
    "penetration_final",
];

const SUM_COLS: [&str; 22] = [
    "theta_c",
    "kind",
    "setting",
    "tolerance",
    "dt_factor",
    "runs",
    "wall_s_mean",
    "cpu_s_mean",
    "sweeps_mean",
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
        for v in variants().into_iter().chain(sleep_variants()) {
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
            f(r.cpu_s),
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
            let (wm, _, _) = col(&|r| r.wall_s, v);
            let (cm, _, _) = col(&|r| r.cpu_s, v);
            let (swm, _, _) = col(&|r| r.sweeps as f64, v);
            // The plots' time: CPU time of the depositing thread (load-independent) where
            // it was measured, else wall time.
            let tm = if v.iter().all(|r| r.cpu_s.is_finite()) {
                cm
            } else {
                wm
            };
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
                f(wm),
                f(cm),
                f(swm),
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
                "mean CPU time of one deposition (s)",
                "|⟨ρ⟩ − ⟨ρ_ref⟩|",
                &rho_curves,
            )?,
        )?;
        write_figure(
            &a.out,
            "deposition_z_time",
            &loglog_svg(
                &format!("CD deposition: |⟨z⟩ − ⟨z_ref⟩| against run time ({sub})"),
                "mean CPU time of one deposition (s)",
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
                "mean CPU time of one deposition (s)",
                "|⟨ρ⟩ − ⟨ρ_ref⟩|",
                &var_curves,
            )?,
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At 2 Δt (alert 1.1 d) the paper driver's contact capacity 3 × capacity + 64 is refused
    /// within a 40-disk deposition (the study stopped with "disk capacity exhausted"); the
    /// study's capacity rule deposits it, with the same bed as an ample capacity.
    #[test]
    fn two_dt_deposition_is_not_refused_for_contact_capacity() {
        let cd = cd_for(1e-6, 2.0);
        let def = BedDef {
            width: 8.0,
            theta_c_deg: 30.0,
            seed: 1,
            ..BedDef::default()
        };
        let old = deposit_once(&def, 40, &cd, true, None).unwrap();
        assert!(
            matches!(old, Deposited::Refused(_)),
            "3N + 64 contacts suffice: the test no longer shows the bug"
        );
        let r = deposit(40, 8.0, 30.0, 1, &cd, true).unwrap();
        let Deposited::Done(ample) = deposit_once(&def, 40, &cd, true, Some(40_000)).unwrap()
        else {
            panic!("refused with 40 000 contacts");
        };
        assert_eq!(r.rho.to_bits(), ample.rho.to_bits());
        assert_eq!(r.z.to_bits(), ample.z.to_bits());
        assert_eq!(r.sweeps, ample.sweeps);
        assert!(r.cpu_s.is_finite() && r.cpu_s >= 0.0);
    }
}
