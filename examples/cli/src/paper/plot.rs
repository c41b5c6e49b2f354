// SPDX-License-Identifier: MIT OR Apache-2.0
//! Chart primitives of the figures, drawn with `plotters` into SVG strings: x-y charts with
//! error bars in both directions and regime marks, multi-panel grids, grouped bar charts and a
//! polar diagram.

use crate::error::CliError;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The drawing area type of every figure.
pub type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// A plotters error as a driver error.
pub fn perr<E: std::fmt::Debug>(e: E) -> CliError {
    CliError::runtime(format!("drawing a figure: {e:?}"))
}

/// Point markers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    /// Filled circle.
    Circle,
    /// Filled square.
    Square,
    /// Filled triangle.
    Triangle,
}

/// One data series: points (x, y) with standard errors (ex, ey; NaN = none).
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Colour.
    pub color: RGBColor,
    /// Marker.
    pub marker: Marker,
    /// (x, y, ex, ey).
    pub pts: Vec<(f64, f64, f64, f64)>,
    /// Join the points with a line.
    pub line: bool,
}

/// A vertical regime boundary: position, uncertainty (drawn as a shaded band) and colour.
#[derive(Clone, Debug, PartialEq)]
pub struct VMark {
    /// Position.
    pub x: f64,
    /// Half width of the shaded band (NaN = none).
    pub dx: f64,
    /// Colour.
    pub color: RGBColor,
}

/// A text at data coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// Position.
    pub x: f64,
    /// Position.
    pub y: f64,
    /// Text.
    pub text: String,
}

/// Everything an x-y chart shows.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct XyChart {
    /// Caption.
    pub title: String,
    /// x axis label.
    pub xlabel: String,
    /// y axis label.
    pub ylabel: String,
    /// x range.
    pub x: (f64, f64),
    /// y range.
    pub y: (f64, f64),
    /// Data.
    pub series: Vec<Series>,
    /// Vertical marks.
    pub vmarks: Vec<VMark>,
    /// Horizontal reference lines (y, legend text).
    pub hlines: Vec<(f64, String)>,
    /// Texts.
    pub labels: Vec<Label>,
    /// Where the legend goes.
    pub legend: Legend,
}

/// Where an x-y chart's legend goes: a corner of the plotting area, or nowhere (a panel of a
/// multi-panel figure whose legend is in another panel).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Legend {
    /// Upper right, below the regime letters if any.
    #[default]
    UpperRight,
    /// Upper left, below the regime letters if any.
    UpperLeft,
    /// Lower right.
    LowerRight,
    /// Lower left.
    LowerLeft,
    /// No legend.
    None,
}

/// The colours of the methods (colour-blind safe, Okabe-Ito).
pub mod colors {
    use plotters::style::RGBColor;
    /// CA.
    pub const BLUE: RGBColor = RGBColor(0, 114, 178);
    /// CD.
    pub const VERMILION: RGBColor = RGBColor(213, 94, 0);
    /// CA relaxed by CD.
    pub const GREEN: RGBColor = RGBColor(0, 158, 115);
    /// Reference lines.
    pub const GREY: RGBColor = RGBColor(110, 110, 110);
    /// A size-matched CA companion sweep.
    pub const SKY: RGBColor = RGBColor(86, 180, 233);
    /// Other.
    pub const PURPLE: RGBColor = RGBColor(204, 121, 167);
}

/// A range that holds every value of `v` with a margin (`lo`/`hi` clamp it when given).
pub fn auto_range(v: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-9 {
        return (lo - 0.5, hi + 0.5);
    }
    let m = (hi - lo) * pad;
    (lo - m, hi + m)
}

/// A new SVG figure of `w` × `h` pixels drawn by `f`.
pub fn svg(
    w: u32,
    h: u32,
    f: impl FnOnce(&Area) -> Result<(), CliError>,
) -> Result<String, CliError> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(perr)?;
        f(&root)?;
        root.present().map_err(perr)?;
    }
    Ok(s)
}

type Coords =
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>;

fn draw_marker<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Coords>,
    s: &Series,
) -> Result<(), CliError> {
    let c = s.color;
    let pts = s.pts.iter().filter(|p| p.0.is_finite() && p.1.is_finite());
    let name = s.name.clone();
    let line = move |x: i32, y: i32| PathElement::new(vec![(x, y), (x + 20, y)], c);
    match s.marker {
        Marker::Circle => {
            chart
                .draw_series(pts.map(|p| Circle::new((p.0, p.1), 3, c.filled())))
                .map_err(perr)?
                .label(name)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y)) + line(0, 0) + Circle::new((10, 0), 3, c.filled())
                });
        }
        Marker::Square => {
            chart
                .draw_series(pts.map(|p| {
                    EmptyElement::at((p.0, p.1)) + Rectangle::new([(-3, -3), (3, 3)], c.filled())
                }))
                .map_err(perr)?
                .label(name)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + line(0, 0)
                        + Rectangle::new([(7, -3), (13, 3)], c.filled())
                });
        }
        Marker::Triangle => {
            chart
                .draw_series(pts.map(|p| TriangleMarker::new((p.0, p.1), 4, c.filled())))
                .map_err(perr)?
                .label(name)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + line(0, 0)
                        + TriangleMarker::new((10, 0), 4, c.filled())
                });
        }
    }
    Ok(())
}

