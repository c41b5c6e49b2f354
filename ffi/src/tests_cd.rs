// SPDX-License-Identifier: MIT OR Apache-2.0
//! Rust-side tests of the contact-dynamics C ABI (`cd.rs`), called the way C calls it (raw
//! pointers): a CD bed through the ABI is the kernel's CD bed bit for bit, sizes are exact,
//! refused calls leave the bed unchanged (CD state hash) and their outputs untouched, and a
//! bed is plain data. The exhaustive bad-input list is `tests/c_abi/cd_bad_input.c`.
//!
//! Scenes are tiny under Miri (`cfg(miri)`).

use crate::bed::*;
use crate::cd::*;
use crate::def::*;
use crate::status::*;
use core::ffi::c_void;
use core::ptr::{null, null_mut};
use std::vec;
use std::vec::Vec;

/// Disks released by CD deposition in the test scenes.
const N: usize = if cfg!(miri) { 1 } else { 6 };
/// Steps after the deposition.
const STEPS: usize = if cfg!(miri) { 1 } else { 5 };

fn def() -> GbBedDef {
    let mut d = gb_bed_def_default();
    d.width = if cfg!(miri) { 4.0 } else { 8.0 };
    d.seed = 7;
    d
}

fn cd_def() -> GbCdDef {
    let mut c = gb_cd_def_default();
    if cfg!(miri) {
        // Few sweeps, few steps: the pointer code is what Miri checks, not the solver.
        c.max_sweeps = 20;
        c.cold_max_sweeps = 20;
        c.settle_max_steps = 3;
        c.krylov = 0;
    }
    c
}

fn caps(d: &GbBedDef) -> (usize, usize) {
    let mut base = 0;
    // Safety: both pointers point to live locals.
    assert_eq!(unsafe { gb_bed_def_base_count(d, &mut base) }, GbStatus::Ok);
    let cap = base + N + 2;
    (cap, 3 * cap + 64)
}

fn cd_size(d: &GbBedDef, c: &GbCdDef, cap: usize, ccap: usize) -> usize {
    let mut n = 0;
    // Safety: every pointer points to a live local.
    assert_eq!(unsafe { gb_cd_size(d, c, cap, ccap, &mut n) }, GbStatus::Ok);
    n
}

/// 8-aligned memory owned by the test.
struct Mem(Vec<u64>);

impl Mem {
    fn new(bytes: usize) -> Mem {
        Mem(vec![0x5A5A_5A5A_5A5A_5A5A; bytes.div_ceil(8) + 1])
    }
    fn ptr(&mut self) -> *mut c_void {
        self.0.as_mut_ptr().cast()
    }
    fn memcpy(&self) -> Mem {
        let mut m = Mem(vec![0; self.0.len()]);
        // Safety: both buffers hold `len` words and do not overlap.
        unsafe { core::ptr::copy_nonoverlapping(self.0.as_ptr(), m.0.as_mut_ptr(), self.0.len()) };
        m
    }
}

/// A CD bed of the test scene with `ca` CA disks, then `n` CD disks and `steps` steps.
fn cd_bed(ca: usize, n: usize, steps: usize) -> (Mem, *mut GbCdBed) {
    let (d, c) = (def(), cd_def());
    let (cap, ccap) = caps(&d);
    let bytes = cd_size(&d, &c, cap, ccap);
    let mut m = Mem::new(bytes);
    let mut b = null_mut();
    // Safety: `m` holds `bytes` writable, 8-aligned bytes; the other pointers are live locals.
    let s = unsafe { gb_cd_init(m.ptr(), bytes, &d, &c, cap, ccap, ca, &mut b) };
    assert_eq!(s, GbStatus::Ok);
    assert_eq!(b.cast::<c_void>(), m.ptr());
    let mut run = GbRunSummary::default();
    // Safety: `b` is a live CD bed, `run` a live local.
    assert_eq!(unsafe { gb_cd_deposit(b, n, &mut run) }, GbStatus::Ok);
    assert_eq!(run.disks, n as u64);
    let mut st = GbStepStats::default();
    for _ in 0..steps {
        // Safety: as above.
        assert_eq!(unsafe { gb_cd_step(b, &mut st) }, GbStatus::Ok);
    }
    (m, b)
}

