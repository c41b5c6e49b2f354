// SPDX-License-Identifier: MIT OR Apache-2.0
//! Contact-dynamics benchmarks (a bench binary, not criterion: a deposition takes seconds to
//! minutes, so each figure is the minimum or median over a few repetitions). Results and the
//! machine they were measured on: `docs/performance-cd.md`.
//!
//! `cargo bench -p granbed --bench cd -- [local] [step] [deposit]` (all three by default).
//! Environment:
//! - `GRANBED_BENCH_DEPOSIT_N` (default 1000): disks per CD deposition (width 32);
//! - `GRANBED_BENCH_DEPOSIT_ANGLES` (default "30,50,90");
//! - `GRANBED_BENCH_STEP_SIZES` (default "200,1000,5000"): resting beds for `step`;
//! - `GRANBED_BENCH_STEP_TOLS` (default "1e-2,1e-3,...,1e-8"): tolerances for `step`;
//! - `GRANBED_BENCH_TOL`: the tolerance of `deposit` (default 1e-4, the issue's);
//! - `GRANBED_BENCH_STALL`, `GRANBED_BENCH_KRYLOV`, `GRANBED_BENCH_KRYLOV_EVERY`,
//!   `GRANBED_BENCH_KRYLOV_GROWTH`, `GRANBED_BENCH_CHECK`, `GRANBED_BENCH_MAX_FACTOR`: override
//!   those `SolverDef` fields (and `GRANBED_BENCH_SLEEP`, `GRANBED_BENCH_SLEEP_SPEED`,
//!   `GRANBED_BENCH_WAKE`: `sleep_steps`, `sleep_speed`, `wake`);
//! - `GRANBED_BENCH_PRECOND` (`jacobi`, the default, or `tree`): `SolverDef::preconditioner`;
//! - `GRANBED_BENCH_TOUCH`: `CdDef::touch` for `step` and `deposit` (default 1e-6);
//! - `GRANBED_BENCH_PROJECTION`: `CdDef::projection` (default 1e-2; 0 = off),
//!   `GRANBED_BENCH_CLOSING` (`frictionless`, the default, or `full`): `CdDef::closing`, and
//!   `GRANBED_BENCH_PROJECTION_SWEEPS` (`SolverDef::projection_sweeps`), for `step` and
//!   `deposit` (`GRANBED_BENCH_PROJECTION=0 GRANBED_BENCH_CLOSING=full` is the velocity-only
//!   scheme of granbed 0.1, for before/after figures on one binary);
//! - `GRANBED_BENCH_STEP_WIDTH` (default 32): the width of the resting beds of `step`;
//! - `GRANBED_BENCH_STEP_BED=deposit`: in `step`, the resting bed is a CD deposition made
//!   with sleeping (`GRANBED_BENCH_BED_WAKE`, default 1e-1) and then settled awake, instead of
//!   a relaxed CA bed (whose relaxation is out of reach at 5000 disks);
//! - `GRANBED_BENCH_STEP_OFF=1`: in `step`, also time every tolerance on the same relaxed bed
//!   with `projection = 0, closing = Full` (the cost of the projection and closing law);
//! - `GRANBED_BENCH_PROGRESS=k`: in `deposit`, print the running totals (wall, CPU, steps,
//!   unconverged steps, overlap) to stderr every k disks;
//! - `GRANBED_BENCH_WAKE_STATS=1`: in `deposit` with sleeping, count the wake events (a disk
//!   asleep before a step and awake after it) by depth, and the share of the solver work in
//!   the steps that follow a step with one (an O(N) pass per step, included in the times);
//! - `GRANBED_BENCH_BED_CACHE=dir`: in `step`, save each resting bed to `dir` and restore it
//!   from there on later runs instead of building it again (delete `dir` after a kernel
//!   change that may move the bed's bits);
//! - `GRANBED_BENCH_REPS` (default 3).
use granbed::cd::ClosingLaw;
use granbed::cd::local::{Block, Law, Prepared, solve_prepared};
use granbed::cd::{Body, CdContact, Slot};
use granbed::{BedDef, CdDef, SolverDef};
use std::hint::black_box;
use std::time::Instant;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A CD bed on the heap: the tests' `HeapCd`.
#[path = "../tests/cd_common/mod.rs"]
mod cd_common;
use cd_common::HeapCd as Heap;

