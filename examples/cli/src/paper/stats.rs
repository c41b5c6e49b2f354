// SPDX-License-Identifier: MIT OR Apache-2.0
//! Per-run data read back from the CSV files, means and standard errors per theta_c, and the
//! bootstrap over runs that gives derived quantities their uncertainty.
//!
//! Standard error: sample standard deviation (n - 1) over sqrt(n), [`crate::sweep::Stat`].
//! Bootstrap: at every angle, the runs are drawn with replacement (as many as there are), the
//! per-angle means recomputed, and the derived quantity computed again; its uncertainty is the
//! standard deviation of the resamples (Efron & Tibshirani, "An Introduction to the Bootstrap",
//! ch. 6). The draws come from the kernel's PCG stream ([`granbed::rng::Stream`]), so the
//! uncertainties are deterministic too.

use super::store::Record;
use crate::error::CliError;
use crate::model::Model;
use crate::sweep::Stat;
use granbed::rng::Stream;
use std::io::Write;

/// The quantities of one run that the analysis uses.
#[derive(Clone, Debug, PartialEq)]
pub struct RunData {
    /// Critical angle, degrees.
    pub theta_c: f64,
    /// Run index.
    pub run: u32,
    /// Solid fraction (NaN when the band was empty).
    pub rho: f64,
    /// Coordination number.
    pub z: f64,
    /// Fabric anisotropy.
    pub a: f64,
    /// Principal direction over [0, 90], degrees.
    pub theta_f: f64,
    /// Connectivity P_0..P_7.
    pub p: [f64; 8],
    /// Mean height of the top envelope, diameters.
    pub h_mean: f64,
    /// Wall seconds of the run.
    pub wall_s: f64,
    /// The model-specific columns, in [`Model::extra_columns`] order.
    pub extra: Vec<f64>,
}

impl RunData {
    /// Reads the analysis quantities of one CSV row of `model`.
    pub fn from_record(model: Model, r: &Record) -> RunData {
        let mut p = [0.0; 8];
        for (q, v) in p.iter_mut().enumerate() {
            *v = r.num(&format!("p{q}"));
        }
        RunData {
            theta_c: r.num("theta_c"),
            run: r.num("run") as u32,
            rho: r.num("rho"),
            z: r.num("z"),
            a: r.num("a"),
            theta_f: r.num("theta_f"),
            p,
            h_mean: r.num("h_mean"),
            wall_s: r.num("wall_s"),
            extra: model.extra_columns().iter().map(|c| r.num(c)).collect(),
        }
    }
}

/// Means and standard errors of one angle.
#[derive(Clone, Debug, PartialEq)]
pub struct ThetaMean {
    /// Critical angle, degrees.
    pub theta_c: f64,
    /// Runs at this angle.
    pub runs: usize,
    /// Solid fraction.
    pub rho: Stat,
    /// Coordination number.
    pub z: Stat,
    /// Anisotropy.
    pub a: Stat,
    /// Principal direction, degrees.
    pub theta_f: Stat,
    /// P_0..P_7.
    pub p: [Stat; 8],
    /// Mean envelope height.
    pub h_mean: Stat,
    /// Wall seconds per run.
    pub wall_s: Stat,
    /// Model-specific columns.
    pub extra: Vec<Stat>,
}

/// The runs grouped by angle (ascending), each group sorted by run index.
pub fn by_theta(rows: &[RunData]) -> Vec<Vec<RunData>> {
    let mut thetas: Vec<f64> = rows.iter().map(|r| r.theta_c).collect();
    thetas.sort_by(f64::total_cmp);
    thetas.dedup();
    thetas
        .iter()
        .map(|&t| {
            let mut g: Vec<RunData> = rows.iter().filter(|r| r.theta_c == t).cloned().collect();
            g.sort_by_key(|r| r.run);
            g
        })
        .collect()
}

/// Means of one group of runs (all at one angle).
pub fn mean_of(group: &[RunData]) -> ThetaMean {
    let st = |g: &dyn Fn(&RunData) -> f64| Stat::of(group.iter().map(g));
    let n_extra = group.first().map_or(0, |r| r.extra.len());
    ThetaMean {
        theta_c: group.first().map_or(f64::NAN, |r| r.theta_c),
        runs: group.len(),
        rho: st(&|r| r.rho),
        z: st(&|r| r.z),
        a: st(&|r| r.a),
        theta_f: st(&|r| r.theta_f),
        p: std::array::from_fn(|q| st(&|r| r.p[q])),
        h_mean: st(&|r| r.h_mean),
        wall_s: st(&|r| r.wall_s),
        extra: (0..n_extra).map(|i| st(&|r| r.extra[i])).collect(),
    }
}

