// SPDX-License-Identifier: MIT OR Apache-2.0
//! Bed definitions: the parameters a bed is made from, with their defaults and validation.
//!
//! Units are the conventions' (`../shared/design/conventions.md`): lengths in units of the
//! nominal disk diameter d = 1 (radius 1/2), angles in degrees at the API. Every default below
//! is a parameter.

use crate::error::Error;

/// What bounds the bed left and right.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Lateral {
    /// Periodic in x with period `width` (minimum image). The paper's choice.
    Periodic = 0,
    /// Two vertical walls at x = 0 and x = width.
    Walls = 1,
}

/// What the first disks land on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Bottom {
    /// A row of contiguous fixed disks of radius `base_radius`, centres at y = 0 and
    /// x = (k + 1/2) * 2 * base_radius. The paper's choice (32 disks on L = 32 d).
    BaseRow = 0,
    /// A flat fixed floor at y = 0. A disk touching the floor always stops there.
    Floor = 1,
}

/// Everything a bed is made from. Fill with [`BedDef::default`] and change what you need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BedDef {
    /// Width L of the bed, in diameters (default 32; at least two of the largest diameters;
    /// with a base row, a whole number of base diameters).
    pub width: f64,
    /// Radius of the deposited disks, or the smallest radius of a polydisperse bed
    /// (default 0.5, > 0, at least `width` / [`MAX_WIDTH_IN_RADII`]).
    pub radius: f64,
    /// Largest radius of a polydisperse bed: radii are drawn uniformly in
    /// [`radius`, `radius_max`] from the radius stream (default 0.5 = monodisperse; the
    /// radius stream is then never drawn).
    pub radius_max: f64,
    /// Radius of the fixed base disks (default 0.5; with a base row at least `width` /
    /// [`MAX_WIDTH_IN_RADII`]).
    pub base_radius: f64,
    /// Critical angle theta_c in degrees, in [0, 90] (default 30). A disk whose contact
    /// direction satisfies |theta| < theta_c sticks (strict test).
    pub theta_c_deg: f64,
    /// Seed of the run's random streams (default 1).
    pub seed: u64,
    /// Rows of the cell grid; 0 (default) sizes it from the capacity (see `bed::grid_rows_for`).
    /// Too few rows only costs time (rows wrap), never correctness.
    pub grid_rows: u32,
    /// Left/right boundary (default periodic).
    pub lateral: Lateral,
    /// Bottom boundary (default base row).
    pub bottom: Bottom,
}

impl Default for BedDef {
    fn default() -> Self {
        BedDef {
            width: 32.0,
            radius: 0.5,
            radius_max: 0.5,
            base_radius: 0.5,
            theta_c_deg: 30.0,
            seed: 1,
            grid_rows: 0,
            lateral: Lateral::Periodic,
            bottom: Bottom::BaseRow,
        }
    }
}

/// Largest width accepted, in diameters (keeps cell indices far from `u32` overflow).
pub const MAX_WIDTH: f64 = 1.0e7;

/// Largest width accepted, in units of the smallest radius of the bed (deposited, or base with
/// a base row). A coordinate x is stored to within half an ulp, about 1.1e-16 x, so a disk's
/// distance to a neighbour at coordinates up to L carries an error up to about 1.6e-16 L; the
/// overlap tolerance is `validate::OVERLAP_TOL` (1e-9) of a radii sum, at least 2e-9 r_min.
/// At L = 1e6 r_min the round-off is 1/12 of the tolerance. Smaller disks could not be placed
/// without overlaps the representation itself creates (fuzz finding F16: radius 2e-308 on a
/// base row of radius 0.5 broke the overlap invariant in CA deposition). The same margin
/// holds for heights up to 1e6 r_min.
pub const MAX_WIDTH_IN_RADII: f64 = 1.0e6;

