// SPDX-License-Identifier: MIT OR Apache-2.0
//! Sleeping (`SolverDef::sleep_steps`, docs/cd.md §11): a settled bed falls asleep and then
//! costs no solver work and moves not a bit; a landing disk wakes the disks it loads and the bed
//! falls asleep again; sleeping off leaves the step exactly as it was (the sleep parameters are
//! then never read); the contact list stays consistent with the geometry while contacts are
//! frozen; a disk set in motion wakes; bad sleep parameters are refused.
#![cfg(all(feature = "cd", feature = "ca", feature = "sleep"))]
#[path = "cd_common/mod.rs"]
mod cd_common;
use cd_common::*;
use granbed::cd::SweepOrder;
use granbed::{BedDef, CdDef, Error, SolverDef};

fn bed_def() -> BedDef {
    BedDef {
        width: 8.0,
        theta_c_deg: 30.0,
        seed: 11,
        ..BedDef::default()
    }
}

fn sleeping(steps: u32) -> CdDef {
    CdDef {
        solver: SolverDef {
            sleep_steps: steps,
            tolerance: 1e-6,
            ..SolverDef::default()
        },
        ..CdDef::default()
    }
}

/// Mobile disks of the bed.
fn mobile(h: &HeapCd) -> usize {
    let v = h.view();
    v.bodies().len() - v.bed().state().base_count()
}

/// Steps until every mobile disk sleeps (at most `cap` steps); returns the steps taken.
fn until_asleep(h: &mut HeapCd, cap: usize) -> usize {
    for k in 0..cap {
        if h.view().asleep_count() == mobile(h) {
            return k;
        }
        h.cd().step().unwrap();
    }
    panic!(
        "only {} of {} disks asleep after {cap} steps",
        h.view().asleep_count(),
        mobile(h)
    );
}

/// Largest overlap over the contact list, in diameters, from the positions.
fn overlap_max(h: &HeapCd) -> f64 {
    let v = h.view();
    let d = v.bed().disks();
    let w = v.bed().state().def().width;
    let mut m = 0.0f64;
    for c in v.contacts() {
        if c.j >= granbed::cd::WALL_LEFT {
            continue;
        }
        let (a, b) = (d[c.i as usize], d[c.j as usize]);
        let mut dx = a.x - b.x;
        dx -= w * (dx / w).round();
        let gap = (dx * dx + (a.y - b.y).powi(2)).sqrt() - a.r - b.r;
        m = m.max(-gap);
    }
    m
}

#[test]
fn a_settled_bed_falls_asleep_and_then_costs_no_solve_and_moves_not_a_bit() {
    let cd = sleeping(10);
    let mut h = HeapCd::new(&bed_def(), &cd, 24, 0);
    h.cd().deposit(24).unwrap();
    until_asleep(&mut h, 2000);
    let before = (h.view().state_hash(), h.disks.clone(), h.contacts.clone());
    let n_contacts = h.view().contacts().len();
    assert!(n_contacts > 24, "{n_contacts} contacts");
    for _ in 0..1000 {
        let s = h.cd().step().unwrap();
        // Every contact is frozen: no sweep, the loaded contacts still reported.
        assert_eq!(s.sweeps, 0);
        assert_eq!(s.contacts as usize, n_contacts);
        assert!(s.active > 0);
        assert_eq!(s.max_speed, 0.0);
    }
    let v = h.view();
    assert_eq!(v.asleep_count(), mobile(&h));
    assert_eq!(h.disks, before.1, "positions moved");
    // Contacts and impulses unchanged, bit for bit (only the step counter advanced).
    assert_eq!(&h.contacts[..n_contacts], &before.2[..n_contacts]);
    assert_ne!(v.state_hash(), before.0, "the step counter is state");
}

