// SPDX-License-Identifier: MIT OR Apache-2.0
//! Status codes: the return value of every fallible function, and their static texts.
//!
//! Numbers are part of the ABI and are never reused or renumbered (rustls-ffi keeps the same
//! rule). 1..=99 are failures of the call itself (pointers, buffers, definitions), 100..=199
//! mirror the kernel's `Error` variants one to one. A new kernel error gets the next free
//! number in its block; the `match` in `From<Error>` fails to compile until it has one.

use core::ffi::{CStr, c_char};
use kernel::Error;

/// Result of a granbed call. `GB_STATUS_OK` (0) is success; every other value means the call
/// did nothing: no output was written and the bed is unchanged.
///
/// Functions return this type; `gb_status_string()` takes the number as `uint32_t`, so any
/// value is safe to pass back.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GbStatus {
    /// Success.
    Ok = 0,
    /// A required pointer argument was NULL.
    NullArgument = 1,
    /// An output buffer is smaller than the result (nothing was written; query the size first).
    BufferTooSmall = 2,
    /// A pointer is not aligned for its type (for bed memory: see `gb_bed_align()`).
    Misaligned = 3,
    /// The `GbBed*` does not point to a bed made by `gb_bed_init()` (bad magic or header), or the
    /// bed was released by `gb_bed_deinit()`.
    NotInitialized = 4,
    /// A definition struct was not filled by its `gb_*_def_default()` function (bad cookie).
    UninitializedDef = 5,
    /// An enum-valued `uint32_t` field holds a value outside its enum.
    InvalidEnum = 6,
    /// The call or definition needs a feature this build of the library leaves out (also kernel
    /// `Error::Unsupported`, e.g. a finite sliding friction without the `sliding` feature).
    Unsupported = 7,
    /// A panic was caught at the boundary (reserved: this build aborts on panic instead).
    Panic = 8,
    /// The bed is of the wrong kind for the call: a critical-angle bed given to a `gb_cd_*`
    /// function, or a contact-dynamics bed given to `gb_bed_deposit` or a snapshot function.
    WrongKind = 9,
    /// A contact-dynamics step needs more contacts than the bed's contact capacity
    /// (`gb_cd_info()` reports how many it needed). `gb_cd_step` is refused with the bed
    /// unchanged; `gb_cd_deposit` and `gb_cd_relax` stop at the refused step (see their docs).
    ContactCapacityExceeded = 10,
    /// A floating-point parameter is NaN or infinite (kernel `Error::NonFinite`).
    NonFinite = 100,
    /// The critical angle is outside [0, 90] degrees (kernel `Error::ThetaOutOfRange`).
    ThetaOutOfRange = 101,
    /// A radius is zero or negative, `radius_max < radius`, or the smallest radius is below
    /// width / 1e6 (kernel `Error::InvalidRadius`).
    InvalidRadius = 102,
    /// The bed is narrower than two of its largest diameters (kernel `Error::WidthTooSmall`).
    WidthTooSmall = 103,
    /// The width is not a whole number of base diameters (kernel `Error::WidthNotMultiple`).
    WidthNotMultiple = 104,
    /// Some other parameter is outside its documented range (kernel `Error::InvalidArgument`).
    InvalidArgument = 105,
    /// Not enough room left in the bed for the requested disks (kernel
    /// `Error::CapacityExceeded`).
    CapacityExceeded = 106,
    /// The bed's storage is smaller than its definition needs (kernel `Error::StorageTooSmall`).
    StorageTooSmall = 107,
    /// The bed is too thin for the density band (kernel `Error::BandEmpty`).
    BandEmpty = 108,
    /// A snapshot is truncated, corrupted, or of another version or layout (kernel
    /// `Error::BadSnapshot`).
    BadSnapshot = 109,
    /// An internal invariant does not hold: a granbed bug, never a user error (kernel
    /// `Error::Invariant`; validation builds only).
    Invariant = 110,
}

impl From<Error> for GbStatus {
    fn from(e: Error) -> Self {
        match e {
            Error::NonFinite => GbStatus::NonFinite,
            Error::ThetaOutOfRange => GbStatus::ThetaOutOfRange,
            Error::InvalidRadius => GbStatus::InvalidRadius,
            Error::WidthTooSmall => GbStatus::WidthTooSmall,
            Error::WidthNotMultiple => GbStatus::WidthNotMultiple,
            Error::InvalidArgument => GbStatus::InvalidArgument,
            Error::CapacityExceeded => GbStatus::CapacityExceeded,
            Error::StorageTooSmall => GbStatus::StorageTooSmall,
            Error::BandEmpty => GbStatus::BandEmpty,
            Error::BadSnapshot => GbStatus::BadSnapshot,
            Error::Invariant(_) => GbStatus::Invariant,
            Error::Unsupported => GbStatus::Unsupported,
        }
    }
}

