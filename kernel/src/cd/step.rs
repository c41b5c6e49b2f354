// SPDX-License-Identifier: MIT OR Apache-2.0
//! One Moreau–Jean time step with non-linear Gauss–Seidel contact resolution
//! (design note §10, in this order):
//!
//! 1. **Detection** (read-only, so a refused step leaves the bed untouched): for every disk
//!    `i`, the grid (built on X_k) is queried in a box of half-side
//!    `r_i + r_max + alert + 2 (1 - θ) h v_max` around X_k; each pair with `j < i` is measured
//!    on the predicted configuration X_k + (1 - θ) h V_k (V_k capped by the barrier) and kept if
//!    its gap is at most the alert distance. The list comes out sorted by
//!    (i, j, image); each contact takes its impulse from the previous step's list by a linear
//!    merge on that key (warm start; a new contact starts at 0).
//! 2. **Commit and free velocities**: velocity barrier |V_k| <= v_max on the start-of-step
//!    translational velocity (LMGC90 `partial_damping`, design note §8.5), positions moved to
//!    the predicted configuration, V_free = V_k + h g.
//! 3. **Warm start**: V = V_free + M⁻¹ Σ Hᵀ P_prev.
//! 4. **Sweeps**: per contact, q = u - W P_old + (gap term, 0, 0) (LMGC90 IQS for an open
//!    contact, clamped push-out for an overlap, none within the touch dead zone), exact local
//!    solve (`local.rs`), V += M⁻¹ Hᵀ ΔP (matrix-free, LMGC90 "Exchange_Local_Global"). Every
//!    `check_interval` sweeps the natural-map residual of each contact is evaluated at the
//!    iterate the contact sees before its update; the step stops when E <= tol and
//!    max_a e_a <= max_factor tol g h, on a stall (then with the best checked iterate), or at the
//!    sweep cap. After `krylov_every` sweeps, and then at intervals growing by `krylov_growth`,
//!    a conjugate-gradient correction on the sticking set (`krylov`) removes the slow, smooth
//!    error that Gauss–Seidel leaves in welded networks; a correction after which no check
//!    beats the criterion before it is rejected, and two rejections end the corrections for
//!    the step (`KRYLOV_STRIKES`).
//! 5. **Positions**: X_{k+1} = X_pred + θ h V_{k+1} (and the same for the rotation angle and the
//!    displacement accumulators), x wrapped into [0, width), grid rebuilt, contacts stored.

use super::def::ClosingLaw;
use super::local::{Block, Case, Law, residual2, solve_prepared};
use super::state::{
    CdContact, CdMut, FLOOR, RepeatHint, Slot, StepStats, WALL_LEFT, WALL_RIGHT, WORK,
};
use crate::def::{Bottom, Lateral};
use crate::error::Error;
use crate::geometry::{wrap, wrap_pos};
use crate::grid::{Aabb, GridMut, GridRef};
use glam::DVec2;

/// Overlap-only sweeps of the position projection allowed per closing sweep
/// (`SolverDef::projection_sweeps`). Removing an overlap shared between masses that differ
/// 100–1000 times (size ratios 1:10–1:30, a disk 1000 times heavier than its supports) needs
/// 50–200 Gauss–Seidel sweeps; with as many overlap-only sweeps as closing ones (20) such beds
/// kept overlaps of 4e-4 d (`docs/stability.md` finding 2). Raising the closing sweeps to 200
/// instead made ordinary depositions 3–11 times slower (more gaps closed exactly, hence more
/// conjugate-gradient work: `docs/performance-cd.md`), so only the overlap sweeps get the
/// larger budget. The projection stops after the first sweep that moves nothing.
pub const OVERLAP_SWEEPS_PER_CLOSING: u64 = 10;

/// Shock-propagation sweeps of the position projection allowed per closing sweep, run only
/// when the mass-weighted overlap sweeps have not settled. Each removes the overlap of every
/// stacked pair (normal more than 30° from the horizontal) by moving its upper disk alone (its
/// support acts as fixed: the shock propagation
/// of Guendelman, Bridson and Fedkiw, *Nonconvex rigid bodies with stacking*, SIGGRAPH 2003,
/// used here on positions only), so a stack settles in as many sweeps as it has levels
/// whatever its mass ratios. Mass-weighted sweeps contract by about 1 − m_light/m_heavy per
/// pair of sweeps: a disk 1000 times heavier than its supports kept an overlap of 3e-4 d after
/// 200 of them (`docs/stability.md`, `heavy1000`). The phase runs only if the last weighted
/// sweep still met an overlap of a stacked pair whose upper disk is the heavier (moved or cut
/// to the travel budget), so steps whose weighted
/// sweeps settle, and beds of equal disks, are unchanged bit for bit: run on every unsettled
/// step, it made the relaxation of a monodisperse 1000-disk CA bed take 27 times as many
/// steps (`docs/stability.md`, finding 16).
pub const SHOCK_SWEEPS_PER_CLOSING: u64 = 10;

/// In the shock-propagation sweeps, a pair is stacked (the upper disk takes the whole overlap)
/// when its normal is more than 30° from the horizontal, |n_y| > 1/2; pairs side by side share
/// the overlap by mass as before. Without this a tight periodic row of equal disks (a full
/// row of a hexagonal packing, whose contacts are horizontal) passed its overlap round the
/// row sweep after sweep.
const SHOCK_LEVEL_NY: f64 = 0.5;

/// `Slot::kmask` bit of a tree contact under [`Preconditioner::Tree`](super::Preconditioner::Tree).
pub(crate) const TREE: u32 = 0b1000;
/// Under [`Preconditioner::Tree`](super::Preconditioner::Tree), the largest ratio of fully
/// active contacts to tree contacts at which a Krylov correction uses the tree; above it the
/// active set is too far from isostatic (see `tree_build`) and the correction takes the
/// block-Jacobi preconditioner.
#[cfg(feature = "tree")]
pub(crate) const TREE_REDUNDANCY_MAX: f64 = 1.1;

/// How far below the convergence criterion a Krylov correction aims: it stops when its
/// preconditioned residual has fallen by `KRYLOV_MARGIN · c` (c = the criterion of the last
/// check, converged at c <= 1), at most by 1e-4.
const KRYLOV_MARGIN: f64 = 16.0;

/// Safeguard of the Krylov corrections: a correction is rejected when no check between it and
/// the next correction slot falls below the criterion of the check before it; that slot is
/// then left to the sweeps, and after this many rejections in one step the corrections stop
/// for the rest of it (docs/stability.md finding 21). With 1 instead of 2, depositions of 300
/// disks at θc = 60–85° took about 10 % more CPU (20 runs each).
const KRYLOV_STRIKES: u32 = 2;

/// Static cold start: two supports share a disk's load by their normal impulses only when
/// their normals are at least 30° apart (|n1 × n2| >= sin 30°); closer normals would need
/// impulses up to |F| / |n1 × n2| each, an estimate worse than none (docs/cd.md §5).
const STATIC_DET_MIN: f64 = 0.5;

/// Static cold start: a disk counts as held by the estimate when its speed and |ω| r are at
/// most this many g Δt (round-off of loads of up to ~10⁹ disk weights; the solver tolerance is
/// 1e-6 g Δt per contact by default).
const STATIC_REST: f64 = 1e-7;

/// Velocity barrier (paper Sec. II.C): the translational velocity scaled down to speed `vmax`
/// if it is faster, direction kept.
#[inline]
pub(crate) fn cap(vx: f64, vy: f64, vmax: f64) -> (f64, f64) {
    let s2 = vx * vx + vy * vy;
    if s2 > vmax * vmax {
        let f = vmax / libm::sqrt(s2);
        (vx * f, vy * f)
    } else {
        (vx, vy)
    }
}

/// `x` clamped to [-b, b] (`b >= 0`, possibly ∞); NaN passes through (never panics, unlike
/// `f64::clamp`).
#[inline(always)]
fn clamp_sym(x: f64, b: f64) -> f64 {
    if x > b {
        b
    } else if x < -b {
        -b
    } else {
        x
    }
}

/// How a solve ended.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Solved {
    Converged,
    MaxSweeps,
    Stalled,
}

/// Sums a check sweep accumulates.
#[derive(Clone, Copy, Default)]
struct Check {
    /// Sum of the squared per-contact residuals.
    e2: f64,
    /// Largest squared per-contact residual.
    e_max2: f64,
    dp2: f64,
}

/// Contact law of a contact with antagonist `b`: walls are frictionless (a wall is never a
/// support, as in the CA model), the floor stops a disk (no rolling, no sliding, as in the
/// CA model), disk–disk contacts have |M| <= mu_r rho P_n (paper eq. 3) and mu_s.
#[inline]
pub(crate) fn law_for(
    cd: &super::def::CdDef,
    u: &super::def::Units,
    b: u32,
    ra: f64,
    rb: f64,
) -> Law {
    match b {
        WALL_LEFT | WALL_RIGHT => Law {
            k_roll: 0.0,
            mu_s: 0.0,
        },
        FLOOR => Law {
            k_roll: f64::INFINITY,
            mu_s: f64::INFINITY,
        },
        _ => {
            use super::def::RollingRadius::*;
            let rho = match cd.rolling_radius {
                Candidate => ra,
                Reduced => ra * rb / (ra + rb),
                Mean => 0.5 * (ra + rb),
                Max => ra.max(rb),
            };
            Law {
                k_roll: u.mu_r * rho,
                mu_s: cd.mu_s,
            }
        }
    }
}

/// Law of a closing contact under [`ClosingLaw::Frictionless`]: normal only.
const CLOSING_FRICTIONLESS: Law = Law {
    k_roll: 0.0,
    mu_s: 0.0,
};

/// Gap term of q_n: an open contact may close within the step, not beyond (LMGC90 IQS); an
/// overlap is pushed out within the step, at most at the push-out speed; a touching contact
/// (|g| <= touch (r_a + r_b), `CdDef::touch`) has none. Without this dead zone every resting
/// contact would carry a round-off target g/h of either sign, which makes the sticking
/// subproblem of a hyperstatic bed inconsistent (see `krylov`).
#[inline]
pub(crate) fn qgap_for(u: &super::def::Units, gap: f64, rr: f64) -> f64 {
    if gap.abs() <= u.touch * rr {
        0.0
    } else if gap > 0.0 {
        gap / u.h
    } else {
        (gap / u.h).max(-u.push)
    }
}

/// Inverse mass and inertia of a uniform disk: m = density π r², I = m r²/2.
#[inline]
pub(crate) fn inv_mass(density: f64, r: f64) -> (f64, f64) {
    let im = 1.0 / (density * core::f64::consts::PI * r * r);
    (im, 2.0 * im / (r * r))
}

impl<'a> CdMut<'a> {
    /// Advances the bed by one time step. On `Err(CapacityExceeded)` (more contacts within the
    /// alert distance than the contact capacity; see `CdState::contacts_needed`) nothing is
    /// changed. With the feature `validate`, `validate::check_cd` runs after the step and an
    /// `Err(Invariant(..))` names what broke (the step is applied).
    pub fn step(&mut self) -> Result<StepStats, Error> {
        self.sync_bodies();
        let len = self.bed.st.len() as u32;
        let asleep = self.all_asleep();
        if asleep && self.st.repeat.0 == len + 1 {
            // Every mobile disk has slept since the last step, which changed nothing: this
            // one would repeat it bit for bit (`RepeatHint`), so only the counters advance.
            let stats = self.st.last;
            self.count(&stats);
            #[cfg(feature = "validate")]
            crate::validate::check_cd(&self.as_ref())?;
            return Ok(stats);
        }
        let (n, nf) = match self.detect() {
            Ok(n) => n,
            Err(needed) => {
                self.st.contacts_needed = needed as u32;
                self.st.counters.capacity_refusals += 1;
                return Err(Error::CapacityExceeded);
            }
        };
        // Sleeping: the `nf` frozen contacts (both bodies fixed or asleep) leave the slots; the
        // solve runs on the first `na`.
        let nf = if cfg!(feature = "sleep") { nf } else { 0 };
        let na = n - nf;
        if nf > 0 {
            self.freeze(n, nf);
        }
        self.predict();
        let free2 = self.free_scale(na);
        let cold = self.warm_start(na) == 0;
        if cold {
            self.static_start(na);
        }
        let (sweeps, outcome, res, res_max, kry) = self.solve(na, free2, cold);
        let mut stats = self.finish(n, na, sweeps, outcome, res, res_max);
        stats.krylov_iterations = kry;
        self.st.last = stats;
        self.st.repeat = RepeatHint(if asleep && self.all_asleep() {
            len + 1
        } else {
            0
        });
        // Validation mode: every invariant after every step (the step stays applied).
        #[cfg(feature = "validate")]
        crate::validate::check_cd(&self.as_ref())?;
        Ok(stats)
    }

