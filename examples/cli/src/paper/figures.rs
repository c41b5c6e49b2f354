// SPDX-License-Identifier: MIT OR Apache-2.0
//! The paper's figures regenerated from the analysed data, each as SVG and PNG.
//!
//! | file | paper | what |
//! | --- | --- | --- |
//! | fig02_rho_theta_ca | Fig. 2 | rho(theta_c), CA |
//! | fig05a_ca, fig05b_ca-relax, fig05c_cd | Fig. 5 | one bed (theta_c = 40; 250 disks by default, the paper's 500 with `--full`) per model |
//! | fig06_rho_theta | Fig. 6 | rho(theta_c), every model |
//! | fig07_z_theta, fig08_a_theta, fig10_thetaf_theta | Figs. 7, 8, 10 | z, a, theta_f against theta_c |
//! | fig09_polar | Fig. 9 | polar diagram of p(theta), CD bed at theta_c = 0 (200 disks by default, 1000 with `--full`) |
//! | fig11_z_rho, fig12_a_rho, fig13_thetaf_rho | Figs. 11-13 | z, a, theta_f against rho |
//! | fig14_pq_rho | Fig. 14 | P_1..P_6 against rho (six panels) |
//! | fig15_connectivity | Fig. 15 | bar charts of P_q at rho = 0.5, 0.7, 0.8 |
//!
//! Every chart against rho carries the regime boundaries estimated from the data
//! ([`super::regimes`]): a dashed line per model at the estimate, a shaded band of ± one
//! bootstrap standard deviation, and the regime letters (a)-(d) from the first model (CA).
//! Error bars are ± one standard error of the per-angle mean (both directions against rho).

use super::analysis::{Analysis, CD_MISSING, MethodData, PAPER_MODELS, model_named};
use super::beds::bed_svg;
use super::plot::{self, BarChart, Label, Legend, Marker, Polar, Series, VMark, XyChart, colors};
use super::png::svg_to_png;
use super::stats::ThetaMean;
use crate::error::CliError;
use crate::model::Model;
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};

/// Colour of a sweep in every figure (a size-matched CA companion in sky blue).
pub fn color_of(d: &MethodData) -> RGBColor {
    if d.exp.is_main() {
        color(d.model())
    } else {
        colors::SKY
    }
}

/// Colour of a model in every figure.
pub fn color(m: Model) -> RGBColor {
    match m.name() {
        "ca" => colors::BLUE,
        "cd" => colors::VERMILION,
        "ca-relax" => colors::GREEN,
        _ => colors::PURPLE,
    }
}

/// Marker of a model in every figure.
pub fn marker(m: Model) -> Marker {
    match m.name() {
        "ca" => Marker::Circle,
        "cd" => Marker::Square,
        _ => Marker::Triangle,
    }
}

/// The target densities of Fig. 15.
pub const FIG15_RHO: [f64; 3] = [0.5, 0.7, 0.8];

/// Writes `name.svg` and `name.png` (at `scale` × the SVG's size) into `dir`; returns both paths.
pub fn save(dir: &Path, name: &str, svg: &str, scale: f32) -> Result<Vec<PathBuf>, CliError> {
    let s = dir.join(format!("{name}.svg"));
    let p = dir.join(format!("{name}.png"));
    std::fs::write(&s, svg).map_err(|e| CliError::runtime(format!("{}: {e}", s.display())))?;
    let png = svg_to_png(svg, scale)?;
    std::fs::write(&p, png).map_err(|e| CliError::runtime(format!("{}: {e}", p.display())))?;
    Ok(vec![s, p])
}

/// The models named in the paper's figure that this build lacks, as a title suffix.
fn missing(names: &[&str]) -> String {
    let lacking: Vec<&str> = names
        .iter()
        .filter(|n| model_named(n).is_none())
        .map(|n| {
            PAPER_MODELS
                .iter()
                .find(|(k, _)| k == n)
                .map_or(*n, |(_, l)| *l)
        })
        .collect();
    if lacking.is_empty() {
        String::new()
    } else {
        format!(" [{CD_MISSING}]")
    }
}

