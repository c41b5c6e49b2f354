// SPDX-License-Identifier: MIT OR Apache-2.0
//! Fuzz target `cd_abi`: the contact-dynamics C ABI (`gb_cd_*`, the CD snapshot functions and
//! the `gb_bed_*` readers through `gb_cd_as_bed`), called as C calls it, with raw pointers
//! into memory the harness owns. The kernel is built with `validate`, so every step also runs
//! `validate::check_cd`; a broken invariant comes back as `GB_STATUS_INVARIANT`.
//!
//! Input: a bed definition (small scenes mostly; sometimes every field fuzzed), a `GbCdDef` with
//! up to eight fields fuzzed (NaN, ±inf, 0, negative, huge, subnormal, any bits; enums and the
//! cookie any `uint32_t`), disk and contact capacities (too few contacts on purpose sometimes),
//! CA disks, then up to 40 calls: `gb_cd_deposit`, `gb_cd_release` followed by
//! `gb_cd_run_until_settled` (0-7 steps), `gb_cd_step`, `gb_cd_relax` (NULL, short
//! and long displacement buffers), every reader with short and exact buffers, `gb_cd_set_def`
//! (fuzzed), a snapshot save and restore (same and larger capacities), damaged snapshots over
//! the live bed (truncated, one bit flipped, too small capacities, a CA snapshot), forged
//! snapshots (fuzzed edits, checksum put right) and raw input bytes into fresh memory, `memcpy`
//! of the bed, a damaged header, the CA writers on the CD bed.
//!
//! Property (a violation panics, which libFuzzer reports as a crash):
//! - every call returns a status it documents, never `GB_STATUS_INVARIANT` or `_PANIC` (a
//!   forged snapshot's bed may break invariants when stepped: allowed there only);
//! - a refused call wrote no output (sentinels) and left the bed as it was (CD state hash),
//!   except the documented partial failure of `gb_cd_deposit` / `gb_cd_relax` /
//!   `gb_cd_run_until_settled` on contact
//!   capacity; `gb_cd_size` and `gb_cd_init` (and the two restore functions) refuse alike, and
//!   a refused init or restore leaves its memory untouched;
//! - after every call that changed the bed, what C can read is sound: finite disks, bodies
//!   and forces, disks in the domain, no two disks (or a disk and a wall or the floor) closer
//!   than `(1 - CD_OVERLAP_TOL)` of the contact distance, N >= 0;
//! - a snapshot restores to the saved hash (into the same and into larger capacities, which
//!   then step alike), its size is `gb_cd_size` of the same capacities, and restoring or
//!   `memcpy`ing the bed mid-run is invisible: at the end the live bed equals a fresh bed
//!   given the same calls without any snapshot or copy (same statuses, same hash).
//!
//! Bounds, so that one input runs in milliseconds: the loop counts of a fuzzed definition are
//! checked as given, then clamped for stepping (as the kernel `cd` target does), and a valid
//! definition whose per-step travel 2 θ Δt (v_max + g Δt) exceeds [`TRAVEL_MAX`] diameters is
//! stepped with the paper's units instead: open finding F12 (docs/reliability.md) is such a
//! definition, and this target is not meant to find it again. Likewise, fewer than
//! [`MIN_SWEEPS`] sweeps per step (valid: `max_sweeps >= 1`) are stepped with `MIN_SWEEPS`:
//! open finding F13, found by this target in its second minute.

use crate::{Input, Mem, expect, fix_checksum, with_ok};
use core::ffi::c_void;
use core::ptr::{null, null_mut};
use granbed_ffi::bed::*;
use granbed_ffi::cd::*;
use granbed_ffi::cd_snapshot::*;
use granbed_ffi::def::*;
use granbed_ffi::metrics::*;
use granbed_ffi::snapshot::*;
use granbed_ffi::status::GbStatus;

/// Largest CD block the target places (bytes); bigger ones are only sized.
const MAX_CD_BYTES: usize = 2 << 20;
/// Largest per-step travel stepped as fuzzed, in diameters: the paper's Δt with θ = 1 (0.36 d;
/// the default θ = 0.5 gives 0.18 d). F12 was 0.49 d.
pub const TRAVEL_MAX: f64 = 0.36;
/// Fewest sweeps per step stepped as fuzzed (F13: a valid `max_sweeps = 1` leaves overlaps
/// beyond the tolerance; 10 sweeps stay below 0.011 d on the F13 scene).
pub const MIN_SWEEPS: u32 = 10;
/// Calls per input.
const MAX_CALLS: usize = 40;

/// Statuses a definition can be refused with (`gb_cd_size`, `gb_cd_init`, `gb_cd_set_def`).
const DEF_ERRORS: &[GbStatus] = &[
    GbStatus::UninitializedDef,
    GbStatus::InvalidEnum,
    GbStatus::NonFinite,
    GbStatus::ThetaOutOfRange,
    GbStatus::InvalidRadius,
    GbStatus::WidthTooSmall,
    GbStatus::WidthNotMultiple,
    GbStatus::InvalidArgument,
    // A finite mu_s without the kernel's `sliding` feature (off in the fuzz build).
    GbStatus::Unsupported,
];

/// Statuses a restore may return for arbitrary bytes and capacities.
const RESTORE_ERRORS: &[GbStatus] = &[
    GbStatus::BadSnapshot,
    GbStatus::WrongKind,
    GbStatus::CapacityExceeded,
    GbStatus::InvalidArgument,
    GbStatus::BufferTooSmall,
];