/// Every status, in number order (`gb_status_string` and the tests). Not `pub`: cbindgen would
/// export it as a macro.
pub(crate) const ALL_STATUSES: [GbStatus; 22] = [
    GbStatus::Ok,
    GbStatus::NullArgument,
    GbStatus::BufferTooSmall,
    GbStatus::Misaligned,
    GbStatus::NotInitialized,
    GbStatus::UninitializedDef,
    GbStatus::InvalidEnum,
    GbStatus::Unsupported,
    GbStatus::Panic,
    GbStatus::WrongKind,
    GbStatus::ContactCapacityExceeded,
    GbStatus::NonFinite,
    GbStatus::ThetaOutOfRange,
    GbStatus::InvalidRadius,
    GbStatus::WidthTooSmall,
    GbStatus::WidthNotMultiple,
    GbStatus::InvalidArgument,
    GbStatus::CapacityExceeded,
    GbStatus::StorageTooSmall,
    GbStatus::BandEmpty,
    GbStatus::BadSnapshot,
    GbStatus::Invariant,
];

impl GbStatus {
    /// The status with number `v`, if there is one.
    pub fn from_u32(v: u32) -> Option<GbStatus> {
        ALL_STATUSES.iter().copied().find(|s| *s as u32 == v)
    }

    /// Static, NUL-terminated text. Kernel statuses use the kernel's own wording
    /// (`Error::as_str`; a unit test keeps the two equal).
    pub const fn text(self) -> &'static CStr {
        match self {
            GbStatus::Ok => c"success",
            GbStatus::NullArgument => c"a required pointer argument is NULL",
            GbStatus::BufferTooSmall => c"output buffer too small",
            GbStatus::Misaligned => c"pointer not aligned for its type",
            GbStatus::NotInitialized => c"not a bed made by gb_bed_init (bad magic or header)",
            GbStatus::UninitializedDef => c"definition not filled by its gb_*_def_default function",
            GbStatus::InvalidEnum => c"enum value out of range",
            GbStatus::Unsupported => c"not supported by this build",
            GbStatus::Panic => c"internal error (panic)",
            GbStatus::WrongKind => {
                c"bed of the wrong kind (critical-angle vs contact-dynamics) for this function"
            }
            GbStatus::ContactCapacityExceeded => {
                c"contact capacity of the contact-dynamics bed exhausted"
            }
            GbStatus::NonFinite => c"a parameter is NaN or infinite",
            GbStatus::ThetaOutOfRange => c"critical angle outside [0, 90] degrees",
            GbStatus::InvalidRadius => c"radius must be positive, radius_max >= radius, and the smallest radius at least width / 1e6",
            GbStatus::WidthTooSmall => c"width must be at least two of the largest diameters",
            GbStatus::WidthNotMultiple => c"width must be a whole number of base diameters",
            GbStatus::InvalidArgument => c"a parameter is outside its documented range",
            GbStatus::CapacityExceeded => c"disk capacity exhausted",
            GbStatus::StorageTooSmall => c"storage too small for this bed definition",
            GbStatus::BandEmpty => c"bed too thin for the density band",
            GbStatus::BadSnapshot => {
                c"snapshot truncated, corrupted, or of another version or layout"
            }
            GbStatus::Invariant => c"internal invariant violated (a granbed bug; please report it)",
        }
    }
}

/// Text of the status number `status`: static, NUL-terminated, never NULL, never to be freed.
/// An unknown number gives `"unknown status"`.
#[unsafe(no_mangle)]
pub extern "C" fn gb_status_string(status: u32) -> *const c_char {
    match GbStatus::from_u32(status) {
        Some(s) => s.text().as_ptr(),
        None => c"unknown status".as_ptr(),
    }
}

/// The library version as static, NUL-terminated text (`"MAJOR.MINOR.PATCH"`, equal to the
/// header's `GB_VERSION_STRING`). Never NULL, never to be freed.
#[unsafe(no_mangle)]
pub extern "C" fn gb_version() -> *const c_char {
    VERSION.as_ptr()
}

/// The crate version with a terminating NUL.
pub(crate) const VERSION: &CStr =
    match CStr::from_bytes_with_nul(concat!(env!("CARGO_PKG_VERSION"), "\0").as_bytes()) {
        Ok(s) => s,
        Err(_) => panic!("version contains a NUL"),
    };
