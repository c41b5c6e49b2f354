// SPDX-License-Identifier: MIT OR Apache-2.0
//! Contact-dynamics storage: the per-disk [`Body`] array, the per-contact [`CdContact`] list
//! (the last step's contacts and impulses, the warm start of the next step) and [`Slot`]
//! scratch, all caller-owned and sized by [`CdLayout`], plus the small [`CdState`] record.
//!
//! Positions stay in the bed's `Disk` array (centre, radius, in diameters, x wrapped into
//! [0, width) on a periodic bed), so `metrics::measure` reads a CD bed through its `BedRef`
//! unchanged. A CA-only bed holds none of this.
//!
//! Memory (64-bit target): 80 bytes per disk ([`Body`], 24 of them Krylov scratch) and
//! 64 + 360 bytes per contact ([`CdContact`] + [`Slot`]). Masses and inertias are not stored:
//! they are derived from the radius (m = density π r², I = m r²/2) once per contact per step,
//! when the contact block is built, which costs two divisions per contact per step and saves
//! 16 bytes per disk and a second random access per body in the sweep.

use super::def::{CdDef, Units};
use super::local::{Law, Prepared};
use crate::error::Error;
use crate::rng::{self, Stream};
use crate::storage::{Bed, BedMut, BedRef, Layout};

/// Motion state of one disk, in bed units (lengths in diameters, time in seconds).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Body {
    /// Velocity x component, d/s.
    pub vx: f64,
    /// Velocity y component, d/s.
    pub vy: f64,
    /// Angular velocity, rad/s (counter-clockwise positive).
    pub w: f64,
    /// Rotation angle, rad (integrated with the θ-scheme; starts at 0).
    pub angle: f64,
    /// Displacement x since the last reset (unwrapped across the periodic seam), d.
    pub ux: f64,
    /// Displacement y since the last reset, d.
    pub uy: f64,
    /// 1 if the disk never moves (the base row, or a disk added as fixed), else 0.
    pub fixed: u32,
    /// Consecutive steps this disk has been at rest (`SolverDef::sleep_steps`; 0 with sleeping
    /// off). With sleeping on, the disk is asleep when `rest >= sleep_steps`.
    pub rest: u32,
    /// Solver scratch (body-space vector of the Krylov correction), meaningless outside a step.
    pub(crate) work: [f64; WORK],
}

impl Body {
    /// A mobile disk at rest.
    pub const ZERO: Body = Body {
        vx: 0.0,
        vy: 0.0,
        w: 0.0,
        angle: 0.0,
        ux: 0.0,
        uy: 0.0,
        fixed: 0,
        rest: 0,
        work: [0.0; WORK],
    };
    /// A fixed disk.
    pub const FIXED: Body = Body {
        fixed: 1,
        ..Body::ZERO
    };

    /// True if this mobile disk is asleep under `sleep_steps` (`SolverDef::sleep_steps`;
    /// 0 = sleeping off, never asleep).
    #[inline(always)]
    pub fn is_asleep(&self, sleep_steps: u32) -> bool {
        sleep_steps > 0 && self.fixed == 0 && self.rest >= sleep_steps
    }
}

/// Length of a body's solver scratch: the Krylov vector, plus the load sum of sleeping.
pub(crate) const WORK: usize = if cfg!(feature = "sleep") { 4 } else { 3 };

/// Antagonist code of a contact with the left wall (x = 0).
pub const WALL_LEFT: u32 = u32::MAX - 3;
/// Antagonist code of a contact with the right wall (x = width).
pub const WALL_RIGHT: u32 = u32::MAX - 2;
/// Antagonist code of a contact with the floor (y = 0).
pub const FLOOR: u32 = u32::MAX - 1;

/// One contact of the last step: who, where, and the impulse the solver found.
///
/// Frame (design note §6.1): `n = (nx, ny)` points from the antagonist `j` to the candidate
/// `i`, `t = (-ny, nx)`. The impulse on `i` over the step is `pn n + pt t` at the contact point
/// plus the couple `m`; `j` receives the opposite. Divide by Δt for forces.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct CdContact {
    /// Candidate disk (always mobile).
    pub i: u32,
    /// Antagonist: a disk index, or [`WALL_LEFT`], [`WALL_RIGHT`], [`FLOOR`].
    pub j: u32,
    /// Periodic image of `j`: 0 for the nearest image, ±1 for the second image to the right or
    /// left (only in beds narrower than about two contact distances).
    pub image: i32,
    /// The local solution's case (`local::Case as u32`).
    pub case: u32,
    /// Normal x component (at the detection configuration of the step).
    pub nx: f64,
    /// Normal y component.
    pub ny: f64,
    /// Gap at the detection configuration, d (negative: overlap).
    pub gap: f64,
    /// Normal impulse, mass·d/s.
    pub pn: f64,
    /// Tangential impulse, mass·d/s.
    pub pt: f64,
    /// Impulsive couple on `i`, mass·d²/s.
    pub m: f64,
}