    /// Builds the contact list in the slots; returns (contacts, frozen contacts), or
    /// `Err(needed)` if they do not fit.
    fn detect(&mut self) -> Result<(usize, usize), usize> {
        let u = self.st.u;
        let cd = self.st.def;
        let bst = &*self.bed.st;
        let def = bst.def;
        let len = bst.len();
        let nb = bst.base_count();
        let disks = &self.bed.disks[..len];
        let grid = GridRef {
            dims: bst.dims,
            words: self.bed.grid,
            next: self.bed.next,
        };
        let bodies = &*self.bodies;
        let prev = &self.contacts[..self.st.n_contacts as usize];
        let slots = &mut *self.slots;
        let cap_n = (self.st.contact_capacity as usize).min(slots.len());
        let c = (1.0 - u.theta) * u.h;
        let rmax = def.max_radius();
        let disp = c * u.vmax;
        let width = def.width;
        let periodic = bst.dims.periodic;
        let walls = def.lateral == Lateral::Walls;
        let floor = def.bottom == Bottom::Floor;
        let ss = sleep_steps(&cd);
        let mut k = 0usize;
        let mut nf = 0usize;
        let mut cursor = 0usize;
        let predicted = |idx: usize, x: f64, y: f64| -> DVec2 {
            let b = &bodies[idx];
            if b.fixed != 0 {
                DVec2::new(x, y)
            } else {
                let (vx, vy) = cap(b.vx, b.vy, u.vmax);
                DVec2::new(x + c * vx, y + c * vy)
            }
        };
        for i in nb..len {
            let seg0 = k;
            let di = disks[i];
            let fixed_i = bodies[i].fixed != 0;
            let sleep_i = bodies[i].is_asleep(ss);
            let pi = predicted(i, di.x, di.y);
            let xi = DVec2::new(di.x, di.y);
            let reach = di.r + rmax + u.alert + 2.0 * disp;
            grid.for_each_image(
                disks,
                xi,
                Aabb::around(xi.x, xi.y, reach),
                reach,
                |cj, rj, j| {
                    let j = j as usize;
                    if j >= i {
                        return;
                    }
                    let fixed_j = bodies[j].fixed != 0;
                    if fixed_i && fixed_j {
                        return;
                    }
                    let sleep_j = bodies[j].is_asleep(ss);
                    let pj = predicted(j, cj.x, cj.y);
                    let d = pi - pj;
                    let dist = d.length();
                    let gap = dist - di.r - rj;
                    if gap > u.alert {
                        return;
                    }
                    if k < cap_n {
                        let dj = disks[j];
                        let nearest = !periodic || cj.x == di.x + wrap(dj.x - di.x, width);
                        let key_s = if nearest {
                            0
                        } else if cj.x > di.x {
                            1
                        } else {
                            -1
                        };
                        let off = cj.x - dj.x;
                        let n = if dist > 1e-12 * (di.r + rj) {
                            d / dist
                        } else {
                            DVec2::Y
                        };
                        let s = &mut slots[k];
                        s.key_lo = j as u32;
                        s.key_s = key_s;
                        s.gap = gap;
                        s.frozen = ((fixed_i || sleep_i) && (fixed_j || sleep_j)) as u32;
                        if !fixed_i {
                            // Candidate i (mobile), antagonist j; j's image sits at x_j + off.
                            s.a = i as u32;
                            s.b = j as u32;
                            s.image = key_s;
                            s.off = off;
                            s.nx = n.x;
                            s.ny = n.y;
                            s.ra = di.r;
                            s.rb = rj;
                            // A sleeping antagonist acts as a fixed one.
                            s.b_mobile = (!fixed_j && !sleep_j) as u32;
                        } else {
                            // i is fixed: j is the candidate, i's image sits at x_i - off.
                            s.a = j as u32;
                            s.b = i as u32;
                            s.image = -key_s;
                            s.off = -off;
                            s.nx = -n.x;
                            s.ny = -n.y;
                            s.ra = rj;
                            s.rb = di.r;
                            s.b_mobile = 0;
                        }
                    }
                    k += 1;
                },
            );
            if !fixed_i {
                let mut wall = |code: u32, gap: f64, n: DVec2| {
                    if gap <= u.alert {
                        if k < cap_n {
                            let s = &mut slots[k];
                            s.key_lo = code;
                            s.key_s = 0;
                            s.gap = gap;
                            s.frozen = sleep_i as u32;
                            s.a = i as u32;
                            s.b = code;
                            s.image = 0;
                            s.off = 0.0;
                            s.nx = n.x;
                            s.ny = n.y;
                            s.ra = di.r;
                            s.rb = 0.0;
                            s.b_mobile = 0;
                        }
                        k += 1;
                    }
                };
                if walls {
                    wall(WALL_LEFT, pi.x - di.r, DVec2::X);
                    wall(WALL_RIGHT, width - pi.x - di.r, DVec2::NEG_X);
                }
                if floor {
                    wall(FLOOR, pi.y - di.r, DVec2::Y);
                }
            }
            if k > cap_n {
                continue;
            }
            // Sort the segment by (j, image) (insertion sort: a handful of entries).
            let seg = &mut slots[seg0..k];
            for x in 1..seg.len() {
                let mut y = x;
                while y > 0 && (seg[y - 1].key_lo, seg[y - 1].key_s) > (seg[y].key_lo, seg[y].key_s)
                {
                    seg.swap(y - 1, y);
                    y -= 1;
                }
            }
            // Warm start by a linear merge with the previous list, then the blocks.
            for s in seg.iter_mut() {
                let key = (i as u32, s.key_lo, s.key_s);
                while cursor < prev.len() && prev[cursor].key() < key {
                    cursor += 1;
                }
                let found = match prev.get(cursor) {
                    Some(pc) if pc.key() == key && pc.i == s.a => Some(pc),
                    _ => None,
                };
                s.p = found.map_or([0.0; 3], |pc| [pc.pn, pc.pt, pc.m]);
                if s.frozen != 0 {
                    // Left out of the solve: the impulse and its case stay as they were, inside
                    // the cones of the current law. (A definition changed since the impulse was
                    // found, `CdMut::set_def`, can narrow them: fuzz finding F22. The impulse is
                    // then projected onto them; the disks it acts on are out of balance after
                    // the step, and `update_sleep` wakes them.)
                    s.case = found.map_or(0, |pc| pc.case);
                    s.p = onto_cones(s.p, &law_for(&cd, &u, s.b, s.ra, s.rb));
                    nf += 1;
                    continue;
                }
                // A sleeping candidate acts as a fixed body (its antagonist is then awake).
                let (im_a, ii_a) = if bodies[s.a as usize].is_asleep(ss) {
                    (0.0, 0.0)
                } else {
                    inv_mass(cd.density, s.ra)
                };
                let (im_b, ii_b) = if s.b_mobile != 0 {
                    inv_mass(cd.density, s.rb)
                } else {
                    (0.0, 0.0)
                };
                s.im_a = im_a;
                s.ii_a = ii_a;
                s.im_b = im_b;
                s.ii_b = ii_b;
                s.prep = Block::for_pair(im_a, ii_a, s.ra, im_b, ii_b, s.rb).prepare();
                // A contact loaded in the previous step (warm-start P_n > 0) whose gap is within
                // the projection band is treated as touching; the projection closes it after
                // the step (`CdDef::projection`). A contact that carried no load and is open
                // closes under `CdDef::closing`.
                let rr = s.ra + if s.rb > 0.0 { s.rb } else { s.ra };
                let loaded = s.p[0] > 0.0;
                s.qgap = if loaded && s.gap.abs() <= u.projection * rr {
                    0.0
                } else {
                    qgap_for(&u, s.gap, rr)
                };
                s.law = if !loaded && s.qgap > 0.0 && cd.closing == ClosingLaw::Frictionless {
                    CLOSING_FRICTIONLESS
                } else {
                    law_for(&cd, &u, s.b, s.ra, s.rb)
                };
            }
        }
        if k > cap_n { Err(k) } else { Ok((k, nf)) }
    }

    /// Sleeping: moves the `nf` frozen contacts among the first `n` slots to the end of the
    /// contact list (`contacts[n - nf..n]`, in key order) and closes the gaps in the slots, so
    /// that the solve runs on `slots[..n - nf]`, still in key order (`finish` merges the two
    /// runs back). The previous step's list is no longer needed once `detect` has read it.
    fn freeze(&mut self, n: usize, nf: usize) {
        let mut ka = 0usize;
        let mut jf = n - nf;
        for idx in 0..n {
            let s = &self.slots[idx];
            if s.frozen != 0 {
                self.contacts[jf] = slot_contact(s);
                jf += 1;
            } else {
                if ka != idx {
                    self.slots[ka] = self.slots[idx];
                }
                ka += 1;
            }
        }
    }

    /// Velocity barrier on V_k, positions to the predicted configuration, free velocities.
    fn predict(&mut self) {
        let u = self.st.u;
        let c = (1.0 - u.theta) * u.h;
        let len = self.bed.st.len();
        let nb = self.bed.st.base_count();
        let ss = sleep_steps(&self.st.def);
        for k in nb..len {
            let b = &mut self.bodies[k];
            if b.fixed != 0 {
                continue;
            }
            if b.is_asleep(ss) {
                // At rest. (A disk can be asleep with a small velocity only after the sleep
                // parameters changed under it, `CdState::set_solver`: it stops here.)
                b.vx = 0.0;
                b.vy = 0.0;
                b.w = 0.0;
                continue;
            }
            let (vx, vy) = cap(b.vx, b.vy, u.vmax);
            let d = &mut self.bed.disks[k];
            d.x += c * vx;
            d.y += c * vy;
            b.ux += c * vx;
            b.uy += c * vy;
            b.angle += c * b.w;
            b.vx = vx;
            b.vy = vy - u.g * u.h;
        }
    }

    /// Local velocity of slot `s` from the current body velocities.
    #[inline(always)]
    fn local_u(bodies: &[super::state::Body], s: &Slot) -> [f64; 3] {
        let ba = &bodies[s.a as usize];
        let (mut dvx, mut dvy, wa) = (ba.vx, ba.vy, ba.w);
        let mut wb = 0.0;
        if s.b_mobile != 0 {
            let bb = &bodies[s.b as usize];
            dvx -= bb.vx;
            dvy -= bb.vy;
            wb = bb.w;
        }
        let (nx, ny) = (s.nx, s.ny);
        [
            nx * dvx + ny * dvy,
            -ny * dvx + nx * dvy - s.ra * wa - s.rb * wb,
            wa - wb,
        ]
    }

    /// Applies the impulse increment `d` of slot `s` to the bodies (design note §6.1).
    #[inline(always)]
    fn apply(bodies: &mut [super::state::Body], s: &Slot, d: [f64; 3]) {
        let (nx, ny) = (s.nx, s.ny);
        let fx = d[0] * nx - d[1] * ny;
        let fy = d[0] * ny + d[1] * nx;
        let ba = &mut bodies[s.a as usize];
        ba.vx += s.im_a * fx;
        ba.vy += s.im_a * fy;
        ba.w += s.ii_a * (d[2] - s.ra * d[1]);
        if s.b_mobile != 0 {
            let bb = &mut bodies[s.b as usize];
            bb.vx -= s.im_b * fx;
            bb.vy -= s.im_b * fy;
            bb.w -= s.ii_b * (s.rb * d[1] + d[2]);
        }
    }

