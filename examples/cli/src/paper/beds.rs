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

use super::config::PictureSpec;
use crate::cd::{self as cdm, HeapCd, Protocol, is_disk};
use crate::error::CliError;
use crate::heap::{HeapBed, kernel_err};
use granbed::cd::CdDef;
use granbed::metrics::{self, Metrics, MetricsDef};
use granbed::{BedDef, Disk};
use std::fmt::Write as _;
use std::time::Instant;

/// Pixels per diameter in the SVG.
pub const PX_PER_D: f64 = 20.0;
/// Width of the line of the largest normal force, diameters.
pub const MAX_FORCE_WIDTH: f64 = 0.45;
/// Width of a contact line without force (CA), diameters.
pub const CONTACT_WIDTH: f64 = 0.07;

/// How a picture bed is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// The critical-angle model.
    Ca,
    /// The CA bed relaxed by contact dynamics (`CdMut::relax`).
    CaRelax,
    /// Contact-dynamics deposition of the same drop sequence (`CdMut::deposit`).
    Cd,
}

impl Method {
    /// The three, in the order of the paper's Fig. 5 (a), (b), (c).
    pub const ALL: [Method; 3] = [Method::Ca, Method::CaRelax, Method::Cd];

    /// File-name form (the `--model` names of the CLI).
    pub fn name(self) -> &'static str {
        match self {
            Method::Ca => "ca",
            Method::CaRelax => "ca-relax",
            Method::Cd => "cd",
        }
    }

    /// Human form.
    pub fn label(self) -> &'static str {
        match self {
            Method::Ca => "CA",
            Method::CaRelax => "CA relaxed by CD",
            Method::Cd => "CD",
        }
    }

    /// Whether the method has contact forces.
    pub fn has_forces(self) -> bool {
        self != Method::Ca
    }
}

/// One contact of a picture: upper disk i resting on lower disk j, unit normal j -> i.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PicContact {
    /// Upper disk (CD: the candidate).
    pub i: u32,
    /// Lower disk (CD: the antagonist).
    pub j: u32,
    /// Unit normal x.
    pub nx: f64,
    /// Unit normal y.
    pub ny: f64,
    /// Normal force in units of one disk's weight (0 for a model without forces).
    pub normal_force: f64,
    /// Tangential force on i along t = (-ny, nx), disk weights (0 without forces).
    pub tangential_force: f64,
    /// Contact torque on i, disk weights × d (0 without forces).
    pub torque: f64,
}

/// A bed with everything the pictures and the VTK file show.
#[derive(Clone, Debug, PartialEq)]
pub struct BedPicture {
    /// How it was made.
    pub method: Method,
    /// What was built.
    pub spec: PictureSpec,
    /// Disks, base first, in deposition order.
    pub disks: Vec<Disk>,
    /// Fixed base disks (the first ones).
    pub base_count: usize,
    /// Velocity (vx, vy, d/s) and angular velocity (rad/s) of every disk (zeros for CA).
    pub velocity: Vec<[f64; 3]>,
    /// Contact count of every disk: geometric contacts (conventions.md) for CA, force-bearing
    /// contacts (normal force > [`FORCE_BEARING`] m g) for CD.
    pub contact_count: Vec<u32>,
    /// Contacts drawn: the geometric ones for CA, those of the last CD step for CD.
    pub contacts: Vec<PicContact>,
    /// Whether `normal_force` means anything.
    pub has_forces: bool,
    /// The kernel's metrics of the bed.
    pub metrics: Metrics,
    /// CD steps taken (0 for CA).
    pub steps: u64,
    /// Released disks that hit the settle cap (CD deposition), or 1 if a relaxation stopped
    /// at its step cap.
    pub cap_hits: u64,
    /// Wall seconds to build it.
    pub wall_s: f64,
    /// The state hash: `BedRef::state_hash` for CA, `CdRef::state_hash` for CD (the
    /// `state_hash` column of `granbed sweep` for the same bed).
    pub state_hash: u64,
    /// Coordination over force-bearing contacts ([`crate::cd::force_z`]; NaN for CA).
    pub z_force: f64,
}

/// A contact carries force when its normal force exceeds this many disk weights.
pub use crate::cd::FORCE_BEARING;

