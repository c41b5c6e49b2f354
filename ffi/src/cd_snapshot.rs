// SPDX-License-Identifier: MIT OR Apache-2.0
//! Snapshots of contact-dynamics beds through the C ABI: save a `GbCdBed` into a caller buffer,
//! restore it into caller memory, continue bit for bit (the kernel's `cd::snapshot`: the
//! kernel's snapshot container, kind 2, its own layout hash).
//!
//! The four functions mirror the critical-angle ones (`snapshot.rs`), typed for `GbCdBed`:
//! - `gb_cd_snapshot_size(bed)` says how long the snapshot is; `gb_cd_snapshot_save` writes it
//!   into `[buf, buf + len)`: plain little-endian bytes, alignment 1, portable between machines.
//!   It holds everything the bed is: disks, streams and counters, the CD definition, bodies
//!   (velocities, angles, displacements), the contact list with its impulses (the warm start
//!   of the next step), the quiet-step count, the SWEEP stream and the last step's statistics.
//! - `gb_cd_snapshot_restore_size(snapshot, disk_capacity, contact_capacity)` says how much
//!   memory a restore needs, as `gb_cd_size` does for a new bed; `gb_cd_snapshot_restore`
//!   places the restored bed there, as `gb_cd_init` does. A capacity of 0 means the one the bed
//!   was saved with; any capacity from the saved disk (contact) count up is allowed, and the
//!   bed continues the same way.
//!
//! A restore reads and checks the whole snapshot (header, checksum, both definitions, counts,
//! every disk, body and contact: `kernel::cd::snapshot::info`) and computes the target layout
//! before it writes a byte of `mem`. A truncated, corrupted, wrong-version or wrong-layout
//! snapshot gives `GB_STATUS_BAD_SNAPSHOT`, a valid critical-angle snapshot
//! `GB_STATUS_WRONG_KIND` (restore it with `gb_bed_snapshot_restore`), a capacity below the
//! saved count `GB_STATUS_CAPACITY_EXCEEDED`; in every case `mem`, and a bed living there, is
//! left untouched. A critical-angle bed given to `gb_cd_snapshot_size` or `_save` is
//! `GB_STATUS_WRONG_KIND` (and a CD bed given to `gb_bed_snapshot_*` too, `snapshot.rs`).
//!
//! The checksum guards against accidental damage, not forgery: the same trust rule as CA
//! snapshots (`snapshot.rs`, `docs/reliability.md`).
//!
//! Feature gates: the functions need both `cd` and `snapshot`; without either they stay in the
//! header and return `GB_STATUS_UNSUPPORTED`.

use crate::cd::GbCdBed;
use crate::status::GbStatus;
use core::ffi::c_void;

/// The status of the call in a build with `cd` and `snapshot`, `GB_STATUS_UNSUPPORTED`
/// without (the arguments are then unused).
macro_rules! gated {
    ($call:expr; $($arg:ident),*) => {{
        #[cfg(all(feature = "cd", feature = "snapshot"))]
        {
            $call
        }
        #[cfg(not(all(feature = "cd", feature = "snapshot")))]
        {
            let _ = ($($arg,)*);
            GbStatus::Unsupported
        }
    }};
}

/// `true` when `bytes` are a whole, valid CD snapshot (so a CA reader refusing them says
/// `GB_STATUS_WRONG_KIND` rather than `GB_STATUS_BAD_SNAPSHOT`).
#[cfg(all(feature = "cd", feature = "snapshot"))]
pub(crate) fn is_cd_snapshot(bytes: &[u8]) -> bool {
    kernel::cd::snapshot::info(bytes).is_ok()
}

#[cfg(all(feature = "cd", feature = "snapshot"))]
mod imp {
    use super::*;
    use crate::bed::{BED_ALIGN, BED_MAGIC, Header, Span};
    use crate::cd::{CdBlock, CdHeader, cd_plan, view};
    use crate::ptr;
    use crate::snapshot::snapshot_bytes;
    use kernel::cd::snapshot as cds;
    use kernel::cd::{Body, CdContact, CdLayout, CdState, Slot};
    use kernel::{BedDef, BedState, CdDef, Disk};

    /// Everything a restore needs, all checked, nothing written.
    pub(super) struct Plan {
        bed_def: BedDef,
        cd_def: CdDef,
        layout: CdLayout,
        head: Header,
        cd: CdHeader,
    }