#[test]
fn a_landing_disk_wakes_the_disks_it_loads_and_the_bed_sleeps_again() {
    let cd = sleeping(10);
    let mut h = HeapCd::new(&bed_def(), &cd, 40, 0);
    h.cd().deposit(30).unwrap();
    until_asleep(&mut h, 4000);
    let asleep_before = h.view().asleep_count();
    let k = h.cd().release().unwrap();
    // Fall until the new disk touches and loads the bed: some sleeping disks wake.
    let mut woke = false;
    for _ in 0..2000 {
        h.cd().step().unwrap();
        if h.view().asleep_count() < asleep_before {
            woke = true;
            break;
        }
    }
    assert!(woke, "the landing of disk {k} woke nobody");
    until_asleep(&mut h, 4000);
    assert!(overlap_max(&h) < 1e-3, "overlap {}", overlap_max(&h));
    // The landed disk rests on the bed: it carries load on at least one contact.
    let loaded = h
        .view()
        .contacts()
        .iter()
        .filter(|c| (c.i as usize == k || c.j as usize == k) && c.pn > 0.0)
        .count();
    assert!(loaded >= 1);
    #[cfg(feature = "validate")]
    granbed::validate::check_cd(&h.view()).unwrap();
}

#[test]
fn sleeping_off_ignores_the_sleep_parameters_bit_for_bit() {
    let def = bed_def();
    let a = CdDef::default();
    let mut b = CdDef::default();
    b.solver.sleep_speed = 0.5;
    b.solver.wake = 0.9;
    let mut ha = HeapCd::new(&def, &a, 12, 0);
    let mut hb = HeapCd::new(&def, &b, 12, 0);
    ha.cd().deposit(12).unwrap();
    hb.cd().deposit(12).unwrap();
    assert_eq!(ha.view().state_hash(), hb.view().state_hash());
    assert_eq!(ha.view().asleep_count(), 0);
    assert!(ha.bodies.iter().all(|b| b.rest == 0));
}

#[test]
fn sleeping_deposition_keeps_every_invariant_and_the_overlap_bound() {
    // Deposition with an aggressive wake threshold: frozen contacts must stay consistent with
    // the geometry (check_cd compares the list with a fresh detection) at every step.
    let mut cd = sleeping(5);
    cd.solver.wake = 1e-1;
    cd.solver.tolerance = 1e-4;
    let def = BedDef {
        theta_c_deg: 50.0,
        ..bed_def()
    };
    let mut h = HeapCd::new(&def, &cd, 40, 0);
    let mut slept = 0usize;
    for _ in 0..40 {
        h.cd().release().unwrap();
        for _ in 0..cd.settle.max_steps {
            let s = h.cd().step().unwrap();
            assert!(s.penetration_max < 1e-3, "{s:?}");
            slept = slept.max(h.view().asleep_count());
            // Plain data: a bed equals its copy (fuzz finding F21: a NaN mark left in the
            // bodies' scratch made `Body == Body` false).
            let copy = h.bodies.clone();
            assert!(h.bodies == copy, "bodies differ from their copy");
            #[cfg(feature = "validate")]
            granbed::validate::check_cd(&h.view()).unwrap();
            if h.view().state().quiet_steps() >= cd.settle.steps {
                break;
            }
        }
    }
    assert!(slept > 20, "at most {slept} disks slept");
    let v = h.view();
    assert!(
        v.bodies()
            .iter()
            .all(|b| b.vx.is_finite() && b.vy.is_finite() && b.w.is_finite())
    );
    for b in v
        .bodies()
        .iter()
        .filter(|b| b.is_asleep(cd.solver.sleep_steps))
    {
        assert_eq!((b.vx, b.vy, b.w), (0.0, 0.0, 0.0));
    }
}

#[test]
fn a_disk_set_in_motion_wakes() {
    let cd = sleeping(10);
    let mut h = HeapCd::new(&bed_def(), &cd, 10, 0);
    h.cd().deposit(10).unwrap();
    until_asleep(&mut h, 2000);
    let k = h.view().bed().state().base_count() + 9;
    h.cd().set_velocity(k, 0.0, 1.0, 0.0).unwrap();
    assert!(!h.view().bodies()[k].is_asleep(10));
    let y0 = h.view().bed().disks()[k].y;
    h.cd().step().unwrap();
    assert!(h.view().bed().disks()[k].y > y0);
}

