// SPDX-License-Identifier: MIT OR Apache-2.0
//! Single beds for pictures (Fig. 5) and for the contact-angle distribution (Fig. 9): built by
//! any [`Model`], kept with their contacts, forces and velocities, drawn as SVG.
//!
//! Drawing: one diameter = [`PX_PER_D`] pixels; disks filled by their contact count q (the
//! geometric contacts of conventions.md, tolerance 1e-6, the same as z and P_q; base disks
//! grey); the contact network on top: for models with forces, a line between the two centres
//! of every force-bearing contact with its width proportional to the normal force (the largest
//! force drawn [`MAX_FORCE_WIDTH`] diameters wide), for models without (CA), a thin line of
//! constant width. Periodic beds: disks and lines crossing the seam are drawn at both sides and
//! clipped to [0, L].

use crate::error::CliError;
use crate::heap::{HeapBed, kernel_err};
use crate::model::{Model, RunSpec};
use granbed::Disk;
use granbed::metrics::{self, Metrics, MetricsDef};
use std::fmt::Write as _;

/// Pixels per diameter in the SVG.
pub const PX_PER_D: f64 = 20.0;
/// Width of the line of the largest normal force, diameters.
pub const MAX_FORCE_WIDTH: f64 = 0.45;
/// Width of a contact line without force (CA), diameters.
pub const CONTACT_WIDTH: f64 = 0.07;

/// One contact of a picture: upper disk i resting on lower disk j, unit normal j -> i.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PicContact {
    /// Upper disk.
    pub i: u32,
    /// Lower disk.
    pub j: u32,
    /// Unit normal x.
    pub nx: f64,
    /// Unit normal y.
    pub ny: f64,
    /// Normal force in units of one disk's weight (0 for a model without forces).
    pub normal_force: f64,
}

/// A bed with everything the pictures and the VTK file show.
#[derive(Clone, Debug, PartialEq)]
pub struct BedPicture {
    /// What was built.
    pub spec: RunSpec,
    /// Disks, base first, in deposition order.
    pub disks: Vec<Disk>,
    /// Fixed base disks (the first ones).
    pub base_count: usize,
    /// Velocity (vx, vy) and angular velocity of every disk (zeros for CA).
    pub velocity: Vec<[f64; 3]>,
    /// Geometric contact count of every disk (base disks: their contacts with deposited disks).
    pub contact_count: Vec<u32>,
    /// Contacts drawn: the geometric ones for CA, the force-bearing ones for a model with forces.
    pub contacts: Vec<PicContact>,
    /// Whether `normal_force` means anything.
    pub has_forces: bool,
    /// The kernel's metrics of the bed.
    pub metrics: Metrics,
}

fn counts(disks: usize, contacts: &[PicContact]) -> Vec<u32> {
    let mut q = vec![0u32; disks];
    for c in contacts {
        q[c.i as usize] += 1;
        q[c.j as usize] += 1;
    }
    q
}

/// The geometric contacts of a bed (conventions.md: every contact with a deposited disk).
fn geometric(bed: &granbed::BedRef<'_>) -> Vec<PicContact> {
    let mut v = Vec::new();
    metrics::for_each_contact(bed, MetricsDef::default().contact_tol, |c| {
        v.push(PicContact {
            i: c.i,
            j: c.j,
            nx: c.nx,
            ny: c.ny,
            normal_force: 0.0,
        })
    });
    v
}

/// Builds the bed of `spec` with its model.
pub fn build(spec: &RunSpec) -> Result<BedPicture, CliError> {
    match spec.model {
        Model::Ca => {
            let mut hb = HeapBed::new(&spec.def(), spec.particles)?;
            hb.deposit(spec.particles)?;
            let b = hb.bed();
            let metrics = metrics::measure(&b, &MetricsDef::default())
                .map_err(|e| kernel_err("metrics", e))?;
            let contacts = geometric(&b);
            let disks = b.disks().to_vec();
            Ok(BedPicture {
                spec: *spec,
                base_count: b.state().base_count(),
                velocity: vec![[0.0; 3]; disks.len()],
                contact_count: counts(disks.len(), &contacts),
                contacts,
                has_forces: false,
                metrics,
                disks,
            })
        }
    }
}