fn cd_hash(b: *const GbCdBed) -> u64 {
    let mut h = 0;
    // Safety: `b` is a live CD bed, `h` a live local.
    assert_eq!(unsafe { gb_cd_state_hash(b, &mut h) }, GbStatus::Ok);
    h
}

fn as_bed(b: *const GbCdBed) -> *const GbBed {
    let mut v = null();
    // Safety: `b` is a live CD bed, `v` a live local.
    assert_eq!(unsafe { gb_cd_as_bed(b, &mut v) }, GbStatus::Ok);
    v
}

/// The same scene through the kernel's Rust API, over `Vec` storage: (CD hash, bodies,
/// contact forces, net forces).
#[allow(clippy::type_complexity)]
fn kernel_reference(
    ca: usize,
    n: usize,
    steps: usize,
) -> (
    u64,
    Vec<kernel::cd::Body>,
    Vec<kernel::cd::ContactForce>,
    Vec<[f64; 3]>,
) {
    use kernel::cd::{Body, CdContact, CdLayout, CdMut, CdState, Slot};
    let d = def().to_kernel().unwrap();
    let c = cd_def().to_kernel().unwrap();
    let (cap, ccap) = caps(&def());
    let layout = CdLayout::for_def(&d, &c, cap, ccap).unwrap();
    let mut st = kernel::BedState::new(&d, &layout.bed).unwrap();
    let mut disks = vec![kernel::Disk::ZERO; cap];
    let mut next = vec![0u32; cap];
    let mut grid = vec![0u32; layout.bed.grid_words];
    let mut cst = CdState::new(&d, &c, &layout).unwrap();
    let mut bodies = vec![Body::ZERO; cap];
    let mut contacts = vec![CdContact::ZERO; ccap];
    let mut slots = vec![Slot::ZERO; ccap];
    let mut b =
        kernel::BedMut::init(&mut st, &mut disks, &mut next, &mut grid, &d, &layout.bed).unwrap();
    b.deposit(ca).unwrap();
    let mut m = CdMut::init(
        b,
        &mut cst,
        &mut bodies,
        &mut contacts,
        &mut slots,
        &c,
        &layout,
    )
    .unwrap();
    m.deposit(n).unwrap();
    for _ in 0..steps {
        m.step().unwrap();
    }
    let r = m.as_ref();
    let mut f = vec![kernel::cd::ContactForce::default(); r.contacts().len()];
    r.forces_into(&mut f);
    let mut net = vec![[0.0; 3]; r.bed().disks().len()];
    r.net_forces_into(&mut net);
    (r.state_hash(), r.bodies().to_vec(), f, net)
}

#[test]
fn cd_def_default_mirrors_the_kernel() {
    let c = gb_cd_def_default();
    assert_eq!(c.to_kernel(), Ok(kernel::CdDef::default()));
    assert_eq!(GbCdDef::from_kernel(&kernel::CdDef::default()), c);
    assert!(c.mu_s.is_infinite() && c.dt == 0.003 && c.gravity == 100.0 && c.v_max == 0.3);
    assert_eq!(gb_cd_align(), gb_bed_align());
    let mut bad = c;
    bad.cookie = 0;
    assert_eq!(bad.to_kernel(), Err(GbStatus::UninitializedDef));
    let mut bad = c;
    bad.rolling_radius = 4;
    assert_eq!(bad.to_kernel(), Err(GbStatus::InvalidEnum));
    let mut bad = c;
    bad.order = 3;
    assert_eq!(bad.to_kernel(), Err(GbStatus::InvalidEnum));
    for (v, k) in [
        (0, kernel::cd::RollingRadius::Candidate),
        (1, kernel::cd::RollingRadius::Reduced),
        (2, kernel::cd::RollingRadius::Mean),
        (3, kernel::cd::RollingRadius::Max),
    ] {
        let g = GbCdDef {
            rolling_radius: v,
            ..c
        };
        assert_eq!(g.to_kernel().unwrap().rolling_radius, k);
        assert_eq!(GbCdDef::from_kernel(&g.to_kernel().unwrap()), g);
    }
}