    /// The snapshot's own refusal, or `GB_STATUS_WRONG_KIND` for a whole, valid CA snapshot.
    fn refusal(bytes: &[u8], e: kernel::Error) -> GbStatus {
        if e == kernel::Error::BadSnapshot && kernel::snapshot::info(bytes).is_ok() {
            GbStatus::WrongKind
        } else {
            e.into()
        }
    }

    /// Checks `bytes` and plans the block for `disk_capacity` / `contact_capacity` (0 = saved).
    pub(super) fn plan(
        bytes: &[u8],
        disk_capacity: usize,
        contact_capacity: usize,
    ) -> Result<Plan, GbStatus> {
        let i = cds::info(bytes).map_err(|e| refusal(bytes, e))?;
        let dcap = if disk_capacity == 0 {
            i.capacity
        } else {
            disk_capacity
        };
        let ccap = if contact_capacity == 0 {
            i.contact_capacity
        } else {
            contact_capacity
        };
        if dcap < i.len || ccap < i.contacts {
            return Err(GbStatus::CapacityExceeded);
        }
        let layout = CdLayout::for_def(&i.bed_def, &i.cd_def, dcap, ccap)?;
        let (head, cd) = cd_plan(layout.bed.capacity, layout.bed.grid_words, layout.contacts)
            .ok_or(GbStatus::InvalidArgument)?;
        // The states the restore starts from: fail here, before anything is written.
        BedState::new(&i.bed_def, &layout.bed)?;
        CdState::new(&i.bed_def, &i.cd_def, &layout)?;
        Ok(Plan {
            bed_def: i.bed_def,
            cd_def: i.cd_def,
            layout,
            head,
            cd,
        })
    }

    pub(super) unsafe fn size(bed: *const GbCdBed, out_bytes: *mut usize) -> GbStatus {
        ptr::status((|| {
            let out = ptr::output(out_bytes)?;
            // Safety: forwarded contract.
            let (b, span) = unsafe { view(bed) }?;
            span.disjoint(out.cast_const(), 1)?;
            let n = cds::size(&b);
            // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
            unsafe { out.write(n) };
            Ok(())
        })())
    }

    pub(super) unsafe fn save(
        bed: *const GbCdBed,
        buf: *mut c_void,
        len: usize,
        out_written: *mut usize,
    ) -> GbStatus {
        ptr::status((|| {
            let buf = buf.cast::<u8>();
            ptr::buffer(buf, len)?;
            let out = ptr::output(out_written)?;
            // Safety: forwarded contract.
            let (b, span) = unsafe { view(bed) }?;
            span.disjoint(buf.cast_const(), len)?;
            span.disjoint(out.cast_const(), 1)?;
            // Safety: `buf` passed `ptr::buffer` and lies outside the bed (checks above); its
            // `len` bytes are writable (contract).
            let dst = unsafe { ptr::zeroed_prefix(buf, len, cds::size(&b))? };
            let n = cds::save(&b, dst)?;
            // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
            unsafe { out.write(n) };
            Ok(())
        })())
    }

