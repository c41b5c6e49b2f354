// SPDX-License-Identifier: MIT OR Apache-2.0
//! Contact-dynamics parameters: [`CdDef`] (physics and time step), [`SolverDef`] (the
//! Gauss–Seidel solver) and [`SettleDef`] (when a bed counts as settled), with their defaults,
//! units and validation.
//!
//! Units. The bed is measured in nominal diameters (d = 1, `BedDef::radius` = 0.5). The
//! physical parameters are SI, as in the paper (Sec. II.C: g = 100 m/s², Δt = 0.003 s,
//! v_max = 0.3 m/s, α = v_max / (g Δt) = 1); `diameter_m` says how many metres one bed length
//! unit is. The paper gives no disk size; 1 cm makes the largest displacement per step
//! v_max Δt = 0.9 mm = 0.09 d, a tenth of a diameter. Internally every length is in d and every
//! time in s (velocities in d/s): `g_b = gravity / diameter_m`, `v_b = v_max / diameter_m`.

use crate::def::BedDef;
use crate::error::Error;

/// Length that sets the rolling bound |M| <= mu_r rho N of a disk–disk contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RollingRadius {
    /// rho = r_i, the radius of the contact's candidate disk: the paper's eq. (3)
    /// |M_ij| / (r_i N_ij) < mu_r, which makes theta_c = atan(mu_r) for a disk on one support
    /// (note §6.5 (a)). The candidate is the mobile disk; between two mobile disks it is the one
    /// with the larger index (the later-deposited one, i.e. the paper's falling disk i).
    Candidate,
    /// rho = r_i r_j / (r_i + r_j) (Luding 2008, LAMMPS/LIGGGHTS); halves the bound of equal
    /// disks, so theta_c is no longer atan(mu_r).
    Reduced,
    /// rho = (r_i + r_j) / 2.
    Mean,
    /// rho = max(r_i, r_j) (Box2D v3).
    Max,
}

/// Contact law of a *closing* contact: one that carried no load in the previous step and is
/// still open (gap above the touch dead zone) at the step's predicted configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ClosingLaw {
    /// Normal only (Signorini, no tangential impulse, no rolling couple) in the step in which
    /// it closes; the contact's own law (no sliding, rolling friction) holds from the next step
    /// on. A disk rolling without slip on one support can then close on a second one, which the
    /// full law makes impossible (four velocity equations for three unknowns, `docs/cd.md` §5).
    Frictionless,
    /// The contact's own law from the first step (granbed 0.1 behaviour).
    Full,
}

/// Order in which a Gauss–Seidel sweep visits the contacts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SweepOrder {
    /// Contact-list order, i.e. sorted by (higher disk index, lower index, image): roughly
    /// bottom-up in a deposited bed.
    Forward,
    /// Forward on even sweeps, backward on odd ones (symmetric Gauss–Seidel).
    Alternating,
    /// A fresh permutation every sweep, drawn from the bed's SWEEP stream (rng id 4), so runs
    /// stay deterministic (LMGC90 "scramble", Siconos "shuffle every loop").
    Shuffled,
}

/// Preconditioner of the Krylov correction ([`SolverDef::preconditioner`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Preconditioner {
    /// The inverse of each active contact's (masked) 3×3 diagonal block of W.
    BlockJacobi,
    /// A support tree solved exactly (`docs/cd.md` §5, "Tree preconditioner"): each awake disk
    /// with a fully active (sticking, below the rolling bound) contact to a lower-index disk,
    /// or to a fixed or sleeping body, whose own chain of such contacts reaches a fixed or
    /// sleeping body, takes the most upright such contact as its tree contact; the tree
    /// contacts' block of W = H M⁻¹ Hᵀ is inverted exactly by two passes along the tree
    /// (W_TT⁻¹ = H_T⁻ᵀ M H_T⁻¹, H_T square and block-triangular), the other contacts keep
    /// their block-Jacobi inverse. The tree carries a load from the top of a stack to its base
    /// in one application, where block Jacobi carries it one contact per iteration. Only on a
    /// near-isostatic active set: a correction whose fully active contacts outnumber the
    /// tree contacts by more than 10 % (each disk on two or more supports, a hyperstatic bed,
    /// where the tree's iterates build self-stress the rolling bounds clip) uses block Jacobi,
    /// to the bit. In practice: exact in about one iteration on ballistic beds (θc = 90°),
    /// block Jacobi on dense beds. Needs the `tree` feature (else [`Error::Unsupported`]).
    Tree,
}