/// A u32 field value: 0, 1, small, default-like, huge or any.
fn u32_field(inp: &mut Input<'_>) -> u32 {
    match inp.u8() % 6 {
        0 => 0,
        1 => 1,
        2 => inp.u8() as u32,
        3 => inp.u16() as u32,
        4 => u32::MAX,
        _ => inp.u32(),
    }
}

/// Sets up to eight fields of `c` to fuzzed values.
fn fuzz_cd_def(inp: &mut Input<'_>, c: &mut GbCdDef) {
    for _ in 0..inp.u8() % 9 {
        match inp.u8() % 36 {
            0 => c.diameter_m = inp.f64(),
            1 => c.gravity = inp.f64(),
            2 => c.dt = inp.f64(),
            3 => c.v_max = inp.f64(),
            4 => c.theta = inp.f64(),
            5 => c.density = inp.f64(),
            6 => c.mu_s = inp.f64(),
            7 => c.alert_margin = inp.f64(),
            8 => c.push_out = inp.f64(),
            9 => c.tolerance = inp.f64(),
            10 => c.max_factor = inp.f64(),
            11 => c.relaxation = inp.f64(),
            12 => c.settle_speed = inp.f64(),
            13 => c.release_gap = inp.f64(),
            14 => c.touch = inp.f64(),
            15 => c.max_sweeps = u32_field(inp),
            16 => c.cold_max_sweeps = u32_field(inp),
            17 => c.check_interval = u32_field(inp),
            18 => c.stall_sweeps = u32_field(inp),
            19 => c.krylov = u32_field(inp),
            20 => c.krylov_every = u32_field(inp),
            21 => c.krylov_growth = u32_field(inp),
            22 => c.settle_steps = u32_field(inp),
            23 => c.settle_max_steps = u32_field(inp),
            24 => c.relax_max_steps = u32_field(inp),
            25 => c.rolling_radius = u32_field(inp) % 5,
            26 => c.order = u32_field(inp) % 4,
            27 => c.cookie = inp.u32(),
            28 => c.projection = inp.f64(),
            29 => c.projection_sweeps = u32_field(inp),
            30 => c.closing = u32_field(inp) % 3,
            31 => c.sleep_steps = u32_field(inp),
            32 => c.sleep_speed = inp.f64(),
            33 => c.wake = inp.f64(),
            34 => c.preconditioner = u32_field(inp) % 3,
            _ => {
                // Paper-like variations that stay valid, sleeping on.
                c.theta = 1.0;
                c.order = (inp.u8() % 3) as u32;
                c.sleep_steps = 1 + (inp.u8() % 8) as u32;
                c.wake = [1e-3, 1e-2, 1e-1, 1.0][(inp.u8() % 4) as usize];
            }
        }
    }
}

/// Per-step travel 2 θ Δt (v_max + g Δt) in diameters (docs/reliability.md, "CD invariants").
pub fn travel(c: &GbCdDef) -> f64 {
    2.0 * c.theta * c.dt * (c.v_max + c.gravity * c.dt) / c.diameter_m
}

/// The definition stepped: loop counts clamped, and the paper's units when the travel is above
/// [`TRAVEL_MAX`] (module docs).
pub fn bounded(mut c: GbCdDef) -> GbCdDef {
    // At least MIN_SWEEPS: open finding F13 (one sweep per step leaves overlaps beyond the
    // tolerance, docs/reliability.md).
    c.max_sweeps = c.max_sweeps.clamp(MIN_SWEEPS, 300);
    c.cold_max_sweeps = c.cold_max_sweeps.clamp(MIN_SWEEPS, 2000);
    c.krylov = c.krylov.min(100);
    c.projection_sweeps = c.projection_sweeps.min(1000);
    c.settle_steps = c.settle_steps.min(20);
    c.settle_max_steps = c.settle_max_steps.min(200);
    c.relax_max_steps = c.relax_max_steps.min(200);
    let t = travel(&c);
    if t.is_nan() || t > TRAVEL_MAX {
        let d = gb_cd_def_default();
        c.diameter_m = d.diameter_m;
        c.gravity = d.gravity;
        c.dt = d.dt;
        c.v_max = d.v_max;
    }
    c
}

/// A bed definition: mostly a small scene, sometimes every field fuzzed.
fn cd_bed_def(inp: &mut Input<'_>) -> GbBedDef {
    let b = inp.u8();
    if b & 0xC0 == 0xC0 {
        return crate::bed_def(inp);
    }
    let mut d = gb_bed_def_default();
    d.width = [4.0, 5.0, 6.0, 8.0, 12.0, 2.0, 3.0, 16.0][(b & 7) as usize];
    if b & 8 != 0 {
        d.lateral = GbLateral::Walls as u32;
    }
    if b & 16 != 0 {
        d.bottom = GbBottom::Floor as u32;
    }
    if b & 32 != 0 {
        d.radius = 0.35;
        d.radius_max = 0.6;
    }
    d.theta_c_deg = match inp.u8() {
        t @ 0..=90 => t as f64,
        t @ 91..=180 => (t - 90) as f64 + 0.5,
        _ => 90.0,
    };
    d.seed = inp.u8() as u64;
    d
}

/// A live CD bed and its memory.
struct Live {
    mem: Mem,
    bed: *mut GbCdBed,
}

fn cd_hash(b: *const GbCdBed) -> u64 {
    let mut h = 0;
    // Safety: `b` is a live CD bed the harness owns; `h` a live local.
    let s = unsafe { gb_cd_state_hash(b, &mut h) };
    assert_eq!(s, GbStatus::Ok, "hash of a live CD bed");
    h
}

