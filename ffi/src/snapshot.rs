// SPDX-License-Identifier: MIT OR Apache-2.0
//! Snapshots through the C ABI: save a bed into a caller buffer, restore it into caller memory,
//! continue bit for bit (the kernel's `snapshot` module, format version 1).
//!
//! Shaped like `gb_bed_size`/`gb_bed_init`: the caller owns every byte.
//! - `gb_bed_snapshot_size(bed)` says how long the snapshot is; `gb_bed_snapshot_save` writes
//!   it into `[buf, buf + len)`. The bytes are plain data, alignment 1, little-endian on every
//!   target: write them to a file, read them back on another machine.
//! - `gb_bed_snapshot_restore_size(snapshot, capacity)` says how much bed memory a restore
//!   needs, as `gb_bed_size` does for a new bed; `gb_bed_snapshot_restore` places the restored
//!   bed there, as `gb_bed_init` does. `capacity = 0` means the capacity the bed was saved with;
//!   any capacity from the saved disk count up is allowed (a bed may grow on restore).
//!
//! A restore reads and checks the whole snapshot (magic, version, kind, layout hash, length,
//! checksum, definition, counts, every disk) before it writes a byte of `mem`: a truncated,
//! corrupted or wrong-version snapshot gives `GB_STATUS_BAD_SNAPSHOT`, a whole, valid snapshot
//! of a CD bed `GB_STATUS_WRONG_KIND`, a capacity below the saved disk count
//! `GB_STATUS_CAPACITY_EXCEEDED`, and in every case `mem` (and a bed living there) is left
//! untouched.
//!
//! What the checksum protects against is accidental damage. Like the bed memory itself, a
//! snapshot is trusted: bytes forged with a correct checksum but inconsistent content
//! (overlapping disks, say) that pass the per-disk checks give a bed that every function still
//! handles safely (statuses, no undefined behaviour; the fuzz targets check this), but whose
//! geometry is whatever was forged. `docs/reliability.md` says more.
//!
//! Contact-dynamics beds have their own, typed functions (`gb_cd_snapshot_*`,
//! `cd_snapshot.rs`): these refuse a CD bed, and a whole, valid CD snapshot, with
//! `GB_STATUS_WRONG_KIND`.

use crate::bed::{BED_ALIGN, BED_MAGIC, Block, GbBed, Header, KIND_CA, Span, plan, view_ca};
use crate::ptr;
use crate::status::GbStatus;
use core::ffi::c_void;
use kernel::{BedRef, BedState, Disk, Layout};

/// The kernel's snapshot functions, or `GB_STATUS_UNSUPPORTED` in a build without the
/// `snapshot` feature (the functions stay in the header either way).
mod k {
    use super::*;

    /// What the restore needs to know about a snapshot.
    pub(super) struct Info {
        pub(super) def: kernel::BedDef,
        pub(super) len: usize,
        pub(super) capacity: usize,
    }

    #[cfg(feature = "snapshot")]
    pub(super) fn size(b: &BedRef<'_>) -> Result<usize, GbStatus> {
        Ok(kernel::snapshot::size(b))
    }
    #[cfg(feature = "snapshot")]
    pub(super) fn save(b: &BedRef<'_>, out: &mut [u8]) -> Result<usize, GbStatus> {
        Ok(kernel::snapshot::save(b, out)?)
    }
    #[cfg(feature = "snapshot")]
    pub(super) fn info(bytes: &[u8]) -> Result<Info, GbStatus> {
        // A whole, valid snapshot of a CD bed is of the wrong kind here, not damaged.
        let i = kernel::snapshot::info(bytes).map_err(|e| {
            #[cfg(feature = "cd")]
            if crate::cd_snapshot::is_cd_snapshot(bytes) {
                return GbStatus::WrongKind;
            }
            GbStatus::from(e)
        })?;
        if i.kind != kernel::snapshot::KIND_CA {
            return Err(GbStatus::BadSnapshot);
        }
        Ok(Info {
            def: i.def,
            len: i.len,
            capacity: i.capacity,
        })
    }
    #[cfg(feature = "snapshot")]
    pub(super) fn restore(
        bytes: &[u8],
        state: &mut BedState,
        disks: &mut [Disk],
        next: &mut [u32],
        grid: &mut [u32],
        layout: &Layout,
    ) -> Result<(), GbStatus> {
        kernel::snapshot::restore(bytes, state, disks, next, grid, layout)?;
        Ok(())
    }

    #[cfg(not(feature = "snapshot"))]
    pub(super) fn size(_: &BedRef<'_>) -> Result<usize, GbStatus> {
        Err(GbStatus::Unsupported)
    }
    #[cfg(not(feature = "snapshot"))]
    pub(super) fn save(_: &BedRef<'_>, _: &mut [u8]) -> Result<usize, GbStatus> {
        Err(GbStatus::Unsupported)
    }
    #[cfg(not(feature = "snapshot"))]
    pub(super) fn info(_: &[u8]) -> Result<Info, GbStatus> {
        Err(GbStatus::Unsupported)
    }
    #[cfg(not(feature = "snapshot"))]
    pub(super) fn restore(
        _: &[u8],
        _: &mut BedState,
        _: &mut [Disk],
        _: &mut [u32],
        _: &mut [u32],
        _: &Layout,
    ) -> Result<(), GbStatus> {
        Err(GbStatus::Unsupported)
    }
}