    /// Sum over the contacts of the squared approach velocity of the free motion,
    /// min(0, u_n + max(0, g)/h)² (the free-velocity part of the residual scale).
    fn free_scale(&self, n: usize) -> f64 {
        let mut s2 = 0.0;
        for s in &self.slots[..n] {
            let un = Self::local_u(self.bodies, s)[0] + s.qgap;
            if un < 0.0 {
                s2 += un * un;
            }
        }
        s2
    }

    /// Applies the warm-start impulses; returns how many contacts had one.
    fn warm_start(&mut self, n: usize) -> usize {
        let mut warm = 0;
        for s in self.slots[..n].iter() {
            if s.p != [0.0; 3] {
                Self::apply(self.bodies, s, s.p);
                warm += 1;
            }
        }
        warm
    }

    /// Cold start from a static load estimate (docs/cd.md §5, "Cold start"): the first step
    /// of a packing built elsewhere (a CA bed to relax or to load) has no impulses to start
    /// from, and Gauss–Seidel carries a load about one contact per sweep, so its sweeps grew
    /// as the square of the depth (25 500 for a 1000-disk bed, docs/stability.md). Instead,
    /// the weight is passed down once, top first: the disks are visited from the last one
    /// (a CA disk lands on disks deposited before it) and each disk's remaining free motion
    /// (its free velocity plus the impulses of the disks it carries, already applied) is
    /// taken up by its touching supports below it: one support with the whole block (normal,
    /// tangential and rolling impulse that stop it: a welded contact), two (the two most
    /// upright) by their normal impulses, the torque by their rolling impulses. Each impulse
    /// is then clamped to its contact law (P_n >= 0, |P_t| <= mu_s P_n, |M| <= mu_r rho P_n,
    /// paper eq. 3), so the estimate is admissible and the solver starts from it as from a warm
    /// start. A disk whose estimate is not admissible (a support below would have to pull)
    /// is left to the solver. Contacts with a gap (|g| beyond the touch zone) get nothing, so
    /// a disk released above a bed (the first step of a CD deposition) starts at zero as
    /// before.
    ///
    /// The estimate is kept only if it holds the whole bed: every disk it touched ends at rest
    /// (|v| and |ω| r within `STATIC_REST` g Δt). Otherwise (a support that would have to pull,
    /// a rolling or sliding bound that cuts a disk's block, a loaded disk with no touching
    /// support, a disk loaded after it was visited) it is taken back and the step starts from
    /// zero as before: on a CD-deposited 1000-disk bed a partial estimate left a disk moving
    /// at 84 g Δt and the cold solve took 9500 sweeps instead of 430 (docs/accuracy.md §1).
    fn static_start(&mut self, n: usize) {
        // The free velocities, to take the estimate back exactly (the scratch is free here:
        // the Krylov correction, the projection and sleeping each set it before they read it).
        let len = self.bed.st.len();
        for b in self.bodies[..len].iter_mut() {
            b.work[0] = b.vx;
            b.work[1] = b.vy;
            b.work[2] = b.w;
        }
        let mut end = n;
        while end > 0 {
            let a = self.slots[end - 1].a;
            let mut start = end - 1;
            while start > 0 && self.slots[start - 1].a == a {
                start -= 1;
            }
            self.support(start, end);
            end = start;
        }
        let eps = STATIC_REST * self.st.u.g * self.st.u.h;
        let at_rest = |b: &super::state::Body, r: f64| {
            b.vx.abs() <= eps && b.vy.abs() <= eps && (b.w * r).abs() <= eps
        };
        let held = self.slots[..n].iter().all(|s| {
            s.p == [0.0; 3]
                || (at_rest(&self.bodies[s.a as usize], s.ra)
                    && (s.b_mobile == 0 || at_rest(&self.bodies[s.b as usize], s.rb)))
        });
        if !held {
            for s in self.slots[..n].iter_mut() {
                s.p = [0.0; 3];
            }
            for b in self.bodies[..len].iter_mut() {
                b.vx = b.work[0];
                b.vy = b.work[1];
                b.w = b.work[2];
            }
        }
    }

    /// [`Self::static_start`] for the contacts `start..end` of one candidate disk.
    fn support(&mut self, start: usize, end: usize) {
        // The two most upright touching supports below the disk (normal from b to a up).
        let (mut s1, mut s2) = (usize::MAX, usize::MAX);
        for k in start..end {
            let s = &self.slots[k];
            if s.qgap != 0.0 || s.ny <= 0.0 || s.im_a == 0.0 || s.frozen != 0 {
                continue;
            }
            if s1 == usize::MAX || s.ny > self.slots[s1].ny {
                s2 = s1;
                s1 = k;
            } else if s2 == usize::MAX || s.ny > self.slots[s2].ny {
                s2 = k;
            }
        }
        if s1 == usize::MAX {
            return;
        }
        let a = self.slots[s1].a as usize;
        let (im, ii, ra) = (self.slots[s1].im_a, self.slots[s1].ii_a, self.slots[s1].ra);
        let b = &self.bodies[a];
        // Impulse that stops the disk: F = -v / im_a, torque -w / ii_a (design note §6.1).
        let (fx, fy, tq) = (-b.vx / im, -b.vy / im, -b.w / ii);
        if s2 != usize::MAX {
            let (n1, n2) = (&self.slots[s1], &self.slots[s2]);
            let det = n1.nx * n2.ny - n1.ny * n2.nx;
            if det.abs() >= STATIC_DET_MIN {
                // P1 n1 + P2 n2 = F (Cramer); the torque split evenly between the two. The
                // normals are at least 30° apart, so P1 + P2 <= 2 |F| / sin 30° at most.
                let p1 = (fx * n2.ny - fy * n2.nx) / det;
                let p2 = (n1.nx * fy - n1.ny * fx) / det;
                if p1 >= 0.0 && p2 >= 0.0 {
                    self.put(s1, [p1, 0.0, 0.5 * tq]);
                    self.put(s2, [p2, 0.0, 0.5 * tq]);
                    return;
                }
            }
        }
        // One support: the whole block. In its frame (n, t = (-n_y, n_x)): P_n = F.n,
        // P_t = F.t, and M - r_a P_t = torque.
        let s = &self.slots[s1];
        let pn = fx * s.nx + fy * s.ny;
        let pt = -fx * s.ny + fy * s.nx;
        if pn > 0.0 {
            self.put(s1, [pn, pt, tq + ra * pt]);
        }
    }

    /// Clamps `p` to the law of slot `k`, stores it as the slot's impulse and applies it.
    fn put(&mut self, k: usize, mut p: [f64; 3]) {
        let s = &mut self.slots[k];
        p[0] = p[0].max(0.0);
        if s.law.mu_s != f64::INFINITY {
            p[1] = clamp_sym(p[1], s.law.mu_s * p[0]);
        }
        if s.law.k_roll != f64::INFINITY {
            p[2] = clamp_sym(p[2], s.law.k_roll * p[0]);
        }
        s.p = p;
        let s = *s;
        Self::apply(self.bodies, &s, p);
    }

    /// One Gauss–Seidel sweep over the contacts in the order given by `order`.
    #[inline(always)]
    fn sweep<const CHECK: bool>(
        slots: &mut [Slot],
        bodies: &mut [super::state::Body],
        omega: f64,
        order: u8,
    ) -> Check {
        let n = slots.len();
        let mut acc = Check::default();
        for idx in 0..n {
            let k = match order {
                0 => idx,
                1 => n - 1 - idx,
                _ => slots[idx].perm as usize,
            };
            let s = &slots[k];
            let u = Self::local_u(bodies, s);
            let blk: Block = *s.prep.block();
            let wp = blk.apply(s.p);
            let q = [u[0] - wp[0] + s.qgap, u[1] - wp[1], u[2] - wp[2]];
            if CHECK {
                let e2 = residual2(&blk, &s.law, q, s.p);
                acc.e2 += e2;
                if e2 > acc.e_max2 {
                    acc.e_max2 = e2;
                }
            }
            let (mut p, case) = solve_prepared(&s.prep, &s.law, q);
            if omega != 1.0 {
                p = relax(p, s.p, omega, &s.law);
            }
            let d = [p[0] - s.p[0], p[1] - s.p[1], p[2] - s.p[2]];
            if d != [0.0; 3] {
                Self::apply(bodies, s, d);
            }
            let s = &mut slots[k];
            s.p = p;
            s.case = case as u32;
            if CHECK {
                let x = [blk.wnn * p[0], blk.wtt * p[1], blk.wrr * p[2]];
                acc.dp2 += x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
            }
        }
        acc
    }

