// SPDX-License-Identifier: MIT OR Apache-2.0
//! The CD API refuses bad input with an error and leaves the bed exactly as it was:
//! bad definitions, too-small storage, a full bed, a contact list that does not fit (the step
//! is refused as a whole: same state hash before and after, and the bed steps on normally once
//! given room), bad disks and velocities. Also: the layout's byte counts, and that
//! `metrics::measure` reads a CD bed through its `BedRef` unchanged.
#![cfg(all(feature = "cd", feature = "ca"))]
#[path = "cd_common/mod.rs"]
mod cd_common;
use cd_common::*;
use granbed::cd::{Body, CdContact, Slot};
use granbed::{BedDef, BedMut, BedState, CdDef, CdLayout, CdMut, CdState, Disk, Error};

#[test]
fn bad_definitions_and_storage_are_refused() {
    let def = BedDef::default();
    let mut cd = CdDef {
        dt: -1.0,
        ..CdDef::default()
    };
    assert_eq!(
        CdLayout::for_def(&def, &cd, 100, 300),
        Err(Error::InvalidArgument)
    );
    cd = CdDef {
        v_max: f64::NAN,
        ..CdDef::default()
    };
    assert_eq!(
        CdLayout::for_def(&def, &cd, 100, 300),
        Err(Error::NonFinite)
    );
    let cd = CdDef::default();
    let layout = CdLayout::for_def(&def, &cd, 100, 300).unwrap();
    assert_eq!(
        layout.cd_bytes(),
        100 * core::mem::size_of::<Body>()
            + 300 * (core::mem::size_of::<CdContact>() + core::mem::size_of::<Slot>())
    );
    assert!(layout.total_bytes() > layout.cd_bytes() + layout.bed.array_bytes());
    let mut st = BedState::new(&def, &layout.bed).unwrap();
    let mut disks = vec![Disk::ZERO; 100];
    let mut next = vec![0u32; 100];
    let mut grid = vec![0u32; layout.bed.grid_words];
    let bed = BedMut::init(&mut st, &mut disks, &mut next, &mut grid, &def, &layout.bed).unwrap();
    let mut cst = CdState::new(&def, &cd, &layout).unwrap();
    let mut bodies = vec![Body::ZERO; 100];
    let mut contacts = vec![CdContact::ZERO; 299];
    let mut slots = vec![Slot::ZERO; 300];
    let r = CdMut::init(
        bed,
        &mut cst,
        &mut bodies,
        &mut contacts,
        &mut slots,
        &cd,
        &layout,
    );
    assert_eq!(r.err(), Some(Error::StorageTooSmall));
}

#[test]
fn contact_overflow_refuses_the_step_and_leaves_the_bed_unchanged() {
    let def = BedDef {
        width: 8.0,
        ..BedDef::default()
    };
    let cd = CdDef::default();
    // 8 base disks + 8 deposited by CA: about 14 contacts, room for 6.
    let layout = CdLayout::for_def(&def, &cd, 16, 6).unwrap();
    let mut st = BedState::new(&def, &layout.bed).unwrap();
    let mut disks = vec![Disk::ZERO; 16];
    let mut next = vec![0u32; 16];
    let mut grid = vec![0u32; layout.bed.grid_words];
    BedMut::init(&mut st, &mut disks, &mut next, &mut grid, &def, &layout.bed)
        .unwrap()
        .deposit(8)
        .unwrap();
    let mut cst = CdState::new(&def, &cd, &layout).unwrap();
    let mut bodies = vec![Body::ZERO; 16];
    let mut contacts = vec![CdContact::ZERO; 6];
    let mut slots = vec![Slot::ZERO; 6];
    let bed = BedMut::attach(&mut st, &mut disks, &mut next, &mut grid).unwrap();
    let mut c = CdMut::init(
        bed,
        &mut cst,
        &mut bodies,
        &mut contacts,
        &mut slots,
        &cd,
        &layout,
    )
    .unwrap();
    let before = c.as_ref().state_hash();
    let disks_before = c.bed().disks().to_vec();
    assert_eq!(c.step(), Err(Error::CapacityExceeded));
    assert_eq!(c.as_ref().state_hash(), before);
    assert_eq!(c.bed().disks(), &disks_before[..]);
    assert!(c.state().contacts_needed() > 6);
    assert_eq!(c.state().counters().capacity_refusals, 1);
    assert_eq!(c.state().counters().steps, 0);
    // A deposition that cannot fit is refused before anything happens.
    assert_eq!(c.deposit(1), Err(Error::CapacityExceeded));
    assert_eq!(c.as_ref().state_hash(), before);
}