/// Means per angle, ascending in theta_c.
pub fn means(groups: &[Vec<RunData>]) -> Vec<ThetaMean> {
    groups.iter().map(|g| mean_of(g)).collect()
}

/// The mean of the finite values only (NaN if none): a per-angle mean inside a resample.
fn finite_mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v
        .filter(|x| x.is_finite())
        .fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// One bootstrap resample of the per-angle means: for every group, as many runs drawn with
/// replacement; the means of rho, z, a, theta_f and P_q (light version of [`ThetaMean`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Critical angle.
    pub theta_c: f64,
    /// Mean solid fraction.
    pub rho: f64,
    /// Mean coordination number.
    pub z: f64,
    /// Mean anisotropy.
    pub a: f64,
    /// Mean principal direction.
    pub theta_f: f64,
    /// Mean P_q.
    pub p: [f64; 8],
}

/// The per-angle means as [`Point`]s (no resampling).
pub fn points(groups: &[Vec<RunData>]) -> Vec<Point> {
    groups.iter().map(|g| point_of(g.iter())).collect()
}

fn point_of<'a>(g: impl Iterator<Item = &'a RunData> + Clone) -> Point {
    Point {
        theta_c: g.clone().next().map_or(f64::NAN, |r| r.theta_c),
        rho: finite_mean(g.clone().map(|r| r.rho)),
        z: finite_mean(g.clone().map(|r| r.z)),
        a: finite_mean(g.clone().map(|r| r.a)),
        theta_f: finite_mean(g.clone().map(|r| r.theta_f)),
        p: std::array::from_fn(|q| finite_mean(g.clone().map(|r| r.p[q]))),
    }
}

/// A resampler: bootstrap resamples of the per-angle means.
pub struct Bootstrap {
    rng: Stream,
}

impl Bootstrap {
    /// A resampler with its own stream (`seed`, stream id `id`).
    pub fn new(seed: u64, id: u64) -> Bootstrap {
        Bootstrap {
            rng: Stream::new(seed, id),
        }
    }

    /// One resample of every group.
    pub fn resample(&mut self, groups: &[Vec<RunData>]) -> Vec<Point> {
        groups
            .iter()
            .map(|g| {
                let n = g.len();
                let pick: Vec<&RunData> = (0..n)
                    .map(|_| &g[((self.rng.next_u32() as u64 * n as u64) >> 32) as usize])
                    .collect();
                point_of(pick.iter().copied())
            })
            .collect()
    }
}

/// A derived quantity with its bootstrap uncertainty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The value on the data itself (None when it does not exist there, e.g. no crossing).
    pub value: Option<f64>,
    /// Standard deviation over the resamples where it exists (NaN with fewer than two).
    pub se: f64,
    /// Resamples where it exists.
    pub found: u32,
    /// Resamples drawn.
    pub of: u32,
}

impl Estimate {
    /// Computes `f` on the data and on `b` resamples.
    pub fn of(
        groups: &[Vec<RunData>],
        b: u32,
        seed: u64,
        id: u64,
        f: impl Fn(&[Point]) -> Option<f64>,
    ) -> Estimate {
        let value = f(&points(groups)).filter(|v| v.is_finite());
        let mut bs = Bootstrap::new(seed, id);
        let vals: Vec<f64> = (0..b)
            .filter_map(|_| f(&bs.resample(groups)))
            .filter(|v| v.is_finite())
            .collect();
        let st = Stat::of(vals.iter().copied());
        Estimate {
            value,
            se: if st.n > 1 {
                st.se * (st.n as f64).sqrt()
            } else {
                f64::NAN
            },
            found: vals.len() as u32,
            of: b,
        }
    }

    /// Computes `f` of two methods' data (each resampled on its own) on the data and on `b`
    /// resamples.
    pub fn of2(
        g1: &[Vec<RunData>],
        g2: &[Vec<RunData>],
        b: u32,
        seed: u64,
        id: u64,
        f: impl Fn(&[Point], &[Point]) -> Option<f64>,
    ) -> Estimate {
        let value = f(&points(g1), &points(g2)).filter(|v| v.is_finite());
        let mut bs = Bootstrap::new(seed, id);
        let vals: Vec<f64> = (0..b)
            .filter_map(|_| {
                let p1 = bs.resample(g1);
                let p2 = bs.resample(g2);
                f(&p1, &p2)
            })
            .filter(|v| v.is_finite())
            .collect();
        let st = Stat::of(vals.iter().copied());
        Estimate {
            value,
            se: if st.n > 1 {
                st.se * (st.n as f64).sqrt()
            } else {
                f64::NAN
            },
            found: vals.len() as u32,
            of: b,
        }
    }
}