fn bed_part(b: *const GbCdBed) -> *const GbBed {
    let mut v = null();
    // Safety: as in `cd_hash`.
    assert_eq!(unsafe { gb_cd_as_bed(b, &mut v) }, GbStatus::Ok);
    assert_eq!(v.cast::<c_void>(), b.cast::<c_void>());
    v
}

fn disks(b: *const GbCdBed) -> Vec<GbDisk> {
    let v = bed_part(b);
    let (mut n, mut got) = (0, 0);
    // Safety: live bed; `d` holds `n` disks.
    unsafe {
        assert_eq!(gb_bed_len(v, &mut n), GbStatus::Ok);
        let mut d = vec![GbDisk::default(); n];
        assert_eq!(gb_bed_disks(v, d.as_mut_ptr(), n, &mut got), GbStatus::Ok);
        assert_eq!(got, n);
        d
    }
}

/// What C can read of a CD bed is sound (module docs).
fn check_sound(b: *const GbCdBed, def: &GbBedDef, what: &str) {
    let d = disks(b);
    let tol = kernel::validate::CD_OVERLAP_TOL;
    let walls = def.lateral == GbLateral::Walls as u32;
    let floor = def.bottom == GbBottom::Floor as u32;
    let w = def.width;
    for (i, a) in d.iter().enumerate() {
        assert!(
            a.x.is_finite() && a.y.is_finite() && a.r.is_finite() && a.r > 0.0,
            "{what}: disk {i} {a:?}"
        );
        if walls {
            assert!((0.0..=w).contains(&a.x), "{what}: disk {i} outside {a:?}");
            assert!(
                a.x - a.r >= -tol * 2.0 * a.r && w - a.x - a.r >= -tol * 2.0 * a.r,
                "{what}: disk {i} into a wall {a:?}"
            );
        } else {
            assert!((0.0..w).contains(&a.x), "{what}: disk {i} outside {a:?}");
        }
        if floor {
            assert!(
                a.y - a.r >= -tol * 2.0 * a.r,
                "{what}: disk {i} into the floor {a:?}"
            );
        }
        for (j, c) in d.iter().enumerate().take(i) {
            let mut dx = (a.x - c.x).abs();
            if !walls {
                dx = dx.min(w - dx);
            }
            let dy = a.y - c.y;
            let dist = (dx * dx + dy * dy).sqrt();
            assert!(
                dist >= (a.r + c.r) * (1.0 - tol),
                "{what}: disks {j} and {i} overlap by {} of their radii sum",
                1.0 - dist / (a.r + c.r)
            );
        }
    }
    let n = d.len();
    let (mut got, mut cnt) = (0, 0);
    let mut bodies = vec![GbBody::default(); n];
    let mut net = vec![GbNetForce::default(); n];
    // Safety: live bed; the buffers hold the counts passed.
    unsafe {
        assert_eq!(
            gb_cd_bodies(b, bodies.as_mut_ptr(), n, &mut got),
            GbStatus::Ok
        );
        assert_eq!(got, n);
        assert_eq!(
            gb_cd_net_forces(b, net.as_mut_ptr(), n, &mut got),
            GbStatus::Ok
        );
        assert_eq!(gb_cd_forces(b, null_mut(), 0, &mut cnt), GbStatus::Ok);
        let mut f = vec![GbContactForce::default(); cnt];
        assert_eq!(gb_cd_forces(b, f.as_mut_ptr(), cnt, &mut got), GbStatus::Ok);
        assert_eq!(got, cnt);
        for k in &f {
            assert!(
                [k.nx, k.ny, k.normal, k.tangential, k.torque]
                    .iter()
                    .all(|v| v.is_finite())
                    && k.normal >= 0.0
                    && (k.i as usize) < n,
                "{what}: force {k:?}"
            );
        }
    }
    for (i, x) in bodies.iter().enumerate() {
        assert!(
            [x.vx, x.vy, x.w, x.angle, x.ux, x.uy]
                .iter()
                .all(|v| v.is_finite())
                && x.fixed <= 1,
            "{what}: body {i} {x:?}"
        );
    }
    for (i, x) in net.iter().enumerate() {
        assert!(
            x.fx.is_finite() && x.fy.is_finite() && x.torque.is_finite(),
            "{what}: net force {i} {x:?}"
        );
    }
}

