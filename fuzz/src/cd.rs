// SPDX-License-Identifier: MIT OR Apache-2.0
//! Fuzz target `cd`: the kernel's contact-dynamics API, called directly (there is no CD C ABI
//! yet). The kernel is built with `validate`, so every step also runs `validate::check_cd`.
//!
//! Input: a small bed definition (width, boundaries, radii, angle, seed), a `CdDef` with up to
//! eight fields set to fuzzed values (NaN, ±inf, 0, negative, huge, subnormal, any bits; enums
//! any index), the capacities (disk places, contact places: too few contacts on purpose
//! sometimes), CA disks deposited first, then up to 48 calls: deposit, release, step (1–8),
//! run_until_settled, relax, add_disk and set_velocity (fuzzed values), set_def / set_solver /
//! set_settle (fuzzed), clear_warm_start, reset_motion, snapshot save and restore (into fresh
//! storage, and damaged over the live bed).
//!
//! Property (a violation panics, which libFuzzer reports as a crash):
//! - a `CdDef` either validates or is refused with `NonFinite` / `InvalidArgument` (or the bed
//!   definition's own error), and a refused one changes nothing (`set_*`: same state);
//! - every call returns `Ok` or an error it documents; never `Invariant(..)` (the step's
//!   validation: non-finite state, overlap beyond `CD_OVERLAP_TOL`, contact list, grid or
//!   cones broken), except `Invariant(Overlap)` after the harness itself placed a disk into
//!   another with `add_disk`, which does not check overlaps (documented);
//! - a refused call leaves the bed's state hash unchanged;
//! - a snapshot restores to the saved hash, a damaged one is refused and leaves the live bed
//!   untouched, and the bed continues after a restore (the run goes on on the restored copy).
//!
//! The loop counts a fuzzed definition may carry (sweeps, Krylov iterations, settle caps) are
//! checked as given, then clamped before the bed is built, so that one input stays within a
//! few milliseconds of stepping.

use crate::Input;
use kernel::cd::snapshot as cds;
use kernel::cd::{
    Body, CdContact, ClosingLaw, Preconditioner, RollingRadius, RunSummary, SettleDef, Slot,
    SolverDef, SweepOrder,
};
use kernel::{
    BedDef, BedMut, BedRef, BedState, Bottom, CdDef, CdLayout, CdMut, CdRef, CdState, Disk, Error,
    Invariant, Lateral,
};

/// Caller-owned storage of one CD bed (also used by the finding tests of
/// `fuzz/tests/replay.rs`).
#[derive(Clone)]
pub struct Store {
    st: BedState,
    disks: Vec<Disk>,
    next: Vec<u32>,
    grid: Vec<u32>,
    cst: CdState,
    bodies: Vec<Body>,
    contacts: Vec<CdContact>,
    slots: Vec<Slot>,
    layout: CdLayout,
}

