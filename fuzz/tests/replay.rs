// SPDX-License-Identifier: MIT OR Apache-2.0
//! Replays the saved fuzz inputs on stable, without libFuzzer: every file of `corpus/<target>/`
//! and `regressions/<target>/` through the same property function the fuzz target runs
//! (fuzz/src/lib.rs). A regression input is named after its finding (docs/reliability.md).
//!
//! `cargo test --release --manifest-path fuzz/Cargo.toml`

use std::fs;
use std::path::PathBuf;

fn inputs(dir: &str, target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(dir)
        .join(target);
    let mut v: Vec<(PathBuf, Vec<u8>)> = match fs::read_dir(&d) {
        Ok(rd) => rd
            .map(|e| e.expect("dir entry").path())
            .filter(|p| p.is_file())
            .map(|p| {
                let b = fs::read(&p).expect("read input");
                (p, b)
            })
            .collect(),
        Err(_) => Vec::new(),
    };
    v.sort();
    v
}

fn replay(target: &str, f: fn(&[u8])) {
    let corpus = inputs("corpus", target);
    assert!(
        !corpus.is_empty(),
        "fuzz/corpus/{target} is empty: the seed corpus is committed"
    );
    let regressions = inputs("regressions", target);
    for (p, b) in corpus.iter().chain(&regressions) {
        eprintln!("replay {}", p.display());
        f(b);
    }
    eprintln!(
        "{target}: {} corpus inputs, {} regressions",
        corpus.len(),
        regressions.len()
    );
}

#[test]
fn replay_defs() {
    replay("defs", granbed_fuzz::defs);
}

#[test]
fn replay_sequence() {
    replay("sequence", granbed_fuzz::sequence);
}

#[test]
fn replay_snapshot() {
    replay("snapshot", granbed_fuzz::snapshot);
}

#[test]
fn replay_cd() {
    replay("cd", granbed_fuzz::cd::cd);
}

#[test]
fn replay_cd_abi() {
    replay("cd_abi", granbed_fuzz::cd_abi::cd_abi);
}

/// The empty input and a few fixed ones run every target's setup path.
#[test]
fn trivial_inputs() {
    for b in [&[][..], &[0u8; 64][..], &[0xFFu8; 64][..], b"granbed"] {
        granbed_fuzz::defs(b);
        granbed_fuzz::sequence(b);
        granbed_fuzz::snapshot(b);
        granbed_fuzz::cd::cd(b);
        granbed_fuzz::cd_abi::cd_abi(b);
    }
}

/// Fuzz finding F2: a walled bed with a base row reported h_min = -inf (the arc ends on the
/// walls were treated as interior), hence no density band and rho = NaN.
#[test]
fn f2_walled_bed_envelope_minimum_is_finite() {
    use granbed_ffi::bed::*;
    use granbed_ffi::def::*;
    use granbed_ffi::metrics::*;
    for deposited in [0, 1, 50, 300] {
        let mut d = gb_bed_def_default();
        d.width = 16.0;
        d.lateral = GbLateral::Walls as u32;
        d.seed = 4;
        let (_m, b) = granbed_fuzz::init(&d, 16 + 300).unwrap();
        // Safety: live bed.
        assert_eq!(
            unsafe { gb_bed_deposit(b, deposited) },
            granbed_ffi::status::GbStatus::Ok
        );
        // Safety: GbMetrics is plain numbers; zeroed is a valid value.
        let mut m = unsafe { core::mem::zeroed::<GbMetrics>() };
        // Safety: live bed and locals.
        let s = unsafe { gb_bed_measure(b, &gb_metrics_def_default(), &mut m) };
        assert_eq!(s, granbed_ffi::status::GbStatus::Ok);
        assert!(
            m.h_min.is_finite() && m.h_min >= 0.0,
            "{deposited}: h_min {}",
            m.h_min
        );
        assert!(m.h_min <= m.h_mean && m.h_mean <= m.h_max);
        if deposited == 300 {
            assert_eq!(m.band_valid, 1, "a 300-disk walled bed has a density band");
            assert!(m.rho > 0.3 && m.rho < 0.95, "rho {}", m.rho);
        }
    }
}

