// SPDX-License-Identifier: MIT OR Apache-2.0
//! Log–log charts of error against run time (one line per series), drawn with `plotters` into
//! SVG and rendered to PNG by the paper driver's `png::svg_to_png`.

use crate::error::CliError;
use crate::paper::plot::{colors, perr, svg};
use plotters::prelude::*;
use std::path::Path;

/// One curve: legend, colour, points (x, y); non-positive or non-finite points are skipped.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Legend text.
    pub name: String,
    /// Colour.
    pub color: RGBColor,
    /// Points.
    pub pts: Vec<(f64, f64)>,
    /// Dashed line (for a second quantity of the same series).
    pub dashed: bool,
}

/// The palette of the curves, in order (Okabe–Ito plus black).
pub const PALETTE: [RGBColor; 7] = [
    colors::BLUE,
    colors::VERMILION,
    colors::GREEN,
    colors::PURPLE,
    colors::SKY,
    RGBColor(230, 159, 0),
    RGBColor(0, 0, 0),
];

/// The `k`-th colour of [`PALETTE`].
pub fn color(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

fn decade_range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| x.is_finite() && *x > 0.0) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return (1e-3, 1.0);
    }
    let lo = 10f64.powf(lo.log10().floor());
    let mut hi = 10f64.powf(hi.log10().ceil());
    if hi <= lo {
        hi = lo * 10.0;
    }
    (lo, hi)
}

/// A log–log chart as an SVG document (720 × 480).
pub fn loglog_svg(
    title: &str,
    xlabel: &str,
    ylabel: &str,
    curves: &[Curve],
) -> Result<String, CliError> {
    let good = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite() && p.0 > 0.0 && p.1 > 0.0;
    let x = decade_range(curves.iter().flat_map(|c| c.pts.iter().map(|p| p.0)));
    let y = decade_range(
        curves
            .iter()
            .flat_map(|c| c.pts.iter().filter(good).map(|p| p.1)),
    );
    svg(720, 480, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 17))
            .margin(10)
            .x_label_area_size(42)
            .y_label_area_size(70)
            .build_cartesian_2d((x.0..x.1).log_scale(), (y.0..y.1).log_scale())
            .map_err(perr)?;
        chart
            .configure_mesh()
            .x_desc(xlabel)
            .y_desc(ylabel)
            .x_label_formatter(&|v: &f64| format!("{v:.0e}"))
            .y_label_formatter(&|v: &f64| format!("{v:.0e}"))
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(perr)?;
        for c in curves {
            let col = c.color;
            let pts: Vec<(f64, f64)> = c.pts.iter().filter(good).copied().collect();
            let style = col.stroke_width(2);
            if c.dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts.clone(), 6, 4, style))
                    .map_err(perr)?
                    .label(c.name.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 8, y)], col.stroke_width(2))
                    });
            } else {
                chart
                    .draw_series(LineSeries::new(pts.clone(), style))
                    .map_err(perr)?
                    .label(c.name.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                    });
            }
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, col.filled())))
                .map_err(perr)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 12))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(perr)?;
        Ok(())
    })
}

/// Writes `svg` to `<stem>.svg` and its PNG rendering (scale 1.5) to `<stem>.png` in `dir`.
pub fn write_figure(dir: &Path, stem: &str, svg: &str) -> Result<(), CliError> {
    let png = crate::paper::png::svg_to_png(svg, 1.5)?;
    write(&dir.join(format!("{stem}.svg")), svg.as_bytes())?;
    write(&dir.join(format!("{stem}.png")), &png)
}

/// Writes a file, creating its folder.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    if let Some(p) = path.parent() {
        std::fs::create_dir_all(p)
            .map_err(|e| CliError::runtime(format!("cannot create {}: {e}", p.display())))?;
    }
    std::fs::write(path, bytes)
        .map_err(|e| CliError::runtime(format!("cannot write {}: {e}", path.display())))
}
