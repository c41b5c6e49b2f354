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

/// A contact-dynamics scene of the cross-language drivers (`examples/c/cd.c` and its C++,
/// Fortran and Rust twins): the default bed definition with `width`, `theta_c_deg` and `seed`,
/// `disks` disks by CD deposition, then `steps` more time steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CdScene {
    /// Bed width, diameters.
    pub width: f64,
    /// Critical angle, degrees (mu_r = tan theta_c).
    pub theta_c_deg: f64,
    /// Seed of the bed's random streams.
    pub seed: u64,
    /// Disks released by CD deposition.
    pub disks: usize,
    /// Time steps after the deposition.
    pub steps: usize,
}

impl CdScene {
    /// The CD golden scene (docs/determinism.md): width 8, theta_c 30, seed 7, 30 disks,
    /// 10 steps.
    pub const GOLDEN: CdScene = CdScene {
        width: 8.0,
        theta_c_deg: 30.0,
        seed: 7,
        disks: 30,
        steps: 10,
    };

    /// The scene as driver arguments: `width theta_c seed disks steps`.
    pub fn args(&self) -> [String; 5] {
        [
            format!("{}", self.width),
            format!("{}", self.theta_c_deg),
            self.seed.to_string(),
            self.disks.to_string(),
            self.steps.to_string(),
        ]
    }

    /// The bed definition.
    pub fn def(&self) -> BedDef {
        BedDef {
            width: self.width,
            theta_c_deg: self.theta_c_deg,
            seed: self.seed,
            ..BedDef::default()
        }
    }
}

/// Contact capacity the drivers give a CD bed of `disk_capacity` disks (the kernel's advice,
/// `CdLayout::for_def`: 3 N + 64).
pub fn cd_contact_capacity(disk_capacity: usize) -> usize {
    3 * disk_capacity + 64
}

/// A CD bed in `Vec`s, sized as `gb_cd_size` sizes it (disk capacity `base + extra`, contact
/// capacity [`cd_contact_capacity`]), with `ca` disks deposited by the critical-angle model
/// first, as `gb_cd_init(.., ca_disks = ca, ..)` does.
pub struct HeapCd {
    st: BedState,
    disks: Vec<Disk>,
    next: Vec<u32>,
    grid: Vec<u32>,
    cst: granbed::CdState,
    bodies: Vec<granbed::cd::Body>,
    contacts: Vec<granbed::cd::CdContact>,
    slots: Vec<granbed::cd::Slot>,
}

impl HeapCd {
    /// A new CD bed (module docs).
    pub fn new(def: &BedDef, extra: usize, ca: usize) -> HeapCd {
        use granbed::cd::{Body, CdContact, Slot};
        let cd = granbed::CdDef::default();
        let cap = def.base_count() + extra;
        let layout =
            granbed::CdLayout::for_def(def, &cd, cap, cd_contact_capacity(cap)).expect("layout");
        let mut st = BedState::new(def, &layout.bed).expect("state");
        let mut disks = vec![Disk::ZERO; cap];
        let mut next = vec![0u32; cap];
        let mut grid = vec![0u32; layout.bed.grid_words];
        let mut cst = granbed::CdState::new(def, &cd, &layout).expect("cd state");
        let mut bodies = vec![Body::ZERO; cap];
        let mut contacts = vec![CdContact::ZERO; layout.contacts];
        let mut slots = vec![Slot::ZERO; layout.contacts];
        {
            let mut b = BedMut::init(&mut st, &mut disks, &mut next, &mut grid, def, &layout.bed)
                .expect("init");
            b.deposit(ca).expect("CA deposit");
            granbed::CdMut::init(
                b,
                &mut cst,
                &mut bodies,
                &mut contacts,
                &mut slots,
                &cd,
                &layout,
            )
            .expect("CD init");
        }
        HeapCd {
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

    /// Mutable view.
    pub fn view_mut(&mut self) -> granbed::CdMut<'_> {
        let b = BedMut::attach(
            &mut self.st,
            &mut self.disks,
            &mut self.next,
            &mut self.grid,
        )
        .expect("attach bed");
        granbed::CdMut::attach(
            b,
            &mut self.cst,
            &mut self.bodies,
            &mut self.contacts,
            &mut self.slots,
        )
        .expect("attach CD")
    }

    /// Read-only view.
    pub fn view(&self) -> granbed::CdRef<'_> {
        let b =
            granbed::BedRef::new(&self.st, &self.disks, &self.next, &self.grid).expect("bed view");
        granbed::CdRef::new(b, &self.cst, &self.bodies, &self.contacts).expect("CD view")
    }
}

