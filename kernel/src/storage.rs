// SPDX-License-Identifier: MIT OR Apache-2.0
//! Bed storage without a heap.
//!
//! A bed is plain data in three arrays plus a small state record:
//! - `disks: [Disk; capacity]` (24 bytes per disk: centre and radius, f64),
//! - `next: [u32; capacity]` (4 bytes per disk: the cell-list link),
//! - `grid: [u32; words]` (the column tops and cell heads of [`crate::grid`]),
//! - [`BedState`] (definition, counts, random streams, counters; a few hundred bytes).
//!
//! Two ways to own them, one set of algorithms:
//! - [`Bed<N, G>`]: capacity `N` disks and `G` grid words in the type (heapless style), for Rust
//!   users;
//! - [`BedMut`]/[`BedRef`]: views over slices the caller owns (a static array, the stack, its own
//!   allocator), sized at run time with [`Layout`]; the C ABI places a bed this way.
//!
//! Disks `0..base_count` are the fixed base row; deposited disks follow in deposition order and
//! never move in the critical-angle model. A CA bed holds nothing else: contact arrays and
//! solver state belong to the contact-dynamics storage and cost a CA bed nothing.

use crate::def::{BedDef, Lateral};
use crate::error::Error;
use crate::grid::{GridDims, GridMut, GridRef};
use crate::rng::{self, Stream};

/// One disk: centre (x in [0, width), y) and radius, in diameters.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Disk {
    /// Centre abscissa.
    pub x: f64,
    /// Centre height (base centres at 0).
    pub y: f64,
    /// Radius.
    pub r: f64,
}

impl Disk {
    /// The all-zero disk, used to fill unused storage.
    pub const ZERO: Disk = Disk {
        x: 0.0,
        y: 0.0,
        r: 0.0,
    };
}

/// How each deposited disk came to rest, and what happened on the way (per bed, cumulative).
/// The first five are final outcomes and add up to the number of deposited disks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[repr(C)]
pub struct Counters {
    /// Froze at its very first contact (|theta| < theta_c).
    pub stuck_first: u64,
    /// Froze by the stick rule at the first contact after falling off a pivot.
    pub stuck_after_fall: u64,
    /// Froze by rule 1 (|psi| < theta_c) at a contact reached by rolling.
    pub stuck_second: u64,
    /// Froze in a local minimum (supports on opposite sides of its vertical).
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

impl Counters {
    /// Adds `d` field by field.
    pub fn add(&mut self, d: &Counters) {
        self.stuck_first += d.stuck_first;
        self.stuck_after_fall += d.stuck_after_fall;
        self.stuck_second += d.stuck_second;
        self.local_min += d.local_min;
        self.floor += d.floor;
        self.rolled += d.rolled;
        self.fell_off += d.fell_off;
        self.event_cap += d.event_cap;
    }
}

/// Sizes of the three arrays a bed needs (the "size query").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Disk capacity, base disks included.
    pub capacity: usize,
    /// Grid columns.
    pub ncol: u32,
    /// Grid rows.
    pub nrow: u32,
    /// Words of `u32` grid storage: `ncol * (1 + nrow)`.
    pub grid_words: usize,
}

impl Layout {
    /// Array sizes for `def` with room for `capacity` disks (base included). Rows come from
    /// `def.grid_rows`, or when it is 0 from [`grid_rows_for`].
    pub fn for_def(def: &BedDef, capacity: usize) -> Result<Layout, Error> {
        def.validate()?;
        if capacity < def.base_count() || capacity > MAX_CAPACITY {
            return Err(Error::InvalidArgument);
        }
        let ncol = ncol_for(def);
        let nrow = if def.grid_rows > 0 {
            def.grid_rows
        } else {
            grid_rows_for(def, capacity)
        };
        if nrow as u64 * ncol as u64 > MAX_GRID_CELLS {
            return Err(Error::InvalidArgument);
        }
        Ok(Layout {
            capacity,
            ncol,
            nrow,
            grid_words: GridDims::words(ncol, nrow),
        })
    }

