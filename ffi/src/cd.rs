// SPDX-License-Identifier: MIT OR Apache-2.0
//! Contact dynamics through the C ABI: `GbCdDef` (the kernel's `CdDef`, `SolverDef` and
//! `SettleDef` in one flat struct), CD beds in caller-owned memory (`gb_cd_size`,
//! `gb_cd_align`, `gb_cd_init`), time steps, CD deposition and relaxation, and the readers of
//! bodies, contact forces, net forces, counters and the state hash (`docs/cd.md` is the
//! method, `docs/c-abi.md` the calling rules).
//!
//! ## Memory layout of a CD bed (one block, `gb_cd_size()` bytes, `gb_cd_align()`-aligned)
//! ```text
//! [Header | BedState | CdHeader | CdState][disks][next][grid][bodies][contacts][slots][pad]
//! ```
//! The first two parts are those of a critical-angle bed (`bed.rs`), with `kind = KIND_CD`
//! and the array offsets after the longer head, so every `gb_bed_*` reader (`gb_bed_len`,
//! `gb_bed_disks`, `gb_bed_measure`, `gb_bed_contacts`, ...) works on a CD bed through
//! `gb_cd_as_bed()`. `CdHeader` holds the contact capacity and the offsets of the three CD
//! arrays. As for a CA bed, nothing in the block is a pointer: `memcpy` of the block gives an
//! independent, identical bed (the way to keep a copy before a long run, see `gb_cd_deposit`).
//!
//! ## Feature `cd`
//! Without it (the archive's feature, default on) every `gb_cd_*` function stays in the header
//! and returns `GB_STATUS_UNSUPPORTED` (`gb_cd_def_default` returns an all-zero definition
//! and `gb_cd_align` the bed alignment).

use crate::bed::GbBed;
use crate::status::GbStatus;
use core::ffi::c_void;

/// A contact-dynamics bed placed by `gb_cd_init()` in memory the caller owns. Opaque: use it
/// only through `GbCdBed*` pointers returned by `gb_cd_init()`.
pub struct GbCdBed {
    _opaque: [u8; 0],
}

/// Length rho in the rolling bound |M| <= mu_r rho N (values of `GbCdDef::rolling_radius`).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GbRollingRadius {
    /// rho = r_i, the candidate disk's radius: the paper's eq. (3) (default).
    Candidate = 0,
    /// rho = r_i r_j / (r_i + r_j).
    Reduced = 1,
    /// rho = (r_i + r_j) / 2.
    Mean = 2,
    /// rho = max(r_i, r_j).
    Max = 3,
}

/// Order of a Gauss-Seidel sweep over the contacts (values of `GbCdDef::order`).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GbSweepOrder {
    /// Contact-list order (default).
    Forward = 0,
    /// Forward on even sweeps, backward on odd ones.
    Alternating = 1,
    /// A fresh permutation every sweep from the bed's SWEEP random stream (deterministic).
    Shuffled = 2,
}

/// Law of a contact in the step in which it closes (values of `GbCdDef::closing`; the
/// kernel's `ClosingLaw`).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GbClosingLaw {
    /// Normal only in the closing step; the full law from the next step (default).
    Frictionless = 0,
    /// The contact's full law from the first step.
    Full = 1,
}

/// Preconditioner of the solver's Krylov correction (values of `GbCdDef::preconditioner`; the
/// kernel's `Preconditioner`).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GbPreconditioner {
    /// The inverse of each contact's 3x3 diagonal block (default).
    BlockJacobi = 0,
    /// A support tree solved exactly, block Jacobi for the other contacts, where the active
    /// set is near-isostatic (block Jacobi elsewhere; `docs/cd.md` §5). Fastest on ballistic
    /// beds (theta_c near 90 degrees). Needs the `tree` feature (default), else
    /// `GB_STATUS_UNSUPPORTED`.
    Tree = 1,
}

/// Everything the contact-dynamics model needs besides the `GbBedDef` (which gives the
/// geometry, the boundaries, the seed and theta_c, mu_r = tan theta_c). Get one from
/// `gb_cd_def_default()`, then change fields. Units and ranges: `docs/cd.md`, section 2 (the
/// kernel's `CdDef`, `SolverDef`, `SettleDef`, field for field).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GbCdDef {
    /// Metres per bed length unit, the nominal diameter (default 0.01; > 0).
    pub diameter_m: f64,
    /// Gravity, m/s^2 (default 100, the paper's; > 0).
    pub gravity: f64,
    /// Time step, s (default 0.003, the paper's; > 0).
    pub dt: f64,
    /// Velocity barrier v_max, m/s (default 0.3, the paper's; > 0).
    pub v_max: f64,
    /// theta of the Moreau-Jean scheme (default 0.5; in [0.5, 1]).
    pub theta: f64,
    /// Areal density of the disks (default 1; > 0; only ratios matter).
    pub density: f64,
    /// Sliding friction mu_s (default INFINITY = no sliding, the paper's; >= 0, not NaN).
    pub mu_s: f64,
    /// Margin added to the alert distance, diameters (default 0.02; >= 0).
    pub alert_margin: f64,
    /// Largest push-out speed of an overlap, fraction of v_max (default 0.1; >= 0).
    pub push_out: f64,
    /// Solver: relative residual tolerance (default 1e-6; in (0, 1)).
    pub tolerance: f64,
    /// Solver: per-contact bound as a multiple of `tolerance` (default 1; > 0, INFINITY = off).
    pub max_factor: f64,
    /// Solver: relaxation omega (default 1; in [0.1, 1.9]).
    pub relaxation: f64,
    /// Settling: speed threshold as a fraction of v_max (default 0.01; in (0, 1]).
    pub settle_speed: f64,
    /// Settling: gap under a released disk, diameters (default 0.01; in [0, 1000]).
    pub release_gap: f64,
    /// Rolling radius, a `GbRollingRadius` value (default `GB_ROLLING_RADIUS_CANDIDATE`).
    pub rolling_radius: u32,
    /// Solver: sweep order, a `GbSweepOrder` value (default `GB_SWEEP_ORDER_FORWARD`).
    pub order: u32,
    /// Solver: most sweeps per step (default 3000; >= 1).
    pub max_sweeps: u32,
    /// Solver: sweeps of a fully cold step (default 100000; >= 1).
    pub cold_max_sweeps: u32,
    /// Solver: residual checked every this many sweeps (default 1; >= 1).
    pub check_interval: u32,
    /// Solver: stall window in sweeps (default 300; 0 = off).
    pub stall_sweeps: u32,
    /// Solver: conjugate-gradient iterations per Krylov correction (default 1000; 0 = off).
    pub krylov: u32,
    /// Solver: sweeps between Krylov corrections (default 10; >= 1).
    pub krylov_every: u32,
    /// Settling: consecutive quiet steps that make a bed settled (default 10; >= 1).
    pub settle_steps: u32,
    /// Settling: step cap per released disk in CD deposition (default 4000; >= 1).
    pub settle_max_steps: u32,
    /// Settling: step cap of a relaxation (default 20000; >= 1).
    pub relax_max_steps: u32,
    /// Solver: growth factor of the interval between Krylov corrections (default 1; >= 1;
    /// 1 = every `krylov_every` sweeps).
    pub krylov_growth: u32,
    /// Touch dead zone relative to r_a + r_b: contacts closer than this count as closed
    /// (default 1e-6; [0, 1e-2]; `docs/cd.md`).
    pub touch: f64,
    /// Position-projection band relative to r_a + r_b: after each step, loaded contacts open
    /// by at most this much are closed and overlaps removed along the normals (default 1e-2;
    /// [0, 0.1]; 0 = off; `docs/cd.md`).
    pub projection: f64,
    /// Solver: most gap-closing sweeps of the position projection per step, followed by up to
    /// ten times as many overlap-only sweeps (default 20; >= 1).
    pub projection_sweeps: u32,
    /// Law of a closing contact, a `GbClosingLaw` value (default
    /// `GB_CLOSING_LAW_FRICTIONLESS`).
    pub closing: u32,
    /// Sleeping: speed below which a disk counts as at rest, fraction of v_max (default 1e-2;
    /// in (0, 1]; `docs/cd.md` §11).
    pub sleep_speed: f64,
    /// Sleeping: imbalance that wakes a sleeping disk, fraction of the load it carries (its
    /// weight impulse m g dt or half the normal impulses on it, the larger; default 1e-3;
    /// in (0, 1]).
    pub wake: f64,
    /// Sleeping: consecutive quiet steps after which a disk falls asleep (default 0 = off:
    /// every contact is solved in every step).
    pub sleep_steps: u32,
    /// Solver: preconditioner of the Krylov correction, a `GbPreconditioner` value (default
    /// `GB_PRECONDITIONER_BLOCK_JACOBI`).
    pub preconditioner: u32,
    /// Set by `gb_cd_def_default()`; leave it alone. Any other value gives
    /// `GB_STATUS_UNINITIALIZED_DEF`.
    pub cookie: u32,
}