impl Store {
    /// The bed of `def` in `layout`, `ca` disks deposited by the CA model (none when they do
    /// not fit), made a CD bed of `cd`.
    pub fn new(def: &BedDef, cd: &CdDef, layout: &CdLayout, ca: usize) -> Result<Store, Error> {
        let mut st = BedState::new(def, &layout.bed)?;
        let cap = layout.bed.capacity;
        let mut disks = vec![Disk::ZERO; cap];
        let mut next = vec![0u32; cap];
        let mut grid = vec![0u32; layout.bed.grid_words];
        {
            let mut b = BedMut::init(&mut st, &mut disks, &mut next, &mut grid, def, &layout.bed)?;
            // CA deposition refuses too many disks as a whole.
            let _ = b.deposit(ca);
        }
        let mut cst = CdState::new(def, cd, layout)?;
        let mut bodies = vec![Body::ZERO; cap];
        let mut contacts = vec![CdContact::ZERO; layout.contacts];
        let mut slots = vec![Slot::ZERO; layout.contacts];
        {
            let bed = BedMut::attach(&mut st, &mut disks, &mut next, &mut grid)?;
            CdMut::init(
                bed,
                &mut cst,
                &mut bodies,
                &mut contacts,
                &mut slots,
                cd,
                layout,
            )?;
        }
        Ok(Store {
            st,
            disks,
            next,
            grid,
            cst,
            bodies,
            contacts,
            slots,
            layout: *layout,
        })
    }
    /// The CD bed, attached.
    pub fn cd(&mut self) -> CdMut<'_> {
        let bed = BedMut::attach(
            &mut self.st,
            &mut self.disks,
            &mut self.next,
            &mut self.grid,
        )
        .expect("attach bed");
        CdMut::attach(
            bed,
            &mut self.cst,
            &mut self.bodies,
            &mut self.contacts,
            &mut self.slots,
        )
        .expect("attach cd")
    }
    fn view(&self) -> CdRef<'_> {
        let bed = BedRef::new(&self.st, &self.disks, &self.next, &self.grid).expect("bed view");
        CdRef::new(bed, &self.cst, &self.bodies, &self.contacts).expect("cd view")
    }
    fn hash(&self) -> u64 {
        self.view().state_hash()
    }
    fn save(&self) -> Vec<u8> {
        let v = self.view();
        let mut buf = vec![0u8; cds::size(&v)];
        assert_eq!(cds::save(&v, &mut buf), Ok(buf.len()), "save");
        buf
    }
    fn restore(&mut self, bytes: &[u8]) -> Result<(), Error> {
        let layout = self.layout;
        cds::restore(
            bytes,
            &mut self.st,
            &mut self.disks,
            &mut self.next,
            &mut self.grid,
            &mut self.cst,
            &mut self.bodies,
            &mut self.contacts,
            &mut self.slots,
            &layout,
        )
        .map(|_| ())
    }
    fn raw_eq(&self, o: &Store) -> bool {
        self.st == o.st
            && self.disks == o.disks
            && self.next == o.next
            && self.grid == o.grid
            && self.cst == o.cst
            && self.bodies == o.bodies
            && self.contacts == o.contacts
    }
}

fn bed_def(inp: &mut Input<'_>) -> BedDef {
    let b = inp.u8();
    let width = [4.0, 5.0, 6.0, 8.0, 12.0, 2.0, 3.0, 16.0][(b & 7) as usize];
    let walls = b & 8 != 0;
    let floor = b & 16 != 0;
    let poly = b & 32 != 0;
    let theta = match inp.u8() {
        t @ 0..=90 => t as f64,
        t @ 91..=180 => (t - 90) as f64 + 0.5,
        _ => 90.0,
    };
    BedDef {
        width,
        theta_c_deg: theta,
        seed: inp.u8() as u64,
        lateral: if walls {
            Lateral::Walls
        } else {
            Lateral::Periodic
        },
        bottom: if floor {
            Bottom::Floor
        } else {
            Bottom::BaseRow
        },
        radius: if poly { 0.35 } else { 0.5 },
        radius_max: if poly { 0.6 } else { 0.5 },
        grid_rows: 0,
        ..BedDef::default()
    }
}

/// A u32 field value: 0, 1, small, default-like, or huge.
fn u32_field(inp: &mut Input<'_>) -> u32 {
    match inp.u8() % 6 {
        0 => 0,
        1 => 1,
        2 => inp.u8() as u32,
        3 => inp.u16() as u32,
        4 => u32::MAX,
        _ => inp.u32(),
    }
}