    pub(super) unsafe fn restore_size(
        snapshot: *const c_void,
        snapshot_len: usize,
        disk_capacity: usize,
        contact_capacity: usize,
        out_bytes: *mut usize,
    ) -> GbStatus {
        ptr::status((|| {
            // Safety: forwarded contract.
            let bytes = unsafe { snapshot_bytes(snapshot, snapshot_len) }?;
            let out = ptr::output(out_bytes)?;
            let p = plan(bytes, disk_capacity, contact_capacity)?;
            // Safety: non-NULL and aligned (checked); writable per the contract.
            unsafe { out.write(p.head.bytes) };
            Ok(())
        })())
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn restore(
        mem: *mut c_void,
        len: usize,
        snapshot: *const c_void,
        snapshot_len: usize,
        disk_capacity: usize,
        contact_capacity: usize,
        out: *mut *mut GbCdBed,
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
            let Plan {
                bed_def,
                cd_def,
                layout,
                mut head,
                cd: c,
            } = plan(bytes, disk_capacity, contact_capacity)?;
            if len < head.bytes {
                return Err(GbStatus::BufferTooSmall);
            }
            let span = Span::of(mem, head.bytes);
            span.disjoint(out.cast_const(), 1)?;
            span.disjoint(bytes.as_ptr(), bytes.len())?;
            let bstate = BedState::new(&bed_def, &layout.bed)?;
            let cstate = CdState::new(&bed_def, &cd_def, &layout)?;

            // Everything is validated; from here on the memory is written.
            let base = mem.cast::<u8>();
            let blk = mem.cast::<CdBlock>();
            // Safety: as in `gb_cd_init`: `mem` holds at least `head.bytes` writable bytes
            // (contract and check), aligned for every part (BED_ALIGN; the offsets are
            // multiples of the alignments). All-zero bytes are valid `Disk`s and `u32`s; the
            // bodies, contacts and slots are written with their ZERO values and the states
            // moved in with `write` before any reference to them is formed. The regions are
            // disjoint and every pointer derives from `mem`; the snapshot lies outside the
            // block (checked), so the shared slice `bytes` does not alias the unique borrows.
            let done = unsafe {
                core::ptr::write_bytes(base, 0, head.bytes);
                core::ptr::addr_of_mut!((*blk).head).write(head);
                core::ptr::addr_of_mut!((*blk).state).write(bstate);
                core::ptr::addr_of_mut!((*blk).cd).write(c);
                core::ptr::addr_of_mut!((*blk).cd_state).write(cstate);
                let bodies = base.add(c.bodies_off).cast::<Body>();
                for k in 0..head.capacity {
                    bodies.add(k).write(Body::ZERO);
                }
                let contacts = base.add(c.contacts_off).cast::<CdContact>();
                let slots = base.add(c.slots_off).cast::<Slot>();
                for k in 0..c.contacts {
                    contacts.add(k).write(CdContact::ZERO);
                    slots.add(k).write(Slot::ZERO);
                }
                cds::restore(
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
                    &mut *core::ptr::addr_of_mut!((*blk).cd_state),
                    core::slice::from_raw_parts_mut(bodies, head.capacity),
                    core::slice::from_raw_parts_mut(contacts, c.contacts),
                    core::slice::from_raw_parts_mut(slots, c.contacts),
                    &layout,
                )
                .map(|_| ())
            };
            // Unreachable: `plan` ran every check the kernel's restore runs. The magic stays
            // 0, so the block is not a bed.
            done?;
            head.magic = BED_MAGIC;
            // Safety: as above; `out` is aligned, writable (contract) and outside the block.
            unsafe {
                core::ptr::addr_of_mut!((*blk).head.magic).write(head.magic);
                out.write(mem.cast::<GbCdBed>());
            }
            Ok(())
        })())
    }
}

/// Exact number of bytes `gb_cd_snapshot_save()` writes for this CD bed.
///
/// A critical-angle bed gives `GB_STATUS_WRONG_KIND` (use `gb_bed_snapshot_size`).
///
/// # Safety
/// `bed` as in `gb_cd_state_hash` (a reader); `out_bytes` must be NULL or point to a writable
/// `size_t` outside the bed. `*out_bytes` is written only on success.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_snapshot_size(
    bed: *const GbCdBed,
    out_bytes: *mut usize,
) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::size(bed, out_bytes) }; bed, out_bytes)
}

/// Writes a snapshot of the CD bed into `[buf, buf + len)` and sets `*out_written` to its
/// length (`gb_cd_snapshot_size()`); bytes after it are left alone. The bed is not changed.
///
/// `len` below the snapshot size gives `GB_STATUS_BUFFER_TOO_SMALL` and writes nothing; `buf`
/// may be NULL only with `len == 0` (which is then too small). A buffer overlapping the bed is
/// refused (`GB_STATUS_INVALID_ARGUMENT`). `buf` needs no alignment. Take snapshots between
/// calls: a `gb_cd_deposit(bed, n)` is one call (drive a deposition with smaller `n` to cut it
/// more finely).
///
/// # Safety
/// `bed` as in `gb_cd_state_hash`; `buf` must be NULL (with `len == 0`) or point to `len`
/// writable bytes; `out_written` must be NULL or point to a writable `size_t` outside the bed.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_snapshot_save(
    bed: *const GbCdBed,
    buf: *mut c_void,
    len: usize,
    out_written: *mut usize,
) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::save(bed, buf, len, out_written) }; bed, buf, len, out_written)
}