/// Draws an x-y chart into `area`.
pub fn draw_xy(area: &Area, c: &XyChart, font: u32) -> Result<(), CliError> {
    let mut chart = ChartBuilder::on(area)
        .caption(&c.title, ("sans-serif", font + 2))
        .margin(8)
        .x_label_area_size(font * 2 + 12)
        .y_label_area_size(font * 3 + 16)
        .build_cartesian_2d(c.x.0..c.x.1, c.y.0..c.y.1)
        .map_err(perr)?;
    chart
        .configure_mesh()
        .x_desc(&c.xlabel)
        .y_desc(&c.ylabel)
        .x_label_formatter(&|v: &f64| fmt_tick(*v))
        .y_label_formatter(&|v: &f64| fmt_tick(*v))
        .label_style(("sans-serif", font))
        .axis_desc_style(("sans-serif", font + 1))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(perr)?;
    let (y0, y1) = c.y;
    for m in &c.vmarks {
        if m.dx.is_finite() && m.dx > 0.0 {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(m.x - m.dx, y0), (m.x + m.dx, y1)],
                    m.color.mix(0.15).filled(),
                )))
                .map_err(perr)?;
        }
        chart
            .draw_series(DashedLineSeries::new(
                vec![(m.x, y0), (m.x, y1)],
                6,
                4,
                m.color.stroke_width(1),
            ))
            .map_err(perr)?;
    }
    for (y, name) in &c.hlines {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(c.x.0, *y), (c.x.1, *y)],
                3,
                3,
                colors::GREY.stroke_width(1),
            ))
            .map_err(perr)?
            .label(name.clone())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colors::GREY));
    }
    for s in &c.series {
        let col = s.color;
        let good: Vec<_> = s
            .pts
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .copied()
            .collect();
        if s.line {
            chart
                .draw_series(LineSeries::new(
                    good.iter().map(|p| (p.0, p.1)),
                    col.mix(0.6),
                ))
                .map_err(perr)?;
        }
        chart
            .draw_series(
                good.iter()
                    .filter(|p| p.3.is_finite() && p.3 > 0.0)
                    .map(|p| ErrorBar::new_vertical(p.0, p.1 - p.3, p.1, p.1 + p.3, col, 4)),
            )
            .map_err(perr)?;
        chart
            .draw_series(
                good.iter()
                    .filter(|p| p.2.is_finite() && p.2 > 0.0)
                    .map(|p| ErrorBar::new_horizontal(p.1, p.0 - p.2, p.0, p.0 + p.2, col, 4)),
            )
            .map_err(perr)?;
        draw_marker(&mut chart, s)?;
    }
    for l in &c.labels {
        chart
            .draw_series(std::iter::once(Text::new(
                l.text.clone(),
                (l.x, l.y),
                ("sans-serif", font).into_font().color(&BLACK),
            )))
            .map_err(perr)?;
    }
    if !c.series.is_empty() && c.legend != Legend::None {
        // Below the regime letters (drawn in the top 5 % of the plot).
        let (w, h) = chart.plotting_area().dim_in_pixel();
        let chars = c
            .series
            .iter()
            .map(|s| s.name.chars().count())
            .chain(c.hlines.iter().map(|h| h.1.chars().count()))
            .max()
            .unwrap_or(0) as f64;
        let lw = (chars * font as f64 * 0.6 + 48.0) as i32;
        let top = if c.labels.is_empty() {
            6
        } else {
            (h as f64 * 0.07) as i32 + 6
        };
        let pos = match c.legend {
            Legend::UpperLeft => SeriesLabelPosition::Coordinate(6, top),
            Legend::LowerRight => SeriesLabelPosition::LowerRight,
            Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
            _ => SeriesLabelPosition::Coordinate(w as i32 - lw - 6, top),
        };
        chart
            .configure_series_labels()
            .position(pos)
            .label_font(("sans-serif", font))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(perr)?;
    }
    Ok(())
}

