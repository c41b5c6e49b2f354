// SPDX-License-Identifier: MIT OR Apache-2.0
//! The contact-dynamics invariant checker (`validate::check_cd`): it passes on beds the kernel
//! builds (deposition, walls and floor, finite friction, relaxation), and each invariant broken
//! on purpose (through the caller-owned arrays, as a buggy caller or a bug in granbed would)
//! is reported by name. With the feature `validate`, a step that leaves a broken invariant
//! returns `Err(Invariant(..))`.
#![cfg(all(feature = "cd", feature = "ca"))]
#[path = "cd_common/mod.rs"]
mod cd_common;
use cd_common::*;
use granbed::cd::{FLOOR, WALL_LEFT};
use granbed::validate::{self, CD_OVERLAP_TOL};
use granbed::{BedDef, Bottom, CdDef, Error, Invariant, Lateral};

fn check(h: &HeapCd) -> Result<(), Error> {
    validate::check_cd(&h.view())
}

/// A small deposited bed, a disk still moving, a warm contact list.
fn scene() -> HeapCd {
    let def = BedDef {
        width: 8.0,
        theta_c_deg: 30.0,
        seed: 7,
        ..BedDef::default()
    };
    let mut h = HeapCd::new(&def, &CdDef::default(), 12, 0);
    h.cd().deposit(6).unwrap();
    h.cd().release().unwrap();
    for _ in 0..3 {
        h.cd().step().unwrap();
    }
    assert_eq!(check(&h), Ok(()));
    h
}

#[test]
#[cfg_attr(miri, ignore = "CD runs")]
fn beds_the_kernel_builds_pass() {
    let base = BedDef {
        width: 8.0,
        theta_c_deg: 30.0,
        seed: 2,
        ..BedDef::default()
    };
    let finite = CdDef {
        mu_s: 0.3,
        ..CdDef::default()
    };
    for (def, cd, ca) in [
        (base, CdDef::default(), 0),
        (
            BedDef {
                lateral: Lateral::Walls,
                bottom: Bottom::Floor,
                radius: 0.4,
                radius_max: 0.6,
                ..base
            },
            finite,
            0,
        ),
        (
            BedDef {
                theta_c_deg: 90.0,
                ..base
            },
            CdDef::default(),
            20,
        ),
    ] {
        let mut h = HeapCd::new(&def, &cd, 20, ca);
        if ca > 0 {
            h.cd().reset_motion();
        }
        // Step by step, checking after each one (the same check the `validate` hook runs).
        let mut steps = 0;
        for _ in 0..8 {
            if ca == 0 {
                h.cd().release().unwrap();
            }
            for _ in 0..400 {
                h.cd().step().unwrap();
                steps += 1;
                assert_eq!(check(&h), Ok(()), "{def:?} step {steps}");
                if h.view().state().quiet_steps() >= cd.settle.steps {
                    break;
                }
            }
        }
        assert!(!h.view().contacts().is_empty());
    }
}

/// A way to break one invariant.
type Corrupt<'a> = Box<dyn Fn(&mut HeapCd) + 'a>;

