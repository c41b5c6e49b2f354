// SPDX-License-Identifier: MIT OR Apache-2.0
//! The byte format both snapshot kinds share, written and read by one implementation: the
//! little-endian [`Writer`] and [`Reader`], the header and its FNV-1a 64 checksum, and the bed
//! part of the payload (definition, array layout, counts, stream draw counts, CA counters,
//! disks), which a CD snapshot (`crate::cd::snapshot`) carries exactly as a CA snapshot
//! (`crate::snapshot`) does.

use super::{MAGIC, VERSION};
use crate::def::{BedDef, Bottom, Lateral};
use crate::error::Error;
use crate::grid::GridMut;
use crate::rng::{self, Stream};
use crate::storage::{BedMut, BedState, Counters, Disk, Fnv, MAX_CAPACITY};

/// Bytes of the header: magic, version, kind, layout hash, payload length.
pub(crate) const HEADER: usize = 8 + 4 + 4 + 8 + 8;
/// Bytes of the bed part of a payload, disks excluded.
pub(crate) const BED_PAYLOAD: usize = 5 * 8 + 8 + 3 * 4 + 3 * 4 + 3 * 4 + 3 * 8 + 8 * 8;
/// Bytes of one saved disk (x, y, r).
pub(crate) const DISK_BYTES: usize = 24;

/// The field list of the bed part, spliced by `concat!` into both layout strings.
macro_rules! bed_layout {
    () => {
        "width radius radius_max base_radius theta_c_deg:f64 seed:u64 grid_rows lateral \
bottom:u32 capacity ncol nrow:u32 len n_base:u32 pad:u32 drop radius tie:u64 counters:8u64"
    };
}
pub(crate) use bed_layout;

/// FNV-1a 64 of a layout string: the layout hash of a snapshot kind.
pub(crate) fn layout_hash(layout: &str) -> u64 {
    let mut h = Fnv::new();
    for b in layout.bytes() {
        h.u64(b as u64);
    }
    h.finish()
}

/// FNV-1a 64 of `b` taken 8 bytes at a time (the last word zero-padded): the checksum.
pub(crate) fn checksum(b: &[u8]) -> u64 {
    let mut h = Fnv::new();
    for chunk in b.chunks(8) {
        let mut w = [0u8; 8];
        w[..chunk.len()].copy_from_slice(chunk);
        h.u64(u64::from_le_bytes(w));
    }
    h.finish()
}

// The `inline` attributes below are code-size choices, measured on the `full` firmware
// (opt-level "z", docs/footprint.md): without them the shared functions cost up to 0.8 KB
// more than the two hand-written copies they replace.

/// Little-endian writer over a buffer sized in advance (every write is in bounds).
pub(crate) struct Writer<'a> {
    buf: &'a mut [u8],
    at: usize,
}