/// Every reader with a short and an exact buffer: failures write nothing, nothing changes.
fn read_all(b: *const GbCdBed, threshold: f64, what: &str) {
    let h = cd_hash(b);
    let v = bed_part(b);
    let n = disks(b).len();
    // Safety: live bed; every buffer holds the count passed.
    unsafe {
        let mut c = GbCdCounters::default();
        assert_eq!(gb_cd_counters(b, &mut c), GbStatus::Ok);
        assert!(
            c.unconverged_steps <= c.steps && c.stalled_steps <= c.unconverged_steps,
            "{what}: counters {c:?}"
        );
        let mut s = GbStepStats::default();
        assert_eq!(gb_cd_last_step(b, &mut s), GbStatus::Ok);
        let mut i = GbCdInfo::default();
        assert_eq!(gb_cd_info(b, &mut i), GbStatus::Ok);
        assert!(i.contacts <= i.contact_capacity, "{what}: info {i:?}");
        let mut k = 77;
        let r = gb_cd_force_bearing(b, threshold, &mut k);
        if threshold.is_nan() {
            assert_eq!(
                (r, k),
                (GbStatus::NonFinite, 77),
                "{what}: force_bearing NaN"
            );
        } else {
            assert_eq!(r, GbStatus::Ok, "{what}: force_bearing");
            assert!(k as u64 <= i.contacts);
        }
        if n > 0 {
            let mut short = vec![
                GbBody {
                    vx: 7.0,
                    ..GbBody::default()
                };
                n - 1
            ];
            let mut got = 77;
            assert_eq!(
                gb_cd_bodies(b, short.as_mut_ptr(), n - 1, &mut got),
                GbStatus::BufferTooSmall
            );
            assert!(
                got == 77 && short.iter().all(|x| x.vx == 7.0),
                "{what}: bodies"
            );
            let mut nf = vec![
                GbNetForce {
                    fx: 7.0,
                    ..GbNetForce::default()
                };
                n - 1
            ];
            assert_eq!(
                gb_cd_net_forces(b, nf.as_mut_ptr(), n - 1, &mut got),
                GbStatus::BufferTooSmall
            );
            assert!(
                got == 77 && nf.iter().all(|x| x.fx == 7.0),
                "{what}: net forces"
            );
        }
        if i.contacts > 0 {
            let m = i.contacts as usize - 1;
            let mut f = vec![
                GbContactForce {
                    nx: 7.0,
                    ..GbContactForce::default()
                };
                m
            ];
            let mut got = 77;
            assert_eq!(
                gb_cd_forces(b, f.as_mut_ptr(), m, &mut got),
                GbStatus::BufferTooSmall
            );
            assert!(got == 77 && f.iter().all(|x| x.nx == 7.0), "{what}: forces");
        }
        // The CA readers on the bed part, and the CA writers refused.
        let mut m = core::mem::MaybeUninit::<GbMetrics>::zeroed().assume_init();
        let r = gb_bed_measure(v, &gb_metrics_def_default(), &mut m);
        expect(r, &[GbStatus::Ok, GbStatus::InvalidArgument], "measure");
        let mut cnt = 0;
        assert_eq!(
            gb_bed_contacts(v, &gb_metrics_def_default(), null_mut(), 0, &mut cnt),
            GbStatus::Ok
        );
        assert_eq!(gb_bed_deposit(v.cast_mut(), 1), GbStatus::WrongKind);
        let mut z = 77;
        assert_eq!(gb_bed_snapshot_size(v, &mut z), GbStatus::WrongKind);
        assert_eq!(z, 77);
    }
    assert_eq!(cd_hash(b), h, "{what}: a reader changed the bed");
}

/// Saves a snapshot (checked: size, too small refused, bytes after it untouched).
fn save(b: *const GbCdBed) -> Vec<u8> {
    let h = cd_hash(b);
    let mut n = 0;
    // Safety: live bed and locals; `buf` holds the lengths passed.
    let buf = unsafe {
        assert_eq!(gb_cd_snapshot_size(b, &mut n), GbStatus::Ok);
        let mut buf = vec![0xEEu8; n + 1];
        let mut w = 77;
        assert_eq!(
            gb_cd_snapshot_save(b, buf.as_mut_ptr().cast(), n - 1, &mut w),
            GbStatus::BufferTooSmall
        );
        assert!(
            w == 77 && buf.iter().all(|&x| x == 0xEE),
            "save wrote on failure"
        );
        assert_eq!(
            gb_cd_snapshot_save(b, buf.as_mut_ptr().cast(), n + 1, &mut w),
            GbStatus::Ok
        );
        assert_eq!((w, buf[n]), (n, 0xEE), "save length");
        buf.truncate(n);
        buf
    };
    assert_eq!(cd_hash(b), h, "save changed the bed");
    buf
}

/// Restores `bytes` into fresh memory with the capacities; on failure checks that the size
/// query refused alike and nothing was written. `None` when refused or too big.
fn restore_fresh(bytes: &[u8], cap: usize, ccap: usize) -> Option<Live> {
    let mut need = 77usize;
    let p = bytes.as_ptr().cast::<c_void>();
    // Safety: live slice and local.
    let s = unsafe { gb_cd_snapshot_restore_size(p, bytes.len(), cap, ccap, &mut need) };
    expect(s, &with_ok(RESTORE_ERRORS), "cd restore_size");
    if s != GbStatus::Ok {
        assert_eq!(need, 77, "restore_size wrote on failure");
        let mut m = Mem::new(4096);
        let mut out = null_mut();
        // Safety: `m` holds `m.len()` bytes.
        let r = unsafe {
            gb_cd_snapshot_restore(m.ptr(), m.len(), p, bytes.len(), cap, ccap, &mut out)
        };
        assert_eq!(r, s, "cd restore and restore_size refuse alike");
        assert!(
            m.untouched() && out.is_null(),
            "cd restore wrote on failure"
        );
        return None;
    }
    assert!(need.is_multiple_of(gb_cd_align()));
    if need > MAX_CD_BYTES {
        return None;
    }
    let mut m = Mem::new(need);
    let mut out = null_mut();
    // Safety: `m` holds `need` bytes.
    unsafe {
        let r = gb_cd_snapshot_restore(m.ptr(), need - 8, p, bytes.len(), cap, ccap, &mut out);
        assert_eq!(r, GbStatus::BufferTooSmall);
        assert!(m.untouched() && out.is_null());
        let r = gb_cd_snapshot_restore(m.ptr(), need, p, bytes.len(), cap, ccap, &mut out);
        assert_eq!(r, GbStatus::Ok, "cd restore after restore_size said OK");
    }
    assert_eq!(out.cast::<c_void>(), m.ptr());
    Some(Live { mem: m, bed: out })
}