    /// The layout of `capacity` disks over an `ncol` x `nrow` grid, computable at compile time:
    /// `const BYTES: usize = Layout::from_dims(332, 32, 31).total_bytes();` sizes a static
    /// buffer for the default bed with 300 deposited disks (ncol = floor(width / (2 r_max)),
    /// nrow as [`grid_rows_for`] or `BedDef::grid_rows`).
    pub const fn from_dims(capacity: usize, ncol: u32, nrow: u32) -> Layout {
        Layout {
            capacity,
            ncol,
            nrow,
            grid_words: GridDims::words(ncol, nrow),
        }
    }

    /// Bytes of the three arrays (disks, links, grid), excluding the [`BedState`].
    pub const fn array_bytes(&self) -> usize {
        self.capacity * (core::mem::size_of::<Disk>() + 4) + self.grid_words * 4
    }

    /// Bytes of the whole bed: state plus arrays.
    pub const fn total_bytes(&self) -> usize {
        core::mem::size_of::<BedState>() + self.array_bytes()
    }
}

/// Largest disk capacity (indices are `u32`; `u32::MAX` marks "none").
pub const MAX_CAPACITY: usize = (u32::MAX - 1) as usize;
/// Largest grid accepted.
pub const MAX_GRID_CELLS: u64 = 1 << 31;

/// Number of grid columns: cells of side `2 r_max` across the width (at least one).
pub fn ncol_for(def: &BedDef) -> u32 {
    let c = 2.0 * def.max_radius();
    ((def.width / c) as u32).max(1)
}

/// Automatic row count: the height a bed of `capacity` disks reaches at solid fraction 0.30
/// (below the ballistic limit 0.3568 of Meakin 1985, quoted in the paper), plus four rows.
pub fn grid_rows_for(def: &BedDef, capacity: usize) -> u32 {
    let c = 2.0 * def.max_radius();
    let rm = 0.5 * (def.radius + def.radius_max);
    let area = capacity as f64 * core::f64::consts::PI * rm * rm;
    let h = area / (def.width * 0.30);
    ((h / c) as u32).saturating_add(4).max(4)
}

/// Everything a bed is besides its arrays: definition, counts, streams and counters.
#[derive(Clone, Debug, PartialEq)]
pub struct BedState {
    pub(crate) def: BedDef,
    pub(crate) dims: GridDims,
    pub(crate) len: u32,
    pub(crate) n_base: u32,
    pub(crate) capacity: u32,
    pub(crate) drop: Stream,
    pub(crate) radius: Stream,
    pub(crate) tie: Stream,
    pub(crate) counters: Counters,
    /// theta_c in radians.
    pub(crate) theta_c: f64,
}

impl BedState {
    /// A fresh state for `def` over storage of `layout` (no disk placed yet; see [`BedMut::init`]).
    pub fn new(def: &BedDef, layout: &Layout) -> Result<BedState, Error> {
        def.validate()?;
        if layout.capacity < def.base_count() || layout.ncol != ncol_for(def) || layout.nrow == 0 {
            return Err(Error::InvalidArgument);
        }
        let dims = GridDims {
            ncol: layout.ncol,
            nrow: layout.nrow,
            cell: 2.0 * def.max_radius(),
            width: def.width,
            periodic: def.lateral == Lateral::Periodic,
        };
        Ok(BedState {
            def: *def,
            dims,
            len: 0,
            n_base: def.base_count() as u32,
            capacity: layout.capacity as u32,
            drop: Stream::new(def.seed, rng::DROP),
            radius: Stream::new(def.seed, rng::RADIUS),
            tie: Stream::new(def.seed, rng::TIE),
            counters: Counters::default(),
            theta_c: def.theta_c_deg.to_radians(),
        })
    }

