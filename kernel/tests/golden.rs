// SPDX-License-Identifier: MIT OR Apache-2.0
//! Golden determinism: fixed scenes whose state hash and disk count are committed constants.
//!
//! The other determinism tests compare two runs of the same build (`ca_model.rs`), a snapshot
//! with the uninterrupted run (`snapshot.rs`), the firmware on an emulated Cortex-M with the host
//! (`firmware_qemu.rs`) and the C, C++ and Fortran drivers with the Rust API (`tests/c_abi`).
//! None of them notices a change that moves every build the same way: a new libm, a
//! reordered stream draw, a changed tie rule. These constants do. They were produced by this
//! file itself and must only change together with a deliberate, documented model change
//! (docs/determinism.md, "what breaks it"): a mismatch prints the values to pin, and the commit
//! that pins new ones says why.
//!
//! The C ABI test `drivers_print_the_golden_hash` (crate `granbed-tests`) reads
//! [`GOLDEN_CA_HASH`] from this file and requires the C, C++ and Fortran drivers to print it for
//! the same scene. Runs in debug and release (CI runs both) and, for the small scene, under Miri.
//!
//! The contact-dynamics scene ([`GOLDEN_CD`]: width 8, theta_c 30, seed 7, 30 disks deposited
//! by CD, 10 more steps) pins `CdRef::state_hash` and the FNV-1a hash of its CD snapshot in one
//! constant, printed ready to paste on a mismatch.
#![cfg(all(feature = "ca", feature = "metrics"))]

mod common;
use common::HeapBed;
use granbed::{BedDef, Bottom, Lateral, validate};

/// The golden critical-angle scene: default width (32), theta_c = 35 degrees, seed 42,
/// 500 disks. The C drivers run it as `deposit 35 42 500`.
pub const GOLDEN_CA_THETA: f64 = 35.0;
/// Seed of the golden critical-angle scene.
pub const GOLDEN_CA_SEED: u64 = 42;
/// Deposited disks of the golden critical-angle scene.
pub const GOLDEN_CA_DISKS: usize = 500;
/// State hash of the golden critical-angle scene.
pub const GOLDEN_CA_HASH: u64 = 0x07BC_EFC6_05EB_9AC3;
/// Disks of the golden critical-angle scene, base included.
pub const GOLDEN_CA_LEN: usize = 532;

/// One golden scene: a definition, disks to deposit, and the pinned results.
struct Golden {
    name: &'static str,
    def: BedDef,
    disks: usize,
    hash: u64,
    len: usize,
}

fn scenes() -> [Golden; 3] {
    [
        Golden {
            name: "ca-mono (theta_c 35, seed 42, 500 disks, width 32)",
            def: BedDef {
                theta_c_deg: GOLDEN_CA_THETA,
                seed: GOLDEN_CA_SEED,
                ..BedDef::default()
            },
            disks: GOLDEN_CA_DISKS,
            hash: GOLDEN_CA_HASH,
            len: GOLDEN_CA_LEN,
        },
        Golden {
            name: "ca-poly (radii 0.3..0.7, theta_c 25, seed 7, 500 disks, width 32)",
            def: BedDef {
                theta_c_deg: 25.0,
                seed: 7,
                radius: 0.3,
                radius_max: 0.7,
                ..BedDef::default()
            },
            disks: 500,
            hash: 0x9A9A_036A_8977_9C3D,
            len: 532,
        },
        Golden {
            name: "ca-walls-floor (theta_c 60, seed 5, 300 disks, width 20)",
            def: BedDef {
                theta_c_deg: 60.0,
                seed: 5,
                width: 20.0,
                lateral: Lateral::Walls,
                bottom: Bottom::Floor,
                ..BedDef::default()
            },
            disks: 300,
            hash: 0x0EBF_E3DC_4CE0_AE4A,
            len: 300,
        },
    ]
}

#[test]
#[cfg_attr(miri, ignore = "500-disk scenes; miri_scenes.rs has the tiny ones")]
fn golden_scenes_give_the_pinned_hashes() {
    let mut wrong = Vec::new();
    for g in scenes() {
        let bed = HeapBed::filled(&g.def, g.disks);
        let b = bed.bed();
        assert_eq!(validate::check_bed(&b), Ok(()), "{}", g.name);
        let (hash, len) = (b.state_hash(), b.state().len());
        if (hash, len) != (g.hash, g.len) {
            wrong.push(format!(
                "{}: got hash 0x{hash:016X} len {len}, pinned 0x{:016X} len {}",
                g.name, g.hash, g.len
            ));
        }
    }
    assert!(
        wrong.is_empty(),
        "golden scenes changed (pin the new values only with a documented model change):\n{}",
        wrong.join("\n")
    );
}

/// The same scene deposited in uneven chunks gives the same pinned hash (the golden value
/// is a property of the scene, not of the call pattern).
#[test]
#[cfg_attr(miri, ignore = "500-disk scene")]
fn golden_ca_hash_does_not_depend_on_the_call_pattern() {
    let g = &scenes()[0];
    let mut bed = HeapBed::new(&g.def, g.disks);
    let mut left = g.disks;
    for chunk in [1, 2, 3, 97, 150].into_iter().cycle() {
        let n = chunk.min(left);
        bed.deposit(n).unwrap();
        left -= n;
        if left == 0 {
            break;
        }
    }
    assert_eq!(
        bed.bed().state_hash(),
        GOLDEN_CA_HASH,
        "got 0x{:016X}",
        bed.bed().state_hash()
    );
}

