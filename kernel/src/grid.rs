// SPDX-License-Identifier: MIT OR Apache-2.0
//! A cell grid over caller-owned `u32` storage, wrapped in both directions.
//!
//! Choice: square cells of side `c = 2 r_max` (so any contact partner of a disk lies within the
//! 3 x 3 block around it), `ncol = floor(L / c)` columns over the periodic width and `nrow`
//! rows that wrap vertically (cell row = floor(y / c) mod nrow). Wrapping makes the grid a
//! spatial hash with a fixed size: a bed taller than `nrow * c` stays correct, because every
//! query filters disks by their true row, and only gets slower. Each cell holds a singly linked
//! list (`head` per cell, `next` per disk, `u32::MAX` = end), the Box2D/"linked cell" layout
//! (Allen & Tildesley, *Computer Simulation of Liquids*, sec. 5.3.2): 4 bytes per disk plus
//! 4 bytes per cell, no allocation. Each column also keeps the index of its highest disk, so a
//! falling disk starts its search at the top of the bed instead of at the top of the grid.
//!
//! Alternatives considered: a per-column height list (cheaper for pure ballistic deposition,
//! but rolling needs 2D neighbourhoods); a sorted sweep (needs sorting storage); a scan of all
//! disks (O(N) per deposition, ruled out by the O(1) requirement).
//!
//! Storage layout of the grid words: `[top: ncol][head: ncol * nrow]`.

use crate::geometry::wrap;
use crate::storage::Disk;

/// Marks an empty list or column.
pub const NONE: u32 = u32::MAX;

/// An axis-aligned box `[x0, x1] x [y0, y1]` (x logical: it may leave [0, width) on a periodic bed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Left edge.
    pub x0: f64,
    /// Right edge.
    pub x1: f64,
    /// Bottom edge.
    pub y0: f64,
    /// Top edge.
    pub y1: f64,
}

impl Aabb {
    /// The square of half-side `h` around `(x, y)`.
    #[inline]
    pub fn around(x: f64, y: f64, h: f64) -> Aabb {
        Aabb {
            x0: x - h,
            x1: x + h,
            y0: y - h,
            y1: y + h,
        }
    }
}

/// A top-down column scan (see [`GridRef::scan_down`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scan {
    /// Abscissa of the vertical line.
    pub x: f64,
    /// Half-width of the strip around it, and bound of `value - y_k`.
    pub reach: f64,
    /// Start no higher than this height.
    pub y_cap: f64,
    /// Stop below this height.
    pub y_floor: f64,
}

/// Grid dimensions, derived once from the bed definition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridDims {
    /// Number of columns over the width.
    pub ncol: u32,
    /// Number of (wrapping) rows.
    pub nrow: u32,
    /// Cell side.
    pub cell: f64,
    /// Period in x (the bed width).
    pub width: f64,
    /// `true` when x is periodic.
    pub periodic: bool,
}

impl GridDims {
    /// Words of storage this grid needs.
    pub const fn words(ncol: u32, nrow: u32) -> usize {
        ncol as usize * (1 + nrow as usize)
    }

    /// Column of an abscissa in [0, width].
    #[inline]
    pub fn col(&self, x: f64) -> i64 {
        let c = (x / self.cell) as i64;
        c.clamp(0, self.ncol as i64 - 1)
    }

    /// Logical (unwrapped) row of a height.
    #[inline]
    pub fn row(&self, y: f64) -> i64 {
        libm::floor(y / self.cell) as i64
    }

    #[inline]
    fn cell_index(&self, col: i64, row: i64) -> usize {
        // Two hardware divisions per visited cell otherwise; columns are always in range and
        // rows nearly always.
        let (n, m) = (self.ncol as i64, self.nrow as i64);
        let c = if (0..n).contains(&col) {
            col as usize
        } else {
            col.rem_euclid(n) as usize
        };
        let r = if (0..m).contains(&row) {
            row as usize
        } else {
            row.rem_euclid(m) as usize
        };
        self.ncol as usize + r * self.ncol as usize + c
    }

    /// Calls `f(col)` once for every physical column that meets the abscissa range [x0, x1]
    /// (logical: it may leave [0, width) on a periodic bed, and is then split at the seam).
    /// Non-periodic beds clamp the range to the real columns.
    #[inline]
    pub fn for_cols(&self, x0: f64, x1: f64, mut f: impl FnMut(i64)) {
        let n = self.ncol as i64;
        if !self.periodic {
            for c in self.col(x0.max(0.0))..=self.col(x1.min(self.width)) {
                f(c);
            }
            return;
        }
        if x1 - x0 >= self.width {
            for c in 0..n {
                f(c);
            }
            return;
        }
        let a = crate::geometry::wrap_pos(x0, self.width);
        let b = crate::geometry::wrap_pos(x1, self.width);
        let (ca, cb) = (self.col(a), self.col(b));
        if a <= b {
            for c in ca..=cb {
                f(c);
            }
        } else {
            // The range crosses the seam: [a, width) then [0, b], without repeating a column.
            for c in ca..n {
                f(c);
            }
            for c in 0..=cb.min(ca - 1) {
                f(c);
            }
        }
    }
}

/// Read access to a grid stored in caller-owned words.
#[derive(Clone, Copy)]
pub struct GridRef<'a> {
    /// Dimensions.
    pub dims: GridDims,
    /// `[top: ncol][head: ncol*nrow]`.
    pub words: &'a [u32],
    /// Per-disk `next` links.
    pub next: &'a [u32],
}

impl<'a> GridRef<'a> {
    /// Index of the highest disk of physical column `col`, or [`NONE`].
    #[inline]
    pub fn top(&self, col: i64) -> u32 {
        self.words[col as usize]
    }