/// What one time step did (the kernel's `StepStats`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GbStepStats {
    /// Relative natural-map residual E at the last check (0 without closed contacts).
    pub residual: f64,
    /// Largest per-contact residual at the last check, units of g dt.
    pub residual_max: f64,
    /// Largest overlap at the end of the step, diameters.
    pub penetration_max: f64,
    /// Kinetic energy at the end of the step, units of m g d (m: mean disk mass).
    pub kinetic_energy: f64,
    /// Largest |v| and |omega| r of a mobile disk at the end of the step, m/s.
    pub max_speed: f64,
    /// Sweeps used.
    pub sweeps: u32,
    /// Contacts within the alert distance.
    pub contacts: u32,
    /// Contacts with P_n > 0.
    pub active: u32,
    /// Active contacts at the rolling threshold.
    pub rolling: u32,
    /// 1 if the solver reached the tolerance, else 0.
    pub converged: u32,
    /// 1 if the solver stopped on a stall.
    pub stalled: u32,
    /// Disks whose end-of-step speed was scaled down to v_max + g dt.
    pub clamped: u32,
    /// Always 0.
    pub reserved: u32,
}

/// Summary of a run of steps (the kernel's `RunSummary`). The first six fields are the CLI's
/// CSV columns `steps,sweeps_mean,residual_max,penetration_max,unconverged_steps,settle_cap_hits`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GbRunSummary {
    /// Steps applied.
    pub steps: u64,
    /// Mean sweeps per step.
    pub sweeps_mean: f64,
    /// Largest final relative residual E of any step.
    pub residual_max: f64,
    /// Largest end-of-step overlap of any step, diameters.
    pub penetration_max: f64,
    /// Steps whose solver stopped unconverged.
    pub unconverged_steps: u64,
    /// Released disks that reached the per-disk step cap.
    pub settle_cap_hits: u64,
    /// Total sweeps.
    pub sweeps: u64,
    /// Largest per-contact residual of any step, units of g dt.
    pub residual_contact_max: f64,
    /// Disks released (deposition) or 0 (relaxation).
    pub disks: u64,
    /// Largest number of contacts in any step.
    pub contacts_max: u64,
}

/// What `gb_cd_relax()` reports (the kernel's `RelaxSummary`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GbRelaxSummary {
    /// The steps.
    pub run: GbRunSummary,
    /// Solid fraction before (default metric options; NaN if the band is empty).
    pub rho_before: f64,
    /// Solid fraction after.
    pub rho_after: f64,
    /// Largest displacement of a mobile disk, diameters.
    pub disp_max: f64,
    /// Mean displacement of the mobile disks, diameters.
    pub disp_mean: f64,
    /// 1 if the bed settled, 0 if the step cap stopped it.
    pub settled: u32,
    /// Always 0.
    pub reserved: u32,
}

/// Cumulative counters of a CD bed (the kernel's `CdCounters`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GbCdCounters {
    /// Time steps applied.
    pub steps: u64,
    /// Gauss-Seidel sweeps over all steps.
    pub sweeps: u64,
    /// Steps whose solver stopped before reaching the tolerance.
    pub unconverged_steps: u64,
    /// The part of `unconverged_steps` stopped on a stall.
    pub stalled_steps: u64,
    /// End-of-step speeds scaled down to v_max + g dt.
    pub speed_clamps: u64,
    /// Released disks whose settling reached the step cap.
    pub settle_cap_hits: u64,
    /// Disks released by CD deposition.
    pub released: u64,
    /// Steps refused for contact capacity (a diagnostic, not part of the state hash).
    pub capacity_refusals: u64,
}

/// Motion state of one disk (the kernel's `Body` without its solver scratch). Lengths in
/// diameters, time in seconds; same indices as `gb_bed_disks()`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GbBody {
    /// Velocity x, d/s.
    pub vx: f64,
    /// Velocity y, d/s.
    pub vy: f64,
    /// Angular velocity, rad/s (counter-clockwise positive).
    pub w: f64,
    /// Rotation angle, rad.
    pub angle: f64,
    /// Displacement x since the last reset (unwrapped across the periodic seam), d.
    pub ux: f64,
    /// Displacement y since the last reset, d.
    pub uy: f64,
    /// 1 for a fixed disk (the base row), else 0.
    pub fixed: u32,
    /// Consecutive steps at rest (sleeping; 0 with sleeping off). The disk is asleep when
    /// sleeping is on and `rest >= sleep_steps`.
    pub rest: u32,
}

/// One contact force of the last step (the kernel's `ContactForce`): the step's impulse over
/// dt, in units of the weight m g of a mean disk (torques in m g d). `n` points from the
/// antagonist `j` to the candidate `i`, t = (-n_y, n_x).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GbContactForce {
    /// Normal x component.
    pub nx: f64,
    /// Normal y component.
    pub ny: f64,
    /// Normal force N on `i` (>= 0).
    pub normal: f64,
    /// Tangential force T on `i` along t.
    pub tangential: f64,
    /// Contact torque M on `i`.
    pub torque: f64,
    /// |M| / (mu_r rho N): 1 at the rolling threshold (0 with no force or infinite mu_r).
    pub mobilisation: f64,
    /// Candidate disk (mobile).
    pub i: u32,
    /// Antagonist disk, or 0xFFFFFFFC (left wall), 0xFFFFFFFD (right wall), 0xFFFFFFFE (floor).
    pub j: u32,
    /// Case of the local solution (0 open, 1 stick, 2/3 rolling, 4..9 sliding; `docs/cd.md`).
    pub local_case: u32,
    /// Periodic image of `j` (0 nearest, +-1 the second image).
    pub image: i32,
}

/// Net force and torque on one disk from the last step's impulses plus its weight, units of
/// m g and m g d (zero for a disk in static equilibrium; fixed disks: contact forces only).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GbNetForce {
    /// Net force, x.
    pub fx: f64,
    /// Net force, y.
    pub fy: f64,
    /// Net torque.
    pub torque: f64,
}

/// Derived quantities and contact bookkeeping of a CD bed.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GbCdInfo {
    /// Alert distance of the detection, diameters (`docs/cd.md`, section 3).
    pub alert_distance: f64,
    /// mu_r = tan theta_c (INFINITY at 90 degrees).
    pub mu_r: f64,
    /// Mean disk mass, the mass unit of the force readers (density units x d^2).
    pub mass_mean: f64,
    /// Contacts in the last step's list.
    pub contacts: u64,
    /// Contact capacity.
    pub contact_capacity: u64,
    /// Contacts the last refused step would have needed (0 if none was refused).
    pub contacts_needed: u64,
    /// Consecutive quiet steps up to now.
    pub quiet_steps: u32,
    /// Always 0.
    pub reserved: u32,
}

/// Cookie of a `GbCdDef` filled by `gb_cd_def_default()` ("GBCD").
#[cfg(feature = "cd")]
pub(crate) const CD_DEF_COOKIE: u32 = 0x4443_4247;

/// The status of `f` in a build with the `cd` feature, `GB_STATUS_UNSUPPORTED` without (the
/// arguments are then unused).
macro_rules! gated {
    ($call:expr; $($arg:ident),*) => {{
        #[cfg(feature = "cd")]
        {
            $call
        }
        #[cfg(not(feature = "cd"))]
        {
            let _ = ($($arg,)*);
            GbStatus::Unsupported
        }
    }};
}

#[cfg(feature = "cd")]
pub(crate) use imp::cd_header_ok;
// `cd_snapshot.rs` reads and places CD blocks too.
#[cfg(all(feature = "cd", feature = "snapshot"))]
pub(crate) use imp::{CdBlock, CdHeader, cd_plan, view};

#[cfg(feature = "cd")]
mod imp {
    use super::*;
    use crate::bed::{
        BED_ALIGN, BED_MAGIC, Header, KIND_CD, Span, consistent, header, plan_after, round_up,
    };
    use crate::def::GbBedDef;
    use crate::ptr;
    use core::mem::{align_of, size_of};
    use kernel::cd::{
        Body, CdContact, CdCounters, CdLayout, CdMut, CdRef, CdState, ClosingLaw, ContactForce,
        Preconditioner, RelaxSummary, RollingRadius, RunSummary, SettleDef, Slot, SolverDef,
        StepStats, SweepOrder,
    };
    use kernel::{BedDef, BedMut, BedRef, BedState, CdDef, Disk};