    /// Block-Jacobi-preconditioned conjugate gradients on the current active set (see
    /// `SolverDef::krylov`). Active components of the touching contacts (no gap term):
    /// P_n > 0 gives n and t (t only with mu_s = ∞
    /// or below the Coulomb bound) and r below the rolling bound. It solves W_AA δ = -u_A for
    /// the correction δ, i.e. it drives the active relative velocities to zero: u_A = H_A V
    /// lies in the range of W_AA = H_A M⁻¹ H_Aᵀ, so this singular (hyperstatic) system is
    /// always consistent and CG converges on it; gap terms could make it inconsistent, which is
    /// why closing and overlapping contacts are left to the sweeps. Matrix-free: W d = H M⁻¹ Hᵀ d through the bodies' scratch.
    /// Impulses and velocities are updated as it goes, then projected on P_n >= 0,
    /// |M| <= k P_n; the Gauss–Seidel sweeps that follow repair the active set and the gap terms.
    /// Returns the iterations it ran.
    // The negated comparisons are deliberate: they are true for NaN.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn krylov(
        slots: &mut [Slot],
        bodies: &mut [super::state::Body],
        iters: u32,
        reduce2: f64,
        tree_req: bool,
    ) -> u32 {
        // Without the `tree` feature the tree code below is dead (and compiled out).
        let tree_req = cfg!(feature = "tree") && tree_req;
        #[inline(always)]
        fn masked(v: [f64; 3], m: u32) -> [f64; 3] {
            [
                if m & 1 != 0 { v[0] } else { 0.0 },
                if m & 2 != 0 { v[1] } else { 0.0 },
                if m & 4 != 0 { v[2] } else { 0.0 },
            ]
        }
        #[inline(always)]
        fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
            a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
        }
        /// Inverse of the masked diagonal block (block-Jacobi preconditioner).
        #[inline(always)]
        fn precond(s: &Slot, r: [f64; 3]) -> [f64; 3] {
            let b = s.prep.block();
            let zn = r[0] / b.wnn;
            match s.kmask & 0b111 {
                0b111 => {
                    let det = b.wtt * b.wrr - b.wtr * b.wtr;
                    [
                        zn,
                        (b.wrr * r[1] - b.wtr * r[2]) / det,
                        (b.wtt * r[2] - b.wtr * r[1]) / det,
                    ]
                }
                0b101 => [zn, 0.0, r[2] / b.wrr],
                0b011 => [zn, r[1] / b.wtt, 0.0],
                _ => [zn, 0.0, 0.0],
            }
        }
        let mut rz = 0.0;
        // Under the tree preconditioner: fully active contacts owned by awake candidates, and
        // those candidates (an upper bound on the tree contacts), for the isostatic test.
        let (mut full, mut owners, mut owner) = (0usize, 0usize, u32::MAX);
        for s in slots.iter_mut() {
            let [pn, pt, m] = s.p;
            let mut mask = 0u32;
            if pn > 0.0 && s.qgap == 0.0 {
                mask = 0b011;
                if !(m.abs() >= s.law.k_roll * pn * (1.0 - 1e-12)) {
                    mask |= 0b100;
                }
                if s.law.mu_s != f64::INFINITY && pt.abs() >= s.law.mu_s * pn * (1.0 - 1e-12) {
                    mask &= !0b010;
                }
            }
            s.kmask = mask;
            s.kx = [0.0; 3];
            if mask == 0 {
                continue;
            }
            if tree_req && mask == 0b111 && s.key_lo == s.b && s.im_a > 0.0 {
                full += 1;
                if s.a != owner {
                    owners += 1;
                    owner = s.a;
                }
            }
            let u = Self::local_u(bodies, s);
            let r = masked([-u[0], -u[1], -u[2]], mask);
            s.kr = r;
            if !tree_req {
                let z = precond(s, r);
                s.kd = z;
                rz += dot(r, z);
            }
            // The scratch of the bodies the correction acts on starts at zero; no other
            // body's is read or written (an awake disk outside the active set, a sleeping or
            // fixed one: the correction leaves their velocities unchanged).
            bodies[s.a as usize].work = [0.0; WORK];
            if s.b_mobile != 0 {
                bodies[s.b as usize].work = [0.0; WORK];
            }
        }
        let tree = tree_req && Self::tree_select(slots, bodies, full, owners);
        if tree_req {
            for s in slots.iter_mut() {
                if s.kmask != 0 && s.kmask & TREE == 0 {
                    let z = precond(s, s.kr);
                    s.kd = z;
                    rz += dot(s.kr, z);
                }
            }
        }
        if tree {
            rz += Self::tree_apply(slots, bodies, false);
        }
        if !(rz > 0.0 && rz.is_finite()) {
            return 0;
        }
        let rz0 = rz;
        let mut ok = true;
        let mut done = 0u32;
        // β of the last iteration; the direction update d = z + β d is made in the scatter pass
        // of the next iteration (z, the preconditioned residual, waits in `kw`), so that an
        // iteration is three passes over the active contacts and none over the bodies.
        let mut beta = f64::NAN;
        for it in 0..iters {
            done += 1;
            let mut ddd = 0.0;
            for s in slots.iter_mut() {
                if s.kmask != 0 {
                    if it > 0 {
                        let z = s.kw;
                        for (d, z) in s.kd.iter_mut().zip(z) {
                            *d = z + beta * *d;
                        }
                    }
                    Self::scatter_work(bodies, s, s.kd);
                    let b = s.prep.block();
                    let d = s.kd;
                    ddd += b.wnn * d[0] * d[0] + b.wtt * d[1] * d[1] + b.wrr * d[2] * d[2];
                }
            }
            let mut dwd = 0.0;
            for s in slots.iter_mut() {
                if s.kmask != 0 {
                    let w = masked(Self::local_work(bodies, s), s.kmask);
                    s.kw = w;
                    dwd += dot(s.kd, w);
                }
            }
            // A direction (numerically) in the null space of W_AA carries no information.
            if !(dwd > 1e-12 * ddd) {
                break;
            }
            let alpha = rz / dwd;
            if !alpha.is_finite() {
                ok = false;
                break;
            }
            let mut rz_new = 0.0;
            for s in slots.iter_mut() {
                if s.kmask != 0 {
                    // V += α M⁻¹ Hᵀ d, once per body: the first of its contacts applies its
                    // scratch and zeroes it, so the others add α · 0 (no change: a velocity
                    // component here is never −0, which + 0 would turn into +0).
                    Self::take_work(&mut bodies[s.a as usize], alpha);
                    if s.b_mobile != 0 {
                        Self::take_work(&mut bodies[s.b as usize], alpha);
                    }
                    for c in 0..3 {
                        let step = alpha * s.kd[c];
                        s.p[c] += step;
                        s.kx[c] += step;
                        s.kr[c] -= alpha * s.kw[c];
                    }
                    if s.kmask & TREE == 0 {
                        let z = precond(s, s.kr);
                        rz_new += dot(s.kr, z);
                        s.kw = z;
                    }
                }
            }
            if tree {
                rz_new += Self::tree_apply(slots, bodies, true);
            }
            if !rz_new.is_finite() || rz_new > 1e6 * rz0 {
                ok = false;
                break;
            }
            beta = rz_new / rz;
            rz = rz_new;
            // Inexact solve: a linearisation the next sweeps may change is not worth more than a
            // 1e-4 reduction of the (preconditioned) residual, nor more than the step needs.
            if rz_new <= reduce2 * rz0 {
                break;
            }
        }
        if !ok {
            // Undo the whole correction: P -= x, V -= M⁻¹ Hᵀ x.
            for s in slots.iter_mut() {
                if s.kmask != 0 {
                    let x = s.kx;
                    Self::apply(bodies, s, [-x[0], -x[1], -x[2]]);
                    for (p, x) in s.p.iter_mut().zip(x) {
                        *p -= x;
                    }
                }
            }
            return done;
        }
        // Back onto the admissible set; the sweeps that follow repair the active set.
        for s in slots.iter_mut() {
            if s.kmask == 0 {
                continue;
            }
            let old = s.p;
            let mut p = old;
            if !(p[0] > 0.0) {
                p = [0.0; 3];
            } else {
                p[2] = clamp_sym(p[2], s.law.k_roll * p[0]);
                if s.law.mu_s != f64::INFINITY {
                    p[1] = clamp_sym(p[1], s.law.mu_s * p[0]);
                }
            }
            let d = [p[0] - old[0], p[1] - old[1], p[2] - old[2]];
            if d != [0.0; 3] {
                Self::apply(bodies, s, d);
                s.p = p;
            }
        }
        done
    }

    /// Tree preconditioner, the isostatic test and the build: true if this correction uses
    /// the tree (then built by [`Self::tree_build`]), false for block Jacobi (nothing marked).
    /// `full` counts the fully active contacts owned by awake candidates, `owners` those
    /// candidates. On a hyperstatic active set (each disk on two or more fully active
    /// supports, θc well below 90°) the tree puts each disk's load on one support, the CG
    /// iterates carry a large self-stress (a null-space part of the impulses that the rolling
    /// bounds then clip) and the correction stalls (docs/cd.md §5); so the tree is used only
    /// while `full <= TREE_REDUNDANCY_MAX · tree contacts`, tested before the build against
    /// `owners` (at most one tree contact each) and after it against the contacts built
    /// (disks that reach no fixed or sleeping body stay out).
    #[cfg(feature = "tree")]
    fn tree_select(
        slots: &mut [Slot],
        bodies: &mut [super::state::Body],
        full: usize,
        owners: usize,
    ) -> bool {
        if owners == 0 || full as f64 > TREE_REDUNDANCY_MAX * owners as f64 {
            return false;
        }
        let (nt, nf) = Self::tree_build(slots, bodies);
        debug_assert!(nf == full && nt <= owners);
        if nf as f64 > TREE_REDUNDANCY_MAX * nt as f64 {
            for s in slots.iter_mut() {
                if s.kmask & TREE != 0 {
                    s.kmask &= !TREE;
                    bodies[s.a as usize].work = [0.0; WORK];
                }
            }
            return false;
        }
        true
    }

    /// Without the `tree` feature: never the tree (`CdDef::validate` refuses it).
    #[cfg(not(feature = "tree"))]
    fn tree_select(_: &mut [Slot], _: &mut [super::state::Body], _: usize, _: usize) -> bool {
        false
    }

    /// Without the `tree` feature: unreachable (`tree_select` is false), compiled to nothing.
    #[cfg(not(feature = "tree"))]
    fn tree_apply(_: &mut [Slot], _: &mut [super::state::Body], _: bool) -> f64 {
        0.0
    }

    /// Tree preconditioner, the tree (`Preconditioner::Tree`): marks with [`TREE`] one contact
    /// per awake candidate disk a, among its fully active contacts (`kmask` 0b111) with an
    /// antagonist b of lower index (the contact list is sorted by the higher index, so these
    /// are the run of slots whose candidate a owns the key) or fixed or asleep, the most
    /// upright one (largest n_y, the normal from b to a), provided b is not mobile or is itself
    /// in the tree. The tree is then a forest rooted at fixed and sleeping bodies, with every
    /// contact after its parent's in slot order. Membership is flagged in the bodies' scratch
    /// (`work[0] = 1`), which `tree_apply` overwrites; the scratch of every body of an active
    /// slot is zero on entry. Returns (tree contacts, fully active contacts owned by awake
    /// candidates).
    #[cfg(feature = "tree")]
    fn tree_build(slots: &mut [Slot], bodies: &mut [super::state::Body]) -> (usize, usize) {
        let mut nf = 0usize;
        let mut nt = 0usize;
        fn commit(
            slots: &mut [Slot],
            bodies: &mut [super::state::Body],
            best: Option<(usize, f64)>,
        ) {
            if let Some((k, _)) = best {
                slots[k].kmask |= TREE;
                bodies[slots[k].a as usize].work[0] = 1.0;
            }
        }
        let mut best: Option<(usize, f64)> = None;
        let mut owner = u32::MAX;
        for k in 0..slots.len() {
            let (a, b, ny, own) = {
                let s = &slots[k];
                // Candidate a owns the key (its antagonist has the lower index, or is a wall).
                let own = s.key_lo == s.b && s.im_a > 0.0 && s.kmask == 0b111;
                (s.a, (s.b_mobile != 0).then_some(s.b), s.ny, own)
            };
            if !own {
                continue;
            }
            nf += 1;
            if a != owner {
                nt += best.is_some() as usize;
                commit(slots, bodies, best.take());
                owner = a;
            }
            let reaches = b.is_none_or(|b| bodies[b as usize].work[0] != 0.0);
            if reaches && best.is_none_or(|(_, y)| ny > y) {
                best = Some((k, ny));
            }
        }
        nt += best.is_some() as usize;
        commit(slots, bodies, best);
        (nt, nf)
    }

    /// Tree preconditioner, the solve: z_T = W_TT⁻¹ r_T = H_T⁻ᵀ M H_T⁻¹ r_T on the contacts
    /// marked by [`Self::tree_build`] (r in `kr`), exactly. H_T maps the velocities of the tree
    /// disks to the local velocities of their tree contacts, u = L_a V_a − L_b V_b (`local_u`);
    /// it is square and block-triangular in slot order. Top-down, V_a = L_a⁻¹ (r + L_b V_b);
    /// then F = M V; bottom-up, z = L_a⁻ᵀ F_a and F_b += L_bᵀ z (`apply`'s forces). Writes z
    /// to `kw` (`into_w`) or `kd`, leaves the scratch of every tree disk at zero, and returns
    /// Σ r · z over the tree contacts.
    #[cfg(feature = "tree")]
    fn tree_apply(slots: &mut [Slot], bodies: &mut [super::state::Body], into_w: bool) -> f64 {
        for s in slots.iter() {
            if s.kmask & TREE == 0 {
                continue;
            }
            let (nx, ny) = (s.nx, s.ny);
            let [mut g0, mut g1, mut g2] = s.kr;
            if s.b_mobile != 0 {
                let vb = bodies[s.b as usize].work;
                g0 += nx * vb[0] + ny * vb[1];
                g1 += -ny * vb[0] + nx * vb[1] + s.rb * vb[2];
                g2 += vb[2];
            }
            // L_a V = g: ω = g_r, n · v = g_n, t · v = g_t + r_a ω, t = (−n_y, n_x).
            let gt = g1 + s.ra * g2;
            let w = &mut bodies[s.a as usize].work;
            w[0] = g0 * nx - gt * ny;
            w[1] = g0 * ny + gt * nx;
            w[2] = g2;
        }
        for s in slots.iter() {
            if s.kmask & TREE != 0 {
                let w = &mut bodies[s.a as usize].work;
                w[0] /= s.im_a;
                w[1] /= s.im_a;
                w[2] /= s.ii_a;
            }
        }
        let mut rz = 0.0;
        for s in slots.iter_mut().rev() {
            if s.kmask & TREE == 0 {
                continue;
            }
            let (nx, ny) = (s.nx, s.ny);
            let f = bodies[s.a as usize].work;
            bodies[s.a as usize].work = [0.0; WORK];
            // L_aᵀ z = F: z_t = t · F, z_n = n · F, z_r = F_ω + r_a z_t.
            let zt = -ny * f[0] + nx * f[1];
            let z = [nx * f[0] + ny * f[1], zt, f[2] + s.ra * zt];
            if s.b_mobile != 0 {
                let w = &mut bodies[s.b as usize].work;
                w[0] += z[0] * nx - z[1] * ny;
                w[1] += z[0] * ny + z[1] * nx;
                w[2] += s.rb * z[1] + z[2];
            }
            let r = s.kr;
            rz += r[0] * z[0] + r[1] * z[1] + r[2] * z[2];
            if into_w {
                s.kw = z;
            } else {
                s.kd = z;
            }
        }
        rz
    }

    /// The Krylov velocity update of one body, V += α w (its scratch w), and w = 0. Only the
    /// bodies of active slots come here, and those are mobile: detection makes the mobile disk
    /// of a pair the candidate and marks a fixed antagonist `b_mobile = 0`.
    #[inline(always)]
    fn take_work(b: &mut super::state::Body, alpha: f64) {
        debug_assert!(b.fixed == 0, "a fixed body in an active slot");
        b.vx += alpha * b.work[0];
        b.vy += alpha * b.work[1];
        b.w += alpha * b.work[2];
        b.work = [0.0; WORK];
    }

    /// `apply` into the bodies' scratch vectors.
    #[inline(always)]
    fn scatter_work(bodies: &mut [super::state::Body], s: &Slot, d: [f64; 3]) {
        let (nx, ny) = (s.nx, s.ny);
        let fx = d[0] * nx - d[1] * ny;
        let fy = d[0] * ny + d[1] * nx;
        let wa = &mut bodies[s.a as usize].work;
        wa[0] += s.im_a * fx;
        wa[1] += s.im_a * fy;
        wa[2] += s.ii_a * (d[2] - s.ra * d[1]);
        if s.b_mobile != 0 {
            let wb = &mut bodies[s.b as usize].work;
            wb[0] -= s.im_b * fx;
            wb[1] -= s.im_b * fy;
            wb[2] -= s.ii_b * (s.rb * d[1] + d[2]);
        }
    }

    /// `local_u` of the bodies' scratch vectors.
    #[inline(always)]
    fn local_work(bodies: &[super::state::Body], s: &Slot) -> [f64; 3] {
        let wa = bodies[s.a as usize].work;
        let (mut dvx, mut dvy) = (wa[0], wa[1]);
        let mut wb = 0.0;
        if s.b_mobile != 0 {
            let w = bodies[s.b as usize].work;
            dvx -= w[0];
            dvy -= w[1];
            wb = w[2];
        }
        let (nx, ny) = (s.nx, s.ny);
        [
            nx * dvx + ny * dvy,
            -ny * dvx + nx * dvy - s.ra * wa[2] - s.rb * wb,
            wa[2] - wb,
        ]
    }

    /// Sweeps until the tolerance, a stall or `max_sweeps`; returns (sweeps, outcome, E,
    /// e_max / g h, Krylov iterations).
    fn solve(&mut self, n: usize, free2: f64, cold: bool) -> (u32, Solved, f64, f64, u32) {
        if n == 0 {
            return (0, Solved::Converged, 0.0, 0.0, 0);
        }
        let mut sd = self.st.def.solver;
        if cold {
            // A fully cold step (no contact warm-started: the first step of a scene, e.g. a CA
            // packing to relax) has the whole load to propagate: no stall guard, larger cap.
            sd.stall_sweeps = 0;
            sd.max_sweeps = sd.max_sweeps.max(sd.cold_max_sweeps);
        }
        let gh = self.st.u.g * self.st.u.h;
        let slots = &mut self.slots[..n];
        let len = self.bed.st.len();
        let bodies = &mut self.bodies[..len];
        if sd.order == super::def::SweepOrder::Shuffled {
            for (k, s) in slots.iter_mut().enumerate() {
                s.perm = k as u32;
            }
        }
        let (mut res, mut res_max) = (f64::INFINITY, f64::INFINITY);
        let mut sweeps = 0u32;
        // Stall detection: the normalised criterion c = max(E / tol, e_max / (f tol)) (converged
        // at c <= 1) must fall by 10 % within every `stall_sweeps` sweeps.
        let mut best = f64::INFINITY;
        let mut best_at = 0u32;
        // Best iterate (after 10 sweeps): an unconverged step ends with the impulses of the check
        // sweep with the lowest criterion, not with whatever a cycling iteration last produced.
        let mut kept = (f64::INFINITY, 0.0, 0.0);
        // Krylov corrections at sweeps e, e + g e, e + g e + g² e, ... (e = krylov_every,
        // g = krylov_growth).
        let mut interval = sd.krylov_every;
        let mut next_krylov = interval;
        let mut kry = 0u32;
        let mut last_c = f64::INFINITY;
        // Safeguard of the Krylov corrections (docs/stability.md finding 21): the criterion of
        // the last check before the pending correction (NaN: none pending), whether a check
        // since then fell below it, and how many checks there were.
        let mut pending = f64::NAN;
        let (mut improved, mut checks_since, mut rejected) = (false, 0u32, 0u32);
        loop {
            let check =
                (sweeps + 1).is_multiple_of(sd.check_interval) || sweeps + 1 == sd.max_sweeps;
            let order = match sd.order {
                super::def::SweepOrder::Forward => 0,
                super::def::SweepOrder::Alternating => (sweeps & 1) as u8,
                super::def::SweepOrder::Shuffled => {
                    // Fisher–Yates with Lemire's multiply-shift (bias < n / 2^32).
                    for x in (1..n).rev() {
                        let r = self.st.sweep.next_u32() as u64;
                        let y = ((r * (x as u64 + 1)) >> 32) as usize;
                        let t = slots[x].perm;
                        slots[x].perm = slots[y].perm;
                        slots[y].perm = t;
                    }
                    2
                }
            };
            let acc = if check {
                Self::sweep::<true>(slots, bodies, sd.relaxation, order)
            } else {
                Self::sweep::<false>(slots, bodies, sd.relaxation, order)
            };
            sweeps += 1;
            if check {
                let scale2 = acc.dp2.max(free2);
                res = if acc.e2 == 0.0 {
                    0.0
                } else {
                    libm::sqrt(acc.e2 / scale2.max(f64::MIN_POSITIVE))
                };
                res_max = libm::sqrt(acc.e_max2) / gh;
                if res <= sd.tolerance && res_max <= sd.max_factor * sd.tolerance {
                    return (sweeps, Solved::Converged, res, res_max, kry);
                }
                let c = (res / sd.tolerance).max(res_max / (sd.max_factor * sd.tolerance));
                last_c = c;
                checks_since += 1;
                improved |= c < pending;
                if sweeps >= 10 && c < kept.0 {
                    kept = (c, res, res_max);
                    for s in slots.iter_mut() {
                        s.pbest = s.p;
                    }
                }
                if c < 0.9 * best {
                    best = c;
                    best_at = sweeps;
                } else if sd.stall_sweeps > 0 && sweeps - best_at >= sd.stall_sweeps {
                    let (r, rm) = Self::keep_best(slots, bodies, kept, res, res_max);
                    return (sweeps, Solved::Stalled, r, rm, kry);
                }
            }
            if sweeps >= sd.max_sweeps {
                let (r, rm) = Self::keep_best(slots, bodies, kept, res, res_max);
                return (sweeps, Solved::MaxSweeps, r, rm, kry);
            }
            if sd.krylov > 0 && sweeps == next_krylov {
                interval = interval.saturating_mul(sd.krylov_growth);
                next_krylov = sweeps.saturating_add(interval);
                if !pending.is_nan() && checks_since > 0 && !improved {
                    // Rejected (docs/stability.md finding 21): no check since the last
                    // correction fell below the criterion before it, so this slot is left to
                    // the sweeps, and after KRYLOV_STRIKES rejections the corrections stop
                    // for the rest of the step. Unguarded, on a 300-disk bed at θc = 80°
                    // thirty corrections in one step left the criterion ×2.9, ×1.8, then
                    // every other one ×60–130 (the projection onto the cones of an iterate
                    // far off the active set), the impulses reached 1e26 (kernel units) and
                    // the step ended with 290 disks clamped and overlaps of 0.1 d.
                    rejected += 1;
                    pending = f64::NAN;
                    if rejected >= KRYLOV_STRIKES {
                        next_krylov = u32::MAX;
                    }
                } else {
                    // Enough to bring the criterion of the last check a factor KRYLOV_MARGIN
                    // below 1 (in the preconditioned norm; the sweeps and the next check
                    // decide).
                    let need = KRYLOV_MARGIN * last_c;
                    let reduce2 = (1.0 / (need * need)).clamp(1e-8, 0.25);
                    let tree = sd.preconditioner == super::def::Preconditioner::Tree;
                    kry = kry.saturating_add(Self::krylov(slots, bodies, sd.krylov, reduce2, tree));
                    (pending, improved, checks_since) = (last_c, false, 0);
                }
            }
        }
    }

    /// Restores the kept best iterate; returns the residuals of the iterate the step ends with.
    fn keep_best(
        slots: &mut [Slot],
        bodies: &mut [super::state::Body],
        kept: (f64, f64, f64),
        res: f64,
        res_max: f64,
    ) -> (f64, f64) {
        // `kept` is the minimum over the checks from sweep 10 on, the last check included, so
        // restoring it is never worse (a no-op when the last check was the best).
        if !kept.0.is_finite() {
            return (res, res_max);
        }
        for s in slots.iter_mut() {
            let d = [
                s.pbest[0] - s.p[0],
                s.pbest[1] - s.p[1],
                s.pbest[2] - s.p[2],
            ];
            if d != [0.0; 3] {
                Self::apply(bodies, s, d);
                s.p = s.pbest;
            }
        }
        (kept.1, kept.2)
    }

    /// Sleeping (`SolverDef::sleep_steps`, docs/cd.md §11): the balance of every mobile disk
    /// from the step's impulses (in the bodies' scratch): e = sum of the contact impulses on it
    /// plus its weight impulse -m g Δt ŷ, and the torque sum τ. For an awake disk e = m ΔV, the
    /// step's change of momentum. With L the load the disk carries, the larger of m g Δt and half
    /// the sum of the normal impulses on it, the disk is unbalanced when |e| > wake · L or
    /// |τ| > wake · L r. A sleeping disk that is unbalanced wakes (its neighbours' impulses
    /// changed); an awake disk at rest (|v| and |ω| r at most sleep_speed · v_max), balanced,
    /// whose loaded contacts are all closed and none overlapping (within the touch zone),
    /// counts one more quiet step, and falls asleep, with zero velocity, at `sleep_steps`.
    #[cfg(feature = "sleep")]
    fn update_sleep(&mut self, n: usize) {
        let u = self.st.u;
        let sd = self.st.def.solver;
        let density = self.st.def.density;
        let len = self.bed.st.len();
        let nb = self.bed.st.base_count();
        let disks = &*self.bed.disks;
        let bodies = &mut self.bodies[..len];
        // The scratch was zeroed (and marked) by `finish`.
        for c in &self.contacts[..n] {
            let (fx, fy) = (c.pn * c.nx - c.pt * c.ny, c.pn * c.ny + c.pt * c.nx);
            let ra = disks[c.i as usize].r;
            let a = &mut bodies[c.i as usize];
            if a.fixed == 0 {
                a.work[0] += fx;
                a.work[1] += fy;
                a.work[2] += c.m - ra * c.pt;
                a.work[3] += c.pn;
            }
            if c.j < WALL_LEFT {
                let rb = disks[c.j as usize].r;
                let b = &mut bodies[c.j as usize];
                if b.fixed == 0 {
                    b.work[0] -= fx;
                    b.work[1] -= fy;
                    b.work[2] -= rb * c.pt + c.m;
                    b.work[3] += c.pn;
                }
            }
        }
        let lim = sd.sleep_speed * u.vmax;
        for (b, d) in bodies[nb..].iter_mut().zip(&disks[nb..len]) {
            if b.fixed != 0 {
                continue;
            }
            let (im, _) = inv_mass(density, d.r);
            let weight = u.g * u.h / im;
            // The load the disk carries: its weight, or half the normal impulses on it (a disk
            // deep in the bed carries those above it), whichever is larger.
            // (Under the −∞ mark the weight is the scale.)
            let tol = sd.wake * weight.max(0.5 * b.work[3]);
            let closed = b.work[3] != f64::NEG_INFINITY;
            let (ex, ey, et) = (b.work[0], b.work[1] - weight, b.work[2]);
            let balanced = ex * ex + ey * ey <= tol * tol && et.abs() <= tol * d.r;
            if b.is_asleep(sd.sleep_steps) {
                if !balanced {
                    b.rest = 0;
                }
                continue;
            }
            let quiet = b.vx * b.vx + b.vy * b.vy <= lim * lim
                && (b.w * d.r).abs() <= lim
                && balanced
                && closed;
            if !quiet {
                b.rest = 0;
                continue;
            }
            b.rest = b.rest.saturating_add(1);
            if b.rest >= sd.sleep_steps {
                b.vx = 0.0;
                b.vy = 0.0;
                b.w = 0.0;
            }
        }
    }

    /// Positions, angles, grid, stored contacts and statistics.
    /// Position projection (`CdDef::projection`): Gauss–Seidel sweeps over the contacts at the
    /// end-of-step positions (before wrapping, so the image offsets hold). A contact that
    /// carries load (P_n > 0) and is open by at most `projection (r_a + r_b)` is closed by
    /// moving the upper disk onto the lower one, and every overlap is removed by moving
    /// the two disks apart in inverse proportion to their masses (a fixed disk does not move),
    /// along their centre line; contacts
    /// within the touch dead zone are left alone. Stops after a sweep that moved nothing; after
    /// `SolverDef::projection_sweeps` sweeps it goes on with up to
    /// `OVERLAP_SWEEPS_PER_CLOSING` times as many sweeps that only remove overlaps
    /// (non-penetration first), and, if those have not settled, with up to
    /// `SHOCK_SWEEPS_PER_CLOSING` times as many that remove each overlap of a stacked pair by
    /// moving its upper disk alone (shock propagation), if a heavier disk on a lighter one is
    /// what kept them from settling.
    /// Velocities are untouched: a projection of positions only, like Siconos'
    /// `MoreauJeanCombinedProjectionOSI` / `MoreauJeanDirectProjectionOSI`, which handle position
    /// drift apart from the velocity problem (design note §1).
    fn project(&mut self, n: usize) {
        let u = self.st.u;
        let width = self.bed.st.def.width;
        let cap = u64::from(self.st.def.solver.projection_sweeps);
        // Travel budget (fuzz finding F19): the contact list holds every pair within the alert
        // distance on the predicted configuration X_pred, and the velocities move no disk
        // farther than θ h (v_max + g h) from X_pred (design note §2). The projection adds at
        // most `projection_slack` (a quarter of the alert margin) to that: the bodies' scratch
        // holds each disk's displacement from X_pred (θ h V_{k+1} so far), and a correction
        // that would carry a disk out of that ball is cut to its boundary. So the projection
        // never pushes a disk into a pair it was not tested against, and `validate::check_cd`
        // knows how far the list is complete. What is left of a deep overlap (one placed by
        // `CdMut::add_disk`, say) goes out over the next steps, like the cap on position
        // corrections in Box2D v2 (`b2_maxLinearCorrection`).
        let th = u.theta * u.h;
        let reach = th * (u.vmax + u.g * u.h) + super::def::projection_slack(&self.st.def);
        let reach2 = reach * reach * (1.0 + 1e-9);
        let len = self.bed.st.len();
        for b in self.bodies[..len].iter_mut() {
            b.work[0] = th * b.vx;
            b.work[1] = th * b.vy;
        }
        // Closing and overlap sweeps first; then, if they did not settle, up to
        // OVERLAP_SWEEPS_PER_CLOSING times as many sweeps that only remove overlaps, so that
        // non-penetration has the last word. (In u64: the bound overflowed u32 for a cap near
        // u32::MAX, fuzz finding F17.)
        // A third phase runs only if those did not settle either, with a heavier disk on a
        // lighter one among the overlaps they still met: as many sweeps again that remove each
        // overlap by moving the upper disk alone (shock propagation), which a mass ratio cannot
        // slow down (see `SHOCK_SWEEPS_PER_CLOSING`).
        let weighted = cap.saturating_mul(1 + OVERLAP_SWEEPS_PER_CLOSING);
        let mut heavy_on_top = false;
        for sweep in 0..weighted.saturating_add(cap.saturating_mul(SHOCK_SWEEPS_PER_CLOSING)) {
            let close = sweep < cap;
            let shock = sweep >= weighted;
            // The shock phase runs only for a bed whose last weighted sweep still met an
            // overlap under a heavier disk: equal disks share an overlap evenly, and moving
            // the upper one alone made relaxed monodisperse beds creep (finding 16).
            if sweep == weighted && !heavy_on_top {
                break;
            }
            heavy_on_top = false;
            let mut moved = false;
            for s in &self.slots[..n] {
                let da = self.bed.disks[s.a as usize];
                let (gap, nx, ny, rr) = match s.b {
                    WALL_LEFT => (da.x - da.r, 1.0, 0.0, 2.0 * da.r),
                    WALL_RIGHT => (width - da.x - da.r, -1.0, 0.0, 2.0 * da.r),
                    FLOOR => (da.y - da.r, 0.0, 1.0, 2.0 * da.r),
                    b => {
                        let db = self.bed.disks[b as usize];
                        let dx = da.x - (db.x + s.off);
                        let dy = da.y - db.y;
                        let dist = libm::sqrt(dx * dx + dy * dy);
                        if dist <= 1e-12 {
                            continue;
                        }
                        (dist - da.r - db.r, dx / dist, dy / dist, da.r + db.r)
                    }
                };
                let loaded = s.p[0] > 0.0;
                if gap.abs() <= u.touch * rr {
                    continue;
                }
                if gap > 0.0 && (!close || !loaded || gap > u.projection * rr) {
                    continue;
                }
                // A gap is closed by moving the upper disk onto the lower one (the antagonist if
                // it is fixed); moving both, mass-weighted, lifts supports towards the disks
                // they carry and made the sweeps fight in welded clusters (a resting 25-disk bed
                // crept 3e-6 d per step). An overlap is removed mass-weighted.
                let (wa, wb) = if gap > 0.0 {
                    if s.b_mobile != 0 && ny < 0.0 {
                        (0.0, 1.0)
                    } else {
                        (1.0, 0.0)
                    }
                } else if s.b_mobile != 0 && shock && ny.abs() > SHOCK_LEVEL_NY {
                    // Shock propagation: the upper disk of the pair (a sleeping candidate
                    // never) takes the whole overlap.
                    if ny < 0.0 || s.im_a == 0.0 {
                        (0.0, 1.0)
                    } else {
                        (1.0, 0.0)
                    }
                } else if s.b_mobile != 0 {
                    heavy_on_top |= heavier_on_top(ny, s.im_a, s.im_b);
                    (s.im_a / (s.im_a + s.im_b), s.im_b / (s.im_a + s.im_b))
                } else {
                    (1.0, 0.0)
                };
                // A sleeping candidate (zero inverse mass in its slot) stays where it is.
                if s.im_a == 0.0 && wa != 0.0 {
                    continue;
                }
                // The pair moves apart (an overlap) or together (a closing gap) by |gap|: disk
                // a by `ma` along `dir`, disk b by `mb` against it; cut to the travel budget.
                let c = gap.abs();
                let (dx, dy) = if gap < 0.0 { (nx, ny) } else { (-nx, -ny) };
                let (mut ma, mut mb) = (wa * c, if s.b_mobile != 0 { wb * c } else { 0.0 });
                let ba = &self.bodies[s.a as usize];
                let fits_a = ma == 0.0 || fits(ba, ma * dx, ma * dy, reach2);
                let fits_b =
                    mb == 0.0 || fits(&self.bodies[s.b as usize], -mb * dx, -mb * dy, reach2);
                if !(fits_a && fits_b) {
                    let cap_a = if ma > 0.0 {
                        room(ba, dx, dy, reach2)
                    } else {
                        0.0
                    };
                    let cap_b = if mb > 0.0 {
                        room(&self.bodies[s.b as usize], -dx, -dy, reach2)
                    } else {
                        0.0
                    };
                    if gap < 0.0 {
                        // An overlap: what one disk cannot take, the other takes if it can.
                        let a0 = ma.min(cap_a);
                        mb = (c - a0).min(cap_b);
                        ma = (c - mb).min(cap_a);
                    } else {
                        // A closing move stays with the disk that closes.
                        ma = ma.min(cap_a);
                        mb = mb.min(cap_b);
                    }
                    if ma + mb <= 1e-12 * rr {
                        continue;
                    }
                }
                moved = true;
                {
                    let d = &mut self.bed.disks[s.a as usize];
                    d.x += ma * dx;
                    d.y += ma * dy;
                    let b = &mut self.bodies[s.a as usize];
                    b.ux += ma * dx;
                    b.uy += ma * dy;
                    b.work[0] += ma * dx;
                    b.work[1] += ma * dy;
                }
                if s.b_mobile != 0 {
                    let d = &mut self.bed.disks[s.b as usize];
                    d.x -= mb * dx;
                    d.y -= mb * dy;
                    let b = &mut self.bodies[s.b as usize];
                    b.ux -= mb * dx;
                    b.uy -= mb * dy;
                    b.work[0] -= mb * dx;
                    b.work[1] -= mb * dy;
                }
            }
            if !moved {
                break;
            }
        }
    }

    /// End of the step: velocities and positions of the awake disks, the projection, the
    /// contact list (the `na` solved slots merged with the frozen contacts in
    /// `contacts[na..n]`), sleeping, the grid and the statistics.
    #[allow(clippy::too_many_arguments)]
    fn finish(
        &mut self,
        n: usize,
        na: usize,
        sweeps: u32,
        outcome: Solved,
        res: f64,
        res_max: f64,
    ) -> StepStats {
        let converged = outcome == Solved::Converged;
        let u = self.st.u;
        let c = u.theta * u.h;
        let len = self.bed.st.len();
        let nb = self.bed.st.base_count();
        let width = self.bed.st.def.width;
        let periodic = self.bed.st.dims.periodic;
        let mut ke = 0.0;
        let mut vmax2 = 0.0f64;
        // Safety net: the alert distance assumes |V_{k+1}| <= v_max + g h, which a converged
        // solve keeps (contact impulses dissipate; design note §2). An unconverged solve can
        // break it; such a velocity is scaled down to that bound (counted) so that no disk jumps
        // past a contact it was never tested against.
        let vlim = u.vmax + u.g * u.h;
        let mut clamped = 0u32;
        let ss = sleep_steps(&self.st.def);
        for k in nb..len {
            let b = &mut self.bodies[k];
            if b.fixed != 0 || b.is_asleep(ss) {
                continue;
            }
            let s2 = b.vx * b.vx + b.vy * b.vy;
            if s2 > vlim * vlim {
                let f = vlim / libm::sqrt(s2);
                b.vx *= f;
                b.vy *= f;
                clamped += 1;
            }
            let d = &mut self.bed.disks[k];
            d.x += c * b.vx;
            d.y += c * b.vy;
            b.ux += c * b.vx;
            b.uy += c * b.vy;
            b.angle += c * b.w;
            let (im, ii) = inv_mass(self.st.def.density, d.r);
            let v2 = b.vx * b.vx + b.vy * b.vy;
            let wr2 = b.w * b.w * d.r * d.r;
            ke += 0.5 * (v2 / im + b.w * b.w / ii);
            vmax2 = vmax2.max(v2).max(wr2);
        }
        if u.projection > 0.0 {
            self.project(na);
        }
        // Overlaps at the end of the step, before wrapping (the image offsets are still valid).
        let disks = &*self.bed.disks;
        let mut pen = 0.0f64;
        let (mut active, mut rolling) = (0u32, 0u32);
        // Merge of the solved slots (key order) with the frozen contacts (key order, in
        // `contacts[na..n]`): output position o = ia + (jf - na) <= jf, so no frozen contact is
        // overwritten before it is read. Without sleeping na = n and this is a copy.
        // Sleeping: the bodies' scratch collects the balance (`update_sleep`); a loaded contact
        // the projection has not closed yet, or an overlap, marks both its disks as not ready
        // to sleep (−∞ in the load sum, which the normal impulses added to it keep; not NaN,
        // which would make the scratch, and so `Body`'s `==`, differ from itself), so that a
        // sleeping disk's contacts are closed ones.
        if ss > 0 {
            for b in self.bodies[nb..len].iter_mut() {
                b.work = [0.0; WORK];
            }
        }
        #[cfg(feature = "sleep")]
        let touch = u.touch;
        let mut jf = na;
        let mut ia = 0usize;
        for o in 0..n {
            // (Without the `sleep` feature there are no frozen contacts: a constant, so that the
            // merge compiles to the copy.)
            let take_slot = !cfg!(feature = "sleep")
                || (ia < na && {
                    let s = &self.slots[ia];
                    jf >= n || slot_key(s) < self.contacts[jf].key()
                });
            let out = if take_slot {
                let s = &self.slots[ia];
                ia += 1;
                let da = disks[s.a as usize];
                let gap = match s.b {
                    WALL_LEFT => da.x - da.r,
                    WALL_RIGHT => width - da.x - da.r,
                    FLOOR => da.y - da.r,
                    b => {
                        let db = disks[b as usize];
                        let dx = da.x - (db.x + s.off);
                        let dy = da.y - db.y;
                        libm::sqrt(dx * dx + dy * dy) - da.r - db.r
                    }
                };
                pen = pen.max(-gap);
                let [pn, _, m] = s.p;
                #[cfg(feature = "sleep")]
                if ss > 0 {
                    // Not ready to sleep: a loaded contact still open, or any overlap beyond
                    // the touch zone (a frozen contact is never projected).
                    let rr = s.ra + if s.rb > 0.0 { s.rb } else { s.ra };
                    if (pn > 0.0 && gap > touch * rr) || gap < -touch * rr {
                        self.bodies[s.a as usize].work[3] = f64::NEG_INFINITY;
                        if s.b < WALL_LEFT {
                            self.bodies[s.b as usize].work[3] = f64::NEG_INFINITY;
                        }
                    }
                }
                if pn > 0.0 {
                    active += 1;
                    let bound = s.law.k_roll * pn;
                    if bound.is_finite() && m.abs() >= (1.0 - 1e-9) * bound {
                        rolling += 1;
                    }
                }
                slot_contact(s)
            } else {
                // Frozen: both bodies unmoved, so the gap is the detected one.
                let c = self.contacts[jf];
                jf += 1;
                pen = pen.max(-c.gap);
                if c.pn > 0.0 {
                    active += 1;
                    let ra = disks[c.i as usize].r;
                    let rb = if c.j < WALL_LEFT {
                        disks[c.j as usize].r
                    } else {
                        0.0
                    };
                    let bound = law_for(&self.st.def, &u, c.j, ra, rb).k_roll * c.pn;
                    if bound.is_finite() && c.m.abs() >= (1.0 - 1e-9) * bound {
                        rolling += 1;
                    }
                }
                c
            };
            self.contacts[o] = out;
        }
        if ss > 0 {
            #[cfg(feature = "sleep")]
            self.update_sleep(n);
        } else {
            for b in self.bodies[nb..len].iter_mut() {
                if b.rest != 0 {
                    b.rest = 0;
                }
            }
        }
        if periodic {
            for d in self.bed.disks[nb..len].iter_mut() {
                d.x = wrap_pos(d.x, width);
            }
        } else {
            // Walls: a disk pushed past a wall by round-off stays in the grid's column range.
            for d in self.bed.disks[nb..len].iter_mut() {
                if d.x < 0.0 {
                    d.x = 0.0;
                } else if d.x > width {
                    d.x = width;
                }
            }
        }
        GridMut {
            dims: self.bed.st.dims,
            words: self.bed.grid,
            next: self.bed.next,
        }
        .rebuild(self.bed.disks, len);
        self.st.n_contacts = n as u32;
        let mg = u.mass_mean * u.g;
        let max_speed = libm::sqrt(vmax2) * self.st.def.diameter_m;
        let stats = StepStats {
            residual: res,
            residual_max: res_max,
            penetration_max: pen,
            kinetic_energy: ke / mg,
            max_speed,
            sweeps,
            contacts: n as u32,
            active,
            rolling,
            converged: converged as u32,
            stalled: (outcome == Solved::Stalled) as u32,
            clamped,
            krylov_iterations: 0,
        };
        self.count(&stats);
        self.st.last = stats;
        stats
    }

    /// The counters and the quiet-step count after a step with these stats.
    fn count(&mut self, stats: &StepStats) {
        let k = &mut self.st.counters;
        k.steps += 1;
        k.sweeps += stats.sweeps as u64;
        if stats.converged == 0 {
            k.unconverged_steps += 1;
        }
        if stats.stalled != 0 {
            k.stalled_steps += 1;
        }
        k.speed_clamps += stats.clamped as u64;
        if stats.max_speed < self.st.def.settle.speed * self.st.def.v_max {
            self.st.quiet = self.st.quiet.saturating_add(1);
        } else {
            self.st.quiet = 0;
        }
    }

    /// True if sleeping is on and every mobile disk is asleep (scans until the first awake
    /// one; false at once without sleeping).
    fn all_asleep(&self) -> bool {
        let ss = sleep_steps(&self.st.def);
        let (nb, len) = (self.bed.st.base_count(), self.bed.st.len());
        ss > 0
            && self.bodies[nb..len]
                .iter()
                .all(|b| b.fixed != 0 || b.is_asleep(ss))
    }
}