fn env_list(name: &str, default: &str) -> Vec<f64> {
    std::env::var(name)
        .unwrap_or_else(|_| default.to_string())
        .split(',')
        .map(|s| s.trim().parse().unwrap())
        .collect()
}

fn bench_local() {
    // ns per exact local solve on random closed contacts of equal disks on a fixed or mobile
    // antagonist, in a dependent chain (as in a sweep), mu_s = ∞.
    let mut rng = Rng(1);
    let n = 4096;
    let mut preps: Vec<Prepared> = Vec::new();
    let mut laws = Vec::new();
    let mut qs = Vec::new();
    for k in 0..n {
        let (m, r) = (core::f64::consts::PI / 4.0, 0.5);
        let (im, ii) = (1.0 / m, 2.0 / (m * r * r));
        let b = if k % 3 == 0 {
            Block::for_pair(im, ii, r, 0.0, 0.0, r)
        } else {
            Block::for_pair(im, ii, r, im, ii, r)
        };
        preps.push(b.prepare());
        laws.push(Law::paper(30f64.to_radians().tan(), r));
        qs.push([
            -rng.next() * 30.0,
            (rng.next() - 0.5) * 30.0,
            (rng.next() - 0.5) * 30.0,
        ]);
    }
    let reps = 21;
    let solves = 2_000_000;
    let mut times = Vec::new();
    for _ in 0..reps {
        let t = Instant::now();
        let mut acc = 0.0;
        for k in 0..solves {
            let i = k & (n - 1);
            let q = qs[i];
            let (p, _) = solve_prepared(&preps[i], &laws[i], [q[0] + 0.0 * acc, q[1], q[2]]);
            acc += p[0];
        }
        black_box(acc);
        times.push(t.elapsed().as_secs_f64() * 1e9 / solves as f64);
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!(
        "local solve (dependent chain, mu_s = inf): median {:.2} ns, min {:.2} ns",
        times[reps / 2],
        times[0]
    );
    println!(
        "bytes: Body {} per disk; CdContact {} + Slot {} = {} per contact",
        core::mem::size_of::<Body>(),
        core::mem::size_of::<CdContact>(),
        core::mem::size_of::<Slot>(),
        core::mem::size_of::<CdContact>() + core::mem::size_of::<Slot>()
    );
}

/// CPU time of this thread in ns (Linux `/proc/thread-self/schedstat`, first field), or NaN:
/// on a machine shared with other jobs the wall time of a step is inflated by waiting for a
/// core; the on-CPU time is not.
fn cpu_ns() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|x| x.parse().ok()))
        .unwrap_or(f64::NAN)
}