#[test]
#[cfg_attr(miri, ignore = "CD runs")]
fn each_broken_invariant_is_named() {
    let n = |h: &HeapCd| h.view().bed().disks().len();
    let cases: Vec<(&str, Invariant, Corrupt)> = vec![
        (
            "NaN position",
            Invariant::NonFinite,
            Box::new(|h| {
                let k = n(h) - 1;
                h.disks[k].y = f64::NAN;
            }),
        ),
        (
            "infinite velocity",
            Invariant::NonFinite,
            Box::new(|h| {
                let k = n(h) - 1;
                h.bodies[k].w = f64::INFINITY;
            }),
        ),
        (
            "NaN impulse",
            Invariant::NonFinite,
            Box::new(|h| h.contacts[0].pt = f64::NAN),
        ),
        (
            "disk outside the strip",
            Invariant::OutOfDomain,
            Box::new(|h| {
                let k = n(h) - 1;
                h.disks[k].x = 8.0;
            }),
        ),
        (
            "two disks on top of each other",
            Invariant::Overlap,
            Box::new(|h| {
                let k = n(h) - 1;
                let (x, y) = (h.disks[k - 1].x, h.disks[k - 1].y);
                h.disks[k].x = x;
                h.disks[k].y = y + 1.0 - 2.0 * CD_OVERLAP_TOL;
                rebuild_grid(h);
            }),
        ),
        (
            "grid out of date",
            Invariant::Grid,
            Box::new(|h| {
                let k = n(h) - 1;
                h.disks[k].y += 5.0;
            }),
        ),
        (
            "contact list unsorted",
            Invariant::Contacts,
            Box::new(|h| h.contacts.swap(0, 1)),
        ),
        (
            "contact with a fixed candidate",
            Invariant::Contacts,
            Box::new(|h| {
                let c = h.contacts[0];
                h.contacts[0].i = c.j.min(c.i);
                h.contacts[0].j = c.j.max(c.i);
            }),
        ),
        (
            "contact list emptied (every touching pair missing)",
            Invariant::Contacts,
            Box::new(|h| h.cd().clear_warm_start()),
        ),
        (
            "one pair missing: the highest disk's contacts re-keyed to another pair",
            Invariant::Contacts,
            Box::new(|h| {
                // The last contact belongs to the highest disk; give it a lower antagonist
                // index that is not in the list (still sorted, still well-formed).
                let m = h.cst.contact_count();
                let c = h.contacts[m - 1];
                let prev = h.contacts[m - 2];
                assert!(c.j < WALL_LEFT && c.i > c.j);
                let lo = if prev.i.max(prev.j) == c.i {
                    prev.i.min(prev.j) + 1
                } else {
                    0
                };
                assert!(lo < c.j, "no free index below {}", c.j);
                h.contacts[m - 1].j = lo;
            }),
        ),
        (
            "normal not a unit vector",
            Invariant::Contacts,
            Box::new(|h| h.contacts[0].nx *= 1.5),
        ),
        (
            "a wall contact in a periodic bed",
            Invariant::Contacts,
            Box::new(|h| {
                let m = h.cst.contact_count() - 1;
                h.contacts[m].j = WALL_LEFT;
                h.contacts[m].image = 0;
            }),
        ),
        (
            "negative normal impulse",
            Invariant::Cone,
            Box::new(|h| h.contacts[0].pn = -1e-12),
        ),
        (
            "rolling couple above mu_r r P_n",
            Invariant::Cone,
            Box::new(|h| {
                let c = h.contacts.iter_mut().find(|c| c.pn > 0.0).unwrap();
                let k = 30f64.to_radians().tan() * 0.5 * c.pn;
                c.m = k * (1.0 + 1e-6);
            }),
        ),
        (
            "impulse at an open contact",
            Invariant::Cone,
            Box::new(|h| {
                let c = h.contacts.iter_mut().find(|c| c.pn == 0.0).unwrap();
                c.m = 1e-9;
            }),
        ),
    ];
    for (what, want, corrupt) in cases {
        let mut h = scene();
        corrupt(&mut h);
        assert_eq!(check(&h), Err(Error::Invariant(want)), "{what}");
    }
}

/// Rebuilds the grid after a test moved disks (as the step does).
fn rebuild_grid(h: &mut HeapCd) {
    let dims = *h.st.grid_dims();
    let n = h.st.len();
    granbed::grid::GridMut {
        dims,
        words: &mut h.grid,
        next: &mut h.next,
    }
    .rebuild(&h.disks, n);
}

