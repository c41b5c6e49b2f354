// SPDX-License-Identifier: MIT OR Apache-2.0
//! The properties behind granbed's fuzz targets, over the C ABI (called as the Rust
//! `extern "C"` functions of `ffi/src`, compiled here as an rlib: see `ffi-rlib/Cargo.toml`).
//!
//! Every target turns its bytes into calls with a small deterministic reader (an exhausted input
//! reads as zeros, so every input ends) and checks, after every call:
//! - the status is one the call documents, and never `GB_STATUS_INVARIANT` (the kernel is built
//!   with `validate`, so a deposition that breaks an invariant says so) or `GB_STATUS_PANIC`;
//! - a failed call wrote no output (sentinels) and left the bed as it was (state hash);
//! - a live bed passes the kernel's whole-bed check (`validate::check_bed`: finite, in the
//!   domain, no overlap beyond 1e-9 of the radii sum, grid and counters consistent) after every
//!   call that changed it;
//! - snapshots restore to the same hash, and continuing after a restore gives the hash of the
//!   uninterrupted run.
//!
//! A crash (panic, abort, sanitizer report) or a timeout is a finding. `tests/replay.rs` runs the
//! same functions over `corpus/` and `regressions/` on stable, without libFuzzer.
//!
//! Contact dynamics: the [`cd`] target drives the kernel's CD API directly (`cd.rs`), the
//! [`cd_abi`] target the CD C ABI, CD snapshots included (`cd_abi.rs`).

// The helpers take `GbBed*` values the harness itself got from `gb_bed_init` or a restore, over
// memory it owns (`Mem`), exactly as a C caller would; marking each `unsafe` would only move the
// same promise one level up.
#![allow(clippy::not_unsafe_ptr_arg_deref)]

pub mod cd;
pub mod cd_abi;

use core::ffi::c_void;
use core::ptr::{null, null_mut};
use granbed_ffi::bed::*;
use granbed_ffi::def::*;
use granbed_ffi::metrics::*;
use granbed_ffi::snapshot::*;
use granbed_ffi::status::GbStatus;

/// Largest bed a target places (bytes); bigger ones are only sized.
const MAX_BED_BYTES: usize = 4 << 20;
/// Most disks a single deposit call asks for.
const MAX_DEPOSIT: usize = 400;
/// Fill pattern of fresh memory and output sentinels.
const PATTERN: u64 = 0xA5A5_A5A5_A5A5_A5A5;

/// A byte reader that yields zeros once the input is exhausted.
pub struct Input<'a> {
    data: &'a [u8],
    at: usize,
}

impl<'a> Input<'a> {
    /// Reads `data` from its start.
    pub fn new(data: &'a [u8]) -> Self {
        Input { data, at: 0 }
    }
    /// `true` while unread bytes remain.
    pub fn more(&self) -> bool {
        self.at < self.data.len()
    }
    /// The next byte (0 past the end).
    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }
    /// Little-endian u16.
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }
    /// Little-endian u32.
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    /// Little-endian u64.
    pub fn u64(&mut self) -> u64 {
        let mut b = [0u8; 8];
        for x in &mut b {
            *x = self.u8();
        }
        u64::from_le_bytes(b)
    }
    /// A double, biased towards the values that break code: 0, -0, NaN, infinities, subnormals,
    /// huge, negative, the edges of the documented ranges; else any bit pattern or a small
    /// multiple of 1/4.
    pub fn f64(&mut self) -> f64 {
        const SPECIAL: [f64; 32] = [
            0.0,
            -0.0,
            0.5,
            1.0,
            0.25,
            0.3,
            0.7,
            2.0,
            32.0,
            16.0,
            90.0,
            35.0,
            45.0,
            1e-300,
            1e300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.5,
            -1.0,
            1e7,
            1e8,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            89.999_999_999,
            1e-9,
            0.1,
            100.0,
            3.0,
            4.0,
            0.05,
        ];
        let t = self.u8();
        match t {
            0..32 => SPECIAL[t as usize],
            32..64 => f64::from_bits(self.u64()),
            _ => (t - 64) as f64 * 0.25,
        }
    }
}

/// Bed memory: `u64` words (8-aligned, `gb_bed_align()`), filled with [`PATTERN`].
pub struct Mem(Vec<u64>);

impl Mem {
    /// At least `bytes` bytes.
    pub fn new(bytes: usize) -> Mem {
        Mem(vec![PATTERN; bytes.div_ceil(8).max(1)])
    }
    /// The start of the memory.
    pub fn ptr(&mut self) -> *mut c_void {
        self.0.as_mut_ptr().cast()
    }
    /// Length in bytes.
    pub fn len(&self) -> usize {
        self.0.len() * 8
    }
    /// `true` for zero length (never: at least one word).
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    /// `true` while every word still holds the fill pattern.
    pub fn untouched(&self) -> bool {
        self.0.iter().all(|&w| w == PATTERN)
    }
}

