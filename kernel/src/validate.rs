// SPDX-License-Identifier: MIT OR Apache-2.0
//! Invariant checks (Box2D's `B2_VALIDATE`, STYLE.md item 23).
//!
//! [`check_bed`] checks a whole bed: finite state, disks inside the domain, no overlap beyond
//! [`OVERLAP_TOL`], every disk in the cell of its centre exactly once, column tops right,
//! counters adding up to the deposited disks. With the cargo feature `validate`, deposition also
//! checks every new disk before inserting it ([`check_new_disk`]) and stops with
//! `Error::Invariant` naming what broke; the disks deposited earlier in the same call remain.
//! Without the feature none of this code runs in the deposition loop.
//!
//! [`check_cd`] checks a contact-dynamics bed right after a step (feature `cd`): finite state
//! (disks, bodies, contacts), disks in the domain, no overlap beyond [`CD_OVERLAP_TOL`], the
//! grid, the contact list (structure, sorted keys, every pair within the sure distance present)
//! and every impulse inside its cone. With `validate` (and `cd`), `CdMut::step` runs it after
//! every step and returns `Error::Invariant` naming what broke; the step itself stays applied.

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
    check_grid(bed)?;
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

/// Grid: each disk appears exactly once, in the cell of its centre; column tops are maxima.
fn check_grid(bed: &BedRef<'_>) -> Result<(), Error> {
    let disks = bed.disks();
    let st = bed.state();
    let g = bed.grid();
    let dims: GridDims = *st.grid_dims();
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
    Ok(())
}

/// Overlap tolerated in a contact-dynamics bed, as a fraction of the radii sum (of the disk's
/// diameter against a wall or the floor): distance >= (r_i + r_j)(1 - CD_OVERLAP_TOL).
///
/// CD resolves contacts at the velocity level with a finite tolerance, so overlaps are not zero:
/// converged runs stay below 1e-5 d, but unconverged steps of rolling-dominated depositions
/// (theta_c <= 30°) show transient overlaps up to about 0.1 d (`docs/cd.md` §10), which the
/// push-out then removes. A quarter of the radii sum is 2.5 times that, and still far from
/// the point where the geometry breaks down (centres crossing, a contact normal flipping).
/// One step can add at most 2 θ h (v_max + g h) of overlap (0.18 d with the defaults), so a
/// single failed solve cannot reach it from a clean bed.
pub const CD_OVERLAP_TOL: f64 = 0.25;

/// Relative slack of the cone checks: |M| <= k P_n (1 + CONE_TOL), |P_t| <= mu_s P_n (1 + CONE_TOL).
pub const CONE_TOL: f64 = 1e-9;

#[cfg(feature = "cd")]
fn bad(i: Invariant) -> Error {
    Error::Invariant(i)
}