    /// The CD part of the block head.
    #[repr(C)]
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub(crate) struct CdHeader {
        /// Contact capacity: length of the contact and slot arrays.
        pub(crate) contacts: usize,
        /// Byte offset of the bodies (`capacity` of them).
        pub(crate) bodies_off: usize,
        /// Byte offset of the contacts.
        pub(crate) contacts_off: usize,
        /// Byte offset of the slots.
        pub(crate) slots_off: usize,
    }

    /// The `#[repr(C)]` head of a CD block. Its first two fields are `bed::Block`'s, so the
    /// bed state sits at the same offset in both kinds.
    #[repr(C)]
    pub(crate) struct CdBlock {
        pub(crate) head: Header,
        pub(crate) state: BedState,
        pub(crate) cd: CdHeader,
        pub(crate) cd_state: CdState,
    }

    // One alignment for both kinds (`gb_cd_align() == gb_bed_align()`).
    const _: () = assert!(align_of::<CdBlock>() <= BED_ALIGN);
    const _: () = assert!(align_of::<Body>() <= BED_ALIGN);
    const _: () = assert!(align_of::<CdContact>() <= BED_ALIGN);
    const _: () = assert!(align_of::<Slot>() <= BED_ALIGN);
    // `gb_cd_net_forces` writes the kernel's `[f64; 3]` rows straight into `GbNetForce`s.
    const _: () = assert!(size_of::<GbNetForce>() == size_of::<[f64; 3]>());
    const _: () = assert!(align_of::<GbNetForce>() == align_of::<[f64; 3]>());

    /// Headers of a CD block with `capacity` disks, `grid_words` grid words and `contacts`
    /// contacts (magic not set); `None` when the size overflows `size_t`.
    pub(crate) fn cd_plan(
        capacity: usize,
        grid_words: usize,
        contacts: usize,
    ) -> Option<(Header, CdHeader)> {
        let (mut h, grid_end) = plan_after(KIND_CD, size_of::<CdBlock>(), capacity, grid_words)?;
        let bodies_off = round_up(grid_end, align_of::<Body>())?;
        let contacts_off = bodies_off.checked_add(capacity.checked_mul(size_of::<Body>())?)?;
        let slots_off = round_up(
            contacts_off.checked_add(contacts.checked_mul(size_of::<CdContact>())?)?,
            align_of::<Slot>(),
        )?;
        let end = slots_off.checked_add(contacts.checked_mul(size_of::<Slot>())?)?;
        h.bytes = round_up(end, BED_ALIGN)?;
        Some((
            h,
            CdHeader {
                contacts,
                bodies_off,
                contacts_off,
                slots_off,
            },
        ))
    }

    /// The CD header of a block whose `Header` says `KIND_CD` agrees with a fresh plan.
    ///
    /// # Safety
    /// `bed` is aligned and a whole CD block written by `gb_cd_init` (its magic and kind say
    /// so; the contract of every function taking a bed).
    pub(crate) unsafe fn cd_header_ok(bed: *const GbBed, h: &Header) -> bool {
        let blk = bed.cast::<CdBlock>();
        // Safety: per the contract; `addr_of!` creates no reference.
        let c = unsafe { core::ptr::addr_of!((*blk).cd).read() };
        cd_plan(h.capacity, h.grid_words, c.contacts).is_some_and(|(e, ec)| {
            *h == Header {
                magic: h.magic,
                ..e
            } && c == ec
        })
    }

    /// Checks a `GbCdBed*`: a live bed (as every `gb_bed_*` function checks it) of kind CD.
    ///
    /// # Safety
    /// As [`header`].
    unsafe fn cd_header(bed: *const GbCdBed) -> Result<(Header, CdHeader), GbStatus> {
        // Safety: forwarded contract.
        let h = unsafe { header(bed.cast::<GbBed>()) }?;
        if h.kind != KIND_CD {
            return Err(GbStatus::WrongKind);
        }
        // Safety: `header` checked the CD header of this block (kind CD).
        let c = unsafe { core::ptr::addr_of!((*bed.cast::<CdBlock>()).cd).read() };
        Ok((h, c))
    }

    /// The CD state agrees with the block headers and the bed state (what the kernel's views
    /// would otherwise index out of range on).
    fn cd_consistent(bst: &BedState, st: &CdState, h: &Header, c: &CdHeader) -> bool {
        consistent(bst, h)
            && st.contact_capacity() == c.contacts
            && st.contact_count() <= c.contacts
            && st.body_count() <= bst.len()
    }