/// Smallest relaxation ω [`SolverDef::relaxation`] accepts: with ω = 0.1 an impulse reaches
/// 1 - 0.9^k of its local solution after k sweeps (95 % after 30), so contacts still close
/// within a step; a smaller ω leaves them open for hundreds of sweeps and disks fall into each
/// other (fuzz finding F11: ω = 1e-309 gave overlaps of half a diameter in one step).
pub const RELAXATION_MIN: f64 = 0.1;

/// Largest relaxation ω [`SolverDef::relaxation`] accepts: over-relaxation converges only for
/// ω < 2 and ever more slowly as ω nears 2; at ω = 1.999 a disk dropped on the floor overlapped
/// it by 2.5e-3 d and at ω = 2 - ulp it fell 390 d through it (`tests/c_abi/cd_edge.c`,
/// docs/stability.md finding 9), while ω <= 1.99 behaved.
pub const RELAXATION_MAX: f64 = 1.9;

/// Largest release gap [`SettleDef::release_gap`] accepts, in diameters: far more than a
/// deposition needs (the paper releases disks just above the bed), and small enough that every
/// height a deposition builds stays where the grid's row arithmetic is exact (fuzz finding F15:
/// a gap of 1.8e308 put a disk at y = f64::MAX and overflowed the row index of a column scan).
pub const RELEASE_GAP_MAX: f64 = 1.0e3;

/// Largest speed `CdMut::set_velocity` accepts, as a multiple of v_max, for |v| and for |ω| r:
/// far above anything a step produces (the velocity barrier caps |v| at v_max at the start of
/// every step), and small enough that kinetic energies and impulses stay finite (fuzz finding
/// F20: ω = 1e200 rad/s overflowed the kinetic energy and the contact impulses).
pub const SET_SPEED_MAX: f64 = 1.0e6;

/// Largest position-projection band [`CdDef::projection`] accepts, relative to r_a + r_b.
pub const PROJECTION_MAX: f64 = 0.1;