impl CdContact {
    /// The all-zero contact, to fill unused storage.
    pub const ZERO: CdContact = CdContact {
        i: 0,
        j: 0,
        image: 0,
        case: 0,
        nx: 0.0,
        ny: 0.0,
        gap: 0.0,
        pn: 0.0,
        pt: 0.0,
        m: 0.0,
    };

    /// Sort key (higher disk index, lower index or wall code, image relative to the higher
    /// disk): the contact list is sorted by it, so that warm starting is a linear merge.
    #[inline]
    pub(crate) fn key(&self) -> (u32, u32, i32) {
        if self.j >= WALL_LEFT {
            (self.i, self.j, 0)
        } else if self.i > self.j {
            (self.i, self.j, self.image)
        } else {
            (self.j, self.i, -self.image)
        }
    }
}

/// Per-contact scratch of one step (block, law, frame, impulse). Opaque; allocate
/// `CdLayout::contacts` of them, filled with [`Slot::ZERO`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slot {
    pub(crate) a: u32,
    pub(crate) b: u32,
    pub(crate) key_lo: u32,
    pub(crate) key_s: i32,
    pub(crate) b_mobile: u32,
    pub(crate) case: u32,
    pub(crate) perm: u32,
    pub(crate) image: i32,
    pub(crate) nx: f64,
    pub(crate) ny: f64,
    pub(crate) ra: f64,
    pub(crate) rb: f64,
    pub(crate) im_a: f64,
    pub(crate) ii_a: f64,
    pub(crate) im_b: f64,
    pub(crate) ii_b: f64,
    pub(crate) prep: Prepared,
    pub(crate) law: Law,
    pub(crate) qgap: f64,
    pub(crate) gap: f64,
    pub(crate) off: f64,
    pub(crate) p: [f64; 3],
    /// Best iterate of the step (restored when a step ends unconverged).
    pub(crate) pbest: [f64; 3],
    /// Krylov correction: active components (bit 0 n, 1 t, 2 r); bit 3 ([`TREE`]) marks the
    /// tree contact of its candidate disk under [`Preconditioner::Tree`].
    ///
    /// [`TREE`]: crate::cd::step::TREE
    /// [`Preconditioner::Tree`]: crate::cd::Preconditioner::Tree
    pub(crate) kmask: u32,
    /// 1 if both bodies are fixed or asleep: the contact is left out of the solve (sleeping).
    pub(crate) frozen: u32,
    /// Krylov correction: accumulated correction, residual, direction, and W·direction (then
    /// the preconditioned residual, for the next direction).
    pub(crate) kx: [f64; 3],
    pub(crate) kr: [f64; 3],
    pub(crate) kd: [f64; 3],
    pub(crate) kw: [f64; 3],
}

impl Slot {
    /// Unused slot.
    pub const ZERO: Slot = Slot {
        a: 0,
        b: 0,
        key_lo: 0,
        key_s: 0,
        b_mobile: 0,
        case: 0,
        perm: 0,
        image: 0,
        nx: 0.0,
        ny: 0.0,
        ra: 0.0,
        rb: 0.0,
        im_a: 0.0,
        ii_a: 0.0,
        im_b: 0.0,
        ii_b: 0.0,
        prep: Prepared::ZERO,
        law: Law {
            k_roll: 0.0,
            mu_s: 0.0,
        },
        qgap: 0.0,
        gap: 0.0,
        off: 0.0,
        p: [0.0; 3],
        pbest: [0.0; 3],
        kmask: 0,
        frozen: 0,
        kx: [0.0; 3],
        kr: [0.0; 3],
        kd: [0.0; 3],
        kw: [0.0; 3],
    };
}

/// Sizes of the CD arrays (on top of the bed's [`Layout`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CdLayout {
    /// The bed's layout; `bed.capacity` is also the length of the [`Body`] array.
    pub bed: Layout,
    /// Contact capacity: length of the [`CdContact`] and [`Slot`] arrays.
    pub contacts: usize,
}