/// `SolverDef::sleep_steps`, or 0 (sleeping off) in a build without the `sleep` feature, where
/// the constant lets the compiler drop the sleeping code from the step.
#[inline(always)]
/// Whether the move (dx, dy) keeps the body's displacement from X_pred (its scratch
/// `work[0..2]` during the projection) within the travel budget, `reach2` squared.
fn fits(b: &super::state::Body, dx: f64, dy: f64, reach2: f64) -> bool {
    let (ex, ey) = (b.work[0] + dx, b.work[1] + dy);
    ex * ex + ey * ey <= reach2
}

/// How far the body can still move along the unit direction (ux, uy) within the travel budget:
/// the positive root s of |w + s u|² = reach2 (0 if it is at or beyond the boundary).
fn room(b: &super::state::Body, ux: f64, uy: f64, reach2: f64) -> f64 {
    let (wx, wy) = (b.work[0], b.work[1]);
    let left = reach2 - (wx * wx + wy * wy);
    if left.is_nan() || left <= 0.0 {
        return 0.0;
    }
    // s² + 2 hb s - left = 0: the positive root, in the form without cancellation.
    let hb = wx * ux + wy * uy;
    let sq = libm::sqrt(hb * hb + left);
    if hb > 0.0 { left / (hb + sq) } else { sq - hb }
}

