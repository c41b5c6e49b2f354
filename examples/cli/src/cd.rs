// SPDX-License-Identifier: MIT OR Apache-2.0
//! Contact dynamics in the driver: a CD bed whose storage lives in `Vec`s ([`HeapCd`]), the
//! CD flags shared by `granbed sweep` and `granbed bed` ([`CdArgs`]), the two CD protocols as
//! one call ([`build`]: CD deposition, or CA deposition then CD relaxation) and the
//! force-bearing contact count ([`force_z`]). Used by the `cd` and `ca-relax` models of
//! [`crate::model`], by `granbed bed` and by the picture beds of `granbed paper`.
//!
//! Contact capacity: 3 N + 64 for N disks (`granbed::cd::CdLayout::for_def`: "a safe capacity").
//!
//! Force-bearing contacts: a contact carries force when its normal force (the last step's
//! normal impulse over Δt, `CdRef::for_each_force`) exceeds [`FORCE_BEARING`] = 1e-6 weights
//! of a mean disk. The paper's CD coordination counts such contacts; the geometric test of
//! conventions.md (gap below 1e-6 of the diameters) misses CD contacts that closed only to
//! within the solver's tolerance. The threshold is far below any load a resting disk carries
//! (a disk bears its own weight, 1, on at most a few contacts) and far above round-off of
//! impulses that the solver leaves at zero on open contacts (exactly 0: the projection on
//! P_n >= 0), so the count does not depend on its exact value within decades.

use crate::error::CliError;
use crate::heap::kernel_err;
use granbed::cd::{
    Body, CdContact, CdDef, CdLayout, CdMut, CdRef, CdState, ClosingLaw, Preconditioner,
    RelaxSummary, RunSummary, Slot, WALL_LEFT,
};
use granbed::{BedDef, BedMut, BedRef, BedState, Disk};

/// A contact carries force when its normal force exceeds this many mean disk weights
/// (module docs).
pub const FORCE_BEARING: f64 = 1e-6;