impl<'a> Writer<'a> {
    /// A snapshot of exactly `out.len()` bytes: writes the header (payload length
    /// `out.len() - HEADER - 8`).
    #[inline(never)]
    pub(crate) fn start(out: &'a mut [u8], kind: u32, layout_hash: u64) -> Writer<'a> {
        let plen = (out.len() - HEADER - 8) as u64;
        let mut w = Writer { buf: out, at: 0 };
        w.bytes(&MAGIC);
        w.u32(VERSION);
        w.u32(kind);
        w.u64(layout_hash);
        w.u64(plen);
        w
    }
    /// Ends the snapshot: the checksum of everything written before it.
    pub(crate) fn seal(mut self) {
        let sum = checksum(&self.buf[..self.at]);
        self.u64(sum);
    }
    fn bytes(&mut self, b: &[u8]) {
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

/// Little-endian reader; reading past the end is `BadSnapshot`.
pub(crate) struct Reader<'a> {
    pub(crate) buf: &'a [u8],
    pub(crate) at: usize,
}

impl<'a> Reader<'a> {
    /// Checks the header (magic, version, `kind`, `layout_hash`), that `bytes` hold the whole
    /// snapshot and its payload at least `min_payload` bytes, and the checksum. Returns a reader
    /// at the first payload byte and the payload length.
    pub(crate) fn open(
        bytes: &'a [u8],
        kind: u32,
        layout_hash: u64,
        min_payload: usize,
    ) -> Result<(Reader<'a>, usize), Error> {
        let bad = Error::BadSnapshot;
        let mut r = Reader { buf: bytes, at: 0 };
        if r.take::<8>()? != MAGIC
            || r.u32()? != VERSION
            || r.u32()? != kind
            || r.u64()? != layout_hash
        {
            return Err(bad);
        }
        let plen = usize::try_from(r.u64()?).map_err(|_| bad)?;
        let total = HEADER
            .checked_add(plen)
            .and_then(|v| v.checked_add(8))
            .ok_or(bad)?;
        if bytes.len() < total || plen < min_payload {
            return Err(bad);
        }
        let sum = u64::from_le_bytes(bytes[total - 8..total].try_into().map_err(|_| bad)?);
        if checksum(&bytes[..total - 8]) != sum {
            return Err(bad);
        }
        Ok((r, plen))
    }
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
    #[inline(always)]
    pub(crate) fn f64(&mut self) -> Result<f64, Error> {
        Ok(f64::from_bits(self.u64()?))
    }
    #[inline(always)]
    fn disk(&mut self) -> Result<Disk, Error> {
        Ok(Disk {
            x: self.f64()?,
            y: self.f64()?,
            r: self.f64()?,
        })
    }
}

/// Writes the bed part of a payload ([`BED_PAYLOAD`] bytes; the disks follow later, by
/// [`write_disks`]).
#[inline(never)]
pub(crate) fn write_bed(w: &mut Writer<'_>, st: &BedState) {
    // Exhaustive destructuring: a new field of BedDef or Counters does not compile until it
    // is saved here (and the layout string and the version say so).
    let BedDef {
        width,
        radius,
        radius_max,
        base_radius,
        theta_c_deg,
        seed,
        grid_rows,
        lateral,
        bottom,
    } = &st.def;
    for v in [width, radius, radius_max, base_radius, theta_c_deg] {
        w.f64(*v);
    }
    w.u64(*seed);
    w.u32(*grid_rows);
    w.u32(*lateral as u32);
    w.u32(*bottom as u32);
    w.u32(st.capacity);
    w.u32(st.dims.ncol);
    w.u32(st.dims.nrow);
    w.u32(st.len);
    w.u32(st.n_base);
    w.u32(0);
    w.u64(st.drop.draws());
    w.u64(st.radius.draws());
    w.u64(st.tie.draws());
    let Counters {
        stuck_first,
        stuck_after_fall,
        stuck_second,
        local_min,
        floor,
        rolled,
        fell_off,
        event_cap,
    } = &st.counters;
    for v in [
        stuck_first,
        stuck_after_fall,
        stuck_second,
        local_min,
        floor,
        rolled,
        fell_off,
        event_cap,
    ] {
        w.u64(*v);
    }
}

/// Writes the disks (x, y, r).
pub(crate) fn write_disks(w: &mut Writer<'_>, disks: &[Disk]) {
    for k in disks {
        w.f64(k.x);
        w.f64(k.y);
        w.f64(k.r);
    }
}

/// The bed part of a payload, read and checked by [`read_bed`].
pub(crate) struct BedPart {
    /// The bed definition (validated).
    pub(crate) def: BedDef,
    /// Disk capacity, at least `len`.
    pub(crate) capacity: u32,
    /// Disks, base included, at least `n_base`.
    pub(crate) len: u32,
    /// Base disks: the definition's base count.
    pub(crate) n_base: u32,
    /// Draw counts of the DROP, RADIUS and TIE streams.
    pub(crate) draws: [u64; 3],
    /// The CA counters.
    pub(crate) counters: Counters,
}

impl BedPart {
    /// Writes the saved counts, streams and counters into `st`, a fresh state for `self.def`.
    pub(crate) fn apply(&self, st: &mut BedState) {
        let seed = self.def.seed;
        st.len = self.len;
        st.n_base = self.n_base;
        st.drop = Stream::at(seed, rng::DROP, self.draws[0]);
        st.radius = Stream::at(seed, rng::RADIUS, self.draws[1]);
        st.tie = Stream::at(seed, rng::TIE, self.draws[2]);
        st.counters = self.counters;
    }
}

/// Reads and checks the bed part of a payload: the definition valid, the base count the
/// definition's, `n_base <= len <= capacity <= MAX_CAPACITY`, and counters that later
/// additions cannot overflow. How the final outcomes must add up is the caller's check
/// ([`BedPart::finals`]).
pub(crate) fn read_bed(r: &mut Reader<'_>, kind: u32) -> Result<BedPart, Error> {
    let bad = Error::BadSnapshot;
    let f = [r.f64()?, r.f64()?, r.f64()?, r.f64()?, r.f64()?];
    let seed = r.u64()?;
    let grid_rows = r.u32()?;
    let lateral = match r.u32()? {
        0 => Lateral::Periodic,
        1 => Lateral::Walls,
        _ => return Err(bad),
    };
    let bottom = match r.u32()? {
        0 => Bottom::BaseRow,
        1 => Bottom::Floor,
        _ => return Err(bad),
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
    def.validate().map_err(|_| bad)?;
    let (capacity, _ncol, _nrow) = (r.u32()?, r.u32()?, r.u32()?);
    let (len, n_base, pad) = (r.u32()?, r.u32()?, r.u32()?);
    let draws = [r.u64()?, r.u64()?, r.u64()?];
    let mut cv = [0u64; 8];
    for v in cv.iter_mut() {
        *v = r.u64()?;
    }
    if n_base as usize != def.base_count()
        || len < n_base
        || capacity < len
        || capacity as usize > MAX_CAPACITY
    {
        return Err(bad);
    }
    // The counters of a bed granbed built: at most every deposited disk rolled, and each fell
    // off its pivot fewer than 2^32 times (deposition caps its events far lower). Forged
    // counters of u64::MAX overflowed the next addition, a panic in builds with overflow
    // checks (fuzz finding F8).
    let deposited = (len - n_base) as u64;
    //
    // The final outcomes (every counter but `rolled` and `fell_off`): one for each deposited
    // disk in a CA bed; at most one for each in a CD bed, whose disks above the CA part were
    // deposited by CD. The pad word is written 0: the CA reader has never checked it, the CD
    // reader refuses anything else.
    let finals = [cv[0], cv[1], cv[2], cv[3], cv[4], cv[7]]
        .iter()
        .try_fold(0u64, |a, &v| a.checked_add(v));
    let ok = match kind {
        super::KIND_CA => finals == Some(deposited),
        _ => finals.is_some_and(|s| s <= deposited) && pad == 0,
    };
    if !ok || cv[5] > deposited || cv[6] > deposited.saturating_mul(u32::MAX as u64) {
        return Err(bad);
    }
    Ok(BedPart {
        def,
        capacity,
        len,
        n_base,
        draws,
        counters: Counters {
            stuck_first: cv[0],
            stuck_after_fall: cv[1],
            stuck_second: cv[2],
            local_min: cv[3],
            floor: cv[4],
            rolled: cv[5],
            fell_off: cv[6],
            event_cap: cv[7],
        },
    })
}

/// Reads and checks the `bed.len` saved disks: the base row exactly where `BedMut::init` puts
/// it; every other disk finite, inside the width, of a radius in `[def.radius, rmax]`, and at
/// a height `height_ok(i, y)` accepts. Returns the byte offset of the first disk.
///
/// A radius outside the definition's range would make every neighbourhood query around that
/// disk scan a box of its size (a forged r = 1e300 hung the invariant check and the metrics,
/// fuzz finding F3; a radius below it gave NaN masses in CD, F10); a forged height made every
/// top-down column scan endless (y = 1e91, F6).
pub(crate) fn check_disks(
    r: &mut Reader<'_>,
    bed: &BedPart,
    rmax: f64,
    height_ok: impl Fn(usize, f64) -> bool,
) -> Result<usize, Error> {
    let at = r.at;
    let def = &bed.def;
    let rb = def.base_radius;
    for i in 0..bed.len as usize {
        let k = r.disk()?;
        let ok = if i < bed.n_base as usize {
            k.x == (2 * i + 1) as f64 * rb && k.y == 0.0 && k.r == rb
        } else {
            k.x.is_finite()
                && k.y.is_finite()
                && height_ok(i, k.y)
                && k.r >= def.radius
                && k.r <= rmax
                && k.x >= 0.0
                && k.x <= def.width
        };
        if !ok {
            return Err(Error::BadSnapshot);
        }
    }
    Ok(at)
}

/// The bed part of a restore, once every check has passed and `state` holds the restored
/// state (a fresh one the caller has [`BedPart::apply`]-ed the saved counts to): copies the
/// disks checked by [`check_disks`] (at byte `disks_at` of `bytes`) into `disks`, rebuilds the
/// grid by inserting disks `0..len` in order, and attaches the bed.
pub(crate) fn install_bed<'a>(
    bytes: &[u8],
    disks_at: usize,
    state: &'a mut BedState,
    disks: &'a mut [Disk],
    next: &'a mut [u32],
    grid: &'a mut [u32],
) -> Result<BedMut<'a>, Error> {
    let n = state.len as usize;
    let mut r = Reader {
        buf: bytes,
        at: disks_at,
    };
    for slot in disks[..n].iter_mut() {
        *slot = r.disk()?;
    }
    GridMut {
        dims: state.dims,
        words: grid,
        next,
    }
    .rebuild(disks, n);
    BedMut::attach(state, disks, next, grid)
}
