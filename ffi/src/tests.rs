// SPDX-License-Identifier: MIT OR Apache-2.0
//! Rust-side tests of the C ABI: every entry point called the way C calls it (raw pointers),
//! with NULLs, bad enums and cookies, tiny and misaligned buffers, exhausted capacity and
//! memory that never held a bed. Each failing call is checked for its status, for leaving its
//! outputs untouched and for leaving the bed unchanged (byte for byte and by state hash).
//!
//! Scenes are small, and tiny under Miri (`cfg(miri)`), so `cargo +nightly miri test -p
//! granbed-ffi` can check the pointer code for undefined behaviour.

use crate::bed::*;
use crate::def::*;
use crate::metrics::*;
use crate::snapshot::*;
use crate::status::*;
use core::ffi::{CStr, c_void};
use core::ptr::{null, null_mut};
use std::vec;
use std::vec::Vec;

/// A bad-input case: how to spoil a definition, and the status that must come back.
type Case<T> = (fn(&mut T), GbStatus);

/// Deposited disks of the test scenes.
const N: usize = if cfg!(miri) { 12 } else { 300 };

/// The test definition: the default, narrower under Miri.
fn def() -> GbBedDef {
    let mut d = gb_bed_def_default();
    if cfg!(miri) {
        d.width = 4.0;
    }
    d.seed = 7;
    d
}

fn base(d: &GbBedDef) -> usize {
    let mut n = usize::MAX;
    // Safety: both pointers point to live locals.
    assert_eq!(unsafe { gb_bed_def_base_count(d, &mut n) }, GbStatus::Ok);
    n
}

fn size(d: &GbBedDef, cap: usize) -> usize {
    let mut n = 0;
    // Safety: both pointers point to live locals.
    assert_eq!(unsafe { gb_bed_size(d, cap, &mut n) }, GbStatus::Ok);
    n
}

/// Bed memory owned by the test: `u64` words, so 8-byte aligned.
struct Mem(Vec<u64>);

impl Mem {
    fn new(bytes: usize) -> Mem {
        Mem(vec![0x5A5A_5A5A_5A5A_5A5A; bytes.div_ceil(8) + 1])
    }
    fn ptr(&mut self) -> *mut c_void {
        self.0.as_mut_ptr().cast()
    }
    /// The bytes of the buffer, except the `BedState` of a bed placed at its start: a typed
    /// Rust value whose padding bytes are uninitialised (Miri rightly refuses to read them).
    /// The state is compared through the state hash instead.
    fn bytes(&self) -> Vec<u8> {
        let all = self.0.len() * 8;
        let state = core::mem::size_of::<Header>()..plan(KIND_CA, 0, 0).unwrap().disks_off;
        let p = self.0.as_ptr().cast::<u8>();
        (0..all)
            .filter(|k| !state.contains(k))
            // Safety: k < the buffer's length in bytes; every byte outside the state is
            // initialised (fill pattern, header, zeroed or written arrays).
            .map(|k| unsafe { p.add(k).read() })
            .collect()
    }
    /// A byte copy of the buffer, as C's `memcpy` makes it (untyped, padding included).
    fn memcpy(&self) -> Mem {
        let mut m = Mem(vec![0; self.0.len()]);
        // Safety: both buffers hold `len` words and do not overlap.
        unsafe { core::ptr::copy_nonoverlapping(self.0.as_ptr(), m.0.as_mut_ptr(), self.0.len()) };
        m
    }
}

/// A bed of the test scene with `n` deposited disks, in its own memory.
fn bed(n: usize) -> (Mem, *mut GbBed) {
    let d = def();
    let cap = base(&d) + N;
    let bytes = size(&d, cap);
    let mut m = Mem::new(bytes);
    let mut b = null_mut();
    // Safety: `m` holds `bytes` writable bytes, aligned to 8; `b` is a live local.
    let s = unsafe { gb_bed_init(m.ptr(), bytes, &d, cap, &mut b) };
    assert_eq!(s, GbStatus::Ok);
    // Safety: `b` is a live bed.
    assert_eq!(unsafe { gb_bed_deposit(b, n) }, GbStatus::Ok);
    (m, b)
}

fn hash(b: *const GbBed) -> u64 {
    let mut h = 0;
    // Safety: `b` is a live bed, `h` a live local.
    assert_eq!(unsafe { gb_bed_state_hash(b, &mut h) }, GbStatus::Ok);
    h
}

fn len(b: *const GbBed) -> usize {
    let mut n = 0;
    // Safety: `b` is a live bed, `n` a live local.
    assert_eq!(unsafe { gb_bed_len(b, &mut n) }, GbStatus::Ok);
    n
}

