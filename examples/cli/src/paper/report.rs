// SPDX-License-Identifier: MIT OR Apache-2.0
//! `REPORT.md`: every quantitative statement of the paper next to what granbed measured, with
//! its uncertainty. Every number in the measured column is computed here from the data; the
//! paper column quotes the paper.
//!
//! Uncertainties: "± x" is one standard error of a per-angle mean (30 runs at an angle give a
//! mean and its standard error), or, for a derived quantity (a crossing, an extremum and where
//! it is, an interpolated value), one standard deviation of its bootstrap distribution over
//! runs ([`super::stats::Estimate`]). "θc grid" marks quantities located on the angle grid.

use super::analysis::{Analysis, CD_MISSING, MethodData, label};
use super::config::Size;
use super::regimes::{self, TRANSITIONS};
use super::stats::{Estimate, Point, ThetaMean, arg_extreme, interp, points};
use crate::sweep::Stat;
use std::fmt::Write as _;

/// One line of the table.
struct Line {
    what: String,
    paper: String,
    measured: String,
    comment: String,
}

fn pm(v: f64, se: f64, d: usize) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    if se.is_finite() {
        format!("{v:.d$} ± {se:.d$}")
    } else {
        format!("{v:.d$}")
    }
}

fn st(s: &Stat, d: usize) -> String {
    pm(s.mean, s.se, d)
}

fn est(e: &Estimate, d: usize) -> String {
    match e.value {
        Some(v) => {
            let mut s = pm(v, e.se, d);
            if e.found < e.of {
                let _ = write!(s, " (exists in {}/{} resamples)", e.found, e.of);
            }
            s
        }
        None => format!("none (in {}/{} resamples)", e.found, e.of),
    }
}

/// "Δ = +0.023 (9.2 σ)" for a measured value against the paper's.
fn delta(v: f64, se: f64, paper: f64, d: usize) -> String {
    if !v.is_finite() {
        return String::new();
    }
    let x = v - paper;
    if se.is_finite() && se > 0.0 {
        format!("Δ = {x:+.d$} ({:.1} σ)", x.abs() / se)
    } else {
        format!("Δ = {x:+.d$}")
    }
}

/// `s` followed by ". " (nothing if `s` is empty).
fn dot(s: String) -> String {
    if s.is_empty() { s } else { s + ". " }
}

/// The per-angle statistic of the model-specific column `col` (e.g. `z_force`, `drho`).
pub fn extra<'a>(d: &MethodData, m: &'a ThetaMean, col: &str) -> Option<&'a Stat> {
    let i = d.model().extra_columns().iter().position(|c| *c == col)?;
    m.extra.get(i)
}

/// Linear interpolation of the per-angle means of `y` at `rho = x0` (means sorted by mean rho;
/// the first bracketing pair from below), with the standard error of the interpolated value
/// from the two means' standard errors (independent runs at different angles):
/// se² = (1 - w)² se₀² + w² se₁².
pub fn interp_se(pts: &[(f64, Stat)], x0: f64) -> Option<(f64, f64)> {
    let mut v: Vec<&(f64, Stat)> = pts
        .iter()
        .filter(|p| p.0.is_finite() && p.1.mean.is_finite())
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v.windows(2).find_map(|w| {
        let (x0l, a) = (w[0].0, &w[0].1);
        let (x1, b) = (w[1].0, &w[1].1);
        if !(x0l <= x0 && x0 <= x1) || x1 <= x0l {
            return None;
        }
        let t = (x0 - x0l) / (x1 - x0l);
        let y = a.mean + t * (b.mean - a.mean);
        let se = ((1.0 - t).powi(2) * a.se.powi(2) + t.powi(2) * b.se.powi(2)).sqrt();
        Some((y, se))
    })
}

const MODEL_MD: &str = "docs/model.md (\"Findings against the paper\")";

fn curve(pts: &[Point], f: impl Fn(&Point) -> f64) -> Vec<(f64, f64)> {
    pts.iter().map(|p| (p.theta_c, f(p))).collect()
}

fn curve_rho(pts: &[Point], f: impl Fn(&Point) -> f64) -> Vec<(f64, f64)> {
    pts.iter().map(|p| (p.rho, f(p))).collect()
}

/// The per-angle pairs of two methods at their common angles.
fn common(p1: &[Point], p2: &[Point]) -> Vec<(Point, Point)> {
    p1.iter()
        .filter_map(|a| {
            p2.iter()
                .find(|b| b.theta_c == a.theta_c)
                .map(|b| (a.clone(), b.clone()))
        })
        .collect()
}

