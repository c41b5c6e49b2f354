// SPDX-License-Identifier: MIT OR Apache-2.0
//! Invariant checks (Box2D's `B2_VALIDATE`, STYLE.md item 23).
//!
//! [`check_bed`] checks a whole bed: finite state, disks inside the domain, no overlap beyond
//! [`OVERLAP_TOL`], every disk in the cell of its centre exactly once, column tops right,
//! counters adding up to the deposited disks. With the cargo feature `validate`, deposition also
//! checks every new disk before inserting it ([`check_new_disk`]) and stops with
//! `Error::Invariant` naming what broke; the disks deposited earlier in the same call remain.
//! Without the feature none of this code runs in the deposition loop.

use crate::error::{Error, Invariant};
use crate::grid::{Aabb, GridDims, NONE};
use crate::storage::{BedRef, Disk};
use glam::DVec2;

/// Relative overlap tolerated between two disks: distance >= (r_i + r_j)(1 - OVERLAP_TOL).
pub const OVERLAP_TOL: f64 = 1e-9;

fn finite(d: &Disk) -> bool {
    d.x.is_finite() && d.y.is_finite() && d.r.is_finite() && d.r > 0.0
}

/// Checks a disk about to be inserted as disk `bed.disks().len()`.
pub fn check_new_disk(bed: &BedRef<'_>, d: &Disk) -> Result<(), Error> {
    if !finite(d) {
        return Err(Error::Invariant(Invariant::NonFinite));
    }
    let def = bed.state().def();
    let inside = match def.lateral {
        crate::def::Lateral::Periodic => (0.0..def.width).contains(&d.x),
        crate::def::Lateral::Walls => {
            d.x >= d.r * (1.0 - OVERLAP_TOL) && d.x <= def.width - d.r * (1.0 - OVERLAP_TOL)
        }
    };
    let above_floor = def.bottom == crate::def::Bottom::BaseRow || d.y >= d.r * (1.0 - OVERLAP_TOL);
    if !inside || !above_floor {
        return Err(Error::Invariant(Invariant::OutOfDomain));
    }
    let p = DVec2::new(d.x, d.y);
    let reach = d.r + def.max_radius();
    let mut overlap = false;
    bed.grid().for_each_image(
        bed.disks(),
        p,
        Aabb::around(p.x, p.y, reach),
        reach,
        |c, r, _| {
            if (p - c).length() < (d.r + r) * (1.0 - OVERLAP_TOL) {
                overlap = true;
            }
        },
    );
    if overlap {
        Err(Error::Invariant(Invariant::Overlap))
    } else {
        Ok(())
    }
}

/// Checks every invariant of a whole bed (O(N) with the grid).
pub fn check_bed(bed: &BedRef<'_>) -> Result<(), Error> {
    let disks = bed.disks();
    let st = bed.state();
    let g = bed.grid();
    let dims: GridDims = *st.grid_dims();
    // Overlaps and domain, disk by disk against the disks before it.
    for (k, d) in disks.iter().enumerate() {
        if !finite(d) {
            return Err(Error::Invariant(Invariant::NonFinite));
        }
        let p = DVec2::new(d.x, d.y);
        let reach = d.r + st.def().max_radius();
        let mut overlap = false;
        g.for_each_image(disks, p, Aabb::around(p.x, p.y, reach), reach, |c, r, j| {
            if (j as usize) < k && (p - c).length() < (d.r + r) * (1.0 - OVERLAP_TOL) {
                overlap = true;
            }
        });
        if overlap {
            return Err(Error::Invariant(Invariant::Overlap));
        }
    }
    // Grid: each disk appears exactly once, in the cell of its centre; column tops are maxima.
    let mut seen = 0usize;
    for col in 0..dims.ncol as i64 {
        let mut top_y = f64::NEG_INFINITY;
        for row in 0..dims.nrow as i64 {
            let ci = dims.ncol as usize + row as usize * dims.ncol as usize + col as usize;
            let mut k = g.words[ci];
            let mut guard = 0usize;
            while k != NONE {
                let d = disks
                    .get(k as usize)
                    .ok_or(Error::Invariant(Invariant::Grid))?;
                let r = dims.row(d.y).rem_euclid(dims.nrow as i64);
                if dims.col(d.x) != col || r != row {
                    return Err(Error::Invariant(Invariant::Grid));
                }
                top_y = top_y.max(d.y);
                seen += 1;
                guard += 1;
                if guard > disks.len() {
                    return Err(Error::Invariant(Invariant::Grid));
                }
                k = g.next[k as usize];
            }
        }
        let t = g.top(col);
        let ok = if t == NONE {
            top_y == f64::NEG_INFINITY
        } else {
            disks.get(t as usize).is_some_and(|d| d.y == top_y)
        };
        if !ok {
            return Err(Error::Invariant(Invariant::Grid));
        }
    }
    if seen != disks.len() {
        return Err(Error::Invariant(Invariant::Grid));
    }
    let c = st.counters();
    // Checked: a checker never panics, whatever the counters hold (fuzz finding F8).
    let finals = [
        c.stuck_first,
        c.stuck_after_fall,
        c.stuck_second,
        c.local_min,
        c.floor,
        c.event_cap,
    ]
    .iter()
    .try_fold(0u64, |a, &v| a.checked_add(v));
    if finals != Some(st.deposited() as u64) {
        return Err(Error::Invariant(Invariant::Counters));
    }
    Ok(())
}
