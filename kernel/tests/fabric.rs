// SPDX-License-Identifier: MIT OR Apache-2.0
//! The fabric code against the paper's analytic values (Sec. III.B): p(theta) = cos(theta)/2
//! gives a = 2/3 and theta_f = 0.5 atan(2) = 31.7175 deg; isotropic and triangular contact sets
//! give a = 0 and theta_f = 45 deg.
#![cfg(feature = "metrics")]

use granbed::metrics::Fabric;

/// SplitMix64 uniforms in [0, 1), so the test needs no random crate.
fn uniforms(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
#[cfg_attr(miri, ignore = "large scene or external process; see miri_scenes.rs")]
fn cosine_distribution_gives_two_thirds_and_31_7_degrees() {
    let mut u = uniforms(42);
    let mut f = Fabric::default();
    let n = 400_000;
    for _ in 0..n {
        // Inverse CDF of p(theta) = cos(theta)/2 on (-pi/2, pi/2): theta = asin(2u - 1).
        f.add_angle((2.0 * u() - 1.0).asin());
    }
    // Sampling error of a and theta_f is about 1/sqrt(n) ~ 1.6e-3; allow 4 sigma.
    assert!(
        (f.anisotropy() - 2.0 / 3.0).abs() < 6e-3,
        "a = {}",
        f.anisotropy()
    );
    let tf = 0.5 * 2f64.atan().to_degrees();
    assert!((tf - 31.7175).abs() < 1e-4);
    assert!(
        (f.theta_f_deg() - tf).abs() < 0.3,
        "theta_f = {}",
        f.theta_f_deg()
    );
}

#[test]
#[cfg_attr(miri, ignore = "large scene or external process; see miri_scenes.rs")]
fn isotropic_set_has_no_anisotropy_and_45_degrees() {
    let mut u = uniforms(7);
    let mut f = Fabric::default();
    for _ in 0..400_000 {
        f.add_angle((u() - 0.5) * std::f64::consts::PI);
    }
    assert!(f.anisotropy() < 6e-3, "a = {}", f.anisotropy());
    assert!(
        (f.theta_f_deg() - 45.0).abs() < 0.3,
        "theta_f = {}",
        f.theta_f_deg()
    );
}

#[test]
fn triangular_star_is_exactly_isotropic() {
    let mut f = Fabric::default();
    // The six contacts of a disk in the crystal, folded to (-90, 90]: +-30 deg twice each, 90 twice.
    for t in [30.0f64, -30.0, 90.0, -30.0, 30.0, 90.0] {
        f.add_angle(t.to_radians());
    }
    assert!(f.anisotropy() < 1e-15, "a = {}", f.anisotropy());
    assert!(
        (f.theta_f_deg() - 45.0).abs() < 1e-12,
        "theta_f = {}",
        f.theta_f_deg()
    );
    // A purely vertical set is maximally anisotropic with theta_f = 0.
    let mut v = Fabric::default();
    v.add_angle(0.0);
    assert!((v.anisotropy() - 2.0).abs() < 1e-15 && v.theta_f_deg().abs() < 1e-12);
}