/// Writes the report.
pub fn report(a: &Analysis, wall: &str) -> String {
    let b = a.cfg.bootstrap;
    let seed = a.cfg.bootstrap_seed;
    let ca = a.named("ca");
    let cd = a.named("cd");
    let relax = a.named("ca-relax");
    // CD is compared with the CA beds of its own size (a companion sweep when they differ).
    let ca_cd = cd.and_then(|d| a.ca_for(d));
    let mut lines: Vec<Line> = Vec::new();
    let missing = |what: &str, paper: &str| Line {
        what: what.into(),
        paper: paper.into(),
        measured: "—".into(),
        comment: CD_MISSING.into(),
    };

    // --- Limits of the CA model.
    if let Some(ca) = ca {
        if let Some(m) = ca.at(90.0) {
            lines.push(Line {
                what: "ρ_min: CA at θc = 90° (no restructuring)".into(),
                paper: "0.3568 ± 0.0001 (Meakin, large beds)".into(),
                measured: st(&m.rho, 4),
                comment: format!(
                    "{}Finite size: at L = 32 and {} disks the band still includes the \
                     denser first layers over the contiguous base; the bulk value converges to \
                     0.357–0.362 at 10⁴–10⁵ disks, {MODEL_MD}.",
                    dot(delta(m.rho.mean, m.rho.se, 0.3568, 4)),
                    ca.exp.particles
                ),
            });
        }
        if let Some(m) = ca.at(0.0) {
            lines.push(Line {
                what: "ρ_max: CA at θc = 0° (steepest descent, contiguous base)".into(),
                paper: "0.906 (triangular packing, π/(2√3) = 0.9069)".into(),
                measured: st(&m.rho, 4),
                comment: format!(
                    "{}z = {}: the perfect triangular crystal (conventions.md).",
                    dot(delta(m.rho.mean, m.rho.se, 0.906, 4)),
                    st(&m.z, 3)
                ),
            });
        }
        // Monotonic decrease.
        let inc = ca
            .means
            .windows(2)
            .filter(|w| {
                let s = (w[0].rho.se.powi(2) + w[1].rho.se.powi(2)).sqrt();
                w[1].rho.mean - w[0].rho.mean > 2.0 * s
            })
            .count();
        lines.push(Line {
            what: "CA ρ decreases monotonously from ρ_max to ρ_min as θc goes 0 → 90°".into(),
            paper: "monotonous (Fig. 2)".into(),
            measured: format!(
                "{inc} of {} steps increase by more than 2 σ",
                ca.means.len().saturating_sub(1)
            ),
            comment: if inc == 0 {
                "agrees".into()
            } else {
                "not monotonous within the noise".into()
            },
        });
        if let Some(m) = ca.nearest_theta(50.0) {
            lines.push(Line {
                what: format!("ρ at θc ≈ 50°, CA (θc = {}°)", m.theta_c),
                paper: "0.45".into(),
                measured: st(&m.rho, 4),
                comment: delta(m.rho.mean, m.rho.se, 0.45, 3),
            });
        }
    }
    match (ca_cd, cd) {
        (Some(_), Some(cd)) => {
            if let Some(m) = cd.nearest_theta(50.0) {
                lines.push(Line {
                    what: format!("ρ at θc ≈ 50°, CD (θc = {}°)", m.theta_c),
                    paper: "0.6".into(),
                    measured: st(&m.rho, 4),
                    comment: delta(m.rho.mean, m.rho.se, 0.6, 3),
                });
            }
        }
        _ => lines.push(missing("ρ at θc ≈ 50°, CD", "0.6")),
    }
    cd_limits(&mut lines, ca_cd, cd);
    relax_rows(&mut lines, relax);
    // Delta rho of CD and CA-relax against CA.
    for (name, other) in [("CD", cd), ("CA relaxed by CD", relax)] {
        let (Some(ca), Some(o)) = (other.and_then(|o| a.ca_for(o)), other) else {
            lines.push(missing(
                &format!("θc of the largest Δρ = ρ({name}) − ρ(CA)"),
                "≈ 50° (0.45 → 0.6)",
            ));
            continue;
        };
        let arg = Estimate::of2(&ca.groups, &o.groups, b, seed, 300, |p1, p2| {
            let d: Vec<(f64, f64)> = common(p1, p2)
                .iter()
                .map(|(x, y)| (x.theta_c, y.rho - x.rho))
                .collect();
            arg_extreme(&d, false).map(|p| p.0)
        });
        let val = Estimate::of2(&ca.groups, &o.groups, b, seed, 301, |p1, p2| {
            let d: Vec<(f64, f64)> = common(p1, p2)
                .iter()
                .map(|(x, y)| (x.theta_c, y.rho - x.rho))
                .collect();
            arg_extreme(&d, false).map(|p| p.1)
        });
        lines.push(Line {
            what: format!("θc of the largest Δρ = ρ({name}) − ρ(CA)"),
            paper: "≈ 50°".into(),
            measured: format!("{}° (θc grid), Δρ = {}", est(&arg, 1), est(&val, 4)),
            comment: String::new(),
        });
        let pts1 = points(&ca.groups);
        let pts2 = points(&o.groups);
        let pairs = common(&pts1, &pts2);
        let larger = pairs
            .iter()
            .filter(|(x, y)| x.theta_c > 0.0 && y.rho > x.rho)
            .count();
        let n = pairs.iter().filter(|(x, _)| x.theta_c > 0.0).count();
        let edge = pairs
            .iter()
            .filter(|(x, _)| (x.theta_c > 0.0 && x.theta_c < 20.0) || x.theta_c > 80.0)
            .map(|(x, y)| (y.rho - x.rho).abs())
            .fold(f64::NAN, f64::max);
        lines.push(Line {
            what: format!("ρ({name}) > ρ(CA) at every θc > 0"),
            paper: "everywhere except θc = 0".into(),
            measured: format!("at {larger} of {n} angles"),
            comment: String::new(),
        });
        lines.push(Line {
            what: format!("|Δρ| ({name} − CA) for 0 < θc < 20° and θc > 80°"),
            paper: "negligibly small".into(),
            measured: format!("at most {edge:.4}"),
            comment: String::new(),
        });
    }

    // --- Coordination number.
    for d in [ca, cd].into_iter().flatten() {
        if let Some(m) = d.at(90.0) {
            lines.push(Line {
                what: format!("z at θc = 90° (loosest), {}", label(d.model())),
                paper: "close to 2 (chains)".into(),
                measured: st(&m.z, 3),
                comment: String::new(),
            });
        }
    }
    match (ca_cd, cd) {
        (Some(ca), Some(cd)) => {
            let p1 = points(&ca.groups);
            let p2 = points(&cd.groups);
            let pairs = common(&p1, &p2);
            let n = pairs.iter().filter(|(x, _)| x.theta_c > 0.0).count();
            let zl = pairs
                .iter()
                .filter(|(x, y)| x.theta_c > 0.0 && y.z > x.z)
                .count();
            let al = pairs
                .iter()
                .filter(|(x, y)| x.theta_c > 0.0 && y.a < x.a)
                .count();
            lines.push(Line {
                what: "z(CD) > z(CA) at the same θc > 0".into(),
                paper: "systematically, except θc = 0".into(),
                measured: format!("at {zl} of {n} angles"),
                comment: String::new(),
            });
            lines.push(Line {
                what: "a(CD) < a(CA) at the same θc > 0".into(),
                paper: "systematically below".into(),
                measured: format!("at {al} of {n} angles"),
                comment: String::new(),
            });
            let zmax = p2.iter().map(|p| p.z).fold(f64::NAN, f64::max);
            lines.push(Line {
                what: "largest mean z of CD packings".into(),
                paper: "z > 4 only in CA packings".into(),
                measured: format!("{zmax:.3}"),
                comment: String::new(),
            });
        }
        _ => {
            lines.push(missing(
                "z(CD) > z(CA) at the same θc > 0",
                "systematically",
            ));
            lines.push(missing(
                "a(CD) < a(CA) at the same θc > 0",
                "systematically",
            ));
            lines.push(missing("largest mean z of CD packings", "z > 4 only in CA"));
        }
    }
    if let Some(d) = cd {
        if let Some((m, zf)) = d.at(90.0).and_then(|m| Some((m, extra(d, m, "z_force")?))) {
            lines.push(Line {
                what: "z at θc = 90°, CD, force-bearing contacts (z_force)".into(),
                paper: "close to 2 (chains)".into(),
                measured: st(zf, 3),
                comment: format!(
                    "geometric z {}: the paper's CD z counts force-bearing contacts (N > {:e} \
                     disk weights here)",
                    st(&m.z, 3),
                    crate::cd::FORCE_BEARING
                ),
            });
        }
        let pts: Vec<(f64, Stat)> = d
            .means
            .iter()
            .filter_map(|m| Some((m.rho.mean, *extra(d, m, "z_force")?)))
            .collect();
        let (measured, comment) = match interp_se(&pts, 0.8) {
            Some((v, se)) => (pm(v, se, 3), delta(v, se, 4.0, 3)),
            None => (
                "not reached".into(),
                format!(
                    "no CD angle on both sides of ρ = 0.8 (densest CD mean ρ {:.3})",
                    d.means.iter().map(|m| m.rho.mean).fold(f64::NAN, f64::max)
                ),
            ),
        };
        lines.push(Line {
            what: "z_force at ρ = 0.8, CD (force-bearing, interpolated)".into(),
            paper: "≈ 4".into(),
            measured,
            comment,
        });
    }
    for (name, d) in [("CA", ca), ("CD", cd)] {
        let Some(d) = d else {
            lines.push(missing(&format!("z at ρ = 0.8, {name}"), "≈ 4"));
            continue;
        };
        let e = Estimate::of(&d.groups, b, seed, 310, |p| {
            interp(&curve_rho(p, |q| q.z), 0.8)
        });
        lines.push(Line {
            what: format!("z at ρ = 0.8, {name} (interpolated)"),
            paper: "≈ 4".into(),
            measured: est(&e, 3),
            comment: e.value.map_or(String::new(), |v| delta(v, e.se, 4.0, 3)),
        });
    }

    // --- Anisotropy and principal direction.
    for (name, d) in [("CA", ca), ("CD", cd)] {
        let Some(d) = d else {
            lines.push(missing(&format!("a at θc = 90°, {name}"), "2/3"));
            lines.push(missing(&format!("θf at θc = 90°, {name}"), "≈ 32°"));
            continue;
        };
        if let Some(m) = d.at(90.0) {
            lines.push(Line {
                what: format!("a at θc = 90°, {name}"),
                paper: "2/3 (from p(θ) = cos θ / 2)".into(),
                measured: st(&m.a, 3),
                comment: format!(
                    "{}In a bed the steep sides of a disk are shadowed by its neighbours, so \
                     steep landings are rarer than cos θ / 2 says; the large-bed value is \
                     a ≈ 0.74, {MODEL_MD}.",
                    dot(delta(m.a.mean, m.a.se, 2.0 / 3.0, 3))
                ),
            });
            lines.push(Line {
                what: format!("θf at θc = 90°, {name}"),
                paper: "≈ 32° (0.5 atan 2 = 31.72°)".into(),
                measured: format!("{}°", st(&m.theta_f, 2)),
                comment: format!(
                    "{}The same shadowing: ≈ 30.3° in large beds, {MODEL_MD}.",
                    dot(delta(m.theta_f.mean, m.theta_f.se, 31.7175, 2))
                ),
            });
        }
        if let Some(m) = d.at(0.0) {
            lines.push(Line {
                what: format!("a at θc = 0°, {name}"),
                paper: "very close to zero".into(),
                measured: st(&m.a, 3),
                comment: String::new(),
            });
            lines.push(Line {
                what: format!("θf at θc = 0°, {name}"),
                paper: "45°".into(),
                measured: format!("{}°", st(&m.theta_f, 2)),
                comment: delta(m.theta_f.mean, m.theta_f.se, 45.0, 2),
            });
        }
        let arg = Estimate::of(&d.groups, b, seed, 320, |p| {
            arg_extreme(&curve(p, |q| q.a), false).map(|x| x.0)
        });
        lines.push(Line {
            what: format!("θc of the largest anisotropy, {name}"),
            paper: if name == "CA" { "≈ 50°" } else { "90°" }.into(),
            measured: format!("{}° (θc grid)", est(&arg, 1)),
            comment: String::new(),
        });
    }
    if let Some(ca) = ca {
        let arg = Estimate::of(&ca.groups, b, seed, 330, |p| {
            arg_extreme(&curve(p, |q| q.theta_f), true).map(|x| x.0)
        });
        let val = Estimate::of(&ca.groups, b, seed, 331, |p| {
            arg_extreme(&curve(p, |q| q.theta_f), true).map(|x| x.1)
        });
        lines.push(Line {
            what: "minimum of θf(θc), CA: value".into(),
            paper: "≈ 28°".into(),
            measured: format!("{}°", est(&val, 2)),
            comment: val.value.map_or(String::new(), |v| {
                dot(delta(v, val.se, 28.0, 2))
                    + "Same shape as the paper's Fig. 10 (45° at θc = 0, a minimum, then a \
                       rise towards the ballistic value), deeper and a few degrees later; not \
                       explained here (docs/paper.md, \"Differences\")."
            }),
        });
        lines.push(Line {
            what: "minimum of θf(θc), CA: where".into(),
            paper: "θc ≈ 30°".into(),
            measured: format!("θc = {}° (θc grid)", est(&arg, 1)),
            comment: arg
                .value
                .map_or(String::new(), |v| delta(v, arg.se, 30.0, 1)),
        });
    }
    if let Some(ca) = ca {
        let e = Estimate::of(&ca.groups, b, seed, 332, |p| {
            arg_extreme(&curve_rho(p, |q| q.theta_f), true).map(|x| x.0)
        });
        lines.push(Line {
            what: "ρ of the minimum of θf(ρ), CA".into(),
            paper: "≈ 0.6 (Fig. 13)".into(),
            measured: est(&e, 3),
            comment: e.value.map_or(String::new(), |v| delta(v, e.se, 0.6, 3)),
        });
        let e = Estimate::of(&ca.groups, b, seed, 333, |p| {
            arg_extreme(&curve_rho(p, |q| q.a), false).map(|x| x.0)
        });
        lines.push(Line {
            what: "ρ of the largest anisotropy a(ρ), CA".into(),
            paper: "a peak in the loosest CA packings (Fig. 12)".into(),
            measured: est(&e, 3),
            comment: String::new(),
        });
    }
    match (ca_cd, cd) {
        (Some(ca), Some(cd)) => {
            for t in [0.0, 90.0] {
                if let (Some(x), Some(y)) = (ca.at(t), cd.at(t)) {
                    lines.push(Line {
                        what: format!("θf(CD) − θf(CA) at θc = {t}°"),
                        paper: "the same direction".into(),
                        measured: format!(
                            "{}°",
                            pm(
                                y.theta_f.mean - x.theta_f.mean,
                                (y.theta_f.se.powi(2) + x.theta_f.se.powi(2)).sqrt(),
                                2
                            )
                        ),
                        comment: String::new(),
                    });
                }
            }
        }
        _ => lines.push(missing("θf(CD) − θf(CA) at θc = 0° and 90°", "the same")),
    }

    // --- Regimes.
    for (name, d) in [("CA", ca), ("CD", cd)] {
        for (i, t) in TRANSITIONS.iter().enumerate() {
            let what = format!("regime boundary {}, {name}", t.label());
            match d {
                Some(d) => {
                    let e = &d.transitions[i];
                    lines.push(Line {
                        what,
                        paper: format!("≈ {}", t.paper()),
                        measured: format!("ρ = {}", est(e, 3)),
                        comment: e.value.map_or(String::new(), |v| {
                            dot(delta(v, e.se, t.paper(), 3))
                                + "The paper's boundaries are \"approximate values\"; σ is the \
                                   bootstrap over runs and leaves out the interpolation between \
                                   the sweep's angles."
                        }),
                    });
                }
                None => lines.push(missing(&what, &format!("≈ {}", t.paper()))),
            }
        }
        match d {
            Some(d) => {
                let tv = d.transition_values();
                let pts = points(&d.groups);
                let mut cells = Vec::new();
                for r in ['a', 'b', 'c', 'd'] {
                    let inr: Vec<&Point> = pts
                        .iter()
                        .filter(|p| p.rho.is_finite() && regimes::regime_of(p.rho, &tv) == r)
                        .collect();
                    if inr.is_empty() {
                        cells.push(format!("({r}) no angle"));
                        continue;
                    }
                    let mut count = [0usize; 8];
                    for p in &inr {
                        count[regimes::dominant(p)] += 1;
                    }
                    let q = (0..8).max_by_key(|&q| count[q]).unwrap_or(0);
                    let zmin = inr.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
                    if r == 'd' {
                        cells.push(format!(
                            "(d) P{q} at {}/{} angles, z ≥ {zmin:.2}",
                            count[q],
                            inr.len()
                        ));
                    } else {
                        cells.push(format!("({r}) P{q} at {}/{} angles", count[q], inr.len()));
                    }
                }
                lines.push(Line {
                    what: format!("largest P_q in each regime, {name}"),
                    paper: "(a) P2, (b) P3, (c) P4, (d) z > 4".into(),
                    measured: cells.join("; "),
                    comment: "regimes from this table's boundaries".into(),
                });
            }
            None => lines.push(missing(
                &format!("largest P_q in each regime, {name}"),
                "(a) P2, (b) P3, (c) P4, (d) z > 4",
            )),
        }
        match d {
            Some(d) => {
                let e = Estimate::of(&d.groups, b, seed, 340, |p| {
                    arg_extreme(&curve_rho(p, |q| q.p[3]), false).map(|x| x.0)
                });
                lines.push(Line {
                    what: format!("ρ of the largest P3, {name}"),
                    paper: "≈ 0.7".into(),
                    measured: est(&e, 3),
                    comment: e.value.map_or(String::new(), |v| delta(v, e.se, 0.7, 3)),
                });
                for (q, paper) in [(5usize, 0.7), (6usize, 0.8)] {
                    let e = Estimate::of(&d.groups, b, seed, 350 + q as u64, |p| {
                        let mut v: Vec<(f64, f64)> =
                            p.iter().map(|x| (x.rho, x.p[q] - 0.1)).collect();
                        v.sort_by(|a, b| a.0.total_cmp(&b.0));
                        let (x, y): (Vec<f64>, Vec<f64>) = v.into_iter().unzip();
                        regimes::first_up_crossing(&x, &y)
                    });
                    lines.push(Line {
                        what: format!("ρ where P{q} starts to grow (first exceeds 0.1), {name}"),
                        paper: format!("≈ {paper}"),
                        measured: est(&e, 3),
                        comment: "threshold 0.1 is granbed's reading of \"significantly\"".into(),
                    });
                }
            }
            None => lines.push(missing(&format!("ρ of the largest P3, {name}"), "≈ 0.7")),
        }
    }
    match (ca_cd, cd) {
        (Some(ca), Some(cd)) => {
            let p1 = points(&ca.groups);
            let p2 = points(&cd.groups);
            let zca = curve_rho(&p1, |q| q.z);
            let diffs: Vec<f64> = p2
                .iter()
                .filter(|p| p.rho < 0.6)
                .filter_map(|p| interp(&zca, p.rho).map(|z| (p.z - z).abs()))
                .collect();
            lines.push(Line {
                what: "|z(CD) − z(CA)| at the same ρ < 0.6".into(),
                paper: "the two curves almost collapse".into(),
                measured: format!(
                    "at most {:.3} ({} CD angles)",
                    diffs.iter().copied().fold(f64::NAN, f64::max),
                    diffs.len()
                ),
                comment: String::new(),
            });
        }
        _ => lines.push(missing(
            "|z(CD) − z(CA)| at the same ρ < 0.6",
            "almost collapse",
        )),
    }

    // --- Fig. 5 and the bed height.
    let f5: Vec<String> = ["ca", "ca-relax", "cd"]
        .iter()
        .map(|n| match a.fig5_named(n) {
            Some(p) => format!(
                "({}) {} {:.3}",
                ["a", "b", "c"][match p.method {
                    super::beds::Method::Ca => 0,
                    super::beds::Method::CaRelax => 1,
                    super::beds::Method::Cd => 2,
                }],
                p.method.label(),
                p.metrics.rho
            ),
            None => format!("{n}: —"),
        })
        .collect();
    lines.push(Line {
        what: format!(
            "Fig. 5 bed (θc = {}°, {} disks): ρ of (a) CA, (b) CA relaxed, (c) CD",
            a.cfg.fig5.theta_c, a.cfg.fig5.particles
        ),
        paper: "(a) < (b) < (c)".into(),
        measured: f5.join(", "),
        comment: {
            let r: Vec<f64> = a.fig5.iter().map(|p| p.metrics.rho).collect();
            let order = if r.len() == 3 && r[0] < r[1] && r[1] < r[2] {
                "holds"
            } else {
                "does not hold"
            };
            let cd: Vec<String> = std::iter::once(format!("(a) < (b) < (c) {order}; one bed each"))
                .chain(a.fig5.iter().filter(|p| p.has_forces).map(|p| {
                    format!(
                        "{}: {} CD steps, {} cap hits, {:.0} s",
                        p.method.label(),
                        p.steps,
                        p.cap_hits,
                        p.wall_s
                    )
                }))
                .collect();
            cd.join("; ")
        },
    });
    if let Some(ca) = ca {
        let h: Vec<f64> = ca.means.iter().map(|m| 2.0 * m.h_mean.mean).collect();
        lines.push(Line {
            what: format!(
                "system height (mean envelope) of {} disks, CA",
                ca.exp.particles
            ),
            paper: "H ≃ 60 r".into(),
            measured: format!(
                "{:.0} r to {:.0} r (dense to loose)",
                h.iter().copied().fold(f64::INFINITY, f64::min),
                h.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            ),
            comment: "the paper's H is for its CD beds; granbed's grows with the porosity".into(),
        });
    }

    // --- Assemble.
    let mut o = String::new();
    let _ = writeln!(o, "# granbed: the paper's study reproduced\n");
    let _ = writeln!(
        o,
        "Bratberg, Radjai & Hansen, \"Dynamic rearrangements and packing regimes in randomly \
         deposited two-dimensional granular beds\". Generated by `granbed paper` from the CSV \
         files in this folder; every measured number below is computed from them.\n"
    );
    let _ = writeln!(o, "## Study\n");
    let _ = writeln!(
        o,
        "Size: **{}**{}. {wall}\n",
        a.cfg.size.name(),
        match a.cfg.size {
            Size::Full => " (the paper's)",
            Size::Default => " (`granbed paper`; `--full` is the paper's size)",
            Size::Tiny => " (test size, not for conclusions)",
        }
    );
    let _ = writeln!(o, "| model | θc | runs per angle | disks | width | seeds |");
    let _ = writeln!(o, "| --- | --- | --- | --- | --- | --- |");
    for d in &a.methods {
        let e = &d.exp;
        let _ = writeln!(
            o,
            "| {} | {} angles, {}..{}° | {} | {} | {} d, periodic, contiguous base | {}..{} |",
            label(e.model),
            e.thetas.len(),
            e.thetas.first().copied().unwrap_or(f64::NAN),
            e.thetas.last().copied().unwrap_or(f64::NAN),
            e.runs,
            e.particles,
            e.width,
            e.seed,
            e.seed + e.runs as u64 - 1
        );
    }
    for (n, l) in super::analysis::PAPER_MODELS {
        if a.named(n).is_none() {
            let _ = writeln!(o, "| {l} | — | — | — | — | {CD_MISSING} |");
        }
    }
    let (f5, f9) = (&a.cfg.fig5, &a.cfg.fig9);
    let _ = writeln!(
        o,
        "\nWhat each figure is made of: Figs. 2, 6-8 and 10-15 from the sweeps above (every \
         label carries its disk count when the sweeps differ in size); the single beds below.\n"
    );
    let _ = writeln!(
        o,
        "| figure | bed | θc | disks | width | seed | the paper's |"
    );
    let _ = writeln!(o, "| --- | --- | --- | --- | --- | --- | --- |");
    let _ = writeln!(
        o,
        "| Fig. 5 (a), (b), (c) | CA; CA relaxed by CD; CD deposition of the same drop sequence | \
         {}° | {} | {} d | {} | 500 disks at θc = 40° |",
        f5.theta_c, f5.particles, f5.width, f5.seed
    );
    let _ = writeln!(
        o,
        "| Fig. 9 | CD deposition | {}° | {} | {} d | {} | a CD bed at θc = 0 (its CD beds: \
         1000 disks) |",
        f9.theta_c, f9.particles, f9.width, f9.seed
    );
    if a.named("cd").is_none() || a.named("ca-relax").is_none() {
        let _ = writeln!(
            o,
            "\n**{CD_MISSING}** as a sweep: the CLI has no `--model cd` / `--model ca-relax` \
             (`Model::Cd`, `Model::CaRelax`) yet, so every line below that needs a CD sweep says \
             so. The picture beds of Fig. 5 (b), (c) and Fig. 9 are CD beds all the same, made \
             with the kernel's contact dynamics (`granbed::cd`, default `CdDef`: the paper's \
             Δt = 3 ms, g = 100 m/s², v_max = 0.3 m/s, no sliding, rolling friction μ_r = tan θc)."
        );
    }
    let _ = writeln!(
        o,
        "\nUncertainties: ± one standard error of a per-angle mean over its runs, or, for derived \
         quantities (crossings, extrema and their positions, interpolated values), ± one standard \
         deviation over {b} bootstrap resamples of the runs (seed {seed}). Δ = measured − paper, \
         with its distance in those σ. \"θc grid\": located on the sweep's angles.\n"
    );
    let _ = writeln!(o, "## Paper against granbed\n");
    let _ = writeln!(o, "| quantity | paper | granbed | comment |");
    let _ = writeln!(o, "| --- | --- | --- | --- |");
    for l in &lines {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} |",
            l.what.replace('|', "\\|"),
            l.paper.replace('|', "\\|"),
            l.measured.replace('|', "\\|"),
            l.comment.replace('|', "\\|")
        );
    }
    let _ = writeln!(o, "\n## Regime criteria\n");
    let _ = writeln!(
        o,
        "From the paper's Sec. V: (a)/(b) where P3 overtakes P2, (b)/(c) where P4 overtakes P3, \
         (c)/(d) where z crosses 4. Each is the first upward zero crossing, scanning from low ρ, \
         of P3 − P2, P4 − P3 and z − 4 over the per-angle means sorted by mean ρ, located by \
         linear interpolation between the two angles around it (`regimes.csv`).\n"
    );
    let _ = writeln!(o, "## Fig. 15: angles used\n");
    let _ = writeln!(o, "| target ρ | model | θc | mean ρ |");
    let _ = writeln!(o, "| --- | --- | --- | --- |");
    for t in super::figures::FIG15_RHO {
        for d in &a.methods {
            if let Some(m) = d.nearest_rho(t) {
                let _ = writeln!(
                    o,
                    "| {t} | {} | {}° | {} |",
                    label(d.model()),
                    m.theta_c,
                    st(&m.rho, 4)
                );
            }
        }
    }
    let _ = writeln!(o, "\n## Files\n");
    let _ = writeln!(o, "{}", files_table(a));
    o
}

