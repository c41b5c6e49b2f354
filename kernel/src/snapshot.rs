// SPDX-License-Identifier: MIT OR Apache-2.0
//! Byte snapshots of a bed: save into a caller buffer, restore into caller storage, continue
//! bit for bit (the Box2D snapshot idea, `box2d.h`; STYLE.md item 14).
//!
//! Format (little-endian, version 1):
//!
//! | bytes | field |
//! | --- | --- |
//! | 8 | magic `b"GRANBED\0"` |
//! | 4 | format version (1) |
//! | 4 | kind (1 = critical-angle bed) |
//! | 8 | layout hash: FNV-1a of the payload's field list, so a reader of another layout refuses |
//! | 8 | payload length in bytes |
//! | n | payload: definition, array layout, counts, stream draw counts, counters, disks |
//! | 8 | checksum: FNV-1a 64 of everything before it |
//!
//! The header, the checksum and the bed part of the payload (definition to disks) are written
//! and read by `format`, which CD snapshots (`cd::snapshot`) use for the same bytes.
//!
//! What is not saved is rebuilt exactly: the streams from (seed, id, draws) by PCG jump-ahead, the
//! grid by inserting disks `0..len` in order, which is the order deposition inserted them in, so
//! every cell list and column top is the same and so are all later results.
//!
//! Restore validates everything before writing anything: a truncated, corrupted, wrong-version,
//! wrong-kind or wrong-layout snapshot, or storage too small for it, is an error and the target
//! storage is left untouched.

pub(crate) mod format;

use crate::def::BedDef;
use crate::error::Error;
use crate::storage::{BedMut, BedRef, BedState, Disk, Layout};
use format::{BED_PAYLOAD, BedPart, DISK_BYTES, HEADER, Reader, Writer, bed_layout};

/// The snapshot magic number.
pub const MAGIC: [u8; 8] = *b"GRANBED\0";
/// Format version written by this build.
pub const VERSION: u32 = 1;
/// Kind tag of a critical-angle bed.
pub const KIND_CA: u32 = 1;

/// The field list of the version-1 CA payload; its hash is the layout hash.
const LAYOUT: &str = concat!("v1 ca: ", bed_layout!(), " disks:len*(x y r):f64");

/// FNV-1a 64 hash of the version-1 CA payload's field list (the layout a snapshot names, so a
/// reader of another layout refuses it).
pub fn layout_hash() -> u64 {
    format::layout_hash(LAYOUT)
}

/// Bytes a snapshot of `bed` takes.
pub fn size(bed: &BedRef<'_>) -> usize {
    HEADER + BED_PAYLOAD + DISK_BYTES * bed.disks().len() + 8
}

/// Writes a snapshot of `bed` into `out`; returns the bytes written.
/// `Err(StorageTooSmall)` (nothing written) when `out` is shorter than [`size`].
pub fn save(bed: &BedRef<'_>, out: &mut [u8]) -> Result<usize, Error> {
    let n = size(bed);
    if out.len() < n {
        return Err(Error::StorageTooSmall);
    }
    let mut w = Writer::start(&mut out[..n], KIND_CA, layout_hash());
    format::write_bed(&mut w, bed.state());
    format::write_disks(&mut w, bed.disks());
    w.seal();
    Ok(n)
}

/// What a snapshot holds, read and checked by [`info`] without writing anything.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Info {
    /// Kind of bed ([`KIND_CA`]).
    pub kind: u32,
    /// The definition the saved bed was made from.
    pub def: BedDef,
    /// Disks in the saved bed, base included: the smallest capacity it can be restored into.
    pub len: usize,
    /// Capacity of the saved bed, base included.
    pub capacity: usize,
}

/// Everything [`restore`] needs from the bytes, all checked.
struct Parsed {
    bed: BedPart,
    /// Byte offset of the first disk.
    disks_at: usize,
}

/// Reads and checks a snapshot: format, checksum, definition, counts and every disk. `Ok` means
/// [`restore`] succeeds into any storage made for `info.def` with room for `info.len` disks.
pub fn info(bytes: &[u8]) -> Result<Info, Error> {
    parse(bytes).map(|p| p.info())
}

impl Parsed {
    fn info(&self) -> Info {
        Info {
            kind: KIND_CA,
            def: self.bed.def,
            len: self.bed.len as usize,
            capacity: self.bed.capacity as usize,
        }
    }
}

fn parse(bytes: &[u8]) -> Result<Parsed, Error> {
    let (mut r, plen) = Reader::open(bytes, KIND_CA, layout_hash(), BED_PAYLOAD)?;
    if !(plen - BED_PAYLOAD).is_multiple_of(DISK_BYTES) {
        return Err(Error::BadSnapshot);
    }
    let bed = format::read_bed(&mut r, KIND_CA)?;
    if (plen - BED_PAYLOAD) / DISK_BYTES != bed.len as usize {
        return Err(Error::BadSnapshot);
    }
    // Heights: disk i rests on a disk j < i (or the base or the floor), so
    // -dmax <= y_i <= (i + 1) dmax in any bed granbed builds (fuzz finding F6).
    let def = &bed.def;
    let dmax = 2.0 * def.max_radius();
    let disks_at = format::check_disks(&mut r, &bed, def.radius_max.max(def.radius), |i, y| {
        y >= -dmax && y <= (i + 1) as f64 * dmax
    })?;
    Ok(Parsed { bed, disks_at })
}

/// Restores a snapshot into caller storage made for `layout` (its capacity must hold the saved
/// disks). The arrays and `state` are written only when every check has passed.
pub fn restore<'a>(
    bytes: &[u8],
    state: &'a mut BedState,
    disks: &'a mut [Disk],
    next: &'a mut [u32],
    grid: &'a mut [u32],
    layout: &Layout,
) -> Result<BedMut<'a>, Error> {
    let p = parse(bytes)?;
    // The target storage: same definition, room for every saved disk.
    let mut st = BedState::new(&p.bed.def, layout).map_err(|_| Error::BadSnapshot)?;
    if p.bed.len as usize > layout.capacity {
        return Err(Error::CapacityExceeded);
    }
    if disks.len() < layout.capacity
        || next.len() < layout.capacity
        || grid.len() < layout.grid_words
    {
        return Err(Error::StorageTooSmall);
    }
    // All checks passed: write.
    p.bed.apply(&mut st);
    *state = st;
    format::install_bed(bytes, p.disks_at, state, disks, next, grid)
}