    /// A shared view of a checked CD bed, and the byte range of its block.
    ///
    /// # Safety
    /// As [`header`]; the bed must not be changed while the view lives.
    pub(crate) unsafe fn view<'a>(bed: *const GbCdBed) -> Result<(CdRef<'a>, Span), GbStatus> {
        // Safety: forwarded contract.
        let (h, c) = unsafe { cd_header(bed) }?;
        let base = bed.cast::<u8>();
        let blk = bed.cast::<CdBlock>();
        // Safety: the headers are consistent, so `gb_cd_init` wrote initialised states and
        // arrays at these offsets, inside the block the caller owns; the regions are disjoint.
        let (bst, st, disks, next, grid, bodies, contacts) = unsafe {
            (
                &*core::ptr::addr_of!((*blk).state),
                &*core::ptr::addr_of!((*blk).cd_state),
                core::slice::from_raw_parts(base.add(h.disks_off).cast::<Disk>(), h.capacity),
                core::slice::from_raw_parts(base.add(h.next_off).cast::<u32>(), h.capacity),
                core::slice::from_raw_parts(base.add(h.grid_off).cast::<u32>(), h.grid_words),
                core::slice::from_raw_parts(base.add(c.bodies_off).cast::<Body>(), h.capacity),
                core::slice::from_raw_parts(
                    base.add(c.contacts_off).cast::<CdContact>(),
                    c.contacts,
                ),
            )
        };
        if !cd_consistent(bst, st, &h, &c) {
            return Err(GbStatus::NotInitialized);
        }
        let b = BedRef::new(bst, disks, next, grid).map_err(|_| GbStatus::NotInitialized)?;
        let r = CdRef::new(b, st, bodies, contacts).map_err(|_| GbStatus::NotInitialized)?;
        Ok((r, Span::of(bed, h.bytes)))
    }

    /// A mutable view of a checked CD bed, and the byte range of its block.
    ///
    /// # Safety
    /// As [`header`]; nothing else may read or write the bed while the view lives.
    unsafe fn view_mut<'a>(bed: *mut GbCdBed) -> Result<(CdMut<'a>, Span), GbStatus> {
        // Safety: forwarded contract.
        let (h, c) = unsafe { cd_header(bed) }?;
        let base = bed.cast::<u8>();
        let blk = bed.cast::<CdBlock>();
        // Safety: as in `view`; the regions are disjoint, so the unique borrows do not alias.
        let (bst, st, disks, next, grid, bodies, contacts, slots) = unsafe {
            (
                &mut *core::ptr::addr_of_mut!((*blk).state),
                &mut *core::ptr::addr_of_mut!((*blk).cd_state),
                core::slice::from_raw_parts_mut(base.add(h.disks_off).cast::<Disk>(), h.capacity),
                core::slice::from_raw_parts_mut(base.add(h.next_off).cast::<u32>(), h.capacity),
                core::slice::from_raw_parts_mut(base.add(h.grid_off).cast::<u32>(), h.grid_words),
                core::slice::from_raw_parts_mut(base.add(c.bodies_off).cast::<Body>(), h.capacity),
                core::slice::from_raw_parts_mut(
                    base.add(c.contacts_off).cast::<CdContact>(),
                    c.contacts,
                ),
                core::slice::from_raw_parts_mut(base.add(c.slots_off).cast::<Slot>(), c.contacts),
            )
        };
        if !cd_consistent(bst, st, &h, &c) {
            return Err(GbStatus::NotInitialized);
        }
        let b = BedMut::attach(bst, disks, next, grid).map_err(|_| GbStatus::NotInitialized)?;
        let m =
            CdMut::attach(b, st, bodies, contacts, slots).map_err(|_| GbStatus::NotInitialized)?;
        Ok((m, Span::of(bed, h.bytes)))
    }

    impl GbCdDef {
        /// The C mirror of a kernel CD definition, cookie set.
        pub fn from_kernel(d: &CdDef) -> GbCdDef {
            // Exhaustive destructuring (no `..`) here and in `to_kernel`: a field added to
            // CdDef, SolverDef, SettleDef or GbCdDef does not compile until both conversions
            // handle it.
            let CdDef {
                diameter_m,
                gravity,
                dt,
                v_max,
                theta,
                density,
                mu_s,
                rolling_radius,
                alert_margin,
                push_out,
                touch,
                projection,
                closing,
                solver,
                settle,
            } = *d;
            let SolverDef {
                tolerance,
                max_factor,
                max_sweeps,
                relaxation,
                order,
                check_interval,
                stall_sweeps,
                cold_max_sweeps,
                krylov,
                krylov_every,
                krylov_growth,
                preconditioner,
                projection_sweeps,
                sleep_steps,
                sleep_speed,
                wake,
            } = solver;
            let SettleDef {
                speed,
                steps,
                max_steps,
                relax_max_steps,
                release_gap,
            } = settle;
            GbCdDef {
                diameter_m,
                gravity,
                dt,
                v_max,
                theta,
                density,
                mu_s,
                alert_margin,
                push_out,
                tolerance,
                max_factor,
                relaxation,
                settle_speed: speed,
                release_gap,
                rolling_radius: match rolling_radius {
                    RollingRadius::Candidate => GbRollingRadius::Candidate as u32,
                    RollingRadius::Reduced => GbRollingRadius::Reduced as u32,
                    RollingRadius::Mean => GbRollingRadius::Mean as u32,
                    RollingRadius::Max => GbRollingRadius::Max as u32,
                },
                order: match order {
                    SweepOrder::Forward => GbSweepOrder::Forward as u32,
                    SweepOrder::Alternating => GbSweepOrder::Alternating as u32,
                    SweepOrder::Shuffled => GbSweepOrder::Shuffled as u32,
                },
                max_sweeps,
                cold_max_sweeps,
                check_interval,
                stall_sweeps,
                krylov,
                krylov_every,
                settle_steps: steps,
                settle_max_steps: max_steps,
                relax_max_steps,
                krylov_growth,
                touch,
                projection,
                projection_sweeps,
                closing: match closing {
                    ClosingLaw::Frictionless => GbClosingLaw::Frictionless as u32,
                    ClosingLaw::Full => GbClosingLaw::Full as u32,
                },
                sleep_speed,
                wake,
                sleep_steps,
                preconditioner: match preconditioner {
                    Preconditioner::BlockJacobi => GbPreconditioner::BlockJacobi as u32,
                    Preconditioner::Tree => GbPreconditioner::Tree as u32,
                },
                cookie: CD_DEF_COOKIE,
            }
        }

        /// The kernel definition, after checking the cookie and the enum fields (the values are
        /// checked by the kernel's `CdDef::validate` where they are used).
        pub fn to_kernel(&self) -> Result<CdDef, GbStatus> {
            let GbCdDef {
                diameter_m,
                gravity,
                dt,
                v_max,
                theta,
                density,
                mu_s,
                alert_margin,
                push_out,
                tolerance,
                max_factor,
                relaxation,
                settle_speed,
                release_gap,
                rolling_radius,
                order,
                max_sweeps,
                cold_max_sweeps,
                check_interval,
                stall_sweeps,
                krylov,
                krylov_every,
                settle_steps,
                settle_max_steps,
                relax_max_steps,
                krylov_growth,
                touch,
                projection,
                projection_sweeps,
                closing,
                sleep_speed,
                wake,
                sleep_steps,
                preconditioner,
                cookie,
            } = *self;
            if cookie != CD_DEF_COOKIE {
                return Err(GbStatus::UninitializedDef);
            }
            let rolling_radius = match rolling_radius {
                0 => RollingRadius::Candidate,
                1 => RollingRadius::Reduced,
                2 => RollingRadius::Mean,
                3 => RollingRadius::Max,
                _ => return Err(GbStatus::InvalidEnum),
            };
            let order = match order {
                0 => SweepOrder::Forward,
                1 => SweepOrder::Alternating,
                2 => SweepOrder::Shuffled,
                _ => return Err(GbStatus::InvalidEnum),
            };
            let closing = match closing {
                0 => ClosingLaw::Frictionless,
                1 => ClosingLaw::Full,
                _ => return Err(GbStatus::InvalidEnum),
            };
            let preconditioner = match preconditioner {
                0 => Preconditioner::BlockJacobi,
                1 => Preconditioner::Tree,
                _ => return Err(GbStatus::InvalidEnum),
            };
            Ok(CdDef {
                diameter_m,
                gravity,
                dt,
                v_max,
                theta,
                density,
                mu_s,
                rolling_radius,
                alert_margin,
                push_out,
                touch,
                projection,
                closing,
                solver: SolverDef {
                    tolerance,
                    max_factor,
                    max_sweeps,
                    relaxation,
                    order,
                    check_interval,
                    stall_sweeps,
                    cold_max_sweeps,
                    krylov,
                    krylov_every,
                    krylov_growth,
                    preconditioner,
                    projection_sweeps,
                    sleep_steps,
                    sleep_speed,
                    wake,
                },
                settle: SettleDef {
                    speed: settle_speed,
                    steps: settle_steps,
                    max_steps: settle_max_steps,
                    relax_max_steps,
                    release_gap,
                },
            })
        }
    }

    // The conversions of results below destructure the kernel value exhaustively (no `..`),
    // so a field added to it does not compile until the C struct carries it or the
    // conversion says why not; the C struct literal is exhaustive by itself.
    impl From<StepStats> for GbStepStats {
        fn from(s: StepStats) -> Self {
            let StepStats {
                residual,
                residual_max,
                penetration_max,
                kinetic_energy,
                max_speed,
                sweeps,
                contacts,
                active,
                rolling,
                converged,
                stalled,
                clamped,
                // Not in the C struct (added to the kernel after the C ABI was fixed).
                krylov_iterations: _,
            } = s;
            GbStepStats {
                residual,
                residual_max,
                penetration_max,
                kinetic_energy,
                max_speed,
                sweeps,
                contacts,
                active,
                rolling,
                converged,
                stalled,
                clamped,
                reserved: 0,
            }
        }
    }

    impl From<RunSummary> for GbRunSummary {
        fn from(s: RunSummary) -> Self {
            let RunSummary {
                steps,
                sweeps_mean,
                residual_max,
                penetration_max,
                unconverged_steps,
                settle_cap_hits,
                sweeps,
                residual_contact_max,
                disks,
                contacts_max,
            } = s;
            GbRunSummary {
                steps,
                sweeps_mean,
                residual_max,
                penetration_max,
                unconverged_steps,
                settle_cap_hits,
                sweeps,
                residual_contact_max,
                disks,
                contacts_max,
            }
        }
    }

    impl From<RelaxSummary> for GbRelaxSummary {
        fn from(s: RelaxSummary) -> Self {
            let RelaxSummary {
                run,
                rho_before,
                rho_after,
                disp_max,
                disp_mean,
                settled,
                reserved: _,
            } = s;
            GbRelaxSummary {
                run: run.into(),
                rho_before,
                rho_after,
                disp_max,
                disp_mean,
                settled,
                reserved: 0,
            }
        }
    }

    impl From<CdCounters> for GbCdCounters {
        fn from(c: CdCounters) -> Self {
            let CdCounters {
                steps,
                sweeps,
                unconverged_steps,
                stalled_steps,
                speed_clamps,
                settle_cap_hits,
                released,
                capacity_refusals,
            } = c;
            GbCdCounters {
                steps,
                sweeps,
                unconverged_steps,
                stalled_steps,
                speed_clamps,
                settle_cap_hits,
                released,
                capacity_refusals,
            }
        }
    }

    impl From<Body> for GbBody {
        fn from(b: Body) -> Self {
            // `..`: the kernel's private Krylov scratch, the one field outside the crate's
            // reach (a new public field of Body is not caught here).
            let Body {
                vx,
                vy,
                w,
                angle,
                ux,
                uy,
                fixed,
                rest,
                ..
            } = b;
            GbBody {
                vx,
                vy,
                w,
                angle,
                ux,
                uy,
                fixed,
                rest,
            }
        }
    }

    impl From<ContactForce> for GbContactForce {
        fn from(c: ContactForce) -> Self {
            let ContactForce {
                nx,
                ny,
                normal,
                tangential,
                torque,
                mobilisation,
                i,
                j,
                case,
                image,
            } = c;
            GbContactForce {
                nx,
                ny,
                normal,
                tangential,
                torque,
                mobilisation,
                i,
                j,
                local_case: case,
                image,
            }
        }
    }

    pub(super) fn def_default() -> GbCdDef {
        GbCdDef::from_kernel(&CdDef::default())
    }

    /// Kernel definitions, layout and block headers of a CD bed.
    fn plan_for(
        bed_def: &GbBedDef,
        cd_def: &GbCdDef,
        disk_capacity: usize,
        contact_capacity: usize,
    ) -> Result<(BedDef, CdDef, CdLayout, Header, CdHeader), GbStatus> {
        let bdef = bed_def.to_kernel()?;
        let cdef = cd_def.to_kernel()?;
        let layout = CdLayout::for_def(&bdef, &cdef, disk_capacity, contact_capacity)?;
        let (h, c) = cd_plan(layout.bed.capacity, layout.bed.grid_words, layout.contacts)
            .ok_or(GbStatus::InvalidArgument)?;
        Ok((bdef, cdef, layout, h, c))
    }

    /// Maps a kernel error of a CD run: `CapacityExceeded` from a step means the contact
    /// capacity (the disk capacity is checked before any run starts).
    fn run_error(e: kernel::Error) -> GbStatus {
        match e {
            kernel::Error::CapacityExceeded => GbStatus::ContactCapacityExceeded,
            e => e.into(),
        }
    }

    pub(super) unsafe fn size(
        bed_def: *const GbBedDef,
        cd_def: *const GbCdDef,
        disk_capacity: usize,
        contact_capacity: usize,
        out_bytes: *mut usize,
    ) -> GbStatus {
        ptr::status((|| {
            // Safety: checked by `input`; readability is the caller's contract.
            let (bd, cd) = unsafe { (ptr::input(bed_def)?, ptr::input(cd_def)?) };
            let out = ptr::output(out_bytes)?;
            let (_, _, _, h, _) = plan_for(bd, cd, disk_capacity, contact_capacity)?;
            // Safety: non-NULL and aligned (checked); writable per the contract.
            unsafe { out.write(h.bytes) };
            Ok(())
        })())
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn init(
        mem: *mut c_void,
        len: usize,
        bed_def: *const GbBedDef,
        cd_def: *const GbCdDef,
        disk_capacity: usize,
        contact_capacity: usize,
        ca_disks: usize,
        out: *mut *mut GbCdBed,
    ) -> GbStatus {
        ptr::status((|| {
            if mem.is_null() {
                return Err(GbStatus::NullArgument);
            }
            // Safety: checked by `input`; readability is the caller's contract.
            let (bd, cd) = unsafe { (ptr::input(bed_def)?, ptr::input(cd_def)?) };
            let out = ptr::output(out)?;
            if !(mem as usize).is_multiple_of(BED_ALIGN) {
                return Err(GbStatus::Misaligned);
            }
            let (bdef, cdef, layout, mut h, c) = plan_for(bd, cd, disk_capacity, contact_capacity)?;
            if ca_disks > layout.bed.capacity - bdef.base_count() {
                return Err(GbStatus::CapacityExceeded);
            }
            if ca_disks > 0 && !cfg!(feature = "ca") {
                return Err(GbStatus::Unsupported);
            }
            if len < h.bytes {
                return Err(GbStatus::BufferTooSmall);
            }
            Span::of(mem, h.bytes).disjoint(out.cast_const(), 1)?;
            let bstate = BedState::new(&bdef, &layout.bed)?;
            let cstate = CdState::new(&bdef, &cdef, &layout)?;

            // Everything is validated; from here on the memory is written.
            let base = mem.cast::<u8>();
            let blk = mem.cast::<CdBlock>();
            // Safety: `mem` holds at least `h.bytes` writable bytes (contract and the check
            // above) and is aligned for every part (BED_ALIGN; offsets are multiples of the
            // alignments). All-zero bytes are valid `Disk`s and `u32`s; the bodies, contacts
            // and slots are written with their ZERO values, the states moved in with `write`.
            // The regions are disjoint and every pointer derives from `mem`.
            let done = unsafe {
                core::ptr::write_bytes(base, 0, h.bytes);
                core::ptr::addr_of_mut!((*blk).head).write(h);
                core::ptr::addr_of_mut!((*blk).state).write(bstate);
                core::ptr::addr_of_mut!((*blk).cd).write(c);
                core::ptr::addr_of_mut!((*blk).cd_state).write(cstate);
                let bodies = base.add(c.bodies_off).cast::<Body>();
                for k in 0..h.capacity {
                    bodies.add(k).write(Body::ZERO);
                }
                let contacts = base.add(c.contacts_off).cast::<CdContact>();
                let slots = base.add(c.slots_off).cast::<Slot>();
                for k in 0..c.contacts {
                    contacts.add(k).write(CdContact::ZERO);
                    slots.add(k).write(Slot::ZERO);
                }
                let bed = BedMut::init(
                    &mut *core::ptr::addr_of_mut!((*blk).state),
                    core::slice::from_raw_parts_mut(
                        base.add(h.disks_off).cast::<Disk>(),
                        h.capacity,
                    ),
                    core::slice::from_raw_parts_mut(base.add(h.next_off).cast::<u32>(), h.capacity),
                    core::slice::from_raw_parts_mut(
                        base.add(h.grid_off).cast::<u32>(),
                        h.grid_words,
                    ),
                    &bdef,
                    &layout.bed,
                );
                bed.and_then(|mut bed| {
                    #[cfg(feature = "ca")]
                    bed.deposit(ca_disks)?;
                    #[cfg(not(feature = "ca"))]
                    let _ = (&mut bed, ca_disks);
                    CdMut::init(
                        bed,
                        &mut *core::ptr::addr_of_mut!((*blk).cd_state),
                        core::slice::from_raw_parts_mut(bodies, h.capacity),
                        core::slice::from_raw_parts_mut(contacts, c.contacts),
                        core::slice::from_raw_parts_mut(slots, c.contacts),
                        &cdef,
                        &layout,
                    )
                    .map(|_| ())
                })
            };
            // Unreachable: everything was validated above. The magic stays 0.
            done?;
            h.magic = BED_MAGIC;
            // Safety: as above; `out` is aligned, writable and outside the block (checked).
            unsafe {
                core::ptr::addr_of_mut!((*blk).head.magic).write(h.magic);
                out.write(mem.cast::<GbCdBed>());
            }
            Ok(())
        })())
    }

    pub(super) unsafe fn deinit(bed: *mut GbCdBed) -> GbStatus {
        ptr::status((|| {
            // Safety: forwarded contract.
            unsafe { cd_header(bed) }?;
            // Safety: the header was checked: an aligned, live block the caller owns.
            unsafe { core::ptr::addr_of_mut!((*bed.cast::<CdBlock>()).head.magic).write(0) };
            Ok(())
        })())
    }

    pub(super) unsafe fn as_bed(bed: *const GbCdBed, out_bed: *mut *const GbBed) -> GbStatus {
        ptr::status((|| {
            let out = ptr::output(out_bed)?;
            // Safety: forwarded contract.
            let (_, span) = unsafe { view(bed) }?;
            span.disjoint(out.cast_const(), 1)?;
            // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
            unsafe { out.write(bed.cast::<GbBed>()) };
            Ok(())
        })())
    }

    pub(super) unsafe fn set_def(bed: *mut GbCdBed, def: *const GbCdDef) -> GbStatus {
        ptr::status((|| {
            // Safety: checked by `input`; readability is the caller's contract.
            let def = unsafe { ptr::input(def) }?;
            // Safety: forwarded contract.
            let (_, span) = unsafe { view(bed) }?;
            span.disjoint(def as *const GbCdDef, 1)?;
            let def = def.to_kernel()?;
            // Safety: forwarded contract; the shared view above is no longer used.
            let (mut b, _) = unsafe { view_mut(bed) }?;
            b.set_def(&def)?;
            Ok(())
        })())
    }

    pub(super) unsafe fn step(bed: *mut GbCdBed, out: *mut GbStepStats) -> GbStatus {
        ptr::status((|| {
            let out = ptr::output(out)?;
            // Safety: forwarded contract.
            let (mut b, span) = unsafe { view_mut(bed) }?;
            span.disjoint(out.cast_const(), 1)?;
            let s = b.step().map_err(run_error)?;
            // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
            unsafe { out.write(s.into()) };
            Ok(())
        })())
    }

    pub(super) unsafe fn deposit(bed: *mut GbCdBed, n: usize, out: *mut GbRunSummary) -> GbStatus {
        ptr::status((|| {
            let out = ptr::output(out)?;
            // Safety: forwarded contract.
            let (mut b, span) = unsafe { view_mut(bed) }?;
            span.disjoint(out.cast_const(), 1)?;
            let st = b.bed().state();
            if n > st.capacity() - st.len() {
                return Err(GbStatus::CapacityExceeded);
            }
            let s = b.deposit(n).map_err(run_error)?;
            // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
            unsafe { out.write(s.into()) };
            Ok(())
        })())
    }

    pub(super) unsafe fn release(bed: *mut GbCdBed, out_index: *mut usize) -> GbStatus {
        ptr::status((|| {
            let out = ptr::output(out_index)?;
            // Safety: forwarded contract.
            let (mut b, span) = unsafe { view_mut(bed) }?;
            span.disjoint(out.cast_const(), 1)?;
            let st = b.bed().state();
            if st.len() >= st.capacity() {
                return Err(GbStatus::CapacityExceeded);
            }
            // Cannot fail: a place is left (checked above), and a release takes no step.
            let k = b.release().map_err(GbStatus::from)?;
            // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
            unsafe { out.write(k) };
            Ok(())
        })())
    }

    pub(super) unsafe fn run_until_settled(
        bed: *mut GbCdBed,
        max_steps: u32,
        out: *mut GbRunSummary,
        out_settled: *mut u32,
    ) -> GbStatus {
        ptr::status((|| {
            let out = ptr::output(out)?;
            let settled = ptr::output(out_settled)?;
            // Safety: forwarded contract.
            let (mut b, span) = unsafe { view_mut(bed) }?;
            span.disjoint(out.cast_const(), 1)?;
            span.disjoint(settled.cast_const(), 1)?;
            let mut sum = RunSummary::default();
            let done = b
                .run_until_settled(max_steps, &mut sum)
                .map_err(run_error)?;
            // Safety: both non-NULL, aligned, outside the bed (checked), writable (contract).
            unsafe {
                out.write(sum.into());
                settled.write(u32::from(done));
            }
            Ok(())
        })())
    }

    pub(super) unsafe fn relax(
        bed: *mut GbCdBed,
        displacement: *mut f64,
        cap: usize,
        out: *mut GbRelaxSummary,
    ) -> GbStatus {
        ptr::status((|| {
            ptr::buffer(displacement, cap)?;
            let out = ptr::output(out)?;
            // Safety: forwarded contract.
            let (mut b, span) = unsafe { view_mut(bed) }?;
            span.disjoint(displacement.cast_const(), cap)?;
            span.disjoint(out.cast_const(), 1)?;
            let n = b.bed().state().len();
            if !displacement.is_null() && cap < n {
                return Err(GbStatus::BufferTooSmall);
            }
            let s = b.relax(&mut []).map_err(run_error)?;
            if !displacement.is_null() {
                // The kernel's formula (`CdMut::relax`), computed here so that the caller's
                // buffer is written only on success.
                for (k, body) in b.as_ref().bodies().iter().enumerate().take(n) {
                    let d = libm::sqrt(body.ux * body.ux + body.uy * body.uy);
                    // Safety: k < n <= cap; `displacement` is aligned and points to `cap`
                    // writable doubles outside the bed (checks and contract).
                    unsafe { displacement.add(k).write(d) };
                }
            }
            // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
            unsafe { out.write(s.into()) };
            Ok(())
        })())
    }

    /// Writes one value computed from a checked CD bed to `out`, after the common checks.
    ///
    /// # Safety
    /// As `gb_cd_state_hash`, with `out` a writable `T`.
    pub(super) unsafe fn read_one<T>(
        bed: *const GbCdBed,
        out: *mut T,
        f: impl FnOnce(&CdRef<'_>) -> Result<T, GbStatus>,
    ) -> GbStatus {
        ptr::status((|| {
            let out = ptr::output(out)?;
            // Safety: forwarded contract.
            let (b, span) = unsafe { view(bed) }?;
            span.disjoint(out.cast_const(), 1)?;
            let v = f(&b)?;
            // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
            unsafe { out.write(v) };
            Ok(())
        })())
    }

    pub(super) fn counters(b: &CdRef<'_>) -> Result<GbCdCounters, GbStatus> {
        Ok((*b.state().counters()).into())
    }

    pub(super) fn last_step(b: &CdRef<'_>) -> Result<GbStepStats, GbStatus> {
        Ok((*b.state().last_step()).into())
    }

    pub(super) fn info(b: &CdRef<'_>) -> Result<GbCdInfo, GbStatus> {
        let s = b.state();
        Ok(GbCdInfo {
            alert_distance: s.alert_distance(),
            mu_r: s.mu_r(),
            mass_mean: s.mass_mean(),
            contacts: s.contact_count() as u64,
            contact_capacity: s.contact_capacity() as u64,
            contacts_needed: s.contacts_needed() as u64,
            quiet_steps: s.quiet_steps(),
            reserved: 0,
        })
    }

    pub(super) fn state_hash(b: &CdRef<'_>) -> Result<u64, GbStatus> {
        Ok(b.state_hash())
    }

    pub(super) fn force_bearing(b: &CdRef<'_>, threshold: f64) -> Result<usize, GbStatus> {
        if threshold.is_nan() {
            return Err(GbStatus::NonFinite);
        }
        Ok(b.force_bearing(threshold))
    }

    /// Copies `count(b)` records made by `fill` into the caller's buffer `(out, cap)` and sets
    /// `*out_count`, with the buffer rules of `gb_bed_disks`.
    ///
    /// # Safety
    /// As `gb_cd_bodies`; `fill(b, out)` must write exactly `count(b)` values to `out`.
    pub(super) unsafe fn read_buffer<T>(
        bed: *const GbCdBed,
        out: *mut T,
        cap: usize,
        out_count: *mut usize,
        count: impl FnOnce(&CdRef<'_>) -> usize,
        fill: impl FnOnce(&CdRef<'_>, *mut T),
    ) -> GbStatus {
        ptr::status((|| {
            ptr::buffer(out, cap)?;
            let out_count = ptr::output(out_count)?;
            // Safety: forwarded contract.
            let (b, span) = unsafe { view(bed) }?;
            span.disjoint(out.cast_const(), cap)?;
            span.disjoint(out_count.cast_const(), 1)?;
            let n = count(&b);
            if !out.is_null() {
                if cap < n {
                    return Err(GbStatus::BufferTooSmall);
                }
                fill(&b, out);
            }
            // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
            unsafe { out_count.write(n) };
            Ok(())
        })())
    }

    pub(super) unsafe fn bodies(
        bed: *const GbCdBed,
        out: *mut GbBody,
        cap: usize,
        out_count: *mut usize,
    ) -> GbStatus {
        let fill = |b: &CdRef<'_>, out: *mut GbBody| {
            for (k, body) in b.bodies().iter().enumerate() {
                // Safety: k < count <= cap; aligned, writable, outside the bed (read_buffer).
                unsafe { out.add(k).write((*body).into()) };
            }
        };
        // Safety: forwarded contract; `fill` writes `count` bodies.
        unsafe { read_buffer(bed, out, cap, out_count, |b| b.bodies().len(), fill) }
    }

    pub(super) unsafe fn forces(
        bed: *const GbCdBed,
        out: *mut GbContactForce,
        cap: usize,
        out_count: *mut usize,
    ) -> GbStatus {
        let fill = |b: &CdRef<'_>, out: *mut GbContactForce| {
            let n = b.contacts().len();
            let mut k = 0usize;
            b.for_each_force(|f| {
                if k < n {
                    // Safety: k < count <= cap; aligned, writable, outside the bed.
                    unsafe { out.add(k).write(f.into()) };
                }
                k += 1;
            });
        };
        // Safety: forwarded contract; `fill` writes `count` forces.
        unsafe { read_buffer(bed, out, cap, out_count, |b| b.contacts().len(), fill) }
    }

    pub(super) unsafe fn net_forces(
        bed: *const GbCdBed,
        out: *mut GbNetForce,
        cap: usize,
        out_count: *mut usize,
    ) -> GbStatus {
        let fill = |b: &CdRef<'_>, out: *mut GbNetForce| {
            let n = b.bed().disks().len();
            // Safety: `out` points to at least n writable, aligned `GbNetForce`s outside the
            // bed (read_buffer), which have the layout of `[f64; 3]` (asserted above); zeroing
            // first makes them initialised before the slice is formed.
            let rows = unsafe {
                core::ptr::write_bytes(out, 0, n);
                core::slice::from_raw_parts_mut(out.cast::<[f64; 3]>(), n)
            };
            b.net_forces_into(rows);
        };
        // Safety: forwarded contract; `fill` writes `count` rows.
        unsafe { read_buffer(bed, out, cap, out_count, |b| b.bed().disks().len(), fill) }
    }
}