/// Fails the run unless `s` is one of `allowed` (never `Invariant` or `Panic`).
#[track_caller]
pub fn expect(s: GbStatus, allowed: &[GbStatus], what: &str) {
    assert!(
        s != GbStatus::Invariant && s != GbStatus::Panic,
        "{what}: {s:?} (an invariant broke: a granbed bug)"
    );
    assert!(allowed.contains(&s), "{what}: {s:?}, allowed {allowed:?}");
}

/// State hash of a live bed.
#[track_caller]
pub fn hash(b: *const GbBed) -> u64 {
    let mut h = 0;
    // Safety: `b` is a live bed the caller owns; `h` is a live local.
    let s = unsafe { gb_bed_state_hash(b, &mut h) };
    assert_eq!(s, GbStatus::Ok, "hash of a live bed");
    h
}

/// Disk count of a live bed.
#[track_caller]
pub fn len(b: *const GbBed) -> usize {
    let mut n = 0;
    // Safety: as in `hash`.
    let s = unsafe { gb_bed_len(b, &mut n) };
    assert_eq!(s, GbStatus::Ok, "len of a live bed");
    n
}

/// The kernel's whole-bed check, plus what the readers report: disk count, finite disks,
/// counters adding up.
#[track_caller]
pub fn check_live(b: *const GbBed, what: &str) {
    // Safety: `b` is a live bed the caller owns.
    if let Err(e) = unsafe { granbed_ffi::fuzzing::check_bed(b) } {
        panic!("{what}: check_bed failed: {e:?}");
    }
    let n = len(b);
    let mut disks = vec![GbDisk::default(); n];
    let mut got = 0;
    // Safety: `disks` holds `n` disks; `got` is a live local.
    let s = unsafe { gb_bed_disks(b, disks.as_mut_ptr(), n, &mut got) };
    assert_eq!((s, got), (GbStatus::Ok, n), "{what}: gb_bed_disks");
    for d in &disks {
        assert!(
            d.x.is_finite() && d.y.is_finite() && d.r.is_finite() && d.r > 0.0,
            "{what}: disk {d:?}"
        );
    }
    let (mut base, mut c) = (0, GbCounters::default());
    // Safety: live bed, live locals.
    unsafe {
        assert_eq!(gb_bed_base_count(b, &mut base), GbStatus::Ok);
        assert_eq!(gb_bed_counters(b, &mut c), GbStatus::Ok);
    }
    let finals = c.stuck_first + c.stuck_after_fall + c.stuck_second + c.local_min + c.floor;
    assert_eq!(
        finals + c.event_cap,
        (n - base) as u64,
        "{what}: counters {c:?}"
    );
}

/// A bed definition from the input: each field the default or a fuzzed value, enums and cookie
/// mostly valid.
pub fn bed_def(inp: &mut Input<'_>) -> GbBedDef {
    let mut d = gb_bed_def_default();
    let mask = inp.u16();
    if mask & 1 != 0 {
        d.width = inp.f64();
    }
    if mask & 2 != 0 {
        d.radius = inp.f64();
    }
    if mask & 4 != 0 {
        d.radius_max = inp.f64();
    }
    if mask & 8 != 0 {
        d.base_radius = inp.f64();
    }
    if mask & 16 != 0 {
        d.theta_c_deg = inp.f64();
    }
    if mask & 32 != 0 {
        d.seed = inp.u64();
    }
    if mask & 64 != 0 {
        d.grid_rows = if inp.u8() & 1 == 0 {
            inp.u8() as u32
        } else {
            inp.u32()
        };
    }
    if mask & 128 != 0 {
        d.lateral = if inp.u8() & 1 == 0 {
            (inp.u8() & 1) as u32
        } else {
            inp.u32()
        };
    }
    if mask & 256 != 0 {
        d.bottom = if inp.u8() & 1 == 0 {
            (inp.u8() & 1) as u32
        } else {
            inp.u32()
        };
    }
    if mask & 512 != 0 {
        d.cookie = inp.u32();
    }
    d
}

/// Metric options from the input, mostly valid.
pub fn metrics_def(inp: &mut Input<'_>) -> GbMetricsDef {
    let mut d = gb_metrics_def_default();
    let mask = inp.u8();
    if mask & 1 != 0 {
        d.contact_tol = inp.f64();
    }
    if mask & 2 != 0 {
        d.samples_per_d = inp.u8() as u32;
    }
    if mask & 4 != 0 {
        d.band = inp.u32() % 3;
    }
    if mask & 8 != 0 {
        d.cookie = inp.u32();
    }
    if mask & 16 != 0 {
        d.reserved = inp.u8() as u32;
    }
    d
}