/// `p` projected onto the cones of `law`: |P_t| <= mu_s P_n and |M| <= k_roll P_n (both 0
/// unless P_n > 0). An impulse inside them comes back bit for bit.
fn onto_cones(p: [f64; 3], law: &Law) -> [f64; 3] {
    if p[0] > 0.0 {
        [
            p[0],
            clamp_sym(p[1], law.mu_s * p[0]),
            clamp_sym(p[2], law.k_roll * p[0]),
        ]
    } else if p[1] == 0.0 && p[2] == 0.0 {
        p
    } else {
        [p[0], 0.0, 0.0]
    }
}

fn sleep_steps(d: &super::def::CdDef) -> u32 {
    if cfg!(feature = "sleep") {
        d.solver.sleep_steps
    } else {
        0
    }
}

/// The stored contact of a slot: indices, frame, detection gap, impulse and case.
#[inline]
fn slot_contact(s: &Slot) -> CdContact {
    CdContact {
        i: s.a,
        j: s.b,
        image: s.image,
        case: s.case,
        nx: s.nx,
        ny: s.ny,
        gap: s.gap,
        pn: s.p[0],
        pt: s.p[1],
        m: s.p[2],
    }
}

/// The contact-list key of a slot (`CdContact::key`): (the outer index of detection, the
/// inner index or wall code, the image as seen from the outer disk).
#[inline]
fn slot_key(s: &Slot) -> (u32, u32, i32) {
    let outer = if s.b >= WALL_LEFT { s.a } else { s.a.max(s.b) };
    (outer, s.key_lo, s.key_s)
}