/// A call of the replayed log (the calls that make the bed; snapshots and copies are not in
/// it, they must be invisible).
// `SetDef` holds a whole `GbCdDef` (216 bytes): a replay log of at most a few hundred calls
// stays small, and `Copy` keeps the replay simple, so no boxing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug)]
enum Call {
    Deposit(usize),
    Release,
    Settle(u32),
    Step,
    Relax,
    SetDef(GbCdDef),
}

fn apply(b: *mut GbCdBed, c: Call) -> GbStatus {
    // Safety: live bed; live locals.
    unsafe {
        match c {
            Call::Deposit(n) => gb_cd_deposit(b, n, &mut GbRunSummary::default()),
            Call::Release => gb_cd_release(b, &mut 0),
            Call::Settle(n) => gb_cd_run_until_settled(b, n, &mut GbRunSummary::default(), &mut 0),
            Call::Step => gb_cd_step(b, &mut GbStepStats::default()),
            Call::Relax => gb_cd_relax(b, null_mut(), 0, &mut GbRelaxSummary::default()),
            Call::SetDef(d) => gb_cd_set_def(b, &d),
        }
    }
}

/// Places a CD bed; `None` when refused (checked: `gb_cd_size` refused alike, nothing written)
/// or too big to place here.
fn init(
    d: &GbBedDef,
    c: &GbCdDef,
    cap: usize,
    ccap: usize,
    ca: usize,
) -> Option<Result<Live, GbStatus>> {
    let mut bytes = 77usize;
    // Safety: live locals.
    let s = unsafe { gb_cd_size(d, c, cap, ccap, &mut bytes) };
    expect(s, &with_ok(DEF_ERRORS), "gb_cd_size");
    if s != GbStatus::Ok {
        assert_eq!(bytes, 77, "gb_cd_size wrote on failure");
        let mut m = Mem::new(1024);
        let mut out = null_mut();
        // Safety: `m` holds `m.len()` bytes.
        let r = unsafe { gb_cd_init(m.ptr(), m.len(), d, c, cap, ccap, ca, &mut out) };
        assert_eq!(r, s, "gb_cd_init and gb_cd_size refuse alike");
        assert!(
            m.untouched() && out.is_null(),
            "gb_cd_init wrote on failure"
        );
        return None;
    }
    assert!(bytes.is_multiple_of(gb_cd_align()));
    if bytes > MAX_CD_BYTES {
        return None;
    }
    let mut m = Mem::new(bytes);
    let mut out = null_mut();
    // Safety: `m` holds `bytes` bytes.
    unsafe {
        let r = gb_cd_init(m.ptr(), bytes - 8, d, c, cap, ccap, ca, &mut out);
        assert_eq!(r, GbStatus::BufferTooSmall);
        assert!(m.untouched() && out.is_null());
        let r = gb_cd_init(m.ptr(), bytes, d, c, cap, ccap, ca, &mut out);
        expect(r, &[GbStatus::Ok, GbStatus::CapacityExceeded], "gb_cd_init");
        if r != GbStatus::Ok {
            assert!(
                m.untouched() && out.is_null(),
                "gb_cd_init wrote on failure"
            );
            return Some(Err(r));
        }
    }
    Some(Ok(Live { mem: m, bed: out }))
}

