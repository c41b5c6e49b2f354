// SPDX-License-Identifier: MIT OR Apache-2.0
//! The paper's CD results (Sec. IV.A, Fig. 6): on the same drop sequences,
//! - CD deposition is denser than CA at theta_c = 50° (paper: 0.45 -> 0.6);
//! - relaxing the CA packing by CD raises its solid fraction (CA packings are unstable), but
//!   less than CD deposition does (paper Fig. 5 (a)-(c));
//! - at theta_c = 90° (sticking) the difference is negligible.
//!
//! Solid fraction in the bottom-70 % band (`Band::Bottom70`; the standard band
//! [d, h_min - d] closes when a single pore reaches the base, which small beds do).
//!
//! The default test is small enough for a debug build (one seed, 40 disks on width 8). With
//! `GRANBED_CD_HEAVY=1` (use `--release`) `heavy_statistics` runs 5 seeds of 200 disks on width
//! 16 at theta_c = 30°, 50°, 90° and prints the table reported in docs/cd.md.
#![cfg(all(feature = "cd", feature = "ca"))]
#[path = "cd_common/mod.rs"]
mod cd_common;
use cd_common::*;
use granbed::metrics::{Band, measure};
use granbed::{BedDef, CdDef, MetricsDef};

/// (rho CA, rho CD deposition, rho CA relaxed by CD).
fn three(theta_c: f64, seed: u64, n: usize, width: f64, relax: bool) -> (f64, f64, f64) {
    let def = BedDef {
        width,
        theta_c_deg: theta_c,
        seed,
        ..BedDef::default()
    };
    let cd = CdDef::default();
    let md = MetricsDef {
        band: Band::Bottom70,
        ..MetricsDef::default()
    };
    let mut dep = HeapCd::new(&def, &cd, n, 0);
    let sum = dep.cd().deposit(n).unwrap();
    assert_eq!(sum.disks, n as u64);
    assert!(sum.settle_cap_hits == 0, "{sum:?}");
    let rho_cd = measure(&dep.bed(), &md).unwrap().rho;
    let mut ca = HeapCd::new(&def, &cd, n, n);
    let rho_ca = measure(&ca.bed(), &md).unwrap().rho;
    let rho_rel = if relax {
        let r = ca.cd().relax(&mut []).unwrap();
        assert_eq!(r.settled, 1);
        measure(&ca.bed(), &md).unwrap().rho
    } else {
        f64::NAN
    };
    (rho_ca, rho_cd, rho_rel)
}

#[test]
fn cd_is_denser_than_ca_at_50_degrees_and_equal_at_90() {
    let (ca, cd, rel) = three(50.0, 1, 40, 8.0, true);
    eprintln!("theta_c 50: CA {ca:.4} CD {cd:.4} relaxed {rel:.4}");
    assert!(cd > ca + 0.05, "CA {ca} CD {cd}");
    assert!(rel > ca && rel < cd, "CA {ca} relaxed {rel} CD {cd}");
    let (ca, cd, rel) = three(90.0, 1, 40, 8.0, true);
    eprintln!("theta_c 90: CA {ca:.4} CD {cd:.4} relaxed {rel:.4}");
    assert!((cd - ca).abs() < 0.04, "CA {ca} CD {cd}");
    // A sticking CA packing is stable under CD: relaxation changes nothing.
    assert!((rel - ca).abs() < 1e-6, "CA {ca} relaxed {rel}");
}

#[test]
fn heavy_statistics() {
    if std::env::var("GRANBED_CD_HEAVY").is_err() {
        eprintln!("skipped: set GRANBED_CD_HEAVY=1 (and use --release)");
        return;
    }
    let mut mean = std::collections::BTreeMap::new();
    for theta_c in [30.0, 50.0, 90.0] {
        let mut acc = (0.0, 0.0, 0.0);
        for seed in 1..=5 {
            let (ca, cd, rel) = three(theta_c, seed, 200, 16.0, true);
            eprintln!("theta_c {theta_c} seed {seed}: CA {ca:.4} CD {cd:.4} relaxed {rel:.4}");
            acc = (acc.0 + ca / 5.0, acc.1 + cd / 5.0, acc.2 + rel / 5.0);
        }
        eprintln!(
            "theta_c {theta_c} mean of 5: CA {:.4} CD {:.4} relaxed {:.4}",
            acc.0, acc.1, acc.2
        );
        mean.insert(theta_c as u32, acc);
    }
    let (ca50, cd50, rel50) = mean[&50];
    let (ca90, cd90, _) = mean[&90];
    assert!(cd50 > ca50 + 0.08 && rel50 > ca50 + 0.02 && rel50 < cd50);
    assert!((cd90 - ca90).abs() < 0.03);
    assert!(cd50 - ca50 > (cd90 - ca90).abs() + 0.05);
}