/// The same scene through the kernel's Rust API, over `Vec` storage.
fn kernel_reference(n: usize) -> (u64, Vec<kernel::Disk>, kernel::Metrics) {
    let d = def().to_kernel().unwrap();
    let layout = kernel::Layout::for_def(&d, d.base_count() + N).unwrap();
    let mut st = kernel::BedState::new(&d, &layout).unwrap();
    let mut disks = vec![kernel::Disk::ZERO; layout.capacity];
    let mut next = vec![0u32; layout.capacity];
    let mut grid = vec![0u32; layout.grid_words];
    let mut b =
        kernel::BedMut::init(&mut st, &mut disks, &mut next, &mut grid, &d, &layout).unwrap();
    b.deposit(n).unwrap();
    let r = b.as_ref();
    let m = kernel::metrics::measure(&r, &Default::default()).unwrap();
    (r.state_hash(), r.disks().to_vec(), m)
}

#[test]
fn defaults_mirror_the_kernel() {
    let d = gb_bed_def_default();
    assert_eq!(d.to_kernel(), Ok(kernel::BedDef::default()));
    assert_eq!(d.cookie, BED_DEF_COOKIE);
    assert_eq!(
        (d.lateral, d.bottom),
        (GbLateral::Periodic as u32, GbBottom::BaseRow as u32)
    );
    let m = gb_metrics_def_default();
    assert_eq!(m.to_kernel(), Ok(kernel::MetricsDef::default()));
    assert_eq!((m.cookie, m.reserved), (METRICS_DEF_COOKIE, 0));
    assert_eq!(base(&gb_bed_def_default()), 32);
}

#[test]
fn status_numbers_and_texts() {
    use kernel::Error::*;
    for e in [
        NonFinite,
        ThetaOutOfRange,
        InvalidRadius,
        WidthTooSmall,
        WidthNotMultiple,
        InvalidArgument,
        CapacityExceeded,
        StorageTooSmall,
        BandEmpty,
        BadSnapshot,
        Invariant(kernel::Invariant::Overlap),
    ] {
        let s = GbStatus::from(e);
        assert!(
            (100..200).contains(&(s as u32)),
            "{e:?} outside the kernel block"
        );
        // Safety: gb_status_string returns a static NUL-terminated string.
        let t = unsafe { CStr::from_ptr(gb_status_string(s as u32)) };
        assert_eq!(t.to_str().unwrap(), e.as_str(), "text of {e:?}");
    }
    // A feature the build leaves out (kernel Error::Unsupported) is GB_STATUS_UNSUPPORTED.
    assert_eq!(GbStatus::from(Unsupported), GbStatus::Unsupported);
    let mut seen = Vec::new();
    for s in ALL_STATUSES {
        assert!(!seen.contains(&(s as u32)), "status number reused: {s:?}");
        seen.push(s as u32);
        assert_eq!(GbStatus::from_u32(s as u32), Some(s));
    }
    assert_eq!(GbStatus::Ok as u32, 0);
    for v in [11, 99, 111, 1000, u32::MAX] {
        // Safety: as above.
        let t = unsafe { CStr::from_ptr(gb_status_string(v)) };
        assert_eq!(t.to_bytes(), b"unknown status");
    }
    // Safety: gb_version returns a static NUL-terminated string.
    let v = unsafe { CStr::from_ptr(gb_version()) };
    assert_eq!(v.to_str().unwrap(), env!("CARGO_PKG_VERSION"));
}

#[test]
fn abi_bed_equals_kernel_bed() {
    let (kh, kdisks, km) = kernel_reference(N);
    let (_m, b) = bed(N);
    assert_eq!(hash(b), kh);
    let mut out = vec![GbDisk::default(); kdisks.len()];
    let mut n = 0;
    // Safety: `out` holds `out.len()` disks, `n` is a live local, `b` a live bed.
    let s = unsafe { gb_bed_disks(b, out.as_mut_ptr(), out.len(), &mut n) };
    assert_eq!(s, GbStatus::Ok);
    assert_eq!(n, kdisks.len());
    for (o, k) in out.iter().zip(&kdisks) {
        assert_eq!(
            (o.x.to_bits(), o.y.to_bits(), o.r.to_bits()),
            (k.x.to_bits(), k.y.to_bits(), k.r.to_bits())
        );
    }
    let md = gb_metrics_def_default();
    let mut m = core::mem::MaybeUninit::<GbMetrics>::uninit();
    // Safety: pointers to live locals; `m` is written on success.
    let s = unsafe { gb_bed_measure(b, &md, m.as_mut_ptr()) };
    assert_eq!(s, GbStatus::Ok);
    // Safety: written by the successful call above.
    let m = unsafe { m.assume_init() };
    let km = GbMetrics::from(km);
    // Compare bit patterns (NaN-safe): the ABI must pass the kernel's numbers through unchanged.
    assert_eq!(format!("{m:?}"), format!("{km:?}"));
    assert_eq!(m.deposited as usize, N);
    let c = m.counters;
    assert_eq!(
        c.stuck_first + c.stuck_after_fall + c.stuck_second + c.local_min + c.floor,
        N as u64
    );
    let (mut cap, mut nb) = (0, 0);
    // Safety: pointers to live locals.
    unsafe {
        assert_eq!(gb_bed_capacity(b, &mut cap), GbStatus::Ok);
        assert_eq!(gb_bed_base_count(b, &mut nb), GbStatus::Ok);
    }
    assert_eq!(
        (cap, nb, len(b)),
        (base(&def()) + N, base(&def()), base(&def()) + N)
    );
    let mut gc = GbCounters::default();
    // Safety: pointers to live locals.
    assert_eq!(unsafe { gb_bed_counters(b, &mut gc) }, GbStatus::Ok);
    assert_eq!(gc, m.counters);
}

