// SPDX-License-Identifier: MIT OR Apache-2.0
//! Beds in caller-owned memory: size query, placement, deposition and the plain readers.
//!
//! ## Memory layout of a bed (one block, `gb_bed_size()` bytes, `gb_bed_align()`-aligned)
//! ```text
//! [Header | BedState][disks: Disk x capacity][next: u32 x capacity][grid: u32 x grid_words][pad]
//! ```
//! `Header` is `#[repr(C)]`: a magic number, the bed `kind`, a header format number, the total
//! size and the byte offset of every array, all relative to the start of the block. Nothing in
//! the block is a pointer, so a bed is plain data: `memcpy` of the whole block to another
//! buffer with the same alignment gives an independent, identical bed. The state record has
//! padding bytes of unspecified value, so compare beds with `gb_bed_state_hash`, not `memcmp`.
//!
//! Options considered: an exported opaque storage type `GbBedStorage { uint64_t opaque[N]; }`
//! (STYLE.md item 15, first form) fixes the capacity at compile time, but a bed's size depends
//! on its capacity and definition; so granbed takes the second form, a size query plus
//! placement (`gb_bed_size`/`gb_bed_align`/`gb_bed_init`).
//!
//! ## Contact-dynamics beds
//! `kind` says what the block holds: `KIND_CA` (this layout) or `KIND_CD` (`cd.rs`: the same
//! header and state first, then the CD header and state, then these arrays, then the CD
//! arrays). The readers, the metrics and the hash here work on both kinds through the offsets
//! in the header; `gb_bed_deposit` (the critical-angle deposition) and the snapshot functions
//! refuse a CD bed with `GB_STATUS_WRONG_KIND`.
//!
//! ## Checks on every `GbBed*`
//! NULL (`GB_STATUS_NULL_ARGUMENT`), alignment (`GB_STATUS_MISALIGNED`), then the magic
//! number (read first, alone) and the consistency of the whole header with the state
//! (`GB_STATUS_NOT_INITIALIZED`). These catch a pointer to memory that was never a bed,
//! or was released with `gb_bed_deinit`, with overwhelming probability but not certainty,
//! and only if the pointer designates memory the caller owns: a dangling or wild pointer is
//! undefined behaviour before any check can run.

use crate::def::GbBedDef;
use crate::ptr;
use crate::status::GbStatus;
use core::ffi::c_void;
use core::mem::{align_of, size_of};
use kernel::{BedMut, BedRef, BedState, Counters, Disk, Layout};

/// A bed placed by `gb_bed_init()` in memory the caller owns. Opaque: use it only through
/// `GbBed*` pointers returned by `gb_bed_init()`.
pub struct GbBed {
    _opaque: [u8; 0],
}

/// Position and radius of one disk, in diameters. Disks `0..base_count` are the fixed base
/// row (centres at y = 0); deposited disks follow in deposition order.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GbDisk {
    /// Centre abscissa, in [0, width).
    pub x: f64,
    /// Centre height above the base centres (or the floor).
    pub y: f64,
    /// Radius.
    pub r: f64,
}

impl From<Disk> for GbDisk {
    fn from(d: Disk) -> Self {
        // Exhaustive destructuring (no `..`): a field added to either struct does not compile
        // until this conversion handles it.
        let Disk { x, y, r } = d;
        GbDisk { x, y, r }
    }
}

/// How the deposited disks came to rest (cumulative per bed). The first five add up to the
/// number of deposited disks.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GbCounters {
    /// Froze at the very first contact (|theta| < theta_c).
    pub stuck_first: u64,
    /// Froze by the stick rule at the first contact after falling off a pivot.
    pub stuck_after_fall: u64,
    /// Froze at a contact reached by rolling (|psi| < theta_c).
    pub stuck_second: u64,
    /// Froze in a local minimum (supports on both sides of its vertical).
    pub local_min: u64,
    /// Stopped on the flat floor.
    pub floor: u64,
    /// Disks that rolled at least once.
    pub rolled: u64,
    /// Times a disk rolled past the horizontal and fell off its pivot.
    pub fell_off: u64,
    /// Depositions stopped by the event cap (a degenerate loop; 0 in every tested bed).
    pub event_cap: u64,
}