fn bench_step(reps: usize) {
    // A CA bed (theta_c = 30°, width 32 or GRANBED_BENCH_STEP_WIDTH) relaxed by CD (default solver), then resting under
    // gravity: the cost of one step at each tolerance, each from the same relaxed bed (median
    // and minimum over 50 steps, after 20 warm-up steps at that tolerance).
    let width = env_list("GRANBED_BENCH_STEP_WIDTH", "32")[0];
    for n in env_list("GRANBED_BENCH_STEP_SIZES", "200,1000,5000") {
        let n = n as usize;
        let def = BedDef {
            width,
            theta_c_deg: 30.0,
            seed: 1,
            ..BedDef::default()
        };
        let mut cd = cd_from_env();
        cd.solver = apply_solver_env(cd.solver);
        let deposit = std::env::var("GRANBED_BENCH_STEP_BED").is_ok_and(|v| v == "deposit");
        let cache = bed_cache_path(if deposit { "deposit" } else { "relaxed" }, n, width);
        let relaxed = if let Some(h) = cache.as_deref().and_then(|p| load_bed(p, &def, &cd, n)) {
            h
        } else if deposit {
            deposited_bed(&def, &cd, n)
        } else {
            // The relaxation uses the default solver with the GRANBED_BENCH_* overrides
            // (sleeping included), at the library's default tolerance.
            let mut h = Heap::new(&def, &cd, n, n);
            let t = Instant::now();
            let cpu0 = cpu_ns();
            let r = h.cd().relax(&mut []).unwrap();
            println!(
                "bed {n} disks ({}): relax {:.2?} (CPU {:.2} s; {} steps, {:.0} sweeps/step, rho {:.4} -> {:.4}, settled {})",
                scheme(&cd),
                t.elapsed(),
                (cpu_ns() - cpu0) * 1e-9,
                r.run.steps,
                r.run.sweeps_mean,
                r.rho_before,
                r.rho_after,
                r.settled
            );
            h
        };
        if let Some(p) = cache.as_deref() {
            save_bed(p, &relaxed);
        }
        let also_off = std::env::var("GRANBED_BENCH_STEP_OFF").is_ok_and(|v| v == "1");
        for tol in env_list(
            "GRANBED_BENCH_STEP_TOLS",
            "1e-2,1e-3,1e-4,1e-5,1e-6,1e-7,1e-8",
        ) {
            // Every tolerance starts from the same relaxed bed.
            let mut h = relaxed.clone();
            h.cst.set_solver(solver_from_env(tol)).unwrap();
            time_steps(&mut h, reps, &format!("tol {tol:e}"));
            if also_off {
                // The same relaxed bed stepped with the velocity-only scheme of granbed 0.1.
                let mut h = relaxed.clone();
                let off = CdDef {
                    projection: 0.0,
                    closing: ClosingLaw::Full,
                    solver: solver_from_env(tol),
                    ..cd
                };
                h.cst.set_def(&off).unwrap();
                time_steps(
                    &mut h,
                    reps,
                    &format!("tol {tol:e}, projection 0, closing Full"),
                );
            }
        }
    }
}

/// `GRANBED_BENCH_BED_CACHE/step-{kind}-{n}-w{width}-{hash}.snap`, where the hash is the CD
/// snapshot layout hash, or `None` without `GRANBED_BENCH_BED_CACHE`. A developer's shortcut
/// past the 1000-disk relaxation (500+ CPU s): the file is the bed some earlier build made,
/// so delete the directory when a kernel change may move the bed's bits.
fn bed_cache_path(kind: &str, n: usize, width: f64) -> Option<String> {
    let dir = std::env::var("GRANBED_BENCH_BED_CACHE").ok()?;
    let hash = granbed::cd::snapshot::layout_hash();
    Some(format!("{dir}/step-{kind}-{n}-w{width}-{hash:016x}.snap"))
}

/// The resting bed saved at `path` by [`save_bed`], restored into fresh heap storage for `n`
/// disks (with the definition it was saved with: the timed steps set their solver); `None`
/// when there is no such file.
fn load_bed(path: &str, def: &BedDef, cd: &CdDef, n: usize) -> Option<Heap> {
    let bytes = std::fs::read(path).ok()?;
    let mut h = Heap::new(def, cd, n, 0);
    let layout = granbed::CdLayout::for_def(def, cd, h.disks.len(), h.slots.len()).unwrap();
    granbed::cd::snapshot::restore(
        &bytes,
        &mut h.st,
        &mut h.disks,
        &mut h.next,
        &mut h.grid,
        &mut h.cst,
        &mut h.bodies,
        &mut h.contacts,
        &mut h.slots,
        &layout,
    )
    .unwrap();
    println!(
        "bed {n} disks: restored from {path} ({} bytes)",
        bytes.len()
    );
    Some(h)
}