#[test]
fn bad_disks_and_velocities_are_refused() {
    let def = floor_def(8.0, 30.0);
    let cd = CdDef::default();
    let mut h = HeapCd::new(&def, &cd, 2, 0);
    let mut c = h.cd();
    let before = c.as_ref().state_hash();
    assert_eq!(c.add_disk(f64::NAN, 1.0, 0.5, false), Err(Error::NonFinite));
    assert_eq!(
        c.add_disk(8.0, 1.0, 0.5, false),
        Err(Error::InvalidArgument)
    );
    assert_eq!(
        c.add_disk(1.0, 1.0, 0.6, false),
        Err(Error::InvalidArgument)
    );
    assert_eq!(
        c.add_disk(1.0, 1.0, 0.0, false),
        Err(Error::InvalidArgument)
    );
    assert_eq!(
        c.set_velocity(0, 1.0, 0.0, 0.0),
        Err(Error::InvalidArgument)
    );
    assert_eq!(c.as_ref().state_hash(), before);
    let k = c.add_disk(1.0, 3.0, 0.5, true).unwrap();
    assert_eq!(
        c.set_velocity(k, 1.0, 0.0, 0.0),
        Err(Error::InvalidArgument)
    );
    let m = c.add_disk(3.0, 3.0, 0.5, false).unwrap();
    assert_eq!(
        c.set_velocity(m, f64::INFINITY, 0.0, 0.0),
        Err(Error::NonFinite)
    );
    // Speeds beyond SET_SPEED_MAX v_max (fuzz finding F20: a spin of 1e200 rad/s overflowed
    // the kinetic energy and the impulses), component-wise or as a norm, and spins: refused,
    // nothing changed; at the bound: accepted.
    let vmax = c.state().v_max_bed();
    let lim = granbed::cd::SET_SPEED_MAX * vmax;
    let h0 = c.as_ref().state_hash();
    for (vx, vy, w) in [
        (1e200, 0.0, 0.0),
        (0.0, -1.01 * lim, 0.0),
        (0.8 * lim, 0.8 * lim, 0.0),
        (0.0, 0.0, 1e200),
        (0.0, 0.0, -2.1 * lim),
    ] {
        assert_eq!(
            c.set_velocity(m, vx, vy, w),
            Err(Error::InvalidArgument),
            "{vx} {vy} {w}"
        );
        assert_eq!(c.as_ref().state_hash(), h0);
    }
    c.set_velocity(m, 0.0, 0.0, 1.9 * lim).unwrap();
    c.set_velocity(m, 0.0, 0.0, 0.0).unwrap();
    assert_eq!(
        c.add_disk(5.0, 3.0, 0.5, false),
        Err(Error::CapacityExceeded)
    );
    // A fixed disk never moves; a mobile one falls to the floor and stops there.
    for _ in 0..200 {
        c.step().unwrap();
    }
    let d = c.bed().disks();
    assert_eq!((d[k].x, d[k].y), (1.0, 3.0));
    assert!((d[m].y - 0.5).abs() < 1e-9 && (d[m].x - 3.0).abs() < 1e-12);
    // Invalid solver options are refused by the state, which keeps its definition.
    let s = granbed::SolverDef {
        relaxation: 2.5,
        ..granbed::SolverDef::default()
    };
    assert_eq!(h.cst.set_solver(s), Err(Error::InvalidArgument));
    assert_eq!(h.cst.def().solver.relaxation, 1.0);
}