/// Statuses a definition can be refused with.
const DEF_ERRORS: &[GbStatus] = &[
    GbStatus::UninitializedDef,
    GbStatus::InvalidEnum,
    GbStatus::NonFinite,
    GbStatus::ThetaOutOfRange,
    GbStatus::InvalidRadius,
    GbStatus::WidthTooSmall,
    GbStatus::WidthNotMultiple,
    GbStatus::InvalidArgument,
];

fn with_ok(errs: &[GbStatus]) -> Vec<GbStatus> {
    let mut v = vec![GbStatus::Ok];
    v.extend_from_slice(errs);
    v
}

/// Every reader and the metrics on a live bed; failures must leave the outputs and the bed as
/// they were.
pub fn read_all(b: *const GbBed, mdef: &GbMetricsDef, what: &str) {
    let h0 = hash(b);
    let n = len(b);
    let mdef_errors = [
        GbStatus::UninitializedDef,
        GbStatus::InvalidEnum,
        GbStatus::NonFinite,
        GbStatus::InvalidArgument,
    ];
    // Safety: every pointer below is a live local or a Vec of the stated length; `b` is live.
    unsafe {
        let mut m = core::mem::MaybeUninit::<GbMetrics>::zeroed().assume_init();
        m.deposited = 0xDEAD;
        let s = gb_bed_measure(b, mdef, &mut m);
        expect(s, &with_ok(&mdef_errors), &format!("{what}: measure"));
        if s == GbStatus::Ok {
            let mut c = GbCounters::default();
            assert_eq!(gb_bed_counters(b, &mut c), GbStatus::Ok);
            assert_eq!(m.counters, c, "{what}: metrics counters");
            let mut base = 0;
            assert_eq!(gb_bed_base_count(b, &mut base), GbStatus::Ok);
            assert_eq!(m.deposited, (n - base) as u64, "{what}: deposited");
            for v in [m.h_min, m.h_mean, m.h_max, m.anisotropy] {
                assert!(v.is_finite(), "{what}: metrics {m:?}");
            }
            // The fabric's direction is undefined (NaN) without contacts.
            if m.contacts > 0 {
                assert!(
                    (0.0..=90.0).contains(&m.theta_f_deg),
                    "{what}: theta_f {m:?}"
                );
            }
            assert!(m.fabric.iter().all(|v| v.is_finite()), "{what}: fabric");
            assert!(
                m.h_min <= m.h_mean && m.h_mean <= m.h_max,
                "{what}: envelope {} {} {}",
                m.h_min,
                m.h_mean,
                m.h_max
            );
            if m.band_valid == 1 {
                assert!(m.rho.is_finite() && m.rho >= 0.0, "{what}: rho {}", m.rho);
            }
            // The contact list and the histogram agree with the metrics.
            let mut count = usize::MAX;
            assert_eq!(
                gb_bed_contacts(b, mdef, null_mut(), 0, &mut count),
                GbStatus::Ok
            );
            assert_eq!(count as u64, m.contacts, "{what}: contact count");
            let mut list = vec![GbContact::default(); count];
            let mut got = 0;
            if count > 0 {
                assert_eq!(
                    gb_bed_contacts(b, mdef, list.as_mut_ptr(), count - 1, &mut got),
                    GbStatus::BufferTooSmall
                );
                assert_eq!(got, 0, "{what}: output written on failure");
            }
            assert_eq!(
                gb_bed_contacts(b, mdef, list.as_mut_ptr(), count, &mut got),
                GbStatus::Ok
            );
            assert_eq!(got, count);
            for c in &list {
                assert!(
                    c.nx.is_finite() && c.ny >= 0.0 && (c.i as usize) < n && (c.j as usize) < n,
                    "{what}: contact {c:?}"
                );
            }
            let mut bins = [0u64; 7];
            let mut total = 0;
            assert_eq!(
                gb_bed_angle_histogram(b, mdef, bins.as_mut_ptr(), bins.len(), &mut total),
                GbStatus::Ok
            );
            assert_eq!(total, m.contacts);
            assert_eq!(bins.iter().sum::<u64>(), total, "{what}: histogram");
        } else {
            assert_eq!(m.deposited, 0xDEAD, "{what}: metrics written on failure");
            let mut count = 77;
            let s2 = gb_bed_contacts(b, mdef, null_mut(), 0, &mut count);
            // The contact list does not sample the envelope, so only measure refuses a bed
            // that would need more than MAX_ENVELOPE_SAMPLES samples.
            if !(s == GbStatus::InvalidArgument && s2 == GbStatus::Ok) {
                assert_eq!(s2, s, "{what}: contacts and measure refuse alike");
                assert_eq!(count, 77);
            }
        }
        // Disks: too small a buffer writes nothing.
        if n > 0 {
            let mut d = vec![
                GbDisk {
                    x: 7.0,
                    y: 7.0,
                    r: 7.0
                };
                n - 1
            ];
            let mut got = 77;
            assert_eq!(
                gb_bed_disks(b, d.as_mut_ptr(), n - 1, &mut got),
                GbStatus::BufferTooSmall
            );
            assert!(got == 77 && d.iter().all(|x| x.x == 7.0), "{what}: disks");
        }
    }
    assert_eq!(hash(b), h0, "{what}: a reader changed the bed");
}