/// Writes `h` as a CD snapshot to `path` (creating its directory) unless the file exists.
fn save_bed(path: &str, h: &Heap) {
    if std::path::Path::new(path).exists() {
        return;
    }
    let v = h.view();
    let mut buf = vec![0u8; granbed::cd::snapshot::size(&v)];
    let k = granbed::cd::snapshot::save(&v, &mut buf).unwrap();
    if let Some(dir) = std::path::Path::new(path).parent() {
        std::fs::create_dir_all(dir).unwrap();
    }
    std::fs::write(path, &buf[..k]).unwrap();
    println!("bed saved to {path}");
}

/// The resting bed of `GRANBED_BENCH_STEP_BED=deposit`: `n` disks deposited by CD (the
/// deposition protocol, tolerance 1e-4) with sleeping (`sleep_steps` 10, wake
/// `GRANBED_BENCH_BED_WAKE`, default 1e-1, the affordable setting of docs/performance-cd.md),
/// then every disk woken and stepped with the solver of `cd` but sleeping off, 100 times and
/// then until settled (`CdMut::run_until_settled`); the bed is handed over with the solver of
/// `cd` (sleeping as the GRANBED_BENCH_* overrides say). The relaxation of a CA bed costs
/// about N^2.7 (1000 disks: 303 CPU s): this is how a 5000-disk resting bed is made.
fn deposited_bed(def: &BedDef, cd: &CdDef, n: usize) -> Heap {
    let wake = std::env::var("GRANBED_BENCH_BED_WAKE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1e-1);
    let build = CdDef {
        solver: SolverDef {
            tolerance: 1e-4,
            sleep_steps: 10,
            wake,
            ..cd.solver
        },
        ..*cd
    };
    let mut h = Heap::new(def, &build, n, 0);
    let t = Instant::now();
    let cpu0 = cpu_ns();
    let r = h.cd().deposit(n).unwrap();
    let (cpu_dep, asleep) = ((cpu_ns() - cpu0) * 1e-9, h.view().asleep_count());
    // Settled awake: a bed handed from one sleeping setting (wake 1e-1) to another (the
    // timed one) kept a mixture of disks put to sleep under the first, which the second
    // wakes, and never fell asleep whole; from an awake settled bed it does within ~25 steps.
    h.cst
        .set_solver(SolverDef {
            sleep_steps: 0,
            ..cd.solver
        })
        .unwrap();
    let cpu1 = cpu_ns();
    let mut sum = granbed::cd::RunSummary::default();
    for _ in 0..100 {
        sum.add(&h.cd().step().unwrap());
    }
    let settled = h
        .cd()
        .run_until_settled(cd.settle.relax_max_steps, &mut sum)
        .unwrap();
    let m = granbed::metrics::measure(&h.bed(), &Default::default()).unwrap();
    h.cst.set_solver(cd.solver).unwrap();
    println!(
        "bed {n} disks ({}): CD deposition with sleeping (wake {wake:e}) {:.2?} (CPU {cpu_dep:.2} s; {} steps, {} settle caps, {asleep} asleep at the end), then stepped without: CPU {:.2} s, {} steps (settled {}; largest speed {:.1e} v_max), rho {:.4}, z {:.3}, {} contacts",
        scheme(cd),
        t.elapsed(),
        r.steps,
        r.settle_cap_hits,
        (cpu_ns() - cpu1) * 1e-9,
        sum.steps,
        settled,
        h.view().state().last_step().max_speed / h.view().state().v_max_bed(),
        m.rho,
        m.z,
        h.view().state().contact_count(),
    );
    h
}

/// Steps `h` 20 times (warm-up), then times `50 reps / 3` steps (at least 17) and prints the
/// per-step figures: on-CPU time (mean over the timed steps: the thread's schedstat advances
/// in scheduler ticks, too coarse for one step), wall time (mean, median, min), sweeps, Krylov
/// iterations, overlaps.
fn time_steps(h: &mut Heap, reps: usize, label: &str) {
    let mut c = h.cd();
    for _ in 0..20 {
        c.step().unwrap();
    }
    let mut times = Vec::new();
    let (mut sweeps, mut kry, mut contacts, mut res) = (0u64, 0u64, 0u64, 0.0f64);
    let (mut unconverged, mut overlap) = (0, 0.0f64);
    let cpu_start = cpu_ns();
    for _ in 0..(50 * reps.max(1)).div_ceil(3) {
        let t = Instant::now();
        let s = c.step().unwrap();
        times.push(t.elapsed().as_secs_f64() * 1e6);
        sweeps += s.sweeps as u64;
        kry += s.krylov_iterations as u64;
        contacts = s.contacts as u64;
        res = res.max(s.residual);
        overlap = overlap.max(s.penetration_max);
        unconverged += (s.converged == 0) as u32;
    }
    let k = times.len();
    let cpu_us = (cpu_ns() - cpu_start) * 1e-3 / k as f64;
    let asleep = c.as_ref().asleep_count();
    let wall_mean = times.iter().sum::<f64>() / k as f64;
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!(
        "  {label}: step CPU mean {cpu_us:.1} us, wall mean {wall_mean:.1} us, median {:.1} us (min {:.1}), {:.2} sweeps/step, {:.1} Krylov iterations/step, {contacts} contacts, {:.0} ns wall per contact per step (median), unconverged {unconverged} of {k}, residual max {res:.1e}, overlap max {overlap:.1e} d, {asleep} disks asleep at the end",
        times[k / 2],
        times[0],
        sweeps as f64 / k as f64,
        kry as f64 / k as f64,
        times[k / 2] * 1e3 / contacts.max(1) as f64,
    );
}

/// The default CD definition with `GRANBED_BENCH_TOUCH` (`CdDef::touch`),
/// `GRANBED_BENCH_PROJECTION` (`CdDef::projection`), `GRANBED_BENCH_CLOSING` (`full` or
/// `frictionless`: `CdDef::closing`) and `GRANBED_BENCH_PROJECTION_SWEEPS`
/// (`SolverDef::projection_sweeps`) where set.
fn cd_from_env() -> CdDef {
    let ev = |k: &str| std::env::var(k).ok().and_then(|s| s.parse::<f64>().ok());
    let mut cd = CdDef::default();
    if let Some(v) = ev("GRANBED_BENCH_TOUCH") {
        cd.touch = v;
    }
    if let Some(v) = ev("GRANBED_BENCH_PROJECTION") {
        cd.projection = v;
    }
    if let Ok(v) = std::env::var("GRANBED_BENCH_CLOSING") {
        cd.closing = match v.trim() {
            "full" | "Full" => ClosingLaw::Full,
            "frictionless" | "Frictionless" => ClosingLaw::Frictionless,
            other => panic!("GRANBED_BENCH_CLOSING: {other:?} is not full or frictionless"),
        };
    }
    cd.solver = apply_solver_env(cd.solver);
    cd
}

/// A one-line description of the scheme (projection band, closing law) of `cd`.
fn scheme(cd: &CdDef) -> String {
    format!(
        "projection {:e} (sweeps {}), closing {:?}",
        cd.projection, cd.solver.projection_sweeps, cd.closing
    )
}

/// Solver options at tolerance `tol`, overridden for experiments by `GRANBED_BENCH_STALL`,
/// `GRANBED_BENCH_KRYLOV`, `GRANBED_BENCH_KRYLOV_EVERY`, `GRANBED_BENCH_KRYLOV_GROWTH`,
/// `GRANBED_BENCH_CHECK`, `GRANBED_BENCH_MAX_FACTOR`, `GRANBED_BENCH_SLEEP` (`sleep_steps`),
/// `GRANBED_BENCH_SLEEP_SPEED` and `GRANBED_BENCH_WAKE` (the `SolverDef` fields of the same
/// meaning).
fn solver_from_env(tol: f64) -> SolverDef {
    apply_solver_env(SolverDef {
        tolerance: tol,
        ..SolverDef::default()
    })
}

/// `sd` with the `GRANBED_BENCH_*` solver overrides applied (see [`solver_from_env`]) and
/// `GRANBED_BENCH_PROJECTION_SWEEPS`.
fn apply_solver_env(mut sd: SolverDef) -> SolverDef {
    let ev = |k: &str| std::env::var(k).ok().and_then(|s| s.parse::<f64>().ok());
    if let Some(v) = ev("GRANBED_BENCH_PROJECTION_SWEEPS") {
        sd.projection_sweeps = v as u32;
    }
    if let Some(v) = ev("GRANBED_BENCH_STALL") {
        sd.stall_sweeps = v as u32;
    }
    if let Some(v) = ev("GRANBED_BENCH_KRYLOV") {
        sd.krylov = v as u32;
    }
    if let Some(v) = ev("GRANBED_BENCH_KRYLOV_EVERY") {
        sd.krylov_every = v as u32;
    }
    if let Some(v) = ev("GRANBED_BENCH_KRYLOV_GROWTH") {
        sd.krylov_growth = v as u32;
    }
    if let Some(v) = ev("GRANBED_BENCH_CHECK") {
        sd.check_interval = v as u32;
    }
    if let Some(v) = ev("GRANBED_BENCH_SLEEP") {
        sd.sleep_steps = v as u32;
    }
    if let Some(v) = ev("GRANBED_BENCH_SLEEP_SPEED") {
        sd.sleep_speed = v;
    }
    if let Some(v) = ev("GRANBED_BENCH_WAKE") {
        sd.wake = v;
    }
    if let Some(v) = ev("GRANBED_BENCH_MAX_FACTOR") {
        sd.max_factor = v;
    }
    if let Ok(v) = std::env::var("GRANBED_BENCH_PRECOND") {
        sd.preconditioner = match v.trim() {
            "tree" => granbed::cd::Preconditioner::Tree,
            "jacobi" => granbed::cd::Preconditioner::BlockJacobi,
            other => panic!("GRANBED_BENCH_PRECOND: {other:?} is not tree or jacobi"),
        };
    }
    sd
}

/// One CD deposition of `n` disks, step by step exactly as `CdMut::deposit` does it (release,
/// step until settled or the per-disk cap), so that the contact visits can be counted.
struct DepositRun {
    secs: f64,
    /// On-CPU time of the deposition (thread schedstat), s.
    cpu: f64,
    steps: u64,
    sweeps: u64,
    /// Sum over steps of sweeps × contacts: local block solves in the sweeps.
    visits: u64,
    /// Conjugate-gradient iterations of the Krylov corrections.
    krylov: u64,
    unconverged: u64,
    stalled: u64,
    caps: u64,
    penetration_max: f64,
    contacts_max: u64,
    rho: f64,
    /// Coordination number of the final bed (geometric, `metrics::measure`).
    z: f64,
    /// Disks asleep at the end (sleeping on).
    asleep: u64,
    /// Sum over steps of the mobile disks awake (with `GRANBED_BENCH_PROGRESS` only).
    awake: u64,
    /// Sweeps and Krylov iterations of the steps that ended unconverged.
    sweeps_unconverged: u64,
    krylov_unconverged: u64,
    /// `GRANBED_BENCH_WAKE_STATS` only: wake events (a disk asleep before a step, awake after
    /// it), by depth below the highest disk centre in bins of 2 d (the last bin: 38 d and more).
    wakes: [u64; 20],
    /// Steps that follow a step in which a disk woke, and their sweeps and Krylov iterations.
    after_wake: [u64; 3],
}

fn deposit_run(def: &BedDef, cd: &CdDef, n: usize) -> DepositRun {
    let mut h = Heap::new(def, cd, n, 0);
    let mut c = h.cd();
    let mut r = DepositRun {
        secs: 0.0,
        cpu: 0.0,
        steps: 0,
        sweeps: 0,
        visits: 0,
        krylov: 0,
        unconverged: 0,
        stalled: 0,
        caps: 0,
        penetration_max: 0.0,
        contacts_max: 0,
        rho: 0.0,
        z: 0.0,
        asleep: 0,
        awake: 0,
        sweeps_unconverged: 0,
        krylov_unconverged: 0,
        wakes: [0; 20],
        after_wake: [0; 3],
    };
    let wake_stats = std::env::var_os("GRANBED_BENCH_WAKE_STATS").is_some();
    let ss = cd.solver.sleep_steps;
    let mut asleep_before: Vec<bool> = Vec::new();
    let mut woke = false;
    let t = Instant::now();
    let cpu0 = cpu_ns();
    let progress = std::env::var("GRANBED_BENCH_PROGRESS")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
        .unwrap_or(0);
    for i in 0..n {
        if progress > 0 && i > 0 && i % progress == 0 {
            eprintln!(
                "  {i} disks: wall {:.1} s, CPU {:.1} s, {} steps, {} unconverged, overlap max {:.1e} d, awake disks per step {:.1}",
                t.elapsed().as_secs_f64(),
                (cpu_ns() - cpu0) * 1e-9,
                r.steps,
                r.unconverged,
                r.penetration_max,
                r.awake as f64 / r.steps.max(1) as f64
            );
        }
        c.release().unwrap();
        let mut settled = false;
        for _ in 0..cd.settle.max_steps {
            if wake_stats {
                asleep_before.clear();
                let v = c.as_ref();
                asleep_before.extend(v.bodies().iter().map(|b| b.is_asleep(ss)));
            }
            let s = c.step().unwrap();
            if wake_stats {
                if woke {
                    r.after_wake[0] += 1;
                    r.after_wake[1] += s.sweeps as u64;
                    r.after_wake[2] += s.krylov_iterations as u64;
                }
                woke = false;
                let v = c.as_ref();
                let disks = v.bed().disks();
                let top = disks.iter().map(|d| d.y).fold(f64::NEG_INFINITY, f64::max);
                for (k, b) in v.bodies().iter().enumerate() {
                    if asleep_before.get(k) == Some(&true) && !b.is_asleep(ss) {
                        let depth = (top - disks[k].y) / (2.0 * disks[k].r);
                        r.wakes[((depth / 2.0) as usize).min(19)] += 1;
                        woke = true;
                    }
                }
            }
            r.steps += 1;
            r.sweeps += s.sweeps as u64;
            r.visits += s.sweeps as u64 * s.contacts as u64;
            r.krylov += s.krylov_iterations as u64;
            r.unconverged += (s.converged == 0) as u64;
            if s.converged == 0 {
                r.sweeps_unconverged += s.sweeps as u64;
                r.krylov_unconverged += s.krylov_iterations as u64;
            }
            r.stalled += s.stalled as u64;
            r.penetration_max = r.penetration_max.max(s.penetration_max);
            r.contacts_max = r.contacts_max.max(s.contacts as u64);
            if progress > 0 {
                let v = c.as_ref();
                r.awake +=
                    (v.bodies().len() - v.bed().state().base_count() - v.asleep_count()) as u64;
            }
            if c.state().quiet_steps() >= cd.settle.steps {
                settled = true;
                break;
            }
        }
        r.caps += !settled as u64;
    }
    r.secs = t.elapsed().as_secs_f64();
    r.cpu = (cpu_ns() - cpu0) * 1e-9;
    let m = granbed::metrics::measure(&c.bed(), &granbed::MetricsDef::default());
    r.rho = m.as_ref().map(|m| m.rho).unwrap_or(f64::NAN);
    r.z = m.as_ref().map(|m| m.z).unwrap_or(f64::NAN);
    r.asleep = c.as_ref().asleep_count() as u64;
    r
}

fn bench_deposit(reps: usize) {
    // The unit of work: one CD deposition of n disks (width 32, seed 1) at each
    // critical angle, tolerance 1e-4 unless GRANBED_BENCH_TOL says otherwise.
    let n = std::env::var("GRANBED_BENCH_DEPOSIT_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000usize);
    for theta in env_list("GRANBED_BENCH_DEPOSIT_ANGLES", "30,50,90") {
        let def = BedDef {
            width: 32.0,
            theta_c_deg: theta,
            seed: std::env::var("GRANBED_BENCH_SEED")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(1),
            ..BedDef::default()
        };
        let cd = CdDef {
            solver: solver_from_env(
                std::env::var("GRANBED_BENCH_TOL")
                    .ok()
                    .and_then(|s| s.parse().ok())
                    .unwrap_or(1e-4),
            ),
            ..cd_from_env()
        };
        let mut runs: Vec<DepositRun> = (0..reps.max(1))
            .map(|_| deposit_run(&def, &cd, n))
            .collect();
        runs.sort_by(|a, b| a.secs.partial_cmp(&b.secs).unwrap());
        let (best, med) = (&runs[0], runs[runs.len() / 2].secs);
        println!(
            "deposit {n} disks, theta_c {theta}, tol {:e}, {}: wall min {:.2} s (median {med:.2} s), CPU {:.2} s; {} steps ({:.1}/disk), {:.1} sweeps/step, {:.1} Krylov iterations/step, {:.1} ns CPU per contact visit, unconverged {} (stalled {}), settle caps {}, penetration max {:.1e} d, contacts max {}, rho {:.4}, z {:.4}, asleep {}, seed {}",
            cd.solver.tolerance,
            scheme(&cd),
            best.secs,
            best.cpu,
            best.steps,
            best.steps as f64 / n as f64,
            best.sweeps as f64 / best.steps.max(1) as f64,
            best.krylov as f64 / best.steps.max(1) as f64,
            best.cpu * 1e9 / best.visits.max(1) as f64,
            best.unconverged,
            best.stalled,
            best.caps,
            best.penetration_max,
            best.contacts_max,
            best.rho,
            best.z,
            best.asleep,
            def.seed,
        );
        println!(
            "  unconverged steps: {:.1} % of the sweeps, {:.1} % of the Krylov iterations",
            100.0 * best.sweeps_unconverged as f64 / best.sweeps.max(1) as f64,
            100.0 * best.krylov_unconverged as f64 / best.krylov.max(1) as f64,
        );
        if std::env::var_os("GRANBED_BENCH_WAKE_STATS").is_some() {
            let total: u64 = best.wakes.iter().sum();
            let [st, sw, kr] = best.after_wake;
            println!(
                "  wakes: {total} ({:.1} per step); steps after a step with a wake: {st} ({:.1} %), {:.1} % of the sweeps, {:.1} % of the Krylov iterations; by depth (2 d bins from the top): {:?}",
                total as f64 / best.steps.max(1) as f64,
                100.0 * st as f64 / best.steps.max(1) as f64,
                100.0 * sw as f64 / best.sweeps.max(1) as f64,
                100.0 * kr as f64 / best.krylov.max(1) as f64,
                best.wakes,
            );
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let all = args.is_empty();
    let reps = std::env::var("GRANBED_BENCH_REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3usize);
    if all || args.iter().any(|a| a == "local") {
        bench_local();
    }
    if all || args.iter().any(|a| a == "step") {
        bench_step(reps);
    }
    if all || args.iter().any(|a| a == "deposit") {
        bench_deposit(reps);
    }
}