/// The `cd_abi` fuzz target (module docs).
pub fn cd_abi(data: &[u8]) {
    let mut inp = Input::new(data);
    let def = cd_bed_def(&mut inp);
    let mut cdef = gb_cd_def_default();
    fuzz_cd_def(&mut inp, &mut cdef);
    let extra = 1 + (inp.u8() % 24) as usize;
    let cmode = inp.u8();
    let ca = (inp.u8() % 32) as usize;
    let mut base = 0usize;
    // Safety: live locals.
    let sb = unsafe { gb_bed_def_base_count(&def, &mut base) };
    let cap = if sb == GbStatus::Ok {
        base + extra
    } else {
        extra
    };
    let ccap = match cmode % 4 {
        0 => (cmode / 4) as usize,
        _ => 3 * cap + 64,
    };
    // The definition as fuzzed: sized and placed, or refused alike.
    let live = match init(&def, &cdef, cap, ccap, ca.min(extra)) {
        Some(Ok(l)) => l,
        _ => return,
    };
    drop(live);
    // Stepped with the bounded definition (module docs).
    let cdef = bounded(cdef);
    let Some(Ok(mut live)) = init(&def, &cdef, cap, ccap, ca.min(extra)) else {
        return;
    };
    let (ca0, cur0) = (ca.min(extra), cdef);
    let mut cur = cdef;
    let mut log: Vec<(Call, GbStatus)> = Vec::new();
    let debug = std::env::var_os("GB_FUZZ_DEBUG").is_some();
    if debug {
        eprintln!("bed {def:?}\ncd {cdef:?}\ncap {cap} contacts {ccap} ca {ca0}");
    }
    check_sound(live.bed, &def, "init");
    for _ in 0..MAX_CALLS {
        if !inp.more() {
            break;
        }
        let op = inp.u8() % 14;
        let b = live.bed;
        let before = cd_hash(b);
        if debug {
            eprintln!("op {op}");
        }
        match op {
            // A deposition cut while the disk falls: release, then 0-7 steps of settling
            // (refused on a full bed, unchanged; partial on contact capacity).
            1 => {
                let mut k = 77usize;
                let len = disks(b).len();
                // Safety: live bed and local.
                let s = unsafe { gb_cd_release(b, &mut k) };
                expect(
                    s,
                    &[GbStatus::Ok, GbStatus::CapacityExceeded],
                    "gb_cd_release",
                );
                log.push((Call::Release, s));
                if s == GbStatus::Ok {
                    assert_eq!(k, len, "released disk index");
                    assert_eq!(disks(b).len(), len + 1);
                } else {
                    assert_eq!(k, 77, "release wrote on failure");
                    assert_eq!(cd_hash(b), before, "refused release changed the bed");
                }
                let max = (inp.u8() % 8) as u32;
                let mut out = GbRunSummary {
                    steps: 0xDEAD,
                    ..GbRunSummary::default()
                };
                let mut settled = 77u32;
                // Safety: live bed and locals.
                let s = unsafe { gb_cd_run_until_settled(b, max, &mut out, &mut settled) };
                expect(
                    s,
                    &[GbStatus::Ok, GbStatus::ContactCapacityExceeded],
                    "gb_cd_run_until_settled",
                );
                log.push((Call::Settle(max), s));
                if s == GbStatus::Ok {
                    assert!(settled <= 1 && out.disks == 0, "settle {settled} {out:?}");
                    assert!(out.steps <= max as u64 && (settled == 1 || out.steps == max as u64));
                    assert!(out.residual_max.is_finite() && out.penetration_max.is_finite());
                } else {
                    assert_eq!(
                        (out.steps, settled),
                        (0xDEAD, 77),
                        "settle wrote on failure"
                    );
                }
            }
            // CD deposition: all or nothing on disk capacity; partial on contact capacity.
            0 => {
                let n = match inp.u8() % 5 {
                    0 => 0,
                    1 | 2 => 1,
                    3 => 2,
                    _ => usize::MAX - inp.u8() as usize,
                };
                let mut out = GbRunSummary {
                    steps: 0xDEAD,
                    ..GbRunSummary::default()
                };
                // Safety: live bed and local.
                let s = unsafe { gb_cd_deposit(b, n, &mut out) };
                expect(
                    s,
                    &[
                        GbStatus::Ok,
                        GbStatus::CapacityExceeded,
                        GbStatus::ContactCapacityExceeded,
                    ],
                    "gb_cd_deposit",
                );
                if s == GbStatus::Ok {
                    assert_eq!(out.disks, n as u64);
                } else {
                    assert_eq!(out.steps, 0xDEAD, "deposit wrote on failure");
                }
                if s == GbStatus::CapacityExceeded {
                    assert_eq!(
                        cd_hash(b),
                        before,
                        "deposit refused for capacity changed the bed"
                    );
                }
                log.push((Call::Deposit(n), s));
            }
            // Steps: refused whole on contact capacity.
            2..=4 => {
                for _ in 0..1 + inp.u8() % 8 {
                    let h = cd_hash(b);
                    let mut st = GbStepStats {
                        sweeps: 0xDEAD,
                        ..GbStepStats::default()
                    };
                    // Safety: live bed and local.
                    let s = unsafe { gb_cd_step(b, &mut st) };
                    expect(
                        s,
                        &[GbStatus::Ok, GbStatus::ContactCapacityExceeded],
                        "gb_cd_step",
                    );
                    log.push((Call::Step, s));
                    if debug {
                        eprintln!("step {s:?} {st:?}");
                    }
                    if s != GbStatus::Ok {
                        assert_eq!(st.sweeps, 0xDEAD, "step wrote on failure");
                        assert_eq!(cd_hash(b), h, "refused step changed the bed");
                        break;
                    }
                    assert!(
                        st.residual.is_finite() && st.penetration_max.is_finite(),
                        "step stats {st:?}"
                    );
                }
            }
            // Relaxation, with a NULL, short or long displacement buffer.
            5 => {
                let n = disks(b).len();
                let mut mode = inp.u8() % 3;
                if mode == 1 && n == 0 {
                    mode = 2; // no buffer is short for an empty bed
                }
                let mut disp = vec![-1.0f64; if mode == 1 { n - 1 } else { n + 3 }];
                let (p, c) = if mode == 0 {
                    (null_mut(), 0)
                } else {
                    (disp.as_mut_ptr(), disp.len())
                };
                let mut out = GbRelaxSummary {
                    settled: 0xDEAD,
                    ..GbRelaxSummary::default()
                };
                // Safety: live bed; `p` NULL with 0 or `disp` of `c` doubles.
                let s = unsafe { gb_cd_relax(b, p, c, &mut out) };
                let short = mode == 1;
                expect(
                    s,
                    &[
                        if short {
                            GbStatus::BufferTooSmall
                        } else {
                            GbStatus::Ok
                        },
                        GbStatus::ContactCapacityExceeded,
                    ],
                    "gb_cd_relax",
                );
                if s == GbStatus::Ok {
                    assert!(out.settled <= 1);
                    if mode == 2 {
                        assert!(
                            disp[..n].iter().all(|x| x.is_finite() && *x >= 0.0)
                                && disp[n..].iter().all(|&x| x == -1.0),
                            "relax displacements {disp:?}"
                        );
                    }
                } else {
                    assert_eq!(out.settled, 0xDEAD, "relax wrote on failure");
                    assert!(disp.iter().all(|&x| x == -1.0), "relax wrote on failure");
                }
                if s == GbStatus::BufferTooSmall {
                    assert_eq!(cd_hash(b), before, "refused relax changed the bed");
                } else {
                    log.push((Call::Relax, s));
                }
            }
            // Readers.
            6 => read_all(b, inp.f64(), "readers"),
            // A new definition (fuzzed): refused ones change nothing.
            7 => {
                // The definitions applied in turn; only a change of the weight impulse
                // m̄ g Δt between two of them rescales the warm start (F23).
                let scale = |a: &GbCdDef| (a.density, a.gravity, a.dt, a.diameter_m);
                let mut applied = vec![cur];
                let mut d = cur;
                fuzz_cd_def(&mut inp, &mut d);
                // Safety: live bed and local.
                let s = unsafe { gb_cd_set_def(b, &d) };
                if debug {
                    eprintln!("set_def {d:?} -> {s:?}");
                }
                expect(s, &with_ok(DEF_ERRORS), "gb_cd_set_def");
                log.push((Call::SetDef(d), s));
                if s == GbStatus::Ok {
                    applied.push(d);
                    let bd = bounded(d);
                    // Safety: live bed and local.
                    let s2 = unsafe { gb_cd_set_def(b, &bd) };
                    log.push((Call::SetDef(bd), s2));
                    if s2 == GbStatus::Ok {
                        applied.push(bd);
                        cur = bd;
                    } else {
                        // The paper's units may not fit this definition's other fields:
                        // back to the last stepped one.
                        // Safety: live bed and local.
                        let s3 = unsafe { gb_cd_set_def(b, &cur) };
                        assert_eq!(s3, GbStatus::Ok, "the previous definition is refused");
                        log.push((Call::SetDef(cur), s3));
                        applied.push(cur);
                    }
                }
                if applied.windows(2).all(|w| scale(&w[0]) == scale(&w[1])) {
                    assert_eq!(cd_hash(b), before, "gb_cd_set_def changed the hashed state");
                }
            }
            // Save and restore: the run continues on the restored copy; a copy with larger
            // capacities steps alike.
            8 => {
                let s = save(b);
                let t = restore_fresh(&s, 0, 0).expect("a bed's own snapshot restores");
                assert_eq!(cd_hash(t.bed), before, "restored hash");
                assert_eq!(save(t.bed), s, "the restored bed saves the same bytes");
                let mut i = GbCdInfo::default();
                // Safety: live bed and local.
                assert_eq!(unsafe { gb_cd_info(b, &mut i) }, GbStatus::Ok);
                let more = 1 + inp.u8() as usize % 3;
                let (c2, cc2) = (cap + more, i.contact_capacity as usize + 5 * more);
                let mut want = 0;
                // Safety: live locals.
                assert_eq!(
                    unsafe { gb_cd_size(&def, &cur, c2, cc2, &mut want) },
                    GbStatus::Ok
                );
                if let Some(big) = restore_fresh(&s, c2, cc2) {
                    let mut got = 0;
                    // Safety: live slice and local.
                    let r = unsafe {
                        gb_cd_snapshot_restore_size(s.as_ptr().cast(), s.len(), c2, cc2, &mut got)
                    };
                    assert_eq!((r, got), (GbStatus::Ok, want), "restore size is gb_cd_size");
                    assert_eq!(cd_hash(big.bed), before, "restored hash, larger capacities");
                    let mut w = Mem::new(live.mem.len());
                    w.0.copy_from_slice(&live.mem.0);
                    let wb = w.ptr().cast::<GbCdBed>();
                    let (s1, s2) = (apply(wb, Call::Step), apply(big.bed, Call::Step));
                    if s1 == GbStatus::Ok {
                        assert_eq!(s2, GbStatus::Ok, "larger capacities refused a step");
                        assert_eq!(
                            cd_hash(wb),
                            cd_hash(big.bed),
                            "larger capacities step alike"
                        );
                    }
                }
                live = t;
            }
            // A damaged snapshot over the live bed: refused, the bed untouched.
            9 => {
                let mut s = save(b);
                let len = s.len();
                let mut i = GbCdInfo::default();
                // Safety: live bed and local.
                assert_eq!(unsafe { gb_cd_info(b, &mut i) }, GbStatus::Ok);
                let n = disks(b).len();
                let (mut dc, mut cc) = (0, 0);
                let want = match inp.u8() % 5 {
                    0 => {
                        s.truncate(inp.u16() as usize % len);
                        GbStatus::BadSnapshot
                    }
                    1 | 2 => {
                        let at = inp.u16() as usize % len;
                        s[at] ^= 1 << (inp.u8() % 8);
                        GbStatus::BadSnapshot
                    }
                    // (A capacity of 0 means the saved one: only counts from 2 up can be cut.)
                    3 => {
                        if n < 2 {
                            continue;
                        }
                        dc = n - 1;
                        GbStatus::CapacityExceeded
                    }
                    _ => {
                        if i.contacts < 2 {
                            continue;
                        }
                        cc = i.contacts as usize - 1;
                        GbStatus::CapacityExceeded
                    }
                };
                let mut out = null_mut();
                let mut k = 77;
                // Safety: the live bed's memory and live slices and locals.
                unsafe {
                    let r = gb_cd_snapshot_restore_size(s.as_ptr().cast(), s.len(), dc, cc, &mut k);
                    assert_eq!((r, k), (want, 77), "damaged snapshot (size)");
                    let r = gb_cd_snapshot_restore(
                        live.mem.ptr(),
                        live.mem.len(),
                        s.as_ptr().cast(),
                        s.len(),
                        dc,
                        cc,
                        &mut out,
                    );
                    assert_eq!(r, want, "damaged snapshot over the live bed");
                    assert!(out.is_null());
                }
                assert_eq!(cd_hash(b), before, "a refused restore changed the live bed");
            }
            // A forged snapshot (fuzzed edits, checksum right) or raw input bytes, into fresh
            // memory: refused, or a bed that every function handles with statuses only.
            10 => {
                let mut s = if inp.u8() & 1 == 0 {
                    let mut s = save(b);
                    for _ in 0..1 + inp.u8() % 6 {
                        let at = inp.u16() as usize % s.len();
                        match inp.u8() % 3 {
                            0 => s[at] ^= inp.u8() | 1,
                            1 => {
                                let at = at & !7;
                                if at + 8 <= s.len() {
                                    s[at..at + 8].copy_from_slice(&inp.f64().to_le_bytes());
                                }
                            }
                            _ => {
                                let at = at & !7;
                                if at + 8 <= s.len() {
                                    s[at..at + 8].copy_from_slice(&inp.u64().to_le_bytes());
                                }
                            }
                        }
                    }
                    s
                } else {
                    let n = inp.u8() as usize;
                    (0..n).map(|_| inp.u8()).collect()
                };
                fix_checksum(&mut s);
                let (dc, cc) = match inp.u8() % 3 {
                    0 => (0, 0),
                    1 => (inp.u8() as usize, inp.u8() as usize),
                    _ => (inp.u32() as usize, inp.u32() as usize),
                };
                if let Some(f) = restore_fresh(&s, dc, cc) {
                    read_all(f.bed, 1e-6, "forged");
                    // Forged geometry may break an invariant when stepped (validation says so
                    // with a status): allowed here only.
                    let s1 = apply(f.bed, Call::Step);
                    assert!(
                        matches!(
                            s1,
                            GbStatus::Ok | GbStatus::ContactCapacityExceeded | GbStatus::Invariant
                        ),
                        "step on a forged bed: {s1:?}"
                    );
                }
                assert_eq!(cd_hash(b), before);
            }
            // memcpy of the block: an independent, identical bed; the run continues on it.
            11 => {
                let mut m = Mem::new(live.mem.len());
                m.0.copy_from_slice(&live.mem.0);
                let nb = m.ptr().cast::<GbCdBed>();
                assert_eq!(cd_hash(nb), before, "memcpy'd bed");
                live = Live { mem: m, bed: nb };
            }
            // A damaged header byte: refused by every function, fine again once put back.
            12 => {
                let i = inp.u8() as usize % 64;
                let x = inp.u8() | 1;
                let p = live.mem.0.as_mut_ptr().cast::<u8>();
                // Safety: `i < 64`, inside the harness's memory (a CD block is larger).
                unsafe { *p.add(i) ^= x };
                let mut n = 77;
                let mut st = GbStepStats::default();
                // Safety: the memory is the harness's; the bed pointer is checked.
                unsafe {
                    let r = gb_cd_state_hash(b, &mut 0);
                    expect(
                        r,
                        &[GbStatus::NotInitialized, GbStatus::WrongKind],
                        "damaged header: hash",
                    );
                    assert_eq!(gb_cd_step(b, &mut st), r, "damaged header: step");
                    assert_eq!(gb_cd_snapshot_size(b, &mut n), r, "damaged header: size");
                    assert_eq!(n, 77);
                    *p.add(i) ^= x;
                }
                assert_eq!(cd_hash(b), before);
            }
            // A valid CA snapshot of the same definition: the wrong kind.
            _ => {
                let Some((_m, cab)) = crate::init(&def, cap) else {
                    continue;
                };
                let s = crate::save(cab);
                let mut k = 77;
                let mut out = null_mut();
                // Safety: live slices, the live bed's memory and locals.
                unsafe {
                    let r = gb_cd_snapshot_restore_size(s.as_ptr().cast(), s.len(), 0, 0, &mut k);
                    assert_eq!((r, k), (GbStatus::WrongKind, 77), "CA snapshot (size)");
                    let r = gb_cd_snapshot_restore(
                        live.mem.ptr(),
                        live.mem.len(),
                        s.as_ptr().cast(),
                        s.len(),
                        0,
                        0,
                        &mut out,
                    );
                    assert_eq!(r, GbStatus::WrongKind, "CA snapshot over the live bed");
                    assert!(out.is_null());
                    let r = gb_cd_snapshot_size(cab.cast(), &mut k);
                    assert_eq!(
                        (r, k),
                        (GbStatus::WrongKind, 77),
                        "CA bed to gb_cd_snapshot_size"
                    );
                }
                assert_eq!(cd_hash(b), before);
            }
        }
        if cd_hash(live.bed) != before {
            check_sound(live.bed, &def, &format!("after op {op}"));
        }
    }
    // Snapshots and copies were invisible: a fresh bed given the same calls is the same bed.
    let Some(Ok(fresh)) = init(&def, &cur0, cap, ccap, ca0) else {
        panic!("the same definition placed again is refused");
    };
    for (k, &(c, s)) in log.iter().enumerate() {
        assert_eq!(apply(fresh.bed, c), s, "replayed call {k} {c:?}");
    }
    assert_eq!(
        cd_hash(fresh.bed),
        cd_hash(live.bed),
        "the bed differs from a run of the same {} calls without snapshots or copies",
        log.len()
    );
}