    /// The definition the bed was made from.
    pub fn def(&self) -> &BedDef {
        &self.def
    }
    /// Disks in the bed, base included.
    pub fn len(&self) -> usize {
        self.len as usize
    }
    /// `true` when the bed holds no disk at all (not even a base row).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// Disk capacity, base included.
    pub fn capacity(&self) -> usize {
        self.capacity as usize
    }
    /// Number of fixed base disks.
    pub fn base_count(&self) -> usize {
        self.n_base as usize
    }
    /// Deposited disks.
    pub fn deposited(&self) -> usize {
        (self.len - self.n_base) as usize
    }
    /// Deposition counters.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
    /// Grid dimensions.
    pub fn grid_dims(&self) -> &GridDims {
        &self.dims
    }
    /// The drop-position stream (positions of the drop sequence).
    pub fn drop_stream(&self) -> &Stream {
        &self.drop
    }
    /// The radius stream (radii of a polydisperse drop sequence).
    pub fn radius_stream(&self) -> &Stream {
        &self.radius
    }
    /// The tie stream (roll direction at an exact apex landing).
    pub fn tie_stream(&self) -> &Stream {
        &self.tie
    }

    /// Draws the next element of the drop sequence: `(x, r)`. With walls, `x` is uniform in
    /// [r, width - r]; otherwise uniform in [0, width). The radius is drawn first (from the
    /// radius stream, only for a polydisperse bed), then the position (one `uniform()`).
    pub fn next_drop(&mut self) -> (f64, f64) {
        next_drop(&self.def, &mut self.drop, &mut self.radius)
    }
}

/// The drop sequence of `def`: the same function serves the critical-angle model and
/// contact-dynamics deposition, so the same seed gives both the same sequence.
pub fn next_drop(def: &BedDef, drop: &mut Stream, radius: &mut Stream) -> (f64, f64) {
    let r = if def.is_polydisperse() {
        def.radius + (def.radius_max - def.radius) * radius.uniform()
    } else {
        def.radius
    };
    let u = drop.uniform();
    let x = match def.lateral {
        Lateral::Periodic => def.width * u,
        Lateral::Walls => r + (def.width - 2.0 * r) * u,
    };
    (x, r)
}

/// Mutable view of a bed over caller-owned arrays.
pub struct BedMut<'a> {
    pub(crate) st: &'a mut BedState,
    pub(crate) disks: &'a mut [Disk],
    pub(crate) next: &'a mut [u32],
    pub(crate) grid: &'a mut [u32],
}

/// Shared view of a bed over caller-owned arrays.
#[derive(Clone, Copy)]
pub struct BedRef<'a> {
    pub(crate) st: &'a BedState,
    pub(crate) disks: &'a [Disk],
    pub(crate) next: &'a [u32],
    pub(crate) grid: &'a [u32],
}

fn check_lengths(st: &BedState, disks: usize, next: usize, grid: usize) -> Result<(), Error> {
    let words = GridDims::words(st.dims.ncol, st.dims.nrow);
    if disks < st.capacity as usize || next < st.capacity as usize || grid < words {
        return Err(Error::StorageTooSmall);
    }
    Ok(())
}