/// Saves a snapshot of a live bed (checked: size, length, bed unchanged, too small refused).
pub fn save(b: *const GbBed) -> Vec<u8> {
    let h0 = hash(b);
    let mut n = 0;
    // Safety: live bed and locals; `buf` holds the lengths passed.
    unsafe {
        assert_eq!(gb_bed_snapshot_size(b, &mut n), GbStatus::Ok);
        let mut buf = vec![0xEEu8; n + 1];
        let mut w = 77;
        assert_eq!(
            gb_bed_snapshot_save(b, buf.as_mut_ptr().cast(), n - 1, &mut w),
            GbStatus::BufferTooSmall
        );
        assert!(
            w == 77 && buf.iter().all(|&x| x == 0xEE),
            "save wrote on failure"
        );
        assert_eq!(
            gb_bed_snapshot_save(b, buf.as_mut_ptr().cast(), n + 1, &mut w),
            GbStatus::Ok
        );
        assert_eq!(w, n);
        assert_eq!(buf[n], 0xEE, "save wrote past its length");
        buf.truncate(n);
        assert_eq!(hash(b), h0, "save changed the bed");
        buf
    }
}

/// Statuses a restore may return for arbitrary bytes and capacity.
const RESTORE_ERRORS: &[GbStatus] = &[
    GbStatus::BadSnapshot,
    GbStatus::CapacityExceeded,
    GbStatus::InvalidArgument,
    GbStatus::BufferTooSmall,
];

/// Restores `bytes` with `capacity` into fresh memory; on failure checks that nothing was
/// written and that the size query failed alike. Returns the memory and the bed on success.
pub fn restore_fresh(bytes: &[u8], capacity: usize) -> Option<(Mem, *mut GbBed)> {
    let mut need = 0usize;
    // Safety: `bytes` is a live slice; `need` a live local.
    let s = unsafe {
        gb_bed_snapshot_restore_size(bytes.as_ptr().cast(), bytes.len(), capacity, &mut need)
    };
    expect(s, &with_ok(RESTORE_ERRORS), "restore_size");
    if s != GbStatus::Ok {
        // The restore itself refuses alike, into memory it must not touch.
        let mut m = Mem::new(4096);
        let mut out = null_mut();
        // Safety: `m` holds `m.len()` bytes; `out` is a live local.
        let r = unsafe {
            gb_bed_snapshot_restore(
                m.ptr(),
                m.len(),
                bytes.as_ptr().cast(),
                bytes.len(),
                capacity,
                &mut out,
            )
        };
        assert_eq!(r, s, "restore and restore_size refuse alike");
        assert!(m.untouched() && out.is_null(), "restore wrote on failure");
        return None;
    }
    if need > MAX_BED_BYTES {
        return None;
    }
    let mut m = Mem::new(need);
    let mut out = null_mut();
    // Too small by one word: refused, untouched.
    // Safety: `m` holds at least `need` bytes; `out` is a live local.
    unsafe {
        let r = gb_bed_snapshot_restore(
            m.ptr(),
            need - 8,
            bytes.as_ptr().cast(),
            bytes.len(),
            capacity,
            &mut out,
        );
        assert_eq!(r, GbStatus::BufferTooSmall);
        assert!(m.untouched() && out.is_null());
        let r = gb_bed_snapshot_restore(
            m.ptr(),
            need,
            bytes.as_ptr().cast(),
            bytes.len(),
            capacity,
            &mut out,
        );
        assert_eq!(r, GbStatus::Ok, "restore after restore_size said OK");
    }
    assert_eq!(out.cast::<c_void>(), m.ptr());
    Some((m, out))
}

/// Places a bed made from `def` with `capacity`; `None` when refused (checked: nothing written)
/// or too big to place here.
pub fn init(def: &GbBedDef, capacity: usize) -> Option<(Mem, *mut GbBed)> {
    let mut bytes = 77usize;
    // Safety: live locals.
    let s = unsafe { gb_bed_size(def, capacity, &mut bytes) };
    expect(s, &with_ok(DEF_ERRORS), "gb_bed_size");
    let mut base = 77usize;
    // Safety: live locals.
    let sb = unsafe { gb_bed_def_base_count(def, &mut base) };
    expect(sb, &with_ok(DEF_ERRORS), "gb_bed_def_base_count");
    if s != GbStatus::Ok {
        assert_eq!(bytes, 77, "gb_bed_size wrote on failure");
        // init refuses alike, into memory it must not touch.
        let mut m = Mem::new(1024);
        let mut out = null_mut();
        // Safety: `m` holds `m.len()` bytes.
        let r = unsafe { gb_bed_init(m.ptr(), m.len(), def, capacity, &mut out) };
        assert_eq!(r, s, "init and size refuse alike");
        assert!(m.untouched() && out.is_null(), "init wrote on failure");
        return None;
    }
    assert_eq!(sb, GbStatus::Ok, "size OK but base count refused");
    assert!(bytes.is_multiple_of(gb_bed_align()));
    if bytes > MAX_BED_BYTES {
        return None;
    }
    let mut m = Mem::new(bytes);
    let mut out = null_mut();
    // Safety: `m` holds `bytes` bytes.
    unsafe {
        let r = gb_bed_init(m.ptr(), bytes - 8, def, capacity, &mut out);
        assert_eq!(r, GbStatus::BufferTooSmall);
        assert!(m.untouched() && out.is_null());
        let r = gb_bed_init(m.ptr(), bytes, def, capacity, &mut out);
        assert_eq!(r, GbStatus::Ok, "init after size said OK");
    }
    assert_eq!(len(out), base, "a new bed holds its base row");
    check_live(out, &format!("after init of {def:?} capacity {capacity}"));
    Some((m, out))
}

