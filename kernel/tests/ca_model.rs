// SPDX-License-Identifier: MIT OR Apache-2.0
//! The critical-angle model against its definition (conventions.md): the theta_c = 0 crystal,
//! no overlaps at any theta_c, ballistic deposition at theta_c = 90, the periodic seam, and
//! determinism.
#![cfg(all(feature = "ca", feature = "metrics"))]

mod common;
use common::{HeapBed, dist};
use granbed::metrics::{self, MetricsDef};
use granbed::{BedDef, Bottom, Lateral};

const H: f64 = 0.866_025_403_784_438_6; // sqrt(3)/2, the row spacing of the triangular lattice

#[test]
#[cfg_attr(miri, ignore = "large scene; see miri_scenes.rs")]
fn theta_zero_on_contiguous_base_grows_a_perfect_triangular_crystal() {
    let def = BedDef {
        theta_c_deg: 0.0,
        seed: 11,
        ..BedDef::default()
    };
    let bed = HeapBed::filled(&def, 800);
    let b = bed.bed();
    let mut worst: f64 = 0.0;
    for d in &b.disks()[32..] {
        let k = (d.y / H).round();
        let xoff = 0.5 + 0.5 * (k % 2.0);
        let fx = d.x - xoff;
        worst = worst.max((d.y - k * H).abs()).max((fx - fx.round()).abs());
    }
    assert!(worst < 1e-9, "off-lattice by {worst:e} d");
    let m = metrics::measure(&b, &MetricsDef::default()).unwrap();
    assert!(m.band_valid && m.bulk_disks > 200, "{m:?}");
    assert_eq!(m.z_bulk, 6.0, "bulk coordination");
    // Ideal lattice in the same band: rows k = 0.., 32 disks each.
    let (y0, y1) = (m.band_y0, m.band_y1);
    let mut area = 0.0;
    for k in 0..200 {
        area += 32.0 * granbed::geometry::disk_area_in_band(k as f64 * H, 0.5, y0, y1);
    }
    let ideal = area / (32.0 * (y1 - y0));
    assert!(
        (m.rho - ideal).abs() < 1e-12,
        "rho {} vs lattice {}",
        m.rho,
        ideal
    );
    // The band holds whole rows of the perfect lattice, so rho is close to pi / (2 sqrt 3).
    assert!((m.rho - std::f64::consts::PI / (2.0 * 3f64.sqrt())).abs() < 0.03);
    // The bulk is isotropic (a = 0 exactly for the six-contact star, see the fabric tests);
    // over the whole bed the surface disks, with fewer contacts, leave a small anisotropy.
    assert!(
        m.anisotropy < 0.02 && (m.theta_f_deg - 45.0).abs() < 1.0,
        "{m:?}"
    );
}

fn assert_no_overlap(def: &BedDef, n: usize) {
    let bed = HeapBed::filled(def, n);
    let d = bed.bed().disks();
    for i in 0..d.len() {
        for j in 0..i {
            let lim = (d[i].r + d[j].r) * (1.0 - 1e-9);
            let dd = dist(&d[i], &d[j], def.width);
            assert!(
                dd >= lim,
                "overlap {i},{j}: {dd} < {lim} at theta_c {}",
                def.theta_c_deg
            );
        }
    }
}

#[test]
#[cfg_attr(miri, ignore = "large scene; see miri_scenes.rs")]
fn no_overlaps_at_any_theta_monodisperse_and_polydisperse() {
    for t in (0..=90).step_by(5) {
        let def = BedDef {
            theta_c_deg: t as f64,
            seed: 100 + t as u64,
            width: 16.0,
            ..BedDef::default()
        };
        assert_no_overlap(&def, 400);
        let poly = BedDef {
            radius: 0.25,
            radius_max: 0.75,
            ..def
        };
        assert_no_overlap(&poly, 400);
    }
}

#[test]
#[cfg_attr(miri, ignore = "large scene; see miri_scenes.rs")]
fn no_overlaps_with_walls_and_floor() {
    for t in [0.0, 20.0, 45.0, 70.0, 90.0] {
        let def = BedDef {
            theta_c_deg: t,
            lateral: Lateral::Walls,
            bottom: Bottom::Floor,
            width: 12.3,
            ..BedDef::default()
        };
        assert_no_overlap(&def, 300);
        let bed = HeapBed::filled(&def, 300);
        for d in bed.bed().disks() {
            assert!(
                d.x >= d.r * (1.0 - 1e-12)
                    && d.x <= def.width - d.r * (1.0 - 1e-12)
                    && d.y >= d.r * (1.0 - 1e-12)
            );
        }
    }
}