fn files_table(a: &Analysis) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "| file | what |");
    let _ = writeln!(o, "| --- | --- |");
    for d in &a.methods {
        let n = &d.exp.tag;
        let _ = writeln!(
            o,
            "| runs_{n}.csv | one row per {} bed (model.rs columns) |",
            label(d.model())
        );
        let _ = writeln!(
            o,
            "| means_{n}.csv | per-θc means and standard errors (`x`, `x_se`) |"
        );
    }
    for (f, w) in [
        (
            "regimes.csv",
            "regime transitions per model, with bootstrap s.d.",
        ),
        ("fig09_histogram.csv", "the Fig. 9 histogram"),
        ("fig15_connectivity.csv", "the Fig. 15 bars"),
        (
            "fig05*.vtk",
            "the Fig. 5 beds for ParaView (legacy VTK, POLYDATA)",
        ),
        ("figNN_*.svg, .png", "the figures"),
    ] {
        let _ = writeln!(o, "| {f} | {w} |");
    }
    o
}

/// The measured regime transitions of one method, as CSV rows.
pub fn regime_rows(d: &MethodData) -> Vec<Vec<String>> {
    TRANSITIONS
        .iter()
        .zip(d.transitions.iter())
        .map(|(t, e)| {
            vec![
                d.exp.tag.clone(),
                d.model().name().to_string(),
                d.exp.particles.to_string(),
                t.label().to_string(),
                format!("{}", t.paper()),
                e.value.map_or("NaN".into(), |v| format!("{v}")),
                format!("{}", e.se),
                e.found.to_string(),
                e.of.to_string(),
            ]
        })
        .collect()
}

