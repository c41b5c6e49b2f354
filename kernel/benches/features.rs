// SPDX-License-Identifier: MIT OR Apache-2.0
//! Per-scene runtime work by feature (issue 7): time and bytes of the same beds in builds with
//! and without each feature, and with a compiled feature asked for or not. A bench binary (a CD
//! deposition takes tenths of seconds, so each figure is the median of a few repetitions).
//! Results and the commands: `docs/footprint.md`, "Runtime work per scene".
//!
//! Run it once per build and compare the lines:
//! ```sh
//! cargo bench -p granbed --bench features --no-default-features --features ca
//! cargo bench -p granbed --bench features --no-default-features --features ca,metrics
//! cargo bench -p granbed --bench features --no-default-features --features ca,metrics,cd
//! cargo bench -p granbed --bench features            # default: + snapshot, sliding
//! ```
//! `GRANBED_BENCH_REPS` (default 5) sets the repetitions.
//!
//! - CA: deposition of 1000 disks (default bed, theta_c = 30°, seed 1): its time and bytes do not
//!   depend on the other features (a CA bed has no contact arrays); metrics cost only when
//!   `metrics::measure` is called.
//! - CD: the firmware scenes (24 and 12 disks on an 8-disk base; a 200-disk bed takes minutes per
//!   deposition, `benches/cd.rs` has the large beds), deposited
//!   with mu_s = ∞ (no sliding asked) in every CD build, and with mu_s = 0.5 when `sliding` is
//!   compiled; the state hashes show that compiling `sliding` in changes no bit of a no-slip run.
//! - The exact local solve in a dependent chain (ns per solve), mu_s = ∞ and, with `sliding`,
//!   mu_s = 0.5.
use granbed::{BedDef, BedMut, BedState, Disk, Layout};
use std::hint::black_box;
use std::time::Instant;