#[test]
fn abi_cd_bed_equals_kernel_cd_bed() {
    for ca in [0, 2] {
        let (_m, b) = cd_bed(ca, N, STEPS);
        let (h, bodies, forces, net) = kernel_reference(ca, N, STEPS);
        assert_eq!(cd_hash(b), h, "CD state hash, {ca} CA disks");
        let mut out = vec![GbBody::default(); bodies.len() + 3];
        let mut n = 0;
        // Safety: `out` holds `out.len()` bodies; `b` is live.
        let s = unsafe { gb_cd_bodies(b, out.as_mut_ptr(), out.len(), &mut n) };
        assert_eq!((s, n), (GbStatus::Ok, bodies.len()));
        for (g, k) in out.iter().zip(&bodies) {
            assert_eq!(*g, GbBody::from(*k));
        }
        let mut f = vec![GbContactForce::default(); forces.len()];
        // Safety: as above.
        let s = unsafe { gb_cd_forces(b, f.as_mut_ptr(), f.len(), &mut n) };
        assert_eq!((s, n), (GbStatus::Ok, forces.len()));
        for (g, k) in f.iter().zip(&forces) {
            assert_eq!(*g, GbContactForce::from(*k));
        }
        let mut nf = vec![GbNetForce::default(); net.len()];
        // Safety: as above.
        let s = unsafe { gb_cd_net_forces(b, nf.as_mut_ptr(), nf.len(), &mut n) };
        assert_eq!((s, n), (GbStatus::Ok, net.len()));
        for (g, k) in nf.iter().zip(&net) {
            assert_eq!([g.fx, g.fy, g.torque], *k);
        }
        let mut c = GbCdCounters::default();
        // Safety: as above.
        assert_eq!(unsafe { gb_cd_counters(b, &mut c) }, GbStatus::Ok);
        assert_eq!(c.released, N as u64);
        // The CA readers see the bed part.
        let mut len = 0;
        // Safety: as above.
        assert_eq!(unsafe { gb_bed_len(as_bed(b), &mut len) }, GbStatus::Ok);
        assert_eq!(len, bodies.len());
    }
}

#[test]
fn cd_size_is_exact_and_a_short_buffer_is_refused_untouched() {
    let (d, c) = (def(), cd_def());
    let (cap, ccap) = caps(&d);
    let bytes = cd_size(&d, &c, cap, ccap);
    assert_eq!(bytes % gb_cd_align(), 0);
    assert!(cd_size(&d, &c, cap, ccap + 1) > bytes);
    let mut m = Mem::new(bytes);
    let before = m.0.clone();
    let sentinel = core::ptr::NonNull::<GbCdBed>::dangling().as_ptr();
    let mut b = sentinel;
    // Safety: `m` holds more than `bytes - 1` bytes; `b` is a live local.
    let s = unsafe { gb_cd_init(m.ptr(), bytes - 1, &d, &c, cap, ccap, 0, &mut b) };
    assert_eq!(s, GbStatus::BufferTooSmall);
    assert_eq!(m.0, before);
    assert_eq!(b, sentinel);
    // Exactly `bytes`: the last word past them is never written.
    // Safety: as above, with `bytes` bytes.
    let s = unsafe { gb_cd_init(m.ptr(), bytes, &d, &c, cap, ccap, 0, &mut b) };
    assert_eq!(s, GbStatus::Ok);
    assert_eq!(*m.0.last().unwrap(), 0x5A5A_5A5A_5A5A_5A5A);
}