/// Fuzz finding F1: an empty floor bed reported h_max = -inf, below h_min = 0.
#[test]
fn f1_empty_floor_bed_h_max_is_the_floor() {
    use granbed_ffi::def::*;
    use granbed_ffi::metrics::*;
    let mut d = gb_bed_def_default();
    d.bottom = GbBottom::Floor as u32;
    let (_m, b) = granbed_fuzz::init(&d, 10).unwrap();
    // Safety: GbMetrics is plain numbers; zeroed is a valid value.
    let mut m = unsafe { core::mem::zeroed::<GbMetrics>() };
    // Safety: live bed and locals.
    let s = unsafe { gb_bed_measure(b, &gb_metrics_def_default(), &mut m) };
    assert_eq!(s, granbed_ffi::status::GbStatus::Ok);
    assert_eq!((m.h_min, m.h_mean, m.h_max), (0.0, 0.0, 0.0));
}

/// Fuzz finding F3: a forged snapshot (checksum put right) whose last disk has r = 1e300 was
/// accepted; every neighbourhood query around that disk then scanned a box of its size, and
/// the invariant check and the metrics hung. Now refused: radii must lie in the definition's
/// range and the base row must be where init puts it.
#[test]
fn f3_forged_snapshot_with_a_huge_radius_is_refused() {
    use granbed_ffi::bed::*;
    use granbed_ffi::def::*;
    use granbed_ffi::snapshot::*;
    use granbed_ffi::status::GbStatus;
    let mut d = gb_bed_def_default();
    d.width = 8.0;
    let (_m, b) = granbed_fuzz::init(&d, 8 + 30).unwrap();
    // Safety: live bed.
    assert_eq!(unsafe { gb_bed_deposit(b, 30) }, GbStatus::Ok);
    let good = granbed_fuzz::save(b);
    let n = good.len();
    let forge = |at: usize, v: f64| {
        let mut s = good.clone();
        s[at..at + 8].copy_from_slice(&v.to_le_bytes());
        granbed_fuzz::fix_checksum(&mut s);
        s
    };
    // The last disk's r, then its x, then a base disk's y, each forged.
    let last_r = n - 8 - 8;
    let first_base = n - 8 - 38 * 24;
    for (at, v) in [
        (last_r, 1e300),
        (last_r, 0.49),
        (last_r, 0.51),
        (last_r - 16, -1e-9),
        (first_base + 8, 1e-3),
        (first_base, 0.25),
    ] {
        let s = forge(at, v);
        let mut need = 77;
        // Safety: live slice and local.
        let r = unsafe { gb_bed_snapshot_restore_size(s.as_ptr().cast(), s.len(), 0, &mut need) };
        assert_eq!((r, need), (GbStatus::BadSnapshot, 77), "forged {v} at {at}");
    }
    // The unforged bytes, checksum recomputed, still restore.
    let mut s = good.clone();
    granbed_fuzz::fix_checksum(&mut s);
    assert_eq!(s, good);
    assert!(granbed_fuzz::restore_fresh(&s, 0).is_some());
}