/// Options of the non-linear Gauss–Seidel solver (design note §4, §5, §10).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverDef {
    /// Relative tolerance on the natural-map residual of the contact laws,
    /// E = sqrt(sum_a e_a²) / S (see `docs/cd.md`; default 1e-6, in (0, 1); looser values
    /// leave velocity errors that creep and make later steps harder, see `docs/cd.md`).
    pub tolerance: f64,
    /// Per-contact bound, as a multiple of `tolerance`: every contact must also satisfy
    /// e_a <= max_factor · tolerance · g Δt (default 1, > 0; `f64::INFINITY` disables it).
    /// This is the guard of design note §8.6 against a new contact staying under-resolved.
    pub max_factor: f64,
    /// Most sweeps per step (default 3000, >= 1). A step that stops here is counted as
    /// unconverged; the step is still applied.
    pub max_sweeps: u32,
    /// Relaxation ω: P <- ω P_local + (1 - ω) P_old, then projected on the law's admissible
    /// set (default 1, in [[`RELAXATION_MIN`], [`RELAXATION_MAX`]] = [0.1, 1.9]).
    pub relaxation: f64,
    /// Sweep order (default [`SweepOrder::Forward`]).
    pub order: SweepOrder,
    /// The residual is evaluated every `check_interval` sweeps (default 1, >= 1); the last
    /// allowed sweep is always checked.
    pub check_interval: u32,
    /// Stall guard: a step stops unconverged (and is counted as stalled) when the normalised
    /// residual max(E / tol, e_max / (max_factor tol)) has not fallen by 10 % within this many
    /// sweeps (default 300; 0 disables). Non-linear Gauss–Seidel can cycle on contacts at the
    /// rolling threshold and on rough (mu_s = ∞) side contacts; sweeping on does not help.
    pub stall_sweeps: u32,
    /// Sweep cap of a fully cold step (no contact warm-started from the previous step: the
    /// first step of a scene, such as a CA packing to relax), which has to build the whole
    /// load network at once; the stall guard is off for it (default 100000, >= 1).
    pub cold_max_sweeps: u32,
    /// Krylov acceleration: iterations of block-Jacobi-preconditioned conjugate gradients on
    /// the current active set, run after every `krylov_every` sweeps of a step that has not
    /// converged (default 1000; 0 = off). Each iteration costs about two sweeps; the solve
    /// stops early, once its residual has fallen 16 times below what the step's criterion
    /// needs, and at most by 1e-4. A correction after which no check beats the criterion
    /// before it is rejected (the next slot is left to the sweeps), and after two rejections
    /// a step makes no more corrections. See `docs/cd.md` §5.
    pub krylov: u32,
    /// Sweeps before the first Krylov correction of a step (default 10, >= 1).
    pub krylov_every: u32,
    /// Growth of the interval between Krylov corrections: after each correction the interval
    /// is multiplied by this factor (default 1 = every `krylov_every` sweeps; >= 1); with 2 the
    /// corrections come at sweeps 10, 30, 70, 150, ... A step whose residual plateaus because
    /// its sub-problem has no exact solution (see `docs/cd.md`, §10) then stops paying up to
    /// 1000 conjugate-gradient iterations every 10 sweeps, while the welded trees that need
    /// the correction get it early. Not the default: at tolerance 1e-6 it left a cold 500-disk
    /// CA packing unconverged after 100000 sweeps and multiplied the unconverged steps of a
    /// θc = 90° deposition (`docs/stability.md`).
    pub krylov_growth: u32,
    /// Preconditioner of the Krylov correction (default [`Preconditioner::BlockJacobi`]).
    pub preconditioner: Preconditioner,
    /// Most Gauss–Seidel sweeps of the position projection (`CdDef::projection`) per step
    /// that close gaps (default 20, >= 1), followed by at most
    /// [`OVERLAP_SWEEPS_PER_CLOSING`](crate::cd::OVERLAP_SWEEPS_PER_CLOSING) (10) times
    /// as many that only remove overlaps and, if those have not settled with a heavier disk
    /// on a lighter one, at most
    /// [`SHOCK_SWEEPS_PER_CLOSING`](crate::cd::SHOCK_SWEEPS_PER_CLOSING) (10) times as many
    /// that move the upper disk of each overlapping stacked pair alone; the projection stops
    /// after the first sweep that moves nothing.
    pub projection_sweeps: u32,
    /// Sleeping (Box2D-style, per disk; `docs/cd.md` §11): a mobile disk whose speed |v| and
    /// |ω| r stayed below `sleep_speed · v_max`, and whose velocity change per step below
    /// `wake · g Δt`, for this many consecutive steps falls asleep: it keeps its position, its
    /// velocity is set to zero, and its contacts with fixed or sleeping disks are left out of
    /// the solve with their impulses frozen; a sleeping disk acts as a fixed one for its awake
    /// neighbours. It wakes when the impulses on it no longer balance its weight to within
    /// `wake` times the load it carries. 0 (the default) = off: every contact is solved in
    /// every step.
    pub sleep_steps: u32,
    /// Speed below which a disk counts as at rest for sleeping, as a fraction of v_max
    /// (default 1e-2, in (0, 1]: the settling threshold `SettleDef::speed`, below which the
    /// deposition protocol already counts the whole bed as at rest).
    pub sleep_speed: f64,
    /// Force and torque imbalance that wakes a sleeping disk (and the momentum change that
    /// keeps an awake one from falling asleep), as a fraction of the load it carries: the larger
    /// of its weight impulse m g Δt and half the sum of the normal impulses on it (torques: times
    /// r); default 1e-3, in (0, 1]. Larger values let more of the bed sleep through a landing:
    /// faster, less exact (`docs/accuracy.md`, sleeping).
    pub wake: f64,
}

