// SPDX-License-Identifier: MIT OR Apache-2.0
//! Bed definitions as C sees them: `GbBedDef`, its enums, and `gb_bed_def_default()`.
//!
//! Fields are ordered by alignment (five `double`, one `uint64_t`, four `uint32_t`: 64 bytes,
//! no padding; `layout.rs` asserts every offset), so C, C++ and Fortran declare the same
//! layout without thinking about padding. Enum-valued fields are `uint32_t` and validated on
//! use. The trailing `cookie` is Box2D's `internalValue` idea: `gb_bed_def_default()` sets
//! it, and a definition that did not come from there (a zeroed or uninitialised struct) is
//! refused with `GB_STATUS_UNINITIALIZED_DEF` instead of being read as garbage.

use crate::ptr;
use crate::status::GbStatus;
use kernel::{BedDef, Bottom, Lateral};

/// Cookie of a `GbBedDef` filled by `gb_bed_def_default()` ("GBDF"). Not part of the API:
/// callers copy it, never write it.
pub(crate) const BED_DEF_COOKIE: u32 = 0x4744_4246;

/// Left/right boundary of a bed (the values of `GbBedDef::lateral`).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GbLateral {
    /// Periodic in x with period `width` (minimum image). The paper's choice; the default.
    Periodic = 0,
    /// Two vertical walls at x = 0 and x = width.
    Walls = 1,
}

/// Bottom boundary of a bed (the values of `GbBedDef::bottom`).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GbBottom {
    /// A row of contiguous fixed disks of radius `base_radius`, centres at y = 0. The paper's
    /// choice; the default. The base disks are the first `gb_bed_def_base_count()` disks of the
    /// bed and count towards its capacity.
    BaseRow = 0,
    /// A flat fixed floor at y = 0 (no base disks).
    Floor = 1,
}

/// Everything a bed is made from. Get one from `gb_bed_def_default()`, then change fields.
///
/// Lengths are in units of the nominal disk diameter d = 1 (radius 0.5), angles in degrees.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GbBedDef {
    /// Width L of the bed, in diameters (default 32). At least two of the largest diameters,
    /// at most 1e7; with a base row, a whole number of base diameters.
    pub width: f64,
    /// Radius of the deposited disks, or the smallest radius of a polydisperse bed, in
    /// diameters (default 0.5; > 0, at least width / 1e6).
    pub radius: f64,
    /// Largest radius of a polydisperse bed: radii are uniform in [radius, radius_max]
    /// (default 0.5 = monodisperse; >= radius).
    pub radius_max: f64,
    /// Radius of the fixed base disks, in diameters (default 0.5; > 0; with a base row at
    /// least width / 1e6).
    pub base_radius: f64,
    /// Critical angle theta_c, degrees, in [0, 90] (default 30). A disk whose contact direction
    /// is within theta_c of the vertical sticks.
    pub theta_c_deg: f64,
    /// Seed of the run's random streams (default 1; any value).
    pub seed: u64,
    /// Rows of the cell grid; 0 (default) sizes it from the capacity. Too few rows only costs
    /// time, never correctness.
    pub grid_rows: u32,
    /// Left/right boundary, a `GbLateral` value (default `GB_LATERAL_PERIODIC`).
    pub lateral: u32,
    /// Bottom boundary, a `GbBottom` value (default `GB_BOTTOM_BASE_ROW`).
    pub bottom: u32,
    /// Set by `gb_bed_def_default()`; leave it alone. Any other value gives
    /// `GB_STATUS_UNINITIALIZED_DEF`.
    pub cookie: u32,
}

impl GbBedDef {
    /// The C mirror of a kernel definition, cookie set.
    pub fn from_kernel(d: &BedDef) -> GbBedDef {
        // Exhaustive destructuring (no `..`) here and in `to_kernel`: a field added to either
        // struct does not compile until both conversions handle it.
        let BedDef {
            width,
            radius,
            radius_max,
            base_radius,
            theta_c_deg,
            seed,
            grid_rows,
            lateral,
            bottom,
        } = *d;
        GbBedDef {
            width,
            radius,
            radius_max,
            base_radius,
            theta_c_deg,
            seed,
            grid_rows,
            lateral: match lateral {
                Lateral::Periodic => GbLateral::Periodic as u32,
                Lateral::Walls => GbLateral::Walls as u32,
            },
            bottom: match bottom {
                Bottom::BaseRow => GbBottom::BaseRow as u32,
                Bottom::Floor => GbBottom::Floor as u32,
            },
            cookie: BED_DEF_COOKIE,
        }
    }

    /// The kernel definition, after checking the cookie and the enum fields. The values
    /// themselves are checked by the kernel (`BedDef::validate`) where they are used.
    pub fn to_kernel(&self) -> Result<BedDef, GbStatus> {
        let GbBedDef {
            width,
            radius,
            radius_max,
            base_radius,
            theta_c_deg,
            seed,
            grid_rows,
            lateral,
            bottom,
            cookie,
        } = *self;
        if cookie != BED_DEF_COOKIE {
            return Err(GbStatus::UninitializedDef);
        }
        let lateral = match lateral {
            0 => Lateral::Periodic,
            1 => Lateral::Walls,
            _ => return Err(GbStatus::InvalidEnum),
        };
        let bottom = match bottom {
            0 => Bottom::BaseRow,
            1 => Bottom::Floor,
            _ => return Err(GbStatus::InvalidEnum),
        };
        Ok(BedDef {
            width,
            radius,
            radius_max,
            base_radius,
            theta_c_deg,
            seed,
            grid_rows,
            lateral,
            bottom,
        })
    }
}

/// A bed definition with every field at its default (width 32, radii 0.5, theta_c 30 degrees,
/// seed 1, automatic grid, periodic sides, base row) and the cookie set.
#[unsafe(no_mangle)]
pub extern "C" fn gb_bed_def_default() -> GbBedDef {
    GbBedDef::from_kernel(&BedDef::default())
}

/// Number of fixed base disks a bed made from `def` starts with (0 with a floor), after
/// validating `def`. A bed's capacity counts them: room for n deposited disks is
/// `base_count + n`.
///
/// # Safety
/// `def` must be NULL or point to a readable `GbBedDef`; `out_count` must be NULL or point to
/// writable memory for a `size_t`. Calling with NULL is fine (`GB_STATUS_NULL_ARGUMENT`).
/// `*out_count` is written only on success.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_def_base_count(
    def: *const GbBedDef,
    out_count: *mut usize,
) -> GbStatus {
    ptr::status((|| {
        // Safety: `def` is checked by `input`; readability is the caller's contract.
        let def = unsafe { ptr::input(def) }?;
        let out = ptr::output(out_count)?;
        let def = def.to_kernel()?;
        def.validate()?;
        // Safety: `out` is non-NULL and aligned (checked); writable per the contract.
        unsafe { out.write(def.base_count()) };
        Ok(())
    })())
}