#[test]
fn size_is_exact_and_a_short_buffer_is_refused_untouched() {
    let d = def();
    let cap = base(&d) + N;
    let bytes = size(&d, cap);
    assert_eq!(bytes % gb_bed_align(), 0);
    assert!(gb_bed_align().is_power_of_two() && gb_bed_align() >= 8);
    let mut m = Mem::new(bytes);
    let before = m.bytes();
    let mut b = core::ptr::dangling_mut::<GbBed>();
    // Safety: `m` has more than `bytes - 1` bytes; `b` is a live local.
    let s = unsafe { gb_bed_init(m.ptr(), bytes - 1, &d, cap, &mut b) };
    assert_eq!(s, GbStatus::BufferTooSmall);
    assert_eq!((m.bytes(), b), (before, core::ptr::dangling_mut::<GbBed>()));
    // Safety: as above, with the exact size.
    let s = unsafe { gb_bed_init(m.ptr(), bytes, &d, cap, &mut b) };
    assert_eq!(s, GbStatus::Ok);
    assert_eq!(b.cast::<c_void>(), m.ptr());
    // The bed uses exactly `bytes`: the word after it is untouched.
    assert_eq!(m.0[bytes / 8], 0x5A5A_5A5A_5A5A_5A5A);
}

#[test]
fn null_arguments() {
    let (mut m, b) = bed(N / 2);
    let h = hash(b);
    let d = def();
    let md = gb_metrics_def_default();
    let nb = GbStatus::NullArgument;
    let mut sz = 77usize;
    let mut u = 77u64;
    let mut out_bed = core::ptr::dangling_mut::<GbBed>();
    let mut other = Mem::new(size(&d, base(&d) + N));
    // Safety: every non-NULL pointer points to a live local or bed; NULLs are refused.
    unsafe {
        assert_eq!(gb_bed_def_base_count(null(), &mut sz), nb);
        assert_eq!(gb_bed_def_base_count(&d, null_mut()), nb);
        assert_eq!(gb_bed_size(null(), 100, &mut sz), nb);
        assert_eq!(gb_bed_size(&d, 100, null_mut()), nb);
        assert_eq!(gb_bed_init(null_mut(), 1 << 20, &d, 100, &mut out_bed), nb);
        assert_eq!(
            gb_bed_init(other.ptr(), 1 << 20, null(), 100, &mut out_bed),
            nb
        );
        assert_eq!(gb_bed_init(other.ptr(), 1 << 20, &d, 100, null_mut()), nb);
        assert_eq!(gb_bed_deposit(null_mut(), 1), nb);
        assert_eq!(gb_bed_deinit(null_mut()), nb);
        assert_eq!(gb_bed_len(null(), &mut sz), nb);
        assert_eq!(gb_bed_len(b, null_mut()), nb);
        assert_eq!(gb_bed_capacity(null(), &mut sz), nb);
        assert_eq!(gb_bed_capacity(b, null_mut()), nb);
        assert_eq!(gb_bed_base_count(null(), &mut sz), nb);
        assert_eq!(gb_bed_base_count(b, null_mut()), nb);
        assert_eq!(gb_bed_counters(null(), &mut GbCounters::default()), nb);
        assert_eq!(gb_bed_counters(b, null_mut()), nb);
        assert_eq!(gb_bed_state_hash(null(), &mut u), nb);
        assert_eq!(gb_bed_state_hash(b, null_mut()), nb);
        let mut disks = [GbDisk::default(); 4];
        assert_eq!(gb_bed_disks(null(), disks.as_mut_ptr(), 4, &mut sz), nb);
        assert_eq!(gb_bed_disks(b, null_mut(), 4, &mut sz), nb);
        assert_eq!(gb_bed_disks(b, disks.as_mut_ptr(), 4, null_mut()), nb);
        let mut gm = core::mem::MaybeUninit::<GbMetrics>::uninit();
        assert_eq!(gb_bed_measure(null(), &md, gm.as_mut_ptr()), nb);
        assert_eq!(gb_bed_measure(b, null(), gm.as_mut_ptr()), nb);
        assert_eq!(gb_bed_measure(b, &md, null_mut()), nb);
        let mut cs = [GbContact::default(); 4];
        assert_eq!(
            gb_bed_contacts(null(), &md, cs.as_mut_ptr(), 4, &mut sz),
            nb
        );
        assert_eq!(gb_bed_contacts(b, null(), cs.as_mut_ptr(), 4, &mut sz), nb);
        assert_eq!(gb_bed_contacts(b, &md, null_mut(), 4, &mut sz), nb);
        assert_eq!(gb_bed_contacts(b, &md, cs.as_mut_ptr(), 4, null_mut()), nb);
        let mut bins = [9u64; 4];
        assert_eq!(
            gb_bed_angle_histogram(null(), &md, bins.as_mut_ptr(), 4, &mut u),
            nb
        );
        assert_eq!(
            gb_bed_angle_histogram(b, null(), bins.as_mut_ptr(), 4, &mut u),
            nb
        );
        assert_eq!(gb_bed_angle_histogram(b, &md, null_mut(), 4, &mut u), nb);
        assert_eq!(
            gb_bed_angle_histogram(b, &md, bins.as_mut_ptr(), 4, null_mut()),
            nb
        );
        assert_eq!(bins, [9; 4]);
        assert_eq!(disks, [GbDisk::default(); 4]);
        assert_eq!(cs, [GbContact::default(); 4]);
    }
    assert_eq!(
        (sz, u, out_bed),
        (77, 77, core::ptr::dangling_mut::<GbBed>())
    );
    assert_eq!(hash(b), h);
    let _ = m.ptr();
}