#[test]
#[cfg_attr(miri, ignore = "large scene; see miri_scenes.rs")]
fn ballistic_limit_every_disk_sticks_on_one_contact_and_bulk_z_is_two() {
    let mut zs = 0.0;
    let mut nb = 0.0;
    for seed in 1..=4 {
        let def = BedDef {
            theta_c_deg: 90.0,
            seed,
            ..BedDef::default()
        };
        let bed = HeapBed::filled(&def, 5000);
        let b = bed.bed();
        let c = b.state().counters();
        assert_eq!(c.stuck_first, 5000, "{c:?}");
        assert_eq!(c.rolled + c.local_min + c.stuck_second, 0);
        // Each disk touched exactly one earlier disk when it froze.
        let d = b.disks();
        for i in 32..d.len() {
            let earlier = (0..i)
                .filter(|&j| dist(&d[i], &d[j], 32.0) < (d[i].r + d[j].r) * (1.0 + 1e-6))
                .count();
            assert_eq!(earlier, 1, "disk {i}");
        }
        let m = metrics::measure(&b, &MetricsDef::default()).unwrap();
        zs += m.z_bulk * m.bulk_disks as f64;
        nb += m.bulk_disks as f64;
    }
    let z = zs / nb;
    assert!((z - 2.0).abs() < 0.02, "bulk z {z}");
}

#[test]
#[cfg_attr(miri, ignore = "large scene; see miri_scenes.rs")]
fn periodic_seam_is_a_contact_like_any_other() {
    // The base row touches across the seam.
    let def = BedDef {
        theta_c_deg: 0.0,
        ..BedDef::default()
    };
    let bed = HeapBed::filled(&def, 300);
    let b = bed.bed();
    let d = b.disks();
    assert!((dist(&d[0], &d[31], 32.0) - 1.0).abs() < 1e-12);
    let mut seam = 0;
    metrics::for_each_contact(&b, 1e-6, |c| {
        let (a, bb) = (d[c.i as usize], d[c.j as usize]);
        if (a.x - bb.x).abs() > 16.0 {
            seam += 1;
        }
    });
    // Deposited disks near x = 0 touch disks near x = L.
    assert!(seam > 5, "contacts across the seam: {seam}");
}

#[test]
#[cfg_attr(miri, ignore = "large scene; see miri_scenes.rs")]
fn same_seed_same_bits_different_seed_different_bed() {
    let def = BedDef {
        theta_c_deg: 37.0,
        seed: 5,
        ..BedDef::default()
    };
    let a = HeapBed::filled(&def, 700);
    let b = HeapBed::filled(&def, 700);
    assert_eq!(a.bed().state_hash(), b.bed().state_hash());
    let ma = metrics::measure(&a.bed(), &MetricsDef::default()).unwrap();
    let mb = metrics::measure(&b.bed(), &MetricsDef::default()).unwrap();
    assert_eq!(format!("{ma:?}"), format!("{mb:?}"));
    let c = HeapBed::filled(&BedDef { seed: 6, ..def }, 700);
    assert_ne!(a.bed().state_hash(), c.bed().state_hash());
    // Depositing in several calls gives the same bed as one call.
    let mut e = HeapBed::new(&def, 700);
    for _ in 0..7 {
        e.deposit(100).unwrap();
    }
    assert_eq!(a.bed().state_hash(), e.bed().state_hash());
}

#[test]
fn capacity_exhausted_is_an_error_and_leaves_the_bed_unchanged() {
    let def = BedDef::default();
    let mut bed = HeapBed::new(&def, 50);
    bed.deposit(40).unwrap();
    let h = bed.bed().state_hash();
    assert_eq!(bed.deposit(11), Err(granbed::Error::CapacityExceeded));
    assert_eq!(bed.bed().state_hash(), h);
    assert_eq!(bed.bed().disks().len(), 72);
    bed.deposit(10).unwrap();
    assert_eq!(bed.deposit(1), Err(granbed::Error::CapacityExceeded));
}