fn counts(disks: usize, contacts: &[PicContact], threshold: Option<f64>) -> Vec<u32> {
    let mut q = vec![0u32; disks];
    for c in contacts {
        if threshold.is_some_and(|t| c.normal_force <= t) {
            continue;
        }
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
            tangential_force: 0.0,
            torque: 0.0,
        })
    });
    v
}

fn cd_bed(
    method: Method,
    def: &BedDef,
    cd: &CdDef,
    n: usize,
) -> Result<(HeapCd, u64, u64), CliError> {
    let protocol = match method {
        Method::Ca => return Err(CliError::runtime("not a CD method")),
        Method::CaRelax => Protocol::Relax,
        Method::Cd => Protocol::Deposit,
    };
    let (hb, built) = cdm::build(protocol, def, cd, n, &mut [])?;
    Ok((hb, built.run().steps, built.cap_hits()))
}

impl Method {
    /// The picture method of a CLI model.
    pub fn of(model: crate::model::Model) -> Method {
        use crate::model::Model;
        match model {
            Model::Ca => Method::Ca,
            Model::Cd => Method::Cd,
            Model::CaRelax => Method::CaRelax,
        }
    }
}

/// Builds the bed of `spec` by `method` with the default CD parameters.
pub fn build(method: Method, spec: &PictureSpec) -> Result<BedPicture, CliError> {
    build_with(method, spec, &CdDef::default())
}

/// Builds the bed of `spec` by `method`; the CD methods use `cd`.
pub fn build_with(method: Method, spec: &PictureSpec, cd: &CdDef) -> Result<BedPicture, CliError> {
    let t0 = Instant::now();
    let def = spec.def();
    let n = spec.particles;
    if method == Method::Ca {
        let mut hb = HeapBed::new(&def, n)?;
        hb.deposit(n)?;
        let b = hb.bed();
        let metrics =
            metrics::measure(&b, &MetricsDef::default()).map_err(|e| kernel_err("metrics", e))?;
        let contacts = geometric(&b);
        let disks = b.disks().to_vec();
        return Ok(BedPicture {
            method,
            spec: *spec,
            base_count: b.state().base_count(),
            velocity: vec![[0.0; 3]; disks.len()],
            contact_count: counts(disks.len(), &contacts, None),
            contacts,
            has_forces: false,
            metrics,
            disks,
            steps: 0,
            cap_hits: 0,
            wall_s: t0.elapsed().as_secs_f64(),
            state_hash: b.state_hash(),
            z_force: f64::NAN,
        });
    }
    let (hb, steps, cap_hits) = cd_bed(method, &def, cd, n)?;
    from_cd(
        method,
        spec,
        &hb.view(),
        steps,
        cap_hits,
        t0.elapsed().as_secs_f64(),
    )
}

/// The picture of a CD bed built by `method` for `spec` (a fresh one, or one restored from its
/// snapshot, [`super::pictures`]): `steps`, `cap_hits` and `wall_s` as the build reported them.
pub fn from_cd(
    method: Method,
    spec: &PictureSpec,
    v: &granbed::cd::CdRef<'_>,
    steps: u64,
    cap_hits: u64,
    wall_s: f64,
) -> Result<BedPicture, CliError> {
    let b = v.bed();
    let metrics =
        metrics::measure(&b, &MetricsDef::default()).map_err(|e| kernel_err("metrics", e))?;
    let mut contacts = Vec::new();
    v.for_each_force(|f| {
        if is_disk(f.j) {
            contacts.push(PicContact {
                i: f.i,
                j: f.j,
                nx: f.nx,
                ny: f.ny,
                normal_force: f.normal,
                tangential_force: f.tangential,
                torque: f.torque,
            });
        }
    });
    let disks = b.disks().to_vec();
    let velocity = v.bodies().iter().map(|b| [b.vx, b.vy, b.w]).collect();
    Ok(BedPicture {
        method,
        spec: *spec,
        base_count: b.state().base_count(),
        velocity,
        contact_count: counts(disks.len(), &contacts, Some(FORCE_BEARING)),
        contacts,
        has_forces: true,
        metrics,
        disks,
        steps,
        cap_hits,
        wall_s,
        state_hash: v.state_hash(),
        z_force: cdm::force_z(v, FORCE_BEARING).1,
    })
}

