// SPDX-License-Identifier: MIT OR Apache-2.0
//! Cost of critical-angle deposition per disk, and bytes of state per disk.
//!
//! Scene: a fresh bed (default definition: periodic, contiguous base row, monodisperse d = 1)
//! of width 32 d for N = 1e3 and 1e4 disks and 1024 d for N = 1e5 and 1e6, filled with N
//! disks at theta_c = 0, 30, 60, 90 degrees. One iteration deposits all N disks into storage
//! made beforehand (building the empty bed is setup, not timed); criterion reports the time
//! per iteration and, through `Throughput::Elements(N)`, disks per second; ns per disk is
//! time / N. Storage is on the heap in `Vec`s lent to the kernel as slices (the owned
//! const-generic `Bed` of a million disks would not fit on a stack).
//!
//! Run: `cargo bench -p granbed --bench deposition`. The bytes of state per disk,
//! `Layout::for_def(..).total_bytes() / N`, are printed first. Without `--bench` (as under
//! `cargo test --benches`, where criterion runs each benchmark once to check it) only the two
//! small sizes run, so the debug test build stays quick. `GRANBED_BENCH_ONESHOT` (see
//! [`oneshot`]) runs one scene without criterion, for callgrind. Results:
//! `docs/performance.md`.

use criterion::{BatchSize, BenchmarkId, Criterion, SamplingMode, Throughput};
use granbed::{BedDef, BedMut, BedState, Disk, Layout};
use std::hint::black_box;
use std::time::Duration;

/// The benchmark sizes: (deposited disks, width in d).
const SIZES: [(usize, f64); 4] = [
    (1_000, 32.0),
    (10_000, 32.0),
    (100_000, 1024.0),
    (1_000_000, 1024.0),
];
/// Critical angles, degrees.
const THETAS: [f64; 4] = [0.0, 30.0, 60.0, 90.0];

/// A bed's storage on the heap.
struct Store {
    st: BedState,
    disks: Vec<Disk>,
    next: Vec<u32>,
    grid: Vec<u32>,
}

impl Store {
    /// An empty bed (base row placed) with room for `n` deposited disks.
    fn new(def: &BedDef, n: usize) -> Store {
        let layout = Layout::for_def(def, def.base_count() + n).expect("layout");
        let mut st = BedState::new(def, &layout).expect("state");
        let mut disks = vec![Disk::ZERO; layout.capacity];
        let mut next = vec![0u32; layout.capacity];
        let mut grid = vec![0u32; layout.grid_words];
        BedMut::init(&mut st, &mut disks, &mut next, &mut grid, def, &layout).expect("init");
        Store {
            st,
            disks,
            next,
            grid,
        }
    }

    /// Not inlined, so that `valgrind --tool=callgrind --toggle-collect='*Store*deposit*'`
    /// counts exactly the deposition.
    #[inline(never)]
    fn deposit(&mut self, n: usize) {
        BedMut::attach(
            &mut self.st,
            &mut self.disks,
            &mut self.next,
            &mut self.grid,
        )
        .expect("attach")
        .deposit(n)
        .expect("capacity");
    }
}

fn def_for(width: f64, theta: f64) -> BedDef {
    BedDef {
        width,
        theta_c_deg: theta,
        seed: 1,
        ..BedDef::default()
    }
}

/// Prints the state size of each benchmark bed.
fn print_bytes() {
    println!("bytes of state per deposited disk (Layout::for_def(..).total_bytes() / N):");
    for (n, width) in SIZES {
        let def = def_for(width, 30.0);
        let l = Layout::for_def(&def, def.base_count() + n).expect("layout");
        println!(
            "  N = {n:>9}, width {width:>6}: {:>6.2} B/disk (arrays {} B = 28 B x {} disks + 4 B x {} grid words [{} cols x (1 + {} rows)]; state {} B)",
            l.total_bytes() as f64 / n as f64,
            l.array_bytes(),
            l.capacity,
            l.grid_words,
            l.ncol,
            l.nrow,
            l.total_bytes() - l.array_bytes(),
        );
    }
}

fn bench_deposition(c: &mut Criterion, bench_mode: bool) {
    for (n, width) in SIZES {
        if !bench_mode && n > 10_000 {
            continue;
        }
        let mut g = c.benchmark_group(format!("ca_deposit/N{n}_w{width}"));
        g.throughput(Throughput::Elements(n as u64));
        match n {
            1_000 => g.sample_size(50).measurement_time(Duration::from_secs(3)),
            10_000 => g.sample_size(20).measurement_time(Duration::from_secs(4)),
            _ => g
                .sample_size(10)
                .sampling_mode(SamplingMode::Flat)
                .warm_up_time(Duration::from_secs(1))
                .measurement_time(Duration::from_secs(5)),
        };
        for theta in THETAS {
            let def = def_for(width, theta);
            g.bench_with_input(BenchmarkId::new("theta_c", theta), &def, |b, def| {
                b.iter_batched_ref(
                    || Store::new(def, n),
                    |s| s.deposit(black_box(n)),
                    BatchSize::PerIteration,
                )
            });
        }
        g.finish();
    }
}

/// One-shot mode for profilers and quick checks, outside criterion:
/// `GRANBED_BENCH_ONESHOT=N:width:theta[:repeats]` deposits N disks into a fresh bed `repeats`
/// times (default 1) and prints ns per disk for each and the minimum (the least disturbed run
/// on a shared machine), plus the deposition counters.
fn oneshot(spec: &str) {
    let f: Vec<&str> = spec.split(':').collect();
    let parse = |i: usize| -> f64 {
        f.get(i)
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("GRANBED_BENCH_ONESHOT=N:width:theta[:repeats], got {spec}"))
    };
    let (n, width, theta) = (parse(0) as usize, parse(1), parse(2));
    let repeats = if f.len() > 3 { parse(3) as usize } else { 1 };
    let def = def_for(width, theta);
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let mut s = Store::new(&def, n);
        let t = std::time::Instant::now();
        s.deposit(black_box(n));
        let ns = t.elapsed().as_nanos() as f64 / n as f64;
        best = best.min(ns);
        println!(
            "N {n} width {width} theta_c {theta}: {ns:.1} ns/disk; {:?}",
            s.st.counters()
        );
    }
    println!("min over {repeats}: {best:.1} ns/disk");
}

fn main() {
    if let Ok(spec) = std::env::var("GRANBED_BENCH_ONESHOT") {
        oneshot(&spec);
        return;
    }
    let bench_mode = std::env::args().any(|a| a == "--bench");
    print_bytes();
    let mut c = Criterion::default().configure_from_args();
    bench_deposition(&mut c, bench_mode);
    c.final_summary();
}
