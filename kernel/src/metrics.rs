// SPDX-License-Identifier: MIT OR Apache-2.0
//! Packing metrics of any bed (critical-angle or contact-dynamics), as defined in
//! `../shared/design/conventions.md` and the paper's Sec. III.B and V:
//!
//! - contacts: centre distance below (r_i + r_j)(1 + tol), tol = 1e-6 by default;
//! - coordination z and connectivity P_q (q = 0..7, 7 meaning 7 or more) over the deposited
//!   disks, counting their contacts with base disks; base-base contacts never count; a bulk
//!   variant over the deposited disks whose centre lies in the density band;
//! - fabric tensor phi_ab = (1/N_c) sum n_a n_b with n = (sin theta, cos theta) over all
//!   contacts with a deposited disk (paper eq. 5); anisotropy a = 2 (phi_1 - phi_2);
//! - principal direction over [0, 90 deg]: theta_f = 0.5 atan2(<sin 2|theta|>, <cos 2|theta|>);
//! - contact-angle histogram over (-90, 90];
//! - solid fraction: exact area of the disk parts inside the band [y0, y1] over L (y1 - y0),
//!   y0 = one mean diameter above the base centres (or the floor), y1 = h_min - d (default) or
//!   0.7 h_mean;
//! - top envelope h(x) (highest disk point above x): exact minimum, exact maximum, and the mean
//!   by the midpoint rule.
//!
//! Nothing here allocates: per-disk contact counts are taken disk by disk from the grid.
//! The data types are always available; the computations need the `metrics` feature.

#[cfg(feature = "metrics")]
use crate::error::Error;
#[cfg(feature = "metrics")]
use crate::geometry::{circle_intersections, disk_area_in_band, wrap, wrap_pos};
#[cfg(feature = "metrics")]
use crate::grid::{Aabb, Scan};
#[cfg(feature = "metrics")]
use crate::storage::BedRef;
use crate::storage::Counters;
#[cfg(feature = "metrics")]
use glam::DVec2;

/// Which band the solid fraction is measured in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Band {
    /// [d, h_min - d] (conventions.md).
    Standard,
    /// [d, 0.7 h_mean] (the bottom-70 % option).
    Bottom70,
}

/// Options of [`measure`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricsDef {
    /// Relative contact tolerance: contact when distance < (r_i + r_j)(1 + tol) (default 1e-6).
    pub contact_tol: f64,
    /// Band of the solid fraction (default [`Band::Standard`]).
    pub band: Band,
    /// Envelope samples per mean diameter for h_mean (default 64, at least 1; at most
    /// [`MAX_ENVELOPE_SAMPLES`] across the width).
    pub samples_per_d: u32,
}

impl Default for MetricsDef {
    fn default() -> Self {
        MetricsDef {
            contact_tol: 1e-6,
            band: Band::Standard,
            samples_per_d: 64,
        }
    }
}

/// Everything [`measure`] reports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// Deposited (non-base) disks.
    pub deposited: u64,
    /// Contacts with at least one deposited disk.
    pub contacts: u64,
    /// Mean number of contacts of a deposited disk.
    pub z: f64,
    /// Fraction of deposited disks with q contacts, q = 0..7 (7: seven or more).
    pub p: [f64; 8],
    /// Deposited disks whose centre lies in the density band.
    pub bulk_disks: u64,
    /// z over the bulk disks (NaN when there are none).
    pub z_bulk: f64,
    /// P_q over the bulk disks (zeros when there are none).
    pub p_bulk: [f64; 8],
    /// Fabric tensor (phi_xx, phi_xy, phi_yy).
    pub fabric: [f64; 3],
    /// Anisotropy a = 2 (phi_1 - phi_2).
    pub anisotropy: f64,
    /// Major principal direction over [0, 90], degrees from the vertical.
    pub theta_f_deg: f64,
    /// Solid fraction in the band (NaN when the band is empty).
    pub rho: f64,
    /// `true` when the band is not empty.
    pub band_valid: bool,
    /// Lower edge y0 of the band.
    pub band_y0: f64,
    /// Upper edge y1 of the band.
    pub band_y1: f64,
    /// Minimum of the top envelope.
    pub h_min: f64,
    /// Mean of the top envelope (midpoint rule).
    pub h_mean: f64,
    /// Maximum of the top envelope (highest disk top).
    pub h_max: f64,
    /// The bed's deposition counters.
    pub counters: Counters,
}