/// Exact number of bytes of memory `gb_cd_snapshot_restore()` needs to restore
/// `[snapshot, snapshot + snapshot_len)` with room for `disk_capacity` disks (base included)
/// and `contact_capacity` contacts (0 = the capacity the bed was saved with, for each); a
/// multiple of `gb_cd_align()`, equal to `gb_cd_size()` of the saved definitions and these
/// capacities.
///
/// Fails as `gb_cd_snapshot_restore()` does on the snapshot and the capacities
/// (`GB_STATUS_BAD_SNAPSHOT`, `GB_STATUS_WRONG_KIND`, `GB_STATUS_CAPACITY_EXCEEDED`,
/// `GB_STATUS_INVALID_ARGUMENT`).
///
/// # Safety
/// `snapshot` must be NULL or point to `snapshot_len` readable bytes; `out_bytes` must be NULL
/// or point to a writable `size_t`. `*out_bytes` is written only on success.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_snapshot_restore_size(
    snapshot: *const c_void,
    snapshot_len: usize,
    disk_capacity: usize,
    contact_capacity: usize,
    out_bytes: *mut usize,
) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe {
        imp::restore_size(snapshot, snapshot_len, disk_capacity, contact_capacity, out_bytes)
    }; snapshot, snapshot_len, disk_capacity, contact_capacity, out_bytes)
}

/// Restores the CD snapshot `[snapshot, snapshot + snapshot_len)` as a CD bed with room for
/// `disk_capacity` disks and `contact_capacity` contacts (0 = the saved capacity, for each) in
/// the caller's memory `[mem, mem + len)`, and returns it in `*out` (`*out == mem`). The
/// restored bed continues bit for bit as the saved one would have: same `gb_cd_state_hash`,
/// same later steps, depositions and relaxations (the warm start and the quiet-step count
/// are part of the snapshot).
///
/// As `gb_cd_init`: `mem` aligned to `gb_cd_align()` (`GB_STATUS_MISALIGNED`), `len` at least
/// `gb_cd_snapshot_restore_size()` (`GB_STATUS_BUFFER_TOO_SMALL`); the library keeps no pointer
/// to `mem` or to the snapshot. A truncated, corrupted, wrong-version or wrong-layout snapshot
/// gives `GB_STATUS_BAD_SNAPSHOT`; a valid critical-angle snapshot `GB_STATUS_WRONG_KIND`; a
/// capacity below the saved disk or contact count `GB_STATUS_CAPACITY_EXCEEDED`; a capacity
/// `gb_cd_size` refuses `GB_STATUS_INVALID_ARGUMENT`; a snapshot or `out` inside
/// `[mem, mem + size)` `GB_STATUS_INVALID_ARGUMENT`.
///
/// On failure nothing is written: neither `*out` nor any byte of `mem`, so a bed already in
/// `mem` stays intact. Everything is checked before the first write.
///
/// # Safety
/// Caller owns `mem`, as for `gb_cd_init`; `snapshot` must be NULL or point to `snapshot_len`
/// readable bytes that nothing changes during the call; `out` must be NULL or point to a
/// writable `GbCdBed*` outside `mem`.
#[allow(clippy::too_many_arguments)]
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_snapshot_restore(
    mem: *mut c_void,
    len: usize,
    snapshot: *const c_void,
    snapshot_len: usize,
    disk_capacity: usize,
    contact_capacity: usize,
    out: *mut *mut GbCdBed,
) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe {
        imp::restore(mem, len, snapshot, snapshot_len, disk_capacity, contact_capacity, out)
    }; mem, len, snapshot, snapshot_len, disk_capacity, contact_capacity, out)
}

/// Rust-side tests of the CD snapshot functions, called the way C calls them (raw pointers);
/// tiny scenes under Miri (`cargo +nightly miri test -p granbed-ffi cd_snapshot`). The
/// exhaustive byte-by-byte cases are `tests/c_abi/cd_snapshot.c`.
#[cfg(all(test, feature = "cd", feature = "snapshot"))]
mod tests {
    use super::*;
    use crate::bed::*;
    use crate::cd::*;
    use crate::def::*;
    use crate::snapshot::*;
    use core::ptr::{null, null_mut};
    use std::vec;
    use std::vec::Vec;