/// The histogram of contact directions of the bed of `spec` over (-90, 90] in `bins` bins
/// (`metrics::angle_histogram`), and the contact count.
pub fn angle_histogram(spec: &RunSpec, bins: usize) -> Result<(Vec<u64>, u64), CliError> {
    match spec.model {
        Model::Ca => {
            let mut hb = HeapBed::new(&spec.def(), spec.particles)?;
            hb.deposit(spec.particles)?;
            let mut h = vec![0u64; bins];
            let n = metrics::angle_histogram(&hb.bed(), MetricsDef::default().contact_tol, &mut h);
            Ok((h, n))
        }
    }
}

/// Fill colour of a disk with q contacts (viridis, q = 1..6; 0 light grey, 7+ black).
pub fn q_color(q: u32) -> &'static str {
    match q {
        0 => "#d9d9d9",
        1 => "#fde725",
        2 => "#7ad151",
        3 => "#22a884",
        4 => "#2a788e",
        5 => "#414487",
        6 => "#440154",
        _ => "#000000",
    }
}

/// The SVG picture of a bed; `title` above it. `force_scale`: the normal force drawn
/// [`MAX_FORCE_WIDTH`] wide (None: the bed's own largest force), so that panels share a scale.
pub fn bed_svg(pic: &BedPicture, title: &str, force_scale: Option<f64>) -> String {
    let s = PX_PER_D;
    let l = pic.spec.width;
    let top = pic
        .disks
        .iter()
        .map(|d| d.y + d.r)
        .fold(1.0f64, f64::max)
        .ceil()
        + 0.5;
    let bottom = -0.6;
    let (w_px, plot_h) = (l * s, (top - bottom) * s);
    let (head, foot, side) = (44.0, 58.0, 12.0);
    let (wt, ht) = (w_px + 2.0 * side, plot_h + head + foot);
    // Data (x, y) -> pixels.
    let px = |x: f64| side + x * s;
    let py = |y: f64| head + (top - y) * s;
    let mut o = String::new();
    let _ = writeln!(
        o,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{wt}" height="{ht}" viewBox="0 0 {wt} {ht}">"##
    );
    let _ = writeln!(o, r##"<rect width="{wt}" height="{ht}" fill="white"/>"##);
    let _ = writeln!(
        o,
        r##"<defs><clipPath id="bed"><rect x="{}" y="{head}" width="{w_px}" height="{plot_h}"/></clipPath></defs>"##,
        side
    );
    let _ = writeln!(
        o,
        r##"<text x="{}" y="22" font-family="sans-serif" font-size="16" text-anchor="middle">{}</text>"##,
        wt / 2.0,
        xml(title)
    );
    let m = &pic.metrics;
    let _ = writeln!(
        o,
        r##"<text x="{}" y="39" font-family="sans-serif" font-size="12" text-anchor="middle">θc = {}°, {} disks on {} base disks, seed {}: ρ = {:.3}, z = {:.2}, a = {:.2}</text>"##,
        wt / 2.0,
        pic.spec.theta_c,
        pic.disks.len() - pic.base_count,
        pic.base_count,
        pic.spec.seed,
        m.rho,
        m.z,
        m.anisotropy
    );
    let _ = writeln!(
        o,
        r##"<rect x="{side}" y="{head}" width="{w_px}" height="{plot_h}" fill="none" stroke="#999" stroke-width="0.8"/>"##
    );
    let _ = writeln!(o, r##"<g clip-path="url(#bed)">"##);
    let shifts = |x: f64, r: f64| {
        let mut v = vec![0.0];
        if x - r < 0.0 {
            v.push(l);
        }
        if x + r > l {
            v.push(-l);
        }
        v
    };
    for (k, d) in pic.disks.iter().enumerate() {
        let (fill, stroke) = if k < pic.base_count {
            ("#9e9e9e", "#616161")
        } else {
            (q_color(pic.contact_count[k]), "#303030")
        };
        for dx in shifts(d.x, d.r) {
            let _ = writeln!(
                o,
                r##"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="{fill}" stroke="{stroke}" stroke-width="0.5"/>"##,
                px(d.x + dx),
                py(d.y),
                d.r * s
            );
        }
    }
    let fmax = force_scale
        .or_else(|| {
            pic.has_forces.then(|| {
                pic.contacts
                    .iter()
                    .map(|c| c.normal_force)
                    .fold(0.0, f64::max)
            })
        })
        .filter(|f| *f > 0.0);
    for c in &pic.contacts {
        let (di, dj) = (pic.disks[c.i as usize], pic.disks[c.j as usize]);
        // Lower centre and the upper one along the normal (minimum image across the seam).
        let dist = di.r + dj.r;
        let (x0, y0) = (dj.x, dj.y);
        let (x1, y1) = (dj.x + dist * c.nx, dj.y + dist * c.ny);
        let (width, color) = match (pic.has_forces, fmax) {
            (true, Some(f)) => {
                if c.normal_force <= 0.0 {
                    continue;
                }
                (MAX_FORCE_WIDTH * c.normal_force / f, "#d62728")
            }
            _ => (CONTACT_WIDTH, "#1a1a1a"),
        };
        let mut dxs = vec![0.0];
        if x1.min(x0) < 0.0 {
            dxs.push(l);
        }
        if x1.max(x0) > l {
            dxs.push(-l);
        }
        for dx in dxs {
            let _ = writeln!(
                o,
                r##"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{color}" stroke-width="{:.3}" stroke-linecap="round"/>"##,
                px(x0 + dx),
                py(y0),
                px(x1 + dx),
                py(y1),
                (width * s).max(0.3)
            );
        }
    }
    let _ = writeln!(o, "</g>");
    // Legend: contact counts, and what the lines are.
    let ly = head + plot_h + 22.0;
    let mut x = side + 4.0;
    let _ = writeln!(
        o,
        r##"<text x="{x}" y="{}" font-family="sans-serif" font-size="12">contacts q:</text>"##,
        ly + 4.0
    );
    x += 74.0;
    for q in 0..=6u32 {
        let _ = writeln!(
            o,
            r##"<circle cx="{}" cy="{ly}" r="7" fill="{}" stroke="#303030" stroke-width="0.5"/><text x="{}" y="{}" font-family="sans-serif" font-size="12">{q}</text>"##,
            x + 7.0,
            q_color(q),
            x + 17.0,
            ly + 4.0
        );
        x += 36.0;
    }
    let what = if pic.has_forces {
        match fmax {
            Some(f) => format!(
                "red lines: normal forces, width ∝ force ({:.3} d = {:.1} disk weights)",
                MAX_FORCE_WIDTH, f
            ),
            None => "no force-bearing contact".to_string(),
        }
    } else {
        "black lines: contacts (the CA model has no forces)".to_string()
    };
    let _ = writeln!(
        o,
        r##"<text x="{}" y="{}" font-family="sans-serif" font-size="12">{}</text>"##,
        x + 8.0,
        ly + 4.0,
        xml(&what)
    );
    let _ = writeln!(
        o,
        r##"<text x="{}" y="{}" font-family="sans-serif" font-size="11" fill="#555">grey: fixed base row; periodic in x (width {} d)</text>"##,
        side + 4.0,
        ly + 26.0,
        l
    );
    o.push_str("</svg>\n");
    o
}

/// Escapes text for XML.
pub fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
