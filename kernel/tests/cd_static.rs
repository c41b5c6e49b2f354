// SPDX-License-Identifier: MIT OR Apache-2.0
//! A settled bed stays at rest (paper Sec. IV.A: "the packing will remain in static
//! equilibrium and the calculated forces will exactly balance all particles").
//!
//! A CA packing is relaxed by CD until settled, then stepped 1000 more times:
//! - no disk moves by more than 1e-4 d over the 1000 steps (the settle threshold lets the last
//!   millimetres per second die out in the first steps), nor by more than 1e-6 d over the last
//!   900, and every final speed is below 1e-8 m/s (solver tolerance 1e-9 of g dt = 0.3 m/s);
//! - with the solver converged to tolerance 1e-9, the last step's impulses balance every mobile
//!   disk (net force and torque, weight included) within 1e-6 m g and 1e-6 m g d;
//! - every contact satisfies the laws on forces: N >= 0 and |M| <= mu_r r_i N (1 + 1e-9);
//! - overlaps stay below 1e-3 d (in fact far below).
//!
//! Each with both preconditioners of the Krylov correction (block Jacobi and, with the `tree`
//! feature, the tree).
#![cfg(all(feature = "cd", feature = "ca"))]
#[path = "cd_common/mod.rs"]
mod cd_common;
use cd_common::*;
use granbed::cd::{ContactForce, Preconditioner, SolverDef};
use granbed::{BedDef, CdDef};

fn settled(theta_c: f64, seed: u64, n: usize, p: Preconditioner) -> HeapCd {
    let def = BedDef {
        width: 8.0,
        theta_c_deg: theta_c,
        seed,
        ..BedDef::default()
    };
    let mut cd = CdDef::default();
    cd.solver.preconditioner = p;
    let mut h = HeapCd::new(&def, &cd, n, n);
    let r = h.cd().relax(&mut []).unwrap();
    assert_eq!(r.settled, 1, "{r:?}");
    h
}

#[test]
fn relaxed_bed_stays_at_rest_and_its_forces_balance() {
    let cases = [(30.0, 1u64), (60.0, 2), (90.0, 3)];
    let pres: &[Preconditioner] = if cfg!(feature = "tree") {
        &[Preconditioner::BlockJacobi, Preconditioner::Tree]
    } else {
        &[Preconditioner::BlockJacobi]
    };
    for ((theta_c, seed), &p) in cases
        .into_iter()
        .flat_map(|c| pres.iter().map(move |p| (c, p)))
    {
        let mut h = settled(theta_c, seed, 40, p);
        let start: Vec<_> = h.disks.clone();
        let tight = SolverDef {
            tolerance: 1e-9,
            preconditioner: p,
            ..SolverDef::default()
        };
        h.cst.set_solver(tight).unwrap();
        let mut c = h.cd();
        c.reset_motion();
        let mut last = None;
        let mut before = Vec::new();
        for k in 0..1000 {
            if k == 100 {
                before = c.bed().disks().to_vec();
            }
            let s = c.step().unwrap();
            assert!(s.penetration_max < 1e-3, "step {k}: {s:?}");
            last = Some(s);
        }
        let s = last.unwrap();
        assert_eq!(s.converged, 1, "theta_c {theta_c}: {s:?}");
        let v = h.view();
        let nb = v.bed().state().base_count();
        let w = v.bed().state().def().width;
        let mut moved = (0.0f64, 0.0f64);
        for (k, ((a, b), c)) in start
            .iter()
            .zip(&before)
            .zip(v.bed().disks())
            .enumerate()
            .skip(nb)
        {
            moved = (moved.0.max(dist(a, c, w)), moved.1.max(dist(b, c, w)));
            let sp = speed_m(&CdDef::default(), &v.bodies()[k], c.r);
            assert!(sp < 1e-8, "theta_c {theta_c}: disk {k} speed {sp}");
        }
        eprintln!(
            "theta_c {theta_c}: moved {:.3e} over 1000 steps, {:.3e} over the last 900",
            moved.0, moved.1
        );
        assert!(
            moved.0 < 1e-4 && moved.1 < 1e-6,
            "theta_c {theta_c}: moved {moved:?}"
        );
        let mut net = vec![[0.0; 3]; v.bed().disks().len()];
        v.net_forces_into(&mut net);
        for (k, f) in net.iter().enumerate().skip(nb) {
            let (fx, fy, t) = (f[0], f[1], f[2]);
            assert!(
                fx.abs() < 1e-6 && fy.abs() < 1e-6 && t.abs() < 1e-6,
                "theta_c {theta_c}: disk {k} imbalance {f:?}"
            );
        }
        let mut forces = vec![ContactForce::default(); v.contacts().len()];
        v.forces_into(&mut forces);
        let mu_r = v.state().mu_r();
        let disks = v.bed().disks();
        let mut bearing = 0;
        for f in &forces {
            assert!(f.normal >= 0.0);
            if f.j < granbed::cd::WALL_LEFT && mu_r.is_finite() {
                let bound = mu_r * disks[f.i as usize].r * f.normal;
                assert!(f.torque.abs() <= bound * (1.0 + 1e-9), "{f:?}");
            }
            bearing += (f.normal > 1e-9) as usize;
        }
        assert_eq!(bearing, v.force_bearing(1e-9));
        // Every mobile disk carries its weight through at least one contact.
        assert!(bearing >= disks.len() - nb);
    }
}

/// Euclidean distance with the periodic minimum image.
fn dist(a: &granbed::Disk, b: &granbed::Disk, w: f64) -> f64 {
    let mut dx = (a.x - b.x).abs();
    if dx > w / 2.0 {
        dx = w - dx;
    }
    dx.hypot(a.y - b.y)
}
