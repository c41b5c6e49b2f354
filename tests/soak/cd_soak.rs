// SPDX-License-Identifier: MIT OR Apache-2.0
//! Contact-dynamics soak run: one large CD bed in caller-owned storage, allocated once, stepped
//! for a long time with every CD invariant checked throughout (docs/reliability.md, "Soak").
//!
//! ```text
//! cargo build --release -p granbed-tests --example cd_soak --features cd-soak [--features validate]
//! /usr/bin/time -v target/release/examples/cd_soak relax   [disks=5000] [max_steps=20000] [check_every=10] [seconds=600] [theta_c=30] [seed=1] [width=32] [sleep_steps=0] [wake=1e-3] [tolerance=1e-6]
//! /usr/bin/time -v target/release/examples/cd_soak deposit [disks=5000] [max_steps=0]     [check_every=10] [seconds=600] [theta_c=30] [seed=1] [width=32] [sleep_steps=0] [wake=1e-3] [tolerance=1e-6]
//! ```
//!
//! `relax`: a CA bed of `disks` disks, every disk at rest, stepped by CD until settled (the
//! paper's relaxation protocol, `SettleDef` defaults) or `max_steps` steps or `seconds`.
//! `deposit`: CD deposition of up to `disks` disks (the paper's CD protocol, one release at a
//! time, `release` + steps until settled or the settle cap), until `seconds` have passed.
//!
//! Every `check_every` steps, and after the last: `validate::check_cd` (finite state, domain,
//! overlap within `CD_OVERLAP_TOL`, grid, contact list against the geometry, friction cones),
//! and that no array moved or grew. Every 500 steps a CD snapshot round trip into a second
//! storage (sized once) gives the same state hash. Prints progress and a summary: steps,
//! sweeps, unconverged and stalled steps, speed clamps, the largest overlap seen, solid
//! fraction before and after, wall time, peak resident set (VmHWM). Panics on the first
//! broken invariant. With `--features validate` every step is checked by the kernel too.

use granbed::cd::snapshot as cds;
use granbed::cd::{Body, CdContact, Slot};
use granbed::metrics::{self, MetricsDef};
use granbed::{
    BedDef, BedMut, BedRef, BedState, CdDef, CdLayout, CdMut, CdRef, CdState, Disk, validate,
};
use std::time::Instant;

/// Caller-owned storage of one CD bed, allocated once and written once (so the resident set is
/// all of it from the start).
struct Storage {
    st: BedState,
    disks: Vec<Disk>,
    next: Vec<u32>,
    grid: Vec<u32>,
    cst: CdState,
    bodies: Vec<Body>,
    contacts: Vec<CdContact>,
    slots: Vec<Slot>,
}