/// Deposits `n` disks; checks all-or-nothing and the invariants. Returns the status.
pub fn deposit(b: *mut GbBed, n: usize, what: &str) -> GbStatus {
    let (h0, n0) = (hash(b), len(b));
    let mut cap = 0;
    // Safety: live bed, live local.
    assert_eq!(unsafe { gb_bed_capacity(b, &mut cap) }, GbStatus::Ok);
    // Safety: live bed.
    let s = unsafe { gb_bed_deposit(b, n) };
    expect(
        s,
        &[GbStatus::Ok, GbStatus::CapacityExceeded],
        &format!("{what}: deposit"),
    );
    if s == GbStatus::Ok {
        assert!(n0.saturating_add(n) <= cap);
        assert_eq!(len(b), n0 + n, "{what}: deposit added {n}");
        if n > 0 {
            check_live(b, what);
        } else {
            assert_eq!(hash(b), h0);
        }
    } else {
        assert!(n0.saturating_add(n) > cap, "{what}: refused with room left");
        assert_eq!(
            (hash(b), len(b)),
            (h0, n0),
            "{what}: refused deposit changed the bed"
        );
    }
    s
}

/// Target `defs`: one fuzzed definition and capacity through size / base count / init, then
/// deposits, every reader, the metrics with fuzzed options, and a snapshot round trip.
pub fn defs(data: &[u8]) {
    let mut inp = Input::new(data);
    let def = bed_def(&mut inp);
    let mut base = 0usize;
    // Safety: live locals.
    let known = unsafe { gb_bed_def_base_count(&def, &mut base) } == GbStatus::Ok;
    let capacity = match inp.u8() % 5 {
        0 | 1 if known => base.saturating_add(inp.u8() as usize * 2),
        2 if known => base.saturating_sub(1 + inp.u8() as usize % 2),
        3 => inp.u64() as usize,
        _ => inp.u16() as usize,
    };
    let Some((_mem, b)) = init(&def, capacity) else {
        return;
    };
    let mdef = metrics_def(&mut inp);
    read_all(b, &mdef, "fresh bed");
    for _ in 0..3 {
        let n = match inp.u8() % 4 {
            0 => inp.u8() as usize,
            1 => usize::MAX - inp.u8() as usize,
            _ => inp.u16() as usize % MAX_DEPOSIT,
        };
        deposit(b, n, "defs");
    }
    read_all(b, &mdef, "deposited bed");
    let h = hash(b);
    let snap = save(b);
    let (_m2, r) = restore_fresh(&snap, 0).expect("a bed's own snapshot restores");
    assert_eq!(hash(r), h, "snapshot round trip");
    check_live(r, "restored");
}