/// One x-y chart as a whole SVG document.
pub fn xy_svg(c: &XyChart) -> Result<String, CliError> {
    svg(720, 480, |root| draw_xy(root, c, 15))
}

/// A named, coloured list of pairs: (legend, colour, (value, error) per category) for bars,
/// (legend, colour, (angle, density) points) for polar reference curves.
pub type BarGroup = (String, RGBColor, Vec<(f64, f64)>);

/// A grouped bar chart: categories 0..n on x, one bar per group per category.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct BarChart {
    /// Caption.
    pub title: String,
    /// x axis label.
    pub xlabel: String,
    /// y axis label.
    pub ylabel: String,
    /// Category labels.
    pub categories: Vec<String>,
    /// (legend, colour, value and standard error per category).
    pub groups: Vec<BarGroup>,
    /// y maximum.
    pub ymax: f64,
}

/// Draws a grouped bar chart into `area`.
pub fn draw_bars(area: &Area, b: &BarChart, font: u32) -> Result<(), CliError> {
    let n = b.categories.len();
    let mut chart = ChartBuilder::on(area)
        .caption(&b.title, ("sans-serif", font + 1))
        .margin(8)
        .x_label_area_size(font * 2 + 12)
        .y_label_area_size(font * 3 + 16)
        .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), 0f64..b.ymax)
        .map_err(perr)?;
    let cats = b.categories.clone();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n)
        .x_label_formatter(&move |x: &f64| {
            let k = x.round();
            if (x - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < cats.len() {
                cats[k as usize].clone()
            } else {
                String::new()
            }
        })
        .x_desc(&b.xlabel)
        .y_desc(&b.ylabel)
        .label_style(("sans-serif", font))
        .axis_desc_style(("sans-serif", font + 1))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(perr)?;
    let g = b.groups.len().max(1) as f64;
    let w = 0.8 / g;
    for (gi, (name, col, vals)) in b.groups.iter().enumerate() {
        let col = *col;
        let off = -0.4 + gi as f64 * w;
        chart
            .draw_series(vals.iter().enumerate().map(|(k, &(v, _))| {
                let x0 = k as f64 + off;
                Rectangle::new([(x0, 0.0), (x0 + w * 0.92, v.max(0.0))], col.filled())
            }))
            .map_err(perr)?
            .label(name.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], col.filled()));
        chart
            .draw_series(
                vals.iter()
                    .enumerate()
                    .filter(|(_, (_, e))| e.is_finite() && *e > 0.0)
                    .map(|(k, &(v, e))| {
                        let x = k as f64 + off + w * 0.46;
                        ErrorBar::new_vertical(x, v - e, v, v + e, BLACK, 3)
                    }),
            )
            .map_err(perr)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", font))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(perr)?;
    Ok(())
}

/// A polar diagram of a distribution over (-90, 90] degrees from the vertical.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Polar {
    /// Caption.
    pub title: String,
    /// Bin centres (degrees from the vertical) and densities.
    pub bins: Vec<(f64, f64)>,
    /// Reference curves (legend, colour, density as a function of the angle in degrees).
    pub reference: Vec<BarGroup>,
    /// Legend text of the data.
    pub name: String,
    /// Colour of the data.
    pub color: RGBColor,
    /// A note under the title.
    pub note: String,
}