fn vs_theta(
    a: &Analysis,
    methods: &[&MethodData],
    f: impl Fn(&ThetaMean) -> (f64, f64),
) -> Vec<Series> {
    methods
        .iter()
        .map(|d| Series {
            name: a.label_of(d),
            color: color_of(d),
            marker: marker(d.model()),
            pts: d
                .means
                .iter()
                .map(|m| {
                    let (y, e) = f(m);
                    (m.theta_c, y, f64::NAN, e)
                })
                .collect(),
            line: true,
        })
        .collect()
}

fn vs_rho(
    a: &Analysis,
    methods: &[&MethodData],
    f: impl Fn(&ThetaMean) -> (f64, f64),
) -> Vec<Series> {
    methods
        .iter()
        .map(|d| {
            let mut pts: Vec<(f64, f64, f64, f64)> = d
                .means
                .iter()
                .map(|m| {
                    let (y, e) = f(m);
                    (m.rho.mean, y, m.rho.se, e)
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            Series {
                name: a.label_of(d),
                color: color_of(d),
                marker: marker(d.model()),
                pts,
                line: true,
            }
        })
        .collect()
}

/// The force-bearing coordination `z_force` of every CD sweep (the paper's CD z), against
/// theta_c (`vs_rho = false`) or rho, as extra series next to the geometric z.
fn z_force_series(a: &Analysis, vs_rho: bool) -> Vec<Series> {
    a.methods
        .iter()
        .filter(|d| d.exp.is_main() && d.model().is_cd())
        .filter_map(|d| {
            let mut pts: Vec<(f64, f64, f64, f64)> = d
                .means
                .iter()
                .filter_map(|m| {
                    let s = super::report::extra(d, m, "z_force")?;
                    Some(if vs_rho {
                        (m.rho.mean, s.mean, m.rho.se, s.se)
                    } else {
                        (m.theta_c, s.mean, f64::NAN, s.se)
                    })
                })
                .collect();
            if pts.is_empty() {
                return None;
            }
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            Some(Series {
                name: format!("{}: force-bearing contacts", a.label_of(d)),
                color: if d.model() == Model::Cd {
                    colors::PURPLE
                } else {
                    colors::GREY
                },
                marker: Marker::Triangle,
                pts,
                line: true,
            })
        })
        .collect()
}

/// The regime marks of every model, and the regime letters of the first.
fn regime_marks(a: &Analysis, y: (f64, f64)) -> (Vec<VMark>, Vec<Label>) {
    let mut marks = Vec::new();
    // The main sweeps of CA and CD (the paper's two methods); regimes.csv has every sweep.
    for d in a
        .methods
        .iter()
        .filter(|d| d.exp.is_main() && ["ca", "cd"].contains(&d.model().name()))
    {
        for t in &d.transitions {
            if let Some(x) = t.value {
                marks.push(VMark {
                    x,
                    dx: t.se,
                    color: color(d.model()),
                });
            }
        }
    }
    let mut labels = Vec::new();
    if let Some(d) = a.methods.first() {
        let t = d.transition_values();
        let mut edges = vec![0.3];
        edges.extend(t.iter().flatten().copied());
        edges.push(0.95);
        let letters = ['a', 'b', 'c', 'd'];
        for (k, w) in edges.windows(2).enumerate() {
            if k < letters.len() && w[1] - w[0] > 0.02 {
                labels.push(Label {
                    x: 0.5 * (w[0] + w[1]) - 0.012,
                    y: y.1 - (y.1 - y.0) * 0.035,
                    text: format!("({})", letters[k]),
                });
            }
        }
    }
    (marks, labels)
}

const RHO_AXIS: (f64, f64) = (0.3, 0.95);
/// The rho axis label of Figs. 11-13, which says what the vertical marks are.
const RHO_LABEL: &str =
    "ρ   (dashed: regime boundaries estimated from the data, shaded ± 1 s.d.; (a)-(d): CA regimes)";
const THETA_AXIS: (f64, f64) = (-2.0, 92.0);

/// Draws every figure into `dir`; returns the files written.
pub fn all(a: &Analysis, dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    let mut files = Vec::new();
    let ms: Vec<&MethodData> = a.methods.iter().collect();
    let ca: Vec<&MethodData> = a.named("ca").into_iter().collect();
    let rho = |m: &ThetaMean| (m.rho.mean, m.rho.se);
    let z = |m: &ThetaMean| (m.z.mean, m.z.se);
    let an = |m: &ThetaMean| (m.a.mean, m.a.se);
    let tf = |m: &ThetaMean| (m.theta_f.mean, m.theta_f.se);
    let size = a.cfg.size.name();
    let sc = a.cfg.png_scale;

    // Fig. 2 and 6.
    let refs = vec![
        (0.3568, "ρ_min = 0.3568 (Meakin)".to_string()),
        (0.906, "ρ_max = 0.906 (triangular)".to_string()),
    ];
    let c = XyChart {
        title: format!("Fig. 2: solid fraction vs critical angle, CA ({size})"),
        xlabel: "θc (degrees)".into(),
        ylabel: "ρ".into(),
        x: THETA_AXIS,
        y: (0.3, 0.95),
        series: vs_theta(a, &ca, rho),
        hlines: refs.clone(),
        ..Default::default()
    };
    files.extend(save(dir, "fig02_rho_theta_ca", &plot::xy_svg(&c)?, sc)?);
    let c = XyChart {
        title: format!(
            "Fig. 6: solid fraction vs θc{}",
            missing(&["cd", "ca-relax"])
        ),
        series: vs_theta(a, &ms, rho),
        ..c
    };
    files.extend(save(dir, "fig06_rho_theta", &plot::xy_svg(&c)?, sc)?);

    // Fig. 7, 8, 10.
    let all_y = |f: &dyn Fn(&ThetaMean) -> (f64, f64)| {
        plot::auto_range(
            a.methods
                .iter()
                .flat_map(|d| d.means.iter().map(|m| f(m).0)),
            0.08,
        )
    };
    let miss = missing(&["cd"]);
    let zf_theta = z_force_series(a, false);
    let zf_range = |r: (f64, f64), s: &[Series]| {
        s.iter()
            .flat_map(|x| x.pts.iter().map(|p| p.1))
            .filter(|v| v.is_finite())
            .fold(r, |(lo, hi), v| (lo.min(v - 0.1), hi.max(v + 0.1)))
    };
    let mut zs = vs_theta(a, &ms, z);
    zs.extend(zf_theta.iter().cloned());
    let c = XyChart {
        title: format!(
            "Fig. 7: coordination number vs θc (geometric contacts; CD also force-bearing){miss}"
        ),
        xlabel: "θc (degrees)".into(),
        ylabel: "z".into(),
        x: THETA_AXIS,
        y: zf_range(all_y(&z), &zf_theta),
        series: zs,
        hlines: vec![(4.0, "z = 4".into())],
        ..Default::default()
    };
    files.extend(save(dir, "fig07_z_theta", &plot::xy_svg(&c)?, sc)?);
    let (y0, y1) = all_y(&an);
    let c = XyChart {
        title: format!("Fig. 8: anisotropy vs θc{miss}"),
        xlabel: "θc (degrees)".into(),
        ylabel: "a".into(),
        x: THETA_AXIS,
        y: (y0.min(0.0), y1.max(0.72)),
        series: vs_theta(a, &ms, an),
        hlines: vec![(2.0 / 3.0, "a = 2/3 (p = cos θ / 2)".into())],
        // Lower right: the CA curve rises through the upper left.
        legend: Legend::LowerRight,
        ..Default::default()
    };
    files.extend(save(dir, "fig08_a_theta", &plot::xy_svg(&c)?, sc)?);
    let (y0, y1) = all_y(&tf);
    let thf90 = 0.5 * 2f64.atan().to_degrees();
    let c = XyChart {
        title: format!("Fig. 10: principal direction θf over [0, 90°] vs θc{miss}"),
        xlabel: "θc (degrees)".into(),
        ylabel: "θf (degrees)".into(),
        x: THETA_AXIS,
        y: (y0.min(thf90 - 1.0), y1.max(46.0)),
        series: vs_theta(a, &ms, tf),
        hlines: vec![(thf90, format!("θf = {thf90:.1}° (p = cos θ / 2)"))],
        ..Default::default()
    };
    files.extend(save(dir, "fig10_thetaf_theta", &plot::xy_svg(&c)?, sc)?);

    // Fig. 9.
    let (m9, h9) = &a.fig9;
    let nb = h9.geometric.len() as f64;
    let w = 180.0 / nb;
    let density = |h: &[u64], n: u64| -> Vec<(f64, f64)> {
        h.iter()
            .enumerate()
            .map(|(b, &c)| {
                (
                    -90.0 + (b as f64 + 0.5) * w,
                    c as f64 / (n as f64).max(1.0) / w.to_radians(),
                )
            })
            .collect()
    };
    let bins = density(&h9.geometric, h9.geometric_n);
    let n = &h9.geometric_n;
    let refc: Vec<(f64, f64)> = (-90..=90)
        .map(|t| (t as f64, 0.5 * (t as f64).to_radians().cos()))
        .collect();
    let mut reference = vec![(
        "cos θ / 2 (ballistic landing law)".into(),
        colors::GREY,
        refc,
    )];
    if h9.force_n > 0 {
        reference.push((
            format!("force-bearing contacts ({})", h9.force_n),
            colors::BLUE,
            density(&h9.force, h9.force_n),
        ));
    }
    let p = Polar {
        title: format!(
            "Fig. 9: p(θ), {} bed at θc = {}°",
            m9.label(),
            a.cfg.fig9.theta_c,
        ),
        bins,
        reference,
        name: format!("{}: geometric contacts ({}, {}° bins)", m9.label(), n, w),
        color: match m9 {
            super::beds::Method::Ca => colors::BLUE,
            super::beds::Method::CaRelax => colors::GREEN,
            super::beds::Method::Cd => colors::VERMILION,
        },
        note: format!(
            "{} disks, seed {}; radius = density per radian",
            a.cfg.fig9.particles, a.cfg.fig9.seed
        ),
    };
    files.extend(save(dir, "fig09_polar", &plot::polar_svg(&p)?, sc)?);

    // Fig. 11-13 with regimes.
    let miss = missing(&["cd"]);
    let xy_rho = |title: String, ylabel: &str, y: (f64, f64), series: Vec<Series>, hl| {
        let (vmarks, labels) = regime_marks(a, y);
        XyChart {
            title,
            xlabel: RHO_LABEL.into(),
            ylabel: ylabel.into(),
            x: RHO_AXIS,
            y,
            series,
            vmarks,
            labels,
            hlines: hl,
            legend: Legend::UpperRight,
        }
    };
    let zf_rho = z_force_series(a, true);
    let (y0, y1) = zf_range(all_y(&z), &zf_rho);
    let mut zs = vs_rho(a, &ms, z);
    zs.extend(zf_rho);
    let c = xy_rho(
        format!("Fig. 11: coordination number vs ρ (geometric; CD also force-bearing){miss}"),
        "z",
        (y0, y1 + 0.15 * (y1 - y0)),
        zs,
        vec![(4.0, "z = 4".into())],
    );
    let mut c = c;
    c.legend = Legend::UpperLeft;
    files.extend(save(dir, "fig11_z_rho", &plot::xy_svg(&c)?, sc)?);
    let (y0, y1) = all_y(&an);
    let mut c = xy_rho(
        format!("Fig. 12: anisotropy vs ρ{miss}"),
        "a",
        (y0.min(0.0), y1 + 0.15 * (y1 - y0)),
        vs_rho(a, &ms, an),
        vec![],
    );
    // Lower left: the CA curve runs through the top of the chart.
    c.legend = Legend::LowerLeft;
    files.extend(save(dir, "fig12_a_rho", &plot::xy_svg(&c)?, sc)?);
    let (y0, y1) = all_y(&tf);
    let mut c = xy_rho(
        format!("Fig. 13: principal direction θf vs ρ{miss}"),
        "θf (degrees)",
        (y0, y1 + 0.15 * (y1 - y0)),
        vs_rho(a, &ms, tf),
        vec![],
    );
    c.legend = Legend::UpperLeft;
    files.extend(save(dir, "fig13_thetaf_rho", &plot::xy_svg(&c)?, sc)?);

    // Fig. 14: P_1..P_6 against rho.
    let svg14 = plot::svg(1200, 760, |root| {
        use plotters::prelude::*;
        let (top, rest) = root.split_vertically(30);
        top.draw(&Text::new(
            format!("Fig. 14: connectivity P_q vs ρ (dashed: regime boundaries, ± 1 s.d.){miss}"),
            (12, 6),
            ("sans-serif", 18).into_font(),
        ))
        .map_err(plot::perr)?;
        let panels = rest.split_evenly((2, 3));
        for (k, area) in panels.iter().enumerate() {
            let q = k + 1;
            let f = move |m: &ThetaMean| (m.p[q].mean, m.p[q].se);
            let hi = a
                .methods
                .iter()
                .flat_map(|d| d.means.iter().map(|m| m.p[q].mean))
                .filter(|v| v.is_finite())
                .fold(0.0f64, f64::max);
            let y = (0.0, (hi * 1.2).max(0.05));
            let mut c = xy_rho(
                format!("P{q}"),
                &format!("P{q}"),
                y,
                vs_rho(a, &ms, f),
                vec![],
            );
            c.xlabel = "ρ".into();
            // One legend for the six panels, in P6, whose upper left is empty (P6 is zero
            // below rho = 0.7); legends in the other panels covered their data.
            c.legend = if q == 6 {
                Legend::UpperLeft
            } else {
                Legend::None
            };
            plot::draw_xy(area, &c, 13)?;
        }
        Ok(())
    })?;
    files.extend(save(dir, "fig14_pq_rho", &svg14, sc)?);

    // Fig. 15: connectivity diagrams.
    let svg15 = plot::svg(1260, 440, |root| {
        use plotters::prelude::*;
        let (top, rest) = root.split_vertically(30);
        top.draw(&Text::new(
            format!(
                "Fig. 15: connectivity diagrams at ρ ≈ 0.5, 0.7, 0.8 (θc whose mean ρ is nearest){miss}"
            ),
            (12, 6),
            ("sans-serif", 18).into_font(),
        ))
        .map_err(plot::perr)?;
        let panels = rest.split_evenly((1, 3));
        for (k, area) in panels.iter().enumerate() {
            let target = FIG15_RHO[k];
            let mut groups = Vec::new();
            let mut picks = Vec::new();
            for d in &a.methods {
                if let Some(m) = d.nearest_rho(target) {
                    groups.push((
                        format!("{} θc={}° ρ={:.3}", a.label_of(d), m.theta_c, m.rho.mean),
                        color_of(d),
                        (1..=6)
                            .map(|q| (m.p[q].mean, m.p[q].se))
                            .collect::<Vec<_>>(),
                    ));
                    picks.push(m.theta_c);
                }
            }
            let ymax = groups
                .iter()
                .flat_map(|g| g.2.iter().map(|v: &(f64, f64)| v.0))
                .fold(0.0f64, f64::max)
                * 1.45;
            let b = BarChart {
                title: format!("({}) ρ = {target}", ['a', 'b', 'c'][k]),
                xlabel: "q (contacts)".into(),
                ylabel: "P_q".into(),
                categories: (1..=6).map(|q| q.to_string()).collect(),
                groups,
                ymax: ymax.max(0.1),
            };
            plot::draw_bars(area, &b, 13)?;
        }
        Ok(())
    })?;
    files.extend(save(dir, "fig15_connectivity", &svg15, sc)?);

    // Fig. 5: one bed per model, the force scale shared by the panels.
    let fmax = a
        .fig5
        .iter()
        .filter(|p| p.has_forces)
        .flat_map(|p| p.contacts.iter().map(|c| c.normal_force))
        .fold(0.0f64, f64::max);
    let scale = (fmax > 0.0).then_some(fmax);
    for (letter, name) in [('a', "ca"), ('b', "ca-relax"), ('c', "cd")] {
        let what = match name {
            "ca" => "CA packing",
            "ca-relax" => "the CA packing (a) relaxed by CD",
            _ => "CD deposition of the same drop sequence",
        };
        let svg = match a.fig5_named(name) {
            Some(p) => bed_svg(p, &format!("Fig. 5({letter}): {what}"), scale),
            None => missing_panel(&format!("Fig. 5({letter}): {what}")),
        };
        files.extend(save(dir, &format!("fig05{letter}_{name}"), &svg, sc)?);
    }
    Ok(files)
}

/// A placeholder panel for a model this build lacks.
fn missing_panel(title: &str) -> String {
    format!(
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="640" height="200" viewBox="0 0 640 200">
<rect width="640" height="200" fill="white"/>
<text x="320" y="40" font-family="sans-serif" font-size="16" text-anchor="middle">{}</text>
<rect x="20" y="60" width="600" height="120" fill="#f4f4f4" stroke="#999"/>
<text x="320" y="126" font-family="sans-serif" font-size="16" text-anchor="middle">{}</text>
</svg>
"##,
        super::beds::xml(title),
        CD_MISSING
    )
}