/// Target `sequence`: random sequences of init / deposit / read / measure / save / restore /
/// copy / deinit / header damage over three memory slots, against a model of what each slot
/// holds: its definition and how many disks were deposited since init (a restore inherits
/// them from the saved bed). At the end, each live bed must have the hash of one uninterrupted
/// run of the same definition and count.
pub fn sequence(data: &[u8]) {
    /// A bed in a slot and its history.
    struct Live {
        mem: Mem,
        bed: *mut GbBed,
        def: GbBedDef,
        deposited: usize,
    }
    /// A saved snapshot and the history it carries.
    struct Saved {
        bytes: Vec<u8>,
        def: GbBedDef,
        deposited: usize,
        hash: u64,
        len: usize,
    }
    let mut inp = Input::new(data);
    let mut slots: [Option<Live>; 3] = [None, None, None];
    let mut saved: Vec<Saved> = Vec::new();
    let mut steps = 0;
    while inp.more() && steps < 64 {
        steps += 1;
        let op = inp.u8();
        let k = (inp.u8() % 3) as usize;
        match op % 9 {
            // Init: a small valid definition (variants of boundary, radii, angle, seed).
            0 => {
                let mut def = gb_bed_def_default();
                let v = inp.u8();
                def.width = [4.0, 8.0, 16.0, 32.0][(v & 3) as usize];
                def.theta_c_deg = inp.u8() as f64 * (90.0 / 255.0);
                def.seed = inp.u8() as u64;
                if v & 4 != 0 {
                    def.radius = 0.3;
                    def.radius_max = 0.7;
                }
                if v & 8 != 0 {
                    def.lateral = GbLateral::Walls as u32;
                }
                if v & 16 != 0 {
                    def.bottom = GbBottom::Floor as u32;
                }
                let mut base = 0;
                // Safety: live locals.
                assert_eq!(
                    unsafe { gb_bed_def_base_count(&def, &mut base) },
                    GbStatus::Ok
                );
                let cap = base + 1 + inp.u8() as usize * 2;
                let (mem, bed) = init(&def, cap).expect("a valid small bed");
                slots[k] = Some(Live {
                    mem,
                    bed,
                    def,
                    deposited: 0,
                });
            }
            // Deposit.
            1 | 2 => {
                if let Some(l) = &mut slots[k] {
                    let n = inp.u8() as usize % 128;
                    if deposit(l.bed, n, "sequence") == GbStatus::Ok {
                        l.deposited += n;
                    }
                }
            }
            // Readers and metrics.
            3 => {
                if let Some(l) = &slots[k] {
                    let mdef = metrics_def(&mut inp);
                    read_all(l.bed, &mdef, "sequence");
                }
            }
            // Save.
            4 => {
                if let Some(l) = &slots[k] {
                    let bytes = save(l.bed);
                    saved.push(Saved {
                        bytes,
                        def: l.def,
                        deposited: l.deposited,
                        hash: hash(l.bed),
                        len: len(l.bed),
                    });
                    if saved.len() > 4 {
                        saved.remove(0);
                    }
                }
            }
            // Restore a saved snapshot (maybe damaged) into the slot, over what it holds.
            5 => {
                if saved.is_empty() {
                    continue;
                }
                let s = &saved[inp.u8() as usize % saved.len()];
                let mut bytes = s.bytes.clone();
                let damage = inp.u8();
                if damage & 1 != 0 {
                    let i = inp.u16() as usize % bytes.len();
                    bytes[i] ^= 1 << (inp.u8() % 8);
                }
                if damage & 2 != 0 {
                    bytes.truncate(inp.u16() as usize % bytes.len());
                }
                let cap = match inp.u8() % 3 {
                    0 => 0,
                    1 => s.len + inp.u8() as usize,
                    _ => s.len.saturating_sub(1 + inp.u8() as usize % 3),
                };
                let damaged = damage & 3 != 0;
                let before = slots[k].as_ref().map(|l| hash(l.bed));
                let mut need = 0;
                // Safety: live slice and local.
                let sz = unsafe {
                    gb_bed_snapshot_restore_size(bytes.as_ptr().cast(), bytes.len(), cap, &mut need)
                };
                expect(sz, &with_ok(RESTORE_ERRORS), "restore_size");
                assert!(
                    !damaged || sz == GbStatus::BadSnapshot,
                    "damaged snapshot accepted"
                );
                // Restore over the slot's memory when it is big enough, else into new memory.
                let mut fresh = Mem::new(need.clamp(8, MAX_BED_BYTES));
                let (ptr, room) = match &mut slots[k] {
                    Some(l) if l.mem.len() >= need => (l.mem.ptr(), l.mem.len()),
                    _ => (fresh.ptr(), fresh.len()),
                };
                let mut out = null_mut();
                // Safety: `ptr` points to `room` bytes the harness owns.
                let r = unsafe {
                    gb_bed_snapshot_restore(
                        ptr,
                        room,
                        bytes.as_ptr().cast(),
                        bytes.len(),
                        cap,
                        &mut out,
                    )
                };
                expect(r, &with_ok(RESTORE_ERRORS), "restore");
                if sz == GbStatus::Ok && need <= MAX_BED_BYTES {
                    assert_eq!(r, GbStatus::Ok, "restore_size OK, restore {r:?}");
                }
                if r == GbStatus::Ok {
                    assert!(!damaged);
                    assert_eq!(hash(out), s.hash, "restored hash");
                    check_live(out, "restored");
                    let mem = if ptr == fresh.ptr() {
                        fresh
                    } else {
                        slots[k].take().unwrap().mem
                    };
                    slots[k] = Some(Live {
                        mem,
                        bed: out,
                        def: s.def,
                        deposited: s.deposited,
                    });
                } else {
                    assert!(out.is_null(), "restore wrote *out on failure");
                    if let Some(l) = &slots[k] {
                        assert_eq!(Some(hash(l.bed)), before, "failed restore changed the bed");
                    } else {
                        assert!(fresh.untouched(), "failed restore wrote memory");
                    }
                }
            }
            // Copy a bed to another slot with memcpy: an independent, identical bed.
            6 => {
                let j = (k + 1 + inp.u8() as usize % 2) % 3;
                if let Some(l) = &slots[k] {
                    let mut mem = Mem::new(l.mem.len());
                    mem.0.copy_from_slice(&l.mem.0);
                    let bed = mem.ptr().cast::<GbBed>();
                    assert_eq!(hash(bed), hash(l.bed), "memcpy'd bed");
                    slots[j] = Some(Live {
                        mem,
                        bed,
                        def: l.def,
                        deposited: l.deposited,
                    });
                }
            }
            // Deinit: every later call on that memory is refused.
            7 => {
                if let Some(l) = slots[k].take() {
                    // Safety: live bed.
                    unsafe {
                        assert_eq!(gb_bed_deinit(l.bed), GbStatus::Ok);
                        let mut n = 77;
                        assert_eq!(gb_bed_len(l.bed, &mut n), GbStatus::NotInitialized);
                        assert_eq!(gb_bed_deposit(l.bed, 1), GbStatus::NotInitialized);
                        assert_eq!(
                            gb_bed_snapshot_size(l.bed, &mut n),
                            GbStatus::NotInitialized
                        );
                        assert_eq!(gb_bed_deinit(l.bed), GbStatus::NotInitialized);
                        assert_eq!(n, 77);
                    }
                }
            }
            // Damage one byte of the header (the first 64 bytes): the bed is refused, and
            // works again once the byte is put back.
            _ => {
                if let Some(l) = &mut slots[k] {
                    let i = inp.u8() as usize % 64;
                    let x = inp.u8() | 1;
                    let h0 = hash(l.bed);
                    let bytes = l.mem.0.as_mut_ptr().cast::<u8>();
                    // Safety: `i < 64 <= l.mem.len()` (a bed block is larger than its header).
                    unsafe { *bytes.add(i) ^= x };
                    let mut n = 77;
                    // Safety: the memory is the harness's; the bed pointer is checked.
                    unsafe {
                        assert_eq!(gb_bed_len(l.bed, &mut n), GbStatus::NotInitialized);
                        assert_eq!(gb_bed_deposit(l.bed, 1), GbStatus::NotInitialized);
                        assert_eq!(n, 77);
                        *bytes.add(i) ^= x;
                    }
                    assert_eq!(hash(l.bed), h0);
                }
            }
        }
    }
    // Every live bed equals one uninterrupted run with the same definition and count.
    for l in slots.iter().flatten() {
        let mut cap = 0;
        // Safety: live bed and local.
        assert_eq!(unsafe { gb_bed_capacity(l.bed, &mut cap) }, GbStatus::Ok);
        let (_m, r) = init(&l.def, cap).expect("reference bed");
        // Safety: live bed.
        assert_eq!(unsafe { gb_bed_deposit(r, l.deposited) }, GbStatus::Ok);
        assert_eq!(
            hash(l.bed),
            hash(r),
            "bed after {} steps differs from one run of {} disks",
            steps,
            l.deposited
        );
        check_live(l.bed, "end of sequence");
    }
}