impl CdLayout {
    /// Layout for `bed_def` with `disk_capacity` disks (base included) and `contact_capacity`
    /// contacts. A bed of N monodisperse disks has at most about 3 N contacts within the alert
    /// distance (rarely above 2.5 N); 3 N + 64 is a safe capacity.
    pub fn for_def(
        bed_def: &crate::def::BedDef,
        cd_def: &CdDef,
        disk_capacity: usize,
        contact_capacity: usize,
    ) -> Result<CdLayout, Error> {
        cd_def.validate(bed_def)?;
        let bed = Layout::for_def(bed_def, disk_capacity)?;
        if contact_capacity > u32::MAX as usize / 2 {
            return Err(Error::InvalidArgument);
        }
        Ok(CdLayout {
            bed,
            contacts: contact_capacity,
        })
    }

    /// Bytes of the CD arrays (bodies, contacts, slots), excluding the bed and the state.
    pub const fn cd_bytes(&self) -> usize {
        self.bed.capacity * core::mem::size_of::<Body>()
            + self.contacts * (core::mem::size_of::<CdContact>() + core::mem::size_of::<Slot>())
    }

    /// Bytes of everything: bed arrays and state, CD arrays and state.
    pub const fn total_bytes(&self) -> usize {
        self.bed.total_bytes() + core::mem::size_of::<CdState>() + self.cd_bytes()
    }
}

/// Cumulative counters of a CD bed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[repr(C)]
pub struct CdCounters {
    /// Time steps applied.
    pub steps: u64,
    /// Gauss–Seidel sweeps, over all steps.
    pub sweeps: u64,
    /// Steps whose solver stopped before reaching the tolerance (at `max_sweeps` or on a
    /// stall).
    pub unconverged_steps: u64,
    /// The part of `unconverged_steps` stopped on a stall.
    pub stalled_steps: u64,
    /// End-of-step speeds scaled down to v_max + g Δt (see `StepStats::clamped`).
    pub speed_clamps: u64,
    /// Released disks whose settling reached `SettleDef::max_steps`.
    pub settle_cap_hits: u64,
    /// Disks released by CD deposition.
    pub released: u64,
    /// Steps refused because the contact capacity was too small (a diagnostic: not part of
    /// the state hash).
    pub capacity_refusals: u64,
}

/// What one time step did. Returned by value by every step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct StepStats {
    /// Relative natural-map residual E at the last check (0 without closed contacts).
    pub residual: f64,
    /// Largest per-contact residual at the last check, in units of g Δt.
    pub residual_max: f64,
    /// Largest overlap at the end of the step over the contact list, in diameters (>= 0).
    pub penetration_max: f64,
    /// Kinetic energy (translation and rotation) at the end of the step, in units of m g d
    /// (m the mean disk mass).
    pub kinetic_energy: f64,
    /// Largest of |v| and |ω| r over the mobile disks at the end of the step, m/s.
    pub max_speed: f64,
    /// Sweeps used.
    pub sweeps: u32,
    /// Contacts in the list (within the alert distance).
    pub contacts: u32,
    /// Contacts with P_n > 0.
    pub active: u32,
    /// Active contacts at the rolling threshold, |M| >= (1 - 1e-9) mu_r rho P_n.
    pub rolling: u32,
    /// 1 if the solver reached the tolerance, 0 if it stopped unconverged (at `max_sweeps` or
    /// on a stall).
    pub converged: u32,
    /// 1 if the solver stopped because the residual stalled (`SolverDef::stall_sweeps`).
    pub stalled: u32,
    /// Disks whose end-of-step speed exceeded v_max + g Δt and was scaled down to it (only
    /// after an unconverged solve; see `docs/cd.md`).
    pub clamped: u32,
    /// Conjugate-gradient iterations of the Krylov corrections in this step (each costs about
    /// two sweeps; `SolverDef::krylov`).
    pub krylov_iterations: u32,
}

/// Everything a CD bed is besides its arrays.
#[derive(Clone, Debug, PartialEq)]
pub struct CdState {
    pub(crate) def: CdDef,
    pub(crate) bed_def: crate::def::BedDef,
    pub(crate) u: Units,
    pub(crate) disk_capacity: u32,
    pub(crate) contact_capacity: u32,
    /// Contacts in the persistent list.
    pub(crate) n_contacts: u32,
    /// Disks whose body record is initialised.
    pub(crate) bodies_len: u32,
    /// Contacts the last refused step needed (diagnostic, not part of the hash).
    pub(crate) contacts_needed: u32,
    /// Consecutive quiet steps so far.
    pub(crate) quiet: u32,
    pub(crate) sweep: Stream,
    pub(crate) counters: CdCounters,
    pub(crate) last: StepStats,
    pub(crate) repeat: RepeatHint,
}