/// Fuzz finding F4: one more grid word in a bed's header went unnoticed whenever the block's
/// rounding to 8 bytes absorbed it (the header was only checked against itself). The header must
/// now agree with the state's grid exactly; every single-word change is refused.
#[test]
fn f4_header_grid_words_off_by_one_is_refused() {
    use granbed_ffi::bed::*;
    use granbed_ffi::def::*;
    use granbed_ffi::status::GbStatus;
    // The header: magic, kind, format, reserved (u32 each), then bytes, capacity, grid_words.
    const GRID_WORDS_AT: usize = 16 + 2 * core::mem::size_of::<usize>();
    for extra in 0..8 {
        let mut d = gb_bed_def_default();
        d.width = 6.0;
        d.grid_rows = 3 + extra;
        // Odd and even capacities: the block end is 4 mod 8 when capacity + grid words is odd.
        let (mut m, b) = granbed_fuzz::init(&d, 6 + 20 + extra as usize % 2).unwrap();
        let p = m.ptr().cast::<u8>();
        for delta in [1usize, usize::MAX] {
            // Safety: the word lies inside the harness's memory, in the bed's header.
            unsafe {
                let w = p.add(GRID_WORDS_AT).cast::<usize>();
                w.write_unaligned(w.read_unaligned().wrapping_add(delta));
                let mut n = 77;
                assert_eq!(
                    gb_bed_len(b, &mut n),
                    GbStatus::NotInitialized,
                    "rows {}",
                    d.grid_rows
                );
                assert_eq!(gb_bed_deposit(b, 1), GbStatus::NotInitialized);
                w.write_unaligned(w.read_unaligned().wrapping_sub(delta));
                assert_eq!(gb_bed_len(b, &mut n), GbStatus::Ok);
            }
        }
    }
}

/// Runs one input given by `GB_FUZZ_INPUT=<target>:<path>` (debugging aid; no-op without it).
#[test]
fn one_input_from_env() {
    let Ok(spec) = std::env::var("GB_FUZZ_INPUT") else {
        return;
    };
    let (t, p) = spec.split_once(':').expect("<target>:<path>");
    let b = fs::read(p).expect("read input");
    match t {
        "defs" => granbed_fuzz::defs(&b),
        "sequence" => granbed_fuzz::sequence(&b),
        "snapshot" => granbed_fuzz::snapshot(&b),
        "cd" => granbed_fuzz::cd::cd(&b),
        "cd_abi" => granbed_fuzz::cd_abi::cd_abi(&b),
        _ => panic!("unknown target {t}"),
    }
}

/// Fuzz finding F5: width 89.999999999 passed the "whole number of base diameters" check (its
/// tolerance grew with the number of base disks), and the base row then overlapped itself
/// across the periodic seam by more than the overlap tolerance. The tolerance is now half the
/// overlap tolerance of one diameter.
#[test]
fn f5_base_row_never_overlaps_itself_at_the_seam() {
    use granbed_ffi::def::*;
    use granbed_ffi::status::GbStatus;
    for (w, ok) in [
        (89.999_999_999, false),
        (90.000_000_001, false),
        (90.0 * (1.0 - 1e-13), true),
        (90.0, true),
        (3.0 * 0.1 * 10.0, true),
    ] {
        let mut d = gb_bed_def_default();
        d.width = w;
        let mut n = 0;
        // Safety: live locals.
        let s = unsafe { gb_bed_def_base_count(&d, &mut n) };
        if ok {
            assert_eq!(s, GbStatus::Ok, "width {w}");
            // init checks the fresh bed with check_bed.
            let (_m, b) = granbed_fuzz::init(&d, n + 10).unwrap();
            granbed_fuzz::check_live(b, "base row");
        } else {
            assert_eq!(s, GbStatus::WidthNotMultiple, "width {w}");
        }
    }
}