/// Sets up to eight fields of `d` to fuzzed values.
fn fuzz_def(inp: &mut Input<'_>, d: &mut CdDef) {
    let n = inp.u8() % 9;
    for _ in 0..n {
        let which = inp.u8() % 35;
        match which {
            0 => d.diameter_m = inp.f64(),
            1 => d.gravity = inp.f64(),
            2 => d.dt = inp.f64(),
            3 => d.v_max = inp.f64(),
            4 => d.theta = inp.f64(),
            5 => d.density = inp.f64(),
            6 => d.mu_s = inp.f64(),
            7 => d.alert_margin = inp.f64(),
            8 => d.push_out = inp.f64(),
            9 => d.solver.tolerance = inp.f64(),
            10 => d.solver.max_factor = inp.f64(),
            11 => d.solver.relaxation = inp.f64(),
            12 => d.settle.speed = inp.f64(),
            13 => d.settle.release_gap = inp.f64(),
            14 => d.solver.max_sweeps = u32_field(inp),
            15 => d.solver.check_interval = u32_field(inp),
            16 => d.solver.stall_sweeps = u32_field(inp),
            17 => d.solver.cold_max_sweeps = u32_field(inp),
            18 => d.solver.krylov = u32_field(inp),
            19 => d.solver.krylov_every = u32_field(inp),
            20 => d.settle.steps = u32_field(inp),
            21 => d.settle.max_steps = u32_field(inp),
            22 => d.settle.relax_max_steps = u32_field(inp),
            23 => {
                d.rolling_radius = [
                    RollingRadius::Candidate,
                    RollingRadius::Reduced,
                    RollingRadius::Mean,
                    RollingRadius::Max,
                ][(inp.u8() % 4) as usize]
            }
            24 => {
                d.solver.order = [
                    SweepOrder::Forward,
                    SweepOrder::Alternating,
                    SweepOrder::Shuffled,
                ][(inp.u8() % 3) as usize]
            }
            25 => d.solver.krylov_growth = u32_field(inp),
            26 => d.projection = inp.f64(),
            27 => d.solver.projection_sweeps = u32_field(inp),
            28 => d.closing = [ClosingLaw::Frictionless, ClosingLaw::Full][(inp.u8() % 2) as usize],
            29 => d.touch = inp.f64(),
            30 => d.solver.sleep_steps = u32_field(inp),
            31 => d.solver.sleep_speed = inp.f64(),
            32 => d.solver.wake = inp.f64(),
            33 => {
                d.solver.preconditioner =
                    [Preconditioner::BlockJacobi, Preconditioner::Tree][(inp.u8() % 2) as usize]
            }
            _ => {
                // Paper-like variations that stay valid: theta 1, mu_s finite, sleeping on.
                d.theta = 1.0;
                d.mu_s = 0.2 + (inp.u8() % 8) as f64 * 0.1;
                d.solver.sleep_steps = 1 + (inp.u8() % 8) as u32;
                d.solver.wake = [1e-3, 1e-2, 1e-1, 1.0][(inp.u8() % 4) as usize];
            }
        }
    }
}

/// The loop counts clamped so that one input steps for milliseconds, not hours.
fn bounded(mut d: CdDef) -> CdDef {
    let s: &mut SolverDef = &mut d.solver;
    s.max_sweeps = s.max_sweeps.min(300);
    s.cold_max_sweeps = s.cold_max_sweeps.min(2000);
    s.krylov = s.krylov.min(100);
    s.projection_sweeps = s.projection_sweeps.min(1000);
    let t: &mut SettleDef = &mut d.settle;
    t.steps = t.steps.min(20);
    t.max_steps = t.max_steps.min(200);
    t.relax_max_steps = t.relax_max_steps.min(200);
    d
}

/// Errors a CD definition can be refused with (the bed definition's own included).
fn def_error(e: Error) -> bool {
    !matches!(
        e,
        Error::Invariant(_) | Error::BadSnapshot | Error::CapacityExceeded | Error::BandEmpty
    )
}

/// `true` if disk `(x, y, r)` overlaps a disk of `s` beyond the CD tolerance (the harness's
/// own check, for disks it adds without the kernel checking).
fn overlaps(s: &Store, x: f64, y: f64, r: f64) -> bool {
    let def = s.st.def();
    let tol = kernel::validate::CD_OVERLAP_TOL;
    let n = s.st.len();
    let wall = def.lateral == Lateral::Walls
        && (x < r * (1.0 - 2.0 * tol) || def.width - x < r * (1.0 - 2.0 * tol));
    let floor = def.bottom == Bottom::Floor && y < r * (1.0 - 2.0 * tol);
    wall || floor
        || s.disks[..n].iter().any(|d| {
            let mut dx = (d.x - x).abs();
            if def.lateral == Lateral::Periodic {
                dx = dx.min(def.width - dx);
            }
            let dy = d.y - y;
            (dx * dx + dy * dy).sqrt() < (d.r + r) * (1.0 - tol) * 1.0001
        })
}

