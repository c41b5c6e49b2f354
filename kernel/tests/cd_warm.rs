// SPDX-License-Identifier: MIT OR Apache-2.0
//! Warm start (design note §8.1) and the static cold start (docs/cd.md §5, "Cold start"): a
//! static column of 50 disks on the floor, once settled, converges in at most 3 sweeps per step
//! from the previous step's impulses (contacts matched by (i, j, image)). Its first step has no
//! impulses to start from: plain Gauss–Seidel from zero needed thousands of sweeps there (the
//! load has to diffuse down the column, ~N² sweeps; granbed before session 12), the static load
//! estimate passed down from the top solves it in one, with or without the Krylov correction.
#![cfg(all(feature = "cd", feature = "ca"))]
#[path = "cd_common/mod.rs"]
mod cd_common;
use cd_common::*;
use granbed::CdDef;

fn column(cd: &CdDef) -> HeapCd {
    let def = floor_def(8.0, 30.0);
    let mut h = HeapCd::new(&def, cd, 60, 0);
    let mut c = h.cd();
    for k in 0..50 {
        c.add_disk(4.0, 0.5 + k as f64, 0.5, false).unwrap();
    }
    h
}

/// Plain non-linear Gauss–Seidel: no Krylov correction, tolerance 1e-4, max_factor 10.
fn no_krylov() -> CdDef {
    let mut cd = CdDef::default();
    cd.solver.krylov = 0;
    cd.solver.tolerance = 1e-4;
    cd.solver.max_factor = 10.0;
    cd
}

#[test]
fn settled_column_converges_in_a_few_sweeps_from_the_previous_impulses() {
    let cd = CdDef::default();
    let mut h = column(&cd);
    let mut c = h.cd();
    let first = c.step().unwrap();
    assert_eq!((first.converged, first.contacts, first.active), (1, 50, 50));
    for _ in 0..5 {
        c.step().unwrap();
    }
    for k in 0..100 {
        let s = c.step().unwrap();
        assert!(s.converged == 1 && s.sweeps <= 3, "step {k}: {s:?}");
        assert!(
            s.penetration_max < 1e-6 && s.max_speed < 1e-9,
            "step {k}: {s:?}"
        );
    }
    // The column has not moved: top disk still at 49.5.
    let top = c.bed().disks()[49];
    assert!((top.y - 49.5).abs() < 1e-6 && (top.x - 4.0).abs() < 1e-9);
    // The same bed without its impulses: a cold start from the static estimate, which is the
    // column's exact load (the weight of the disks above each contact), so one sweep.
    let warm: Vec<[f64; 3]> = c
        .as_ref()
        .contacts()
        .iter()
        .map(|k| [k.pn, k.pt, k.m])
        .collect();
    c.clear_warm_start();
    let cold = c.step().unwrap();
    assert!(
        cold.converged == 1 && cold.sweeps == 1,
        "cold restart: {cold:?}"
    );
    let v = c.as_ref();
    for (k, (a, b)) in warm.iter().zip(v.contacts()).enumerate() {
        let b = [b.pn, b.pt, b.m];
        for i in 0..3 {
            assert!(
                (a[i] - b[i]).abs() <= 1e-9 * a[0],
                "contact {k}: {a:?} {b:?}"
            );
        }
    }
}

#[test]
fn the_cold_column_is_solved_by_its_static_load_even_without_krylov() {
    // Without the Krylov correction the cold column was the diffusive worst case of §8.1
    // (more than 1000 sweeps before the static start); the estimate leaves nothing to diffuse.
    let cd = no_krylov();
    let mut h = column(&cd);
    let s = h.cd().step().unwrap();
    assert!(s.converged == 1 && s.sweeps == 1, "{s:?}");
    // Contact k (below disk k) carries the weight impulse of the 50 - k disks above it.
    let v = h.view();
    let mut pn: Vec<(f64, f64)> = v.contacts().iter().map(|k| (k.ny, k.pn)).collect();
    assert_eq!(pn.len(), 50);
    let one = pn.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    pn.sort_by(|a, b| b.1.total_cmp(&a.1));
    for (k, (ny, p)) in pn.iter().enumerate() {
        let want = (50 - k) as f64 * one;
        assert!(
            *ny == 1.0 && (p - want).abs() <= 1e-12 * want,
            "{k}: {p} vs {want}"
        );
    }
}

#[test]
fn the_estimate_is_all_or_nothing() {
    // The same cold column next to a disk leaning 45° on a fixed disk at θc 30°: no rolling
    // impulse within μ_r r P_n can hold it, so the estimate does not hold every disk and the
    // whole step starts from zero (docs/cd.md §5): without the Krylov correction the column is
    // back to the diffusive cold start, where alone it took one sweep.
    let cd = no_krylov();
    let mut h = column(&cd);
    {
        let mut c = h.cd();
        let a = core::f64::consts::FRAC_1_SQRT_2;
        c.add_disk(1.0, 0.5, 0.5, true).unwrap();
        c.add_disk(1.0 + a, 0.5 + a, 0.5, false).unwrap();
    }
    let s = h.cd().step().unwrap();
    assert!(s.sweeps > 1000, "{s:?}");
}