impl From<Counters> for GbCounters {
    fn from(c: Counters) -> Self {
        // Exhaustive destructuring (no `..`): a field added to either struct does not compile
        // until this conversion handles it.
        let Counters {
            stuck_first,
            stuck_after_fall,
            stuck_second,
            local_min,
            floor,
            rolled,
            fell_off,
            event_cap,
        } = c;
        GbCounters {
            stuck_first,
            stuck_after_fall,
            stuck_second,
            local_min,
            floor,
            rolled,
            fell_off,
            event_cap,
        }
    }
}

/// Magic number at offset 0 of every live bed ("GBED" in ASCII, little-endian).
pub(crate) const BED_MAGIC: u32 = 0x4445_4247;
/// `kind` of a critical-angle bed (disks, links, grid).
pub(crate) const KIND_CA: u32 = 1;
/// `kind` of a contact-dynamics bed (`cd.rs`: the CA arrays plus bodies, contacts, slots).
#[cfg_attr(not(feature = "cd"), allow(dead_code))]
pub(crate) const KIND_CD: u32 = 2;
/// Format number of [`Header`]; bumped whenever the block layout changes.
pub(crate) const HEADER_FORMAT: u32 = 1;

/// The fixed part at the start of a bed block.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Header {
    /// [`BED_MAGIC`] while the bed is live; 0 after `gb_bed_deinit`.
    pub(crate) magic: u32,
    /// What the block holds ([`KIND_CA`]).
    pub(crate) kind: u32,
    /// [`HEADER_FORMAT`].
    pub(crate) format: u32,
    /// Zero.
    pub(crate) reserved: u32,
    /// Total bytes of the block.
    pub(crate) bytes: usize,
    /// Disk capacity, base included.
    pub(crate) capacity: usize,
    /// Words of the grid array.
    pub(crate) grid_words: usize,
    /// Byte offset of the disks.
    pub(crate) disks_off: usize,
    /// Byte offset of the cell links.
    pub(crate) next_off: usize,
    /// Byte offset of the grid.
    pub(crate) grid_off: usize,
}

/// Header and state: the `#[repr(C)]` head of the block; the arrays follow at the offsets.
#[repr(C)]
pub(crate) struct Block {
    pub(crate) head: Header,
    pub(crate) state: BedState,
}

const fn max(a: usize, b: usize) -> usize {
    if a > b { a } else { b }
}

/// Alignment of a bed block: the strictest of its parts (8 on x86_64 and on thumbv7em).
pub(crate) const BED_ALIGN: usize = max(max(align_of::<Block>(), align_of::<Disk>()), 4);

/// Rounds `n` up to a multiple of `a` (a power of two), `None` on overflow.
pub(crate) const fn round_up(n: usize, a: usize) -> Option<usize> {
    match n.checked_add(a - 1) {
        Some(v) => Some(v & !(a - 1)),
        None => None,
    }
}

/// The header a bed of `capacity` disks and `grid_words` grid words gets (magic not set).
/// `None` when the size overflows `size_t`.
pub(crate) fn plan(kind: u32, capacity: usize, grid_words: usize) -> Option<Header> {
    plan_after(kind, size_of::<Block>(), capacity, grid_words).map(|(h, _)| h)
}