/// The CD limits θc = 0 and 90 against CA of the same size, and the solver's record.
fn cd_limits(lines: &mut Vec<Line>, ca: Option<&MethodData>, cd: Option<&MethodData>) {
    let (Some(ca), Some(cd)) = (ca, cd) else {
        return;
    };
    for (t, paper, why) in [
        (
            90.0,
            "Δρ negligible for θc > 80° (ρ_min as CA)",
            "At θc = 90° a disk sticks where it lands in both methods.",
        ),
        (
            0.0,
            "below the CA crystal: \"a dynamic method requires an exceptionally high precision \
             to reach a perfect triangular packing\"",
            "The paper's CD ρ at θc = 0 lies below CA's ρ_max.",
        ),
    ] {
        let (Some(x), Some(y)) = (ca.at(t), cd.at(t)) else {
            continue;
        };
        let se = (x.rho.se.powi(2) + y.rho.se.powi(2)).sqrt();
        lines.push(Line {
            what: format!(
                "ρ at θc = {t}°, CD ({}) and ρ(CD) − ρ(CA)",
                if t == 0.0 { "ρ_max" } else { "ρ_min" }
            ),
            paper: paper.into(),
            measured: format!(
                "{}; Δρ = {}",
                st(&y.rho, 4),
                pm(y.rho.mean - x.rho.mean, se, 4)
            ),
            comment: why.into(),
        });
    }
    let tot = |col: &str| -> f64 {
        cd.groups
            .iter()
            .flatten()
            .map(|r| {
                cd.model()
                    .extra_columns()
                    .iter()
                    .position(|c| *c == col)
                    .and_then(|i| r.extra.get(i).copied())
                    .unwrap_or(f64::NAN)
            })
            .filter(|v| v.is_finite())
            .fold(0.0, |a, b| a + b)
    };
    let mx = |col: &str| -> f64 {
        cd.groups
            .iter()
            .flatten()
            .filter_map(|r| {
                let i = cd.model().extra_columns().iter().position(|c| *c == col)?;
                r.extra.get(i).copied()
            })
            .fold(f64::NAN, f64::max)
    };
    let beds = cd.groups.iter().map(|g| g.len()).sum::<usize>();
    lines.push(Line {
        what: format!("CD solver over the {beds} CD beds"),
        paper: "hard contacts; converged steps (not quantified)".into(),
        measured: format!(
            "{:.0} steps, {:.0} unconverged, {:.0} settle-cap hits, largest overlap {:.2e} d",
            tot("steps"),
            tot("unconverged_steps"),
            tot("settle_cap_hits"),
            mx("penetration_max")
        ),
        comment: "per bed in runs_cd.csv (`unconverged_steps`, `settle_cap_hits`, \
                  `penetration_max`); unconverged steps are applied with the best iterate \
                  (docs/cd.md)"
            .into(),
    });
}