/// Fuzz finding F6: a forged snapshot with a disk at y = 1e91 was accepted, and every top-down
/// column scan then started 2^63 rows up (a hang in deposition and the metrics). Heights are
/// now bounded by what deposition can build: -dmax <= y_i <= (i + 1) dmax.
#[test]
fn f6_forged_snapshot_with_a_sky_high_disk_is_refused() {
    use granbed_ffi::bed::*;
    use granbed_ffi::def::*;
    use granbed_ffi::snapshot::*;
    use granbed_ffi::status::GbStatus;
    let mut d = gb_bed_def_default();
    d.width = 8.0;
    let (_m, b) = granbed_fuzz::init(&d, 8 + 30).unwrap();
    // Safety: live bed.
    assert_eq!(unsafe { gb_bed_deposit(b, 30) }, GbStatus::Ok);
    let good = granbed_fuzz::save(b);
    let last_y = good.len() - 8 - 16;
    for y in [1e91, 1e300, 39.0 * 1.0 + 1e-9, -1.0 - 1e-9] {
        let mut s = good.clone();
        s[last_y..last_y + 8].copy_from_slice(&f64::to_le_bytes(y));
        granbed_fuzz::fix_checksum(&mut s);
        let mut need = 77;
        // Safety: live slice and local.
        let r = unsafe { gb_bed_snapshot_restore_size(s.as_ptr().cast(), s.len(), 0, &mut need) };
        assert_eq!((r, need), (GbStatus::BadSnapshot, 77), "y = {y}");
    }
}

/// Fuzz finding F7: deposited radii of 1e-227 made `gb_bed_measure` take width / d_mean x
/// samples_per_d ~ 1e228 envelope samples (an endless loop). More than 2^22 samples is now
/// refused with GB_STATUS_INVALID_ARGUMENT; the contact list, which does not sample, still works.
/// Since F16 such radii are refused by the definition already (below width / 1e6); the
/// sample limit is checked here on the smallest radii a width-32 bed accepts.
#[test]
fn f7_measure_refuses_an_endless_envelope() {
    use granbed_ffi::bed::*;
    use granbed_ffi::def::*;
    use granbed_ffi::metrics::*;
    use granbed_ffi::status::GbStatus;
    let mut d = gb_bed_def_default();
    d.radius = f64::MIN_POSITIVE;
    d.radius_max = 1e-227;
    let mut bytes = 0;
    // Safety: live locals.
    let r = unsafe { gb_bed_size(&d, 42, &mut bytes) };
    assert_eq!(r, GbStatus::InvalidRadius);
    d.radius = 32.0 / 1e6;
    d.radius_max = 2.0 * d.radius;
    let (_m, b) = granbed_fuzz::init(&d, 32 + 10).unwrap();
    // Safety: live bed and locals throughout.
    unsafe {
        assert_eq!(gb_bed_deposit(b, 10), GbStatus::Ok);
        let mut m = core::mem::zeroed::<GbMetrics>();
        let s = gb_bed_measure(b, &gb_metrics_def_default(), &mut m);
        assert_eq!(s, GbStatus::InvalidArgument);
        let mut n = 0;
        assert_eq!(
            gb_bed_contacts(
                b,
                &gb_metrics_def_default(),
                core::ptr::null_mut(),
                0,
                &mut n
            ),
            GbStatus::Ok
        );
        // The default bed with an absurd samples_per_d is refused too, a sane one measured.
        let (_m2, b2) = granbed_fuzz::init(&gb_bed_def_default(), 32 + 10).unwrap();
        let mut md = gb_metrics_def_default();
        md.samples_per_d = u32::MAX;
        assert_eq!(gb_bed_measure(b2, &md, &mut m), GbStatus::InvalidArgument);
        md.samples_per_d = 1 << 17; // 32 diameters x 2^17 = 2^22 samples: the limit
        assert_eq!(gb_bed_measure(b2, &md, &mut m), GbStatus::Ok);
    }
}

