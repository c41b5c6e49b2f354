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
//! What is not saved is rebuilt exactly: the streams from (seed, id, draws) by PCG jump-ahead, the
//! grid by inserting disks `0..len` in order, which is the order deposition inserted them in, so
//! every cell list and column top is the same and so are all later results.
//!
//! Restore validates everything before writing anything: a truncated, corrupted, wrong-version,
//! wrong-kind or wrong-layout snapshot, or storage too small for it, is an error and the target
//! storage is left untouched.

use crate::def::{BedDef, Bottom, Lateral};
use crate::error::Error;
use crate::grid::GridMut;
use crate::rng::{self, Stream};
use crate::storage::{BedMut, BedRef, BedState, Counters, Disk, Fnv, Layout};

/// The snapshot magic number.
pub const MAGIC: [u8; 8] = *b"GRANBED\0";
/// Format version written by this build.
pub const VERSION: u32 = 1;
/// Kind tag of a critical-angle bed.
pub const KIND_CA: u32 = 1;

pub(crate) const HEADER: usize = 8 + 4 + 4 + 8 + 8;
const FIXED_PAYLOAD: usize = 5 * 8 + 8 + 3 * 4 + 3 * 4 + 3 * 4 + 3 * 8 + 8 * 8;

/// The field list of the version-1 CA payload; its hash is the layout hash.
const LAYOUT: &str = "v1 ca: width radius radius_max base_radius theta_c_deg:f64 seed:u64 grid_rows lateral bottom:u32 \
capacity ncol nrow:u32 len n_base:u32 pad:u32 drop radius tie:u64 counters:8u64 disks:len*(x y r):f64";

/// Hash of [`LAYOUT`] (FNV-1a 64).
pub fn layout_hash() -> u64 {
    let mut h = Fnv::new();
    for b in LAYOUT.bytes() {
        h.u64(b as u64);
    }
    h.finish()
}

/// Bytes a snapshot of `bed` takes.
pub fn size(bed: &BedRef<'_>) -> usize {
    HEADER + FIXED_PAYLOAD + 24 * bed.disks().len() + 8
}

pub(crate) struct Writer<'a> {
    pub(crate) buf: &'a mut [u8],
    pub(crate) at: usize,
}
impl Writer<'_> {
    pub(crate) fn bytes(&mut self, b: &[u8]) {
        self.buf[self.at..self.at + b.len()].copy_from_slice(b);
        self.at += b.len();
    }
    pub(crate) fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }
    pub(crate) fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
    pub(crate) fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
}

pub(crate) struct Reader<'a> {
    pub(crate) buf: &'a [u8],
    pub(crate) at: usize,
}
impl Reader<'_> {
    pub(crate) fn take<const N: usize>(&mut self) -> Result<[u8; N], Error> {
        let s = self
            .buf
            .get(self.at..self.at + N)
            .ok_or(Error::BadSnapshot)?;
        self.at += N;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }
    pub(crate) fn u32(&mut self) -> Result<u32, Error> {
        Ok(u32::from_le_bytes(self.take()?))
    }
    pub(crate) fn u64(&mut self) -> Result<u64, Error> {
        Ok(u64::from_le_bytes(self.take()?))
    }
    pub(crate) fn f64(&mut self) -> Result<f64, Error> {
        Ok(f64::from_bits(self.u64()?))
    }
}

pub(crate) fn checksum(b: &[u8]) -> u64 {
    let mut h = Fnv::new();
    for chunk in b.chunks(8) {
        let mut w = [0u8; 8];
        w[..chunk.len()].copy_from_slice(chunk);
        h.u64(u64::from_le_bytes(w));
    }
    h.finish()
}