    /// CA disks placed by `gb_cd_init`, disks of the first CD deposition call, of the second,
    /// steps after. Under Miri no CD deposition (it is the solver's loops that are slow to
    /// interpret, not the pointer code Miri checks): two CA disks and single steps.
    const CA: usize = if cfg!(miri) { 2 } else { 0 };
    const FIRST: usize = if cfg!(miri) { 0 } else { 3 };
    const SECOND: usize = if cfg!(miri) { 0 } else { 3 };
    const STEPS: usize = if cfg!(miri) { 1 } else { 4 };
    /// Every `SKIP`-th byte is flipped and every `SKIP`-th length cut (all of them natively).
    const SKIP: usize = if cfg!(miri) { 331 } else { 1 };
    /// Bytes of the fresh target memory of the refusal tests (more than any bed here needs).
    const ROOM: usize = if cfg!(miri) { 1 << 13 } else { 1 << 16 };
    const PATTERN: u64 = 0x5A5A_5A5A_5A5A_5A5A;

    fn defs() -> (GbBedDef, GbCdDef) {
        let mut d = gb_bed_def_default();
        d.width = if cfg!(miri) { 4.0 } else { 8.0 };
        d.seed = 11;
        let mut c = gb_cd_def_default();
        if cfg!(miri) {
            // The pointer code is what Miri checks, not the solver.
            c.max_sweeps = 20;
            c.cold_max_sweeps = 20;
            c.settle_max_steps = 3;
            c.krylov = 0;
        }
        (d, c)
    }

    /// 8-aligned memory filled with `PATTERN`.
    struct Mem(Vec<u64>);
    impl Mem {
        fn new(bytes: usize) -> Mem {
            Mem(vec![PATTERN; bytes.div_ceil(8).max(1)])
        }
        fn ptr(&mut self) -> *mut c_void {
            self.0.as_mut_ptr().cast()
        }
        fn untouched(&self) -> bool {
            self.0.iter().all(|&w| w == PATTERN)
        }
    }

    fn caps() -> (usize, usize) {
        let (d, _) = defs();
        let mut base = 0;
        // Safety: live locals.
        let s = unsafe { gb_bed_def_base_count(&d, &mut base) };
        assert_eq!(s, GbStatus::Ok);
        let cap = base + CA + FIRST + SECOND + 1;
        (cap, 3 * cap + 64)
    }

    /// A CD bed of the scene: `CA` CA disks, `FIRST` CD disks, one step (so that the contact
    /// list holds impulses).
    fn bed() -> (Mem, *mut GbCdBed) {
        let (d, c) = defs();
        let (cap, ccap) = caps();
        let mut n = 0;
        // Safety: live locals.
        let s = unsafe { gb_cd_size(&d, &c, cap, ccap, &mut n) };
        assert_eq!(s, GbStatus::Ok);
        let mut m = Mem::new(n);
        let mut b = null_mut();
        let mut run = GbRunSummary::default();
        // Safety: `m` holds `n` writable, aligned bytes; live locals.
        unsafe {
            assert_eq!(
                gb_cd_init(m.ptr(), n, &d, &c, cap, ccap, CA, &mut b),
                GbStatus::Ok
            );
            assert_eq!(gb_cd_deposit(b, FIRST, &mut run), GbStatus::Ok);
            assert_eq!(gb_cd_step(b, &mut GbStepStats::default()), GbStatus::Ok);
        }
        (m, b)
    }

    fn hash(b: *const GbCdBed) -> u64 {
        let mut h = 0;
        // Safety: `b` is a live CD bed, `h` a live local.
        assert_eq!(unsafe { gb_cd_state_hash(b, &mut h) }, GbStatus::Ok);
        h
    }

    fn save(b: *const GbCdBed) -> Vec<u8> {
        let mut n = 0;
        // Safety: live bed and locals; `v` holds the lengths passed.
        unsafe {
            assert_eq!(gb_cd_snapshot_size(b, &mut n), GbStatus::Ok);
            let mut v = vec![0xEEu8; n + 1];
            let mut w = 77;
            assert_eq!(
                gb_cd_snapshot_save(b, v.as_mut_ptr().cast(), n - 1, &mut w),
                GbStatus::BufferTooSmall
            );
            assert!(
                w == 77 && v.iter().all(|&x| x == 0xEE),
                "written on failure"
            );
            // Odd address: no alignment needed.
            assert_eq!(
                gb_cd_snapshot_save(b, v.as_mut_ptr().add(1).cast(), n, &mut w),
                GbStatus::Ok
            );
            assert_eq!(w, n);
            v.remove(0);
            v
        }
    }