/// Contact-direction histograms of one bed over (-90, 90] in equal bins.
#[derive(Clone, Debug, PartialEq)]
pub struct AngleHistogram {
    /// Counts of the geometric contacts (`metrics::angle_histogram`, conventions.md).
    pub geometric: Vec<u64>,
    /// Their number.
    pub geometric_n: u64,
    /// Counts of the force-bearing contacts between disks (CD only; empty for CA).
    pub force: Vec<u64>,
    /// Their number.
    pub force_n: u64,
}

/// The contact-direction histograms of the bed of `spec` built by `method`, in `bins` bins
/// (bin b covers (-90 + b w, -90 + (b + 1) w], w = 180 / bins, as `metrics::angle_histogram`).
pub fn angle_histogram(
    method: Method,
    spec: &PictureSpec,
    bins: usize,
) -> Result<AngleHistogram, CliError> {
    let tol = MetricsDef::default().contact_tol;
    let mut h = AngleHistogram {
        geometric: vec![0u64; bins],
        geometric_n: 0,
        force: Vec::new(),
        force_n: 0,
    };
    let def = spec.def();
    if method == Method::Ca {
        let mut hb = HeapBed::new(&def, spec.particles)?;
        hb.deposit(spec.particles)?;
        h.geometric_n = metrics::angle_histogram(&hb.bed(), tol, &mut h.geometric);
    } else {
        let (hb, _, _) = cd_bed(method, &def, &CdDef::default(), spec.particles)?;
        h = cd_histogram(&hb.view(), bins);
    }
    Ok(h)
}

/// The contact-direction histograms of a CD bed in `bins` bins over (-90, 90]: its geometric
/// contacts (`metrics::angle_histogram`) and its force-bearing contacts between disks.
pub fn cd_histogram(v: &granbed::cd::CdRef<'_>, bins: usize) -> AngleHistogram {
    let tol = MetricsDef::default().contact_tol;
    let mut h = AngleHistogram {
        geometric: vec![0u64; bins],
        geometric_n: 0,
        force: vec![0u64; bins],
        force_n: 0,
    };
    h.geometric_n = metrics::angle_histogram(&v.bed(), tol, &mut h.geometric);
    let w = 180.0 / bins as f64;
    let force = &mut h.force;
    let mut n = 0;
    v.for_each_force(|f| {
        if is_disk(f.j) && f.normal > FORCE_BEARING {
            // Oriented upwards (theta in (-90, 90]), as the geometric contacts.
            let (x, y) = if f.ny > 0.0 || (f.ny == 0.0 && f.nx > 0.0) {
                (f.nx, f.ny)
            } else {
                (-f.nx, -f.ny)
            };
            let t = x.atan2(y).to_degrees();
            let b = (((t + 90.0) / w).ceil() as usize).clamp(1, bins) - 1;
            force[b] += 1;
            n += 1;
        }
    });
    h.force_n = n;
    h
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
    let (head, foot, side) = (44.0, 70.0, 12.0);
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
        r##"<text x="{}" y="39" font-family="sans-serif" font-size="12" text-anchor="middle">θc = {}°, {} disks on {} base disks, seed {}: ρ = {:.3}, {} = {:.2}</text>"##,
        wt / 2.0,
        pic.spec.theta_c,
        pic.disks.len() - pic.base_count,
        pic.base_count,
        pic.spec.seed,
        m.rho,
        if pic.has_forces {
            "force-bearing contacts per disk"
        } else {
            "z"
        },
        pic.contact_count[pic.base_count..]
            .iter()
            .map(|&q| q as f64)
            .sum::<f64>()
            / (pic.disks.len() - pic.base_count).max(1) as f64,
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
        r##"<text x="{x}" y="{}" font-family="sans-serif" font-size="12">{}contacts q:</text>"##,
        ly + 4.0,
        if pic.has_forces { "force-bearing " } else { "" }
    );
    x += if pic.has_forces { 160.0 } else { 74.0 };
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
        side + 4.0,
        ly + 24.0,
        xml(&what)
    );
    let _ = writeln!(
        o,
        r##"<text x="{}" y="{}" font-family="sans-serif" font-size="11" fill="#555">grey: fixed base row; periodic in x (width {} d)</text>"##,
        side + 4.0,
        ly + 42.0,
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