/// Writes a snapshot of `bed` into `out`; returns the bytes written.
/// `Err(StorageTooSmall)` (nothing written) when `out` is shorter than [`size`].
pub fn save(bed: &BedRef<'_>, out: &mut [u8]) -> Result<usize, Error> {
    let n = size(bed);
    if out.len() < n {
        return Err(Error::StorageTooSmall);
    }
    let st = bed.state();
    let d = st.def();
    let mut w = Writer {
        buf: &mut out[..n],
        at: 0,
    };
    w.bytes(&MAGIC);
    w.u32(VERSION);
    w.u32(KIND_CA);
    w.u64(layout_hash());
    w.u64((n - HEADER - 8) as u64);
    for v in [
        d.width,
        d.radius,
        d.radius_max,
        d.base_radius,
        d.theta_c_deg,
    ] {
        w.f64(v);
    }
    w.u64(d.seed);
    w.u32(d.grid_rows);
    w.u32(d.lateral as u32);
    w.u32(d.bottom as u32);
    w.u32(st.capacity);
    w.u32(st.dims.ncol);
    w.u32(st.dims.nrow);
    w.u32(st.len);
    w.u32(st.n_base);
    w.u32(0);
    w.u64(st.drop.draws());
    w.u64(st.radius.draws());
    w.u64(st.tie.draws());
    let c = st.counters;
    for v in [
        c.stuck_first,
        c.stuck_after_fall,
        c.stuck_second,
        c.local_min,
        c.floor,
        c.rolled,
        c.fell_off,
        c.event_cap,
    ] {
        w.u64(v);
    }
    for k in bed.disks() {
        w.f64(k.x);
        w.f64(k.y);
        w.f64(k.r);
    }
    let sum = checksum(&w.buf[..w.at]);
    w.u64(sum);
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
    info: Info,
    n_base: u32,
    draws: [u64; 3],
    counters: [u64; 8],
    /// Byte offset of the first disk.
    disks_at: usize,
}

/// Reads and checks a snapshot: format, checksum, definition, counts and every disk. `Ok` means
/// [`restore`] succeeds into any storage made for `info.def` with room for `info.len` disks.
pub fn info(bytes: &[u8]) -> Result<Info, Error> {
    parse(bytes).map(|p| p.info)
}