/// The CD parameters settable on the command line (`granbed sweep`, `granbed bed`); every
/// default is the kernel's (`granbed::cd::CdDef::default()`: the paper's Δt, v_max, g). Used
/// by the `cd` and `ca-relax` models only.
#[derive(clap::Args, Clone, Copy, Debug, PartialEq)]
pub struct CdArgs {
    /// CD solver: relative residual tolerance of the contact laws (in (0, 1)).
    #[arg(long = "cd-tol", value_name = "TOL", default_value_t = CdDef::default().solver.tolerance)]
    pub tolerance: f64,
    /// CD time step, seconds (> 0).
    #[arg(long = "cd-dt", value_name = "S", default_value_t = CdDef::default().dt)]
    pub dt: f64,
    /// CD velocity barrier v_max, m/s (> 0).
    #[arg(long = "cd-vmax", value_name = "M_PER_S", default_value_t = CdDef::default().v_max)]
    pub v_max: f64,
    /// CD solver: most Gauss-Seidel sweeps per step (at least 1).
    #[arg(long = "cd-max-sweeps", value_name = "N", default_value_t = CdDef::default().solver.max_sweeps,
          value_parser = clap::value_parser!(u32).range(1..))]
    pub max_sweeps: u32,
    /// CD deposition: most steps per released disk before the next is released (at least 1).
    #[arg(long = "cd-settle-max-steps", value_name = "N", default_value_t = CdDef::default().settle.max_steps,
          value_parser = clap::value_parser!(u32).range(1..))]
    pub settle_max_steps: u32,
    /// CD position-projection band relative to r_a + r_b (in [0, 0.1]; 0 = off, the
    /// velocity-only scheme of granbed 0.1).
    #[arg(long = "cd-projection", value_name = "BAND", default_value_t = CdDef::default().projection)]
    pub projection: f64,
    /// CD law of a contact in the step in which it closes.
    #[arg(long = "cd-closing", value_name = "LAW", value_enum, default_value_t = Closing::from(CdDef::default().closing))]
    pub closing: Closing,
    /// CD sleeping: consecutive quiet steps after which a disk falls asleep and its contacts
    /// with fixed or sleeping disks leave the solve (0 = off, every contact solved in every
    /// step; docs/cd.md §11).
    #[arg(long = "cd-sleep", value_name = "STEPS", default_value_t = CdDef::default().solver.sleep_steps)]
    pub sleep_steps: u32,
    /// CD sleeping: imbalance that wakes a sleeping disk, fraction of the load it carries
    /// (in (0, 1]).
    #[arg(long = "cd-wake", value_name = "FRACTION", default_value_t = CdDef::default().solver.wake)]
    pub wake: f64,
    /// CD sleeping: speed below which a disk counts as at rest, fraction of v_max (in (0, 1]).
    #[arg(long = "cd-sleep-speed", value_name = "FRACTION", default_value_t = CdDef::default().solver.sleep_speed)]
    pub sleep_speed: f64,
    /// CD solver: stall guard, sweeps within which the normalised residual must fall by 10 %
    /// or the step stops unconverged (0 = off; docs/performance-cd.md, "Deposition options").
    #[arg(long = "cd-stall", value_name = "SWEEPS", default_value_t = CdDef::default().solver.stall_sweeps)]
    pub stall_sweeps: u32,
    /// CD solver: growth of the interval between Krylov corrections within a step (at least
    /// 1; 2 = corrections after 10, 30, 70, ... sweeps).
    #[arg(long = "cd-krylov-growth", value_name = "FACTOR", default_value_t = CdDef::default().solver.krylov_growth)]
    pub krylov_growth: u32,
    /// CD position projection: most Gauss-Seidel sweeps per step that close gaps (at least 1),
    /// followed by at most ten times as many that only remove overlaps (docs/cd.md §3 step 6).
    #[arg(long = "cd-projection-sweeps", value_name = "N", default_value_t = CdDef::default().solver.projection_sweeps)]
    pub projection_sweeps: u32,
    /// CD solver: most sweeps of a fully cold step (the first step of a relaxation: no stall
    /// guard, a Krylov correction every 10 sweeps; at least 1; docs/stability.md, finding 12).
    #[arg(long = "cd-cold-max-sweeps", value_name = "N", default_value_t = CdDef::default().solver.cold_max_sweeps)]
    pub cold_max_sweeps: u32,
    /// CD solver: preconditioner of the Krylov correction (docs/cd.md §5).
    #[arg(long = "cd-precond", value_name = "KIND", value_enum, default_value_t = Precond::from(CdDef::default().solver.preconditioner))]
    pub preconditioner: Precond,
}

/// `--cd-precond`: the kernel's `Preconditioner`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precond {
    /// The inverse of each contact's 3x3 diagonal block.
    Jacobi,
    /// A support tree solved exactly, block Jacobi for the other contacts.
    Tree,
}

impl From<Preconditioner> for Precond {
    fn from(c: Preconditioner) -> Self {
        match c {
            Preconditioner::BlockJacobi => Precond::Jacobi,
            Preconditioner::Tree => Precond::Tree,
        }
    }
}

impl From<Precond> for Preconditioner {
    fn from(c: Precond) -> Self {
        match c {
            Precond::Jacobi => Preconditioner::BlockJacobi,
            Precond::Tree => Preconditioner::Tree,
        }
    }
}

/// `--cd-closing`: the kernel's `ClosingLaw`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Closing {
    /// Normal only in the closing step, the full law afterwards (the default).
    Frictionless,
    /// The full law (no sliding, rolling friction) from the first step.
    Full,
}

impl From<ClosingLaw> for Closing {
    fn from(c: ClosingLaw) -> Self {
        match c {
            ClosingLaw::Frictionless => Closing::Frictionless,
            ClosingLaw::Full => Closing::Full,
        }
    }
}

impl From<Closing> for ClosingLaw {
    fn from(c: Closing) -> Self {
        match c {
            Closing::Frictionless => ClosingLaw::Frictionless,
            Closing::Full => ClosingLaw::Full,
        }
    }
}

impl Default for CdArgs {
    /// The kernel's defaults.
    fn default() -> Self {
        CdArgs::from_def(&CdDef::default())
    }
}

