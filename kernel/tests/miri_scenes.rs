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