/// Fuzz finding F8: forged counters of u64::MAX were accepted, and the next sum of them (in
/// `check_bed`, or in deposition's counter update) overflowed: a panic, so an abort, in builds
/// with overflow checks. Counters must now add up to the deposited disks, with `rolled` at most
/// that, and `check_bed` sums with checked arithmetic.
#[test]
fn f8_forged_counters_are_refused() {
    use granbed_ffi::bed::*;
    use granbed_ffi::def::*;
    use granbed_ffi::snapshot::*;
    use granbed_ffi::status::GbStatus;
    let mut d = gb_bed_def_default();
    d.width = 8.0;
    let (_m, b) = granbed_fuzz::init(&d, 8 + 30).unwrap();
    // Safety: live bed.
    assert_eq!(unsafe { gb_bed_deposit(b, 30) }, GbStatus::Ok);
    let good = granbed_fuzz::save(b);
    // Counters follow the header (32 bytes), the definition (40 + 8 + 12), the layout and
    // counts (12 + 12) and the draw counts (24): stuck_first, stuck_after_fall, stuck_second,
    // local_min, floor, rolled, fell_off, event_cap.
    const COUNTERS: usize = 32 + 60 + 24 + 24;
    let field = |s: &[u8], k: usize| {
        u64::from_le_bytes(
            s[COUNTERS + 8 * k..COUNTERS + 8 * k + 8]
                .try_into()
                .unwrap(),
        )
    };
    let forge = |edits: &[(usize, u64)]| {
        let mut s = good.clone();
        for &(k, v) in edits {
            s[COUNTERS + 8 * k..COUNTERS + 8 * k + 8].copy_from_slice(&v.to_le_bytes());
        }
        granbed_fuzz::fix_checksum(&mut s);
        let mut need = 77;
        // Safety: live slice and local.
        let r = unsafe { gb_bed_snapshot_restore_size(s.as_ptr().cast(), s.len(), 0, &mut need) };
        (r, s)
    };
    let total: u64 = [0, 1, 2, 3, 4, 7].iter().map(|&k| field(&good, k)).sum();
    assert_eq!(total, 30, "the counters of the saved bed add up");
    for edits in [
        vec![(0, u64::MAX)],
        vec![(0, u64::MAX), (1, 1 + field(&good, 1))],
        vec![(4, field(&good, 4) + 1)],
        vec![(5, 31)],
        vec![(6, u64::MAX)],
    ] {
        assert_eq!(forge(&edits).0, GbStatus::BadSnapshot, "{edits:?}");
    }
    // Consistent counters (one disk moved from stuck_first to floor) are a possible bed.
    let moved = [(0, field(&good, 0) - 1), (4, field(&good, 4) + 1)];
    let (r, s) = forge(&moved);
    assert_eq!(r, GbStatus::Ok);
    let (_m2, rb) = granbed_fuzz::restore_fresh(&s, 0).unwrap();
    granbed_fuzz::check_live(rb, "moved counter");
}

/// Fuzz finding F9: at the tangent point of two touching base disks the envelope was -inf when
/// rounding made the point miss both disks by an ulp (base radius 0.05, 0.1, ...), so h_min was
/// -inf and the bed had no density band. Disk edges now count with a rounding slack.
#[test]
fn f9_envelope_at_tangent_points_is_finite() {
    use granbed_ffi::def::*;
    use granbed_ffi::metrics::*;
    use granbed_ffi::status::GbStatus;
    let mut failures = Vec::new();
    for rb in [0.05, 0.1, 0.15, 0.3, 0.35, 0.45, 0.5, 0.7] {
        for n in [5usize, 8, 13, 32, 57, 100] {
            let mut d = gb_bed_def_default();
            d.base_radius = rb;
            d.width = 2.0 * rb * n as f64;
            d.radius = 0.05;
            d.radius_max = 0.05;
            let mut base = 0;
            // Safety: live locals.
            if unsafe { gb_bed_def_base_count(&d, &mut base) } != GbStatus::Ok {
                continue;
            }
            let (_m, b) = granbed_fuzz::init(&d, base + 1).unwrap();
            // Safety: GbMetrics is plain numbers; zeroed is a valid value. Live bed and locals.
            let m = unsafe {
                let mut m = core::mem::zeroed::<GbMetrics>();
                assert_eq!(
                    gb_bed_measure(b, &gb_metrics_def_default(), &mut m),
                    GbStatus::Ok
                );
                m
            };
            if !(m.h_min.is_finite() && m.h_min <= m.h_mean && m.h_mean <= m.h_max) {
                failures.push((rb, n, m.h_min, m.h_mean));
            }
        }
    }
    assert!(failures.is_empty(), "base row envelopes: {failures:?}");
}