/// Draws the polar diagram: radius = density, angle measured from the upward vertical,
/// positive towards +x; the point-symmetric half (a contact normal and its opposite) in a
/// lighter shade below.
pub fn polar_svg(p: &Polar) -> Result<String, CliError> {
    // The diagram in the upper 640 x 640 pixels, its legend and note in a strip below it (a
    // legend inside the diagram covered the lower lobes).
    let entries = 2 + p.reference.len();
    let strip = 16 + 20 * entries as u32 + 22;
    svg(640, 640 + strip, |whole| {
        let (root, below) = whole.split_vertically(640);
        let root = &root;
        let rmax_data = p
            .bins
            .iter()
            .map(|b| b.1)
            .chain(p.reference.iter().flat_map(|r| r.2.iter().map(|v| v.1)))
            .fold(0.0f64, f64::max)
            .max(1e-12);
        let step = nice_step(rmax_data / 4.0);
        let rmax = (rmax_data / step).ceil() * step;
        let lim = rmax * 1.18;
        let mut chart = ChartBuilder::on(root)
            .caption(&p.title, ("sans-serif", 17))
            .margin(14)
            .build_cartesian_2d(-lim..lim, -lim..lim)
            .map_err(perr)?;
        let to_xy = |deg: f64, r: f64| {
            let t = deg.to_radians();
            (r * t.sin(), r * t.cos())
        };
        // Circles of constant density and their values.
        let mut r = step;
        while r <= rmax + 1e-12 {
            chart
                .draw_series(LineSeries::new(
                    (0..=360).map(|k| to_xy(k as f64, r)),
                    RGBColor(200, 200, 200),
                ))
                .map_err(perr)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    fmt_tick(r),
                    to_xy(97.0, r),
                    ("sans-serif", 12).into_font().color(&colors::GREY),
                )))
                .map_err(perr)?;
            r += step;
        }
        // Spokes every 30 degrees with their angles.
        for k in -5..=6 {
            let deg = k as f64 * 30.0;
            chart
                .draw_series(LineSeries::new(
                    vec![(0.0, 0.0), to_xy(deg, rmax)],
                    RGBColor(215, 215, 215),
                ))
                .map_err(perr)?;
            if (-90..=90).contains(&(k * 30)) {
                let (x, y) = to_xy(deg, rmax * 1.09);
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{}°", k * 30),
                        (x - lim * 0.04, y + lim * 0.02),
                        ("sans-serif", 13).into_font().color(&BLACK),
                    )))
                    .map_err(perr)?;
            }
        }
        let close = |pts: Vec<(f64, f64)>| {
            let mut v = pts;
            if let Some(&f) = v.first() {
                v.push(f);
            }
            v
        };
        // The data: a closed polygon through the bin centres, and its mirror image.
        let outline: Vec<(f64, f64)> = p.bins.iter().map(|&(t, d)| to_xy(t, d)).collect();
        let mirror: Vec<(f64, f64)> = p.bins.iter().map(|&(t, d)| to_xy(t + 180.0, d)).collect();
        let mut full = outline.clone();
        full.extend(mirror.iter().copied());
        chart
            .draw_series(std::iter::once(Polygon::new(
                close(full),
                p.color.mix(0.12).filled(),
            )))
            .map_err(perr)?;
        let light = p.color.mix(0.35);
        chart
            .draw_series(LineSeries::new(close(mirror), light.stroke_width(1)))
            .map_err(perr)?;
        let col = p.color;
        chart
            .draw_series(LineSeries::new(outline.clone(), col.stroke_width(2)))
            .map_err(perr)?;
        chart
            .draw_series(outline.iter().map(|&q| Circle::new(q, 2, col.filled())))
            .map_err(perr)?;
        for (_, c, curve) in &p.reference {
            let c = *c;
            chart
                .draw_series(DashedLineSeries::new(
                    curve.iter().map(|&(t, d)| to_xy(t, d)).collect::<Vec<_>>(),
                    5,
                    4,
                    c.stroke_width(1),
                ))
                .map_err(perr)?;
        }
        // The legend: solid lines for the data, dashed for the reference curves.
        let mut rows: Vec<(String, RGBColor, u32, bool)> = vec![
            (p.name.clone(), col, 2, false),
            (
                "the same normals seen from the other disk (θ + 180°), shaded".to_string(),
                light_rgb(col),
                1,
                false,
            ),
        ];
        rows.extend(p.reference.iter().map(|(n, c, _)| (n.clone(), *c, 1, true)));
        for (k, (name, c, w, dashed)) in rows.iter().enumerate() {
            let y = 16 + 20 * k as i32;
            let style = c.stroke_width(*w);
            if *dashed {
                for x in (24..54).step_by(9) {
                    below
                        .draw(&PathElement::new(vec![(x, y), (x + 5, y)], style))
                        .map_err(perr)?;
                }
            } else {
                below
                    .draw(&PathElement::new(vec![(24, y), (54, y)], style))
                    .map_err(perr)?;
            }
            below
                .draw(&Text::new(
                    name.clone(),
                    (62, y - 7),
                    ("sans-serif", 13).into_font().color(&BLACK),
                ))
                .map_err(perr)?;
        }
        below
            .draw(&Text::new(
                p.note.clone(),
                (24, 16 + 20 * rows.len() as i32 - 4),
                ("sans-serif", 13).into_font().color(&colors::GREY),
            ))
            .map_err(perr)?;
        Ok(())
    })
}

/// `c` mixed with 65 % white (the shade of the mirrored half of a polar diagram).
fn light_rgb(c: RGBColor) -> RGBColor {
    let m = |v: u8| (v as f64 * 0.35 + 255.0 * 0.65).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

/// A round step near `x` (1, 2 or 5 times a power of ten).
pub fn nice_step(x: f64) -> f64 {
    let e = 10f64.powf(x.log10().floor());
    let m = x / e;
    let k = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    k * e
}

/// A tick label without trailing zeros (`10`, `0.35`, `-0.5`).
pub fn fmt_tick(v: f64) -> String {
    let s = format!("{v:.4}");
    let t = s.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" { "0".into() } else { t.to_string() }
}
