// SPDX-License-Identifier: MIT OR Apache-2.0
//! Pointer checks shared by every entry point (rustls-ffi's `try_ref!`/`try_slice!` rules,
//! written as functions so each entry point can use `?`).
//!
//! A pointer from C is checked for NULL (`GB_STATUS_NULL_ARGUMENT`) and for the alignment of
//! its type (`GB_STATUS_MISALIGNED`) before anything is read or written through it. What
//! cannot be checked, that it points to memory the caller owns and of the right size, is the
//! `# Safety` contract of each function.

use crate::status::GbStatus;

/// `Ok` when `p` is non-NULL and aligned for `T`.
pub(crate) fn check<T>(p: *const T) -> Result<(), GbStatus> {
    if p.is_null() {
        Err(GbStatus::NullArgument)
    } else if !p.is_aligned() {
        Err(GbStatus::Misaligned)
    } else {
        Ok(())
    }
}

/// An input argument as a shared reference, after [`check`].
///
/// # Safety
/// When non-NULL and aligned, `p` must point to an initialised `T` that stays valid and
/// unchanged for `'a`.
pub(crate) unsafe fn input<'a, T>(p: *const T) -> Result<&'a T, GbStatus> {
    check(p)?;
    // Safety: non-NULL and aligned (checked above); validity is the caller's contract.
    Ok(unsafe { &*p })
}

/// Checks an output pointer; the value is written later, only on success, with `p.write(..)`
/// (never through a reference, since the target may be uninitialised).
pub(crate) fn output<T>(p: *mut T) -> Result<*mut T, GbStatus> {
    check(p)?;
    Ok(p)
}

/// Checks an output buffer `(p, cap)`: `p` may be NULL only when `cap == 0`; otherwise it must
/// be aligned for `T`.
pub(crate) fn buffer<T>(p: *mut T, cap: usize) -> Result<(), GbStatus> {
    if p.is_null() {
        return if cap == 0 {
            Ok(())
        } else {
            Err(GbStatus::NullArgument)
        };
    }
    if !p.is_aligned() {
        return Err(GbStatus::Misaligned);
    }
    Ok(())
}

/// `Ok(())` as `GB_STATUS_OK`, an error as itself.
pub(crate) fn status(r: Result<(), GbStatus>) -> GbStatus {
    match r {
        Ok(()) => GbStatus::Ok,
        Err(s) => s,
    }
}