#[test]
fn misaligned_pointers() {
    let (mut m, b) = bed(N / 2);
    let h = hash(b);
    let d = def();
    let md = gb_metrics_def_default();
    let ma = GbStatus::Misaligned;
    let mut words = [0u64; 64];
    let odd = words.as_mut_ptr().cast::<u8>().wrapping_add(4);
    let cap = base(&d) + N;
    let bytes = size(&d, cap);
    let mut other = Mem::new(bytes + 16);
    let mut out_bed = core::ptr::dangling_mut::<GbBed>();
    // Safety: every pointer is inside a live buffer (`words`, `other`, the bed); the misaligned
    // ones are refused before any access.
    unsafe {
        let mem4 = other.ptr().cast::<u8>().add(4).cast::<c_void>();
        assert_eq!(gb_bed_init(mem4, bytes + 8, &d, cap, &mut out_bed), ma);
        assert_eq!(gb_bed_init(other.ptr(), bytes, &d, cap, odd.cast()), ma);
        assert_eq!(
            gb_bed_init(other.ptr(), bytes, odd.cast(), cap, &mut out_bed),
            ma
        );
        assert_eq!(gb_bed_size(odd.cast(), cap, &mut 0), ma);
        assert_eq!(gb_bed_size(&d, cap, odd.cast()), ma);
        assert_eq!(gb_bed_len(b, odd.cast()), ma);
        assert_eq!(gb_bed_state_hash(b, odd.cast()), ma);
        assert_eq!(gb_bed_counters(b, odd.cast()), ma);
        assert_eq!(gb_bed_disks(b, odd.cast(), 8, &mut 0), ma);
        assert_eq!(gb_bed_measure(b, &md, odd.cast()), ma);
        assert_eq!(gb_bed_measure(b, odd.cast(), &mut core::mem::zeroed()), ma);
        assert_eq!(gb_bed_contacts(b, &md, odd.cast(), 8, &mut 0), ma);
        assert_eq!(gb_bed_angle_histogram(b, &md, odd.cast(), 8, &mut 0), ma);
        let bed4 = b.cast::<u8>().add(4).cast::<GbBed>();
        assert_eq!(gb_bed_deposit(bed4, 1), ma);
        assert_eq!(gb_bed_len(bed4, &mut 0), ma);
        assert_eq!(gb_bed_deinit(bed4), ma);
    }
    assert_eq!(words, [0; 64]);
    assert_eq!(out_bed, core::ptr::dangling_mut::<GbBed>());
    assert_eq!(hash(b), h);
    let _ = m.ptr();
}