#[test]
fn refused_cd_calls_leave_the_bed_unchanged() {
    let (m, b) = cd_bed(0, N, 1);
    let h = cd_hash(b);
    let (d, c) = (def(), cd_def());
    let (cap, _) = caps(&d);
    let mut st = GbStepStats {
        sweeps: 77,
        ..Default::default()
    };
    let mut run = GbRunSummary {
        steps: 77,
        ..Default::default()
    };
    let mut bad = c;
    bad.dt = f64::NAN;
    // Safety: `b` is live; every other pointer is a live local or NULL.
    unsafe {
        assert_eq!(gb_cd_set_def(b, &bad), GbStatus::NonFinite);
        assert_eq!(gb_cd_step(b, null_mut()), GbStatus::NullArgument);
        assert_eq!(gb_cd_deposit(b, cap, &mut run), GbStatus::CapacityExceeded);
        assert_eq!(
            gb_cd_relax(b, null_mut(), 1, &mut GbRelaxSummary::default()),
            GbStatus::NullArgument
        );
        assert_eq!(
            gb_cd_step(b, b.cast::<u8>().add(64).cast()),
            GbStatus::InvalidArgument
        );
        assert_eq!(gb_cd_step(null_mut(), &mut st), GbStatus::NullArgument);
        assert_eq!(gb_bed_deposit(b.cast(), 1), GbStatus::WrongKind);
        let mut sz = 0;
        assert_eq!(
            crate::snapshot::gb_bed_snapshot_size(as_bed(b), &mut sz),
            GbStatus::WrongKind
        );
    }
    assert_eq!(cd_hash(b), h);
    assert_eq!((st.sweeps, run.steps), (77, 77));
    // It steps as a copy taken now does (the refused set_def changed nothing either).
    let mut copy = m.memcpy();
    let cb = copy.ptr().cast::<GbCdBed>();
    assert_eq!(cd_hash(cb), h);
    let mut s2 = GbStepStats::default();
    // Safety: both are live CD beds.
    unsafe {
        assert_eq!(gb_cd_step(b, &mut st), GbStatus::Ok);
        assert_eq!(gb_cd_step(cb, &mut s2), GbStatus::Ok);
    }
    assert_eq!(cd_hash(b), cd_hash(cb));
    assert_eq!(st, s2);
    drop(m);
}

#[test]
fn set_def_changes_the_definition_and_a_refused_one_does_not() {
    let (_m, b) = cd_bed(0, 0, 0);
    let mut i0 = GbCdInfo::default();
    // Safety: `b` is live, `i0` a live local.
    assert_eq!(unsafe { gb_cd_info(b, &mut i0) }, GbStatus::Ok);
    let mut c = cd_def();
    c.dt = 0.001;
    // Safety: as above.
    assert_eq!(unsafe { gb_cd_set_def(b, &c) }, GbStatus::Ok);
    let mut i1 = GbCdInfo::default();
    // Safety: as above.
    assert_eq!(unsafe { gb_cd_info(b, &mut i1) }, GbStatus::Ok);
    assert!(i1.alert_distance < i0.alert_distance);
    c.theta = 2.0;
    // Safety: as above.
    assert_eq!(unsafe { gb_cd_set_def(b, &c) }, GbStatus::InvalidArgument);
    let mut i2 = GbCdInfo::default();
    // Safety: as above.
    assert_eq!(unsafe { gb_cd_info(b, &mut i2) }, GbStatus::Ok);
    assert_eq!(i2, i1);
}

#[test]
fn a_contact_capacity_refusal_is_reported_and_changes_nothing() {
    let (d, c) = (def(), cd_def());
    let (cap, _) = caps(&d);
    let bytes = cd_size(&d, &c, cap, 1);
    let mut m = Mem::new(bytes);
    let mut b = null_mut();
    // Safety: `m` holds `bytes` bytes; the other pointers are live locals.
    let s = unsafe { gb_cd_init(m.ptr(), bytes, &d, &c, cap, 1, 2, &mut b) };
    assert_eq!(s, GbStatus::Ok);
    let h = cd_hash(b);
    let mut st = GbStepStats::default();
    // Safety: `b` is live.
    let s = unsafe { gb_cd_step(b, &mut st) };
    assert_eq!(s, GbStatus::ContactCapacityExceeded);
    assert_eq!(cd_hash(b), h);
    let mut i = GbCdInfo::default();
    // Safety: as above.
    assert_eq!(unsafe { gb_cd_info(b, &mut i) }, GbStatus::Ok);
    assert!(i.contacts_needed > 1);
}