/// Sleeping: the bed length + 1 after a step in which every mobile disk slept from start to
/// end, 0 otherwise. Such a step moves nothing and changes no impulse, so the next one, if the
/// bed still has that length and every mobile disk still sleeps, would compute the same
/// contact list, stats and balance again: `CdMut::step` repeats it without detection or
/// solve. A cache of the state, not part of it: every change of the definition, the bodies or
/// the contacts clears it, snapshots do not store it, and `==` ignores it.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct RepeatHint(pub(crate) u32);

impl PartialEq for RepeatHint {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl CdState {
    /// A fresh state for `bed_def` and `cd_def` over storage of `layout`.
    pub fn new(
        bed_def: &crate::def::BedDef,
        cd_def: &CdDef,
        layout: &CdLayout,
    ) -> Result<CdState, Error> {
        cd_def.validate(bed_def)?;
        Ok(CdState {
            def: *cd_def,
            bed_def: *bed_def,
            u: Units::new(cd_def, bed_def),
            disk_capacity: layout.bed.capacity as u32,
            contact_capacity: layout.contacts as u32,
            n_contacts: 0,
            bodies_len: 0,
            contacts_needed: 0,
            quiet: 0,
            sweep: Stream::new(bed_def.seed, rng::SWEEP),
            counters: CdCounters::default(),
            last: StepStats::default(),
            repeat: RepeatHint(0),
        })
    }
    /// The CD definition.
    pub fn def(&self) -> &CdDef {
        &self.def
    }
    /// Alert distance in diameters (design note §2; see `docs/cd.md`).
    pub fn alert_distance(&self) -> f64 {
        self.u.alert
    }
    /// mu_r = tan theta_c (`f64::INFINITY` at theta_c = 90°).
    pub fn mu_r(&self) -> f64 {
        self.u.mu_r
    }
    /// Mean disk mass (density units × d²), the mass unit of the force readers.
    pub fn mass_mean(&self) -> f64 {
        self.u.mass_mean
    }
    /// Gravity in d/s².
    pub fn gravity_bed(&self) -> f64 {
        self.u.g
    }
    /// Velocity barrier in d/s.
    pub fn v_max_bed(&self) -> f64 {
        self.u.vmax
    }
    /// Contacts in the last step's list.
    pub fn contact_count(&self) -> usize {
        self.n_contacts as usize
    }
    /// Disks whose body record is initialised (the length of `CdRef::bodies`; at most the
    /// disk capacity in a consistent state).
    pub fn body_count(&self) -> usize {
        self.bodies_len as usize
    }
    /// Contact capacity.
    pub fn contact_capacity(&self) -> usize {
        self.contact_capacity as usize
    }
    /// Contacts the last refused step would have needed (0 if none was refused).
    pub fn contacts_needed(&self) -> usize {
        self.contacts_needed as usize
    }
    /// Replaces the solver options (validated; on error nothing changes). The bed, its
    /// contacts and warm start are kept, so a work-precision study can vary the tolerance
    /// on one bed.
    pub fn set_solver(&mut self, solver: super::def::SolverDef) -> Result<(), Error> {
        let mut d = self.def;
        d.solver = solver;
        d.validate(&self.bed_def)?;
        self.def = d;
        self.repeat = RepeatHint(0);
        Ok(())
    }
    /// Replaces the whole CD definition (validated against the bed's definition; on error
    /// nothing changes). Bodies, contacts and counters are kept.
    ///
    /// The stored impulses (the warm start) are in units of the weight impulse m̄ g Δt of the
    /// definition they were found with, which this state does not store with them: a new
    /// definition that changes that scale (density, gravity, Δt or the diameter in metres) is
    /// refused with [`Error::InvalidArgument`] while the bed has contacts. Use
    /// [`CdMut::set_def`], which rescales them (fuzz finding F23: a density changed from 1
    /// to 5e-302 mid-run turned the old impulses into velocities of 1e302 d/s and the state
    /// into infinities).
    pub fn set_def(&mut self, def: &CdDef) -> Result<(), Error> {
        let u = self.check_def(def)?;
        if self.n_contacts > 0 && weight_impulse(&u) != weight_impulse(&self.u) {
            return Err(Error::InvalidArgument);
        }
        self.replace_def(def, u);
        Ok(())
    }