#[test]
fn bad_definitions_are_refused_and_leave_the_bed_intact() {
    let (mut m, b) = bed(N / 2);
    let h = hash(b);
    let snapshot = m.bytes();
    let cap = base(&def()) + N;
    let cases: &[Case<GbBedDef>] = &[
        (|d| d.cookie = 0, GbStatus::UninitializedDef),
        (
            |d| d.cookie = BED_DEF_COOKIE + 1,
            GbStatus::UninitializedDef,
        ),
        (|d| d.lateral = 2, GbStatus::InvalidEnum),
        (|d| d.lateral = u32::MAX, GbStatus::InvalidEnum),
        (|d| d.bottom = 2, GbStatus::InvalidEnum),
        (|d| d.width = f64::NAN, GbStatus::NonFinite),
        (|d| d.radius = f64::INFINITY, GbStatus::NonFinite),
        (|d| d.theta_c_deg = f64::NEG_INFINITY, GbStatus::NonFinite),
        (|d| d.theta_c_deg = -0.001, GbStatus::ThetaOutOfRange),
        (|d| d.theta_c_deg = 90.001, GbStatus::ThetaOutOfRange),
        (|d| d.radius = -0.5, GbStatus::InvalidRadius),
        (|d| d.radius = 0.0, GbStatus::InvalidRadius),
        (|d| d.base_radius = -1.0, GbStatus::InvalidRadius),
        (|d| d.radius_max = 0.25, GbStatus::InvalidRadius),
        (|d| d.width = 1.0, GbStatus::WidthTooSmall),
        (|d| d.width = -32.0, GbStatus::WidthTooSmall),
        (|d| d.width = 32.5, GbStatus::WidthNotMultiple),
        (|d| d.width = 1e8, GbStatus::InvalidArgument),
    ];
    for (k, (f, want)) in cases.iter().enumerate() {
        let mut d = def();
        f(&mut d);
        let (mut sz, mut out_bed) = (77usize, core::ptr::dangling_mut::<GbBed>());
        // Safety: pointers to live locals and to the live bed's own memory (a re-init there
        // must leave it intact when refused).
        unsafe {
            assert_eq!(gb_bed_size(&d, cap, &mut sz), *want, "size, case {k}");
            assert_eq!(
                gb_bed_def_base_count(&d, &mut sz),
                *want,
                "base_count, case {k}"
            );
            assert_eq!(
                gb_bed_init(m.ptr(), 1 << 24, &d, cap, &mut out_bed),
                *want,
                "init, case {k}"
            );
        }
        assert_eq!(
            (sz, out_bed),
            (77, core::ptr::dangling_mut::<GbBed>()),
            "outputs written, case {k}"
        );
    }
    let d = def();
    let mut sz = 77;
    let mut out_bed = core::ptr::dangling_mut::<GbBed>();
    // Safety: as above.
    unsafe {
        assert_eq!(
            gb_bed_size(&d, base(&d) - 1, &mut sz),
            GbStatus::InvalidArgument
        );
        assert_eq!(
            gb_bed_size(&d, usize::MAX, &mut sz),
            GbStatus::InvalidArgument
        );
        assert_eq!(
            gb_bed_init(m.ptr(), 1 << 24, &d, base(&d) - 1, &mut out_bed),
            GbStatus::InvalidArgument
        );
    }
    assert_eq!((sz, out_bed), (77, core::ptr::dangling_mut::<GbBed>()));
    assert_eq!(m.bytes(), snapshot, "a refused init wrote into the bed");
    assert_eq!(hash(b), h);
}

#[test]
fn capacity_exhausted_is_all_or_nothing() {
    let (m, b) = bed(N - 3);
    let h = hash(b);
    let snapshot = m.bytes();
    // Safety: `b` is a live bed.
    unsafe {
        assert_eq!(gb_bed_deposit(b, 4), GbStatus::CapacityExceeded);
        assert_eq!(gb_bed_deposit(b, usize::MAX), GbStatus::CapacityExceeded);
    }
    assert_eq!((m.bytes(), hash(b)), (snapshot, h));
    // Safety: as above.
    unsafe {
        assert_eq!(gb_bed_deposit(b, 0), GbStatus::Ok);
        assert_eq!(hash(b), h);
        assert_eq!(gb_bed_deposit(b, 3), GbStatus::Ok);
        assert_eq!(gb_bed_deposit(b, 1), GbStatus::CapacityExceeded);
    }
    assert_eq!(len(b), base(&def()) + N);
}