#[test]
fn a_ca_bed_is_refused_by_the_cd_functions() {
    let d = def();
    let (cap, _) = caps(&d);
    let mut bytes = 0;
    // Safety: live locals.
    assert_eq!(unsafe { gb_bed_size(&d, cap, &mut bytes) }, GbStatus::Ok);
    let mut m = Mem::new(bytes);
    let mut b = null_mut();
    // Safety: `m` holds `bytes` bytes; live locals.
    let s = unsafe { gb_bed_init(m.ptr(), bytes, &d, cap, &mut b) };
    assert_eq!(s, GbStatus::Ok);
    let mut h = 0;
    // Safety: `b` is a live CA bed: the CD functions must refuse it without touching it.
    unsafe {
        assert_eq!(gb_cd_state_hash(b.cast(), &mut h), GbStatus::WrongKind);
        assert_eq!(
            gb_cd_step(b.cast(), &mut GbStepStats::default()),
            GbStatus::WrongKind
        );
        assert_eq!(gb_cd_deinit(b.cast()), GbStatus::WrongKind);
    }
    assert_eq!(h, 0);
}

fn counters(b: *const GbCdBed) -> GbCdCounters {
    let mut k = GbCdCounters::default();
    // Safety: `b` is a live CD bed, `k` a live local.
    assert_eq!(unsafe { gb_cd_counters(b, &mut k) }, GbStatus::Ok);
    k
}

fn bodies(b: *const GbCdBed) -> Vec<GbBody> {
    let mut v = vec![GbBody::default(); 64];
    let mut n = 0;
    // Safety: `b` is a live CD bed; `v` holds 64 bodies; `n` a live local.
    let s = unsafe { gb_cd_bodies(b, v.as_mut_ptr(), v.len(), &mut n) };
    assert_eq!(s, GbStatus::Ok);
    v.truncate(n);
    v
}

#[test]
fn release_and_run_until_settled_in_chunks_give_the_bits_of_deposit() {
    // Bed A deposits in one call; bed B releases each disk and settles it in chunks of 3 steps,
    // continuing on a memcpy'd copy of its block after every chunk (a cut while a disk falls).
    let (_ma, a) = cd_bed(0, N, 0);
    let (mut mb, b0) = cd_bed(0, 0, 0);
    let mut b = b0;
    let cap_steps = cd_def().settle_max_steps;
    for i in 0..N {
        let before = bodies(b).len();
        let mut k = usize::MAX;
        // Safety: `b` is a live CD bed, `k` a live local.
        assert_eq!(unsafe { gb_cd_release(b, &mut k) }, GbStatus::Ok);
        assert_eq!(k, before, "disk {i}: the index of the released disk");
        let mut left = cap_steps;
        while left > 0 {
            let (mut run, mut settled) = (GbRunSummary::default(), 7u32);
            let chunk = left.min(3);
            // Safety: as above.
            let s = unsafe { gb_cd_run_until_settled(b, chunk, &mut run, &mut settled) };
            assert_eq!(s, GbStatus::Ok);
            assert!(settled <= 1 && run.disks == 0);
            assert!(run.steps >= 1 && run.steps <= chunk as u64);
            left -= run.steps as u32;
            if settled == 1 {
                break;
            }
            assert_eq!(run.steps, chunk as u64, "stopped early without settling");
            let copy = mb.memcpy();
            mb = copy;
            b = mb.ptr().cast();
        }
    }
    let (ka, kb) = (counters(a), counters(b));
    // Only gb_cd_deposit counts a disk that reached the settle cap.
    assert_eq!(
        GbCdCounters {
            settle_cap_hits: ka.settle_cap_hits,
            ..kb
        },
        ka
    );
    assert_eq!(bodies(a), bodies(b));
    let (mut ha, mut hb) = (0, 0);
    // Safety: both are live CD beds (viewed as beds), the hashes live locals.
    unsafe {
        assert_eq!(gb_bed_state_hash(as_bed(a), &mut ha), GbStatus::Ok);
        assert_eq!(gb_bed_state_hash(as_bed(b), &mut hb), GbStatus::Ok);
    }
    assert_eq!(ha, hb);
    if !cfg!(miri) {
        // The test scene settles every disk well inside the cap: then every bit agrees.
        assert_eq!(ka.settle_cap_hits, 0);
        assert_eq!(cd_hash(a), cd_hash(b));
    }
}