/// The relaxation of the CA beds: the change of ρ and the displacements.
fn relax_rows(lines: &mut Vec<Line>, relax: Option<&MethodData>) {
    let Some(d) = relax else {
        return;
    };
    let dr: Vec<(f64, Stat)> = d
        .means
        .iter()
        .filter_map(|m| Some((m.theta_c, *extra(d, m, "drho")?)))
        .collect();
    let up = dr
        .iter()
        .filter(|(_, s)| s.mean > 2.0 * s.se.max(0.0) && s.mean > 0.0)
        .count();
    let inner = dr.iter().filter(|(t, _)| *t > 0.0 && *t < 90.0).count();
    let up_inner = dr
        .iter()
        .filter(|(t, s)| *t > 0.0 && *t < 90.0 && s.mean > 2.0 * s.se.max(0.0) && s.mean > 0.0)
        .count();
    lines.push(Line {
        what: "CD relaxation raises ρ of the CA bed (Δρ = ρ after − ρ before > 2 σ)".into(),
        paper: "unstable \"for nearly all values of the critical angle\"".into(),
        measured: format!(
            "at {up} of {} angles ({up_inner} of the {inner} with 0 < θc < 90°)",
            dr.len()
        ),
        comment: String::new(),
    });
    if let Some((t, s)) = dr
        .iter()
        .filter(|(_, s)| s.mean.is_finite())
        .max_by(|a, b| a.1.mean.total_cmp(&b.1.mean))
    {
        let disp = d
            .at(*t)
            .and_then(|m| Some((extra(d, m, "disp_mean")?, extra(d, m, "disp_max")?)));
        lines.push(Line {
            what: "largest mean Δρ of the relaxation, and where".into(),
            paper: "(a) → (b) smaller than (a) → (c) (Fig. 5)".into(),
            measured: format!(
                "Δρ = {} at θc = {t}° (θc grid){}",
                st(s, 4),
                disp.map_or(String::new(), |(m, x)| format!(
                    "; displacement mean {} d, largest {} d",
                    st(m, 3),
                    st(x, 3)
                ))
            ),
            comment: "compare with Δρ(CD − CA) above: the rearrangements of a relaxation are \
                      hindered in the bulk (the paper's Sec. IV.A)"
                .into(),
        });
    }
}