/// As [`plan`] for a block whose fixed head is `head` bytes long: the header (with `bytes`
/// covering the three arrays) and the unrounded end of the grid, where a longer block (a CD
/// bed) puts more arrays.
pub(crate) fn plan_after(
    kind: u32,
    head: usize,
    capacity: usize,
    grid_words: usize,
) -> Option<(Header, usize)> {
    let disks_off = round_up(head, align_of::<Disk>())?;
    let next_off = disks_off.checked_add(capacity.checked_mul(size_of::<Disk>())?)?;
    let grid_off = next_off.checked_add(capacity.checked_mul(size_of::<u32>())?)?;
    let end = grid_off.checked_add(grid_words.checked_mul(size_of::<u32>())?)?;
    Some((
        Header {
            magic: 0,
            kind,
            format: HEADER_FORMAT,
            reserved: 0,
            bytes: round_up(end, BED_ALIGN)?,
            capacity,
            grid_words,
            disks_off,
            next_off,
            grid_off,
        },
        end,
    ))
}

/// Kernel layout and block header for a definition and capacity.
fn plan_for(def: &GbBedDef, capacity: usize) -> Result<(kernel::BedDef, Layout, Header), GbStatus> {
    let def = def.to_kernel()?;
    let layout = Layout::for_def(&def, capacity)?;
    let head =
        plan(KIND_CA, layout.capacity, layout.grid_words).ok_or(GbStatus::InvalidArgument)?;
    Ok((def, layout, head))
}

/// Reads and checks the header of a bed: magic first (4 bytes, nothing else is read when it
/// is wrong), then the whole header against a freshly computed plan (for a CD bed, the CD
/// header too).
///
/// # Safety
/// When non-NULL and aligned, `bed` must point to memory the caller owns, at least 4 bytes and,
/// when those hold the magic, a whole block made by `gb_bed_init` or `gb_cd_init` (the contract
/// of every `gb_bed_*` and `gb_cd_*` function).
pub(crate) unsafe fn header(bed: *const GbBed) -> Result<Header, GbStatus> {
    let blk = bed.cast::<Block>();
    ptr::check(blk)?;
    // Safety: non-NULL and aligned for `Block` (checked); the caller owns at least the 4 bytes
    // of the magic. `addr_of!` creates no reference to the (maybe garbage) block.
    let magic = unsafe { core::ptr::addr_of!((*blk).head.magic).read() };
    if magic != BED_MAGIC {
        return Err(GbStatus::NotInitialized);
    }
    // Safety: the magic says `gb_bed_init` wrote a whole header here.
    let h = unsafe { core::ptr::addr_of!((*blk).head).read() };
    let ok = match h.kind {
        KIND_CA => plan(KIND_CA, h.capacity, h.grid_words) == Some(Header { magic: 0, ..h }),
        // Safety: the magic and the kind say `gb_cd_init` wrote a whole CD block here.
        #[cfg(feature = "cd")]
        KIND_CD => unsafe { crate::cd::cd_header_ok(bed, &h) },
        _ => false,
    };
    if !ok {
        return Err(GbStatus::NotInitialized);
    }
    Ok(h)
}

/// The header agrees with the state record: same capacity, and exactly the grid words of the
/// state's grid. (The header check alone misses a grid-word count that is off by one when the
/// block's rounding to `BED_ALIGN` hides it: fuzz finding F4, docs/reliability.md.)
pub(crate) fn consistent(state: &BedState, h: &Header) -> bool {
    let g = state.grid_dims();
    state.capacity() == h.capacity
        && kernel::grid::GridDims::words(g.ncol, g.nrow) == h.grid_words
        && state.len() <= state.capacity()
}