impl<'a> BedMut<'a> {
    /// Makes a new bed from `def` in the given storage and places its base row.
    /// `state` is overwritten; on error nothing is written.
    pub fn init(
        state: &'a mut BedState,
        disks: &'a mut [Disk],
        next: &'a mut [u32],
        grid: &'a mut [u32],
        def: &BedDef,
        layout: &Layout,
    ) -> Result<BedMut<'a>, Error> {
        let st = BedState::new(def, layout)?;
        check_lengths(&st, disks.len(), next.len(), grid.len())?;
        *state = st;
        let mut bed = BedMut {
            st: state,
            disks,
            next,
            grid,
        };
        bed.place_base();
        Ok(bed)
    }

    /// Re-attaches a state to the arrays it was made with (checks the lengths only).
    pub fn attach(
        state: &'a mut BedState,
        disks: &'a mut [Disk],
        next: &'a mut [u32],
        grid: &'a mut [u32],
    ) -> Result<BedMut<'a>, Error> {
        check_lengths(state, disks.len(), next.len(), grid.len())?;
        Ok(BedMut {
            st: state,
            disks,
            next,
            grid,
        })
    }

    fn place_base(&mut self) {
        let nb = self.st.n_base as usize;
        let rb = self.st.def.base_radius;
        for (k, d) in self.disks[..nb].iter_mut().enumerate() {
            *d = Disk {
                x: (2 * k + 1) as f64 * rb,
                y: 0.0,
                r: rb,
            };
        }
        self.st.len = nb as u32;
        GridMut {
            dims: self.st.dims,
            words: self.grid,
            next: self.next,
        }
        .rebuild(self.disks, nb);
    }

    /// Read-only view of the same bed.
    pub fn as_ref(&self) -> BedRef<'_> {
        BedRef {
            st: self.st,
            disks: self.disks,
            next: self.next,
            grid: self.grid,
        }
    }

    /// The state record.
    pub fn state(&self) -> &BedState {
        self.st
    }

    /// Deposits `n` disks by the critical-angle model. Refused as a whole (bed unchanged) when
    /// fewer than `n` places are left.
    #[cfg(feature = "ca")]
    pub fn deposit(&mut self, n: usize) -> Result<(), Error> {
        if n > self.st.capacity as usize - self.st.len as usize {
            return Err(Error::CapacityExceeded);
        }
        for _ in 0..n {
            crate::deposition::deposit_one(self)?;
        }
        Ok(())
    }
}

impl<'a> BedRef<'a> {
    /// Wraps a state and its arrays (checks the lengths only).
    pub fn new(
        state: &'a BedState,
        disks: &'a [Disk],
        next: &'a [u32],
        grid: &'a [u32],
    ) -> Result<Self, Error> {
        check_lengths(state, disks.len(), next.len(), grid.len())?;
        Ok(BedRef {
            st: state,
            disks,
            next,
            grid,
        })
    }
    /// The state record.
    pub fn state(&self) -> &'a BedState {
        self.st
    }
    /// All disks in the bed (base first, then deposition order).
    pub fn disks(&self) -> &'a [Disk] {
        &self.disks[..self.st.len as usize]
    }
    /// The cell grid.
    pub fn grid(&self) -> GridRef<'a> {
        GridRef {
            dims: self.st.dims,
            words: self.grid,
            next: self.next,
        }
    }
    /// Copies positions and radii into `out` (first `min(len, out.len())` disks); returns the
    /// number of disks in the bed.
    pub fn disks_into(&self, out: &mut [Disk]) -> usize {
        let d = self.disks();
        let n = d.len().min(out.len());
        out[..n].copy_from_slice(&d[..n]);
        d.len()
    }

    /// 64-bit FNV-1a hash (Fowler, Noll, Vo) of the bed's state: disk count, base count, the
    /// bit patterns of every centre and radius, the draw counts of every stream and the
    /// counters. Equal hashes on two platforms mean bit-identical beds.
    pub fn state_hash(&self) -> u64 {
        let mut h = Fnv::new();
        h.u64(self.st.len as u64);
        h.u64(self.st.n_base as u64);
        for d in self.disks() {
            h.u64(d.x.to_bits());
            h.u64(d.y.to_bits());
            h.u64(d.r.to_bits());
        }
        h.u64(self.st.drop.draws());
        h.u64(self.st.radius.draws());
        h.u64(self.st.tie.draws());
        let c = &self.st.counters;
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
            h.u64(v);
        }
        h.finish()
    }
}