    /// Validates `def` against the bed's definition and returns its units.
    fn check_def(&self, def: &CdDef) -> Result<Units, Error> {
        def.validate(&self.bed_def)?;
        Ok(Units::new(def, &self.bed_def))
    }

    /// Installs a validated definition and its units.
    fn replace_def(&mut self, def: &CdDef, u: Units) {
        self.def = *def;
        self.u = u;
        self.repeat = RepeatHint(0);
    }
    /// Replaces the settling options (validated; on error nothing changes).
    pub fn set_settle(&mut self, settle: super::def::SettleDef) -> Result<(), Error> {
        let mut d = self.def;
        d.settle = settle;
        d.validate(&self.bed_def)?;
        self.def = d;
        self.repeat = RepeatHint(0);
        Ok(())
    }
    /// Cumulative counters.
    pub fn counters(&self) -> &CdCounters {
        &self.counters
    }
    /// Statistics of the last step applied.
    pub fn last_step(&self) -> &StepStats {
        &self.last
    }
    /// Consecutive quiet steps (all speeds below the settle threshold) up to now.
    pub fn quiet_steps(&self) -> u32 {
        self.quiet
    }
    /// The sweep-order stream (drawn only with `SweepOrder::Shuffled`).
    pub fn sweep_stream(&self) -> &Stream {
        &self.sweep
    }
}

/// Largest |y| of disk `i` (index, base included) in a CD bed: what deposition can build
/// (disk i rests on a disk below it, released at most `release_gap` above it:
/// (i + 1)(d_max + gap) + d_max), and never less than 2^20 largest diameters, so that hand-built
/// scenes (a disk dropped from high up) fit. Column scans walk the grid rows from a column's
/// top down, so a height far beyond this (1e91) would make them endless (CA finding F6).
/// `add_disk` and `cd::snapshot::restore` refuse disks above it.
pub fn height_bound(def: &crate::def::BedDef, release_gap: f64, i: usize) -> f64 {
    let dmax = 2.0 * def.max_radius();
    ((i + 1) as f64 * (dmax + release_gap) + dmax).max((1u64 << 20) as f64 * dmax)
}

/// Mutable view of a CD bed: a [`BedMut`] plus the CD arrays, all caller-owned.
pub struct CdMut<'a> {
    pub(crate) bed: BedMut<'a>,
    pub(crate) st: &'a mut CdState,
    pub(crate) bodies: &'a mut [Body],
    pub(crate) contacts: &'a mut [CdContact],
    pub(crate) slots: &'a mut [Slot],
}

/// Shared view of a CD bed.
#[derive(Clone, Copy)]
pub struct CdRef<'a> {
    pub(crate) bed: BedRef<'a>,
    pub(crate) st: &'a CdState,
    pub(crate) bodies: &'a [Body],
    pub(crate) contacts: &'a [CdContact],
}

fn check_cd_lengths(
    bed_cap: usize,
    st: &CdState,
    bodies: usize,
    contacts: usize,
    slots: usize,
) -> Result<(), Error> {
    if st.disk_capacity as usize != bed_cap {
        return Err(Error::InvalidArgument);
    }
    let c = st.contact_capacity as usize;
    if bodies < bed_cap || contacts < c || slots < c {
        return Err(Error::StorageTooSmall);
    }
    Ok(())
}

/// The weight impulse m̄ g Δt of a definition's units (mass·d/s): the scale of the stored
/// impulses (`CdMut::set_def`).
fn weight_impulse(u: &Units) -> f64 {
    u.mass_mean * u.g * u.h
}