impl BedDef {
    /// Checks every field; `Ok` means a bed can be built from this definition.
    pub fn validate(&self) -> Result<(), Error> {
        let f = [
            self.width,
            self.radius,
            self.radius_max,
            self.base_radius,
            self.theta_c_deg,
        ];
        if f.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite);
        }
        if !(0.0..=90.0).contains(&self.theta_c_deg) {
            return Err(Error::ThetaOutOfRange);
        }
        if self.radius <= 0.0 || self.radius_max < self.radius || self.base_radius <= 0.0 {
            return Err(Error::InvalidRadius);
        }
        let dmax = 2.0 * self.max_radius();
        if self.width < 2.0 * dmax {
            return Err(Error::WidthTooSmall);
        }
        if self.width > MAX_WIDTH || dmax < self.width * 1e-9 {
            return Err(Error::InvalidArgument);
        }
        let r_min = match self.bottom {
            Bottom::BaseRow => self.radius.min(self.base_radius),
            Bottom::Floor => self.radius,
        };
        if self.width > MAX_WIDTH_IN_RADII * r_min {
            return Err(Error::InvalidRadius);
        }
        if self.bottom == Bottom::BaseRow {
            // Within half the overlap tolerance of one base diameter (validate::OVERLAP_TOL):
            // the base row closes on itself across the periodic seam, so the gap there is
            // (n - round(n)) diameters. A tolerance relative to n let a base row overlap itself
            // at the seam (width 89.999999999: fuzz finding F5, docs/reliability.md).
            let n = self.width / (2.0 * self.base_radius);
            if (n - libm::round(n)).abs() > 0.5 * crate::validate::OVERLAP_TOL {
                return Err(Error::WidthNotMultiple);
            }
        }
        Ok(())
    }

    /// The largest radius present in the bed (deposited or base).
    pub fn max_radius(&self) -> f64 {
        let b = if self.bottom == Bottom::BaseRow {
            self.base_radius
        } else {
            0.0
        };
        self.radius_max.max(self.radius).max(b)
    }

    /// Number of base disks (0 with a floor).
    pub fn base_count(&self) -> usize {
        match self.bottom {
            Bottom::BaseRow => libm::round(self.width / (2.0 * self.base_radius)) as usize,
            Bottom::Floor => 0,
        }
    }

    /// `true` when deposited radii are drawn from the radius stream.
    pub fn is_polydisperse(&self) -> bool {
        self.radius_max > self.radius
    }

    /// Mean deposited diameter, the length unit of the density band.
    pub fn mean_diameter(&self) -> f64 {
        self.radius + self.radius_max
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_values_do_not() {
        assert_eq!(BedDef::default().validate(), Ok(()));
        let bad = |f: fn(&mut BedDef)| {
            let mut d = BedDef::default();
            f(&mut d);
            d.validate()
        };
        assert_eq!(
            bad(|d| d.theta_c_deg = 90.0001),
            Err(Error::ThetaOutOfRange)
        );
        assert_eq!(bad(|d| d.theta_c_deg = -1e-9), Err(Error::ThetaOutOfRange));
        assert_eq!(bad(|d| d.theta_c_deg = f64::NAN), Err(Error::NonFinite));
        assert_eq!(bad(|d| d.width = f64::INFINITY), Err(Error::NonFinite));
        assert_eq!(bad(|d| d.radius = -0.5), Err(Error::InvalidRadius));
        assert_eq!(bad(|d| d.radius = 0.0), Err(Error::InvalidRadius));
        assert_eq!(bad(|d| d.radius_max = 0.4), Err(Error::InvalidRadius));
        assert_eq!(bad(|d| d.width = 1.5), Err(Error::WidthTooSmall));
        assert_eq!(bad(|d| d.width = 32.5), Err(Error::WidthNotMultiple));
        assert_eq!(bad(|d| { d.width = 2.0 }), Ok(()));
        assert_eq!(
            bad(|d| {
                d.bottom = Bottom::Floor;
                d.width = 32.5
            }),
            Ok(())
        );
        // Fuzz finding F16: disks too small for the width to resolve (docs/reliability.md).
        assert_eq!(
            bad(|d| {
                d.radius = 2.2250738585072014e-308;
                d.radius_max = 5.7e-305;
            }),
            Err(Error::InvalidRadius)
        );
        assert_eq!(bad(|d| d.radius = 32.0 / MAX_WIDTH_IN_RADII), Ok(()));
        assert_eq!(
            bad(|d| d.radius = 0.99 * 32.0 / MAX_WIDTH_IN_RADII),
            Err(Error::InvalidRadius)
        );
        // With a base row its radius counts; with a floor it does not exist.
        assert_eq!(
            bad(|d| {
                d.width = 3.2e6;
                d.base_radius = 1e-6;
            }),
            Err(Error::InvalidRadius)
        );
    }
}