/// The snapshot bytes `[p, p + len)` as a slice, after the NULL and length checks.
///
/// # Safety
/// When non-NULL, `p` must point to `len` readable bytes that stay unchanged for `'a`.
pub(crate) unsafe fn snapshot_bytes<'a>(
    p: *const c_void,
    len: usize,
) -> Result<&'a [u8], GbStatus> {
    if p.is_null() {
        return Err(GbStatus::NullArgument);
    }
    if len > isize::MAX as usize {
        return Err(GbStatus::InvalidArgument);
    }
    // Safety: non-NULL, `u8` needs no alignment, `len <= isize::MAX` (checked); readability of
    // `len` bytes is the caller's contract.
    Ok(unsafe { core::slice::from_raw_parts(p.cast::<u8>(), len) })
}

/// Everything a restore of `bytes` with `capacity` (0 = saved) needs, all checked, nothing
/// written: the definition, the target layout and the block header.
fn plan_restore(
    bytes: &[u8],
    capacity: usize,
) -> Result<(kernel::BedDef, Layout, Header), GbStatus> {
    let info = k::info(bytes)?;
    let capacity = if capacity == 0 {
        info.capacity
    } else {
        capacity
    };
    if capacity < info.len {
        return Err(GbStatus::CapacityExceeded);
    }
    let layout = Layout::for_def(&info.def, capacity)?;
    let head =
        plan(KIND_CA, layout.capacity, layout.grid_words).ok_or(GbStatus::InvalidArgument)?;
    Ok((info.def, layout, head))
}

/// Exact number of bytes `gb_bed_snapshot_save()` writes for this bed.
///
/// # Safety
/// `bed` as in `gb_bed_len` (a reader); `out_bytes` must be NULL or point to a writable
/// `size_t` outside the bed. Calling with NULL is fine. `*out_bytes` is written only on success.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_snapshot_size(
    bed: *const GbBed,
    out_bytes: *mut usize,
) -> GbStatus {
    ptr::status((|| {
        let out = ptr::output(out_bytes)?;
        // Safety: forwarded contract.
        let (b, span) = unsafe { view_ca(bed) }?;
        span.disjoint(out.cast_const(), 1)?;
        let n = k::size(&b)?;
        // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
        unsafe { out.write(n) };
        Ok(())
    })())
}

/// Writes a snapshot of the bed into `[buf, buf + len)` and sets `*out_written` to its length
/// (`gb_bed_snapshot_size()`); bytes after it are left alone. The bed is not changed.
///
/// `len` below the snapshot size gives `GB_STATUS_BUFFER_TOO_SMALL` and writes nothing; `buf`
/// may be NULL only with `len == 0` (which is then too small). A buffer overlapping the bed is
/// refused (`GB_STATUS_INVALID_ARGUMENT`). `buf` needs no alignment.
///
/// # Safety
/// `bed` as in `gb_bed_len`; `buf` must be NULL (with `len == 0`) or point to `len` writable
/// bytes; `out_written` must be NULL or point to a writable `size_t` outside the bed.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_snapshot_save(
    bed: *const GbBed,
    buf: *mut c_void,
    len: usize,
    out_written: *mut usize,
) -> GbStatus {
    ptr::status((|| {
        let buf = buf.cast::<u8>();
        ptr::buffer(buf, len)?;
        let out = ptr::output(out_written)?;
        // Safety: forwarded contract.
        let (b, span) = unsafe { view_ca(bed) }?;
        span.disjoint(buf.cast_const(), len)?;
        span.disjoint(out.cast_const(), 1)?;
        // Safety: `buf` passed `ptr::buffer` and lies outside the bed (checks above); its
        // `len` bytes are writable (contract).
        let dst = unsafe { ptr::zeroed_prefix(buf, len, k::size(&b)?)? };
        let n = k::save(&b, dst)?;
        // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
        unsafe { out.write(n) };
        Ok(())
    })())
}

/// Exact number of bytes of bed memory `gb_bed_snapshot_restore()` needs to restore
/// `[snapshot, snapshot + snapshot_len)` with room for `capacity` disks (base included;
/// 0 = the capacity the bed was saved with); a multiple of `gb_bed_align()`.
///
/// Fails as `gb_bed_snapshot_restore()` does on the snapshot and the capacity
/// (`GB_STATUS_BAD_SNAPSHOT`, `GB_STATUS_CAPACITY_EXCEEDED`, `GB_STATUS_INVALID_ARGUMENT`).
///
/// # Safety
/// `snapshot` must be NULL or point to `snapshot_len` readable bytes; `out_bytes` must be NULL
/// or point to a writable `size_t`. `*out_bytes` is written only on success.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_snapshot_restore_size(
    snapshot: *const c_void,
    snapshot_len: usize,
    capacity: usize,
    out_bytes: *mut usize,
) -> GbStatus {
    ptr::status((|| {
        // Safety: forwarded contract.
        let bytes = unsafe { snapshot_bytes(snapshot, snapshot_len) }?;
        let out = ptr::output(out_bytes)?;
        let (_, _, head) = plan_restore(bytes, capacity)?;
        // Safety: non-NULL and aligned (checked); writable per the contract.
        unsafe { out.write(head.bytes) };
        Ok(())
    })())
}