    /// Restores `s` with the given capacities into fresh memory of exactly the size asked.
    fn restore(s: &[u8], cap: usize, ccap: usize) -> (Mem, *mut GbCdBed) {
        let mut need = 0;
        let mut b = null_mut();
        // Safety: live slice and locals; `m` holds `need` bytes.
        unsafe {
            assert_eq!(
                gb_cd_snapshot_restore_size(s.as_ptr().cast(), s.len(), cap, ccap, &mut need),
                GbStatus::Ok
            );
            let mut m = Mem::new(need);
            assert_eq!(
                gb_cd_snapshot_restore(
                    m.ptr(),
                    need - 8,
                    s.as_ptr().cast(),
                    s.len(),
                    cap,
                    ccap,
                    &mut b
                ),
                GbStatus::BufferTooSmall
            );
            assert!(m.untouched() && b.is_null());
            assert_eq!(
                gb_cd_snapshot_restore(
                    m.ptr(),
                    need,
                    s.as_ptr().cast(),
                    s.len(),
                    cap,
                    ccap,
                    &mut b
                ),
                GbStatus::Ok
            );
            assert_eq!(b.cast::<c_void>(), m.ptr());
            (m, b)
        }
    }

    /// The rest of the run: steps, a second deposition call, steps again.
    fn finish(b: *mut GbCdBed) -> u64 {
        let mut st = GbStepStats::default();
        let mut run = GbRunSummary::default();
        // Safety: `b` is a live CD bed; live locals.
        unsafe {
            for _ in 0..STEPS {
                assert_eq!(gb_cd_step(b, &mut st), GbStatus::Ok);
            }
            assert_eq!(gb_cd_deposit(b, SECOND, &mut run), GbStatus::Ok);
            assert_eq!(gb_cd_step(b, &mut st), GbStatus::Ok);
        }
        hash(b)
    }

    #[test]
    fn restored_bed_continues_bit_for_bit() {
        let (_m, b) = bed();
        let h = hash(b);
        let s = save(b);
        assert_eq!(hash(b), h, "save changed the bed");
        let (cap, ccap) = caps();
        // Same size as gb_cd_size of the same capacities.
        let (d, c) = defs();
        let (mut need, mut size) = (0, 0);
        // Safety: live slice and locals.
        unsafe {
            assert_eq!(
                gb_cd_snapshot_restore_size(s.as_ptr().cast(), s.len(), 0, 0, &mut need),
                GbStatus::Ok
            );
            assert_eq!(gb_cd_size(&d, &c, cap, ccap, &mut size), GbStatus::Ok);
        }
        assert_eq!(need, size);
        let (_m1, r1) = restore(&s, 0, 0);
        let (_m2, r2) = restore(&s, cap + 3, ccap + 9);
        assert_eq!((hash(r1), hash(r2)), (h, h), "restored hash");
        // The restored bed's own snapshot is the same bytes (same capacities).
        assert_eq!(save(r1), s);
        let want = finish(b);
        assert_eq!(finish(r1), want, "restored run differs");
        assert_eq!(finish(r2), want, "restored run (larger capacities) differs");
    }