/// A CD definition with every field at its default (the paper's g = 100 m/s^2, dt = 0.003 s,
/// v_max = 0.3 m/s, no sliding, rolling radius r_i; solver tolerance 1e-6; `docs/cd.md`) and
/// the cookie set. In a build without the `cd` feature: all zeros (every use is refused).
#[unsafe(no_mangle)]
pub extern "C" fn gb_cd_def_default() -> GbCdDef {
    #[cfg(feature = "cd")]
    {
        imp::def_default()
    }
    #[cfg(not(feature = "cd"))]
    {
        GbCdDef {
            diameter_m: 0.0,
            gravity: 0.0,
            dt: 0.0,
            v_max: 0.0,
            theta: 0.0,
            density: 0.0,
            mu_s: 0.0,
            alert_margin: 0.0,
            push_out: 0.0,
            tolerance: 0.0,
            max_factor: 0.0,
            relaxation: 0.0,
            settle_speed: 0.0,
            release_gap: 0.0,
            rolling_radius: 0,
            order: 0,
            max_sweeps: 0,
            cold_max_sweeps: 0,
            check_interval: 0,
            stall_sweeps: 0,
            krylov: 0,
            krylov_every: 0,
            settle_steps: 0,
            settle_max_steps: 0,
            relax_max_steps: 0,
            krylov_growth: 0,
            touch: 0.0,
            projection: 0.0,
            projection_sweeps: 0,
            closing: 0,
            sleep_speed: 0.0,
            wake: 0.0,
            sleep_steps: 0,
            preconditioner: 0,
            cookie: 0,
        }
    }
}

