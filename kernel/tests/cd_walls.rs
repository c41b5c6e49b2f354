// SPDX-License-Identifier: MIT OR Apache-2.0
//! Walls, floor and polydispersity. A wall is never a support (frictionless, as in the CA
//! model): a disk touching it slides down to the floor; the floor stops a disk (no rolling, no
//! sliding). A polydisperse CD deposition in a walled box keeps every disk between the walls and
//! above the floor, with overlaps below 1e-3 d at the end.
#![cfg(all(feature = "cd", feature = "ca"))]
#[path = "cd_common/mod.rs"]
mod cd_common;
use cd_common::*;
use granbed::{BedDef, Bottom, CdDef, Lateral};

#[test]
fn a_wall_is_never_a_support_and_the_floor_stops_a_disk() {
    let def = BedDef {
        width: 6.0,
        lateral: Lateral::Walls,
        ..floor_def(6.0, 60.0)
    };
    let cd = CdDef::default();
    let mut h = HeapCd::new(&def, &cd, 4, 0);
    let mut c = h.cd();
    // Moving into the left wall and spinning: it must not stick to the wall.
    let k = c.add_disk(0.6, 4.0, 0.5, false).unwrap();
    c.set_velocity(k, -5.0, 0.0, 20.0).unwrap();
    // On the floor, pushed sideways: the floor stops it (welded contact).
    let f = c.add_disk(3.0, 0.5, 0.5, false).unwrap();
    c.set_velocity(f, 10.0, 0.0, 0.0).unwrap();
    for _ in 0..300 {
        let s = c.step().unwrap();
        assert!(s.penetration_max < 1e-6, "{s:?}");
    }
    let d = c.bed().disks();
    assert!((d[k].y - 0.5).abs() < 1e-6, "wall disk at {:?}", d[k]);
    assert!(d[k].x >= 0.5 - 1e-6);
    assert!(
        (d[f].x - 3.0).abs() < 0.1 && (d[f].y - 0.5).abs() < 1e-6,
        "{:?}",
        d[f]
    );
    let b = c.as_ref().bodies()[f];
    assert!(b.vx.abs() < 1e-9 && b.w.abs() < 1e-9);
}

#[test]
fn polydisperse_deposition_in_a_box_stays_inside() {
    let def = BedDef {
        width: 6.0,
        radius: 0.35,
        radius_max: 0.5,
        theta_c_deg: 40.0,
        lateral: Lateral::Walls,
        bottom: Bottom::Floor,
        grid_rows: 16,
        seed: 4,
        ..BedDef::default()
    };
    let cd = CdDef::default();
    let mut h = HeapCd::new(&def, &cd, 25, 0);
    let sum = h.cd().deposit(25).unwrap();
    assert_eq!(sum.disks, 25);
    let v = h.view();
    let disks = v.bed().disks();
    for d in disks {
        assert!(d.r >= 0.35 && d.r <= 0.5);
        assert!(d.x >= d.r - 1e-3 && d.x <= 6.0 - d.r + 1e-3, "{d:?}");
        assert!(d.y >= d.r - 1e-3, "{d:?}");
    }
    for (a, da) in disks.iter().enumerate() {
        for db in &disks[a + 1..] {
            let gap = (da.x - db.x).hypot(da.y - db.y) - da.r - db.r;
            assert!(gap > -1e-3, "overlap {gap}");
        }
    }
    // The radii are the CA drop sequence's: a CA bed from the same definition drew as many.
    assert!(v.bed().state().radius_stream().draws() == 2 * 25);
}
