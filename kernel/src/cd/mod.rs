// SPDX-License-Identifier: MIT OR Apache-2.0
//! Contact dynamics (CD) with rolling friction: the paper's dynamic counterpart of the
//! critical-angle model (Bratberg, Radjai & Hansen, Sec. II.B–II.C and IV).
//!
//! - Moreau–Jean θ-scheme (default θ = 1/2), velocity barrier v_max on the start-of-step
//!   velocities, gravity g, zero restitution ([`step`](CdMut::step));
//! - per contact: Signorini at velocity level with the IQS gap term g/Δt for an open contact
//!   (clamped push-out for an overlap), no sliding (mu_s = ∞, or finite Coulomb), set-valued
//!   rolling friction |M| <= mu_r r_i N with mu_r = tan theta_c (paper eq. 3), solved exactly in
//!   closed form ([`local`]);
//! - non-linear Gauss–Seidel over the contacts, matrix-free, warm-started from the previous
//!   step's impulses, accelerated by conjugate gradients on the sticking set, stopped on the
//!   relative natural-map residual plus a per-contact maximum, with a stall guard;
//! - the two protocols of the paper: CD deposition ([`CdMut::deposit`]) and relaxation of a
//!   CA packing ([`CdMut::relax`]);
//! - readers of the contact forces ([`CdRef::for_each_force`], [`CdRef::net_forces_into`]).
//!
//! Storage is caller-owned ([`CdLayout`] gives the sizes; [`CdMut`]/[`CdRef`] are the views)
//! or owned with the capacities in the type ([`CdBed`]). The method, every parameter and the
//! formulas are in `docs/cd.md`.
//!
//! Options considered and rejected, with reasons (details in `docs/cd.md`): a row-wise PGS
//! (52 sweeps per stuck contact against 1 for the exact 3×3 block, design note §6.4); a stored
//! Delassus matrix (LMGC90 "Stored_Delassus_Loops": more memory, no gain at a handful of
//! contacts per disk); regularised rolling (the paper's point is the set-valued law);
//! hash-map contact matching (order not deterministic; the sorted list merges linearly);
//! over-relaxation ω > 1 (10× faster on one slowly converging step, unstable on the whole
//! deposition: overlaps of a diameter); conjugate gradients including the gap terms
//! (inconsistent on hyperstatic loops, diverged).

pub mod def;
pub mod forces;
pub mod local;
pub mod protocol;
#[cfg(feature = "snapshot")]
pub mod snapshot;
pub mod state;
mod step;

pub use def::{
    CdDef, ClosingLaw, Preconditioner, RollingRadius, SET_SPEED_MAX, SettleDef, SolverDef,
    SweepOrder,
};
pub use forces::ContactForce;
pub use protocol::{RelaxSummary, RunSummary};
pub use state::{
    Body, CdBed, CdContact, CdCounters, CdLayout, CdMut, CdRef, CdState, FLOOR, Slot, StepStats,
    WALL_LEFT, WALL_RIGHT,
};
pub use step::{OVERLAP_SWEEPS_PER_CLOSING, SHOCK_SWEEPS_PER_CLOSING};
