// SPDX-License-Identifier: MIT OR Apache-2.0
//! Plane geometry used by deposition and metrics: periodic minimum image, circle-circle
//! intersection, contact angles and the area of a disk inside a horizontal band.
//!
//! Angles follow `../shared/design/conventions.md`: measured from the upward vertical,
//! positive towards +x; the contact direction of a disk `i` on a support `j` is the direction
//! of the line j -> i, `theta = atan2(dx, dy)`.
//!
//! Round-off is the trap of this model (conventions.md, "Exact tangency"): nothing here calls
//! `acos` on a value near 1. Intersections use `sqrt` of a difference that is well conditioned
//! for the configurations that recur (equal disks in a pocket), and tangency is decided by the
//! callers with an explicit relative tolerance, never by the sign of a round-off residue.

use glam::DVec2;

/// Minimum image of a horizontal offset `dx` in a periodic strip of width `l`, for
/// `|dx| < 1.5 l` (positions are kept in [0, l)). Result in [-l/2, l/2].
#[inline]
pub fn wrap(dx: f64, l: f64) -> f64 {
    if dx > 0.5 * l {
        dx - l
    } else if dx < -0.5 * l {
        dx + l
    } else {
        dx
    }
}

/// Put an abscissa back into [0, l).
#[inline]
pub fn wrap_pos(x: f64, l: f64) -> f64 {
    let mut y = x;
    if y >= l {
        y -= l;
    }
    if y < 0.0 {
        y += l;
    }
    // Guard against `x = -tiny` giving exactly `l` after the addition.
    if y >= l { 0.0 } else { y }
}

/// Contact direction of the offset `d` (from support to disk) in radians, in (-pi, pi].
#[inline]
pub fn angle_from_vertical(d: DVec2) -> f64 {
    libm::atan2(d.x, d.y)
}

/// The two intersection points of the circle about `a` with radius `ra` and the circle about
/// `b` with radius `rb`, or `None` when they do not meet (or are concentric).
///
/// Standard construction (e.g. Bourke, "Circles and spheres", 1997): with `d = |b - a|`,
/// `l = (ra^2 - rb^2 + d^2) / (2 d)` along the axis and `h = sqrt(ra^2 - l^2)` across it.
/// Returns the point to the left of the axis a->b first.
#[inline]
pub fn circle_intersections(a: DVec2, ra: f64, b: DVec2, rb: f64) -> Option<[DVec2; 2]> {
    let ab = b - a;
    let d2 = ab.length_squared();
    if d2 == 0.0 {
        return None;
    }
    let d = libm::sqrt(d2);
    if d > ra + rb || d < (ra - rb).abs() {
        return None;
    }
    let u = ab / d;
    let l = (ra * ra - rb * rb + d2) / (2.0 * d);
    let h2 = ra * ra - l * l;
    let h = if h2 > 0.0 { libm::sqrt(h2) } else { 0.0 };
    let m = a + u * l;
    let perp = DVec2::new(-u.y, u.x);
    Some([m + perp * h, m - perp * h])
}

/// Area of the part of a disk (centre height `yc`, radius `r`) lying below the line `y = a`.
///
/// Circular segment of height `t = a - (yc - r)` clipped to [0, 2r]:
/// `A = r^2 acos((r - t)/r) - (r - t) sqrt(2 r t - t^2)` (standard segment formula).
#[inline]
pub fn disk_area_below(yc: f64, r: f64, a: f64) -> f64 {
    let t = a - (yc - r);
    if t <= 0.0 {
        return 0.0;
    }
    if t >= 2.0 * r {
        return core::f64::consts::PI * r * r;
    }
    let c = (r - t) / r;
    r * r * libm::acos(c) - (r - t) * libm::sqrt((2.0 * r * t - t * t).max(0.0))
}

/// Area of the part of a disk inside the band `y0 <= y <= y1`.
#[inline]
pub fn disk_area_in_band(yc: f64, r: f64, y0: f64, y1: f64) -> f64 {
    disk_area_below(yc, r, y1) - disk_area_below(yc, r, y0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_is_minimum_image() {
        assert_eq!(wrap(31.0, 32.0), -1.0);
        assert_eq!(wrap(-31.0, 32.0), 1.0);
        assert_eq!(wrap(3.0, 32.0), 3.0);
        assert_eq!(wrap_pos(-1e-300, 32.0), 0.0);
        assert_eq!(wrap_pos(32.5, 32.0), 0.5);
    }

    #[test]
    fn pocket_of_two_unit_disks() {
        let p = circle_intersections(DVec2::new(0.5, 0.0), 1.0, DVec2::new(1.5, 0.0), 1.0).unwrap();
        let top = if p[0].y > p[1].y { p[0] } else { p[1] };
        assert!((top.x - 1.0).abs() < 1e-15);
        assert!((top.y - 0.75f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn segment_areas_add_up() {
        let r = 0.5;
        let full = core::f64::consts::PI * r * r;
        assert!((disk_area_in_band(0.0, r, -1.0, 1.0) - full).abs() < 1e-15);
        assert!((disk_area_below(0.0, r, 0.0) - full / 2.0).abs() < 1e-15);
        let a = disk_area_in_band(0.3, r, 0.1, 0.45)
            + disk_area_in_band(0.3, r, 0.45, 2.0)
            + disk_area_below(0.3, r, 0.1);
        assert!((a - full).abs() < 1e-14);
    }
}