impl CdArgs {
    /// The flags of a definition.
    pub fn from_def(d: &CdDef) -> CdArgs {
        CdArgs {
            tolerance: d.solver.tolerance,
            dt: d.dt,
            v_max: d.v_max,
            max_sweeps: d.solver.max_sweeps,
            settle_max_steps: d.settle.max_steps,
            projection: d.projection,
            closing: d.closing.into(),
            sleep_steps: d.solver.sleep_steps,
            wake: d.solver.wake,
            sleep_speed: d.solver.sleep_speed,
            stall_sweeps: d.solver.stall_sweeps,
            krylov_growth: d.solver.krylov_growth,
            projection_sweeps: d.solver.projection_sweeps,
            cold_max_sweeps: d.solver.cold_max_sweeps,
            preconditioner: d.solver.preconditioner.into(),
        }
    }

    /// The kernel definition: [`CdDef::default`] with these fields replaced.
    pub fn def(&self) -> CdDef {
        let mut d = CdDef::default();
        d.solver.tolerance = self.tolerance;
        d.dt = self.dt;
        d.v_max = self.v_max;
        d.solver.max_sweeps = self.max_sweeps;
        d.settle.max_steps = self.settle_max_steps;
        d.projection = self.projection;
        d.closing = self.closing.into();
        d.solver.sleep_steps = self.sleep_steps;
        d.solver.wake = self.wake;
        d.solver.sleep_speed = self.sleep_speed;
        d.solver.stall_sweeps = self.stall_sweeps;
        d.solver.krylov_growth = self.krylov_growth;
        d.solver.projection_sweeps = self.projection_sweeps;
        d.solver.cold_max_sweeps = self.cold_max_sweeps;
        d.solver.preconditioner = self.preconditioner.into();
        d
    }

    /// Checks the definition against the bed (`CdDef::validate`): a usage error naming the
    /// flags otherwise.
    pub fn validate(&self, bed: &BedDef) -> Result<(), CliError> {
        self.def().validate(bed).map_err(|e| {
            kernel_err(
                &format!(
                    "CD parameters (--cd-tol {}, --cd-dt {}, --cd-vmax {}, --cd-max-sweeps {}, \
                     --cd-settle-max-steps {}, --cd-projection {}, --cd-sleep {}, --cd-wake {}, \
                     --cd-sleep-speed {}, --cd-stall {}, --cd-krylov-growth {}, \
                     --cd-projection-sweeps {}, --cd-cold-max-sweeps {}, --cd-precond {:?})",
                    self.tolerance,
                    self.dt,
                    self.v_max,
                    self.max_sweeps,
                    self.settle_max_steps,
                    self.projection,
                    self.sleep_steps,
                    self.wake,
                    self.sleep_speed,
                    self.stall_sweeps,
                    self.krylov_growth,
                    self.projection_sweeps,
                    self.cold_max_sweeps,
                    self.preconditioner
                ),
                e,
            )
        })
    }
}

/// Which CD protocol builds a bed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Protocol {
    /// CD deposition of the bed's drop sequence (`CdMut::deposit`).
    Deposit,
    /// CA deposition of the same drop sequence, then CD relaxation (`CdMut::relax`).
    Relax,
}

/// What building a CD bed reported.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Built {
    /// A CD deposition's summary.
    Deposit(RunSummary),
    /// A relaxation's summary.
    Relax(RelaxSummary),
}

impl Built {
    /// The steps' summary of either protocol.
    pub fn run(&self) -> &RunSummary {
        match self {
            Built::Deposit(s) => s,
            Built::Relax(r) => &r.run,
        }
    }

    /// Settle-cap hits: released disks that hit the per-disk cap (deposition), or 1 when a
    /// relaxation stopped at `relax_max_steps` without settling.
    pub fn cap_hits(&self) -> u64 {
        match self {
            Built::Deposit(s) => s.settle_cap_hits,
            Built::Relax(r) => (r.settled == 0) as u64,
        }
    }
}

