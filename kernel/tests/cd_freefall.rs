// SPDX-License-Identifier: MIT OR Apache-2.0
//! Free fall under the velocity barrier (paper Sec. II.C): the translational velocity is capped
//! at v_max at the start of every step, then gravity acts for the step and the θ-scheme moves
//! the disk, so the discrete trajectory is known exactly:
//! v̂_k = v_k min(1, v_max/|v_k|), v_{k+1} = v̂_k + g h, x_{k+1} = x_k + h((1-θ) v̂_k + θ v_{k+1}).
//! Positions must match it to 1e-12 d (for θ = 1/2 and 1, with an initial speed above the
//! barrier and a horizontal component that wraps across the periodic seam), velocities too, and
//! the rotation is untouched.
#![cfg(all(feature = "cd", feature = "ca"))]
#[path = "cd_common/mod.rs"]
mod cd_common;
use cd_common::*;
use granbed::CdDef;

fn run(theta: f64, v0: [f64; 2], w0: f64) {
    let def = floor_def(8.0, 30.0);
    let cd = CdDef {
        theta,
        ..CdDef::default()
    };
    let mut h = HeapCd::new(&def, &cd, 2, 0);
    let mut c = h.cd();
    let k = c.add_disk(2.0, 300.0, 0.5, false).unwrap();
    c.set_velocity(k, v0[0], v0[1], w0).unwrap();
    let st = c.state().clone();
    let (g, vmax, hh) = (st.gravity_bed(), st.v_max_bed(), cd.dt);
    assert!((vmax - 30.0).abs() < 1e-12 && (g - 1e4).abs() < 1e-9);
    let (mut x, mut y) = (2.0f64, 300.0f64);
    let (mut vx, mut vy) = (v0[0], v0[1]);
    let mut angle = 0.0;
    let mut capped = 0;
    for step in 0..1000 {
        let s = (vx * vx + vy * vy).sqrt();
        let f = if s > vmax { vmax / s } else { 1.0 };
        if f < 1.0 {
            capped += 1;
        }
        let (cx, cy) = (vx * f, vy * f);
        let (nx, ny) = (cx, cy - g * hh);
        // In the kernel's order: the predicted configuration X_k + (1-θ) h v̂_k first (where
        // contacts are detected), then + θ h v_{k+1}. A single sum differs by round-off only,
        // which accumulates to ~1e-12 d over 1000 steps at heights ~100 d.
        x = (x + (1.0 - theta) * hh * cx) + theta * hh * nx;
        y = (y + (1.0 - theta) * hh * cy) + theta * hh * ny;
        angle = (angle + (1.0 - theta) * hh * w0) + theta * hh * w0;
        vx = nx;
        vy = ny;
        let stats = c.step().unwrap();
        assert_eq!(stats.contacts, 0);
        let d = c.bed().disks()[k];
        let b = c.as_ref().bodies()[k];
        let dx = granbed::geometry::wrap(d.x - x.rem_euclid(8.0), 8.0);
        assert!(
            dx.abs() < 1e-12 && (d.y - y).abs() < 1e-12,
            "theta {theta}, step {step}: ({}, {}) vs ({x}, {y})",
            d.x,
            d.y
        );
        assert!((b.vx - vx).abs() < 1e-12 && (b.vy - vy).abs() < 1e-12);
        assert!(b.w == w0 && (b.angle - angle).abs() < 1e-12);
        assert!((0.0..8.0).contains(&d.x));
    }
    // The barrier acted on (nearly) every step: from rest the speed reaches g h = v_max
    // after one step and exceeds it after the next.
    assert!(capped >= 998, "capped on {capped} steps");
    // Height lost per step is at most v_max h (+ g h² θ).
    assert!(300.0 - y < 1000.0 * hh * (vmax + theta * g * hh));
}

#[test]
fn free_fall_matches_the_capped_trajectory() {
    for theta in [0.5, 1.0, 0.75] {
        run(theta, [0.0, 0.0], 0.0);
        run(theta, [40.0, 10.0], 3.0);
        run(theta, [-5.0, -80.0], -1.0);
    }
}
