// SPDX-License-Identifier: MIT OR Apache-2.0
//! The four packing regimes of the paper (Sec. V.B), with the transition densities estimated
//! from the data.
//!
//! The paper's criteria, as functions of the solid fraction rho:
//! - (a)/(b): P_3 overtakes P_2 ("branching ... becomes dominant at rho = 0.6");
//! - (b)/(c): P_4 overtakes P_3 ("piling is the main mechanism of growth and P_4 is larger than
//!   other connectivity numbers", from 0.7);
//! - (c)/(d): the coordination number z crosses 4 ("0.8 < rho: ... characterized by z > 4").
//!
//! Estimate: the per-angle means are sorted by mean rho; the difference d (P_3 - P_2,
//! P_4 - P_3 or z - 4) is scanned from the loosest point up; the transition is the first place
//! where d goes from negative to non-negative, located by linear interpolation between the two
//! points around it: rho* = rho_k + (rho_{k+1} - rho_k) (-d_k) / (d_{k+1} - d_k). Its
//! uncertainty is the bootstrap over runs ([`super::stats::Estimate`]).

use super::stats::{Estimate, Point, RunData};

/// The three transitions, in order of rho.
pub const TRANSITIONS: [Transition; 3] =
    [Transition::P3OverP2, Transition::P4OverP3, Transition::Z4];

/// One regime boundary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Transition {
    /// (a)/(b): P_3 overtakes P_2.
    P3OverP2,
    /// (b)/(c): P_4 overtakes P_3.
    P4OverP3,
    /// (c)/(d): z crosses 4.
    Z4,
}

impl Transition {
    /// The paper's approximate value.
    pub fn paper(self) -> f64 {
        match self {
            Transition::P3OverP2 => 0.6,
            Transition::P4OverP3 => 0.7,
            Transition::Z4 => 0.8,
        }
    }

    /// Short label.
    pub fn label(self) -> &'static str {
        match self {
            Transition::P3OverP2 => "(a)/(b): P3 overtakes P2",
            Transition::P4OverP3 => "(b)/(c): P4 overtakes P3",
            Transition::Z4 => "(c)/(d): z crosses 4",
        }
    }

    /// The difference whose sign change is the transition.
    pub fn diff(self, p: &Point) -> f64 {
        match self {
            Transition::P3OverP2 => p.p[3] - p.p[2],
            Transition::P4OverP3 => p.p[4] - p.p[3],
            Transition::Z4 => p.z - 4.0,
        }
    }

    /// The transition density of a set of per-angle means (None if d never goes from negative
    /// to non-negative).
    pub fn locate(self, pts: &[Point]) -> Option<f64> {
        let mut v: Vec<(f64, f64)> = pts
            .iter()
            .map(|p| (p.rho, self.diff(p)))
            .filter(|(r, d)| r.is_finite() && d.is_finite())
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (x, d): (Vec<f64>, Vec<f64>) = v.into_iter().unzip();
        first_up_crossing(&x, &d)
    }
}

/// The first x where d goes from negative to non-negative, scanning the points in order,
/// by linear interpolation; `x` ascending. None if there is none.
pub fn first_up_crossing(x: &[f64], d: &[f64]) -> Option<f64> {
    (1..x.len().min(d.len())).find_map(|k| {
        if d[k - 1] < 0.0 && d[k] >= 0.0 {
            Some(x[k - 1] + (x[k] - x[k - 1]) * (-d[k - 1]) / (d[k] - d[k - 1]))
        } else {
            None
        }
    })
}

/// The three transition densities of one method with their bootstrap uncertainties.
pub fn estimate(groups: &[Vec<RunData>], b: u32, seed: u64) -> [Estimate; 3] {
    std::array::from_fn(|i| {
        let t = TRANSITIONS[i];
        Estimate::of(groups, b, seed, 100 + i as u64, |pts| t.locate(pts))
    })
}

/// The regime letter of a density, given the three transitions (a missing transition is
/// treated as never reached).
pub fn regime_of(rho: f64, t: &[Option<f64>; 3]) -> char {
    let mut c = 'a';
    for (i, x) in t.iter().enumerate() {
        if x.is_some_and(|x| rho >= x) {
            c = (b'b' + i as u8) as char;
        }
    }
    c
}

/// The index q (0..7) of the largest P_q of a point.
pub fn dominant(p: &Point) -> usize {
    (0..8)
        .max_by(|&a, &b| p.p[a].total_cmp(&p.p[b]))
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_by_interpolation() {
        assert_eq!(first_up_crossing(&[0.0, 1.0], &[-1.0, 1.0]), Some(0.5));
        assert_eq!(
            first_up_crossing(&[0.0, 1.0, 2.0], &[-3.0, -1.0, 3.0]),
            Some(1.25)
        );
        assert_eq!(first_up_crossing(&[0.0, 1.0], &[1.0, 2.0]), None);
        assert_eq!(first_up_crossing(&[0.0, 1.0], &[-1.0, -2.0]), None);
        // The first of two crossings; a touch of zero counts as crossing.
        assert_eq!(
            first_up_crossing(&[0.0, 1.0, 2.0, 3.0], &[-1.0, 0.0, -1.0, 1.0]),
            Some(1.0)
        );
    }

    #[test]
    fn regime_letters() {
        let t = [Some(0.6), Some(0.7), Some(0.8)];
        assert_eq!(regime_of(0.5, &t), 'a');
        assert_eq!(regime_of(0.65, &t), 'b');
        assert_eq!(regime_of(0.75, &t), 'c');
        assert_eq!(regime_of(0.85, &t), 'd');
        assert_eq!(regime_of(0.85, &[Some(0.6), Some(0.7), None]), 'c');
    }
}
