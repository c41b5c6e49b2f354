// SPDX-License-Identifier: MIT OR Apache-2.0
//! Hooks for the fuzz harness (`fuzz/`, feature `fuzzing`): what a C caller cannot see but a
//! fuzz property needs. Not part of the C ABI (no `extern "C"`, not in the header).

use crate::bed::{GbBed, view};
use crate::status::GbStatus;

/// Why [`check_bed`] failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CheckError {
    /// `bed` is not a live bed (the status any reader would return).
    Status(GbStatus),
    /// The kernel's check failed (`Error::Invariant` naming what broke).
    Kernel(kernel::Error),
}

/// The kernel's whole-bed invariant check (`validate::check_bed`: finite state, disks in the
/// domain, no overlap beyond the tolerance, grid and counters consistent) on a bed of the C ABI.
///
/// # Safety
/// As `gb_bed_len`.
pub unsafe fn check_bed(bed: *const GbBed) -> Result<(), CheckError> {
    // Safety: forwarded contract.
    let (b, _) = unsafe { view(bed) }.map_err(CheckError::Status)?;
    kernel::validate::check_bed(&b).map_err(CheckError::Kernel)
}
