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

/// The first `need` bytes of the caller's output buffer `(buf, len)`, zeroed, as a slice for
/// a writer that fills them (the snapshot `save` functions); `BufferTooSmall` when `len <
/// need`. Zeroing makes the bytes initialised before the slice is formed.
///
/// # Safety
/// `buf` must have passed [`buffer`] with `len`, point to `len` writable bytes, and overlap
/// no memory borrowed for `'a` (the callers check it lies outside the bed).
pub(crate) unsafe fn zeroed_prefix<'a>(
    buf: *mut u8,
    len: usize,
    need: usize,
) -> Result<&'a mut [u8], GbStatus> {
    if len < need {
        return Err(GbStatus::BufferTooSmall);
    }
    if need == 0 {
        return Ok(&mut []);
    }
    // Safety: `need > 0`, so `len > 0` and `buf` is non-NULL (`buffer`); it points to
    // `len >= need` writable bytes that nothing else borrows (contract).
    Ok(unsafe {
        core::ptr::write_bytes(buf, 0, need);
        core::slice::from_raw_parts_mut(buf, need)
    })
}

/// `Ok(())` as `GB_STATUS_OK`, an error as itself.
pub(crate) fn status(r: Result<(), GbStatus>) -> GbStatus {
    match r {
        Ok(()) => GbStatus::Ok,
        Err(s) => s,
    }
}