impl<'a> CdMut<'a> {
    /// Makes a CD bed over an existing bed (for example a fresh base row, or a CA packing to
    /// relax) and the CD arrays. Every disk already in the bed becomes a body at rest, fixed
    /// for the base row and mobile otherwise. `state` is overwritten; on error nothing is
    /// written.
    pub fn init(
        bed: BedMut<'a>,
        state: &'a mut CdState,
        bodies: &'a mut [Body],
        contacts: &'a mut [CdContact],
        slots: &'a mut [Slot],
        def: &CdDef,
        layout: &CdLayout,
    ) -> Result<CdMut<'a>, Error> {
        let bdef = *bed.st.def();
        if layout.bed.capacity != bed.st.capacity() {
            return Err(Error::InvalidArgument);
        }
        let st = CdState::new(&bdef, def, layout)?;
        check_cd_lengths(
            bed.st.capacity(),
            &st,
            bodies.len(),
            contacts.len(),
            slots.len(),
        )?;
        *state = st;
        let mut cd = CdMut {
            bed,
            st: state,
            bodies,
            contacts,
            slots,
        };
        cd.sync_bodies();
        Ok(cd)
    }

    /// Re-attaches a state to the arrays it was made with (checks the lengths only).
    pub fn attach(
        bed: BedMut<'a>,
        state: &'a mut CdState,
        bodies: &'a mut [Body],
        contacts: &'a mut [CdContact],
        slots: &'a mut [Slot],
    ) -> Result<CdMut<'a>, Error> {
        check_cd_lengths(
            bed.st.capacity(),
            state,
            bodies.len(),
            contacts.len(),
            slots.len(),
        )?;
        let mut cd = CdMut {
            bed,
            st: state,
            bodies,
            contacts,
            slots,
        };
        cd.sync_bodies();
        Ok(cd)
    }

    /// Gives every disk without a body record (disks added to the bed outside CD) one at rest.
    pub(crate) fn sync_bodies(&mut self) {
        let len = self.bed.st.len();
        let nb = self.bed.st.base_count();
        for k in self.st.bodies_len as usize..len {
            self.bodies[k] = if k < nb { Body::FIXED } else { Body::ZERO };
        }
        self.st.bodies_len = len as u32;
    }

    /// Read-only view.
    pub fn as_ref(&self) -> CdRef<'_> {
        CdRef {
            bed: self.bed.as_ref(),
            st: self.st,
            bodies: &self.bodies[..self.st.bodies_len as usize],
            contacts: &self.contacts[..self.st.n_contacts as usize],
        }
    }

    /// The bed (positions and radii; `metrics::measure` works on it).
    pub fn bed(&self) -> BedRef<'_> {
        self.bed.as_ref()
    }

    /// The CD state record.
    pub fn state(&self) -> &CdState {
        self.st
    }

    /// Adds a disk at rest at `(x, y)` with radius `r` (x in [0, width), r within the bed's
    /// radius range [`radius`, max radius], |y| within [`height_bound`], no NaN), fixed or
    /// mobile, and returns its index. Overlaps are not checked. The contact list is kept: the
    /// new disk's contacts start cold at the next step.
    ///
    /// [`radius`]: crate::BedDef::radius
    pub fn add_disk(&mut self, x: f64, y: f64, r: f64, fixed: bool) -> Result<usize, Error> {
        if !(x.is_finite() && y.is_finite() && r.is_finite()) {
            return Err(Error::NonFinite);
        }
        let def = *self.bed.st.def();
        // A radius below the bed's range (fuzz finding F10: r = 7e-299, whose mass r² rounds
        // to 0, gave an infinite inverse mass and NaN positions) and a height no column scan
        // can reach (CA finding F6) are refused.
        let k = self.bed.st.len();
        let hb = height_bound(&def, self.st.def.settle.release_gap, k);
        if !(0.0..def.width).contains(&x) || r < def.radius || r > def.max_radius() || y.abs() > hb
        {
            return Err(Error::InvalidArgument);
        }
        self.sync_bodies();
        if k >= self.bed.st.capacity() {
            return Err(Error::CapacityExceeded);
        }
        self.bed.disks[k] = crate::storage::Disk { x, y, r };
        self.bodies[k] = if fixed { Body::FIXED } else { Body::ZERO };
        self.bed.st.len += 1;
        self.st.bodies_len += 1;
        crate::grid::GridMut {
            dims: self.bed.st.dims,
            words: self.bed.grid,
            next: self.bed.next,
        }
        .insert(self.bed.disks, k as u32);
        self.st.quiet = 0;
        self.st.repeat = RepeatHint(0);
        Ok(k)
    }

    /// Sets the velocity (d/s) and angular velocity (rad/s) of mobile disk `k`; |v| and |ω| r
    /// at most [`SET_SPEED_MAX`](super::def::SET_SPEED_MAX) v_max (`InvalidArgument`
    /// otherwise).
    pub fn set_velocity(&mut self, k: usize, vx: f64, vy: f64, w: f64) -> Result<(), Error> {
        if !(vx.is_finite() && vy.is_finite() && w.is_finite()) {
            return Err(Error::NonFinite);
        }
        self.sync_bodies();
        if k >= self.st.bodies_len as usize || self.bodies[k].fixed != 0 {
            return Err(Error::InvalidArgument);
        }
        let lim = super::def::SET_SPEED_MAX * self.st.u.vmax;
        let r = self.bed.disks[k].r;
        // Component-wise first, so that the squares cannot overflow (the values are finite).
        let ok = vx.abs() <= lim
            && vy.abs() <= lim
            && vx * vx + vy * vy <= lim * lim
            && (w * r).abs() <= lim;
        if !ok {
            return Err(Error::InvalidArgument);
        }
        let b = &mut self.bodies[k];
        b.vx = vx;
        b.vy = vy;
        b.w = w;
        // A disk set in motion is awake.
        b.rest = 0;
        self.st.quiet = 0;
        self.st.repeat = RepeatHint(0);
        Ok(())
    }

    /// Replaces the whole CD definition like [`CdState::set_def`] (validated; on error nothing
    /// changes), and when the new definition changes the weight impulse m̄ g Δt (density,
    /// gravity, Δt or the diameter in metres), multiplies every stored impulse by the ratio of
    /// the new to the old one, so that the warm start keeps its loads in units of the mean
    /// disk's weight (fuzz finding F23). A ratio that is not a normal number (a change by more
    /// than about 1e308) clears the impulses instead. The same scale leaves every bit as it was.
    pub fn set_def(&mut self, def: &CdDef) -> Result<(), Error> {
        let u = self.st.check_def(def)?;
        let k = weight_impulse(&u) / weight_impulse(&self.st.u);
        self.st.replace_def(def, u);
        if k != 1.0 {
            let keep = k.is_normal();
            for c in self.contacts[..self.st.n_contacts as usize].iter_mut() {
                if keep {
                    c.pn *= k;
                    c.pt *= k;
                    c.m *= k;
                } else {
                    c.pn = 0.0;
                    c.pt = 0.0;
                    c.m = 0.0;
                }
            }
        }
        Ok(())
    }

    /// Forgets the previous step's impulses: the next step starts cold (every contact at zero
    /// impulse), as the first step of a scene does. For cold/warm comparisons.
    pub fn clear_warm_start(&mut self) {
        self.st.n_contacts = 0;
        self.st.repeat = RepeatHint(0);
    }

    /// Sets every mobile velocity to zero and every displacement accumulator to zero.
    pub fn reset_motion(&mut self) {
        self.sync_bodies();
        for b in self.bodies[..self.st.bodies_len as usize].iter_mut() {
            b.vx = 0.0;
            b.vy = 0.0;
            b.w = 0.0;
            b.ux = 0.0;
            b.uy = 0.0;
            b.rest = 0;
        }
        self.st.quiet = 0;
        self.st.repeat = RepeatHint(0);
    }
}

