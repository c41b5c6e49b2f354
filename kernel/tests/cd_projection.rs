// SPDX-License-Identifier: MIT OR Apache-2.0
//! The position projection (`CdDef::projection`) and the frictionless closing step
//! (`CdDef::closing`), docs/cd.md §3 step 6 and §4:
//! - switched off (`projection = 0`, `closing = Full`) the step is the velocity-only scheme:
//!   the golden CD scene gives a pinned hash (granbed 0.1's, bit for bit, until session 6
//!   changed when the Krylov correction stops);
//! - on (the defaults), a CD deposition keeps every end-of-step overlap below 1e-3 d (the
//!   contact-dynamics issue's bound) and leaves fewer steps unconverged than without them, on
//!   the same drop sequences;
//! - a bed at rest creeps no more than the solver tolerance allows.
#![cfg(all(feature = "cd", feature = "ca"))]

#[path = "cd_common/mod.rs"]
mod cd_common;
use cd_common::HeapCd;
use granbed::cd::ClosingLaw;
use granbed::{BedDef, CdDef};

/// `CdRef::state_hash` of the golden CD scene (kernel/tests/golden.rs) under the velocity-only
/// step. Pinned in `golden.rs` before the projection was added (commit 2e88cea) as
/// 0x9405_778D_3001_3B6C, granbed 0.1's; re-pinned in session 6, when the Krylov correction
/// learned to stop once the step's criterion is met with a margin (`step.rs`,
/// `KRYLOV_MARGIN`): this scene with the projection off runs Krylov corrections, the golden
/// scene with the projection on does not (its hash did not move); re-pinned in session 20
/// (before: 0xCC11_2827_3549_89A4), when a Krylov correction after which no check beats the
/// criterion before it began to be rejected (`step.rs`, `KRYLOV_STRIKES`; docs/stability.md
/// finding 21).
const GOLDEN_CD_HASH_V01: u64 = 0x1D29_4FE5_210B_C2AA;

fn legacy() -> CdDef {
    CdDef {
        projection: 0.0,
        closing: ClosingLaw::Full,
        ..CdDef::default()
    }
}

fn bed(theta_c_deg: f64, seed: u64) -> BedDef {
    BedDef {
        width: 8.0,
        theta_c_deg,
        seed,
        ..BedDef::default()
    }
}

#[test]
#[cfg_attr(miri, ignore = "a CD deposition of hundreds of steps")]
fn switched_off_it_is_the_velocity_only_scheme_bit_for_bit() {
    let mut h = HeapCd::new(&bed(30.0, 7), &legacy(), 30, 0);
    h.cd().deposit(30).unwrap();
    for _ in 0..10 {
        h.cd().step().unwrap();
    }
    assert_eq!(h.view().state_hash(), GOLDEN_CD_HASH_V01);
}

/// Deposits `n` disks one step at a time; returns (largest end-of-step overlap in d,
/// unconverged steps, steps).
fn deposit(def: &BedDef, cd: &CdDef, n: usize) -> (f64, u64, u64) {
    let mut h = HeapCd::new(def, cd, n, 0);
    let mut pen = 0.0f64;
    for _ in 0..n {
        h.cd().release().unwrap();
        let (mut quiet, mut steps) = (0, 0);
        while quiet < cd.settle.steps && steps < cd.settle.max_steps {
            let s = h.cd().step().unwrap();
            pen = pen.max(s.penetration_max);
            quiet = if h.view().state().quiet_steps() > 0 {
                quiet + 1
            } else {
                0
            };
            steps += 1;
        }
    }
    let c = h.view().state().counters();
    (pen, c.unconverged_steps, c.steps)
}

#[test]
#[cfg_attr(miri, ignore = "CD depositions")]
fn on_it_keeps_overlaps_below_a_thousandth_of_a_diameter() {
    let mut cd = CdDef::default();
    cd.solver.tolerance = 1e-4;
    let mut old = legacy();
    old.solver.tolerance = 1e-4;
    let (mut unconv_new, mut unconv_old) = (0, 0);
    for (theta, seed) in [(30.0, 1), (30.0, 2), (60.0, 3), (90.0, 4)] {
        let def = bed(theta, seed);
        let (pen, u, steps) = deposit(&def, &cd, 40);
        assert!(
            pen < 1e-3,
            "theta_c {theta} seed {seed}: overlap {pen:.3e} d"
        );
        assert!(steps > 40);
        unconv_new += u;
        let (_, u_old, _) = deposit(&def, &old, 40);
        unconv_old += u_old;
    }
    assert!(
        unconv_new < unconv_old,
        "unconverged steps: {unconv_new} with the projection, {unconv_old} without"
    );
}

