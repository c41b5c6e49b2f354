// SPDX-License-Identifier: MIT OR Apache-2.0
//! Errors returned by every fallible kernel call.
//!
//! The kernel never panics on user input: each entry point validates its arguments and
//! returns one of these variants, leaving the bed exactly as it was. The C ABI maps each
//! variant to a fixed `GB_STATUS_*` number (see `ffi/src/status.rs`); numbers are never reused.

use core::fmt;

/// Why a kernel call was refused. Every variant leaves the bed unchanged.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Error {
    /// A floating-point parameter is NaN or infinite.
    NonFinite,
    /// The critical angle is outside the closed range [0, 90] degrees.
    ThetaOutOfRange,
    /// A radius is zero or negative, `radius_max < radius`, or the smallest radius is below
    /// `width / def::MAX_WIDTH_IN_RADII`.
    InvalidRadius,
    /// The bed is narrower than two of its largest diameters.
    WidthTooSmall,
    /// The width is not a whole number of base-disk diameters (the base row must be contiguous).
    WidthNotMultiple,
    /// Some other parameter is outside its documented range.
    InvalidArgument,
    /// The bed holds as many disks as its capacity allows.
    CapacityExceeded,
    /// The storage handed to the bed is smaller than its definition needs.
    StorageTooSmall,
    /// The bed is too thin for the density band (`y1 <= y0`).
    BandEmpty,
    /// A snapshot is truncated, corrupted, of another version or layout, or describes an
    /// invalid bed.
    BadSnapshot,
    /// A checked invariant does not hold (validation mode, or [`crate::validate::check_bed`]):
    /// a bug in granbed, never a user error.
    Invariant(Invariant),
    /// The definition needs a Cargo feature this build leaves out (for example a finite
    /// sliding friction `CdDef::mu_s` without the `sliding` feature).
    Unsupported,
}

/// The invariant a validation check found broken.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Invariant {
    /// A position, radius, velocity or impulse is NaN or infinite.
    NonFinite = 1,
    /// Two disks overlap by more than `validate::OVERLAP_TOL` of their radii sum.
    Overlap = 2,
    /// A disk lies outside the domain (periodic strip, walls, floor).
    OutOfDomain = 3,
    /// The cell grid does not match the positions.
    Grid = 4,
    /// The deposition counters do not add up to the deposited disks.
    Counters = 5,
    /// The contact list does not match the geometry.
    Contacts = 6,
    /// An impulse lies outside its friction cone.
    Cone = 7,
}

impl Error {
    /// A static, human-readable description (no allocation).
    pub const fn as_str(self) -> &'static str {
        match self {
            Error::NonFinite => "a parameter is NaN or infinite",
            Error::ThetaOutOfRange => "critical angle outside [0, 90] degrees",
            Error::InvalidRadius => {
                "radius must be positive, radius_max >= radius, and the smallest radius at least width / 1e6"
            }
            Error::WidthTooSmall => "width must be at least two of the largest diameters",
            Error::WidthNotMultiple => "width must be a whole number of base diameters",
            Error::InvalidArgument => "a parameter is outside its documented range",
            Error::CapacityExceeded => "disk capacity exhausted",
            Error::StorageTooSmall => "storage too small for this bed definition",
            Error::BandEmpty => "bed too thin for the density band",
            Error::BadSnapshot => "snapshot truncated, corrupted, or of another version or layout",
            Error::Invariant(_) => "internal invariant violated (a granbed bug; please report it)",
            Error::Unsupported => "not supported by this build",
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl core::error::Error for Error {}