#[test]
fn metrics_read_a_cd_bed_unchanged() {
    let def = BedDef {
        width: 8.0,
        theta_c_deg: 60.0,
        seed: 3,
        ..BedDef::default()
    };
    let mut h = HeapCd::new(&def, &CdDef::default(), 40, 0);
    let sum = h.cd().deposit(40).unwrap();
    assert_eq!(sum.disks, 40);
    let md = granbed::MetricsDef {
        band: granbed::metrics::Band::Bottom70,
        ..granbed::MetricsDef::default()
    };
    let m = granbed::metrics::measure(&h.bed(), &md).unwrap();
    assert_eq!(m.deposited, 40);
    assert!(m.band_valid && m.rho > 0.2 && m.rho < 0.8, "{m:?}");
    // Every released disk is inside the bed and above the base.
    for d in &h.bed().disks()[8..] {
        assert!((0.0..8.0).contains(&d.x) && d.y > 0.5);
    }
}

/// Fuzz finding F23 (`cd_abi`, session 10): a definition whose density changed from 1 to
/// 4.7e-302 mid-run kept the warm-start impulses of the old masses, which the next step turned
/// into velocities of 1e302 d/s and an infinite kinetic energy. `CdMut::set_def` now rescales
/// the stored impulses by the ratio of the weight impulses m̄ g Δt; `CdState::set_def`, which
/// cannot reach them, refuses such a change while the bed has contacts.
#[test]
fn a_change_of_the_weight_impulse_rescales_the_warm_start() {
    let def = BedDef {
        width: 8.0,
        theta_c_deg: 0.0,
        seed: 21,
        ..BedDef::default()
    };
    let cd = CdDef::default();
    let mut h = HeapCd::new(&def, &cd, 20, 2);
    h.cd().deposit(2).unwrap();
    for _ in 0..20 {
        h.cd().step().unwrap();
    }
    let light = CdDef {
        diameter_m: 2.25,
        v_max: 2.25,
        density: 4.666_389_295_627_305e-302,
        ..cd
    };
    // The state alone refuses, and changes nothing.
    let (before, old) = (h.view().state_hash(), h.contacts.clone());
    assert_eq!(h.cst.set_def(&light), Err(Error::InvalidArgument));
    assert_eq!(h.view().state_hash(), before);
    // A change of the solver alone keeps every bit, through either path.
    let tight = CdDef {
        solver: granbed::SolverDef {
            tolerance: 1e-8,
            ..cd.solver
        },
        ..cd
    };
    h.cst.set_def(&tight).unwrap();
    h.cd().set_def(&tight).unwrap();
    assert_eq!(h.contacts, old);
    // The bed's view rescales: loads in weights are kept.
    h.cd().set_def(&light).unwrap();
    let n = h.view().contacts().len();
    assert!(n > 0 && old[..n].iter().any(|c| c.pn > 0.0));
    let r = 0.5;
    let (m0, m1) = (
        cd.density * core::f64::consts::PI * r * r,
        light.density * core::f64::consts::PI * r * r,
    );
    let k = (m1 * (light.gravity / light.diameter_m)) / (m0 * (cd.gravity / cd.diameter_m));
    for (a, b) in old[..n].iter().zip(&h.contacts[..n]) {
        assert!(
            (b.pn - a.pn * k).abs() <= 1e-12 * (a.pn * k).abs(),
            "{a:?} {b:?}"
        );
    }
    for _ in 0..50 {
        let s = h.cd().step().unwrap();
        assert!(
            s.residual.is_finite() && s.kinetic_energy.is_finite() && s.max_speed.is_finite(),
            "{s:?}"
        );
    }
    assert_eq!(granbed::validate::check_cd(&h.view()), Ok(()));
    // Back to the paper's units: finite again, the bed at rest.
    h.cd().set_def(&cd).unwrap();
    for _ in 0..50 {
        let s = h.cd().step().unwrap();
        assert!(s.kinetic_energy.is_finite() && s.max_speed < 1e-6, "{s:?}");
    }
}