/// A shared view of a checked bed, and the byte range the block covers.
///
/// # Safety
/// As [`header`]; the bed must not be changed while the view lives.
pub(crate) unsafe fn view<'a>(bed: *const GbBed) -> Result<(BedRef<'a>, Span), GbStatus> {
    // Safety: forwarded contract.
    let h = unsafe { header(bed) }?;
    let base = bed.cast::<u8>();
    let blk = bed.cast::<Block>();
    // Safety: the header is consistent, so `gb_bed_init` wrote an initialised `BedState` after
    // it and initialised arrays at the offsets, all inside the block the caller owns. The four
    // regions are disjoint; each pointer derives from the caller's pointer to the whole block.
    let (state, disks, next, grid) = unsafe {
        (
            &*core::ptr::addr_of!((*blk).state),
            core::slice::from_raw_parts(base.add(h.disks_off).cast::<Disk>(), h.capacity),
            core::slice::from_raw_parts(base.add(h.next_off).cast::<u32>(), h.capacity),
            core::slice::from_raw_parts(base.add(h.grid_off).cast::<u32>(), h.grid_words),
        )
    };
    if !consistent(state, &h) {
        return Err(GbStatus::NotInitialized);
    }
    let r = BedRef::new(state, disks, next, grid).map_err(|_| GbStatus::NotInitialized)?;
    Ok((r, Span::of(bed, h.bytes)))
}

/// As [`view`], for a critical-angle bed only (`GB_STATUS_WRONG_KIND` for a CD bed): the
/// functions that would lose or corrupt the CD part (snapshots) use it.
///
/// # Safety
/// As [`view`].
pub(crate) unsafe fn view_ca<'a>(bed: *const GbBed) -> Result<(BedRef<'a>, Span), GbStatus> {
    // Safety: forwarded contract.
    if unsafe { header(bed) }?.kind != KIND_CA {
        return Err(GbStatus::WrongKind);
    }
    // Safety: forwarded contract.
    unsafe { view(bed) }
}

/// A mutable view of a checked critical-angle bed (`GB_STATUS_WRONG_KIND` for a CD bed,
/// whose disks move only by its own functions), and the byte range the block covers.
///
/// # Safety
/// As [`header`]; nothing else may read or write the bed while the view lives.
unsafe fn view_mut<'a>(bed: *mut GbBed) -> Result<(BedMut<'a>, Span), GbStatus> {
    // Safety: forwarded contract.
    let h = unsafe { header(bed) }?;
    if h.kind != KIND_CA {
        return Err(GbStatus::WrongKind);
    }
    let base = bed.cast::<u8>();
    let blk = bed.cast::<Block>();
    // Safety: as in `view`; the regions are disjoint, so the four unique borrows do not alias.
    let (state, disks, next, grid) = unsafe {
        (
            &mut *core::ptr::addr_of_mut!((*blk).state),
            core::slice::from_raw_parts_mut(base.add(h.disks_off).cast::<Disk>(), h.capacity),
            core::slice::from_raw_parts_mut(base.add(h.next_off).cast::<u32>(), h.capacity),
            core::slice::from_raw_parts_mut(base.add(h.grid_off).cast::<u32>(), h.grid_words),
        )
    };
    if !consistent(state, &h) {
        return Err(GbStatus::NotInitialized);
    }
    let m = BedMut::attach(state, disks, next, grid).map_err(|_| GbStatus::NotInitialized)?;
    Ok((m, Span::of(bed, h.bytes)))
}

/// The address range of a bed block, to refuse outputs that point into the bed (writing them
/// would corrupt the bed and alias the views above).
#[derive(Clone, Copy)]
pub(crate) struct Span {
    start: usize,
    end: usize,
}

impl Span {
    pub(crate) fn of<T>(p: *const T, bytes: usize) -> Span {
        let start = p as usize;
        Span {
            start,
            end: start.saturating_add(bytes),
        }
    }

    /// `Err(GB_STATUS_INVALID_ARGUMENT)` when `count` values of `T` at `p` overlap the span.
    pub(crate) fn disjoint<T>(&self, p: *const T, count: usize) -> Result<(), GbStatus> {
        let a = p as usize;
        let b = a.saturating_add(count.saturating_mul(size_of::<T>()));
        if a < self.end && self.start < b {
            Err(GbStatus::InvalidArgument)
        } else {
            Ok(())
        }
    }
}