/// Alignment, in bytes, of the memory given to `gb_cd_init()`: the same as `gb_bed_align()`
/// (8 on x86_64 and Cortex-M).
#[unsafe(no_mangle)]
pub extern "C" fn gb_cd_align() -> usize {
    crate::bed::gb_bed_align()
}

/// Exact number of bytes a CD bed made from `bed_def` and `cd_def`, with room for
/// `disk_capacity` disks (base included, as in `gb_bed_size`) and `contact_capacity` contacts,
/// needs; a multiple of `gb_cd_align()`. Everything lives in these bytes: the bed, the bodies,
/// the contact list with its warm-start impulses and the solver's scratch.
///
/// A bed of N disks has at most about 3 N contacts within the alert distance (rarely above
/// 2.5 N); `3 * disk_capacity + 64` is a safe contact capacity.
///
/// Fails with the kernel's validation of both definitions (`GB_STATUS_NON_FINITE`,
/// `GB_STATUS_INVALID_ARGUMENT`, ...; `docs/cd.md` section 2), `GB_STATUS_UNINITIALIZED_DEF`,
/// `GB_STATUS_INVALID_ENUM`, and `GB_STATUS_INVALID_ARGUMENT` when `disk_capacity` is below the
/// base count or above 2^32 - 2, `contact_capacity` above 2^31 - 1, or the size does not fit in
/// `size_t`.
///
/// # Safety
/// `bed_def` and `cd_def` must be NULL or point to readable definitions; `out_bytes` must be
/// NULL or point to a writable `size_t`. Calling with NULL is fine. `*out_bytes` is written
/// only on success.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_size(
    bed_def: *const crate::def::GbBedDef,
    cd_def: *const GbCdDef,
    disk_capacity: usize,
    contact_capacity: usize,
    out_bytes: *mut usize,
) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::size(bed_def, cd_def, disk_capacity, contact_capacity, out_bytes) };
        bed_def, cd_def, disk_capacity, contact_capacity, out_bytes)
}