/// The `cd` fuzz target (module docs).
pub fn cd(data: &[u8]) {
    let mut inp = Input::new(data);
    let def = bed_def(&mut inp);
    let mut cdef = CdDef::default();
    fuzz_def(&mut inp, &mut cdef);
    let extra = 1 + (inp.u8() % 24) as usize;
    let cmode = inp.u8();
    let ca = (inp.u8() % 32) as usize;
    // The definition as fuzzed: validates or is refused with a definition error.
    let base = match def.validate() {
        Ok(()) => def.base_count(),
        Err(_) => return,
    };
    let cap = base + extra;
    let contacts = match cmode % 4 {
        0 => (cmode / 4) as usize,
        _ => 3 * cap + 64,
    };
    match CdLayout::for_def(&def, &cdef, cap, contacts) {
        Ok(_) => {}
        Err(e) => {
            assert!(def_error(e), "CdLayout refused with {e:?}");
            return;
        }
    }
    let cdef = bounded(cdef);
    let layout = CdLayout::for_def(&def, &cdef, cap, contacts).expect("bounded def validates");
    let debug = std::env::var_os("GB_FUZZ_DEBUG").is_some();
    if debug {
        eprintln!("bed {def:?}\ncd {cdef:?}\ncap {cap} contacts {contacts} ca {ca}");
    }
    let mut s = match Store::new(&def, &cdef, &layout, ca.min(extra)) {
        Ok(s) => s,
        Err(e) => panic!("store: {e:?}"),
    };
    // Set when the harness placed a disk into another (add_disk does not check overlaps).
    let mut forced_overlap = false;
    for _ in 0..48 {
        if !inp.more() {
            break;
        }
        let op = inp.u8() % 14;
        let before = s.hash();
        if debug {
            eprintln!(
                "op {op} (len {}, contacts {})",
                s.st.len(),
                s.cst.contact_count()
            );
        }
        let r: Result<(), Error> = match op {
            0 => {
                let n = match inp.u8() % 4 {
                    0 => 0,
                    1 => 1,
                    2 => 2,
                    _ => usize::MAX,
                };
                let r = s.cd().deposit(n).map(|_| ());
                if n == usize::MAX {
                    assert_eq!(r, Err(Error::CapacityExceeded), "deposit(MAX)");
                    assert_eq!(s.hash(), before, "deposit(MAX) changed the bed");
                }
                r
            }
            1 => s.cd().release().map(|_| ()),
            2 | 3 => {
                let k = 1 + inp.u8() % 8;
                let mut r = Ok(());
                for _ in 0..k {
                    r = s.cd().step().map(|_| ());
                    if r.is_err() {
                        break;
                    }
                }
                r
            }
            4 => {
                let mut sum = RunSummary::default();
                let m = (inp.u8() % 50) as u32;
                s.cd().run_until_settled(m, &mut sum).map(|_| ())
            }
            5 => {
                let mut disp = vec![f64::NAN; (inp.u8() % 40) as usize];
                let r = s.cd().relax(&mut disp).map(|_| ());
                if r.is_ok() {
                    let n = s.st.len().min(disp.len());
                    assert!(
                        disp[..n].iter().all(|d| d.is_finite() && *d >= 0.0),
                        "relax disp"
                    );
                }
                r
            }
            6 => {
                let (x, y, rad) = (inp.f64(), inp.f64(), inp.f64());
                let fixed = inp.u8() & 1 != 0;
                if debug {
                    eprintln!("  add_disk({x:e}, {y:e}, {rad:e}, {fixed})");
                }
                let over =
                    x.is_finite() && y.is_finite() && rad.is_finite() && overlaps(&s, x, y, rad);
                let r = s.cd().add_disk(x, y, rad, fixed).map(|_| ());
                if r.is_ok() && over {
                    forced_overlap = true;
                }
                r
            }
            7 => {
                let k = inp.u8() as usize % (s.st.len() + 2);
                let (vx, vy, w) = (inp.f64(), inp.f64(), inp.f64());
                s.cd().set_velocity(k, vx, vy, w)
            }
            8 => {
                let mut d = *s.cst.def();
                fuzz_def(&mut inp, &mut d);
                let d = if inp.u8() & 1 == 0 { bounded(d) } else { d };
                let old = s.cst.clone();
                let r = s.cd().set_def(&d);
                match r {
                    Ok(()) => {
                        // Keep the run bounded: a huge settle cap is valid but not steppable here.
                        let b = bounded(*s.cst.def());
                        s.cd().set_def(&b).expect("bounded");
                    }
                    Err(e) => {
                        assert!(def_error(e), "set_def refused with {e:?}");
                        assert!(s.cst == old, "refused set_def changed the state");
                    }
                }
                r
            }
            9 => {
                let mut d = *s.cst.def();
                fuzz_def(&mut inp, &mut d);
                let old = s.cst.clone();
                let r = if inp.u8() & 1 == 0 {
                    s.cst.set_solver(bounded(d).solver)
                } else {
                    s.cst.set_settle(bounded(d).settle)
                };
                if let Err(e) = r {
                    assert!(def_error(e), "set_solver/settle refused with {e:?}");
                    assert!(s.cst == old, "refused set_* changed the state");
                }
                r
            }
            10 => {
                s.cd().clear_warm_start();
                Ok(())
            }
            11 => {
                s.cd().reset_motion();
                Ok(())
            }
            12 => {
                // Save, restore into fresh storage (maybe with larger capacities): same hash;
                // the run continues on the copy.
                let bytes = s.save();
                let more = inp.u8() % 3;
                let layout2 = CdLayout::for_def(
                    &def,
                    s.cst.def(),
                    s.layout.bed.capacity + more as usize,
                    s.layout.contacts + more as usize * 7,
                )
                .expect("layout");
                let mut t = Store::new(&def, &cdef, &layout2, 0).expect("fresh store");
                assert_eq!(t.restore(&bytes), Ok(()), "restore of a fresh snapshot");
                assert_eq!(t.hash(), before, "restored hash");
                assert_eq!(t.cst.quiet_steps(), s.cst.quiet_steps(), "restored quiet");
                s = t;
                Ok(())
            }
            _ => {
                // A damaged snapshot over the live bed: refused, bed untouched.
                let mut bytes = s.save();
                let n = bytes.len();
                match inp.u8() % 3 {
                    0 => bytes.truncate(inp.u16() as usize % n),
                    1 => {
                        let at = inp.u16() as usize % n;
                        bytes[at] ^= 1 << (inp.u8() % 8);
                    }
                    _ => {
                        let at = 8 + inp.u8() as usize % 8;
                        bytes[at] ^= 0x40;
                    }
                }
                let old = s.clone();
                let r = s.restore(&bytes);
                assert_eq!(r, Err(Error::BadSnapshot), "damaged snapshot accepted");
                assert!(s.raw_eq(&old), "refused restore wrote to the bed");
                Ok(())
            }
        };
        if debug {
            eprintln!("  -> {r:?}; def {:?}", s.cst.def());
        }
        match r {
            Ok(()) => {}
            // A disk the harness forced into another may leave an overlap the step cannot
            // remove at once (the projection moves no disk beyond the step's travel: F19,
            // docs/reliability.md): the step reports it.
            Err(Error::Invariant(Invariant::Overlap)) if forced_overlap => {
                return;
            }
            Err(Error::Invariant(i)) => panic!("op {op}: invariant {i:?} broken"),
            Err(e) => {
                assert!(
                    matches!(
                        e,
                        Error::CapacityExceeded
                            | Error::InvalidArgument
                            | Error::NonFinite
                            | Error::BadSnapshot
                    ),
                    "op {op}: unexpected {e:?}"
                );
                // A refused call leaves the bed as it was, except a deposition or a run of
                // steps stopped part way (the disks and steps before the refusal stay).
                if !matches!(op, 0 | 2 | 3 | 4 | 5) {
                    assert_eq!(s.hash(), before, "op {op}: refused call changed the bed");
                }
            }
        }
    }
}