/// One contact, oriented from the lower disk `j` to the upper disk `i`
/// (theta = atan2(nx, ny) in (-90, 90]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Contact {
    /// Unit normal x component.
    pub nx: f64,
    /// Unit normal y component (>= 0).
    pub ny: f64,
    /// Upper disk.
    pub i: u32,
    /// Lower disk.
    pub j: u32,
}

/// Accumulates the fabric tensor of a set of contact normals (paper eq. 5) and the folded
/// moments that give theta_f.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Fabric {
    n: u64,
    xx: f64,
    xy: f64,
    yy: f64,
    s2: f64,
    c2: f64,
}

impl Fabric {
    /// Adds a contact of direction `theta` (radians from the upward vertical).
    pub fn add_angle(&mut self, theta: f64) {
        self.add(libm::sin(theta), libm::cos(theta));
    }

    /// Adds a unit normal (either orientation).
    pub fn add(&mut self, nx: f64, ny: f64) {
        self.n += 1;
        self.xx += nx * nx;
        self.xy += nx * ny;
        self.yy += ny * ny;
        // Folded to [0, 90]: sin 2|theta| = 2 |nx| |ny|, cos 2|theta| = ny^2 - nx^2.
        self.s2 += 2.0 * (nx * ny).abs();
        self.c2 += ny * ny - nx * nx;
    }

    /// Number of contacts added.
    pub fn count(&self) -> u64 {
        self.n
    }

    /// (phi_xx, phi_xy, phi_yy); zeros when empty.
    pub fn tensor(&self) -> [f64; 3] {
        if self.n == 0 {
            return [0.0; 3];
        }
        let k = 1.0 / self.n as f64;
        [self.xx * k, self.xy * k, self.yy * k]
    }

    /// a = 2 (phi_1 - phi_2) = 2 sqrt((phi_xx - phi_yy)^2 + 4 phi_xy^2).
    pub fn anisotropy(&self) -> f64 {
        let [xx, xy, yy] = self.tensor();
        2.0 * libm::sqrt((xx - yy) * (xx - yy) + 4.0 * xy * xy)
    }

    /// theta_f = 0.5 atan2(<sin 2|theta|>, <cos 2|theta|>) in degrees, in [0, 90]
    /// (NaN when empty).
    pub fn theta_f_deg(&self) -> f64 {
        if self.n == 0 {
            return f64::NAN;
        }
        0.5 * libm::atan2(self.s2, self.c2).to_degrees()
    }
}

/// Calls `f(i, j, n)` for every disk `j` in contact with the deposited disk `i` (every
/// periodic image counted), `n` the unit vector from j to i.
#[cfg(feature = "metrics")]
fn for_each_neighbour(bed: &BedRef<'_>, i: usize, tol: f64, mut f: impl FnMut(usize, DVec2)) {
    let disks = bed.disks();
    let g = bed.grid();
    let di = disks[i];
    let p = DVec2::new(di.x, di.y);
    let rmax = bed.state().def().max_radius();
    let reach = (di.r + rmax) * (1.0 + tol);
    g.for_each_image(
        disks,
        p,
        Aabb::around(p.x, p.y, reach),
        reach,
        |c, rj, j| {
            if j as usize == i && (c.x - p.x).abs() < di.r {
                return;
            }
            let lim = (di.r + rj) * (1.0 + tol);
            let d = p - c;
            let d2 = d.length_squared();
            if d2 < lim * lim && d2 > 0.0 {
                f(j as usize, d / libm::sqrt(d2));
            }
        },
    );
}

/// Calls `f(contact)` once for every contact with a deposited disk.
#[cfg(feature = "metrics")]
pub fn for_each_contact(bed: &BedRef<'_>, tol: f64, mut f: impl FnMut(Contact)) {
    let nb = bed.state().base_count();
    for i in nb..bed.disks().len() {
        for_each_neighbour(bed, i, tol, |j, n| {
            if j < nb || j < i {
                let up = n.y > 0.0 || (n.y == 0.0 && n.x > 0.0);
                let (n, hi, lo) = if up { (n, i, j) } else { (-n, j, i) };
                f(Contact {
                    nx: n.x,
                    ny: n.y,
                    i: hi as u32,
                    j: lo as u32,
                });
            }
        });
    }
}

/// Copies the contacts into `out` (as many as fit) and returns how many there are.
#[cfg(feature = "metrics")]
pub fn contacts_into(bed: &BedRef<'_>, tol: f64, out: &mut [Contact]) -> usize {
    let mut n = 0;
    for_each_contact(bed, tol, |c| {
        if let Some(slot) = out.get_mut(n) {
            *slot = c;
        }
        n += 1;
    });
    n
}