/// Checks every invariant of a contact-dynamics bed right after a step (O(N + C log C) with
/// the grid):
///
/// - **NonFinite**: every disk, body (velocity, angle, displacement) and contact value finite;
/// - **OutOfDomain**: periodic x in [0, width), walled x in [0, width];
/// - **Overlap**: no two disks, and no disk and wall or floor, overlap beyond
///   [`CD_OVERLAP_TOL`];
/// - **Grid**: every disk once in the cell of its centre, column tops right;
/// - **Contacts**: at most the capacity; each contact's candidate a mobile disk, its antagonist
///   a disk or a wall or floor the bed has, its image in {-1, 0, 1}, its normal a unit vector,
///   its detection gap within the alert distance, keys strictly increasing (the sorted list the
///   warm start merges), and every pair of disks (not both fixed), every disk and wall, every
///   disk and floor whose gap is at most the sure distance
///   `alert − 2 (θ h (v_max + g h) + alert_margin / 4)` in the list. (A pair missing from the
///   list had a gap above the alert distance at the step's detection configuration, and no
///   disk moves more than θ h (v_max + g h) by its velocity and `alert_margin / 4` by the
///   position projection from there to the end of the step: `docs/cd.md` §3.)
/// - **Cone**: P_n >= 0; P_n = 0 ⇒ P_t = M = 0; |M| <= mu_r ρ P_n (1 + [`CONE_TOL`]) (0 for
///   walls, unbounded for the floor); |P_t| <= mu_s P_n (1 + [`CONE_TOL`]) for finite mu_s
///   (walls are frictionless, mu_s = 0).
///
/// Between steps (after `release`, `add_disk`), new disks have no contacts yet, so only the
/// step hook and callers right after a step should expect the contact check to hold.
#[cfg(feature = "cd")]
pub fn check_cd(cd: &crate::cd::CdRef<'_>) -> Result<(), Error> {
    use crate::cd::{FLOOR, RollingRadius, WALL_LEFT, WALL_RIGHT};
    use crate::def::{Bottom, Lateral};
    let bed = cd.bed();
    let disks = bed.disks();
    let st = bed.state();
    let def = *st.def();
    let cst = cd.state();
    let cdef = cst.def();
    let bodies = cd.bodies();
    let contacts = cd.contacts();
    let len = disks.len();
    let width = def.width;
    let periodic = def.lateral == Lateral::Periodic;
    let walls = def.lateral == Lateral::Walls;
    let floor = def.bottom == Bottom::Floor;
    // Finite state and the domain.
    if bodies.len() != len {
        return Err(bad(Invariant::Contacts));
    }
    for d in disks {
        if !finite(d) {
            return Err(bad(Invariant::NonFinite));
        }
        let inside = if periodic {
            (0.0..width).contains(&d.x)
        } else {
            (0.0..=width).contains(&d.x)
        };
        if !inside {
            return Err(bad(Invariant::OutOfDomain));
        }
    }
    for b in bodies {
        if ![b.vx, b.vy, b.w, b.angle, b.ux, b.uy]
            .iter()
            .all(|v| v.is_finite())
        {
            return Err(bad(Invariant::NonFinite));
        }
    }
    for c in contacts {
        if ![c.nx, c.ny, c.gap, c.pn, c.pt, c.m]
            .iter()
            .all(|v| v.is_finite())
        {
            return Err(bad(Invariant::NonFinite));
        }
    }
    check_grid(&bed)?;
    // Contact list: structure and order.
    if contacts.len() > cst.contact_capacity() {
        return Err(bad(Invariant::Contacts));
    }
    let alert = cst.alert_distance();
    let mut prev: Option<(u32, u32, i32)> = None;
    for c in contacts {
        let ok_i = (c.i as usize) < len && bodies[c.i as usize].fixed == 0;
        let ok_j = match c.j {
            WALL_LEFT | WALL_RIGHT => walls && c.image == 0,
            FLOOR => floor && c.image == 0,
            j => (j as usize) < len && j != c.i && (-1..=1).contains(&c.image),
        };
        let n2 = c.nx * c.nx + c.ny * c.ny;
        if !ok_i || !ok_j || (n2 - 1.0).abs() > 1e-9 || c.gap > alert * (1.0 + 1e-12) {
            return Err(bad(Invariant::Contacts));
        }
        let key = contact_key(c);
        if prev.is_some_and(|p| p >= key) {
            return Err(bad(Invariant::Contacts));
        }
        prev = Some(key);
    }
    // Cones (the law of docs/cd.md §4, written out again here rather than shared with the
    // solver, so that a wrong law in the solver is caught).
    let mu_r = cst.mu_r();
    for c in contacts {
        let ra = disks[c.i as usize].r;
        let (k_roll, mu_s) = match c.j {
            WALL_LEFT | WALL_RIGHT => (0.0, 0.0),
            FLOOR => (f64::INFINITY, f64::INFINITY),
            j => {
                let rb = disks[j as usize].r;
                let rho = match cdef.rolling_radius {
                    RollingRadius::Candidate => ra,
                    RollingRadius::Reduced => ra * rb / (ra + rb),
                    RollingRadius::Mean => 0.5 * (ra + rb),
                    RollingRadius::Max => ra.max(rb),
                };
                (mu_r * rho, cdef.mu_s)
            }
        };
        let ok = if c.pn < 0.0 {
            false
        } else if c.pn == 0.0 {
            c.pt == 0.0 && c.m == 0.0
        } else {
            let m_ok = k_roll == f64::INFINITY || c.m.abs() <= k_roll * c.pn * (1.0 + CONE_TOL);
            let t_ok = mu_s == f64::INFINITY || c.pt.abs() <= mu_s * c.pn * (1.0 + CONE_TOL);
            m_ok && t_ok
        };
        if !ok {
            return Err(bad(Invariant::Cone));
        }
    }
    // Geometry: overlaps, and every pair within the sure distance in the list.
    let u_g = cst.gravity_bed();
    let h = cdef.dt;
    let vlim = cst.v_max_bed() + u_g * h;
    // Two disks each move at most θ h vlim by their velocities and `projection_slack` by the
    // position projection from the configuration the list was built on.
    let sure =
        alert - 2.0 * (cdef.theta * h * vlim + crate::cd::def::projection_slack(cdef)) - 1e-9;
    let rmax = def.max_radius();
    // In a bed about two contact distances wide, a pair's nearest image can change between
    // the detection and the end of the step: there any image of the pair counts.
    let narrow = periodic && width < 2.0 * (2.0 * rmax + alert);
    let g = bed.grid();
    let has = |key: (u32, u32, i32)| -> bool {
        let found = |k: (u32, u32, i32)| {
            contacts
                .binary_search_by(|c| contact_key(c).cmp(&k))
                .is_ok()
        };
        if narrow {
            (-1..=1).any(|s| found((key.0, key.1, s)))
        } else {
            found(key)
        }
    };
    for (i, d) in disks.iter().enumerate() {
        let fixed_i = bodies[i].fixed != 0;
        let p = DVec2::new(d.x, d.y);
        let reach = d.r + rmax + sure.max(0.0);
        let mut err = None;
        g.for_each_image(
            disks,
            p,
            Aabb::around(p.x, p.y, reach),
            reach,
            |cj, rj, j| {
                let j = j as usize;
                if j >= i || err.is_some() {
                    return;
                }
                let dist = (p - cj).length();
                if dist < (d.r + rj) * (1.0 - CD_OVERLAP_TOL) && !(fixed_i && bodies[j].fixed != 0)
                {
                    err = Some(Invariant::Overlap);
                    return;
                }
                if fixed_i && bodies[j].fixed != 0 {
                    return;
                }
                if dist - d.r - rj <= sure {
                    let dj = disks[j];
                    let nearest =
                        !periodic || cj.x == d.x + crate::geometry::wrap(dj.x - d.x, width);
                    let s = if nearest {
                        0
                    } else if cj.x > d.x {
                        1
                    } else {
                        -1
                    };
                    if !has((i as u32, j as u32, s)) {
                        err = Some(Invariant::Contacts);
                    }
                }
            },
        );
        if let Some(e) = err {
            return Err(bad(e));
        }
        if fixed_i {
            continue;
        }
        let mut bounds = [(WALL_LEFT, f64::INFINITY); 3];
        if walls {
            bounds[0] = (WALL_LEFT, d.x - d.r);
            bounds[1] = (WALL_RIGHT, width - d.x - d.r);
        }
        if floor {
            bounds[2] = (FLOOR, d.y - d.r);
        }
        for (code, gap) in bounds {
            if gap < -2.0 * d.r * CD_OVERLAP_TOL {
                return Err(bad(Invariant::Overlap));
            }
            if gap <= sure && !has((i as u32, code, 0)) {
                return Err(bad(Invariant::Contacts));
            }
        }
    }
    Ok(())
}

/// The contact-list sort key (higher disk index, lower index or wall code, image relative to
/// the higher disk), as the CD step sorts it.
#[cfg(feature = "cd")]
fn contact_key(c: &crate::cd::CdContact) -> (u32, u32, i32) {
    if c.j >= crate::cd::WALL_LEFT {
        (c.i, c.j, 0)
    } else if c.i > c.j {
        (c.i, c.j, c.image)
    } else {
        (c.j, c.i, -c.image)
    }
}