#[test]
fn refused_release_and_run_until_settled_change_nothing() {
    let (d, c) = (def(), cd_def());
    let (cap, _) = caps(&d);
    let (_m, b) = cd_bed(0, 1, 0);
    let h = cd_hash(b);
    let mut k = 77usize;
    let (mut run, mut settled) = (
        GbRunSummary {
            steps: 77,
            ..Default::default()
        },
        77u32,
    );
    // Safety: `b` is live; every other pointer is a live local, NULL, or inside the bed.
    unsafe {
        assert_eq!(gb_cd_release(b, null_mut()), GbStatus::NullArgument);
        assert_eq!(
            gb_cd_release(b, b.cast::<u8>().add(64).cast()),
            GbStatus::InvalidArgument
        );
        assert_eq!(gb_cd_release(null_mut(), &mut k), GbStatus::NullArgument);
        assert_eq!(
            gb_cd_run_until_settled(b, 5, null_mut(), &mut settled),
            GbStatus::NullArgument
        );
        assert_eq!(
            gb_cd_run_until_settled(b, 5, &mut run, null_mut()),
            GbStatus::NullArgument
        );
        assert_eq!(
            gb_cd_run_until_settled(b, 5, &mut run, b.cast::<u8>().add(64).cast()),
            GbStatus::InvalidArgument
        );
    }
    assert_eq!(cd_hash(b), h);
    assert_eq!((k, run.steps, settled), (77, 77, 77));
    // No step asked: nothing done, not settled.
    // Safety: as above.
    let s = unsafe { gb_cd_run_until_settled(b, 0, &mut run, &mut settled) };
    assert_eq!(s, GbStatus::Ok);
    assert_eq!((run.steps, settled), (0, 0));
    assert_eq!(cd_hash(b), h);
    // A full bed: no place left, nothing released.
    let mut full = GbRunSummary::default();
    let left = cap - bodies(b).len();
    // Safety: as above.
    unsafe {
        assert_eq!(gb_cd_deposit(b, left, &mut full), GbStatus::Ok);
    }
    let hf = cd_hash(b);
    // Safety: as above.
    let s = unsafe { gb_cd_release(b, &mut k) };
    assert_eq!(s, GbStatus::CapacityExceeded);
    assert_eq!((k, cd_hash(b)), (77, hf));
    // Contact capacity: the step is refused, no output written.
    let bytes = cd_size(&d, &c, cap, 1);
    let mut m = Mem::new(bytes);
    let mut t = null_mut();
    // Safety: `m` holds `bytes` bytes; the other pointers are live locals.
    let s = unsafe { gb_cd_init(m.ptr(), bytes, &d, &c, cap, 1, 2, &mut t) };
    assert_eq!(s, GbStatus::Ok);
    let ht = cd_hash(t);
    run.steps = 77;
    settled = 77;
    // Safety: `t` is live.
    let s = unsafe { gb_cd_run_until_settled(t, 5, &mut run, &mut settled) };
    assert_eq!(s, GbStatus::ContactCapacityExceeded);
    assert_eq!((run.steps, settled, cd_hash(t)), (77, 77, ht));
}