#[test]
fn bad_sleep_parameters_are_refused() {
    let def = bed_def();
    for (speed, wake, want) in [
        (0.0, 1e-3, Error::InvalidArgument),
        (1.5, 1e-3, Error::InvalidArgument),
        (f64::NAN, 1e-3, Error::NonFinite),
        (1e-2, 0.0, Error::InvalidArgument),
        (1e-2, 2.0, Error::InvalidArgument),
        (1e-2, f64::INFINITY, Error::NonFinite),
    ] {
        let mut cd = sleeping(10);
        cd.solver.sleep_speed = speed;
        cd.solver.wake = wake;
        assert_eq!(cd.validate(&def), Err(want), "{speed} {wake}");
    }
}

#[test]
fn lowering_sleep_steps_mid_run_stops_the_disks_it_puts_to_sleep() {
    // Disks counting quiet steps towards 40 are asleep at once under 2: the next step must stop
    // them (a sleeping disk is at rest), and the run goes on within the overlap bound.
    let cd = sleeping(40);
    let mut h = HeapCd::new(&bed_def(), &cd, 20, 0);
    h.cd().deposit(20).unwrap();
    let counting = h
        .view()
        .bodies()
        .iter()
        .filter(|b| b.fixed == 0 && b.rest >= 2)
        .count();
    assert!(counting > 0);
    let mut lower = cd.solver;
    lower.sleep_steps = 2;
    h.cst.set_solver(lower).unwrap();
    let s = h.cd().step().unwrap();
    assert!(s.penetration_max < 1e-3);
    let v = h.view();
    assert!(v.asleep_count() > 0);
    for b in v.bodies().iter().filter(|b| b.is_asleep(2)) {
        assert_eq!((b.vx, b.vy, b.w), (0.0, 0.0, 0.0));
    }
}

/// Fuzz finding F22 (`cd_abi`, session 6): a definition change while disks sleep (here the
/// rolling radius, which scales every rolling bound) left the frozen contacts with impulses
/// outside the new cones, and the next step reported `Invariant(Cone)`. A frozen impulse is
/// now projected onto the cones of the current law; the disks it carries are then out of
/// balance, wake, and the step solves them under the new law.
#[test]
#[cfg_attr(miri, ignore = "a CD deposition")]
fn a_law_change_while_asleep_keeps_every_impulse_in_its_cone() {
    let cd = sleeping(10);
    let mut h = HeapCd::new(&bed_def(), &cd, 24, 0);
    h.cd().deposit(24).unwrap();
    until_asleep(&mut h, 2000);
    // Halve every rolling bound of the equal disks: rho = r_a r_b / (r_a + r_b) = r / 2.
    let mu_r = h.view().state().mu_r();
    let beyond = h
        .view()
        .contacts()
        .iter()
        .filter(|c| c.j < granbed::cd::WALL_LEFT && c.m.abs() > 0.5 * mu_r * 0.5 * c.pn)
        .count();
    assert!(beyond > 0, "no frozen contact would leave the halved cone");
    let new = CdDef {
        rolling_radius: granbed::cd::RollingRadius::Reduced,
        ..cd
    };
    h.cst.set_def(&new).unwrap();
    let mut woke = false;
    for k in 0..50 {
        h.cd().step().unwrap();
        assert_eq!(granbed::validate::check_cd(&h.view()), Ok(()), "step {k}");
        woke |= h.view().asleep_count() < mobile(&h);
    }
    assert!(woke, "the disks carried by the cut impulses never woke");
}