impl Default for SolverDef {
    fn default() -> Self {
        SolverDef {
            tolerance: 1e-6,
            max_factor: 1.0,
            max_sweeps: 3000,
            relaxation: 1.0,
            order: SweepOrder::Forward,
            check_interval: 1,
            stall_sweeps: 300,
            cold_max_sweeps: 100_000,
            krylov: 1000,
            krylov_every: 10,
            krylov_growth: 1,
            preconditioner: Preconditioner::BlockJacobi,
            projection_sweeps: 20,
            sleep_steps: 0,
            sleep_speed: 1e-2,
            wake: 1e-3,
        }
    }
}

/// When a bed counts as settled, and how CD deposition releases disks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SettleDef {
    /// Speed threshold as a fraction of v_max: the bed is quiet in a step when every mobile
    /// disk has |v| and |ω| r below `speed · v_max` (default 1e-2, in (0, 1]).
    pub speed: f64,
    /// Consecutive quiet steps that make the bed settled (default 10, >= 1).
    pub steps: u32,
    /// Step cap per released disk in CD deposition (default 4000 = 12 s, >= 1); reaching it
    /// releases the next disk anyway and counts a settle-cap hit.
    pub max_steps: u32,
    /// Step cap of a relaxation run (default 20000 = 60 s, >= 1).
    pub relax_max_steps: u32,
    /// Gap between a released disk and the highest point of the bed below it, in diameters
    /// (default 0.01, in [0, [`RELEASE_GAP_MAX`]] = [0, 1000]).
    pub release_gap: f64,
}

impl Default for SettleDef {
    fn default() -> Self {
        SettleDef {
            speed: 1e-2,
            steps: 10,
            max_steps: 4000,
            relax_max_steps: 20000,
            release_gap: 0.01,
        }
    }
}

/// Everything the contact-dynamics model needs besides the [`BedDef`] (which gives the
/// geometry, the boundaries and the critical angle, mu_r = tan theta_c).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CdDef {
    /// Metres per bed length unit (the nominal diameter; default 0.01 m, finite, > 0).
    pub diameter_m: f64,
    /// Gravity, m/s² (default 100, the paper's; finite, > 0).
    pub gravity: f64,
    /// Time step Δt, s (default 0.003, the paper's; finite, > 0).
    pub dt: f64,
    /// Velocity barrier v_max, m/s (default 0.3, the paper's): the translational speed of
    /// every disk is capped at v_max at the start of each step. Finite, > 0.
    pub v_max: f64,
    /// θ of the Moreau–Jean scheme, X_{k+1} = X_k + Δt((1 - θ) V_k + θ V_{k+1})
    /// (default 0.5, in [0.5, 1]).
    pub theta: f64,
    /// Areal density of the disks: m = density π r², I = m r² / 2 (default 1, finite, > 0;
    /// only mass ratios matter, forces are reported in units of the mean disk weight).
    pub density: f64,
    /// Sliding friction coefficient mu_s = tan theta_s of disk–disk contacts (default
    /// `f64::INFINITY`: no sliding, the paper's theta_s = 90°; >= 0). A finite value needs the
    /// `sliding` feature: without it [`CdDef::validate`] returns [`Error::Unsupported`]
    /// (`GB_STATUS_UNSUPPORTED` through the C ABI).
    pub mu_s: f64,
    /// Rolling radius of the rolling bound (default [`RollingRadius::Candidate`], the paper's r_i).
    pub rolling_radius: RollingRadius,
    /// Margin added to the alert distance, in diameters (default 0.02, finite, >= 0).
    pub alert_margin: f64,
    /// Largest speed at which an overlap is pushed out, as a fraction of v_max (default 0.1,
    /// finite, >= 0). The gap term of q_n is max(0, g)/Δt for an open contact (LMGC90 IQS: it
    /// may close within the step, not beyond) and max(g/Δt, -push_out v_max) for an overlap
    /// (LMGC90 GAP_SGR, clamped like Chrono's penetration recovery). 0 gives pure IQS, under
    /// which the velocity errors a finite tolerance leaves accumulate as overlap (see
    /// `docs/cd.md`).
    pub push_out: f64,
    /// Touch dead zone, relative to r_a + r_b (default 1e-6, finite, in [0, 1e-2]): a contact
    /// whose predicted gap g has |g| <= touch (r_a + r_b) counts as closed (no gap term, target
    /// u_n >= 0). A wider zone (1e-4) lets steps converge that otherwise have no exact solution
    /// (a loaded contact closing a small gap without slipping while its disk sticks elsewhere;
    /// `docs/cd.md` §5), at the price of contacts carrying load across gaps, and leaving
    /// overlaps, of up to that size (the 1e-6 default matches the contact tolerance of
    /// `metrics`).
    pub touch: f64,
    /// Position-projection band, relative to r_a + r_b (default 1e-2, finite, in
    /// [0, [`PROJECTION_MAX`]]; 0 turns the projection off). After the positions are updated,
    /// Gauss–Seidel sweeps on positions (at most `SolverDef::projection_sweeps`) move the disks
    /// along the contact normals, in inverse proportion to their masses, so that every contact
    /// that carries load and is open by at most this band closes and every overlap is removed
    /// (a position-level projection separate from the velocity problem, in the spirit of
    /// Siconos' combined-projection Moreau–Jean scheme and Box2D's position correction). With
    /// it, a contact that carried load in the previous step and whose predicted gap is within
    /// the band gets no gap term in q_n (target u_n = 0, as if touching): the curvature of
    /// rolling opens such gaps of order ((1 - θ) Δt v)² / (r_a + r_b) every step, and closing
    /// them at velocity level without slip has no solution while the disk sticks elsewhere
    /// (`docs/cd.md` §5). Velocities are not changed by the projection.
    pub projection: f64,
    /// Law of a contact in the step in which it closes (default [`ClosingLaw::Frictionless`]).
    pub closing: ClosingLaw,
    /// Solver options.
    pub solver: SolverDef,
    /// Settling and release options.
    pub settle: SettleDef,
}