/// A finite mu_s bounds the tangential impulse; walls are frictionless; the floor holds.
#[test]
#[cfg_attr(miri, ignore = "CD runs")]
fn coulomb_and_wall_cones() {
    let def = BedDef {
        width: 6.0,
        theta_c_deg: 30.0,
        seed: 4,
        lateral: Lateral::Walls,
        bottom: Bottom::Floor,
        grid_rows: 16,
        ..BedDef::default()
    };
    let cd = CdDef {
        mu_s: 0.3,
        ..CdDef::default()
    };
    let mut h = HeapCd::new(&def, &cd, 10, 0);
    h.cd().deposit(8).unwrap();
    assert_eq!(check(&h), Ok(()));
    let v = h.view();
    let disk = v
        .contacts()
        .iter()
        .position(|c| c.j < WALL_LEFT && c.pn > 0.0)
        .expect("a loaded disk-disk contact");
    let floor = v.contacts().iter().position(|c| c.j == FLOOR && c.pn > 0.0);
    let mut t = h.clone();
    let c = &mut t.contacts[disk];
    c.pt = 0.3 * c.pn * (1.0 + 1e-6);
    assert_eq!(check(&t), Err(Error::Invariant(Invariant::Cone)), "Coulomb");
    let mut t = h.clone();
    t.contacts[disk].pt = 0.3 * t.contacts[disk].pn;
    assert_eq!(check(&t), Ok(()), "on the Coulomb bound");
    if let Some(f) = floor {
        // The floor has no rolling and no sliding bound.
        let mut t = h.clone();
        t.contacts[f].m = 1e3 * t.contacts[f].pn;
        t.contacts[f].pt = 1e3 * t.contacts[f].pn;
        assert_eq!(check(&t), Ok(()), "floor");
    }
    if let Some(w) = v
        .contacts()
        .iter()
        .position(|c| (c.j == WALL_LEFT || c.j == WALL_LEFT + 1) && c.pn > 0.0)
    {
        let mut t = h.clone();
        t.contacts[w].pt = 1e-12;
        assert_eq!(check(&t), Err(Error::Invariant(Invariant::Cone)), "wall");
    }
}

/// With the feature `validate`, the step itself reports the broken invariant.
#[cfg(feature = "validate")]
#[test]
#[cfg_attr(miri, ignore = "CD runs")]
fn the_step_hook_names_the_broken_invariant() {
    let mut h = scene();
    // A deep overlap the push-out (at most 0.1 v_max) cannot remove in one step.
    let k = h.view().bed().disks().len() - 1;
    let (x, y) = (h.disks[k - 1].x, h.disks[k - 1].y);
    h.cd().step().unwrap();
    let mut t = h.clone();
    t.disks[k].x = x;
    t.disks[k].y = y + 0.5;
    rebuild_grid(&mut t);
    // The default step's position projection removes it (docs/cd.md §3 step 6) over a few
    // steps, as fast as the travel budget lets it (fuzz finding F19): the hook names the
    // overlap while it is deeper than the tolerance, and then never again ...
    let mut fixed = t.clone();
    let mut deep = 0;
    for k in 0..30 {
        match fixed.cd().step().map(|_| ()) {
            Ok(()) => {}
            Err(Error::Invariant(Invariant::Overlap)) if deep == k => deep += 1,
            other => panic!("step {k}: {other:?} after {deep} steps with the overlap"),
        }
    }
    assert!((1..10).contains(&deep), "{deep} steps");
    // ... the velocity-only step (projection off) cannot, and the hook names it.
    let def = *t.cst.def();
    t.cst
        .set_def(&granbed::CdDef {
            projection: 0.0,
            ..def
        })
        .unwrap();
    assert_eq!(
        t.cd().step().map(|_| ()),
        Err(Error::Invariant(Invariant::Overlap))
    );
    // And a NaN velocity becomes a NaN position.
    let mut t = h.clone();
    t.bodies[k].vx = f64::NAN;
    assert_eq!(
        t.cd().step().map(|_| ()),
        Err(Error::Invariant(Invariant::NonFinite))
    );
}