#[test]
fn memory_that_is_not_a_bed() {
    let ni = GbStatus::NotInitialized;
    let mut zeros = Mem::new(4096);
    zeros.0.fill(0);
    let fake = zeros.ptr().cast::<GbBed>();
    let mut sz = 77;
    // Safety: `zeros` is 4 KiB of memory the test owns; a zero magic stops every call.
    unsafe {
        assert_eq!(gb_bed_deposit(fake, 1), ni);
        assert_eq!(gb_bed_len(fake, &mut sz), ni);
        assert_eq!(gb_bed_deinit(fake), ni);
    }
    // The right magic with a corrupted header (kind, format, sizes, offsets) is refused too.
    let (_m, b) = bed(N / 2);
    let h = hash(b);
    let words = b.cast::<u64>();
    for word in 0..8 {
        let flip = if word == 0 { 1u64 << 32 } else { 0x40 };
        // Safety: `words` points to the start of the test's own bed block (8-aligned, at least
        // 8 words); the header check reads only the header. The flip is undone after.
        unsafe {
            *words.add(word) ^= flip;
            assert_eq!(gb_bed_len(b, &mut sz), ni, "corrupt header word {word}");
            assert_eq!(gb_bed_deposit(b, 1), ni, "corrupt header word {word}");
            *words.add(word) ^= flip;
        }
    }
    assert_eq!(hash(b), h);
    // After deinit the same pointer is refused.
    // Safety: `b` is a live bed, then a released one.
    unsafe {
        assert_eq!(gb_bed_deinit(b), GbStatus::Ok);
        assert_eq!(gb_bed_deposit(b, 1), ni);
        assert_eq!(gb_bed_state_hash(b, &mut 0), ni);
        assert_eq!(gb_bed_deinit(b), ni);
    }
    assert_eq!(sz, 77);
}

#[test]
fn buffers_query_too_small_and_exact() {
    let (_m, b) = bed(N / 2);
    let md = gb_metrics_def_default();
    let n = len(b);
    let mut cnt = 0usize;
    // Safety: pointers to live locals; NULL buffers with capacity 0 are the query form.
    unsafe {
        assert_eq!(gb_bed_disks(b, null_mut(), 0, &mut cnt), GbStatus::Ok);
        assert_eq!(cnt, n);
        let mut small = vec![
            GbDisk {
                x: 9.0,
                y: 9.0,
                r: 9.0
            };
            n - 1
        ];
        cnt = 77;
        assert_eq!(
            gb_bed_disks(b, small.as_mut_ptr(), small.len(), &mut cnt),
            GbStatus::BufferTooSmall
        );
        assert!(small.iter().all(|d| d.x == 9.0) && cnt == 77);
        assert_eq!(
            gb_bed_disks(b, small.as_mut_ptr(), 0, &mut cnt),
            GbStatus::BufferTooSmall
        );

        let mut nc = 0usize;
        assert_eq!(
            gb_bed_contacts(b, &md, null_mut(), 0, &mut nc),
            GbStatus::Ok
        );
        let mut gm = core::mem::MaybeUninit::<GbMetrics>::uninit();
        assert_eq!(gb_bed_measure(b, &md, gm.as_mut_ptr()), GbStatus::Ok);
        let gm = gm.assume_init();
        assert_eq!(nc as u64, gm.contacts);
        let marker = GbContact {
            nx: 9.0,
            ny: 9.0,
            i: 9,
            j: 9,
        };
        let mut cs = vec![marker; nc + 1];
        cnt = 77;
        assert_eq!(
            gb_bed_contacts(b, &md, cs.as_mut_ptr(), nc - 1, &mut cnt),
            GbStatus::BufferTooSmall
        );
        assert!(cs.iter().all(|c| *c == marker) && cnt == 77);
        assert_eq!(
            gb_bed_contacts(b, &md, cs.as_mut_ptr(), nc + 1, &mut cnt),
            GbStatus::Ok
        );
        assert_eq!(cnt, nc);
        assert_eq!(cs[nc], marker, "wrote past the count");
        for c in &cs[..nc] {
            assert!(c.ny >= 0.0 && ((c.nx * c.nx + c.ny * c.ny) - 1.0).abs() < 1e-12);
            assert!((c.i as usize) < n && (c.j as usize) < n && c.i != c.j);
        }

        let mut total = 0u64;
        assert_eq!(
            gb_bed_angle_histogram(b, &md, null_mut(), 0, &mut total),
            GbStatus::Ok
        );
        assert_eq!(total, gm.contacts);
        let mut bins = [u64::MAX; 18];
        assert_eq!(
            gb_bed_angle_histogram(b, &md, bins.as_mut_ptr(), 18, &mut total),
            GbStatus::Ok
        );
        assert_eq!(bins.iter().sum::<u64>(), total);
    }
}