/// Histogram of contact directions over (-90, 90] in `bins.len()` equal bins (bin b covers
/// (-90 + b w, -90 + (b + 1) w], w = 180 / bins); returns the number of contacts.
#[cfg(feature = "metrics")]
pub fn angle_histogram(bed: &BedRef<'_>, tol: f64, bins: &mut [u64]) -> u64 {
    bins.fill(0);
    let nb = bins.len();
    let mut total = 0;
    for_each_contact(bed, tol, |c| {
        total += 1;
        if nb > 0 {
            let t = libm::atan2(c.nx, c.ny).to_degrees();
            let b = libm::ceil((t + 90.0) / 180.0 * nb as f64) as i64 - 1;
            bins[b.clamp(0, nb as i64 - 1) as usize] += 1;
        }
    });
    total
}

/// Height of the top envelope above `x`: the highest point of any disk over that abscissa,
/// ignoring disk `skip` (pass `usize::MAX` to ignore none). The floor counts as height 0.
#[cfg(feature = "metrics")]
pub fn envelope_at(bed: &BedRef<'_>, x: f64, skip: usize) -> f64 {
    let st = bed.state();
    let def = st.def();
    let periodic = st.grid_dims().periodic;
    let disks = bed.disks();
    let mut best = if def.bottom == crate::def::Bottom::Floor {
        0.0
    } else {
        f64::NEG_INFINITY
    };
    let rmax = def.max_radius();
    bed.grid().scan_down(
        disks,
        Scan {
            x,
            reach: rmax,
            y_cap: f64::INFINITY,
            y_floor: -2.0 * rmax,
        },
        &mut best,
        |k, best| {
            if k as usize == skip {
                return;
            }
            let d = disks[k as usize];
            let dx = if periodic {
                wrap(x - d.x, def.width)
            } else {
                x - d.x
            };
            // The edge counts with a rounding slack: at the tangent point of two touching disks
            // (the base row), `dx` can exceed both radii by an ulp, and the envelope there was
            // -inf (fuzz finding F9, docs/reliability.md).
            let slack = 1e-12 * d.r + 4.0 * f64::EPSILON * x.abs().max(d.x.abs());
            if dx.abs() <= d.r + slack {
                let h = d.y + libm::sqrt((d.r * d.r - dx * dx).max(0.0));
                if h > *best {
                    *best = h;
                }
            }
        },
    );
    best
}

/// Exact minimum of the top envelope, starting from an upper bound `h0`.
///
/// The envelope is the upper envelope of concave arcs, so its local minima lie where the
/// maximising arc changes: at an intersection of two arcs, or just past the end of an arc
/// (where the envelope drops to the arc below). Both kinds of point are evaluated.
#[cfg(feature = "metrics")]
fn envelope_min(bed: &BedRef<'_>, h0: f64) -> f64 {
    let st = bed.state();
    let def = st.def();
    let disks = bed.disks();
    let mut h = h0;
    let xmap = |x: f64| {
        if st.grid_dims().periodic {
            wrap_pos(x, def.width)
        } else {
            x
        }
    };
    let inside = |x: f64| st.grid_dims().periodic || (0.0..=def.width).contains(&x);
    let g = bed.grid();
    // An arc ending on a wall has nothing past it: only interior arc ends are candidates (a
    // walled bed otherwise reported h_min = -inf at x = 0 and x = width, so no density band:
    // fuzz finding F2, docs/reliability.md).
    let interior = |x: f64| st.grid_dims().periodic || (x > 0.0 && x < def.width);
    for (k, d) in disks.iter().enumerate() {
        for x in [d.x - d.r, d.x + d.r] {
            if interior(x) {
                // Just past the end of arc k the envelope is the highest of the other arcs.
                h = h.min(envelope_at(bed, xmap(x), k));
            }
        }
        if d.y > h {
            continue;
        }
        let p = DVec2::new(d.x, d.y);
        let reach = d.r + def.max_radius();
        g.for_each_image(
            disks,
            p,
            Aabb::around(p.x, p.y, reach),
            reach,
            |c, rm, m| {
                if m as usize <= k {
                    return;
                }
                if let Some(qs) = circle_intersections(p, d.r, c, rm) {
                    for q in qs {
                        if q.y >= d.y && q.y >= c.y && q.y < h && inside(q.x) {
                            h = h.min(envelope_at(bed, xmap(q.x), usize::MAX));
                        }
                    }
                }
            },
        );
    }
    h
}