/// Snapshot format stability: the version-1 snapshot of the golden scene has a pinned length and
/// FNV-1a hash of its bytes. A format change must bump `snapshot::VERSION` (old snapshots are
/// then refused as `BadSnapshot`, never misread) and pin new values here.
#[cfg(feature = "snapshot")]
#[test]
#[cfg_attr(miri, ignore = "500-disk scene")]
fn golden_ca_snapshot_bytes_are_pinned() {
    const GOLDEN_CA_SNAPSHOT_LEN: usize = 12_980;
    const GOLDEN_CA_SNAPSHOT_FNV: u64 = 0x2442_1C90_CC82_717B;
    let g = &scenes()[0];
    let bed = HeapBed::filled(&g.def, g.disks);
    let mut buf = vec![0u8; granbed::snapshot::size(&bed.bed())];
    let n = granbed::snapshot::save(&bed.bed(), &mut buf).unwrap();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in &buf[..n] {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    assert_eq!(
        (n, h),
        (GOLDEN_CA_SNAPSHOT_LEN, GOLDEN_CA_SNAPSHOT_FNV),
        "got len {n} fnv 0x{h:016X} (snapshot format version {})",
        granbed::snapshot::VERSION
    );
}

#[cfg(feature = "cd")]
#[path = "cd_common/mod.rs"]
mod cd_common;

/// The golden contact-dynamics scene: width 8, theta_c = 30 degrees, seed 7, the default
/// `CdDef`; 30 disks deposited by CD (`CdMut::deposit(30)`), then 10 more steps.
#[cfg(feature = "cd")]
pub const GOLDEN_CD_DISKS: usize = 30;
/// Steps after the deposition of the golden CD scene.
#[cfg(feature = "cd")]
pub const GOLDEN_CD_EXTRA_STEPS: usize = 10;
/// The pinned results of the golden CD scene, in one constant: on a deliberate solver change
/// the test prints the new constant, ready to paste (the commit says why).
#[cfg(feature = "cd")]
pub const GOLDEN_CD: GoldenCd = GoldenCd {
    hash: 0xAB6E_55BA_AEBC_C5E6,
    snapshot_fnv: 0xDE95_B889_C7B5_F988,
};

/// Pinned values of the golden CD scene.
#[cfg(feature = "cd")]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GoldenCd {
    /// `CdRef::state_hash` (bed, bodies, contacts and impulses, counters including the step
    /// count, SWEEP draws).
    pub hash: u64,
    /// FNV-1a 64 of the scene's CD snapshot bytes (`cd::snapshot::save`); 0 without the
    /// `snapshot` feature.
    pub snapshot_fnv: u64,
}

#[cfg(feature = "cd")]
fn golden_cd() -> cd_common::HeapCd {
    let def = BedDef {
        width: 8.0,
        theta_c_deg: 30.0,
        seed: 7,
        ..BedDef::default()
    };
    let cd = granbed::CdDef::default();
    let mut h = cd_common::HeapCd::new(&def, &cd, GOLDEN_CD_DISKS, 0);
    h.cd().deposit(GOLDEN_CD_DISKS).unwrap();
    for _ in 0..GOLDEN_CD_EXTRA_STEPS {
        h.cd().step().unwrap();
    }
    h
}

/// FNV-1a 64 of the CD snapshot of `v` (the snapshot length is checked against the format:
/// 580 fixed bytes, 24 per disk, 56 per body, 64 per contact, 8 of checksum).
#[cfg(all(feature = "cd", feature = "snapshot"))]
fn cd_snapshot_fnv(v: &granbed::CdRef<'_>) -> u64 {
    let mut buf = vec![0u8; granbed::cd::snapshot::size(v)];
    let n = granbed::cd::snapshot::save(v, &mut buf).unwrap();
    let (len, contacts) = (v.bed().disks().len(), v.contacts().len());
    assert_eq!(n, 580 + 80 * len + 64 * contacts + 8);
    let mut f: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in &buf[..n] {
        f ^= b as u64;
        f = f.wrapping_mul(0x0000_0100_0000_01b3);
    }
    f
}

#[cfg(all(feature = "cd", not(feature = "snapshot")))]
fn cd_snapshot_fnv(_: &granbed::CdRef<'_>) -> u64 {
    GOLDEN_CD.snapshot_fnv
}

/// The golden CD scene gives the pinned state hash, and its snapshot the pinned bytes (a
/// format change must change `cd::snapshot::layout_hash`, so that old snapshots are refused as
/// `BadSnapshot`, never misread; the bytes follow the state, so a solver change re-pins both).
#[cfg(feature = "cd")]
#[test]
#[cfg_attr(
    miri,
    ignore = "a CD deposition of hundreds of steps; miri_scenes.rs has a tiny one"
)]
fn golden_cd_scene_gives_the_pinned_hash() {
    let h = golden_cd();
    let v = h.view();
    assert_eq!(validate::check_cd(&v), Ok(()));
    assert_eq!(v.bed().state().len(), 8 + GOLDEN_CD_DISKS);
    let got = GoldenCd {
        hash: v.state_hash(),
        snapshot_fnv: cd_snapshot_fnv(&v),
    };
    assert!(
        got == GOLDEN_CD,
        "golden CD scene changed ({} steps); pin only with a documented solver change:\n\
         pub const GOLDEN_CD: GoldenCd = GoldenCd {{ hash: 0x{:016X}, snapshot_fnv: 0x{:016X} }};",
        v.state().counters().steps,
        got.hash,
        got.snapshot_fnv
    );
}