/// Alignment, in bytes, that the memory given to `gb_bed_init()` must have (a power of two; 8
/// on x86_64 and Cortex-M). `malloc`, `new`, and arrays of `uint64_t` or `double` provide it on
/// those targets.
#[unsafe(no_mangle)]
pub extern "C" fn gb_bed_align() -> usize {
    BED_ALIGN
}

/// Exact number of bytes a bed made from `def` with room for `capacity` disks (base disks
/// included, see `gb_bed_def_base_count()`) needs; a multiple of `gb_bed_align()`.
///
/// Fails with the kernel's validation of `def` (`GB_STATUS_NON_FINITE`,
/// `GB_STATUS_THETA_OUT_OF_RANGE`, ...), `GB_STATUS_INVALID_ARGUMENT` when `capacity` is below
/// the base count or above 2^32 - 2 or the size does not fit in `size_t`.
///
/// # Safety
/// `def` must be NULL or point to a readable `GbBedDef`; `out_bytes` must be NULL or point to a
/// writable `size_t`. Calling with NULL is fine. `*out_bytes` is written only on success.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_size(
    def: *const GbBedDef,
    capacity: usize,
    out_bytes: *mut usize,
) -> GbStatus {
    ptr::status((|| {
        // Safety: checked by `input`; readability is the caller's contract.
        let def = unsafe { ptr::input(def) }?;
        let out = ptr::output(out_bytes)?;
        let (_, _, head) = plan_for(def, capacity)?;
        // Safety: non-NULL and aligned (checked); writable per the contract.
        unsafe { out.write(head.bytes) };
        Ok(())
    })())
}

/// Places a new bed made from `def`, with room for `capacity` disks (base included), in the
/// caller's memory `[mem, mem + len)`, lays its base row, and returns it in `*out`.
///
/// `mem` must be aligned to `gb_bed_align()` (`GB_STATUS_MISALIGNED`) and `len` at least
/// `gb_bed_size(def, capacity)` (`GB_STATUS_BUFFER_TOO_SMALL`). The bed starts at `mem`
/// (`*out == mem`) and uses exactly `gb_bed_size()` bytes. The library keeps no pointer
/// to `mem` and never allocates; a bed may be copied with `memcpy` to other memory of the same
/// alignment. Calling it again on the same memory replaces the bed there.
///
/// On failure nothing is written: neither `*out` nor any byte of `mem`, so a bed already in
/// `mem` stays intact.
///
/// # Safety
/// Caller owns `mem`: it must be NULL or point to `len` writable bytes that nothing else uses
/// while the bed lives. `def` must be NULL or point to a readable `GbBedDef`; `out` must be
/// NULL or point to a writable `GbBed*` outside `mem`. Calling with NULL is fine
/// (`GB_STATUS_NULL_ARGUMENT`). The bed lives until `mem` is released or reused, or until
/// `gb_bed_deinit()`; the library holds nothing to free.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_init(
    mem: *mut c_void,
    len: usize,
    def: *const GbBedDef,
    capacity: usize,
    out: *mut *mut GbBed,
) -> GbStatus {
    ptr::status((|| {
        if mem.is_null() {
            return Err(GbStatus::NullArgument);
        }
        // Safety: checked by `input`; readability is the caller's contract.
        let def = unsafe { ptr::input(def) }?;
        let out = ptr::output(out)?;
        if !(mem as usize).is_multiple_of(BED_ALIGN) {
            return Err(GbStatus::Misaligned);
        }
        let (def, layout, mut head) = plan_for(def, capacity)?;
        if len < head.bytes {
            return Err(GbStatus::BufferTooSmall);
        }
        Span::of(mem, head.bytes).disjoint(out.cast_const(), 1)?;
        let state = BedState::new(&def, &layout)?;

        // Everything is validated; from here on the memory is written.
        let base = mem.cast::<u8>();
        let blk = mem.cast::<Block>();
        // Safety: `mem` holds at least `head.bytes` writable bytes (caller contract and the
        // check above) and is aligned for `Block`, `Disk` and `u32` (BED_ALIGN, offsets are
        // multiples of their alignments). All-zero bytes are valid `Disk`s and `u32`s, so after
        // `write_bytes` the arrays are initialised; the state is moved in with `write`. The
        // regions are disjoint and every pointer derives from `mem`.
        let bed = unsafe {
            core::ptr::write_bytes(base, 0, head.bytes);
            core::ptr::addr_of_mut!((*blk).head).write(head);
            core::ptr::addr_of_mut!((*blk).state).write(state);
            BedMut::init(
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
                &def,
                &layout,
            )
        };
        // Unreachable: `BedState::new` and the lengths were checked above. The magic stays 0.
        bed?;
        head.magic = BED_MAGIC;
        // Safety: as above; the header is plain data at the start of `mem`. `out` is aligned,
        // writable (caller contract) and outside the block (checked).
        unsafe {
            core::ptr::addr_of_mut!((*blk).head.magic).write(head.magic);
            out.write(mem.cast::<GbBed>());
        }
        Ok(())
    })())
}