    #[test]
    fn bad_snapshots_are_refused_and_memory_untouched() {
        let (mut lm, live) = bed();
        let h = hash(live);
        let s = save(live);
        // Safety: every pointer is NULL, a live local or slice, or the live bed's memory
        // (which the functions must refuse to write).
        unsafe {
            let try_all = |bytes: &[u8], want: GbStatus, lm: &mut Mem| {
                let mut n = 77;
                let mut out = null_mut();
                let r =
                    gb_cd_snapshot_restore_size(bytes.as_ptr().cast(), bytes.len(), 0, 0, &mut n);
                assert_eq!((r, n), (want, 77), "restore_size of {} bytes", bytes.len());
                let mut fresh = Mem::new(ROOM);
                let r = gb_cd_snapshot_restore(
                    fresh.ptr(),
                    ROOM,
                    bytes.as_ptr().cast(),
                    bytes.len(),
                    0,
                    0,
                    &mut out,
                );
                assert_eq!(r, want);
                assert!(fresh.untouched() && out.is_null(), "written on failure");
                let r = gb_cd_snapshot_restore(
                    lm.ptr(),
                    lm.0.len() * 8,
                    bytes.as_ptr().cast(),
                    bytes.len(),
                    0,
                    0,
                    &mut out,
                );
                assert_eq!(r, want);
                assert!(out.is_null());
            };
            for cut in (0..s.len()).step_by(SKIP) {
                try_all(&s[..cut], GbStatus::BadSnapshot, &mut lm);
            }
            let mut f = s.clone();
            for at in (0..s.len()).step_by(SKIP) {
                f[at] ^= 1 << (at % 8);
                try_all(&f, GbStatus::BadSnapshot, &mut lm);
                f[at] ^= 1 << (at % 8);
            }
            assert_eq!(hash(live), h, "a refused restore changed the live bed");
            // Capacities below the saved counts; absurd ones.
            let mut n = 77;
            let sp = s.as_ptr().cast::<c_void>();
            let mut base = 0;
            assert_eq!(gb_bed_def_base_count(&defs().0, &mut base), GbStatus::Ok);
            for (dc, cc, want) in [
                (base + CA + FIRST - 1, 0, GbStatus::CapacityExceeded),
                (1, 0, GbStatus::CapacityExceeded),
                (0, 1usize << 40, GbStatus::InvalidArgument),
                (usize::MAX, 0, GbStatus::InvalidArgument),
            ] {
                assert_eq!(
                    (gb_cd_snapshot_restore_size(sp, s.len(), dc, cc, &mut n), n),
                    (want, 77),
                    "capacities {dc} {cc}"
                );
            }
            let mut info = GbCdInfo::default();
            assert_eq!(gb_cd_info(live, &mut info), GbStatus::Ok);
            if info.contacts > 1 {
                let r =
                    gb_cd_snapshot_restore_size(sp, s.len(), 0, info.contacts as usize - 1, &mut n);
                assert_eq!((r, n), (GbStatus::CapacityExceeded, 77));
            }
            // NULLs, misalignment, outputs and snapshots inside the bed.
            let mut out = null_mut();
            let lp = lm.ptr();
            let len = lm.0.len() * 8;
            assert_eq!(gb_cd_snapshot_size(null(), &mut n), GbStatus::NullArgument);
            assert_eq!(
                gb_cd_snapshot_size(live, null_mut()),
                GbStatus::NullArgument
            );
            assert_eq!(
                gb_cd_snapshot_size(live, lp.cast::<u8>().add(4).cast()),
                GbStatus::Misaligned
            );
            assert_eq!(
                gb_cd_snapshot_size(live, lp.cast::<usize>().add(3)),
                GbStatus::InvalidArgument
            );
            assert_eq!(
                gb_cd_snapshot_save(live, null_mut(), 100, &mut n),
                GbStatus::NullArgument
            );
            assert_eq!(
                gb_cd_snapshot_save(live, null_mut(), 0, &mut n),
                GbStatus::BufferTooSmall
            );
            assert_eq!(
                gb_cd_snapshot_save(live, lp.cast::<u8>().add(64).cast(), s.len(), &mut n),
                GbStatus::InvalidArgument
            );
            assert_eq!(
                gb_cd_snapshot_restore_size(null(), s.len(), 0, 0, &mut n),
                GbStatus::NullArgument
            );
            let mut fresh = Mem::new(len + 64);
            let fp = fresh.ptr();
            assert_eq!(
                gb_cd_snapshot_restore(null_mut(), len, sp, s.len(), 0, 0, &mut out),
                GbStatus::NullArgument
            );
            assert_eq!(
                gb_cd_snapshot_restore(fp, len, sp, s.len(), 0, 0, null_mut()),
                GbStatus::NullArgument
            );
            assert_eq!(
                gb_cd_snapshot_restore(
                    fp.cast::<u8>().add(4).cast(),
                    len,
                    sp,
                    s.len(),
                    0,
                    0,
                    &mut out
                ),
                GbStatus::Misaligned
            );
            // The snapshot copied into the target memory itself: refused.
            let inside = fp.cast::<u8>().add(len + 64 - s.len() - 8);
            core::ptr::copy_nonoverlapping(s.as_ptr(), inside, s.len());
            let r = gb_cd_snapshot_restore(fp, len + 64, inside.cast(), s.len(), 0, 0, &mut out);
            assert_eq!(r, GbStatus::InvalidArgument);
            assert!(out.is_null());
            assert_eq!(n, 77);
            assert_eq!(hash(live), h, "refusals changed the live bed");
        }
    }