#[test]
fn bad_metric_definitions() {
    let (_m, b) = bed(N / 2);
    let cases: &[Case<GbMetricsDef>] = &[
        (|d| d.cookie = 0, GbStatus::UninitializedDef),
        (|d| d.band = 2, GbStatus::InvalidEnum),
        (|d| d.contact_tol = f64::NAN, GbStatus::NonFinite),
        (|d| d.contact_tol = f64::INFINITY, GbStatus::NonFinite),
        (|d| d.contact_tol = -1e-6, GbStatus::InvalidArgument),
        (|d| d.contact_tol = 0.1, GbStatus::InvalidArgument),
        (|d| d.samples_per_d = 0, GbStatus::InvalidArgument),
        (|d| d.reserved = 1, GbStatus::InvalidArgument),
    ];
    for (k, (f, want)) in cases.iter().enumerate() {
        let mut md = gb_metrics_def_default();
        f(&mut md);
        let mut bins = [7u64; 4];
        let (mut cnt, mut total) = (77usize, 77u64);
        let mut gm = GbMetrics::from(kernel_reference(1).2);
        gm.deposited = 12345;
        let before = gm;
        // Safety: pointers to live locals and the live bed.
        unsafe {
            assert_eq!(gb_bed_measure(b, &md, &mut gm), *want, "measure, case {k}");
            assert_eq!(
                gb_bed_contacts(b, &md, null_mut(), 0, &mut cnt),
                *want,
                "contacts, case {k}"
            );
            assert_eq!(
                gb_bed_angle_histogram(b, &md, bins.as_mut_ptr(), 4, &mut total),
                *want,
                "histogram, case {k}"
            );
        }
        assert_eq!(format!("{gm:?}"), format!("{before:?}"));
        assert_eq!(
            (bins, cnt, total),
            ([7; 4], 77, 77),
            "outputs written, case {k}"
        );
    }
}

#[test]
fn outputs_inside_the_bed_are_refused() {
    let (mut m, b) = bed(N / 2);
    let h = hash(b);
    let snapshot = m.bytes();
    let inside = m.ptr().cast::<u8>().wrapping_add(64);
    let md = gb_metrics_def_default();
    let d = def();
    // Safety: the pointers are inside the live bed; each call refuses them before writing.
    unsafe {
        assert_eq!(gb_bed_len(b, inside.cast()), GbStatus::InvalidArgument);
        assert_eq!(
            gb_bed_state_hash(b, inside.cast()),
            GbStatus::InvalidArgument
        );
        assert_eq!(
            gb_bed_measure(b, &md, inside.cast()),
            GbStatus::InvalidArgument
        );
        assert_eq!(
            gb_bed_disks(b, inside.cast(), 2, &mut 0),
            GbStatus::InvalidArgument
        );
        let before = m.ptr().cast::<GbDisk>().wrapping_sub(1);
        assert_eq!(
            gb_bed_disks(b, before, 2, &mut 0),
            GbStatus::InvalidArgument
        );
        let mut other = Mem::new(size(&d, base(&d) + N));
        let out_in_mem = other.ptr().cast::<u8>().add(8).cast::<*mut GbBed>();
        let s = gb_bed_init(other.ptr(), 1 << 24, &d, base(&d) + N, out_in_mem);
        assert_eq!(s, GbStatus::InvalidArgument);
    }
    assert_eq!((m.bytes(), hash(b)), (snapshot, h));
}

#[test]
fn a_bed_is_plain_data() {
    let (m, b) = bed(N / 2);
    let h = hash(b);
    let mut copy = m.memcpy();
    let c = copy.ptr().cast::<GbBed>();
    assert_eq!(hash(c), h);
    // Safety: `c` is a byte copy of a live bed in memory the test owns.
    assert_eq!(unsafe { gb_bed_deposit(c, N / 2) }, GbStatus::Ok);
    assert_eq!(hash(b), h, "depositing in the copy changed the original");
    // Safety: as above.
    assert_eq!(unsafe { gb_bed_deposit(b, N / 2) }, GbStatus::Ok);
    assert_eq!(hash(b), hash(c), "same bed, same continuation");
    assert_eq!(hash(b), kernel_reference(N).0);
}

/// A snapshot of the bed, checked for its size.
fn save_bed(b: *const GbBed) -> Vec<u8> {
    let mut n = 0;
    // Safety: live bed and locals; `buf` holds `n` bytes.
    unsafe {
        assert_eq!(gb_bed_snapshot_size(b, &mut n), GbStatus::Ok);
        let mut buf = vec![0u8; n];
        let mut w = 0;
        assert_eq!(
            gb_bed_snapshot_save(b, buf.as_mut_ptr().cast(), n, &mut w),
            GbStatus::Ok
        );
        assert_eq!(w, n);
        buf
    }
}