fn parse(bytes: &[u8]) -> Result<Parsed, Error> {
    let mut r = Reader { buf: bytes, at: 0 };
    if r.take::<8>()? != MAGIC
        || r.u32()? != VERSION
        || r.u32()? != KIND_CA
        || r.u64()? != layout_hash()
    {
        return Err(Error::BadSnapshot);
    }
    let plen = usize::try_from(r.u64()?).map_err(|_| Error::BadSnapshot)?;
    let total = HEADER
        .checked_add(plen)
        .and_then(|v| v.checked_add(8))
        .ok_or(Error::BadSnapshot)?;
    if bytes.len() < total || plen < FIXED_PAYLOAD || !(plen - FIXED_PAYLOAD).is_multiple_of(24) {
        return Err(Error::BadSnapshot);
    }
    let sum = u64::from_le_bytes(
        bytes[total - 8..total]
            .try_into()
            .map_err(|_| Error::BadSnapshot)?,
    );
    if checksum(&bytes[..total - 8]) != sum {
        return Err(Error::BadSnapshot);
    }
    let f = [r.f64()?, r.f64()?, r.f64()?, r.f64()?, r.f64()?];
    let seed = r.u64()?;
    let grid_rows = r.u32()?;
    let lateral = match r.u32()? {
        0 => Lateral::Periodic,
        1 => Lateral::Walls,
        _ => return Err(Error::BadSnapshot),
    };
    let bottom = match r.u32()? {
        0 => Bottom::BaseRow,
        1 => Bottom::Floor,
        _ => return Err(Error::BadSnapshot),
    };
    let def = BedDef {
        width: f[0],
        radius: f[1],
        radius_max: f[2],
        base_radius: f[3],
        theta_c_deg: f[4],
        seed,
        grid_rows,
        lateral,
        bottom,
    };
    def.validate().map_err(|_| Error::BadSnapshot)?;
    let (cap, _ncol, _nrow) = (r.u32()?, r.u32()?, r.u32()?);
    let (len, n_base) = (r.u32()?, r.u32()?);
    let _pad = r.u32()?;
    let draws = [r.u64()?, r.u64()?, r.u64()?];
    let mut cv = [0u64; 8];
    for v in cv.iter_mut() {
        *v = r.u64()?;
    }
    let ndisks = (plen - FIXED_PAYLOAD) / 24;
    if ndisks != len as usize
        || n_base as usize != def.base_count()
        || len < n_base
        || cap < len
        || cap as usize > crate::storage::MAX_CAPACITY
    {
        return Err(Error::BadSnapshot);
    }
    // The counters of a bed granbed built: the final outcomes add up to the deposited disks,
    // at most every deposited disk rolled, and each fell off its pivot fewer than 2^32 times
    // (deposition caps its events far lower). Forged counters of u64::MAX overflowed the next
    // addition, a panic in builds with overflow checks (fuzz finding F8).
    let deposited = (len - n_base) as u64;
    let finals = [cv[0], cv[1], cv[2], cv[3], cv[4], cv[7]]
        .iter()
        .try_fold(0u64, |a, &v| a.checked_add(v));
    if finals != Some(deposited)
        || cv[5] > deposited
        || cv[6] > deposited.saturating_mul(u32::MAX as u64)
    {
        return Err(Error::BadSnapshot);
    }
    // Check every disk: finite, inside the width, and of a radius the definition allows (the
    // base row exactly where `BedMut::init` puts it). A radius outside the definition's range
    // would make every neighbourhood query around that disk scan a box of its size: a forged
    // snapshot with r = 1e300 hung the invariant check and the metrics (fuzz finding F3).
    //
    // Heights are bounded too: disk i rests on a disk j < i (or the base or the floor), so
    // -dmax <= y_i <= (i + 1) dmax in any bed granbed builds. A forged disk at y = 1e91 made
    // every top-down column scan start 2^63 rows up (fuzz finding F6).
    let disks_at = r.at;
    let rb = def.base_radius;
    let dmax = 2.0 * def.max_radius();
    for i in 0..ndisks {
        let k = Disk {
            x: r.f64()?,
            y: r.f64()?,
            r: r.f64()?,
        };
        let ok = if i < n_base as usize {
            k.x == (2 * i + 1) as f64 * rb && k.y == 0.0 && k.r == rb
        } else {
            k.x.is_finite()
                && k.y.is_finite()
                && k.y >= -dmax
                && k.y <= (i + 1) as f64 * dmax
                && k.r >= def.radius
                && k.r <= def.radius_max.max(def.radius)
                && k.x >= 0.0
                && k.x <= def.width
        };
        if !ok {
            return Err(Error::BadSnapshot);
        }
    }
    Ok(Parsed {
        info: Info {
            kind: KIND_CA,
            def,
            len: len as usize,
            capacity: cap as usize,
        },
        n_base,
        draws,
        counters: cv,
        disks_at,
    })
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
    let (def, len, ndisks) = (p.info.def, p.info.len as u32, p.info.len);
    let seed = def.seed;
    let (draws, cv) = (p.draws, p.counters);
    // The target storage: same definition, room for every saved disk.
    let mut st = BedState::new(&def, layout).map_err(|_| Error::BadSnapshot)?;
    if (len as usize) > layout.capacity {
        return Err(Error::CapacityExceeded);
    }
    if disks.len() < layout.capacity
        || next.len() < layout.capacity
        || grid.len() < layout.grid_words
    {
        return Err(Error::StorageTooSmall);
    }
    st.len = len;
    st.n_base = p.n_base;
    st.drop = Stream::at(seed, rng::DROP, draws[0]);
    st.radius = Stream::at(seed, rng::RADIUS, draws[1]);
    st.tie = Stream::at(seed, rng::TIE, draws[2]);
    st.counters = Counters {
        stuck_first: cv[0],
        stuck_after_fall: cv[1],
        stuck_second: cv[2],
        local_min: cv[3],
        floor: cv[4],
        rolled: cv[5],
        fell_off: cv[6],
        event_cap: cv[7],
    };
    // All checks passed: write.
    let mut r = Reader {
        buf: bytes,
        at: p.disks_at,
    };
    for slot in disks[..ndisks].iter_mut() {
        *slot = Disk {
            x: r.f64()?,
            y: r.f64()?,
            r: r.f64()?,
        };
    }
    *state = st;
    GridMut {
        dims: state.dims,
        words: grid,
        next,
    }
    .rebuild(disks, ndisks);
    BedMut::attach(state, disks, next, grid)
}
