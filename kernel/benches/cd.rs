// SPDX-License-Identifier: MIT OR Apache-2.0
//! Contact-dynamics benchmarks (a bench binary, not criterion: a deposition takes seconds to
//! minutes, so each figure is the minimum or median over a few repetitions). Results and the
//! machine they were measured on: `docs/performance-cd.md`.
//!
//! `cargo bench -p granbed --bench cd -- [local] [step] [deposit]` (all three by default).
//! Environment:
//! - `GRANBED_BENCH_DEPOSIT_N` (default 1000): disks per CD deposition (width 32);
//! - `GRANBED_BENCH_DEPOSIT_ANGLES` (default "30,50,90");
//! - `GRANBED_BENCH_STEP_SIZES` (default "200,1000"; add 5000 for the large bed);
//! - `GRANBED_BENCH_REPS` (default 3).
use granbed::cd::local::{Block, Law, Prepared, solve_prepared};
use granbed::cd::{Body, CdContact, Slot};
use granbed::{BedDef, BedMut, BedState, CdDef, CdLayout, CdMut, CdState, Disk, SolverDef};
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

/// A CD bed on the heap.
#[derive(Clone)]
struct Heap {
    st: BedState,
    disks: Vec<Disk>,
    next: Vec<u32>,
    grid: Vec<u32>,
    cst: CdState,
    bodies: Vec<Body>,
    contacts: Vec<CdContact>,
    slots: Vec<Slot>,
}

impl Heap {
    fn new(def: &BedDef, cd: &CdDef, extra: usize, ca: usize) -> Heap {
        let cap = def.base_count() + extra;
        let layout = CdLayout::for_def(def, cd, cap, 3 * cap + 64).unwrap();
        let mut st = BedState::new(def, &layout.bed).unwrap();
        let mut disks = vec![Disk::ZERO; cap];
        let mut next = vec![0u32; cap];
        let mut grid = vec![0u32; layout.bed.grid_words];
        BedMut::init(&mut st, &mut disks, &mut next, &mut grid, def, &layout.bed)
            .unwrap()
            .deposit(ca)
            .unwrap();
        let mut cst = CdState::new(def, cd, &layout).unwrap();
        let mut bodies = vec![Body::ZERO; cap];
        let mut contacts = vec![CdContact::ZERO; layout.contacts];
        let mut slots = vec![Slot::ZERO; layout.contacts];
        {
            let bed = BedMut::attach(&mut st, &mut disks, &mut next, &mut grid).unwrap();
            CdMut::init(
                bed,
                &mut cst,
                &mut bodies,
                &mut contacts,
                &mut slots,
                cd,
                &layout,
            )
            .unwrap();
        }
        Heap {
            st,
            disks,
            next,
            grid,
            cst,
            bodies,
            contacts,
            slots,
        }
    }
    fn cd(&mut self) -> CdMut<'_> {
        let bed = BedMut::attach(
            &mut self.st,
            &mut self.disks,
            &mut self.next,
            &mut self.grid,
        )
        .unwrap();
        CdMut::attach(
            bed,
            &mut self.cst,
            &mut self.bodies,
            &mut self.contacts,
            &mut self.slots,
        )
        .unwrap()
    }
}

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

fn bench_step(reps: usize) {
    // A CA bed (theta_c = 30°, width 32) relaxed by CD, then resting under gravity: the
    // cost of one step at each tolerance, each from the same relaxed bed (median and minimum
    // over 50 steps, after 20 warm-up steps at that tolerance).
    for n in env_list("GRANBED_BENCH_STEP_SIZES", "200,1000") {
        let n = n as usize;
        let def = BedDef {
            width: 32.0,
            theta_c_deg: 30.0,
            seed: 1,
            ..BedDef::default()
        };
        let cd = CdDef::default();
        let mut h = Heap::new(&def, &cd, n, n);
        let t = Instant::now();
        let r = h.cd().relax(&mut []).unwrap();
        println!(
            "bed {n} disks: relax {:.2?} ({} steps, {:.0} sweeps/step, rho {:.4} -> {:.4}, settled {})",
            t.elapsed(),
            r.run.steps,
            r.run.sweeps_mean,
            r.rho_before,
            r.rho_after,
            r.settled
        );
        let relaxed = h;
        for tol in [1e-2, 1e-4, 1e-6, 1e-8] {
            // Every tolerance starts from the same relaxed bed.
            let mut h = relaxed.clone();
            h.cst
                .set_solver(SolverDef {
                    tolerance: tol,
                    ..SolverDef::default()
                })
                .unwrap();
            let mut c = h.cd();
            for _ in 0..20 {
                c.step().unwrap();
            }
            let mut times = Vec::new();
            let (mut sweeps, mut contacts, mut res) = (0u64, 0u64, 0.0f64);
            for _ in 0..50 * reps.max(1) / 3 {
                let t = Instant::now();
                let s = c.step().unwrap();
                times.push(t.elapsed().as_secs_f64() * 1e6);
                sweeps += s.sweeps as u64;
                contacts = s.contacts as u64;
                res = res.max(s.residual);
            }
            let k = times.len();
            times.sort_by(|a, b| a.partial_cmp(b).unwrap());
            println!(
                "  tol {tol:e}: step median {:.1} us (min {:.1}), {:.2} sweeps/step, {contacts} contacts, residual max {res:.1e}",
                times[k / 2],
                times[0],
                sweeps as f64 / k as f64
            );
        }
    }
}

fn bench_deposit(reps: usize) {
    let n = std::env::var("GRANBED_BENCH_DEPOSIT_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000usize);
    for theta in env_list("GRANBED_BENCH_DEPOSIT_ANGLES", "30,50,90") {
        let def = BedDef {
            width: 32.0,
            theta_c_deg: theta,
            seed: 1,
            ..BedDef::default()
        };
        let cd = CdDef::default();
        let mut best = f64::INFINITY;
        let mut line = String::new();
        for _ in 0..reps.max(1) {
            let mut h = Heap::new(&def, &cd, n, 0);
            let t = Instant::now();
            let s = h.cd().deposit(n).unwrap();
            let dt = t.elapsed().as_secs_f64();
            if dt < best {
                best = dt;
                line = format!(
                    "{} steps ({:.1}/disk), {:.1} sweeps/step, unconverged {}, settle caps {}, penetration max {:.1e} d, contacts max {}",
                    s.steps,
                    s.steps as f64 / n as f64,
                    s.sweeps_mean,
                    s.unconverged_steps,
                    s.settle_cap_hits,
                    s.penetration_max,
                    s.contacts_max
                );
            }
        }
        println!("deposit {n} disks, theta_c {theta}: best {best:.2} s; {line}");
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
