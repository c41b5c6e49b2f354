// SPDX-License-Identifier: MIT OR Apache-2.0
//! Hooks for the fuzz harness (`fuzz/`, feature `fuzzing`): what a C caller cannot see but a
//! fuzz property needs. Not part of the C ABI (no `extern "C"`, not in the header).

use crate::bed::{GbBed, view};
use crate::status::GbStatus;

/// The kernel's whole-bed invariant check (`validate::check_bed`: finite state, disks in the
/// domain, no overlap beyond the tolerance, grid and counters consistent) on a bed of the C
/// ABI. `Err(NotInitialized)` etc. when `bed` is not a live bed; `Err(Invariant)` when a check
/// fails.
///
/// # Safety
/// As `gb_bed_len`.
pub unsafe fn check_bed(bed: *const GbBed) -> Result<(), GbStatus> {
    // Safety: forwarded contract.
    let (b, _) = unsafe { view(bed) }?;
    kernel::validate::check_bed(&b)?;
    Ok(())
}