impl Default for CdDef {
    fn default() -> Self {
        CdDef {
            diameter_m: 0.01,
            gravity: 100.0,
            dt: 0.003,
            v_max: 0.3,
            theta: 0.5,
            density: 1.0,
            mu_s: f64::INFINITY,
            rolling_radius: RollingRadius::Candidate,
            alert_margin: 0.02,
            push_out: 0.1,
            touch: 1e-6,
            projection: 1e-2,
            closing: ClosingLaw::Frictionless,
            solver: SolverDef::default(),
            settle: SettleDef::default(),
        }
    }
}

fn finite(v: &[f64]) -> Result<(), Error> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite)
    }
}

fn check(ok: bool) -> Result<(), Error> {
    if ok {
        Ok(())
    } else {
        Err(Error::InvalidArgument)
    }
}

impl CdDef {
    /// Checks every field, and that the alert distance stays below two of the largest
    /// diameters of `bed` (beyond that the step is so coarse that detection would be the cost
    /// of the run). `Ok` means a CD bed can be built from `bed` and this definition.
    /// [`Error::Unsupported`]: a finite `mu_s` in a build without the `sliding` feature,
    /// sleeping without `sleep`, [`Preconditioner::Tree`] without `tree`.
    pub fn validate(&self, bed: &BedDef) -> Result<(), Error> {
        bed.validate()?;
        let s = &self.solver;
        let t = &self.settle;
        finite(&[
            self.diameter_m,
            self.gravity,
            self.dt,
            self.v_max,
            self.theta,
            self.density,
            self.alert_margin,
            self.push_out,
            self.touch,
            self.projection,
            s.tolerance,
            s.relaxation,
            s.sleep_speed,
            s.wake,
            t.speed,
            t.release_gap,
        ])?;
        if self.mu_s.is_nan() || s.max_factor.is_nan() {
            return Err(Error::NonFinite);
        }
        check(self.diameter_m > 0.0 && self.gravity > 0.0 && self.dt > 0.0)?;
        check(self.v_max > 0.0 && self.density > 0.0 && self.alert_margin >= 0.0)?;
        check(self.push_out >= 0.0 && (0.0..=1e-2).contains(&self.touch))?;
        check((0.0..=PROJECTION_MAX).contains(&self.projection))?;
        check((0.5..=1.0).contains(&self.theta) && self.mu_s >= 0.0)?;
        // Coulomb sliding (finite mu_s) is compiled only with the `sliding` feature.
        if cfg!(not(feature = "sliding")) && self.mu_s != f64::INFINITY {
            return Err(Error::Unsupported);
        }
        // Sleeping is compiled only with the `sleep` feature.
        if cfg!(not(feature = "sleep")) && self.solver.sleep_steps != 0 {
            return Err(Error::Unsupported);
        }
        // The tree preconditioner is compiled only with the `tree` feature.
        if cfg!(not(feature = "tree")) && self.solver.preconditioner == Preconditioner::Tree {
            return Err(Error::Unsupported);
        }
        check(s.tolerance > 0.0 && s.tolerance < 1.0 && s.max_factor > 0.0)?;
        check(
            s.max_sweeps >= 1
                && s.cold_max_sweeps >= 1
                && s.check_interval >= 1
                && s.krylov_every >= 1
                && s.krylov_growth >= 1
                && s.projection_sweeps >= 1,
        )?;
        // ω below RELAXATION_MIN turns the contact law off in practice (ω = 1e-309 let disks
        // fall through each other: fuzz finding F11).
        check(s.relaxation >= RELAXATION_MIN && s.relaxation <= RELAXATION_MAX)?;
        check(s.sleep_speed > 0.0 && s.sleep_speed <= 1.0 && s.wake > 0.0 && s.wake <= 1.0)?;
        check(t.speed > 0.0 && t.speed <= 1.0 && t.steps >= 1)?;
        check(t.max_steps >= 1 && t.relax_max_steps >= 1)?;
        check((0.0..=RELEASE_GAP_MAX).contains(&t.release_gap))?;
        // Masses m = density π r² and inverse inertias 2 / (m r²) of the smallest, largest and
        // base disks must be normal numbers: a radius of 1e-200 (which `BedDef` allows) gives
        // m = 0 and infinite inverse masses, hence NaN velocities (fuzz finding F10).
        for r in [bed.radius, bed.max_radius(), bed.base_radius] {
            let m = self.density * core::f64::consts::PI * r * r;
            let im = 1.0 / m;
            check(m.is_normal() && im.is_normal() && (2.0 * im / (r * r)).is_normal())?;
        }
        let u = Units::new(self, bed);
        // Gravity and v_max in bed units must be normal numbers: a subnormal gravity over a large
        // diameter underflows to g = 0 and the step statistics (in units of m g) become NaN
        // (fuzz finding F14).
        check(u.g.is_normal() && u.vmax.is_normal())?;
        // So must the velocity gained, the distance travelled and the impulse of a mean disk's
        // weight in one step, and the reciprocal of the step: a subnormal Δt of 1.7e-320 s
        // passed the checks above and the contact-force readers (impulse / Δt) returned
        // infinite forces (fuzz finding F18).
        let gh = u.g * u.h;
        check(
            u.h.is_normal()
                && (1.0 / u.h).is_normal()
                && gh.is_normal()
                && (u.vmax * u.h).is_normal()
                && (u.mass_mean * gh).is_normal(),
        )?;
        check(u.alert.is_finite() && u.alert < 4.0 * bed.max_radius() && u.mass_mean.is_normal())
    }
}