/// The beds whose snapshots [`snapshot`] damages: (snapshot bytes, hash, deposited).
fn base_snapshots() -> &'static [(Vec<u8>, u64)] {
    use std::sync::OnceLock;
    static S: OnceLock<Vec<(Vec<u8>, u64)>> = OnceLock::new();
    S.get_or_init(|| {
        let mut out = Vec::new();
        for v in 0..3 {
            let mut d = gb_bed_def_default();
            d.width = 8.0;
            d.seed = 3 + v as u64;
            d.theta_c_deg = [30.0, 60.0, 5.0][v];
            if v == 1 {
                d.radius = 0.3;
                d.radius_max = 0.7;
            }
            if v == 2 {
                d.lateral = GbLateral::Walls as u32;
                d.bottom = GbBottom::Floor as u32;
            }
            let (_m, b) = init(&d, 8 + 60).expect("base bed");
            assert_eq!(deposit(b, 40, "base"), GbStatus::Ok);
            out.push((save(b), hash(b)));
        }
        out
    })
}

/// The snapshot checksum (FNV-1a 64 over little-endian 8-byte words), to forge snapshots whose
/// checksum is right so that the checks behind it are reached.
pub fn fix_checksum(b: &mut [u8]) {
    let n = b.len();
    if n < 8 {
        return;
    }
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for chunk in b[..n - 8].chunks(8) {
        let mut w = [0u8; 8];
        w[..chunk.len()].copy_from_slice(chunk);
        for x in w {
            h ^= x as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    b[n - 8..].copy_from_slice(&h.to_le_bytes());
}

/// Target `snapshot`: bytes into restore. Mode 0: the input itself is the snapshot. Modes 1 and
/// 2: a real snapshot of a small bed with fuzzed edits (byte writes, truncation, extension),
/// its checksum put right in mode 2 (a forgery, reaching every check behind the checksum).
/// Restored into fresh memory and over a live bed; refused ones must leave both untouched;
/// accepted ones must be usable beds (deposit, readers, metrics, save) and, unless forged,
/// the very bed that was saved.
pub fn snapshot(data: &[u8]) {
    let mut inp = Input::new(data);
    let mode = inp.u8() % 3;
    let capacity = match inp.u8() % 3 {
        0 => 0,
        1 => inp.u8() as usize,
        _ => inp.u32() as usize,
    };
    let bases = base_snapshots();
    let (bytes, orig_hash) = if mode == 0 {
        (data.get(2..).unwrap_or(&[]).to_vec(), None)
    } else {
        let (b, h) = &bases[inp.u8() as usize % bases.len()];
        let mut b = b.clone();
        let edits = inp.u8() % 8;
        for _ in 0..edits {
            let i = inp.u16() as usize % b.len();
            match inp.u8() % 4 {
                0 => b[i] ^= inp.u8(),
                1 => b[i] = inp.u8(),
                2 => {
                    // An aligned 8-byte field set to a fuzzed double.
                    let i = i & !7;
                    if i + 8 <= b.len() {
                        b[i..i + 8].copy_from_slice(&inp.f64().to_le_bytes());
                    }
                }
                _ => {
                    let i = i & !7;
                    if i + 8 <= b.len() {
                        b[i..i + 8].copy_from_slice(&inp.u64().to_le_bytes());
                    }
                }
            }
        }
        match inp.u8() % 4 {
            0 => b.truncate(inp.u16() as usize % b.len()),
            1 => b.extend(std::iter::repeat_n(inp.u8(), inp.u8() as usize)),
            _ => {}
        }
        if mode == 2 {
            fix_checksum(&mut b);
        }
        (b, Some(*h))
    };

    // Over a live bed: refused means untouched.
    let live_def = {
        let mut d = gb_bed_def_default();
        d.width = 8.0;
        d
    };
    let (mut lm, lb) = init(&live_def, 8 + 100).expect("live bed");
    assert_eq!(deposit(lb, 20, "live"), GbStatus::Ok);
    let h_live = hash(lb);
    let mut out = null_mut();
    // Safety: `lm` holds `lm.len()` bytes; the snapshot is outside it.
    let r = unsafe {
        gb_bed_snapshot_restore(
            lm.ptr(),
            lm.len(),
            bytes.as_ptr().cast(),
            bytes.len(),
            capacity,
            &mut out,
        )
    };
    expect(r, &with_ok(RESTORE_ERRORS), "restore over a live bed");
    if r != GbStatus::Ok {
        assert!(out.is_null());
        assert_eq!(hash(lb), h_live, "failed restore changed the live bed");
    }
    // NULL snapshot pointer with any length.
    let mut n = 77;
    // Safety: NULL is refused before any read.
    let s = unsafe { gb_bed_snapshot_restore_size(null(), bytes.len(), capacity, &mut n) };
    assert_eq!((s, n), (GbStatus::NullArgument, 77));

    // Into fresh memory.
    let Some((_m, b)) = restore_fresh(&bytes, capacity) else {
        return;
    };
    let forged = mode != 1;
    if !forged {
        // Not forged and accepted: the checksummed part is intact, so it is the saved bed.
        assert_eq!(
            Some(hash(b)),
            orig_hash,
            "accepted unforged snapshot differs"
        );
    }
    if forged {
        // A forgery may hold any geometry that passes the per-disk checks: it must still be
        // handled safely (statuses only, no crash, no hang). Whether it passes check_bed is
        // recorded, not required (docs/reliability.md, "forged snapshots").
        // Safety: live bed.
        let _ = unsafe { granbed_ffi::fuzzing::check_bed(b) };
    } else {
        check_live(b, "restored");
    }
    read_all(b, &gb_metrics_def_default(), "restored");
    let mut cap = 0;
    // Safety: live bed and local.
    assert_eq!(unsafe { gb_bed_capacity(b, &mut cap) }, GbStatus::Ok);
    let room = cap - len(b);
    let n = room.min(inp.u8() as usize);
    // Safety: live bed.
    let s = unsafe { gb_bed_deposit(b, n) };
    if forged {
        // Validation may refuse to build on forged geometry (GB_STATUS_INVARIANT): allowed here
        // only, the bed must stay as it was before the refused disk.
        assert!(
            matches!(s, GbStatus::Ok | GbStatus::Invariant),
            "deposit on a forged bed: {s:?}"
        );
    } else {
        expect(s, &[GbStatus::Ok], "deposit on a restored bed");
        check_live(b, "restored and deposited");
    }
    let again = save(b);
    let (_m3, b3) = restore_fresh(&again, 0).expect("a restored bed's own snapshot restores");
    assert_eq!(hash(b3), hash(b), "second round trip");
}