    #[test]
    fn wrong_kinds_are_refused() {
        let (_lm, live) = bed();
        let h = hash(live);
        let cds = save(live);
        // A CA bed and its snapshot.
        let d = defs().0;
        let mut bytes = 0;
        let mut ca = null_mut();
        // Safety: live locals; `m` holds `bytes` bytes.
        unsafe {
            assert_eq!(gb_bed_size(&d, 40, &mut bytes), GbStatus::Ok);
            let mut m = Mem::new(bytes);
            assert_eq!(gb_bed_init(m.ptr(), bytes, &d, 40, &mut ca), GbStatus::Ok);
            assert_eq!(gb_bed_deposit(ca, 2), GbStatus::Ok);
            let mut n = 77;
            assert_eq!(gb_cd_snapshot_size(ca.cast(), &mut n), GbStatus::WrongKind);
            let mut buf = vec![0u8; ROOM];
            assert_eq!(
                gb_cd_snapshot_save(ca.cast(), buf.as_mut_ptr().cast(), buf.len(), &mut n),
                GbStatus::WrongKind
            );
            assert_eq!(n, 77);
            assert_eq!(
                gb_bed_snapshot_save(ca, buf.as_mut_ptr().cast(), buf.len(), &mut n),
                GbStatus::Ok
            );
            let cas = &buf[..n];
            let mut k = 77;
            let mut out = null_mut();
            assert_eq!(
                gb_cd_snapshot_restore_size(cas.as_ptr().cast(), cas.len(), 0, 0, &mut k),
                GbStatus::WrongKind
            );
            let mut fresh = Mem::new(ROOM);
            assert_eq!(
                gb_cd_snapshot_restore(
                    fresh.ptr(),
                    ROOM,
                    cas.as_ptr().cast(),
                    cas.len(),
                    0,
                    0,
                    &mut out
                ),
                GbStatus::WrongKind
            );
            // The CA functions refuse the CD snapshot alike; a damaged one is just bad.
            assert_eq!(
                gb_bed_snapshot_restore_size(cds.as_ptr().cast(), cds.len(), 0, &mut k),
                GbStatus::WrongKind
            );
            let mut outb = null_mut();
            assert_eq!(
                gb_bed_snapshot_restore(
                    fresh.ptr(),
                    ROOM,
                    cds.as_ptr().cast(),
                    cds.len(),
                    0,
                    &mut outb
                ),
                GbStatus::WrongKind
            );
            assert_eq!(
                gb_bed_snapshot_restore_size(cds.as_ptr().cast(), cds.len() - 1, 0, &mut k),
                GbStatus::BadSnapshot
            );
            assert_eq!(
                gb_cd_snapshot_restore_size(cas.as_ptr().cast(), cas.len() - 1, 0, 0, &mut k),
                GbStatus::BadSnapshot
            );
            assert!(fresh.untouched() && out.is_null() && outb.is_null() && k == 77);
            // A released CD bed.
            let (_m2, b2) = restore(&cds, 0, 0);
            assert_eq!(gb_cd_deinit(b2), GbStatus::Ok);
            assert_eq!(gb_cd_snapshot_size(b2, &mut k), GbStatus::NotInitialized);
        }
        assert_eq!(hash(live), h);
    }
}

/// Without `cd` or `snapshot` the four functions are refused whatever their arguments.
#[cfg(all(test, not(all(feature = "cd", feature = "snapshot"))))]
mod tests_unsupported {
    use super::*;
    use core::ptr::{null, null_mut};

    #[test]
    fn every_cd_snapshot_function_is_unsupported() {
        let mut mem = [0u64; 64];
        let m = mem.as_mut_ptr().cast::<c_void>();
        let (mut n, mut b) = (0usize, null_mut());
        // Safety: NULL or live locals; nothing is dereferenced.
        unsafe {
            for s in [
                gb_cd_snapshot_size(m.cast(), &mut n),
                gb_cd_snapshot_save(m.cast(), null_mut(), 0, &mut n),
                gb_cd_snapshot_restore_size(null(), 0, 0, 0, &mut n),
                gb_cd_snapshot_restore(m, 512, null(), 0, 0, 0, &mut b),
            ] {
                assert_eq!(s, GbStatus::Unsupported);
            }
        }
    }
}
