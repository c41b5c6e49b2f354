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
//!
//! Cost of the exact-geometry safeguards (issue 6, `docs/accuracy.md` section 4): the group
//! `ca_safeguards` times the shipping deposition (`exact`) against the same deposition with
//! every safeguard branch replaced by the plain formula (`plain`, the doc-hidden
//! `granbed::deposition::probe`), 1000 disks on width 32 at theta_c 0, 30, 90:
//! `cargo bench -p granbed --bench deposition -- ca_safeguards`.
//! `GRANBED_BENCH_SAFEGUARDS=N:width:seeds` (see [`safeguards`]) prints, per critical angle,
//! how often each safeguard branch fires per 1000 disks and what goes wrong without them.

use criterion::{BatchSize, BenchmarkId, Criterion, SamplingMode, Throughput};
use granbed::deposition::probe::{self, Counts, Mode};
use granbed::deposition::{SITES, Site};
use granbed::{BedDef, BedMut, BedState, Disk, Layout, MetricsDef};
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

impl Store {
    /// [`Store::deposit`] through the probe in `mode`.
    #[inline(never)]
    fn deposit_probe(&mut self, n: usize, mode: Mode) -> Counts {
        let mut b = BedMut::attach(
            &mut self.st,
            &mut self.disks,
            &mut self.next,
            &mut self.grid,
        )
        .expect("attach");
        probe::deposit(&mut b, n, mode).expect("capacity")
    }

    fn bed(&self) -> granbed::BedRef<'_> {
        granbed::BedRef::new(&self.st, &self.disks, &self.next, &self.grid).expect("bed")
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

/// Alternating repetitions of the paired timing of [`safeguards`].
const PAIRED: usize = 20;

/// Critical angles of the safeguard study, degrees.
const SAFEGUARD_THETAS: [f64; 3] = [0.0, 30.0, 90.0];

/// Criterion: the shipping deposition against the plain formulas (module docs).
fn bench_safeguards(c: &mut Criterion) {
    let (n, width) = (1_000, 32.0);
    let mut g = c.benchmark_group(format!("ca_safeguards/N{n}_w{width}"));
    g.throughput(Throughput::Elements(n as u64));
    // The plain formulas at theta_c 0 take ~0.25 s per bed (event-cap hits): 20 samples.
    g.sample_size(20).measurement_time(Duration::from_secs(3));
    for theta in SAFEGUARD_THETAS {
        let def = def_for(width, theta);
        g.bench_with_input(BenchmarkId::new("exact/theta_c", theta), &def, |b, def| {
            b.iter_batched_ref(
                || Store::new(def, n),
                |s| s.deposit(black_box(n)),
                BatchSize::PerIteration,
            )
        });
        g.bench_with_input(BenchmarkId::new("plain/theta_c", theta), &def, |b, def| {
            b.iter_batched_ref(
                || Store::new(def, n),
                |s| s.deposit_probe(black_box(n), Mode::Plain),
                BatchSize::PerIteration,
            )
        });
    }
    g.finish();
}

/// Names of the safeguard sites, in [`Site`] order.
const SITE_NAMES: [(&str, Site); SITES] = [
    ("fall_graze", Site::FallGraze),
    ("fall_touch", Site::FallTouch),
    ("roll_touch_band", Site::RollTouchBand),
    ("roll_immediate", Site::RollImmediate),
    ("roll_away", Site::RollAway),
    ("roll_graze", Site::RollGraze),
    ("roll_slack", Site::RollSlack),
    ("roll_flat_touch", Site::RollFlatTouch),
    ("assess_band", Site::AssessBand),
    ("tie", Site::Tie),
];

/// Largest distance of a deposited centre from its site of the triangular crystal grown on the
/// contiguous base (rows y = m sqrt(3)/2, x = k + 1/2 + m/2), in d.
fn lattice_error(s: &Store) -> f64 {
    let h = 3f64.sqrt() / 2.0;
    let bed = s.bed();
    let st = bed.state();
    let mut worst = 0.0f64;
    for d in &bed.disks()[st.base_count()..] {
        let m = (d.y / h).round();
        let x0 = 0.5 + 0.5 * m;
        let mut dx = (d.x - x0).rem_euclid(1.0);
        if dx > 0.5 {
            dx -= 1.0;
        }
        worst = worst.max(dx.hypot(d.y - m * h));
    }
    worst
}

/// What one deposition gave.
struct Outcome {
    rho: f64,
    z: f64,
    event_cap: u64,
    invariant: Option<granbed::Error>,
    non_finite: usize,
    lattice: f64,
}

fn outcome(s: &Store, theta: f64) -> Outcome {
    let bed = s.bed();
    let m = granbed::metrics::measure(&bed, &MetricsDef::default()).expect("measure");
    let non_finite = bed
        .disks()
        .iter()
        .filter(|d| !(d.x.is_finite() && d.y.is_finite()))
        .count();
    Outcome {
        rho: m.rho,
        z: m.z,
        event_cap: bed.state().counters().event_cap,
        invariant: granbed::validate::check_bed(&bed).err(),
        non_finite,
        lattice: if theta == 0.0 {
            lattice_error(s)
        } else {
            f64::NAN
        },
    }
}

fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, (var / n).sqrt())
}