/// Relaxed impulse ω P + (1 - ω) P_old projected on the admissible set of the law
/// (P_n >= 0, |M| <= k P_n, |P_t| <= mu_s P_n); a convex combination (ω <= 1) is already
/// admissible (design note §6.4).
#[inline]
fn relax(p: [f64; 3], old: [f64; 3], omega: f64, law: &Law) -> [f64; 3] {
    let mut r = [
        omega * p[0] + (1.0 - omega) * old[0],
        omega * p[1] + (1.0 - omega) * old[1],
        omega * p[2] + (1.0 - omega) * old[2],
    ];
    if r[0] <= 0.0 {
        return [0.0; 3];
    }
    let bm = law.k_roll * r[0];
    r[2] = clamp_sym(r[2], bm);
    if law.mu_s != f64::INFINITY {
        let a = law.mu_s * r[0];
        r[1] = clamp_sym(r[1], a);
    }
    r
}

/// The shock phase's gate for one overlapping pair of mobile disks (candidate a, antagonist b,
/// normal from b to a with vertical component `ny`, inverse masses as in the slot): a stacked
/// pair (normal more than 30° from horizontal) whose upper disk is the heavier. Not a sleeping
/// candidate on top (zero inverse mass in its slot: it stays put, and the mass weights give the
/// whole move to the disk below); counted as heavier, it sent every sleeping deposition of
/// equal disks through the shock phase (session 15: 2.4× the CG iterations at θ_c = 90°).
#[inline]
fn heavier_on_top(ny: f64, im_a: f64, im_b: f64) -> bool {
    let im_up = if ny > 0.0 { im_a } else { im_b };
    ny.abs() > SHOCK_LEVEL_NY && im_up > 0.0 && im_up < im_a.max(im_b)
}

/// `Case` from its stored code (for readers).
pub(crate) fn case_of(code: u32) -> Case {
    Case::ALL.get(code as usize).copied().unwrap_or(Case::Open)
}

#[cfg(test)]
mod tests {
    use super::super::state::Body;
    use super::*;

    /// The shock phase is for a heavier disk on a lighter one, nothing else: not equal disks,
    /// not a light disk on a heavy one, not a side-by-side pair, and not a sleeping disk (zero
    /// inverse mass in the slot) on an awake one, above or below.
    #[test]
    fn shock_gate_opens_only_under_a_heavier_disk() {
        let (light, heavy) = (1.0, 1e-3);
        let up = 0.9; // normal from b to a: a above b
        assert!(heavier_on_top(up, heavy, light));
        assert!(heavier_on_top(-up, light, heavy));
        assert!(!heavier_on_top(up, light, heavy));
        assert!(!heavier_on_top(-up, heavy, light));
        assert!(!heavier_on_top(up, light, light));
        assert!(!heavier_on_top(-up, heavy, heavy));
        assert!(!heavier_on_top(0.3, heavy, light), "side by side");
        assert!(!heavier_on_top(up, 0.0, light), "sleeping candidate on top");
        assert!(!heavier_on_top(-up, 0.0, light), "sleeping candidate below");
    }

