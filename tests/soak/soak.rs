// SPDX-License-Identifier: MIT OR Apache-2.0
//! Soak run: one large critical-angle bed in caller-owned storage, allocated once, with every
//! invariant checked as it grows (docs/reliability.md, "Soak").
//!
//! ```text
//! cargo build --release -p granbed-tests --example soak
//! /usr/bin/time -v target/release/examples/soak [disks=100000] [every=1000] [theta_c=30] [seed=1] [width=32]
//! ```
//!
//! Deposits `disks` disks in chunks of `every`. After each chunk: `validate::check_bed` (finite,
//! in the domain, no overlap beyond 1e-9 of the radii sum, grid and counters consistent), the
//! disk count, and that the storage never moved or grew (same pointers and lengths). Every ten
//! chunks, and at the end, a snapshot is saved into a buffer sized once for the full bed and
//! restored into a second storage sized once: same hash. At the end the run is compared with a
//! single uninterrupted deposition of the same scene (same hash) and measured. Prints one line
//! per tenth of the run and a summary with the peak resident set (VmHWM). Exits non-zero (a
//! panic) on the first broken invariant.

use granbed::metrics::{self, MetricsDef};
use granbed::{BedDef, BedMut, BedRef, BedState, Disk, Layout, snapshot, validate};
use std::time::Instant;

/// Caller-owned storage for one bed, allocated once.
struct Storage {
    st: BedState,
    disks: Vec<Disk>,
    next: Vec<u32>,
    grid: Vec<u32>,
}

impl Storage {
    /// Every page written once here (a non-zero fill: zeroed allocations are mapped lazily),
    /// so the resident set is the whole storage from the start and cannot grow with the bed.
    fn new(def: &BedDef, layout: &Layout) -> Storage {
        let fill = Disk {
            x: f64::NAN,
            y: f64::NAN,
            r: f64::NAN,
        };
        Storage {
            st: BedState::new(def, layout).expect("state"),
            disks: std::hint::black_box(vec![fill; layout.capacity]),
            next: std::hint::black_box(vec![u32::MAX; layout.capacity]),
            grid: std::hint::black_box(vec![u32::MAX; layout.grid_words]),
        }
    }
    fn bed(&self) -> BedRef<'_> {
        BedRef::new(&self.st, &self.disks, &self.next, &self.grid).expect("view")
    }
    fn bed_mut(&mut self) -> BedMut<'_> {
        BedMut::attach(
            &mut self.st,
            &mut self.disks,
            &mut self.next,
            &mut self.grid,
        )
        .expect("attach")
    }
    /// Addresses and lengths of the arrays: equal before and after means nothing was
    /// reallocated.
    fn footprint(&self) -> [usize; 6] {
        [
            self.disks.as_ptr() as usize,
            self.disks.len(),
            self.next.as_ptr() as usize,
            self.next.len(),
            self.grid.as_ptr() as usize,
            self.grid.len(),
        ]
    }
}

fn vm_hwm_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let l = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    l.split_whitespace().nth(1)?.parse().ok()
}