impl<'a> CdRef<'a> {
    /// Wraps a state and its arrays (checks the lengths only).
    pub fn new(
        bed: BedRef<'a>,
        state: &'a CdState,
        bodies: &'a [Body],
        contacts: &'a [CdContact],
    ) -> Result<CdRef<'a>, Error> {
        let cap = bed.state().capacity();
        if state.disk_capacity as usize != cap {
            return Err(Error::InvalidArgument);
        }
        if bodies.len() < cap || contacts.len() < state.contact_capacity as usize {
            return Err(Error::StorageTooSmall);
        }
        Ok(CdRef {
            bed,
            st: state,
            bodies: &bodies[..state.bodies_len as usize],
            contacts: &contacts[..state.n_contacts as usize],
        })
    }
    /// The bed.
    pub fn bed(&self) -> BedRef<'a> {
        self.bed
    }
    /// The CD state record.
    pub fn state(&self) -> &'a CdState {
        self.st
    }
    /// Body records of the disks (same indices as `bed().disks()`).
    pub fn bodies(&self) -> &'a [Body] {
        self.bodies
    }
    /// The last step's contacts, sorted by (higher index, lower index, image).
    pub fn contacts(&self) -> &'a [CdContact] {
        self.contacts
    }

    /// Mobile disks asleep now (`SolverDef::sleep_steps`; 0 with sleeping off).
    pub fn asleep_count(&self) -> usize {
        let ss = self.st.def.solver.sleep_steps;
        self.bodies.iter().filter(|b| b.is_asleep(ss)).count()
    }

    /// True if the next step will repeat the last one without contact detection or solve:
    /// sleeping is on, every mobile disk slept through the last step and still sleeps, and
    /// nothing (a disk, a velocity, a definition, the warm start) has changed since. The
    /// repeat gives the bits the full step would (docs/cd.md §11).
    pub fn repeats_next(&self) -> bool {
        let ss = if cfg!(feature = "sleep") {
            self.st.def.solver.sleep_steps
        } else {
            0
        };
        let bst = self.bed.state();
        ss > 0
            && self.st.repeat.0 == bst.len() as u32 + 1
            && self.bodies.len() == bst.len()
            && self.bodies[bst.base_count()..]
                .iter()
                .all(|b| b.fixed != 0 || b.is_asleep(ss))
    }

    /// 64-bit FNV-1a hash of the whole CD bed: the bed's `state_hash`, every body record, every
    /// contact (indices, frame, gap, impulses), the counters and the sweep-stream draws. The
    /// diagnostics of refused steps (`capacity_refusals`, `contacts_needed`) are not state and
    /// are left out, so a refused step leaves the hash unchanged.
    pub fn state_hash(&self) -> u64 {
        let mut h = crate::storage::Fnv::new();
        h.u64(self.bed.state_hash());
        h.u64(self.bodies.len() as u64);
        for b in self.bodies {
            for v in [b.vx, b.vy, b.w, b.angle, b.ux, b.uy] {
                h.u64(v.to_bits());
            }
            // The rest count shares the word with the flag (0 with sleeping off).
            h.u64(b.fixed as u64 | ((b.rest as u64) << 32));
        }
        h.u64(self.contacts.len() as u64);
        for c in self.contacts {
            h.u64(((c.i as u64) << 32) | c.j as u64);
            h.u64(((c.image as u32 as u64) << 32) | c.case as u64);
            for v in [c.nx, c.ny, c.gap, c.pn, c.pt, c.m] {
                h.u64(v.to_bits());
            }
        }
        let k = &self.st.counters;
        for v in [
            k.steps,
            k.sweeps,
            k.unconverged_steps,
            k.stalled_steps,
            k.speed_clamps,
            k.settle_cap_hits,
            k.released,
        ] {
            h.u64(v);
        }
        h.u64(self.st.sweep.draws());
        h.finish()
    }
}