#[test]
#[cfg_attr(miri, ignore = "large scene; see miri_scenes.rs")]
fn owned_const_generic_bed_matches_caller_owned_storage() {
    let def = BedDef {
        theta_c_deg: 25.0,
        seed: 9,
        ..BedDef::default()
    };
    let mut owned: Box<granbed::Bed<332, { granbed::grid_words_default(332) }>> =
        Box::new(granbed::Bed::new(&def).unwrap());
    owned.deposit(300).unwrap();
    assert!(owned.is_full());
    assert_eq!(owned.deposit(1), Err(granbed::Error::CapacityExceeded));
    let heap = HeapBed::filled(&def, 300);
    // Different grid sizes, same bed: the grid is an index, never a source of results.
    assert_eq!(owned.view().state_hash(), heap.bed().state_hash());
}

#[test]
fn bad_parameters_are_errors_not_panics() {
    use granbed::{Error, Layout};
    let ok = BedDef::default();
    let cases: [(BedDef, Error); 7] = [
        (
            BedDef {
                theta_c_deg: 91.0,
                ..ok
            },
            Error::ThetaOutOfRange,
        ),
        (
            BedDef {
                theta_c_deg: -0.1,
                ..ok
            },
            Error::ThetaOutOfRange,
        ),
        (
            BedDef {
                theta_c_deg: f64::NAN,
                ..ok
            },
            Error::NonFinite,
        ),
        (
            BedDef {
                radius: f64::INFINITY,
                ..ok
            },
            Error::NonFinite,
        ),
        (BedDef { radius: -1.0, ..ok }, Error::InvalidRadius),
        (BedDef { width: 1.9, ..ok }, Error::WidthTooSmall),
        (
            BedDef {
                radius_max: 0.1,
                ..ok
            },
            Error::InvalidRadius,
        ),
    ];
    for (def, e) in cases {
        assert_eq!(Layout::for_def(&def, 100), Err(e), "{def:?}");
    }
    assert_eq!(
        Layout::for_def(&ok, 10),
        Err(Error::InvalidArgument),
        "capacity below the base row"
    );
}

#[test]
#[cfg_attr(miri, ignore = "large scene; see miri_scenes.rs")]
fn narrow_beds_two_diameters_wide() {
    for t in [0.0, 30.0, 60.0, 90.0] {
        let def = BedDef {
            theta_c_deg: t,
            width: 2.0,
            seed: 3,
            ..BedDef::default()
        };
        assert_no_overlap(&def, 200);
    }
}

#[test]
#[cfg_attr(miri, ignore = "large scene; see miri_scenes.rs")]
fn whole_bed_invariants_hold_for_every_boundary_and_theta() {
    for t in [0.0, 15.0, 45.0, 75.0, 90.0] {
        for (lateral, bottom, w) in [
            (Lateral::Periodic, Bottom::BaseRow, 16.0),
            (Lateral::Walls, Bottom::Floor, 10.5),
            (Lateral::Periodic, Bottom::Floor, 3.0),
        ] {
            let def = BedDef {
                theta_c_deg: t,
                lateral,
                bottom,
                width: w,
                radius: 0.3,
                radius_max: 0.6,
                seed: 4,
                ..BedDef::default()
            };
            let bed = HeapBed::filled(&def, 300);
            assert_eq!(granbed::validate::check_bed(&bed.bed()), Ok(()), "{def:?}");
        }
    }
}

#[test]
fn the_invariant_checker_catches_a_planted_overlap() {
    let def = BedDef::default();
    let mut bed = HeapBed::filled(&def, 100);
    assert_eq!(granbed::validate::check_bed(&bed.bed()), Ok(()));
    // Move the last disk onto the one before it: overlap (and a stale grid cell).
    let n = bed.bed().disks().len();
    bed.disks[n - 1].x = bed.disks[n - 2].x;
    bed.disks[n - 1].y = bed.disks[n - 2].y + 0.3;
    assert!(granbed::validate::check_bed(&bed.bed()).is_err());
}

#[test]
fn a_bed_uses_exactly_the_bytes_its_layout_declares() {
    use granbed::{Bed, BedState, Layout};
    const LAYOUT: Layout = Layout::from_dims(332, 32, 31);
    const BYTES: usize = LAYOUT.total_bytes();
    let def = BedDef::default();
    assert_eq!(
        Layout::for_def(&def, 332).unwrap(),
        LAYOUT,
        "the const layout is the runtime one"
    );
    // The owned bed is the state plus the three arrays, nothing hidden.
    assert_eq!(std::mem::size_of::<Bed<332, { 32 * 32 }>>(), BYTES);
    assert_eq!(
        BYTES,
        std::mem::size_of::<BedState>() + 332 * 28 + 32 * 32 * 4
    );
}