#[test]
#[cfg_attr(miri, ignore = "a CD deposition and 500 steps")]
fn a_bed_at_rest_creeps_no_more_than_the_solver_tolerance_allows() {
    let cd = CdDef::default();
    let mut h = HeapCd::new(&bed(30.0, 5), &cd, 25, 0);
    h.cd().deposit(25).unwrap();
    for _ in 0..400 {
        h.cd().step().unwrap();
    }
    let before = h.disks.clone();
    let steps = 100;
    for _ in 0..steps {
        h.cd().step().unwrap();
    }
    // A converged step leaves velocity errors of order tol g Δt, which move a disk by
    // θ Δt tol g Δt per step (g in d/s²); the projection must not add a creep of its own.
    let g = cd.gravity / cd.diameter_m;
    let bound = steps as f64 * cd.theta * cd.dt * cd.solver.tolerance * g * cd.dt;
    let moved = before
        .iter()
        .zip(&h.disks)
        .map(|(a, b)| ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt())
        .fold(0.0f64, f64::max);
    assert!(
        moved < bound,
        "a bed at rest moved {moved:.3e} d in {steps} steps (bound {bound:.3e})"
    );
}

/// The projection's travel budget (fuzz finding F19, docs/cd.md §3 step 6): a disk placed
/// deep into others with `add_disk` is pushed out over several steps, and in no step does any
/// disk move farther than the step's own travel, (1 − θ) Δt v_max + θ Δt (v_max + g Δt), plus
/// a quarter of the alert margin. (Without the budget the first step moved the disks by the
/// whole overlap, into pairs the contact list had never tested.)
#[test]
#[cfg_attr(miri, ignore = "a CD deposition and 60 steps")]
fn a_deep_placed_overlap_goes_out_within_the_travel_budget() {
    let cd = CdDef::default();
    let mut h = HeapCd::new(&bed(30.0, 5), &cd, 26, 0);
    h.cd().deposit(25).unwrap();
    for _ in 0..100 {
        h.cd().step().unwrap();
    }
    // Half a diameter into the highest disk, from above.
    let top = *h
        .view()
        .bed()
        .disks()
        .iter()
        .max_by(|a, b| a.y.total_cmp(&b.y))
        .unwrap();
    h.cd().add_disk(top.x, top.y + 0.5, 0.5, false).unwrap();
    let (g, v) = (cd.gravity / cd.diameter_m, cd.v_max / cd.diameter_m);
    let travel = (1.0 - cd.theta) * cd.dt * v + cd.theta * cd.dt * (v + g * cd.dt);
    let bound = travel + 0.25 * cd.alert_margin + 1e-12;
    let (mut first_clean, mut worst) = (None, 0.0f64);
    for k in 0..60 {
        let before: Vec<(f64, f64)> = h.bodies.iter().map(|b| (b.ux, b.uy)).collect();
        // With the feature `validate` the step itself reports the overlap while it is deep
        // (the step stays applied).
        match h.cd().step() {
            Ok(_) | Err(granbed::Error::Invariant(granbed::Invariant::Overlap)) => {}
            Err(e) => panic!("step {k}: {e:?}"),
        }
        let s = *h.view().state().last_step();
        for (b, (x, y)) in h.bodies.iter().zip(&before) {
            let m = ((b.ux - x).powi(2) + (b.uy - y).powi(2)).sqrt();
            worst = worst.max(m);
            assert!(
                m <= bound,
                "step {k}: a disk moved {m:.4} d (bound {bound:.4} d)"
            );
        }
        // Every invariant holds but the overlap, while it is deeper than the tolerance.
        match granbed::validate::check_cd(&h.view()) {
            Ok(()) => {}
            Err(granbed::Error::Invariant(granbed::Invariant::Overlap))
                if s.penetration_max > 0.1 => {}
            other => panic!("step {k}: {other:?}, overlap {:.4} d", s.penetration_max),
        }
        if s.penetration_max < 1e-3 && first_clean.is_none() {
            first_clean = Some(k);
        }
    }
    // The overlap (0.5 d) needs several steps at 0.095 d per disk and step; then it is gone.
    let k = first_clean.expect("the overlap never went out");
    assert!(
        k >= 2,
        "out in {k} steps (largest move {worst:.4} d): the budget did not bind"
    );
}