impl Storage {
    fn new(def: &BedDef, cd: &CdDef, layout: &CdLayout) -> Storage {
        let cap = layout.bed.capacity;
        Storage {
            st: BedState::new(def, &layout.bed).expect("state"),
            disks: std::hint::black_box(vec![Disk::ZERO; cap]),
            next: std::hint::black_box(vec![u32::MAX; cap]),
            grid: std::hint::black_box(vec![u32::MAX; layout.bed.grid_words]),
            cst: CdState::new(def, cd, layout).expect("cd state"),
            bodies: std::hint::black_box(vec![Body::FIXED; cap]),
            contacts: std::hint::black_box(vec![CdContact::ZERO; layout.contacts]),
            slots: std::hint::black_box(vec![Slot::ZERO; layout.contacts]),
        }
    }
    fn cd(&mut self) -> CdMut<'_> {
        let bed = BedMut::attach(
            &mut self.st,
            &mut self.disks,
            &mut self.next,
            &mut self.grid,
        )
        .expect("attach");
        CdMut::attach(
            bed,
            &mut self.cst,
            &mut self.bodies,
            &mut self.contacts,
            &mut self.slots,
        )
        .expect("attach cd")
    }
    fn bed(&self) -> BedRef<'_> {
        BedRef::new(&self.st, &self.disks, &self.next, &self.grid).expect("view")
    }
    fn view(&self) -> CdRef<'_> {
        CdRef::new(self.bed(), &self.cst, &self.bodies, &self.contacts).expect("cd view")
    }
    fn footprint(&self) -> [usize; 10] {
        [
            self.disks.as_ptr() as usize,
            self.disks.len(),
            self.grid.as_ptr() as usize,
            self.grid.len(),
            self.bodies.as_ptr() as usize,
            self.bodies.len(),
            self.contacts.as_ptr() as usize,
            self.contacts.len(),
            self.slots.as_ptr() as usize,
            self.slots.len(),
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

fn rho(b: &BedRef<'_>) -> f64 {
    match metrics::measure(b, &MetricsDef::default()) {
        Ok(m) if m.band_valid => m.rho,
        _ => f64::NAN,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mode = args.first().cloned().unwrap_or_else(|| "relax".into());
    let relax = match mode.as_str() {
        "relax" => true,
        "deposit" => false,
        m => panic!("mode {m}: relax or deposit"),
    };
    let disks: usize = arg(&args, 1, 5000);
    let max_steps: u64 = arg(&args, 2, if relax { 20_000 } else { 0 });
    let check_every: u64 = arg(&args, 3, 10).max(1);
    let seconds: f64 = arg(&args, 4, 600.0);
    let def = BedDef {
        theta_c_deg: arg(&args, 5, 30.0),
        seed: arg(&args, 6, 1),
        width: arg(&args, 7, 32.0),
        ..BedDef::default()
    };
    let mut cd = CdDef::default();
    cd.solver.sleep_steps = arg(&args, 8, 0);
    cd.solver.wake = arg(&args, 9, cd.solver.wake);
    cd.solver.tolerance = arg(&args, 10, cd.solver.tolerance);
    let cap = def.base_count() + disks;
    let layout = CdLayout::for_def(&def, &cd, cap, 3 * cap + 64).expect("layout");
    println!(
        "cd soak: {mode}, {disks} disks, theta_c {}, seed {}, width {}, check every {check_every} \
         steps, at most {seconds} s, sleep_steps {}, wake {}, tolerance {}, validate feature {}",
        def.theta_c_deg,
        def.seed,
        def.width,
        cd.solver.sleep_steps,
        cd.solver.wake,
        cd.solver.tolerance,
        cfg!(feature = "validate")
    );
    println!(
        "storage: {} disks, {} contacts, {} bytes (fixed)",
        layout.bed.capacity,
        layout.contacts,
        layout.total_bytes()
    );
    let mut a = Storage::new(&def, &cd, &layout);
    {
        let Storage {
            st,
            disks: d,
            next,
            grid,
            ..
        } = &mut a;
        let mut b = BedMut::init(st, d, next, grid, &def, &layout.bed).expect("init");
        if relax {
            b.deposit(disks).expect("CA deposit");
        }
    }
    {
        let Storage {
            st,
            disks: d,
            next,
            grid,
            cst,
            bodies,
            contacts,
            slots,
        } = &mut a;
        let bed = BedMut::attach(st, d, next, grid).expect("attach");
        CdMut::init(bed, cst, bodies, contacts, slots, &cd, &layout).expect("cd init");
    }
    let mut b = Storage::new(&def, &cd, &layout);
    let mut snap = std::hint::black_box(vec![0xEEu8; 600 + 80 * cap + 64 * layout.contacts]);
    let (fa, fb, snap_at) = (a.footprint(), b.footprint(), snap.as_ptr() as usize);
    let rho0 = rho(&a.bed());
    let rss_start = vm_hwm_kib().unwrap_or(0);
    println!("resident after allocating everything: {rss_start} KiB; rho before {rho0:.6}");

    let t0 = Instant::now();
    let (mut steps, mut checks, mut round_trips) = (0u64, 0u64, 0u64);
    let (mut pen_max, mut check_s) = (0.0f64, 0.0f64);
    let mut settled = false;
    let mut settle_steps = 0u32;
    let settle = cd.settle;
    let mut next_report = 0.0;
    if relax {
        a.cd().reset_motion();
    }
    loop {
        let elapsed = t0.elapsed().as_secs_f64();
        if elapsed > seconds || (max_steps > 0 && steps >= max_steps) {
            break;
        }
        if relax {
            if a.cst.quiet_steps() >= settle.steps && steps >= settle.steps as u64 {
                settled = true;
                break;
            }
        } else if steps == 0
            || a.cst.quiet_steps() >= settle.steps
            || settle_steps >= settle.max_steps
        {
            if a.bed().state().len() >= cap {
                settled = a.cst.quiet_steps() >= settle.steps;
                break;
            }
            a.cd().release().expect("release");
            settle_steps = 0;
        }
        let s = a
            .cd()
            .step()
            .unwrap_or_else(|e| panic!("step {steps}: {e:?}"));
        steps += 1;
        settle_steps += 1;
        pen_max = pen_max.max(s.penetration_max);
        if steps.is_multiple_of(check_every) {
            let tc = Instant::now();
            validate::check_cd(&a.view()).unwrap_or_else(|e| panic!("after step {steps}: {e:?}"));
            check_s += tc.elapsed().as_secs_f64();
            checks += 1;
            assert_eq!(a.footprint(), fa, "storage moved or grew");
        }
        if steps.is_multiple_of(500) {
            let w = cds::save(&a.view(), &mut snap).expect("save");
            {
                let Storage {
                    st,
                    disks: d,
                    next,
                    grid,
                    cst,
                    bodies,
                    contacts,
                    slots,
                } = &mut b;
                cds::restore(
                    &snap[..w],
                    st,
                    d,
                    next,
                    grid,
                    cst,
                    bodies,
                    contacts,
                    slots,
                    &layout,
                )
                .expect("restore");
            }
            assert_eq!(
                b.view().state_hash(),
                a.view().state_hash(),
                "round trip at {steps}"
            );
            assert_eq!(b.footprint(), fb, "restore target moved or grew");
            assert_eq!(snap.as_ptr() as usize, snap_at, "snapshot buffer moved");
            round_trips += 1;
        }
        if elapsed >= next_report {
            next_report += 30.0;
            let k = a.cst.counters();
            println!(
                "  {elapsed:>7.1} s  step {steps:>6}  disks {:>5}  contacts {:>5}  sweeps {:>5}  \
                 E {:.1e}  overlap {:.2e}  ke {:.2e}  unconverged {}  rss {} KiB",
                a.bed().state().len(),
                s.contacts,
                s.sweeps,
                s.residual,
                s.penetration_max,
                s.kinetic_energy,
                k.unconverged_steps,
                vm_hwm_kib().unwrap_or(0)
            );
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let tc = Instant::now();
    validate::check_cd(&a.view()).unwrap_or_else(|e| panic!("at the end: {e:?}"));
    check_s += tc.elapsed().as_secs_f64();
    checks += 1;
    let k = *a.cst.counters();
    let rho1 = rho(&a.bed());
    let rss_end = vm_hwm_kib().unwrap_or(0);
    println!(
        "done: {mode}, {} disks, {steps} steps in {wall:.1} s ({:.2} ms/step), settled {settled}; \
         sweeps {} ({:.1}/step), unconverged {} (stalled {}), speed clamps {}, settle-cap hits {}, \
         released {}",
        a.bed().state().len() - def.base_count(),
        1e3 * wall / steps.max(1) as f64,
        k.sweeps,
        k.sweeps as f64 / steps.max(1) as f64,
        k.unconverged_steps,
        k.stalled_steps,
        k.speed_clamps,
        k.settle_cap_hits,
        k.released
    );
    println!(
        "invariants: {checks} check_cd passes ({check_s:.2} s), {round_trips} snapshot round trips; \
         largest end-of-step overlap {pen_max:.3e} d; rho {rho0:.6} -> {rho1:.6}; hash 0x{:016X}",
        a.view().state_hash()
    );
    println!(
        "memory: storage {} bytes x 2, snapshot buffer {} bytes, peak RSS {rss_end} KiB \
         ({rss_start} KiB before the first step)",
        layout.total_bytes(),
        snap.len()
    );
}