    /// Calls `f(k)` for every disk whose centre lies in the box `b` (x logical: periodic images are resolved by the caller with
    /// [`wrap`]). Each disk is reported at most once; some disks just outside may be reported.
    #[inline]
    pub fn for_each_in_box(&self, disks: &[Disk], b: Aabb, mut f: impl FnMut(u32)) {
        let d = &self.dims;
        let r0 = d.row(b.y0);
        let r1 = d.row(b.y1);
        d.for_cols(b.x0, b.x1, |col| {
            for row in r0..=r1 {
                let mut k = self.words[d.cell_index(col, row)];
                while k != NONE {
                    // Filter aliased rows of the wrapped grid by the disk's true row.
                    if d.row(disks[k as usize].y) == row {
                        f(k);
                    }
                    k = self.next[k as usize];
                }
            }
        });
    }

    /// Calls `f(centre, radius, k)` for every periodic image of every disk with its centre in
    /// the box `b`, the image taken nearest to `p` in x, plus the second image
    /// when it is also within `reach` of `p` (only possible in beds a few diameters wide).
    #[inline]
    pub fn for_each_image(
        &self,
        disks: &[Disk],
        p: glam::DVec2,
        b: Aabb,
        reach: f64,
        mut f: impl FnMut(glam::DVec2, f64, u32),
    ) {
        let dims = self.dims;
        self.for_each_in_box(disks, b, |k| {
            let d = disks[k as usize];
            if dims.periodic {
                let dx = wrap(d.x - p.x, dims.width);
                f(glam::DVec2::new(p.x + dx, d.y), d.r, k);
                let dx2 = if dx > 0.0 {
                    dx - dims.width
                } else {
                    dx + dims.width
                };
                if dx2.abs() <= reach {
                    f(glam::DVec2::new(p.x + dx2, d.y), d.r, k);
                }
            } else {
                f(glam::DVec2::new(d.x, d.y), d.r, k);
            }
        });
    }

    /// Top-down scan of the columns covering `[s.x - s.reach, s.x + s.reach]`: visits their disks row by
    /// row, from the row of the highest of them (or of `y_cap` if lower) downwards, and stops once
    /// no disk of a lower row can beat `*best`, assuming every value `f` writes for a disk `k`
    /// is at most `y_k + reach`. `f(k, best)` raises `*best` when `k` gives a higher value.
    /// Used for the first contact of a falling disk and for the surface envelope.
    #[inline]
    pub fn scan_down(
        &self,
        disks: &[Disk],
        s: Scan,
        best: &mut f64,
        mut f: impl FnMut(u32, &mut f64),
    ) {
        let Scan {
            x,
            reach,
            y_cap,
            y_floor,
        } = s;
        let dims = &self.dims;
        let mut cols: heapless::Vec<i64, 8> = heapless::Vec::new();
        let mut top_y = f64::NEG_INFINITY;
        dims.for_cols(x - reach, x + reach, |col| {
            let _ = cols.push(col);
            let t = self.top(col);
            if t != NONE {
                top_y = top_y.max(disks[t as usize].y);
            }
        });
        if top_y == f64::NEG_INFINITY {
            return;
        }
        let row_lo = dims.row(y_floor);
        let mut row = dims.row(top_y.min(y_cap));
        while row >= row_lo {
            if *best >= (row as f64 + 1.0) * dims.cell + reach {
                break;
            }
            for &col in cols.iter() {
                self.for_each_in_cell(disks, col, row, |k| f(k, best));
            }
            row -= 1;
        }
    }

    /// Calls `f(k)` for every disk of column `col` in logical row `row`.
    #[inline]
    pub fn for_each_in_cell(&self, disks: &[Disk], col: i64, row: i64, mut f: impl FnMut(u32)) {
        let d = &self.dims;
        let mut k = self.words[d.cell_index(col, row)];
        while k != NONE {
            if d.row(disks[k as usize].y) == row {
                f(k);
            }
            k = self.next[k as usize];
        }
    }
}

/// Write access to a grid stored in caller-owned words.
pub struct GridMut<'a> {
    /// Dimensions.
    pub dims: GridDims,
    /// `[top: ncol][head: ncol*nrow]`.
    pub words: &'a mut [u32],
    /// Per-disk `next` links.
    pub next: &'a mut [u32],
}

impl<'a> GridMut<'a> {
    /// Empties every cell and column.
    pub fn clear(&mut self) {
        let n = GridDims::words(self.dims.ncol, self.dims.nrow);
        self.words[..n].fill(NONE);
    }

    /// Inserts disk `k` (already written to `disks[k]`) into its cell and column.
    #[inline]
    pub fn insert(&mut self, disks: &[Disk], k: u32) {
        let dk = disks[k as usize];
        let col = self.dims.col(dk.x);
        let ci = self.dims.cell_index(col, self.dims.row(dk.y));
        self.next[k as usize] = self.words[ci];
        self.words[ci] = k;
        let t = self.words[col as usize];
        if t == NONE || disks[t as usize].y < dk.y {
            self.words[col as usize] = k;
        }
    }

    /// Rebuilds the grid from the first `n` disks (used when disks move, as in contact dynamics).
    pub fn rebuild(&mut self, disks: &[Disk], n: usize) {
        self.clear();
        for k in 0..n as u32 {
            self.insert(disks, k);
        }
    }

    /// Read view.
    pub fn as_ref(&self) -> GridRef<'_> {
        GridRef {
            dims: self.dims,
            words: self.words,
            next: self.next,
        }
    }
}

/// Horizontal offset from `a` to `b` in this grid's geometry (minimum image when periodic).
#[inline]
pub fn dx(dims: &GridDims, a: f64, b: f64) -> f64 {
    if dims.periodic {
        wrap(b - a, dims.width)
    } else {
        b - a
    }
}
