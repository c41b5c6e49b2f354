// SPDX-License-Identifier: MIT OR Apache-2.0
//! The Rust side of granbed's cross-language checks: the deposit report of
//! `examples/c/deposit.c` (and its C++ and Fortran twins) produced through the kernel's Rust API,
//! in the same text format, so the test `drivers_agree_with_rust` can require the four to be
//! byte-identical: same metrics to nine decimals, same state hash.
#![deny(missing_docs)]

use granbed::{BedDef, BedMut, BedState, Disk, Layout, metrics};

/// Metrics and state hash of one deposit through the Rust API.
pub struct Run {
    /// The bed's state hash (`BedRef::state_hash`, what `gb_bed_state_hash` returns).
    pub hash: u64,
    /// The bed's metrics with the default options.
    pub metrics: granbed::Metrics,
    /// Disks in the bed, base included.
    pub len: usize,
    /// Base disks.
    pub base: usize,
    /// The definition used.
    pub def: BedDef,
    /// Disks deposited.
    pub disks: usize,
}

/// Deposits `disks` disks on the default definition with `theta_c_deg` and `seed`, in storage
/// sized exactly as `gb_bed_size` sizes it (capacity = base + disks, automatic grid).
pub fn run(theta_c_deg: f64, seed: u64, disks: usize) -> Run {
    let def = BedDef {
        theta_c_deg,
        seed,
        ..BedDef::default()
    };
    let layout = Layout::for_def(&def, def.base_count() + disks).expect("layout");
    let mut st = BedState::new(&def, &layout).expect("state");
    let mut d = vec![Disk::ZERO; layout.capacity];
    let mut n = vec![0u32; layout.capacity];
    let mut g = vec![0u32; layout.grid_words];
    let mut bed = BedMut::init(&mut st, &mut d, &mut n, &mut g, &def, &layout).expect("init");
    bed.deposit(disks).expect("deposit");
    let r = bed.as_ref();
    Run {
        hash: r.state_hash(),
        metrics: metrics::measure(&r, &metrics::MetricsDef::default()).expect("measure"),
        len: r.state().len(),
        base: r.state().base_count(),
        def,
        disks,
    }
}

/// The report of `examples/c/deposit.c` for the same scene, line for line.
pub fn report(theta_c_deg: f64, seed: u64, disks: usize) -> String {
    let r = run(theta_c_deg, seed, disks);
    let m = &r.metrics;
    let c = &m.counters;
    let p: Vec<String> = m.p.iter().map(|v| format!(" {v:.9}")).collect();
    format!(
        "granbed {ver}\n\
         scene width={w:.9} theta_c={t:.9} seed={seed} disks={disks}\n\
         bed len={len} base={base} deposited={dep} contacts={con} bulk={bulk}\n\
         rho={rho:.9} z={z:.9} z_bulk={zb:.9}\n\
         fabric xx={xx:.9} xy={xy:.9} yy={yy:.9} anisotropy={a:.9} theta_f={tf:.9}\n\
         envelope h_min={h0:.9} h_mean={h1:.9} h_max={h2:.9}\n\
         p{p}\n\
         counters stuck_first={c0} stuck_after_fall={c1} stuck_second={c2} local_min={c3} \
         floor={c4} rolled={c5} fell_off={c6} event_cap={c7}\n\
         hash=0x{hash:016X}\n",
        ver = granbed::VERSION,
        w = r.def.width,
        t = r.def.theta_c_deg,
        seed = r.def.seed,
        disks = r.disks,
        len = r.len,
        base = r.base,
        dep = m.deposited,
        con = m.contacts,
        bulk = m.bulk_disks,
        rho = m.rho,
        z = m.z,
        zb = m.z_bulk,
        xx = m.fabric[0],
        xy = m.fabric[1],
        yy = m.fabric[2],
        a = m.anisotropy,
        tf = m.theta_f_deg,
        h0 = m.h_min,
        h1 = m.h_mean,
        h2 = m.h_max,
        p = p.concat(),
        c0 = c.stuck_first,
        c1 = c.stuck_after_fall,
        c2 = c.stuck_second,
        c3 = c.local_min,
        c4 = c.floor,
        c5 = c.rolled,
        c6 = c.fell_off,
        c7 = c.event_cap,
        hash = r.hash,
    )
}

/// The row `examples/c/sweep.c` writes for one run (without the trailing newline).
pub fn sweep_row(theta_c_deg: f64, seed: u64, disks: usize) -> String {
    let r = run(theta_c_deg, seed, disks);
    let m = &r.metrics;
    format!(
        "{theta_c_deg:.6},{seed},{},{},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9},0x{:016X}",
        m.deposited,
        m.contacts,
        m.rho,
        m.z,
        m.z_bulk,
        m.anisotropy,
        m.theta_f_deg,
        m.h_mean,
        r.hash
    )
}
