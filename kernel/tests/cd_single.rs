// SPDX-License-Identifier: MIT OR Apache-2.0
//! One mobile disk on fixed supports: the CD rolling-friction law reproduces the critical-angle
//! rule of the paper (Sec. II.B, eqs. 2-3, mu_r = tan theta_c, rolling radius r_i).
//!
//! - On one fixed disk at contact angle theta: it stays for theta = theta_c - 1° (speed below
//!   1e-9 m/s and angle unchanged to 1e-9 rad after 1000 steps) and rolls off for
//!   theta_c + 1°, for theta_c = 10°, 30°, 60°, on both sides.
//! - In the pocket of two fixed disks (touching, or spread) it stays at every theta_c,
//!   including 0 (free rolling): the local-minimum rule.
//! - At theta = theta_c exactly the CD law sticks (|M| <= mu_r r N is closed), while the CA rule
//!   |theta| < theta_c is strict: documented in docs/cd.md.
#![cfg(all(feature = "cd", feature = "ca"))]
#[path = "cd_common/mod.rs"]
mod cd_common;
use cd_common::*;
use granbed::CdDef;

/// Fixed disk at (4, 3), mobile disk touching it at angle `th` from the vertical; returns
/// (final angle, final speed m/s, final distance - 1) after `steps` steps.
fn on_one(theta_c: f64, th: f64, steps: usize) -> (f64, f64, f64) {
    let def = floor_def(8.0, theta_c);
    let cd = CdDef::default();
    let mut h = HeapCd::new(&def, &cd, 4, 0);
    {
        let mut c = h.cd();
        c.add_disk(4.0, 3.0, 0.5, true).unwrap();
        c.add_disk(4.0 + th.sin(), 3.0 + th.cos(), 0.5, false)
            .unwrap();
        for _ in 0..steps {
            let s = c.step().unwrap();
            assert!(s.converged == 1 && s.penetration_max < 1e-9);
        }
    }
    let d = h.disks[1];
    let ang = (d.x - 4.0).atan2(d.y - 3.0);
    (
        ang,
        speed_m(&cd, &h.bodies[1], 0.5),
        (d.x - 4.0).hypot(d.y - 3.0) - 1.0,
    )
}

#[test]
fn disk_on_one_fixed_disk_sticks_below_and_rolls_above_theta_c() {
    for theta_c in [10.0f64, 30.0, 60.0] {
        for side in [1.0, -1.0] {
            let below = side * (theta_c - 1.0).to_radians();
            let (ang, speed, gap) = on_one(theta_c, below, 1000);
            assert!(speed < 1e-9, "theta_c {theta_c}: speed {speed} m/s");
            assert!(
                (ang - below).abs() < 1e-9,
                "theta_c {theta_c}: moved to {ang}"
            );
            assert!(gap.abs() < 1e-9);
            let above = side * (theta_c + 1.0).to_radians();
            let (ang, _, gap) = on_one(theta_c, above, 1000);
            // Rolled downhill, off the support (it ends on the floor).
            let rolled = side * ang - side * above > 10f64.to_radians() || gap > 0.1;
            assert!(rolled, "theta_c {theta_c}: stayed at {ang} (gap {gap})");
        }
    }
}

#[test]
fn rolling_off_starts_at_once_and_keeps_contact_while_rolling() {
    // theta_c + 1° at theta_c = 30°: the first steps roll on the support without separating
    // (u_n = 0) and without sliding (u_t = 0), with M at the bound.
    let def = floor_def(8.0, 30.0);
    let cd = CdDef::default();
    let mut h = HeapCd::new(&def, &cd, 4, 0);
    let th = 31f64.to_radians();
    let mut c = h.cd();
    c.add_disk(4.0, 3.0, 0.5, true).unwrap();
    c.add_disk(4.0 + th.sin(), 3.0 + th.cos(), 0.5, false)
        .unwrap();
    for _ in 0..5 {
        let s = c.step().unwrap();
        assert_eq!((s.active, s.rolling), (1, 1));
        assert!(s.penetration_max < 1e-9);
    }
    let b = c.as_ref().bodies()[1];
    // Rolling to +x: clockwise rotation.
    assert!(b.vx > 0.0 && b.w < 0.0);
}

#[test]
fn disk_in_pocket_of_two_fixed_disks_stays_at_every_theta_c() {
    for theta_c in [0.0f64, 5.0, 10.0, 30.0, 45.0, 60.0, 89.0, 90.0] {
        for s in [1.0f64, 1.5, 1.9] {
            for (tol, disp_max) in [(1e-4, 1e-5), (1e-10, 1e-10)] {
                let def = floor_def(8.0, theta_c);
                let mut cd = CdDef::default();
                cd.solver.tolerance = tol;
                let mut h = HeapCd::new(&def, &cd, 4, 0);
                let y = (1.0 - s * s / 4.0).sqrt();
                {
                    let mut c = h.cd();
                    c.add_disk(4.0, 3.0, 0.5, true).unwrap();
                    c.add_disk(4.0 + s, 3.0, 0.5, true).unwrap();
                    c.add_disk(4.0 + s / 2.0, 3.0 + y, 0.5, false).unwrap();
                    for _ in 0..1000 {
                        let st = c.step().unwrap();
                        assert_eq!(st.converged, 1);
                    }
                }
                let d = h.disks[2];
                let disp = (d.x - 4.0 - s / 2.0).hypot(d.y - 3.0 - y);
                let speed = speed_m(&cd, &h.bodies[2], 0.5);
                assert!(
                    disp < disp_max && speed < 1e-9,
                    "theta_c {theta_c}, spread {s}, tol {tol}: disp {disp}, speed {speed}"
                );
            }
        }
    }
}

#[test]
fn at_exactly_theta_c_the_cd_law_sticks() {
    for theta_c in [10.0f64, 30.0, 60.0] {
        let (ang, speed, _) = on_one(theta_c, theta_c.to_radians(), 1000);
        assert!((ang - theta_c.to_radians()).abs() < 1e-6 && speed < 1e-6);
    }
}