/// Linear interpolation of y(x) at `x0` through points sorted by x (None outside their range).
pub fn interp(pts: &[(f64, f64)], x0: f64) -> Option<f64> {
    let mut v: Vec<(f64, f64)> = pts
        .iter()
        .copied()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v.windows(2).find_map(|w| {
        let ((xa, ya), (xb, yb)) = (w[0], w[1]);
        if xa <= x0 && x0 <= xb {
            if xb == xa {
                Some(0.5 * (ya + yb))
            } else {
                Some(ya + (yb - ya) * (x0 - xa) / (xb - xa))
            }
        } else {
            None
        }
    })
}

/// The x of the largest (or smallest, `min`) y.
pub fn arg_extreme(pts: &[(f64, f64)], min: bool) -> Option<(f64, f64)> {
    pts.iter()
        .copied()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .max_by(|a, b| {
            if min {
                b.1.total_cmp(&a.1)
            } else {
                a.1.total_cmp(&b.1)
            }
        })
}

/// The columns of a means file (for every quantity `x`: `x` = mean, `x_se` = standard error).
pub fn means_header(model: Model) -> Vec<String> {
    let mut h: Vec<String> = vec![
        "sweep".into(),
        "model".into(),
        "theta_c".into(),
        "runs".into(),
    ];
    let mut q = vec!["rho", "z", "a", "theta_f"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    q.extend((0..8).map(|i| format!("p{i}")));
    q.extend(["h_mean".to_string(), "wall_s".to_string()]);
    q.extend(model.extra_columns().iter().map(|s| s.to_string()));
    for x in q {
        h.push(format!("{x}_se"));
        h.insert(h.len() - 1, x);
    }
    h.push("rho_runs".into());
    h
}

/// Writes a means file of the sweep tagged `tag`: one row per angle, [`means_header`] columns.
pub fn write_means<W: Write>(
    w: W,
    tag: &str,
    model: Model,
    m: &[ThetaMean],
) -> Result<(), CliError> {
    let err = |e: csv::Error| CliError::runtime(format!("writing means: {e}"));
    let mut w = csv::Writer::from_writer(w);
    w.write_record(means_header(model)).map_err(err)?;
    for t in m {
        let mut r = vec![
            tag.to_string(),
            model.name().to_string(),
            format!("{}", t.theta_c),
            t.runs.to_string(),
        ];
        let mut push = |s: &Stat| {
            r.push(format!("{}", s.mean));
            r.push(format!("{}", s.se));
        };
        for s in [&t.rho, &t.z, &t.a, &t.theta_f] {
            push(s);
        }
        for s in &t.p {
            push(s);
        }
        push(&t.h_mean);
        push(&t.wall_s);
        for s in &t.extra {
            push(s);
        }
        r.push(t.rho.n.to_string());
        w.write_record(&r).map_err(err)?;
    }
    w.flush()
        .map_err(|e| CliError::runtime(format!("writing means: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(theta: f64, k: u32, rho: f64) -> RunData {
        RunData {
            theta_c: theta,
            run: k,
            rho,
            z: 2.0,
            a: 0.5,
            theta_f: 30.0,
            p: [0.0; 8],
            h_mean: 10.0,
            wall_s: 0.0,
            extra: vec![],
        }
    }

    #[test]
    fn bootstrap_of_the_mean_matches_the_standard_error() {
        // 200 runs at one angle: rho = k mod 10 / 10; the bootstrap sd of the mean must be
        // close to the analytic standard error.
        let g = vec![
            (0..200)
                .map(|k| run(10.0, k, (k % 10) as f64 / 10.0))
                .collect::<Vec<_>>(),
        ];
        let se = mean_of(&g[0]).rho.se;
        let e = Estimate::of(&g, 2000, 7, 99, |p| Some(p[0].rho));
        assert_eq!(e.value, Some(0.45));
        assert_eq!(e.found, 2000);
        assert!(
            (e.se / se - 1.0).abs() < 0.1,
            "bootstrap {} vs se {se}",
            e.se
        );
        // Deterministic.
        assert_eq!(e, Estimate::of(&g, 2000, 7, 99, |p| Some(p[0].rho)));
    }

    #[test]
    fn groups_are_sorted() {
        let rows = vec![run(5.0, 1, 0.5), run(0.0, 0, 0.9), run(5.0, 0, 0.4)];
        let g = by_theta(&rows);
        assert_eq!(g.len(), 2);
        assert_eq!((g[0][0].theta_c, g[1][0].run, g[1][1].run), (0.0, 0, 1));
        let m = means(&g);
        assert!((m[1].rho.mean - 0.45).abs() < 1e-15);
    }
}