/// A CD bed that owns its storage: `N` disks, `G` grid words, `C` contacts in the type.
/// Large (about `108 N + 4 G + 424 C` bytes): put it in a `static` or a `Box`.
#[derive(Clone)]
pub struct CdBed<const N: usize, const G: usize, const C: usize> {
    bed: Bed<N, G>,
    st: CdState,
    bodies: [Body; N],
    contacts: [CdContact; C],
    slots: [Slot; C],
}

impl<const N: usize, const G: usize, const C: usize> CdBed<N, G, C> {
    /// A new CD bed: base row placed, no deposited disk.
    pub fn new(bed_def: &crate::def::BedDef, cd_def: &CdDef) -> Result<Self, Error> {
        Self::from_bed(Bed::new(bed_def)?, cd_def)
    }

    /// A CD bed over an existing bed (e.g. a CA packing to relax), every disk at rest.
    pub fn from_bed(bed: Bed<N, G>, cd_def: &CdDef) -> Result<Self, Error> {
        const { assert!(C <= u32::MAX as usize / 2, "contact capacity too large") };
        let bdef = *bed.state().def();
        let layout = CdLayout {
            bed: Bed::<N, G>::layout(&bdef)?,
            contacts: C,
        };
        let st = CdState::new(&bdef, cd_def, &layout)?;
        let mut cd = CdBed {
            bed,
            st,
            bodies: [Body::ZERO; N],
            contacts: [CdContact::ZERO; C],
            slots: [Slot::ZERO; C],
        };
        cd.view_mut().sync_bodies();
        Ok(cd)
    }

    /// Mutable view (steps, deposition, relaxation).
    pub fn view_mut(&mut self) -> CdMut<'_> {
        CdMut {
            bed: self.bed.view_mut(),
            st: &mut self.st,
            bodies: &mut self.bodies,
            contacts: &mut self.contacts,
            slots: &mut self.slots,
        }
    }

    /// Read-only view.
    pub fn view(&self) -> CdRef<'_> {
        CdRef {
            bed: self.bed.view(),
            st: &self.st,
            bodies: &self.bodies[..self.st.bodies_len as usize],
            contacts: &self.contacts[..self.st.n_contacts as usize],
        }
    }

    /// The bed.
    pub fn bed(&self) -> BedRef<'_> {
        self.bed.view()
    }
}