/// `GRANBED_BENCH_SAFEGUARDS=N:width:seeds`: for theta_c 0, 30, 60, 90 and seeds 1..=seeds,
/// deposits N disks with the shipping code (counting the safeguard branches) and with the
/// plain formulas, and prints the counts per 1000 disks, the best time per disk of each
/// (one untimed-counting run each, so a rough figure; criterion gives the medians), and what
/// changes without the safeguards: solid fraction and z (mean ± standard error over the
/// seeds, and the largest per-seed |Δρ|), invariant failures (`validate::check_bed`),
/// non-finite positions, event-cap hits, and at theta_c 0 the largest distance of a centre
/// from its crystal site.
fn safeguards(spec: &str) {
    let f: Vec<f64> = spec
        .split(':')
        .map(|v| v.parse().expect("GRANBED_BENCH_SAFEGUARDS=N:width:seeds"))
        .collect();
    let (n, width, seeds) = (f[0] as usize, f[1], f[2] as u64);
    println!("safeguards: N {n}, width {width}, seeds 1..={seeds}");
    for theta in [0.0, 30.0, 60.0, 90.0] {
        let mut counts_total = [0u64; SITES];
        let (mut rho_e, mut rho_p, mut z_e, mut z_p, mut drho) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), 0.0f64);
        let (mut t_exact, mut t_plain) = (f64::INFINITY, f64::INFINITY);
        let mut report_p = Vec::new();
        let mut same_bits = 0u64;
        let mut differ = Vec::new();
        let mut lattice = (0.0f64, 0.0f64);
        for seed in 1..=seeds {
            let def = BedDef {
                seed,
                ..def_for(width, theta)
            };
            let mut e = Store::new(&def, n);
            let t = std::time::Instant::now();
            e.deposit(n);
            t_exact = t_exact.min(t.elapsed().as_nanos() as f64 / n as f64);
            let mut counted = Store::new(&def, n);
            let counts = counted.deposit_probe(n, Mode::Exact);
            assert_eq!(
                counted.bed().state_hash(),
                e.bed().state_hash(),
                "the counting probe must deposit the shipping bed"
            );
            for (k, (_, site)) in SITE_NAMES.iter().enumerate() {
                counts_total[k] += counts.get(*site);
            }
            let mut p = Store::new(&def, n);
            let t = std::time::Instant::now();
            p.deposit_probe(n, Mode::Plain);
            t_plain = t_plain.min(t.elapsed().as_nanos() as f64 / n as f64);
            if p.bed().state_hash() == e.bed().state_hash() {
                same_bits += 1;
            } else {
                // Where the plain bed departs from the shipping one, and by how much.
                let (de, dp) = (e.bed().disks(), p.bed().disks());
                let first = de.iter().zip(dp).position(|(a, b)| a != b);
                let worst = de
                    .iter()
                    .zip(dp)
                    .map(|(a, b)| (a.x - b.x).hypot(a.y - b.y))
                    .fold(0.0f64, f64::max);
                differ.push((
                    seed,
                    first.map(|k| k - e.st.base_count()),
                    worst,
                    (*e.st.counters(), *p.st.counters()),
                ));
            }
            let oe = outcome(&e, theta);
            let op = outcome(&p, theta);
            assert!(oe.invariant.is_none() && oe.event_cap == 0 && oe.non_finite == 0);
            rho_e.push(oe.rho);
            rho_p.push(op.rho);
            z_e.push(oe.z);
            z_p.push(op.z);
            drho = drho.max((op.rho - oe.rho).abs());
            lattice.0 = lattice.0.max(oe.lattice);
            lattice.1 = lattice.1.max(op.lattice);
            report_p.push((seed, op.invariant, op.event_cap, op.non_finite));
        }
        let per_k = |c: u64| c as f64 * 1000.0 / (n as f64 * seeds as f64);
        println!("\ntheta_c {theta}:");
        println!(
            "  fires per 1000 disks: {}",
            SITE_NAMES
                .iter()
                .zip(counts_total)
                .map(|((name, _), c)| format!("{name} {:.1}", per_k(c)))
                .collect::<Vec<_>>()
                .join(", ")
        );
        println!(
            "  fastest ns/disk over the seeds: exact {t_exact:.0}, plain {t_plain:.0} (ratio exact/plain {:.3})",
            t_exact / t_plain
        );
        // Paired: seed 1, exact and plain alternately, the fastest of each (robust to the load
        // of a shared machine, which only ever adds time).
        let def = def_for(width, theta);
        let (mut pe, mut pp) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..PAIRED {
            let mut e = Store::new(&def, n);
            let t = std::time::Instant::now();
            e.deposit(black_box(n));
            pe = pe.min(t.elapsed().as_nanos() as f64 / n as f64);
            let mut p = Store::new(&def, n);
            let t = std::time::Instant::now();
            p.deposit_probe(black_box(n), Mode::Plain);
            pp = pp.min(t.elapsed().as_nanos() as f64 / n as f64);
        }
        println!(
            "  paired fastest of {PAIRED} (seed 1) ns/disk: exact {pe:.1}, plain {pp:.1} (ratio exact/plain {:.3})",
            pe / pp
        );
        let (re, se_e) = mean_se(&rho_e);
        let (rp, se_p) = mean_se(&rho_p);
        let (ze, sze) = mean_se(&z_e);
        let (zp, szp) = mean_se(&z_p);
        println!(
            "  rho exact {re:.5} ± {se_e:.5}, plain {rp:.5} ± {se_p:.5}; largest per-seed |drho| {drho:.2e}"
        );
        println!("  z exact {ze:.4} ± {sze:.4}, plain {zp:.4} ± {szp:.4}");
        println!("  plain bed bit-identical to exact in {same_bits} of {seeds} seeds");
        for (seed, first, worst, (ce, cp)) in differ.iter().take(4) {
            println!(
                "  seed {seed}: first different disk {first:?} (deposition order), largest centre difference {worst:.2e} d"
            );
            if first.is_none() {
                println!("    same disks, other counters: exact {ce:?}\n    plain {cp:?}");
            }
        }
        if theta == 0.0 {
            println!(
                "  crystal: largest distance from a lattice site exact {:.2e} d, plain {:.2e} d",
                lattice.0, lattice.1
            );
        }
        for (seed, inv, cap, nf) in report_p {
            if inv.is_some() || cap > 0 || nf > 0 {
                println!(
                    "  plain seed {seed}: invariant {inv:?}, event-cap hits {cap}, non-finite {nf}"
                );
            }
        }
    }
}

/// One-shot mode for profilers and quick checks, outside criterion:
/// `GRANBED_BENCH_ONESHOT=N:width:theta[:repeats[:plain]]` deposits N disks into a fresh bed
/// `repeats` times (default 1; `plain`: with the plain formulas of the safeguard study) and prints ns per disk for each and the minimum (the least disturbed run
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
    // A fifth field `plain`: the deposition with the plain formulas (safeguard study).
    let mode = match f.get(4) {
        Some(&"plain") => Some(Mode::Plain),
        _ => None,
    };
    let def = def_for(width, theta);
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let mut s = Store::new(&def, n);
        let t = std::time::Instant::now();
        if let Some(m) = mode {
            s.deposit_probe(black_box(n), m);
        } else {
            s.deposit(black_box(n));
        }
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
    if let Ok(spec) = std::env::var("GRANBED_BENCH_SAFEGUARDS") {
        safeguards(&spec);
        return;
    }
    let bench_mode = std::env::args().any(|a| a == "--bench");
    print_bytes();
    let mut c = Criterion::default().configure_from_args();
    bench_deposition(&mut c, bench_mode);
    bench_safeguards(&mut c);
    c.final_summary();
}