fn reps() -> usize {
    std::env::var("GRANBED_BENCH_REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5)
        .max(1)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn features() -> String {
    let mut f = Vec::new();
    for (on, name) in [
        (cfg!(feature = "ca"), "ca"),
        (cfg!(feature = "metrics"), "metrics"),
        (cfg!(feature = "snapshot"), "snapshot"),
        (cfg!(feature = "cd"), "cd"),
        (cfg!(feature = "sliding"), "sliding"),
        (cfg!(feature = "validate"), "validate"),
    ] {
        if on {
            f.push(name);
        }
    }
    f.join(",")
}

struct CaBed {
    st: BedState,
    disks: Vec<Disk>,
    next: Vec<u32>,
    grid: Vec<u32>,
}

fn ca_bed(def: &BedDef, layout: &Layout) -> CaBed {
    let mut b = CaBed {
        st: BedState::new(def, layout).unwrap(),
        disks: vec![Disk::ZERO; layout.capacity],
        next: vec![0; layout.capacity],
        grid: vec![0; layout.grid_words],
    };
    BedMut::init(
        &mut b.st,
        &mut b.disks,
        &mut b.next,
        &mut b.grid,
        def,
        layout,
    )
    .unwrap();
    b
}

fn ca() {
    let def = BedDef {
        theta_c_deg: 30.0,
        seed: 1,
        ..BedDef::default()
    };
    let n = 1000;
    let layout = Layout::for_def(&def, def.base_count() + n).unwrap();
    let bytes = layout.total_bytes();
    let (mut dep, mut meas) = (Vec::new(), Vec::new());
    let mut hash = 0;
    for _ in 0..reps() {
        let mut b = ca_bed(&def, &layout);
        let mut bed = BedMut::attach(&mut b.st, &mut b.disks, &mut b.next, &mut b.grid).unwrap();
        let t = Instant::now();
        bed.deposit(n).unwrap();
        dep.push(t.elapsed().as_secs_f64());
        hash = bed.as_ref().state_hash();
        #[cfg(feature = "metrics")]
        {
            let t = Instant::now();
            let m = granbed::metrics::measure(&bed.as_ref(), &granbed::MetricsDef::default());
            black_box(m.unwrap());
            meas.push(t.elapsed().as_secs_f64());
        }
    }
    let measure = if meas.is_empty() {
        "not compiled".to_string()
    } else {
        format!("{:.3} ms", 1e3 * median(meas))
    };
    println!(
        "[{}] CA 1000 disks: bytes {} ({:.1} per disk), deposit {:.3} ms, metrics asked {}, hash {:016x}",
        features(),
        bytes,
        bytes as f64 / layout.capacity as f64,
        1e3 * median(dep),
        measure,
        hash
    );
}

#[cfg(feature = "cd")]
mod cd {
    use super::*;
    use granbed::cd::{Body, CdContact, Slot};
    use granbed::{CdDef, CdLayout, CdMut, CdState};

    /// Deposits `n` disks by CD on a bed of width `w`; returns (seconds, bytes, hash, steps).
    fn deposit(w: f64, n: usize, mu_s: f64) -> (f64, usize, u64, u64) {
        let def = BedDef {
            width: w,
            theta_c_deg: 30.0,
            seed: 1,
            ..BedDef::default()
        };
        let cd = CdDef {
            mu_s,
            ..CdDef::default()
        };
        let cap = def.base_count() + n;
        let layout = CdLayout::for_def(&def, &cd, cap, 3 * cap + 64).unwrap();
        let mut b = ca_bed(&def, &layout.bed);
        let mut cst = CdState::new(&def, &cd, &layout).unwrap();
        let mut bodies = vec![Body::ZERO; cap];
        let mut contacts = vec![CdContact::ZERO; layout.contacts];
        let mut slots = vec![Slot::ZERO; layout.contacts];
        let bed = BedMut::attach(&mut b.st, &mut b.disks, &mut b.next, &mut b.grid).unwrap();
        let mut c = CdMut::init(
            bed,
            &mut cst,
            &mut bodies,
            &mut contacts,
            &mut slots,
            &cd,
            &layout,
        )
        .unwrap();
        let t = Instant::now();
        let sum = c.deposit(n).unwrap();
        let s = t.elapsed().as_secs_f64();
        (s, layout.total_bytes(), c.as_ref().state_hash(), sum.steps)
    }

    fn scene(w: f64, n: usize, mu_s: f64) {
        let mut ts = Vec::new();
        let mut last = (0, 0, 0);
        for _ in 0..reps() {
            let (t, bytes, h, steps) = deposit(w, n, mu_s);
            ts.push(t);
            last = (bytes, h, steps);
        }
        let cap = w as usize + n;
        println!(
            "[{}] CD width {w} + {n} disks, mu_s {mu_s}: bytes {} ({} contacts), deposit {:.1} ms ({} steps), hash {:016x}",
            features(),
            last.0,
            3 * cap + 64,
            1e3 * median(ts),
            last.2,
            last.1
        );
    }

    /// ns per exact local solve, each q depending on the previous solution (as in a sweep).
    fn local(mu_s: f64) {
        use granbed::cd::local::{Block, Law, solve_prepared};
        let mut z = 1u64;
        let mut next = || {
            z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((x ^ (x >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 4096;
        let mut items = Vec::with_capacity(n);
        for _ in 0..n {
            let (im, ii) = (1.0 / 0.785, 2.0 / (0.785 * 0.25));
            let fixed = next() < 0.3;
            let b = if fixed {
                Block::for_pair(im, ii, 0.5, 0.0, 0.0, 0.5)
            } else {
                Block::for_pair(im, ii, 0.5, im, ii, 0.5)
            };
            let q = [-next() - 0.01, next() - 0.5, next() - 0.5];
            items.push((b.prepare(), q));
        }
        let law = Law {
            k_roll: 0.5 * 30f64.to_radians().tan(),
            mu_s,
        };
        let mut ts = Vec::new();
        for _ in 0..reps().max(21) {
            let t = Instant::now();
            let mut acc = 0.0;
            for _ in 0..50 {
                for (p, q) in &items {
                    let q = [q[0], q[1] + 1e-9 * acc, q[2]];
                    let (r, _) = solve_prepared(black_box(p), &law, q);
                    acc = r[1];
                }
            }
            black_box(acc);
            ts.push(t.elapsed().as_secs_f64() * 1e9 / (50 * n) as f64);
        }
        // The minimum: a load-insensitive figure for a loop this short.
        let min = ts.iter().copied().fold(f64::INFINITY, f64::min);
        println!(
            "[{}] local solve, mu_s {mu_s}: min {:.2} ns, median {:.2} ns",
            features(),
            min,
            median(ts)
        );
    }

    pub fn run() {
        println!(
            "[{}] size_of Body {} CdContact {} Slot {} CdState {}",
            features(),
            core::mem::size_of::<Body>(),
            core::mem::size_of::<CdContact>(),
            core::mem::size_of::<Slot>(),
            core::mem::size_of::<CdState>()
        );
        local(f64::INFINITY);
        #[cfg(feature = "sliding")]
        local(0.5);
        scene(8.0, 24, f64::INFINITY);
        #[cfg(feature = "sliding")]
        scene(8.0, 24, 0.5);
        scene(8.0, 12, f64::INFINITY);
        #[cfg(feature = "sliding")]
        scene(8.0, 12, 0.5);
    }
}

fn main() {
    println!(
        "[{}] size_of BedState {} Disk {}",
        features(),
        core::mem::size_of::<BedState>(),
        core::mem::size_of::<Disk>()
    );
    ca();
    #[cfg(feature = "cd")]
    cd::run();
}