/// Marks the bed as released: its magic is cleared, so any later call with this pointer
/// returns `GB_STATUS_NOT_INITIALIZED` (as long as the memory is not reused). Nothing is
/// freed; the memory is the caller's again. Optional: simply dropping the memory is fine.
///
/// # Safety
/// `bed` must be NULL or a pointer into memory the caller owns (see `gb_bed_deposit`).
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_deinit(bed: *mut GbBed) -> GbStatus {
    ptr::status((|| {
        // Safety: forwarded contract.
        unsafe { header(bed) }?;
        // Safety: the header was checked, so `bed` is an aligned, live block the caller owns.
        unsafe { core::ptr::addr_of_mut!((*bed.cast::<Block>()).head.magic).write(0) };
        Ok(())
    })())
}

/// Deposits `n` disks by the critical-angle model (paper Sec. II), one after the other, each
/// dropped at a random abscissa from the bed's drop stream.
///
/// All or nothing: with fewer than `n` places left the call fails with
/// `GB_STATUS_CAPACITY_EXCEEDED` and the bed is unchanged. `n = 0` is a no-op.
///
/// # Safety
/// `bed` must be NULL or a `GbBed*` from `gb_bed_init()` whose memory the caller still owns
/// (a pointer to other memory the caller owns, aligned to `gb_bed_align()`, is detected by its
/// magic number with overwhelming probability; a dangling pointer is undefined behaviour).
/// No other call may use the same bed at the same time.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_deposit(bed: *mut GbBed, n: usize) -> GbStatus {
    ptr::status((|| {
        // Safety: forwarded contract.
        let (mut b, _) = unsafe { view_mut(bed) }?;
        #[cfg(feature = "ca")]
        let done = b.deposit(n).map_err(GbStatus::from);
        #[cfg(not(feature = "ca"))]
        let done = {
            let _ = (&mut b, n);
            Err(GbStatus::Unsupported)
        };
        done?;
        Ok(())
    })())
}

/// Writes one `size_t` reader result, after the checks common to every reader.
///
/// # Safety
/// As `gb_bed_len`.
unsafe fn read_size(
    bed: *const GbBed,
    out: *mut usize,
    f: impl FnOnce(&BedRef<'_>) -> usize,
) -> GbStatus {
    ptr::status((|| {
        let out = ptr::output(out)?;
        // Safety: forwarded contract.
        let (b, span) = unsafe { view(bed) }?;
        span.disjoint(out.cast_const(), 1)?;
        let v = f(&b);
        // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
        unsafe { out.write(v) };
        Ok(())
    })())
}

/// Number of disks in the bed, base disks included.
///
/// # Safety
/// `bed` as in `gb_bed_deposit` (shared use: readers may run at the same time as other
/// readers, not with `gb_bed_deposit`); `out_len` must be NULL or point to a writable `size_t`
/// outside the bed. Calling with NULL is fine. `*out_len` is written only on success.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_len(bed: *const GbBed, out_len: *mut usize) -> GbStatus {
    // Safety: forwarded contract.
    unsafe { read_size(bed, out_len, |b| b.state().len()) }
}