/// Most envelope samples [`measure`] takes across the width (`samples_per_d` times the width in
/// mean diameters); more is `Error::InvalidArgument`.
pub const MAX_ENVELOPE_SAMPLES: usize = 1 << 22;

/// Computes every metric of the bed.
#[cfg(feature = "metrics")]
pub fn measure(bed: &BedRef<'_>, def: &MetricsDef) -> Result<Metrics, Error> {
    if !def.contact_tol.is_finite() {
        return Err(Error::NonFinite);
    }
    if !(0.0..0.1).contains(&def.contact_tol) || def.samples_per_d == 0 {
        return Err(Error::InvalidArgument);
    }
    let st = bed.state();
    let bdef = st.def();
    let disks = bed.disks();
    let nb = st.base_count();
    let width = bdef.width;
    let dmean = bdef.mean_diameter();

    // Envelope: mean by the midpoint rule, minimum exactly.
    // Bounded: the count grows as width / d_mean, and radii down to 1e-227 made it ~1e228
    // (an endless loop: fuzz finding F7, docs/reliability.md).
    let ns = libm::ceil(width / dmean * def.samples_per_d as f64).max(1.0);
    if ns > MAX_ENVELOPE_SAMPLES as f64 {
        return Err(Error::InvalidArgument);
    }
    let ns = ns as usize;
    let mut sum = 0.0;
    let mut hs_min = f64::INFINITY;
    for s in 0..ns {
        let x = (s as f64 + 0.5) * width / ns as f64;
        let h = envelope_at(bed, x, usize::MAX);
        sum += h;
        hs_min = hs_min.min(h);
    }
    let h_mean = sum / ns as f64;
    let h_min = envelope_min(bed, hs_min);
    // The floor counts as height 0, as in the envelope (an empty floor bed has h_max = 0, not
    // -inf below h_min = 0: fuzz finding F1, docs/reliability.md).
    let h_floor = if bdef.bottom == crate::def::Bottom::Floor {
        0.0
    } else {
        f64::NEG_INFINITY
    };
    let h_max = disks.iter().map(|d| d.y + d.r).fold(h_floor, f64::max);

    let y0 = dmean;
    let y1 = match def.band {
        Band::Standard => h_min - dmean,
        Band::Bottom70 => 0.7 * h_mean,
    };
    let band_valid = y1 > y0;
    let rho = if band_valid {
        let area: f64 = disks
            .iter()
            .filter(|d| d.y + d.r > y0 && d.y - d.r < y1)
            .map(|d| disk_area_in_band(d.y, d.r, y0, y1))
            .sum();
        area / (width * (y1 - y0))
    } else {
        f64::NAN
    };

    // Coordination and connectivity, disk by disk.
    let mut hist = [0u64; 8];
    let mut hist_bulk = [0u64; 8];
    let (mut zsum, mut zsum_bulk, mut nbulk) = (0u64, 0u64, 0u64);
    for (i, di) in disks.iter().enumerate().skip(nb) {
        let mut q = 0u64;
        for_each_neighbour(bed, i, def.contact_tol, |_, _| q += 1);
        zsum += q;
        hist[q.min(7) as usize] += 1;
        if band_valid && (y0..=y1).contains(&di.y) {
            nbulk += 1;
            zsum_bulk += q;
            hist_bulk[q.min(7) as usize] += 1;
        }
    }
    let ndep = (disks.len() - nb) as u64;
    let frac = |h: &[u64; 8], n: u64| {
        let mut p = [0.0; 8];
        if n > 0 {
            for (o, &c) in p.iter_mut().zip(h) {
                *o = c as f64 / n as f64;
            }
        }
        p
    };

    let mut fabric = Fabric::default();
    for_each_contact(bed, def.contact_tol, |c| fabric.add(c.nx, c.ny));

    Ok(Metrics {
        deposited: ndep,
        contacts: fabric.count(),
        z: if ndep > 0 {
            zsum as f64 / ndep as f64
        } else {
            f64::NAN
        },
        p: frac(&hist, ndep),
        bulk_disks: nbulk,
        z_bulk: if nbulk > 0 {
            zsum_bulk as f64 / nbulk as f64
        } else {
            f64::NAN
        },
        p_bulk: frac(&hist_bulk, nbulk),
        fabric: fabric.tensor(),
        anisotropy: fabric.anisotropy(),
        theta_f_deg: fabric.theta_f_deg(),
        rho,
        band_valid,
        band_y0: y0,
        band_y1: y1,
        h_min,
        h_mean,
        h_max,
        counters: *st.counters(),
    })
}