/// Derived quantities in bed units (d, s), computed once from a validated definition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Units {
    /// Gravity, d/s².
    pub g: f64,
    /// Velocity barrier, d/s.
    pub vmax: f64,
    /// Time step, s.
    pub h: f64,
    /// θ.
    pub theta: f64,
    /// Alert distance, d.
    pub alert: f64,
    /// mu_r = tan theta_c (`f64::INFINITY` at 90°).
    pub mu_r: f64,
    /// Mean deposited disk mass: density π (a² + ab + b²)/3 for radii uniform in [a, b].
    pub mass_mean: f64,
    /// Largest push-out speed of an overlap, d/s.
    pub push: f64,
    /// Touch dead zone, relative to r_a + r_b (`CdDef::touch`).
    pub touch: f64,
    /// Position-projection band, relative to r_a + r_b (`CdDef::projection`).
    pub projection: f64,
}

impl Units {
    pub(crate) fn new(cd: &CdDef, bed: &BedDef) -> Units {
        let g = cd.gravity / cd.diameter_m;
        let vmax = cd.v_max / cd.diameter_m;
        let h = cd.dt;
        let th = cd.theta;
        // Design note §2: the largest relative displacement of two disks over one step, with
        // the barrier on the start-of-step speed (|V_k| <= v_max) and |V_{k+1}| <= v_max + g h.
        let alert = 2.0 * h * ((1.0 - th) * vmax + th * (vmax + g * h)) + cd.alert_margin;
        let mu_r = if bed.theta_c_deg >= 90.0 {
            f64::INFINITY
        } else {
            libm::tan(bed.theta_c_deg.to_radians())
        };
        let (a, b) = (bed.radius, bed.radius_max.max(bed.radius));
        let mass_mean = cd.density * core::f64::consts::PI * (a * a + a * b + b * b) / 3.0;
        Units {
            g,
            vmax,
            h,
            theta: th,
            alert,
            mu_r,
            mass_mean,
            push: cd.push_out * vmax,
            touch: cd.touch,
            projection: cd.projection,
        }
    }
}