/// Disk capacity of the bed, base disks included (as passed to `gb_bed_init()`).
///
/// # Safety
/// As `gb_bed_len`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_capacity(bed: *const GbBed, out_capacity: *mut usize) -> GbStatus {
    // Safety: forwarded contract.
    unsafe { read_size(bed, out_capacity, |b| b.state().capacity()) }
}

/// Number of fixed base disks (the first disks of the bed; 0 with a floor).
///
/// # Safety
/// As `gb_bed_len`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_base_count(bed: *const GbBed, out_count: *mut usize) -> GbStatus {
    // Safety: forwarded contract.
    unsafe { read_size(bed, out_count, |b| b.state().base_count()) }
}

/// The bed's deposition counters.
///
/// # Safety
/// As `gb_bed_len`, with `out` a writable `GbCounters`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_counters(bed: *const GbBed, out: *mut GbCounters) -> GbStatus {
    ptr::status((|| {
        let out = ptr::output(out)?;
        // Safety: forwarded contract.
        let (b, span) = unsafe { view(bed) }?;
        span.disjoint(out.cast_const(), 1)?;
        let c = GbCounters::from(*b.state().counters());
        // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
        unsafe { out.write(c) };
        Ok(())
    })())
}

/// The kernel's 64-bit FNV-1a hash of the bed's state (disk count, every centre and radius bit
/// pattern, random-stream draw counts, counters). Equal hashes from two programs or platforms
/// mean bit-identical beds; the C, C++, Fortran and Rust drivers print it to check exactly that.
///
/// # Safety
/// As `gb_bed_len`, with `out_hash` a writable `uint64_t`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_state_hash(bed: *const GbBed, out_hash: *mut u64) -> GbStatus {
    ptr::status((|| {
        let out = ptr::output(out_hash)?;
        // Safety: forwarded contract.
        let (b, span) = unsafe { view(bed) }?;
        span.disjoint(out.cast_const(), 1)?;
        let h = b.state_hash();
        // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
        unsafe { out.write(h) };
        Ok(())
    })())
}

/// Copies every disk of the bed (base first, then deposition order) into `out[0..count)` and
/// sets `*out_count = count = gb_bed_len()`.
///
/// With `out = NULL` and `cap = 0` it only reports the count. With `cap < count` it fails with
/// `GB_STATUS_BUFFER_TOO_SMALL` and writes nothing.
///
/// # Safety
/// As `gb_bed_len`; `out` must be NULL (with `cap == 0`) or point to `cap` writable `GbDisk`s
/// outside the bed; `out_count` must point to a writable `size_t`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_disks(
    bed: *const GbBed,
    out: *mut GbDisk,
    cap: usize,
    out_count: *mut usize,
) -> GbStatus {
    ptr::status((|| {
        ptr::buffer(out, cap)?;
        let out_count = ptr::output(out_count)?;
        // Safety: forwarded contract.
        let (b, span) = unsafe { view(bed) }?;
        span.disjoint(out.cast_const(), cap)?;
        span.disjoint(out_count.cast_const(), 1)?;
        let disks = b.disks();
        if !out.is_null() {
            if cap < disks.len() {
                return Err(GbStatus::BufferTooSmall);
            }
            for (k, d) in disks.iter().enumerate() {
                // Safety: k < disks.len() <= cap; `out` is aligned and points to `cap` writable
                // `GbDisk`s outside the bed (checks and contract).
                unsafe { out.add(k).write(GbDisk::from(*d)) };
            }
        }
        // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
        unsafe { out_count.write(disks.len()) };
        Ok(())
    })())
}
