// SPDX-License-Identifier: MIT OR Apache-2.0
//! Snapshots lose nothing: a bed saved at any point and restored continues bit for bit like the
//! uninterrupted run; truncated, corrupted, wrong-version and wrong-capacity input is refused and
//! leaves the target untouched.
#![cfg(all(feature = "ca", feature = "snapshot"))]

mod common;
use common::HeapBed;
use granbed::{BedDef, BedRef, Error, Layout, snapshot};

fn save(b: &BedRef<'_>) -> Vec<u8> {
    let mut buf = vec![0u8; snapshot::size(b)];
    assert_eq!(snapshot::save(b, &mut buf), Ok(buf.len()));
    buf
}

/// Restores into a fresh Vec-backed bed made for `def` with `cap` deposited disks.
fn restore(bytes: &[u8], def: &BedDef, cap: usize) -> Result<HeapBed, Error> {
    let mut target = HeapBed::new(def, cap);
    let layout = Layout::for_def(def, def.base_count() + cap).unwrap();
    snapshot::restore(
        bytes,
        &mut target.st,
        &mut target.disks,
        &mut target.next,
        &mut target.grid,
        &layout,
    )?;
    Ok(target)
}

#[test]
#[cfg_attr(miri, ignore = "large scene or external process; see miri_scenes.rs")]
fn restored_runs_continue_bit_for_bit_at_many_cut_points() {
    for (t, poly) in [
        (0.0, false),
        (30.0, false),
        (55.0, true),
        (90.0, false),
        (12.0, true),
    ] {
        let def = if poly {
            BedDef {
                theta_c_deg: t,
                seed: 21,
                radius: 0.3,
                radius_max: 0.7,
                ..BedDef::default()
            }
        } else {
            BedDef {
                theta_c_deg: t,
                seed: 21,
                ..BedDef::default()
            }
        };
        let full = HeapBed::filled(&def, 400);
        for cut in [0, 1, 37, 150, 399] {
            let mut part = HeapBed::new(&def, 400);
            part.deposit(cut).unwrap();
            let bytes = save(&part.bed());
            let mut resumed = restore(&bytes, &def, 400).unwrap();
            assert_eq!(
                resumed.bed().state_hash(),
                part.bed().state_hash(),
                "restore at {cut}, theta {t}"
            );
            resumed.deposit(400 - cut).unwrap();
            assert_eq!(
                resumed.bed().state_hash(),
                full.bed().state_hash(),
                "continue from {cut}, theta {t}"
            );
        }
    }
}

#[test]
#[cfg_attr(miri, ignore = "large scene or external process; see miri_scenes.rs")]
fn damaged_snapshots_are_refused_and_the_target_is_untouched() {
    let def = BedDef {
        theta_c_deg: 40.0,
        seed: 3,
        ..BedDef::default()
    };
    let src = HeapBed::filled(&def, 60);
    let bytes = save(&src.bed());
    let mut target = HeapBed::filled(&BedDef { seed: 99, ..def }, 80);
    let before = target.bed().state_hash();
    let layout = Layout::for_def(&def, def.base_count() + 80).unwrap();
    let try_restore = |b: &[u8], target: &mut HeapBed| {
        snapshot::restore(
            b,
            &mut target.st,
            &mut target.disks,
            &mut target.next,
            &mut target.grid,
            &layout,
        )
        .map(|_| ())
    };
    // Every truncation.
    for n in 0..bytes.len() {
        assert!(
            try_restore(&bytes[..n], &mut target).is_err(),
            "truncated to {n}"
        );
        assert_eq!(target.bed().state_hash(), before);
    }
    // Every single-byte corruption (each bit position of a byte in turn).
    for i in 0..bytes.len() {
        let mut b = bytes.clone();
        b[i] ^= 1 << (i % 8);
        assert_eq!(
            try_restore(&b, &mut target),
            Err(Error::BadSnapshot),
            "flipped byte {i}"
        );
        assert_eq!(target.bed().state_hash(), before);
    }
    // Another version, with a consistent checksum, is still refused.
    let mut b = bytes.clone();
    b[8] = 2;
    let n = b.len();
    let sum = {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for chunk in b[..n - 8].chunks(8) {
            let mut w = [0u8; 8];
            w[..chunk.len()].copy_from_slice(chunk);
            for x in w {
                h ^= x as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        h
    };
    b[n - 8..].copy_from_slice(&sum.to_le_bytes());
    assert_eq!(try_restore(&b, &mut target), Err(Error::BadSnapshot));
    // The intact snapshot still restores, into the right storage.
    assert!(try_restore(&bytes, &mut target).is_ok());
    assert_eq!(target.bed().state_hash(), src.bed().state_hash());
}

#[test]
fn wrong_capacity_and_short_buffers_are_errors() {
    let def = BedDef::default();
    let src = HeapBed::filled(&def, 60);
    let bytes = save(&src.bed());
    assert_eq!(
        restore(&bytes, &def, 59).err(),
        Some(Error::CapacityExceeded)
    );
    assert!(
        restore(&bytes, &BedDef { width: 16.0, ..def }, 100).is_err(),
        "another width"
    );
    let mut small = vec![0u8; bytes.len() - 1];
    assert_eq!(
        snapshot::save(&src.bed(), &mut small),
        Err(Error::StorageTooSmall)
    );
    assert!(small.iter().all(|&b| b == 0), "nothing written on error");
}