/// How far the position projection may move a disk beyond the step's own travel
/// θ h (v_max + g h) from its predicted position, d: a quarter of the alert margin
/// (`CdDef::alert_margin`), so that two disks so moved stay half the margin inside the alert
/// distance the contact list was built with (`step.rs`, `project`; `validate::check_cd`).
pub(crate) fn projection_slack(cd: &CdDef) -> f64 {
    0.25 * cd.alert_margin
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_values_do_not() {
        let bed = BedDef::default();
        assert_eq!(CdDef::default().validate(&bed), Ok(()));
        let bad = |f: fn(&mut CdDef)| {
            let mut d = CdDef::default();
            f(&mut d);
            d.validate(&bed)
        };
        assert_eq!(bad(|d| d.dt = f64::NAN), Err(Error::NonFinite));
        assert_eq!(bad(|d| d.gravity = f64::INFINITY), Err(Error::NonFinite));
        assert_eq!(bad(|d| d.v_max = -0.3), Err(Error::InvalidArgument));
        assert_eq!(bad(|d| d.theta = 0.4), Err(Error::InvalidArgument));
        assert_eq!(bad(|d| d.theta = 1.01), Err(Error::InvalidArgument));
        assert_eq!(bad(|d| d.mu_s = f64::NAN), Err(Error::NonFinite));
        assert_eq!(bad(|d| d.mu_s = -1.0), Err(Error::InvalidArgument));
        // A finite mu_s needs the `sliding` feature.
        let finite_mu_s = if cfg!(feature = "sliding") {
            Ok(())
        } else {
            Err(Error::Unsupported)
        };
        assert_eq!(bad(|d| d.mu_s = 0.3), finite_mu_s);
        assert_eq!(bad(|d| d.mu_s = 0.0), finite_mu_s);
        assert_eq!(bad(|d| d.mu_s = f64::INFINITY), Ok(()));
        // The tree preconditioner needs the `tree` feature (sleeping, `sleep`, likewise).
        let tree = if cfg!(feature = "tree") {
            Ok(())
        } else {
            Err(Error::Unsupported)
        };
        assert_eq!(
            bad(|d| d.solver.preconditioner = Preconditioner::Tree),
            tree
        );
        let sleep = if cfg!(feature = "sleep") {
            Ok(())
        } else {
            Err(Error::Unsupported)
        };
        assert_eq!(bad(|d| d.solver.sleep_steps = 10), sleep);
        // ... and so is every constructor that validates: no layout, no state.
        let sliding = CdDef {
            mu_s: 0.3,
            ..CdDef::default()
        };
        assert_eq!(
            super::super::CdLayout::for_def(&bed, &sliding, 64, 64).map(|_| ()),
            finite_mu_s
        );
        assert_eq!(
            bad(|d| d.solver.tolerance = 0.0),
            Err(Error::InvalidArgument)
        );
        assert_eq!(
            bad(|d| d.solver.max_sweeps = 0),
            Err(Error::InvalidArgument)
        );
        assert_eq!(
            bad(|d| d.solver.relaxation = 2.0),
            Err(Error::InvalidArgument)
        );
        // Fuzz finding F11: a vanishing relaxation turned the contact law off.
        assert_eq!(
            bad(|d| d.solver.relaxation = 1.390_692_381_579_297e-309),
            Err(Error::InvalidArgument)
        );
        assert_eq!(
            bad(|d| d.solver.relaxation = 0.099),
            Err(Error::InvalidArgument)
        );
        assert_eq!(bad(|d| d.solver.relaxation = RELAXATION_MIN), Ok(()));
        assert_eq!(bad(|d| d.solver.max_factor = f64::INFINITY), Ok(()));
        assert_eq!(bad(|d| d.settle.steps = 0), Err(Error::InvalidArgument));
        assert_eq!(
            bad(|d| d.settle.release_gap = -1.0),
            Err(Error::InvalidArgument)
        );
        assert_eq!(
            bad(|d| d.settle.release_gap = f64::MAX),
            Err(Error::InvalidArgument)
        );
        assert_eq!(bad(|d| d.settle.release_gap = RELEASE_GAP_MAX), Ok(()));
        assert_eq!(bad(|d| d.touch = -1e-9), Err(Error::InvalidArgument));
        // Fuzz finding F18: a subnormal time step.
        assert_eq!(bad(|d| d.dt = 1.6606e-320), Err(Error::InvalidArgument));
        assert_eq!(bad(|d| d.dt = 1e-9), Ok(()));
        assert_eq!(bad(|d| d.touch = 0.1), Err(Error::InvalidArgument));
        assert_eq!(bad(|d| d.touch = f64::NAN), Err(Error::NonFinite));
        assert_eq!(bad(|d| d.touch = 1e-4), Ok(()));
        assert_eq!(bad(|d| d.projection = -1e-9), Err(Error::InvalidArgument));
        assert_eq!(bad(|d| d.projection = 0.2), Err(Error::InvalidArgument));
        assert_eq!(bad(|d| d.projection = f64::NAN), Err(Error::NonFinite));
        assert_eq!(bad(|d| d.projection = 0.0), Ok(()));
        assert_eq!(
            bad(|d| d.solver.projection_sweeps = 0),
            Err(Error::InvalidArgument)
        );
        assert_eq!(
            bad(|d| d.solver.relaxation = 1.95),
            Err(Error::InvalidArgument)
        );
        assert_eq!(bad(|d| d.solver.relaxation = RELAXATION_MAX), Ok(()));
        // A step so long that a disk crosses two diameters: refused.
        assert_eq!(bad(|d| d.dt = 0.05), Err(Error::InvalidArgument));
        // A bad bed definition is reported as such.
        let b2 = BedDef {
            theta_c_deg: 91.0,
            ..bed
        };
        assert_eq!(CdDef::default().validate(&b2), Err(Error::ThetaOutOfRange));
    }

    #[test]
    fn paper_units() {
        let u = Units::new(&CdDef::default(), &BedDef::default());
        // v_max Δt = 0.9 mm = 0.09 d; g Δt = v_max (α = 1).
        assert!((u.vmax * u.h - 0.09).abs() < 1e-15);
        assert!((u.g * u.h - u.vmax).abs() < 1e-12);
        // θ = 1/2: alert = 2h(v + g h / 2) + margin = 0.27 d + 0.02 d.
        assert!((u.alert - 0.29).abs() < 1e-12);
        assert!((u.mu_r - 30f64.to_radians().tan()).abs() < 1e-15);
    }
}