    /// The block W of a slot must be the velocity response of `local_u` to `apply` (W = H M⁻¹
    /// Hᵀ, design note §6.2), for mobile and fixed antagonists, unequal radii, any frame.
    #[test]
    fn block_is_the_response_of_apply() {
        let mut seed = 12345u64;
        let mut rnd = || lcg(&mut seed);
        for trial in 0..200 {
            let ang = 6.3 * rnd();
            let (ra, rb) = (0.3 + 0.4 * rnd(), 0.3 + 0.4 * rnd());
            let b_mobile = trial % 3 != 0;
            let density = 0.5 + rnd();
            let s = pair_slot(0, b_mobile.then_some(1), ang, ra, rb, density, density);
            let mut bodies = [Body::ZERO; 2];
            bodies[0].vx = rnd() - 0.5;
            bodies[0].w = rnd() - 0.5;
            bodies[1].vy = rnd() - 0.5;
            bodies[1].w = rnd() - 0.5;
            let blk = *s.prep.block();
            for col in 0..3 {
                let mut e = [0.0; 3];
                e[col] = 1.0;
                let u0 = CdMut::local_u(&bodies, &s);
                let mut b2 = bodies;
                CdMut::apply(&mut b2, &s, e);
                let u1 = CdMut::local_u(&b2, &s);
                let w = blk.apply(e);
                for row in 0..3 {
                    let du = u1[row] - u0[row];
                    assert!(
                        (du - w[row]).abs() < 1e-12 * (1.0 + w[row].abs()),
                        "trial {trial} col {col} row {row}: {du} vs {}",
                        w[row]
                    );
                }
            }
        }
    }

    /// A deterministic uniform number in [0, 1) for the tests.
    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    #[cfg(feature = "tree")]
    /// A slot between candidate `a` and antagonist `b` (`None`: a fixed body, index 999) with
    /// normal angle `ang` from the vertical, as detection makes it (key owned by `a`).
    fn tree_slot(a: u32, b: Option<u32>, ang: f64, ra: f64, rb: f64, density: f64) -> Slot {
        pair_slot(a, b, ang, ra, rb, density, density)
    }

    /// A slot between candidate `a` and antagonist `b` (`None`: a fixed body, index 999) with
    /// normal angle `ang` from the vertical and densities `da`, `db`, fully active, as
    /// detection makes it (key owned by `a`).
    fn pair_slot(a: u32, b: Option<u32>, ang: f64, ra: f64, rb: f64, da: f64, db: f64) -> Slot {
        let (im_a, ii_a) = inv_mass(da, ra);
        let (im_b, ii_b) = if b.is_some() {
            inv_mass(db, rb)
        } else {
            (0.0, 0.0)
        };
        let bi = b.unwrap_or(999);
        Slot {
            a,
            b: bi,
            key_lo: bi,
            b_mobile: b.is_some() as u32,
            nx: libm::sin(ang),
            ny: libm::cos(ang),
            ra,
            rb,
            im_a,
            ii_a,
            im_b,
            ii_b,
            kmask: 0b111,
            prep: Block::for_pair(im_a, ii_a, ra, im_b, ii_b, rb).prepare(),
            ..Slot::ZERO
        }
    }

    /// The tree solve is W_TT⁻¹ exactly: applying its z to bodies at rest (`apply`) gives back
    /// r as the local velocities of the tree contacts (`local_u`), on random forests of unequal
    /// disks with extra, non-tree contacts; and it leaves the bodies' scratch at zero.
    #[cfg(feature = "tree")]
    #[test]
    fn tree_apply_inverts_the_tree_block() {
        let mut seed = 99u64;
        for trial in 0..100 {
            let nb = 2 + trial % 30;
            let mut slots = heapless::Vec::<Slot, 128>::new();
            let r: [f64; 32] = core::array::from_fn(|_| 0.2 + 0.6 * lcg(&mut seed));
            let dens: [f64; 32] = core::array::from_fn(|_| 0.5 + 2.0 * lcg(&mut seed));
            for a in 0..nb as u32 {
                // One fixed support for a few disks, else a lower-index one; a second
                // contact to another lower disk or to a fixed body, left out of the tree.
                let parent = if a == 0 || lcg(&mut seed) < 0.15 {
                    None
                } else {
                    Some((lcg(&mut seed) * a as f64) as u32)
                };
                let ang = 1.4 * (lcg(&mut seed) - 0.5);
                let (ai, pi) = (a as usize, parent.map_or(0, |b| b as usize));
                let mut s = pair_slot(a, parent, ang, r[ai], r[pi], dens[ai], dens[pi]);
                s.kmask |= TREE;
                slots.push(s).unwrap();
                if a > 0 && lcg(&mut seed) < 0.5 {
                    let other = (lcg(&mut seed) * a as f64) as u32;
                    let o = other as usize;
                    let extra =
                        pair_slot(a, Some(other), ang + 0.8, r[ai], r[o], dens[ai], dens[o]);
                    slots.push(extra).unwrap();
                }
            }
            for s in slots.iter_mut() {
                s.kr = core::array::from_fn(|_| lcg(&mut seed) - 0.5);
            }
            let mut bodies = [Body::ZERO; 32];
            let rz = CdMut::tree_apply(&mut slots, &mut bodies, true);
            assert!(
                bodies.iter().all(|b| b.work == [0.0; WORK]),
                "scratch left dirty"
            );
            let mut v = [Body::ZERO; 32];
            let mut rz_check = 0.0;
            for s in slots.iter().filter(|s| s.kmask & TREE != 0) {
                CdMut::apply(&mut v, s, s.kw);
                rz_check += s.kr.iter().zip(s.kw).map(|(r, z)| r * z).sum::<f64>();
            }
            assert!((rz - rz_check).abs() <= 1e-12 * rz_check.abs().max(1.0));
            for (k, s) in slots
                .iter()
                .enumerate()
                .filter(|(_, s)| s.kmask & TREE != 0)
            {
                let u = CdMut::local_u(&v, s);
                for (c, (u, r)) in u.iter().zip(s.kr).enumerate() {
                    assert!(
                        (u - r).abs() < 1e-9 * (1.0 + r.abs()),
                        "trial {trial} slot {k} component {c}: {u} vs {r}"
                    );
                }
            }
        }
    }

    /// The tree takes, per candidate, the most upright fully active contact whose antagonist
    /// is fixed or already in the tree; a disk supported only by disks outside the tree, only
    /// by a contact at the rolling bound, or asleep (zero inverse mass) stays out.
    #[cfg(feature = "tree")]
    #[test]
    fn tree_build_picks_upright_reachable_supports() {
        let mut slots = [
            // disk 0 on the base (fixed), two contacts: the upright one (0.1 rad) wins.
            tree_slot(0, None, 0.6, 0.5, 0.5, 1.0),
            tree_slot(0, None, 0.1, 0.5, 0.5, 1.0),
            // disk 1: its only contact (to 0) is at the rolling bound: out.
            Slot {
                kmask: 0b011,
                ..tree_slot(1, Some(0), 0.0, 0.5, 0.5, 1.0)
            },
            // disk 2 on disk 1 (out of the tree) and, less upright, on disk 0: 2 -> 0.
            tree_slot(2, Some(1), 0.0, 0.5, 0.5, 1.0),
            tree_slot(2, Some(0), 0.5, 0.5, 0.5, 1.0),
            // disk 3 only on disk 1: out.
            tree_slot(3, Some(1), 0.0, 0.5, 0.5, 1.0),
            // disk 4 asleep (zero inverse mass in its slot): out.
            Slot {
                im_a: 0.0,
                ii_a: 0.0,
                ..tree_slot(4, None, 0.0, 0.5, 0.5, 1.0)
            },
        ];
        let mut bodies = [Body::ZERO; 5];
        CdMut::tree_build(&mut slots, &mut bodies);
        let tree: heapless::Vec<usize, 8> = (0..slots.len())
            .filter(|&k| slots[k].kmask & TREE != 0)
            .collect();
        assert_eq!(tree.as_slice(), &[1, 4]);
        assert_eq!(bodies[0].work[0], 1.0);
        assert_eq!(bodies[2].work[0], 1.0);
        for k in [1, 3, 4] {
            assert_eq!(bodies[k].work[0], 0.0, "disk {k}");
        }
    }

    #[cfg(feature = "tree")]
    /// A contact carrying load with rolling blocked (fully active): p_n = 1, closed.
    fn loaded(mut s: Slot) -> Slot {
        s.p = [1.0, 0.0, 0.0];
        s.law = Law {
            k_roll: 1e3,
            mu_s: f64::INFINITY,
        };
        s
    }

    #[cfg(feature = "tree")]
    /// Bodies moving (a mobile disk per index) so the correction has work to do.
    fn moving(n: usize) -> [Body; 4] {
        let mut b = [Body::ZERO; 4];
        for (k, b) in b.iter_mut().enumerate().take(n) {
            b.vx = 0.3 - 0.2 * k as f64;
            b.vy = -1.0 + 0.1 * k as f64;
            b.w = 0.2 * (k as f64 - 1.0);
        }
        b
    }

    /// On a chain of single supports (fixed, 0, 1, 2: isostatic) the tree is the whole active
    /// set, so the tree-preconditioned correction is W⁻¹ and stops after one iteration with
    /// every local velocity zero; block Jacobi needs more.
    #[cfg(feature = "tree")]
    #[test]
    fn krylov_with_the_tree_solves_an_isostatic_chain_in_one_iteration() {
        let chain = [
            loaded(tree_slot(0, None, 0.2, 0.5, 0.5, 1.0)),
            loaded(tree_slot(1, Some(0), -0.4, 0.4, 0.5, 1.0)),
            loaded(tree_slot(2, Some(1), 0.5, 0.6, 0.4, 1.0)),
        ];
        for (tree, max_iters) in [(true, 1), (false, 60)] {
            let mut slots = chain;
            let mut bodies = moving(3);
            let iters = CdMut::krylov(&mut slots, &mut bodies, 60, 1e-8, tree);
            assert!(
                iters >= 1 && iters <= max_iters,
                "tree {tree}: {iters} iterations"
            );
            if tree {
                assert!(slots.iter().all(|s| s.kmask & TREE != 0));
                for s in &slots {
                    let u = CdMut::local_u(&bodies, s);
                    assert!(u.iter().all(|x| x.abs() < 1e-12), "{u:?}");
                }
            } else {
                assert!(iters > 1, "block Jacobi is not exact on a chain");
            }
        }
    }

    /// On a hyperstatic active set (a disk in the pocket of two fixed disks, another on it:
    /// three fully active contacts, two owners) the isostatic test rules the tree out, and the
    /// correction is block Jacobi's to the bit.
    #[cfg(feature = "tree")]
    #[test]
    fn krylov_falls_back_to_block_jacobi_on_a_hyperstatic_set() {
        let pocket = [
            loaded(tree_slot(0, None, -0.5, 0.5, 0.5, 1.0)),
            loaded(tree_slot(0, None, 0.5, 0.5, 0.5, 1.0)),
            loaded(tree_slot(1, Some(0), 0.1, 0.5, 0.5, 1.0)),
        ];
        let run = |tree: bool| {
            let mut slots = pocket;
            let mut bodies = moving(2);
            let iters = CdMut::krylov(&mut slots, &mut bodies, 60, 1e-8, tree);
            (iters, slots, bodies)
        };
        let (ti, ts, tb) = run(true);
        let (ji, js, jb) = run(false);
        assert!(ti > 0 && ti == ji);
        assert!(ts.iter().all(|s| s.kmask & TREE == 0));
        for (t, j) in ts.iter().zip(&js) {
            assert_eq!(t.p.map(f64::to_bits), j.p.map(f64::to_bits));
        }
        for (t, j) in tb.iter().zip(&jb) {
            assert_eq!(
                [t.vx, t.vy, t.w].map(f64::to_bits),
                [j.vx, j.vy, j.w].map(f64::to_bits)
            );
            assert_eq!(t.work, [0.0; WORK], "scratch left dirty");
        }
    }
}