/// The storage of one CD bed for the finding tests on the kernel API (the `cd` target's
/// `Store`): the bed of `def` (capacity `cap`, contact capacity 3 cap + 64), `ca` disks
/// deposited by the CA model, made a CD bed of `cd`.
fn cd_scene(
    def: &kernel::BedDef,
    cd: &kernel::CdDef,
    cap: usize,
    ca: usize,
) -> Result<granbed_fuzz::cd::Store, kernel::Error> {
    let layout = kernel::CdLayout::for_def(def, cd, cap, 3 * cap + 64)?;
    granbed_fuzz::cd::Store::new(def, cd, &layout, ca)
}

/// Fuzz finding F10 (`cd` target, 4-minute run): `CdMut::add_disk` accepted any radius in
/// (0, r_max]; a disk of radius 7e-299 has a mass r² that rounds to 0, an infinite inverse
/// mass, and the next step made every position NaN (caught by the step's `validate::check_cd`
/// as `Invariant(NonFinite)`). A bed definition with radii of 1e-200, which `BedDef` allows,
/// did the same through CD deposition. Now `add_disk` takes radii in the bed's range only (and
/// heights within `cd::state::height_bound`), and `CdDef::validate` refuses beds whose masses
/// and inverse inertias are not normal numbers.
#[test]
fn f10_cd_disks_have_finite_masses() {
    use kernel::{BedDef, CdDef, Error};
    let def = BedDef {
        width: 3.0,
        theta_c_deg: 90.0,
        seed: 20,
        ..BedDef::default()
    };
    let cd = CdDef {
        alert_margin: 1.0,
        ..CdDef::default()
    };
    let mut scene = cd_scene(&def, &cd, def.base_count() + 8, 0).unwrap();
    let mut c = scene.cd();
    c.release().unwrap();
    for (y, r) in [
        (1.0, 6.880_540_782_103_386e-299),
        (1.0, 0.499),
        (1e91, 0.5),
        (-1e9, 0.5),
    ] {
        assert_eq!(
            c.add_disk(0.0, y, r, false),
            Err(Error::InvalidArgument),
            "y {y} r {r}"
        );
    }
    // The smallest radius of the range, and a disk dropped from high up, are fine.
    c.add_disk(1.5, 5.0, 0.5, false).unwrap();
    c.add_disk(0.5, 300.0, 0.5, false).unwrap();
    for _ in 0..20 {
        c.step().unwrap();
    }
    let v = c.as_ref();
    assert!(
        v.bed()
            .disks()
            .iter()
            .all(|d| d.x.is_finite() && d.y.is_finite())
    );
    assert_eq!(kernel::validate::check_cd(&v), Ok(()));
    // Beds whose disks have no finite mass are refused as CD beds. Since F16 the bed
    // definition refuses such radii itself (a width of 1e200 radii cannot be resolved), and
    // the CD definition with it; a density whose masses underflow is refused by the CD
    // definition's own mass check.
    for r in [1e-200, 1e-160] {
        let tiny = BedDef {
            radius: r,
            radius_max: r,
            ..BedDef::default()
        };
        assert_eq!(tiny.validate(), Err(Error::InvalidRadius));
        assert_eq!(
            CdDef::default().validate(&tiny),
            Err(Error::InvalidRadius),
            "r {r}"
        );
    }
    let light = CdDef {
        density: 1e-320,
        ..CdDef::default()
    };
    assert_eq!(
        light.validate(&BedDef::default()),
        Err(Error::InvalidArgument)
    );
}

