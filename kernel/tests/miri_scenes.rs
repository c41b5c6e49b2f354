// SPDX-License-Identifier: MIT OR Apache-2.0
//! Tiny scenes for Miri (rapier's `miri_scenes.rs` idea): every code path of the kernel on beds
//! small enough to interpret: each boundary, monodisperse and polydisperse, theta_c = 0, 45, 90;
//! metrics, snapshots, the invariant checker. Also runs, fast, in the ordinary suite.
#![cfg(all(feature = "ca", feature = "metrics", feature = "snapshot"))]

mod common;
use common::HeapBed;
use granbed::metrics::{self, MetricsDef};
use granbed::{BedDef, Bottom, Lateral, Layout, snapshot, validate};

#[test]
fn tiny_beds_exercise_every_path() {
    for t in [0.0, 45.0, 90.0] {
        for (lateral, bottom) in [
            (Lateral::Periodic, Bottom::BaseRow),
            (Lateral::Walls, Bottom::Floor),
        ] {
            for poly in [false, true] {
                let def = BedDef {
                    theta_c_deg: t,
                    width: 6.0,
                    lateral,
                    bottom,
                    radius: if poly { 0.3 } else { 0.5 },
                    radius_max: if poly { 0.6 } else { 0.5 },
                    seed: 2,
                    ..BedDef::default()
                };
                let bed = HeapBed::filled(&def, 12);
                let b = bed.bed();
                assert_eq!(validate::check_bed(&b), Ok(()));
                let m = metrics::measure(
                    &b,
                    &MetricsDef {
                        samples_per_d: 4,
                        ..MetricsDef::default()
                    },
                )
                .unwrap();
                assert_eq!(m.deposited, 12);
                assert!(m.z >= 1.0);
                let mut buf = vec![0u8; snapshot::size(&b)];
                snapshot::save(&b, &mut buf).unwrap();
                let mut t2 = HeapBed::new(&def, 12);
                let layout = Layout::for_def(&def, def.base_count() + 12).unwrap();
                snapshot::restore(
                    &buf,
                    &mut t2.st,
                    &mut t2.disks,
                    &mut t2.next,
                    &mut t2.grid,
                    &layout,
                )
                .unwrap();
                assert_eq!(t2.bed().state_hash(), b.state_hash());
            }
        }
    }
}

#[cfg(feature = "cd")]
#[path = "cd_common/mod.rs"]
mod cd_common;

/// A tiny contact-dynamics scene (issue 8): two disks released one after the other onto a
/// periodic base row and onto the floor of a walled bed (finite friction there), a few steps
/// each, the CD invariants after every step, a CD snapshot round trip that continues with the
/// same bits. Small enough for Miri (the CI Miri run skips the `cd::` unit tests).
#[cfg(feature = "cd")]
#[test]
fn tiny_cd_scene() {
    use granbed::CdDef;
    use granbed::cd::snapshot as cds;
    for (lateral, bottom, mu_s) in [
        (Lateral::Periodic, Bottom::BaseRow, f64::INFINITY),
        (Lateral::Walls, Bottom::Floor, 0.5),
    ] {
        let def = BedDef {
            width: 4.0,
            theta_c_deg: 30.0,
            seed: 3,
            lateral,
            bottom,
            grid_rows: 8,
            ..BedDef::default()
        };
        let cd = CdDef {
            mu_s,
            ..CdDef::default()
        };
        let mut h = cd_common::HeapCd::new(&def, &cd, 3, 0);
        for _ in 0..2 {
            h.cd().release().unwrap();
            for _ in 0..4 {
                h.cd().step().unwrap();
                assert_eq!(validate::check_cd(&h.view()), Ok(()));
            }
        }
        assert!(!h.view().contacts().is_empty());
        let v = h.view();
        let mut buf = vec![0u8; cds::size(&v)];
        cds::save(&v, &mut buf).unwrap();
        let mut t = cd_common::HeapCd::new(&def, &cd, 3, 0);
        let layout =
            granbed::CdLayout::for_def(&def, &cd, def.base_count() + 3, t.contacts.len()).unwrap();
        cds::restore(
            &buf,
            &mut t.st,
            &mut t.disks,
            &mut t.next,
            &mut t.grid,
            &mut t.cst,
            &mut t.bodies,
            &mut t.contacts,
            &mut t.slots,
            &layout,
        )
        .unwrap();
        assert_eq!(t.view().state_hash(), h.view().state_hash());
        // A damaged copy is refused.
        let mut bad = buf.clone();
        bad[40] ^= 1;
        assert_eq!(cds::info(&bad), Err(granbed::Error::BadSnapshot));
        for _ in 0..2 {
            h.cd().step().unwrap();
            t.cd().step().unwrap();
        }
        assert_eq!(t.view().state_hash(), h.view().state_hash());
    }
}