fn arg<T: std::str::FromStr>(args: &[String], i: usize, default: T) -> T {
    args.get(i)
        .map(|a| a.parse().unwrap_or_else(|_| panic!("bad argument {a}")))
        .unwrap_or(default)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let disks: usize = arg(&args, 0, 100_000);
    let every: usize = arg(&args, 1, 1000).max(1);
    let def = BedDef {
        theta_c_deg: arg(&args, 2, 30.0),
        seed: arg(&args, 3, 1),
        width: arg(&args, 4, 32.0),
        ..BedDef::default()
    };
    let layout = Layout::for_def(&def, def.base_count() + disks).expect("layout");
    println!(
        "soak: {disks} disks, check every {every}, theta_c {}, seed {}, width {}, validate feature {}",
        def.theta_c_deg,
        def.seed,
        def.width,
        cfg!(feature = "validate")
    );
    println!(
        "storage: capacity {} disks, grid {} x {} = {} words, {} bytes (fixed)",
        layout.capacity,
        layout.ncol,
        layout.nrow,
        layout.grid_words,
        layout.total_bytes()
    );
    let t0 = Instant::now();
    let mut a = Storage::new(&def, &layout);
    {
        let Storage {
            st,
            disks: d,
            next,
            grid,
        } = &mut a;
        BedMut::init(st, d, next, grid, &def, &layout).expect("init");
    }
    let mut b = Storage::new(&def, &layout);
    let full = {
        let probe = Storage::new(&def, &layout);
        // The largest snapshot this run takes, sized once.
        let n = snapshot::size(&probe.bed()) + 24 * disks + 24 * def.base_count();
        std::hint::black_box(vec![0xEEu8; n])
    };
    let mut snap = full;
    let fa = a.footprint();
    let fb = b.footprint();
    let snap_at = snap.as_ptr() as usize;
    let rss_start = vm_hwm_kib().unwrap_or(0);
    println!("resident after allocating everything: {rss_start} KiB");

    let (mut done, mut chunks, mut checks, mut round_trips) = (0usize, 0usize, 0usize, 0usize);
    let mut check_time = 0.0f64;
    let mut last_report = 0usize;
    while done < disks {
        let n = every.min(disks - done);
        a.bed_mut().deposit(n).expect("deposit");
        done += n;
        chunks += 1;
        let tc = Instant::now();
        validate::check_bed(&a.bed()).unwrap_or_else(|e| panic!("after {done} disks: {e:?}"));
        check_time += tc.elapsed().as_secs_f64();
        checks += 1;
        assert_eq!(a.bed().state().deposited(), done);
        assert_eq!(a.footprint(), fa, "storage moved or grew");
        if chunks.is_multiple_of(10) || done == disks {
            let w = snapshot::save(&a.bed(), &mut snap).expect("save");
            {
                let Storage {
                    st,
                    disks: d,
                    next,
                    grid,
                } = &mut b;
                snapshot::restore(&snap[..w], st, d, next, grid, &layout).expect("restore");
            }
            assert_eq!(
                b.bed().state_hash(),
                a.bed().state_hash(),
                "round trip at {done}"
            );
            assert_eq!(b.footprint(), fb, "restore target moved or grew");
            assert_eq!(snap.as_ptr() as usize, snap_at, "snapshot buffer moved");
            round_trips += 1;
        }
        if done * 10 / disks > last_report {
            last_report = done * 10 / disks;
            println!(
                "  {done:>9} disks  {:>8.2} s  height {:>10.2}  rss peak {} KiB",
                t0.elapsed().as_secs_f64(),
                a.bed().disks().iter().map(|d| d.y).fold(0.0, f64::max),
                vm_hwm_kib().unwrap_or(0)
            );
        }
    }
    let soak_s = t0.elapsed().as_secs_f64();
    let hash = a.bed().state_hash();

    // One uninterrupted deposition of the same scene, in the restore target's storage.
    let t1 = Instant::now();
    {
        let Storage {
            st,
            disks: d,
            next,
            grid,
        } = &mut b;
        BedMut::init(st, d, next, grid, &def, &layout).expect("init");
    }
    b.bed_mut().deposit(disks).expect("deposit");
    let one_s = t1.elapsed().as_secs_f64();
    assert_eq!(
        b.bed().state_hash(),
        hash,
        "chunked run differs from one call"
    );
    let m = metrics::measure(&a.bed(), &MetricsDef::default()).expect("measure");
    let c = a.bed().state().counters();
    println!(
        "done: {disks} disks in {soak_s:.2} s ({chunks} chunks, {checks} check_bed passes \
         taking {check_time:.2} s, {round_trips} snapshot round trips); one uninterrupted call \
         {one_s:.2} s, same hash 0x{hash:016X}"
    );
    println!(
        "metrics: rho {:.6} z {:.6} contacts {} h_mean {:.3} event_cap {}",
        m.rho, m.z, m.contacts, m.h_mean, c.event_cap
    );
    let rss_end = vm_hwm_kib().unwrap_or(0);
    println!(
        "memory: bed storage {} bytes x 2, snapshot buffer {} bytes, peak RSS {rss_end} KiB \
         ({rss_start} KiB before the first deposition)",
        layout.total_bytes(),
        snap.len(),
    );
}