/// Fuzz finding F11 (`cd` target, second run): `SolverDef::relaxation` accepted any ω in
/// (0, 2); with ω = 1.4e-309 every impulse stayed at its old value (zero), disks fell into each
/// other by half a diameter in one step, and the step's `validate::check_cd` reported
/// `Invariant(Overlap)`. ω below `cd::def::RELAXATION_MIN` = 0.1 is now `InvalidArgument`; at
/// 0.1 the same scene deposits with every step's invariants holding.
#[test]
fn f11_vanishing_relaxation_is_refused() {
    use kernel::cd::def::RELAXATION_MIN;
    use kernel::{BedDef, CdDef, CdLayout, Error};
    let def = BedDef {
        width: 3.0,
        radius: 0.35,
        radius_max: 0.6,
        theta_c_deg: 76.5,
        seed: 166,
        ..BedDef::default()
    };
    let mut cd = CdDef {
        gravity: 0.5,
        ..CdDef::default()
    };
    cd.solver.max_sweeps = 300;
    cd.solver.relaxation = 1.390_692_381_579_297e-309;
    let cap = def.base_count() + 8;
    assert_eq!(
        CdLayout::for_def(&def, &cd, cap, 3 * cap + 64),
        Err(Error::InvalidArgument)
    );
    cd.solver.relaxation = RELAXATION_MIN;
    let mut scene = cd_scene(&def, &cd, cap, 1).unwrap();
    let mut c = scene.cd();
    // Every step checks its invariants (the fuzz crate builds the kernel with `validate`).
    c.deposit(4).unwrap();
    assert_eq!(kernel::validate::check_cd(&c.as_ref()), Ok(()));
}

/// Fuzz finding F12 (`cd` target, fourth run), **fixed**: a valid but far-from-paper definition
/// (diameter 18.5 m, Δt = 0.3 s, so g Δt = 100 v_max and one step can move two disks 0.49 d
/// into each other) with theta_c = 0 gave unconverged (stalled) steps whose overlap exceeded
/// `validate::CD_OVERLAP_TOL`; the push-out (0.1 v_max) could not recover it, and `check_cd`
/// reported `Invariant(Overlap)`. Fixed by the position projection (`CdDef::projection`,
/// docs/cd.md §3 step 6), which removes every overlap at the end of the step whatever the
/// velocity solve did. Input: `fuzz/known/cd/` (not replayed with the corpus).
#[test]
fn f12_coarse_step_overlap_is_fixed() {
    let p = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("known/cd/f12-large-step-overlap");
    granbed_fuzz::cd::cd(&fs::read(p).expect("input"));
}

/// Fuzz finding F19 (`cd` target, session 4, a random-seed run, 1 621 executions), **fixed**:
/// the harness placed a disk with `add_disk` half a diameter into two base disks (the kernel
/// does not check overlaps there, so that hand-built scenes can start overlapped); the next
/// step's position projection removed the overlap in one step, moving disks by far more than
/// the per-step travel θ h (v_max + g h) for which the contact list is complete, and
/// `check_cd` reported `Invariant(Contacts)`: a disk so moved could have been pushed into a
/// pair that was never tested. Fixed (session 6) by the projection's travel budget
/// (`kernel/src/cd/step.rs`, `project`): no disk ends a step farther than that travel from
/// its predicted position, and a deep overlap goes out over several steps. While it is deeper
/// than `validate::CD_OVERLAP_TOL` the validated step reports `Invariant(Overlap)` (the scene
/// was placed invalid), never `Invariant(Contacts)`; then every invariant holds. Input:
/// `fuzz/regressions/cd/f19-projection-move-beyond-contact-margin`.
#[test]
fn f19_deep_placed_overlap_keeps_the_contact_list_consistent() {
    use kernel::{BedDef, CdDef, Error, Invariant};
    // The scene of the saved input, without the harness: the default width-8 bed of seed 7,
    // one CA disk, d = 1 cm, and a disk placed at (0, 0), half a diameter into base disks 0
    // and 7.
    let def = BedDef {
        width: 8.0,
        seed: 7,
        ..BedDef::default()
    };
    let cd = CdDef {
        diameter_m: 0.01,
        ..CdDef::default()
    };
    let mut scene = cd_scene(&def, &cd, def.base_count() + 4, 1).unwrap();
    let mut c = scene.cd();
    c.add_disk(0.0, 0.0, 0.5, false).unwrap();
    let mut deep = 0;
    for k in 0..60 {
        let r = c.step();
        let pen = c.as_ref().state().last_step().penetration_max;
        match r {
            Ok(_) => assert_eq!(kernel::validate::check_cd(&c.as_ref()), Ok(()), "step {k}"),
            Err(Error::Invariant(Invariant::Overlap)) => {
                // Only in the first steps, while the placed overlap goes out.
                assert_eq!(deep, k, "step {k}: an overlap came back ({pen})");
                deep += 1;
            }
            Err(e) => panic!("step {k}: {e:?} (overlap {pen})"),
        }
    }
    // At most 0.095 d of travel per disk and step here, and the disk, wedged level between
    // two base disks, has nowhere to go along the two centre lines: it slips out below the
    // base row after about twenty steps (the unbounded projection had moved it half a
    // diameter in the first step). The last third of the run is clean.
    assert!(
        (1..40).contains(&deep),
        "{deep} steps beyond the overlap tolerance"
    );
}