/// Places a new CD bed in the caller's memory `[mem, mem + len)` and returns it in `*out`:
/// the bed of `bed_def` (base row laid), then `ca_disks` disks deposited by the critical-angle
/// model (0 for none; a CA packing to relax with `gb_cd_relax`), then every disk a body at
/// rest (base disks fixed).
///
/// `mem` must be aligned to `gb_cd_align()` (`GB_STATUS_MISALIGNED`) and `len` at least
/// `gb_cd_size(bed_def, cd_def, disk_capacity, contact_capacity)`
/// (`GB_STATUS_BUFFER_TOO_SMALL`). `ca_disks` above the free places gives
/// `GB_STATUS_CAPACITY_EXCEEDED` (`GB_STATUS_UNSUPPORTED` in a build without the `ca`
/// feature, for `ca_disks > 0`). As `gb_bed_init`: `*out == mem`, exactly `gb_cd_size()` bytes
/// used, nothing kept or allocated, and on failure nothing written (a bed already in `mem`
/// stays intact).
///
/// # Safety
/// As `gb_bed_init`, with `cd_def` NULL or a readable `GbCdDef`, and `out` NULL or a writable
/// `GbCdBed*` outside `mem`.
#[allow(clippy::too_many_arguments)]
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_init(
    mem: *mut c_void,
    len: usize,
    bed_def: *const crate::def::GbBedDef,
    cd_def: *const GbCdDef,
    disk_capacity: usize,
    contact_capacity: usize,
    ca_disks: usize,
    out: *mut *mut GbCdBed,
) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe {
        imp::init(mem, len, bed_def, cd_def, disk_capacity, contact_capacity, ca_disks, out)
    }; mem, len, bed_def, cd_def, disk_capacity, contact_capacity, ca_disks, out)
}

/// Marks the CD bed as released (its magic is cleared; later calls with it return
/// `GB_STATUS_NOT_INITIALIZED`). Nothing is freed. Optional.
///
/// # Safety
/// `bed` must be NULL or a pointer into memory the caller owns (see `gb_cd_step`).
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_deinit(bed: *mut GbCdBed) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::deinit(bed) }; bed)
}

/// The CD bed as a `const GbBed *`, for the critical-angle readers: `gb_bed_len`,
/// `gb_bed_disks`, `gb_bed_measure`, `gb_bed_contacts`, `gb_bed_angle_histogram`,
/// `gb_bed_state_hash` (the bed part only; `gb_cd_state_hash` covers everything), ... The
/// pointer is `bed` itself. `gb_bed_deposit` and the snapshot functions refuse it
/// (`GB_STATUS_WRONG_KIND`).
///
/// # Safety
/// As `gb_cd_state_hash`, with `out_bed` a writable `const GbBed *` outside the bed.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_as_bed(bed: *const GbCdBed, out_bed: *mut *const GbBed) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::as_bed(bed, out_bed) }; bed, out_bed)
}

/// Replaces the bed's CD definition (validated against its bed definition; on error nothing
/// changes). Bodies, contacts, warm start and counters are kept, so the tolerance, the step
/// caps or the solver options can change between runs on one bed. A definition that changes
/// the weight impulse m̄ g Δt of a mean disk (density, gravity, Δt, diameter) multiplies the
/// warm-start impulses by the ratio of the new to the old one, so they keep their loads in
/// weights (fuzz finding F23); otherwise no bit of the state changes.
///
/// # Safety
/// As `gb_cd_step`, with `def` NULL or a readable `GbCdDef` outside the bed.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_set_def(bed: *mut GbCdBed, def: *const GbCdDef) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::set_def(bed, def) }; bed, def)
}

/// Advances the bed by one Moreau-Jean time step (`docs/cd.md`, section 3) and writes what it
/// did to `*out`. With more contacts than the contact capacity it returns
/// `GB_STATUS_CONTACT_CAPACITY_EXCEEDED` and the bed is unchanged (`gb_cd_info` reports the
/// contacts needed; `gb_cd_counters` counts the refusal, outside the state hash).
///
/// # Safety
/// `bed` must be NULL or a `GbCdBed*` from `gb_cd_init()` whose memory the caller still owns
/// (as for `gb_bed_deposit`); `out` must be NULL or point to a writable `GbStepStats` outside
/// the bed. No other call may use the same bed at the same time.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_step(bed: *mut GbCdBed, out: *mut GbStepStats) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::step(bed, out) }; bed, out)
}

