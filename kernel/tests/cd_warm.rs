// SPDX-License-Identifier: MIT OR Apache-2.0
//! Warm start (design note §8.1): a static column of 50 disks on the floor needs thousands of
//! Gauss–Seidel sweeps from a cold start (the load has to diffuse down the column, ~N² sweeps)
//! but, once settled, each step converges in at most 3 sweeps from the previous step's
//! impulses (contacts matched by (i, j, image)). Forgetting the impulses brings the cost back.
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
    // The same bed without its impulses: a cold start, many more sweeps.
    c.clear_warm_start();
    let cold = c.step().unwrap();
    assert!(cold.sweeps > 3, "cold restart took {} sweeps", cold.sweeps);
}

#[test]
fn plain_gauss_seidel_cold_start_needs_thousands_of_sweeps() {
    // Without the Krylov correction the cold column is the diffusive worst case of §8.1.
    let mut cd = CdDef::default();
    cd.solver.krylov = 0;
    cd.solver.tolerance = 1e-4;
    cd.solver.max_factor = 10.0;
    let mut h = column(&cd);
    let s = h.cd().step().unwrap();
    assert_eq!(s.converged, 1);
    assert!(s.sweeps > 1000, "cold NLGS took only {} sweeps", s.sweeps);
    // With the default solver the same cold step is cheap.
    let mut h = column(&CdDef::default());
    let s = h.cd().step().unwrap();
    assert!(s.converged == 1 && s.sweeps < 50, "{s:?}");
}