/// Builds the bed of `def` with `n` disks by `protocol` under `cd`; `displacement` receives the
/// displacement of every disk for a relaxation (pass an empty vector to skip).
pub fn build(
    protocol: Protocol,
    def: &BedDef,
    cd: &CdDef,
    n: usize,
    displacement: &mut [f64],
) -> Result<(HeapCd, Built), CliError> {
    match protocol {
        Protocol::Deposit => {
            let mut hb = HeapCd::new(def, cd, n, 0)?;
            let s = hb.with_mut(|c| c.deposit(n))?;
            Ok((hb, Built::Deposit(s)))
        }
        Protocol::Relax => {
            let mut hb = HeapCd::new(def, cd, n, n)?;
            let s = hb.with_mut(|c| c.relax(displacement))?;
            Ok((hb, Built::Relax(s)))
        }
    }
}

/// Force-bearing contacts of a CD bed: `(contacts, z_force)`, the number of contacts with a
/// normal force above `threshold` (mean disk weights) that involve a deposited disk, and the
/// mean number of such contacts per deposited disk (NaN with no deposited disk). Counted as
/// the geometric z of `granbed::metrics`: a contact adds one to each deposited disk it
/// touches (base disks and walls do not count), so z_force is directly comparable with z.
pub fn force_z(v: &CdRef<'_>, threshold: f64) -> (u64, f64) {
    let nb = v.bed().state().base_count() as u32;
    let ndep = v.bed().disks().len() as u64 - nb as u64;
    let (mut contacts, mut ends) = (0u64, 0u64);
    v.for_each_force(|f| {
        if f.normal <= threshold {
            return;
        }
        let e = (f.i >= nb) as u64 + (is_disk(f.j) && f.j >= nb) as u64;
        if e > 0 {
            contacts += 1;
            ends += e;
        }
    });
    let z = if ndep > 0 {
        ends as f64 / ndep as f64
    } else {
        f64::NAN
    };
    (contacts, z)
}

/// Heap storage of one CD bed: the bed's state and arrays, and the CD state and arrays.
pub struct HeapCd {
    bst: BedState,
    disks: Vec<Disk>,
    next: Vec<u32>,
    grid: Vec<u32>,
    cst: CdState,
    bodies: Vec<Body>,
    contacts: Vec<CdContact>,
    slots: Vec<Slot>,
}

fn alloc<T: Clone>(n: usize, fill: T, what: &str) -> Result<Vec<T>, CliError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| CliError::runtime(format!("cannot allocate {n} {what}")))?;
    v.resize(n, fill);
    Ok(v)
}

/// The storage sizes of a CD bed of `def` and `cd` with room for `deposited` disks above the
/// base (contact capacity 3 N + 64); a usage error when the kernel refuses them.
pub fn layout(def: &BedDef, cd: &CdDef, deposited: usize) -> Result<CdLayout, CliError> {
    let cap = def
        .base_count()
        .checked_add(deposited)
        .ok_or_else(|| CliError::usage("too many particles"))?;
    let contacts = cap
        .checked_mul(3)
        .and_then(|c| c.checked_add(64))
        .ok_or_else(|| CliError::usage("too many particles"))?;
    CdLayout::for_def(def, cd, cap, contacts).map_err(|e| kernel_err("CD bed", e))
}