/// Runs `scene` through the kernel's Rust API: the bed after the CD deposition and the steps,
/// and the deposition's summary.
pub fn cd_run(scene: &CdScene) -> (HeapCd, granbed::cd::RunSummary) {
    let mut bed = HeapCd::new(&scene.def(), scene.disks, 0);
    let sum = {
        let mut m = bed.view_mut();
        let sum = m.deposit(scene.disks).expect("CD deposit");
        for _ in 0..scene.steps {
            m.step().expect("step");
        }
        sum
    };
    (bed, sum)
}

/// The report `examples/c/cd.c` prints for `scene`, line for line, from the Rust API.
pub fn cd_report(scene: &CdScene) -> String {
    let (bed, sum) = cd_run(scene);
    let v = bed.view();
    // The bottom-70 % band: the standard band is empty in beds this thin.
    let mdef = metrics::MetricsDef {
        band: metrics::Band::Bottom70,
        ..metrics::MetricsDef::default()
    };
    let m = metrics::measure(&v.bed(), &mdef).expect("measure");
    let rho = if m.band_valid {
        format!("{:.9}", m.rho)
    } else {
        "none".to_string()
    };
    let last = v.state().last_step();
    let mut n_forces = 0usize;
    let mut sum_normal = 0.0f64;
    v.for_each_force(|f| {
        n_forces += 1;
        sum_normal += f.normal;
    });
    let mut net = vec![[0.0f64; 3]; v.bed().disks().len()];
    v.net_forces_into(&mut net);
    let mut net_max = 0.0f64;
    for (f, b) in net.iter().zip(v.bodies()) {
        if b.fixed == 0 {
            for c in f {
                net_max = net_max.max(c.abs());
            }
        }
    }
    let k = v.state().counters();
    format!(
        "granbed {ver} cd\n\
         scene width={w:.9} theta_c={t:.9} seed={seed} disks={disks} steps={steps}\n\
         deposit steps={ds} unconverged={du} settle_cap_hits={dh} disks={dd}\n\
         bed len={len} rho={rho}\n\
         last contacts={lc} active={la} rolling={lr} converged={lv} \
         kinetic_energy={ke:.9} penetration_max={pm:.9}\n\
         forces count={fc} force_bearing={fb} sum_normal={sn:.9} net_max={nm:.9}\n\
         counters steps={c0} sweeps={c1} unconverged={c2} stalled={c3} speed_clamps={c4} \
         settle_cap_hits={c5} released={c6}\n\
         hash=0x{hash:016X}\n",
        ver = granbed::VERSION,
        w = scene.width,
        t = scene.theta_c_deg,
        seed = scene.seed,
        disks = scene.disks,
        steps = scene.steps,
        ds = sum.steps,
        du = sum.unconverged_steps,
        dh = sum.settle_cap_hits,
        dd = sum.disks,
        len = v.bed().state().len(),
        lc = last.contacts,
        la = last.active,
        lr = last.rolling,
        lv = last.converged,
        ke = last.kinetic_energy,
        pm = last.penetration_max,
        fc = n_forces,
        fb = v.force_bearing(1e-6),
        sn = sum_normal,
        nm = net_max,
        c0 = k.steps,
        c1 = k.sweeps,
        c2 = k.unconverged_steps,
        c3 = k.stalled_steps,
        c4 = k.speed_clamps,
        c5 = k.settle_cap_hits,
        c6 = k.released,
        hash = v.state_hash(),
    )
}

/// What `tests/c_abi/cd_relax.c` prints for the relaxation of a CA bed of `disks` disks
/// (definition of `scene`, its `disks` and `steps` ignored): the summary's counts, every
/// disk's displacement as the 16 hex digits of its bit pattern, and the CD state hash.
pub fn cd_relax_report(scene: &CdScene, disks: usize) -> String {
    let mut bed = HeapCd::new(&scene.def(), disks, disks);
    let n = bed.view().bed().state().len();
    let mut disp = vec![0.0f64; n];
    let s = bed.view_mut().relax(&mut disp).expect("relax");
    let mut out = format!(
        "relax len={n} steps={} unconverged={} settled={}\n",
        s.run.steps, s.run.unconverged_steps, s.settled
    );
    for (k, d) in disp.iter().enumerate() {
        out.push_str(&format!("{k} {:016X}\n", d.to_bits()));
    }
    out.push_str(&format!("hash=0x{:016X}\n", bed.view().state_hash()));
    out
}