/// CD deposition of `n` disks (the paper's Sec. IV.A; `docs/cd.md`, section 6): the disks of
/// the bed's drop sequence, released one at a time at rest just above the bed, each after the
/// bed has settled or the per-disk step cap was reached. Writes the run's summary to `*out`.
///
/// With fewer than `n` places left it returns `GB_STATUS_CAPACITY_EXCEEDED` and the bed is
/// unchanged. **The one partial failure**: when a step of the run needs more contacts than the
/// contact capacity, the run stops with `GB_STATUS_CONTACT_CAPACITY_EXCEEDED` at that step;
/// the disks released and the steps applied before it stay (the bed is consistent, and
/// `gb_cd_counters` says how far it got), the refused step is not applied, `*out` is not
/// written. A caller that needs all-or-nothing copies the bed's `gb_cd_size()` bytes first
/// (a bed is plain data) and copies them back on failure.
///
/// # Safety
/// As `gb_cd_step`, with `out` a writable `GbRunSummary`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_deposit(
    bed: *mut GbCdBed,
    n: usize,
    out: *mut GbRunSummary,
) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::deposit(bed, n, out) }; bed, n, out)
}

/// Releases the next disk of the bed's drop sequence at rest just above the bed, as
/// `gb_cd_deposit` does for each of its disks (`docs/cd.md`, section 6), takes no step, and
/// writes the disk's index to `*out_index`. With `gb_cd_run_until_settled` it lets a C driver
/// stop a CD deposition while a disk falls (to save a snapshot, say) and go on later: for each
/// disk, `gb_cd_release` then `gb_cd_run_until_settled` with the settle cap of the definition
/// (`GbCdDef::settle_max_steps`), in one call or in chunks whose steps add up to it, gives the
/// very bits of `gb_cd_deposit(bed, 1, ...)`, except that only `gb_cd_deposit` counts a disk
/// that reached the cap in `GbCdCounters::settle_cap_hits` (which the state hash covers).
///
/// With no disk place left it returns `GB_STATUS_CAPACITY_EXCEEDED` and the bed is unchanged.
///
/// # Safety
/// As `gb_cd_step`, with `out_index` a writable `size_t` outside the bed.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_release(bed: *mut GbCdBed, out_index: *mut usize) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::release(bed, out_index) }; bed, out_index)
}

/// Steps the bed until it has settled (every mobile disk below the settle speed for
/// `settle_steps` consecutive steps, counted across calls: `GbCdInfo::quiet_steps`) or
/// `max_steps` steps were taken; writes the steps' summary to `*out` (`disks` 0) and 1 to
/// `*out_settled` if the last step completed the quiet count, else 0 (always 0 for
/// `max_steps == 0`, which takes no step). Calls compose: `(a)` then `(b)` steps exactly as
/// `(a + b)` when the first did not settle. The second half of one disk of `gb_cd_deposit`
/// (see `gb_cd_release`).
///
/// A step that needs more contacts than the contact capacity stops the run with
/// `GB_STATUS_CONTACT_CAPACITY_EXCEEDED`, as in `gb_cd_deposit`: the steps before stay, the
/// refused one is not applied, no output is written.
///
/// # Safety
/// As `gb_cd_step`, with `out` a writable `GbRunSummary` and `out_settled` a writable
/// `uint32_t`, both outside the bed.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_run_until_settled(
    bed: *mut GbCdBed,
    max_steps: u32,
    out: *mut GbRunSummary,
    out_settled: *mut u32,
) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::run_until_settled(bed, max_steps, out, out_settled) };
        bed, max_steps, out, out_settled)
}

/// Relaxes the bed as it is (the paper's relaxation of a CA packing; `docs/cd.md`, section 6):
/// every velocity and displacement set to zero, then steps until settled (at most
/// `relax_max_steps`). Writes the summary to `*out` and, unless `displacement` is NULL (with
/// `cap == 0`), the displacement magnitude of every disk, in diameters, to
/// `displacement[0..gb_bed_len)` (`cap` below the disk count: `GB_STATUS_BUFFER_TOO_SMALL`,
/// nothing done).
///
/// A step that needs more contacts than the contact capacity stops the run with
/// `GB_STATUS_CONTACT_CAPACITY_EXCEEDED`, as in `gb_cd_deposit`: the motion reset and the steps
/// before stay, no output is written.
///
/// # Safety
/// As `gb_cd_step`; `displacement` must be NULL (with `cap == 0`) or point to `cap` writable
/// doubles outside the bed; `out` must point to a writable `GbRelaxSummary` outside the bed.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_relax(
    bed: *mut GbCdBed,
    displacement: *mut f64,
    cap: usize,
    out: *mut GbRelaxSummary,
) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::relax(bed, displacement, cap, out) }; bed, displacement, cap, out)
}

/// The bed's CD counters (cumulative).
///
/// # Safety
/// As `gb_cd_state_hash`, with `out` a writable `GbCdCounters`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_counters(bed: *const GbCdBed, out: *mut GbCdCounters) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::read_one(bed, out, imp::counters) }; bed, out)
}

/// Statistics of the last step applied (all zeros before the first).
///
/// # Safety
/// As `gb_cd_state_hash`, with `out` a writable `GbStepStats`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_last_step(bed: *const GbCdBed, out: *mut GbStepStats) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::read_one(bed, out, imp::last_step) }; bed, out)
}

/// Alert distance, mu_r, force unit and contact bookkeeping of the bed.
///
/// # Safety
/// As `gb_cd_state_hash`, with `out` a writable `GbCdInfo`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_info(bed: *const GbCdBed, out: *mut GbCdInfo) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::read_one(bed, out, imp::info) }; bed, out)
}

/// The kernel's 64-bit FNV-1a hash of the whole CD bed (`CdRef::state_hash`: the bed's hash,
/// every body, every contact with its impulses, the counters and the sweep stream). Equal
/// hashes mean bit-identical CD beds; the C, C++, Fortran and Rust drivers compare it.
///
/// # Safety
/// `bed` must be NULL or a `GbCdBed*` from `gb_cd_init()` whose memory the caller still owns
/// (readers may run at the same time as other readers, not with `gb_cd_step`, `gb_cd_deposit`,
/// `gb_cd_relax` or `gb_cd_set_def`); `out_hash` must be NULL or point to a writable `uint64_t`
/// outside the bed. `*out_hash` is written only on success.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_state_hash(bed: *const GbCdBed, out_hash: *mut u64) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::read_one(bed, out_hash, imp::state_hash) }; bed, out_hash)
}

/// Number of contacts of the last step whose normal force exceeds `threshold` (units of the
/// mean disk weight m g; e.g. 1e-6). NaN gives `GB_STATUS_NON_FINITE`.
///
/// # Safety
/// As `gb_cd_state_hash`, with `out_count` a writable `size_t`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_force_bearing(
    bed: *const GbCdBed,
    threshold: f64,
    out_count: *mut usize,
) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::read_one(bed, out_count, |b| imp::force_bearing(b, threshold)) };
        bed, threshold, out_count)
}

/// Copies the motion state of every disk (same indices as `gb_bed_disks`) into
/// `out[0..count)` and sets `*out_count = count`. Buffer rules as `gb_bed_disks`: `out = NULL`
/// with `cap = 0` only counts; `cap < count` gives `GB_STATUS_BUFFER_TOO_SMALL`, nothing written.
///
/// # Safety
/// As `gb_cd_state_hash`; `out` must be NULL (with `cap == 0`) or point to `cap` writable
/// `GbBody`s outside the bed; `out_count` must point to a writable `size_t`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_bodies(
    bed: *const GbCdBed,
    out: *mut GbBody,
    cap: usize,
    out_count: *mut usize,
) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::bodies(bed, out, cap, out_count) }; bed, out, cap, out_count)
}

/// Copies the contact forces of the last step (the contact list order: by higher disk index,
/// then lower index or wall code, then image) into `out[0..count)` and sets
/// `*out_count = count`. Buffer rules as `gb_cd_bodies`.
///
/// # Safety
/// As `gb_cd_bodies`, with `GbContactForce`s.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_forces(
    bed: *const GbCdBed,
    out: *mut GbContactForce,
    cap: usize,
    out_count: *mut usize,
) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::forces(bed, out, cap, out_count) }; bed, out, cap, out_count)
}

/// Net force and torque of every disk from the last step's impulses plus its weight into
/// `out[0..count)`, count = `gb_bed_len`; `*out_count = count`. Buffer rules as `gb_cd_bodies`.
///
/// # Safety
/// As `gb_cd_bodies`, with `GbNetForce`s.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_cd_net_forces(
    bed: *const GbCdBed,
    out: *mut GbNetForce,
    cap: usize,
    out_count: *mut usize,
) -> GbStatus {
    // Safety: forwarded contract.
    gated!(unsafe { imp::net_forces(bed, out, cap, out_count) }; bed, out, cap, out_count)
}