/// Restores the snapshot `[snapshot, snapshot + snapshot_len)` as a bed with room for
/// `capacity` disks (base included; 0 = the capacity it was saved with) in the caller's memory
/// `[mem, mem + len)`, and returns it in `*out` (`*out == mem`). The restored bed continues bit
/// for bit as the saved one would have: same state hash, same later depositions.
///
/// As `gb_bed_init`: `mem` aligned to `gb_bed_align()` (`GB_STATUS_MISALIGNED`), `len` at least
/// `gb_bed_snapshot_restore_size()` (`GB_STATUS_BUFFER_TOO_SMALL`); the library keeps no pointer
/// to `mem` or to the snapshot. A truncated, corrupted, wrong-version or wrong-kind snapshot
/// gives `GB_STATUS_BAD_SNAPSHOT` (a whole, valid CD snapshot `GB_STATUS_WRONG_KIND`: restore
/// it with `gb_cd_snapshot_restore`); a capacity below the saved disk count
/// `GB_STATUS_CAPACITY_EXCEEDED`; a snapshot or `out` inside `[mem, mem + size)`
/// `GB_STATUS_INVALID_ARGUMENT`.
///
/// On failure nothing is written: neither `*out` nor any byte of `mem`, so a bed already in
/// `mem` stays intact. Everything is checked before the first write.
///
/// # Safety
/// Caller owns `mem`, as for `gb_bed_init`; `snapshot` must be NULL or point to `snapshot_len`
/// readable bytes that nothing changes during the call; `out` must be NULL or point to a
/// writable `GbBed*` outside `mem`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_snapshot_restore(
    mem: *mut c_void,
    len: usize,
    snapshot: *const c_void,
    snapshot_len: usize,
    capacity: usize,
    out: *mut *mut GbBed,
) -> GbStatus {
    ptr::status((|| {
        if mem.is_null() {
            return Err(GbStatus::NullArgument);
        }
        // Safety: forwarded contract.
        let bytes = unsafe { snapshot_bytes(snapshot, snapshot_len) }?;
        let out = ptr::output(out)?;
        if !(mem as usize).is_multiple_of(BED_ALIGN) {
            return Err(GbStatus::Misaligned);
        }
        let (def, layout, mut head) = plan_restore(bytes, capacity)?;
        if len < head.bytes {
            return Err(GbStatus::BufferTooSmall);
        }
        let span = Span::of(mem, head.bytes);
        span.disjoint(out.cast_const(), 1)?;
        span.disjoint(bytes.as_ptr(), bytes.len())?;
        let state = BedState::new(&def, &layout)?;

        // Everything is validated; from here on the memory is written.
        let base = mem.cast::<u8>();
        let blk = mem.cast::<Block>();
        // Safety: as in `gb_bed_init`: `mem` holds at least `head.bytes` writable bytes
        // (contract and check), aligned for `Block`, `Disk` and `u32`; zeroed bytes are valid
        // `Disk`s and `u32`s; the state is moved in with `write`; the regions are disjoint and
        // every pointer derives from `mem`. The snapshot lies outside the block (checked), so
        // the shared slice `bytes` does not alias the unique borrows.
        let done = unsafe {
            core::ptr::write_bytes(base, 0, head.bytes);
            core::ptr::addr_of_mut!((*blk).head).write(head);
            core::ptr::addr_of_mut!((*blk).state).write(state);
            k::restore(
                bytes,
                &mut *core::ptr::addr_of_mut!((*blk).state),
                core::slice::from_raw_parts_mut(
                    base.add(head.disks_off).cast::<Disk>(),
                    head.capacity,
                ),
                core::slice::from_raw_parts_mut(
                    base.add(head.next_off).cast::<u32>(),
                    head.capacity,
                ),
                core::slice::from_raw_parts_mut(
                    base.add(head.grid_off).cast::<u32>(),
                    head.grid_words,
                ),
                &layout,
            )
        };
        // Unreachable: `plan_restore` ran every check the kernel's restore runs. The magic
        // stays 0, so the block is not a bed.
        done?;
        head.magic = BED_MAGIC;
        // Safety: as above; `out` is aligned, writable (contract) and outside the block.
        unsafe {
            core::ptr::addr_of_mut!((*blk).head.magic).write(head.magic);
            out.write(mem.cast::<GbBed>());
        }
        Ok(())
    })())
}