/// Fuzz finding F13 (`cd_abi` target, second run, 1 865 executions), **fixed**: a valid
/// definition with `max_sweeps = 1` (`SolverDef::validate` takes any count from 1) relaxing a
/// 24-disk CA packing (walls, floor, radii 0.35-0.6, theta_c 25, seed 59) left overlaps beyond
/// `validate::CD_OVERLAP_TOL` after 59 steps (`Invariant(Overlap)`, `GB_STATUS_INVARIANT`
/// through the C ABI); two sweeps reached 0.15 d, ten 0.010 d, the default 3000 0.0067 d.
/// Fixed by the position projection (`CdDef::projection`), which removes the overlaps a short
/// velocity solve leaves. The `cd_abi` target still steps with at least `MIN_SWEEPS` = 10 (not
/// needed any more; kept so that its corpus stays meaningful). Input: `fuzz/known/cd_abi/`.
#[test]
fn f13_single_sweep_overlap_is_fixed() {
    assert_eq!(f13_relax(1), Ok(()), "max_sweeps = 1");
}

/// The F13 scene relaxed with `max_sweeps` sweeps per step: `Ok` or the error, and the largest
/// overlap of the run (diameters).
fn f13_relax(max_sweeps: u32) -> Result<(), kernel::Error> {
    use kernel::{BedDef, Bottom, CdDef, Lateral};
    let def = BedDef {
        width: 8.0,
        radius: 0.35,
        radius_max: 0.6,
        theta_c_deg: 25.0,
        seed: 59,
        lateral: Lateral::Walls,
        bottom: Bottom::Floor,
        ..BedDef::default()
    };
    let mut cd = CdDef::default();
    cd.solver.max_sweeps = max_sweeps;
    cd.solver.krylov = 100;
    cd.solver.cold_max_sweeps = 2000;
    cd.settle.max_steps = 200;
    cd.settle.relax_max_steps = 200;
    let cap = 24;
    let mut scene = cd_scene(&def, &cd, cap, cap)?;
    let mut c = scene.cd();
    let s = c.relax(&mut [])?;
    eprintln!(
        "max_sweeps {max_sweeps}: penetration_max {}",
        s.run.penetration_max
    );
    assert!(
        s.run.penetration_max < kernel::validate::CD_OVERLAP_TOL,
        "max_sweeps {max_sweeps}: {}",
        s.run.penetration_max
    );
    Ok(())
}

/// The F13 bound: from `MIN_SWEEPS` sweeps up the F13 scene relaxes within the tolerance.
#[test]
fn f13_bound_min_sweeps_relaxes_within_tolerance() {
    for n in [granbed_fuzz::cd_abi::MIN_SWEEPS, 30, 3000] {
        assert_eq!(f13_relax(n), Ok(()), "max_sweeps = {n}");
    }
}