impl HeapCd {
    /// A CD bed with room for `deposited` disks above the base; the first `ca_first` of them
    /// deposited by the critical-angle model before the CD state is made (every disk then at
    /// rest): `ca_first = 0` for a CD deposition, `ca_first = deposited` for a CA bed to relax.
    pub fn new(
        def: &BedDef,
        cd: &CdDef,
        deposited: usize,
        ca_first: usize,
    ) -> Result<HeapCd, CliError> {
        let layout = layout(def, cd, deposited)?;
        let bl = layout.bed;
        let mut bst = BedState::new(def, &bl).map_err(|e| kernel_err("bed", e))?;
        let mut disks = alloc(bl.capacity, Disk::ZERO, "disks")?;
        let mut next = alloc(bl.capacity, 0u32, "links")?;
        let mut grid = alloc(bl.grid_words, 0u32, "grid words")?;
        let mut cst = CdState::new(def, cd, &layout).map_err(|e| kernel_err("CD bed", e))?;
        let mut bodies = alloc(bl.capacity, Body::ZERO, "bodies")?;
        let mut contacts = alloc(layout.contacts, CdContact::ZERO, "contacts")?;
        let mut slots = alloc(layout.contacts, Slot::ZERO, "contact slots")?;
        {
            let mut bed = BedMut::init(&mut bst, &mut disks, &mut next, &mut grid, def, &bl)
                .map_err(|e| kernel_err("bed", e))?;
            if ca_first > 0 {
                bed.deposit(ca_first)
                    .map_err(|e| CliError::runtime(format!("CA deposition: {}", e.as_str())))?;
            }
            CdMut::init(
                bed,
                &mut cst,
                &mut bodies,
                &mut contacts,
                &mut slots,
                cd,
                &layout,
            )
            .map_err(|e| kernel_err("CD bed", e))?;
        }
        Ok(HeapCd {
            bst,
            disks,
            next,
            grid,
            cst,
            bodies,
            contacts,
            slots,
        })
    }

    /// Runs `f` on the mutable CD view.
    pub fn with_mut<T>(
        &mut self,
        f: impl FnOnce(&mut CdMut<'_>) -> Result<T, granbed::Error>,
    ) -> Result<T, CliError> {
        let bed = BedMut::attach(
            &mut self.bst,
            &mut self.disks,
            &mut self.next,
            &mut self.grid,
        )
        .map_err(|e| CliError::runtime(format!("bed: {}", e.as_str())))?;
        let mut cd = CdMut::attach(
            bed,
            &mut self.cst,
            &mut self.bodies,
            &mut self.contacts,
            &mut self.slots,
        )
        .map_err(|e| CliError::runtime(format!("CD bed: {}", e.as_str())))?;
        f(&mut cd).map_err(|e| CliError::runtime(format!("contact dynamics: {}", e.as_str())))
    }

    /// The bed (positions) for metrics.
    pub fn bed(&self) -> BedRef<'_> {
        // The arrays were sized from this state's layout, so the length check cannot fail.
        BedRef::new(&self.bst, &self.disks, &self.next, &self.grid)
            .expect("arrays sized from the layout")
    }

    /// The CD view (bodies, contacts, forces).
    pub fn view(&self) -> CdRef<'_> {
        CdRef::new(self.bed(), &self.cst, &self.bodies, &self.contacts)
            .expect("arrays sized from the layout")
    }
}

/// Whether a CD antagonist index is a disk (not a wall or the floor).
pub fn is_disk(j: u32) -> bool {
    j < WALL_LEFT
}

/// The solver flags shared by `sweep`, `bed` and `stress`, with test values, as command-line
/// words: stall 50, Krylov growth 3, projection sweeps 200.
#[cfg(test)]
pub(crate) const TEST_SOLVER_FLAGS: [&str; 8] = [
    "--cd-stall",
    "50",
    "--cd-precond",
    "tree",
    "--cd-krylov-growth",
    "3",
    "--cd-projection-sweeps",
    "200",
];

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    /// The CD flags alone, as a command line.
    #[derive(Parser)]
    struct Flags {
        #[command(flatten)]
        cd: CdArgs,
    }

    #[test]
    fn the_solver_flags_reach_the_definition_and_come_back() {
        let mut words = vec!["x"];
        words.extend(TEST_SOLVER_FLAGS);
        words.extend(["--cd-cold-max-sweeps", "3000"]);
        let f = Flags::try_parse_from(words).expect("flags parse");
        let d = f.cd.def();
        assert_eq!(d.solver.stall_sweeps, 50);
        assert_eq!(d.solver.krylov_growth, 3);
        assert_eq!(d.solver.projection_sweeps, 200);
        assert_eq!(d.solver.cold_max_sweeps, 3000);
        assert_eq!(d.solver.preconditioner, Preconditioner::Tree);
        assert_eq!(CdArgs::from_def(&d), f.cd);
        let bare = Flags::try_parse_from(["x"]).expect("defaults parse");
        assert_eq!(bare.cd.def(), CdDef::default());
    }
}
