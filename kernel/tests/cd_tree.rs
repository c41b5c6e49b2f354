// SPDX-License-Identifier: MIT OR Apache-2.0
//! The tree preconditioner of the Krylov correction (`Preconditioner::Tree`, docs/cd.md §5):
//! the same contact problem solved to the same tolerance with less conjugate-gradient work.
//!
//! - On a ballistic bed (θc = 90°, every disk stuck where it first touched: a tree of
//!   contacts) the tree is the whole active set, and the correction is exact in about one
//!   iteration: a CD deposition needs under a tenth of block Jacobi's iterations, with every
//!   step converged and overlaps below 1e-3 d on both.
//! - Same inputs, same bits.
#![cfg(all(feature = "cd", feature = "ca", feature = "tree"))]
#[path = "cd_common/mod.rs"]
mod cd_common;
use cd_common::*;
use granbed::cd::Preconditioner;
use granbed::{BedDef, CdDef};

/// Totals of a step-by-step CD deposition of `n` disks.
#[derive(Debug, PartialEq)]
struct Run {
    steps: u64,
    krylov: u64,
    unconverged: u64,
    penetration_max: f64,
    hash: u64,
}

fn deposit(theta_c: f64, n: usize, p: Preconditioner) -> Run {
    let def = BedDef {
        width: 8.0,
        theta_c_deg: theta_c,
        seed: 3,
        ..BedDef::default()
    };
    let mut cd = CdDef::default();
    cd.solver.tolerance = 1e-4;
    cd.solver.preconditioner = p;
    let mut h = HeapCd::new(&def, &cd, n, 0);
    let mut c = h.cd();
    let mut r = Run {
        steps: 0,
        krylov: 0,
        unconverged: 0,
        penetration_max: 0.0,
        hash: 0,
    };
    for _ in 0..n {
        c.release().unwrap();
        for _ in 0..cd.settle.max_steps {
            let s = c.step().unwrap();
            r.steps += 1;
            r.krylov += s.krylov_iterations as u64;
            r.unconverged += (s.converged == 0) as u64;
            r.penetration_max = r.penetration_max.max(s.penetration_max);
            if c.state().quiet_steps() >= cd.settle.steps {
                break;
            }
        }
    }
    r.hash = h.view().state_hash();
    r
}

#[test]
fn on_a_ballistic_bed_the_tree_cuts_the_krylov_work_tenfold() {
    let jacobi = deposit(90.0, 60, Preconditioner::BlockJacobi);
    let tree = deposit(90.0, 60, Preconditioner::Tree);
    eprintln!("jacobi {jacobi:?}\ntree {tree:?}");
    for r in [&jacobi, &tree] {
        assert_eq!(r.unconverged, 0, "{r:?}");
        assert!(r.penetration_max < 1e-3, "{r:?}");
    }
    assert!(
        jacobi.krylov > 100,
        "the scene must need the correction: {jacobi:?}"
    );
    assert!(
        10 * tree.krylov < jacobi.krylov,
        "tree {} against block Jacobi {} iterations",
        tree.krylov,
        jacobi.krylov
    );
}

#[test]
fn the_tree_preconditioner_is_deterministic() {
    let a = deposit(30.0, 30, Preconditioner::Tree);
    let b = deposit(30.0, 30, Preconditioner::Tree);
    assert_eq!(a, b);
    assert!(a.krylov > 0, "the scene must use the correction: {a:?}");
}