/// 64-bit FNV-1a over little-endian bytes.
pub(crate) struct Fnv(u64);
impl Fnv {
    pub(crate) fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    pub(crate) fn u64(&mut self, v: u64) {
        for b in v.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    pub(crate) fn finish(&self) -> u64 {
        self.0
    }
}

/// A bed that owns its storage: capacity `N` disks (base included) and `G` grid words in the
/// type, like `heapless::Vec<T, N>`. With `def.grid_rows == 0` it uses every grid word it has.
///
/// A `Bed` is large (`28 N + 4 G` bytes); put big ones in a `static` or a `Box`, not on a
/// small stack.
#[derive(Clone)]
pub struct Bed<const N: usize, const G: usize> {
    st: BedState,
    disks: [Disk; N],
    next: [u32; N],
    grid: [u32; G],
}

impl<const N: usize, const G: usize> Bed<N, G> {
    /// A new bed made from `def`, base row placed.
    pub fn new(def: &BedDef) -> Result<Self, Error> {
        const { assert!(N <= MAX_CAPACITY, "capacity too large") };
        let layout = Self::layout(def)?;
        let st = BedState::new(def, &layout)?;
        let mut bed = Bed {
            st,
            disks: [Disk::ZERO; N],
            next: [0; N],
            grid: [0; G],
        };
        BedMut::init(
            &mut bed.st,
            &mut bed.disks,
            &mut bed.next,
            &mut bed.grid,
            def,
            &layout,
        )?;
        Ok(bed)
    }

    /// The layout this type gives `def`.
    pub fn layout(def: &BedDef) -> Result<Layout, Error> {
        def.validate()?;
        let ncol = ncol_for(def);
        let rows = if def.grid_rows > 0 {
            def.grid_rows as usize
        } else {
            (G / ncol as usize).saturating_sub(1)
        };
        if rows == 0 || GridDims::words(ncol, rows as u32) > G {
            return Err(Error::StorageTooSmall);
        }
        let mut d = *def;
        d.grid_rows = rows as u32;
        Layout::for_def(&d, N)
    }

    /// Mutable view (deposition and everything else that changes the bed).
    pub fn view_mut(&mut self) -> BedMut<'_> {
        BedMut {
            st: &mut self.st,
            disks: &mut self.disks,
            next: &mut self.next,
            grid: &mut self.grid,
        }
    }

    /// Read-only view (metrics, readers, hash).
    pub fn view(&self) -> BedRef<'_> {
        BedRef {
            st: &self.st,
            disks: &self.disks,
            next: &self.next,
            grid: &self.grid,
        }
    }

    /// Deposits `n` disks (see [`BedMut::deposit`]).
    #[cfg(feature = "ca")]
    pub fn deposit(&mut self, n: usize) -> Result<(), Error> {
        self.view_mut().deposit(n)
    }

    /// The state record.
    pub fn state(&self) -> &BedState {
        &self.st
    }

    /// All disks in the bed.
    pub fn disks(&self) -> &[Disk] {
        &self.disks[..self.st.len as usize]
    }

    /// Disk capacity, base included.
    pub const fn capacity(&self) -> usize {
        N
    }

    /// `true` when no further disk fits.
    pub fn is_full(&self) -> bool {
        self.st.len as usize == N
    }

    /// Disks in the bed, base included.
    pub fn len(&self) -> usize {
        self.st.len as usize
    }

    /// `true` when the bed holds no disk at all.
    pub fn is_empty(&self) -> bool {
        self.st.len == 0
    }
}

/// Grid words an owned [`Bed`] needs for `def` and `capacity` with automatic rows; use it as the
/// second const parameter: `Bed::<1032, { granbed::grid_words_default(1032) }>` for the
/// default definition. Const-evaluable for the default-style monodisperse, periodic case.
pub const fn grid_words_default(capacity: usize) -> usize {
    // Default definition: width 32, radius 1/2, cell 1, ncol 32.
    let ncol = 32usize;
    let h = capacity as f64 * core::f64::consts::PI * 0.25 / (32.0 * 0.30);
    ncol * (1 + h as usize + 4)
}