#[test]
fn snapshots_restore_into_fresh_memory_and_continue_bit_for_bit() {
    let d = def();
    let cap = base(&d) + N;
    let (m, b) = bed(N / 3);
    let h = hash(b);
    let snap = save_bed(b);
    let before = m.bytes();
    assert_eq!(hash(b), h, "save changed the bed");
    assert_eq!(m.bytes(), before);
    // Safety: live slices, locals and memory the test owns throughout.
    unsafe {
        let mut bytes = 0;
        assert_eq!(
            gb_bed_snapshot_restore_size(snap.as_ptr().cast(), snap.len(), 0, &mut bytes),
            GbStatus::Ok
        );
        assert_eq!(bytes, size(&d, cap), "saved capacity, same block");
        let mut fresh = Mem::new(bytes);
        let mut r = null_mut();
        let s = gb_bed_snapshot_restore(
            fresh.ptr(),
            bytes,
            snap.as_ptr().cast(),
            snap.len(),
            0,
            &mut r,
        );
        assert_eq!(s, GbStatus::Ok);
        assert_eq!(r.cast::<c_void>(), fresh.ptr());
        assert_eq!(hash(r), h);
        assert_eq!(gb_bed_deposit(r, N - N / 3), GbStatus::Ok);
        assert_eq!(
            hash(r),
            kernel_reference(N).0,
            "restored run continues bit for bit"
        );
        // A larger capacity continues the same way.
        assert_eq!(
            gb_bed_snapshot_restore_size(snap.as_ptr().cast(), snap.len(), cap + 7, &mut bytes),
            GbStatus::Ok
        );
        let mut big = Mem::new(bytes);
        let s = gb_bed_snapshot_restore(
            big.ptr(),
            bytes,
            snap.as_ptr().cast(),
            snap.len(),
            cap + 7,
            &mut r,
        );
        assert_eq!(s, GbStatus::Ok);
        assert_eq!(gb_bed_deposit(r, N - N / 3), GbStatus::Ok);
        assert_eq!(hash(r), kernel_reference(N).0);
        assert_eq!(gb_bed_deposit(r, 7), GbStatus::Ok);
    }
}

#[test]
fn bad_snapshots_are_refused_and_the_target_is_untouched() {
    let d = def();
    let (_m, b) = bed(N / 2);
    let snap = save_bed(b);
    let (mut live, lb) = bed(N / 4);
    let (h, before) = (hash(lb), live.bytes());
    let mut sentinel = core::ptr::without_provenance_mut::<GbBed>(0x77);
    let cases: Vec<(Vec<u8>, usize, GbStatus)> = vec![
        (snap[..snap.len() - 1].to_vec(), 0, GbStatus::BadSnapshot),
        (snap[..0].to_vec(), 0, GbStatus::BadSnapshot),
        (
            {
                let mut c = snap.clone();
                c[snap.len() / 2] ^= 4;
                c
            },
            0,
            GbStatus::BadSnapshot,
        ),
        (
            {
                let mut c = snap.clone();
                c[8] = 2; // version
                c
            },
            0,
            GbStatus::BadSnapshot,
        ),
        (
            snap.clone(),
            base(&d) + N / 2 - 1,
            GbStatus::CapacityExceeded,
        ),
        (snap.clone(), usize::MAX, GbStatus::InvalidArgument),
    ];
    for (bytes, cap, want) in &cases {
        let mut n = 77;
        // Safety: live slices, locals and memory the test owns.
        unsafe {
            assert_eq!(
                gb_bed_snapshot_restore_size(bytes.as_ptr().cast(), bytes.len(), *cap, &mut n),
                *want
            );
            let s = gb_bed_snapshot_restore(
                live.ptr(),
                live.0.len() * 8,
                bytes.as_ptr().cast(),
                bytes.len(),
                *cap,
                &mut sentinel,
            );
            assert_eq!(s, *want);
        }
        assert_eq!(n, 77);
        assert_eq!(sentinel, core::ptr::without_provenance_mut::<GbBed>(0x77));
        assert_eq!(
            (hash(lb), live.bytes()),
            (h, before.clone()),
            "target touched"
        );
    }
    // Safety: NULLs and short buffers are refused before anything is read or written.
    unsafe {
        let mut n = 77;
        assert_eq!(gb_bed_snapshot_size(null(), &mut n), GbStatus::NullArgument);
        assert_eq!(gb_bed_snapshot_size(b, null_mut()), GbStatus::NullArgument);
        assert_eq!(
            gb_bed_snapshot_save(b, null_mut(), 0, &mut n),
            GbStatus::BufferTooSmall
        );
        let mut small = vec![0u8; snap.len() - 1];
        assert_eq!(
            gb_bed_snapshot_save(b, small.as_mut_ptr().cast(), small.len(), &mut n),
            GbStatus::BufferTooSmall
        );
        assert!(small.iter().all(|&x| x == 0) && n == 77);
        assert_eq!(
            gb_bed_snapshot_restore_size(null(), 10, 0, &mut n),
            GbStatus::NullArgument
        );
        let s = gb_bed_snapshot_restore(
            live.ptr().cast::<u8>().add(4).cast(),
            1000,
            snap.as_ptr().cast(),
            snap.len(),
            0,
            &mut sentinel,
        );
        assert_eq!(s, GbStatus::Misaligned);
        let s = gb_bed_snapshot_restore(
            live.ptr(),
            16,
            snap.as_ptr().cast(),
            snap.len(),
            0,
            &mut sentinel,
        );
        assert_eq!(s, GbStatus::BufferTooSmall);
    }
    assert_eq!((hash(lb), live.bytes()), (h, before));
}
