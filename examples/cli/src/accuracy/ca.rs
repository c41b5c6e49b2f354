// SPDX-License-Identifier: MIT OR Apache-2.0
//! Statistical error of the critical-angle model against run time: for every bed size of
//! `--ca-sizes` (periodic width 32, θc `--ca-theta`), the largest number of `--ca-runs` seeds
//! is run once, each run timed; for every run count R the standard error of ⟨ρ⟩, ⟨z⟩, ⟨a⟩ over
//! the first R runs is plotted against the summed wall time of those runs. ρ in the standard
//! band [d, h_min − d]; runs whose band is empty are left out of ρ (counted in the CSV).
//!
//! Not measured: the cost of the exact-geometry safeguards (the kernel's `TOUCH`/`GRAZE`
//! tangency handling) in isolation, since they cannot be switched off (docs/accuracy.md).

use super::plot::{Curve, color, loglog_svg, write_figure};
use super::{AccuracyArgs, Table, f, mean_sd_se};
use crate::error::CliError;
use crate::heap::HeapBed;
use granbed::{BedDef, MetricsDef};
use rayon::prelude::*;
use std::time::Instant;

/// (ρ, z, a, wall seconds) of one CA bed.
pub fn one(n: usize, theta: f64, seed: u64) -> Result<(f64, f64, f64, f64), CliError> {
    let def = BedDef {
        theta_c_deg: theta,
        seed,
        ..BedDef::default()
    };
    let mut b = HeapBed::new(&def, n)?;
    let t = Instant::now();
    b.deposit(n)?;
    let wall = t.elapsed().as_secs_f64();
    let m = granbed::metrics::measure(&b.bed(), &MetricsDef::default())
        .map_err(|e| CliError::runtime(format!("metrics: {}", e.as_str())))?;
    let rho = if m.band_valid { m.rho } else { f64::NAN };
    Ok((rho, m.z, m.anisotropy, wall))
}

/// Runs the CA study.
pub fn run(a: &AccuracyArgs) -> Result<(), CliError> {
    let rmax = a.ca_runs.iter().copied().max().unwrap_or(0);
    if rmax < 2 {
        return Err(CliError::usage("--ca-runs needs a value of at least 2"));
    }
    let mut t = Table::new(&[
        "theta_c",
        "disks",
        "runs",
        "wall_s_total",
        "rho_mean",
        "rho_se",
        "rho_runs",
        "z_mean",
        "z_se",
        "a_mean",
        "a_se",
    ]);
    let mut curves: [Vec<Curve>; 3] = Default::default();
    for (ni, &n) in a.ca_sizes.iter().enumerate() {
        let res: Vec<(f64, f64, f64, f64)> = (1..=rmax as u64)
            .into_par_iter()
            .map(|s| one(n, a.ca_theta, s))
            .collect::<Result<_, _>>()?;
        let mut pts: [Vec<(f64, f64)>; 3] = Default::default();
        for &r in &a.ca_runs {
            let r = r.min(rmax);
            let v = &res[..r];
            let time: f64 = v.iter().map(|x| x.3).sum();
            let rho = mean_sd_se(&v.iter().map(|x| x.0).collect::<Vec<_>>());
            let z = mean_sd_se(&v.iter().map(|x| x.1).collect::<Vec<_>>());
            let an = mean_sd_se(&v.iter().map(|x| x.2).collect::<Vec<_>>());
            let nrho = v.iter().filter(|x| x.0.is_finite()).count();
            t.rows.push(vec![
                f(a.ca_theta),
                n.to_string(),
                r.to_string(),
                f(time),
                f(rho.0),
                f(rho.2),
                nrho.to_string(),
                f(z.0),
                f(z.2),
                f(an.0),
                f(an.2),
            ]);
            pts[0].push((time, rho.2));
            pts[1].push((time, z.2));
            pts[2].push((time, an.2));
        }
        for (k, p) in pts.into_iter().enumerate() {
            curves[k].push(Curve {
                name: format!("{n} disks"),
                color: color(ni),
                pts: p,
                dashed: false,
            });
        }
    }
    t.write(&a.out.join("ca.csv"))?;
    for (k, (stem, what)) in [
        ("ca_rho_time", "⟨ρ⟩"),
        ("ca_z_time", "⟨z⟩"),
        ("ca_a_time", "⟨a⟩"),
    ]
    .iter()
    .enumerate()
    {
        write_figure(
            &a.out,
            stem,
            &loglog_svg(
                &format!(
                    "CA model, θc {}°, width 32: standard error of {what} (runs {:?})",
                    a.ca_theta, a.ca_runs
                ),
                "summed wall time of the runs (s)",
                &format!("standard error of {what}"),
                &curves[k],
            )?,
        )?;
    }
    Ok(())
}