/// Once every disk has slept through a step, the next steps repeat it without detection or
/// solve (`CdRef::repeats_next`). The repeat must give the bits of the full step: a twin bed
/// whose repeat is cleared before every step (`set_solver` with the same solver) runs the full
/// step each time, and the two agree in state hash, arrays, state record and snapshot bytes.
#[test]
#[cfg_attr(miri, ignore = "a CD deposition")]
fn a_sleeping_bed_repeats_its_step_bit_for_bit() {
    // Shuffled too: a repeat must leave the sweep stream where the full step leaves it.
    for order in [SweepOrder::Forward, SweepOrder::Shuffled] {
        let mut cd = sleeping(10);
        cd.solver.order = order;
        repeats_bit_for_bit(&cd);
    }
}

fn repeats_bit_for_bit(cd: &CdDef) {
    let cd = *cd;
    let mut fast = HeapCd::new(&bed_def(), &cd, 24, 0);
    fast.cd().deposit(24).unwrap();
    until_asleep(&mut fast, 2000);
    assert!(
        !fast.view().repeats_next(),
        "the step that put the last disk to sleep moved it"
    );
    let mut full = fast.clone();
    let mut repeats = 0;
    for k in 0..200 {
        repeats += fast.view().repeats_next() as u32;
        let a = fast.cd().step().unwrap();
        full.cst.set_solver(cd.solver).unwrap();
        assert!(!full.view().repeats_next());
        let b = full.cd().step().unwrap();
        assert_eq!(a, b, "step {k}");
        assert_eq!(
            fast.view().state_hash(),
            full.view().state_hash(),
            "step {k}"
        );
    }
    assert_eq!(
        repeats, 199,
        "only the first step after falling asleep runs in full"
    );
    assert_eq!(fast.disks, full.disks);
    assert_eq!(fast.bodies, full.bodies);
    assert_eq!(fast.contacts, full.contacts);
    assert_eq!(fast.grid, full.grid);
    assert_eq!(fast.cst, full.cst);
    let save = |h: &HeapCd| {
        let v = h.view();
        let mut buf = vec![0u8; granbed::cd::snapshot::size(&v)];
        let n = granbed::cd::snapshot::save(&v, &mut buf).unwrap();
        buf.truncate(n);
        buf
    };
    assert_eq!(save(&fast), save(&full));
}

/// Every change of the state clears the repeat: a new disk, a velocity, a definition, the
/// warm start.
#[test]
#[cfg_attr(miri, ignore = "a CD deposition")]
fn every_change_of_the_state_clears_the_repeat() {
    let cd = sleeping(10);
    let mut h = HeapCd::new(&bed_def(), &cd, 25, 0);
    h.cd().deposit(24).unwrap();
    until_asleep(&mut h, 2000);
    h.cd().step().unwrap();
    assert!(h.view().repeats_next());
    let ready = h.clone();
    type Change = (&'static str, fn(&mut HeapCd));
    let changes: [Change; 7] = [
        ("set_solver", |h| {
            h.cst.set_solver(h.cst.def().solver).unwrap()
        }),
        ("set_def", |h| {
            let d = *h.cst.def();
            h.cst.set_def(&d).unwrap()
        }),
        ("set_settle", |h| {
            h.cst.set_settle(h.cst.def().settle).unwrap()
        }),
        ("clear_warm_start", |h| h.cd().clear_warm_start()),
        ("release", |h| {
            h.cd().release().unwrap();
        }),
        ("set_velocity", |h| {
            let k = h.view().bed().state().len() - 1;
            h.cd().set_velocity(k, 0.0, 0.0, 0.0).unwrap()
        }),
        ("reset_motion", |h| h.cd().reset_motion()),
    ];
    for (name, change) in changes {
        let mut h = ready.clone();
        change(&mut h);
        assert!(!h.view().repeats_next(), "{name} kept the repeat");
    }
    // A cleared warm start makes the next step cold (new impulses): the repeat comes back only
    // after a full step in which nothing woke.
    let mut h = ready;
    h.cd().clear_warm_start();
    h.cd().step().unwrap();
    let woke = h.view().asleep_count() < mobile(&h);
    assert_eq!(h.view().repeats_next(), !woke);
}
