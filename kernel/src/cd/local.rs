// SPDX-License-Identifier: MIT OR Apache-2.0
//! Exact local solver for one 2D disk–disk contact with rolling friction.
//!
//! Unknowns: the impulse `P = (P_n, P_t, M)` of one contact over one time step (normal impulse,
//! tangential impulse, impulsive couple). Local velocity `u = (u_n, u_t, u_r)`.
//!
//! Sources cited in the formulas below:
//! - "note §6.x": `shared/design/contact-dynamics.md`, section 6.x;
//! - "paper eq. (n)": `shared/seed/000_3d22c8aa6b48fa3b.txt`, section II.B, equation (n).
//!
//! Conventions (note §6.1): disk `i` is the candidate, `j` the antagonist; `n` points from `j` to
//! `i`, `t = (-n_y, n_x)`;
//! `u_n = n·(v_i - v_j)`, `u_t = t·(v_i - v_j) - r_i ω_i - r_j ω_j`, `u_r = ω_i - ω_j` (the paper's
//! `ω_ij`). The impulse on `i` is `P_n n + P_t t` at the contact point plus the couple `M`; its
//! angular impulse is `-r_i P_t + M`; `j` receives the opposite force, angular impulse
//! `-r_j P_t - M`.
//!
//! # Laws (note §6.3, paper eq. (3))
//! - Signorini: `u_n >= 0`, `P_n >= 0`, `u_n P_n = 0` (`u_n` includes the gap term of `q_n`).
//! - Tangential, `mu_s = ∞` (the paper's CD runs, θ_s = 90°): `u_t = 0` while `P_n > 0`,
//!   `P_t = 0` when `P_n = 0`.
//! - Tangential, finite `mu_s` (Coulomb): `|P_t| <= mu_s P_n`, `|P_t| < mu_s P_n ⇒ u_t = 0`,
//!   `u_t ≠ 0 ⇒ P_t = -mu_s P_n sign(u_t)`.
//! - Rolling (paper eq. (3) with `M` held at its threshold while rolling):
//!   `|M| <= k P_n`, `|M| < k P_n ⇒ u_r = 0`, `u_r ≠ 0 ⇒ M = -k P_n sign(u_r)`, where
//!   `k = mu_r ρ` and the paper's rolling radius is `ρ = r_i` (note §6.5 option (a)).
//!
//! # Why the closed form is exact and unique
//! 1. The normal row decouples (`W_nt = W_nr = 0` for disks, note §6.2): `u_n = W_nn P_n + q_n`,
//!    so Signorini alone gives `P_n = max(0, -q_n / W_nn)` (note §6.4).
//! 2. With `P_n` fixed, both friction laws say `-u_t ∈ N_[-a,a](P_t)` and
//!    `-u_r ∈ N_[-b,b](M)` with `a = mu_s P_n`, `b = k P_n`. Writing `x = (P_t, M)`,
//!    `A = [[W_tt, W_tr], [W_tr, W_rr]]`, `c = (q_t, q_r)`, this is `-(A x + c) ∈ N_B(x)` on the
//!    box `B = [-a,a] × [-b,b]`: the KKT system of the strictly convex QP
//!    `min ½ xᵀA x + cᵀx` over `B`. `A` is symmetric positive definite (a sum over the mobile
//!    bodies of `[[1/m + r²/I, ±r/I], [±r/I, 1/I]]`, each of determinant `1/(m I) > 0`,
//!    note §6.2), so the solution exists and is unique; among the 9 active-set combinations
//!    (interior, 4 edges, 4 corners) exactly one point satisfies the KKT conditions.
//! 3. The 9 combinations collapse to two 1D clamps. Let `φ(s) = min_{|y|<=b} f(s, y)`. Partial
//!    minimization of a strictly convex function over a convex set is strictly convex, and by
//!    Danskin's theorem `φ` is C¹ with `φ'(s) = u_t(s, y(s))`,
//!    `y(s) = clamp(-(q_r + W_tr s) / W_rr, ±b)`. The unconstrained minimizer `s*` of `φ` is the
//!    no-slip solution of note §6.4 (`u_t = 0` with the rolling clamp). A strictly convex 1D
//!    function decreases left of its minimizer and increases right of it, so
//!    `P_t = clamp(s*, ±a)` and then `M = y(P_t)`. If `s* > a`, `φ'(a) < 0`, i.e. `u_t < 0`
//!    strictly: sliding with `P_t = +a = -mu_s P_n sign(u_t)` (and symmetrically for `s* < -a`).
//!    The tests enumerate all 9 active sets independently and check that the one satisfying KKT
//!    is this point.
//!
//! # Preconditions
//! Every input must be finite except `Law::k_roll` and `Law::mu_s`, which may be `+∞`; both are
//! `>= 0`. The block must be positive definite (at least one mobile body with finite, nonzero
//! inertia: `W_nn > 0`, `W_tt > 0`, `W_rr W_tt > W_tr²`). The caller validates; NaN input gives
//! unspecified (but memory-safe, non-panicking) output.

/// Delassus block `W = H M⁻¹ Hᵀ` of one disk–disk contact in the local frame `(n, t, r)`.
///
/// For disks `W_nt = W_nr = 0` (note §6.2), so only four entries are stored:
/// `W = [[wnn, 0, 0], [0, wtt, wtr], [0, wtr, wrr]]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Block {
    /// `W_nn = 1/m_i + 1/m_j` (note §6.2).
    pub wnn: f64,
    /// `W_tt = 1/m_i + 1/m_j + r_i²/I_i + r_j²/I_j` (note §6.2).
    pub wtt: f64,
    /// `W_tr = W_rt = -r_i/I_i + r_j/I_j` (note §6.2).
    pub wtr: f64,
    /// `W_rr = 1/I_i + 1/I_j` (note §6.2).
    pub wrr: f64,
}

impl Block {
    /// Closed-form block of note §6.2 from inverse masses, inverse inertias and radii.
    ///
    /// A fixed body has `inv_m = inv_i = 0`, which drops its terms with no special case.
    /// Either body may be the fixed one (the conventions of note §6.1 still hold).
    #[inline]
    pub fn for_pair(
        inv_m_i: f64,
        inv_i_i: f64,
        r_i: f64,
        inv_m_j: f64,
        inv_i_j: f64,
        r_j: f64,
    ) -> Self {
        // note §6.2: W = H_i M_i⁻¹ H_iᵀ + H_j M_j⁻¹ H_jᵀ with the H blocks of note §6.1.
        let wnn = inv_m_i + inv_m_j;
        Block {
            wnn,
            wtt: wnn + r_i * r_i * inv_i_i + r_j * r_j * inv_i_j,
            wtr: r_j * inv_i_j - r_i * inv_i_i,
            wrr: inv_i_i + inv_i_j,
        }
    }

    /// The product `W P` (velocity change caused by the impulse `P` of this contact alone).
    #[inline]
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        [
            self.wnn * p[0],
            self.wtt * p[1] + self.wtr * p[2],
            self.wtr * p[1] + self.wrr * p[2],
        ]
    }

    /// Schur complement `S = W_rr - W_tr² / W_tt > 0` of the `(t, r)` sub-block (note §6.4):
    /// the rolling compliance once `u_t = 0` is enforced.
    ///
    /// For uniform disks the subtraction loses at most a factor 3 of relative precision
    /// (`W_tr² <= (2/3) W_tt W_rr`), so no cancellation-free form is needed.
    #[inline]
    pub fn schur(&self) -> f64 {
        self.wrr - self.wtr * self.wtr / self.wtt
    }

    /// Precomputes the reciprocals used by [`solve_prepared`] (once per contact per step).
    #[inline]
    pub fn prepare(&self) -> Prepared {
        let inv_wtt = 1.0 / self.wtt;
        let tr = self.wtr * inv_wtt;
        Prepared {
            block: *self,
            inv_wnn: 1.0 / self.wnn,
            inv_wtt,
            tr,
            // note §6.4: S = W_rr - W_tr²/W_tt.
            inv_s: 1.0 / (self.wrr - self.wtr * tr),
            inv_wrr: 1.0 / self.wrr,
        }
    }
}

/// A [`Block`] with its reciprocals precomputed, for the sweep's hot loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prepared {
    block: Block,
    inv_wnn: f64,
    inv_wtt: f64,
    /// `W_tr / W_tt`.
    tr: f64,
    /// `1 / S`, `S = W_rr - W_tr²/W_tt`.
    inv_s: f64,
    inv_wrr: f64,
}

impl Prepared {
    /// An all-zero placeholder (not a valid block; only to fill unused storage).
    pub const ZERO: Prepared = Prepared {
        block: Block {
            wnn: 0.0,
            wtt: 0.0,
            wtr: 0.0,
            wrr: 0.0,
        },
        inv_wnn: 0.0,
        inv_wtt: 0.0,
        tr: 0.0,
        inv_s: 0.0,
        inv_wrr: 0.0,
    };

    /// The block this was prepared from.
    #[inline]
    pub fn block(&self) -> &Block {
        &self.block
    }
}

/// Contact law of one contact: rolling bound and sliding friction coefficient.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Law {
    /// Rolling bound per unit normal impulse, a length: `k = mu_r ρ`, the paper's eq. (3)
    /// `|M| <= mu_r r_i N` giving `ρ = r_i`. `0` is free rolling (`mu_r = 0`), `f64::INFINITY`
    /// forbids rolling.
    pub k_roll: f64,
    /// Sliding (Coulomb) friction coefficient `mu_s = tan θ_s`; `f64::INFINITY` forbids sliding,
    /// the paper's setting (θ_s = 90°, section II.B). `0` is frictionless.
    pub mu_s: f64,
}

impl Law {
    /// The paper's CD law (section II.B): no sliding, rolling bound `mu_r r_i`
    /// (eq. (3), `mu_r = tan θ_c`).
    #[inline]
    pub const fn paper(mu_r: f64, r_i: f64) -> Self {
        Law {
            k_roll: mu_r * r_i,
            mu_s: f64::INFINITY,
        }
    }
}

/// Which branch of the laws the solution is on.
///
/// `Pos`/`Neg` name the sign of the *relative velocity* that remains (`u_t` for `Slide`, `u_r`
/// for `Roll`); the impulse then sits at the opposite bound (`P_t = ∓mu_s P_n`, `M = ∓k P_n`).
/// For `Slide*` cases `mu_s` is finite.
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Case {
    /// `P = 0`, contact open (`q_n >= 0`).
    Open = 0,
    /// `P_n > 0`, `u = 0`: no sliding, no rolling, `|M| <= k P_n`, `|P_t| <= mu_s P_n`.
    Stick = 1,
    /// Rolling with `u_r > 0`, `M = -k P_n`; `u_t = 0`.
    RollPos = 2,
    /// Rolling with `u_r < 0`, `M = +k P_n`; `u_t = 0`.
    RollNeg = 3,
    /// Sliding with `u_t > 0`, `P_t = -mu_s P_n`; `u_r = 0`.
    SlidePos = 4,
    /// Sliding with `u_t < 0`, `P_t = +mu_s P_n`; `u_r = 0`.
    SlideNeg = 5,
    /// `u_t > 0`, `u_r > 0`: `P_t = -mu_s P_n`, `M = -k P_n`.
    SlidePosRollPos = 6,
    /// `u_t > 0`, `u_r < 0`: `P_t = -mu_s P_n`, `M = +k P_n`.
    SlidePosRollNeg = 7,
    /// `u_t < 0`, `u_r > 0`: `P_t = +mu_s P_n`, `M = -k P_n`.
    SlideNegRollPos = 8,
    /// `u_t < 0`, `u_r < 0`: `P_t = +mu_s P_n`, `M = +k P_n`.
    SlideNegRollNeg = 9,
}

impl Case {
    /// Every case, in `repr(u8)` order.
    pub const ALL: [Case; 10] = [
        Case::Open,
        Case::Stick,
        Case::RollPos,
        Case::RollNeg,
        Case::SlidePos,
        Case::SlideNeg,
        Case::SlidePosRollPos,
        Case::SlidePosRollNeg,
        Case::SlideNegRollPos,
        Case::SlideNegRollNeg,
    ];

    /// Sign of the remaining relative velocity `(sign u_t, sign u_r)`, each in `{-1, 0, 1}`
    /// (`(0, 0)` for `Open` and `Stick`).
    #[inline]
    pub const fn signs(self) -> (i8, i8) {
        match self {
            Case::Open | Case::Stick => (0, 0),
            Case::RollPos => (0, 1),
            Case::RollNeg => (0, -1),
            Case::SlidePos => (1, 0),
            Case::SlideNeg => (-1, 0),
            Case::SlidePosRollPos => (1, 1),
            Case::SlidePosRollNeg => (1, -1),
            Case::SlideNegRollPos => (-1, 1),
            Case::SlideNegRollNeg => (-1, -1),
        }
    }

    /// `true` when the contact rolls (`M` at its bound, `u_r ≠ 0`).
    #[inline]
    pub const fn is_rolling(self) -> bool {
        self.signs().1 != 0
    }

    /// `true` when the contact slides (`P_t` at its bound, `u_t ≠ 0`; finite `mu_s` only).
    #[inline]
    pub const fn is_sliding(self) -> bool {
        self.signs().0 != 0
    }
}

/// Clamp `x` to `[-bound, bound]` (`bound` may be `+∞`), returning the sign of the velocity
/// left over: `x` above the bound means the impulse stops at `+bound` and the velocity
/// `u = coef (bound - x)` (coef > 0) is negative.
#[inline(always)]
fn clamp_sign(x: f64, bound: f64) -> (f64, i8) {
    if x > bound {
        (bound, -1)
    } else if x < -bound {
        (-bound, 1)
    } else {
        (x, 0)
    }
}

/// Rolling cases with `u_t = 0` from the sign of `u_r`.
#[inline(always)]
const fn roll_case(sr: i8) -> Case {
    match sr {
        0 => Case::Stick,
        1 => Case::RollPos,
        _ => Case::RollNeg,
    }
}

/// Sliding cases from the signs of `u_t` (nonzero) and `u_r`.
#[inline(always)]
const fn slide_case(st: i8, sr: i8) -> Case {
    match (st > 0, sr) {
        (true, 0) => Case::SlidePos,
        (true, 1) => Case::SlidePosRollPos,
        (true, _) => Case::SlidePosRollNeg,
        (false, 0) => Case::SlideNeg,
        (false, 1) => Case::SlideNegRollPos,
        (false, _) => Case::SlideNegRollNeg,
    }
}

/// Exact local solve for one contact: returns `P = (P_n, P_t, M)` and its [`Case`].
///
/// `q = (q_n, q_t, q_r)` is the local velocity with this contact's own contribution removed,
/// plus the gap term in `q_n` (note §6.4); the solution makes `u = W P + q` satisfy the laws of
/// the module documentation. Same as `solve_prepared(&b.prepare(), law, q)`.
#[inline]
pub fn solve(b: &Block, law: &Law, q: [f64; 3]) -> ([f64; 3], Case) {
    solve_prepared(&b.prepare(), law, q)
}

/// [`solve`] with the block's reciprocals precomputed by [`Block::prepare`].
///
/// No division, no iteration. With `law.mu_s == f64::INFINITY` the sliding branch is never
/// entered (not even evaluated).
#[inline]
pub fn solve_prepared(p: &Prepared, law: &Law, q: [f64; 3]) -> ([f64; 3], Case) {
    let [qn, qt, qr] = q;
    // Signorini on the decoupled normal row (W_nt = W_nr = 0, note §6.2):
    // P_n = -q_n / W_nn if q_n < 0 (note §6.4). Testing P_n <= 0 rather than q_n >= 0 also
    // catches an underflow to 0, which would make k P_n = ∞·0 = NaN for k = ∞.
    let pn = -qn * p.inv_wnn;
    if pn <= 0.0 {
        return ([0.0; 3], Case::Open);
    }
    // Rolling bound, paper eq. (3): |M| <= mu_r r_i N, here k P_n (note §6.3).
    let bm = law.k_roll * pn;
    // note §6.4: with u_t = 0, P_t = -(q_t + W_tr M)/W_tt, u_r = S M + q̃_r,
    // q̃_r = q_r - W_tr q_t / W_tt, M* = -q̃_r / S, M = clamp(M*, ±k P_n).
    let m_star = -(qr - p.tr * qt) * p.inv_s;
    let (m, sr) = clamp_sign(m_star, bm);
    let pt = -(qt + p.block.wtr * m) * p.inv_wtt;
    if law.mu_s == f64::INFINITY {
        // No sliding (paper section II.B, θ_s = 90°): P_t is bilateral.
        return ([pn, pt, m], roll_case(sr));
    }
    // Finite mu_s: the no-slip P_t above is s* of the module docs (step 3); Coulomb bound
    // |P_t| <= mu_s P_n (paper section II.B, note §6.3 by analogy with eq. (3)).
    let a = law.mu_s * pn;
    if pt > a || pt < -a {
        return slide(p, pn, bm, a, pt, qr);
    }
    ([pn, pt, m], roll_case(sr))
}

/// Sliding branch (finite `mu_s`, `|s*| > mu_s P_n`): `P_t = clamp(s*, ±a)`, then the rolling
/// row alone: `M = clamp(-(q_r + W_tr P_t) / W_rr, ±b)` (module docs, step 3).
#[inline]
fn slide(p: &Prepared, pn: f64, bm: f64, a: f64, s_star: f64, qr: f64) -> ([f64; 3], Case) {
    #[cfg(test)]
    tests::note_slide_branch();
    let (pt, st) = clamp_sign(s_star, a);
    // u_r = W_tr P_t + W_rr M + q_r = 0 unless M hits ±k P_n.
    let (m, sr) = clamp_sign(-(qr + p.block.wtr * pt) * p.inv_wrr, bm);
    ([pn, pt, m], slide_case(st, sr))
}

/// Clamp to `[-bound, bound]`, `bound >= 0` possibly `+∞` (never panics, unlike `f64::clamp`).
#[inline(always)]
fn clamp(x: f64, bound: f64) -> f64 {
    clamp_sign(x, bound).0
}

/// Per-contact natural-map residual in velocity units; zero iff `P` satisfies the laws.
///
/// With `u = W P + q` and `D = diag(W_nn, W_tt, W_rr)`, each component is the natural map
/// `x - Π_C(x - u)` of the inclusion `-u ∈ N_C(P)` written for the scaled impulse `x = D P`
/// (note §6.6, with the diagonal scaling applied *inside* the projection so that both terms are
/// velocities; the zero set is unchanged because `D` is positive):
/// - `e_n = W_nn P_n - max(0, W_nn P_n - u_n)` (Signorini);
/// - `mu_s = ∞`: `e_t = u_t` if `P_n > 0`, else `W_tt P_t` (bilateral tangential, note §6.6);
/// - finite `mu_s`: `e_t = W_tt P_t - clamp(W_tt P_t - u_t, ±W_tt mu_s P_n⁺)` (Coulomb);
/// - `e_r = W_rr M - clamp(W_rr M - u_r, ±W_rr k P_n⁺)` (rolling, paper eq. (3));
///
/// where `P_n⁺ = max(P_n, 0)`; returns `sqrt(e_n² + e_t² + e_r²)`, an absolute value: divide
/// by a velocity scale such as `|q_free|` to make it relative.
#[inline]
pub fn residual(b: &Block, law: &Law, q: [f64; 3], p: [f64; 3]) -> f64 {
    libm::sqrt(residual2(b, law, q, p))
}

/// The square of [`residual`] (no square root: the solver's check sweep sums squares and
/// compares squares, and a software square root per contact cost 15 % of a deposition).
#[inline]
pub fn residual2(b: &Block, law: &Law, q: [f64; 3], p: [f64; 3]) -> f64 {
    let wp = b.apply(p);
    let u = [wp[0] + q[0], wp[1] + q[1], wp[2] + q[2]];
    let [pn, pt, m] = p;
    let xn = b.wnn * pn;
    let en = xn - (xn - u[0]).max(0.0);
    let pn_plus = pn.max(0.0);
    // Bound of a scaled impulse: coef·P_n⁺ times the diagonal entry, 0 when P_n⁺ = 0 so that an
    // infinite coefficient gives {0} and not ∞·0 = NaN.
    let bound = |w: f64, coef: f64| {
        if pn_plus > 0.0 {
            w * coef * pn_plus
        } else {
            0.0
        }
    };
    let et = if law.mu_s == f64::INFINITY {
        // The μ_s → ∞ limit of the Coulomb form below.
        if pn > 0.0 { u[1] } else { b.wtt * pt }
    } else {
        let xt = b.wtt * pt;
        xt - clamp(xt - u[1], bound(b.wtt, law.mu_s))
    };
    let xr = b.wrr * m;
    let er = xr - clamp(xr - u[2], bound(b.wrr, law.k_roll));
    en * en + et * et + er * er
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;
    use std::format;
    use std::string::String;
    use std::vec::Vec;

    std::thread_local! {
        static SLIDE_BRANCH_EVALS: Cell<u64> = const { Cell::new(0) };
    }

    /// Called by the sliding branch in test builds only.
    pub(super) fn note_slide_branch() {
        SLIDE_BRANCH_EVALS.with(|c| c.set(c.get() + 1));
    }

    fn slide_evals() -> u64 {
        SLIDE_BRANCH_EVALS.with(|c| c.get())
    }

    /// splitmix64.
    struct Rng(u64);

    impl Rng {
        fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        /// Uniform in [0, 1).
        fn uniform(&mut self) -> f64 {
            (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.uniform()
        }
        fn below(&mut self, n: u64) -> u64 {
            self.next_u64() % n
        }
    }

    /// One random local problem.
    #[derive(Clone, Copy, Debug)]
    struct Problem {
        b: Block,
        law: Law,
        q: [f64; 3],
    }

    /// Uniform disk of mass m, radius r: (1/m, 1/I) with I = m r²/2.
    fn disk(m: f64, r: f64) -> (f64, f64) {
        (1.0 / m, 2.0 / (m * r * r))
    }

    /// Random block: masses with ratios up to 1000, radii with ratios up to 30, j fixed in
    /// about 1/3 of the draws (i fixed in about 1/20, never both). Returns the block and r_i.
    fn random_block(rng: &mut Rng) -> (Block, f64) {
        let mass = |rng: &mut Rng| 10f64.powf(rng.range(-1.5, 1.5));
        let radius = |rng: &mut Rng| 0.5 * 30f64.powf(rng.range(-0.5, 0.5));
        let (m_i, r_i) = (mass(rng), radius(rng));
        let (m_j, r_j) = (mass(rng), radius(rng));
        let (mut im_i, mut ii_i) = disk(m_i, r_i);
        let (mut im_j, mut ii_j) = disk(m_j, r_j);
        match rng.below(20) {
            0..=6 => (im_j, ii_j) = (0.0, 0.0),
            7 => (im_i, ii_i) = (0.0, 0.0),
            _ => {}
        }
        (Block::for_pair(im_i, ii_i, r_i, im_j, ii_j, r_j), r_i)
    }

    /// Random law: k in [0, 2 r_i], or 0, or ∞; mu_s in {∞, U(0, 2), 1e-6, 0}.
    fn random_law(rng: &mut Rng, r_i: f64) -> Law {
        let k_roll = match rng.below(10) {
            0 => 0.0,
            1 => f64::INFINITY,
            _ => rng.range(0.0, 2.0 * r_i),
        };
        let mu_s = match rng.below(4) {
            0 => f64::INFINITY,
            1 => rng.range(0.0, 2.0),
            2 => 1e-6,
            _ => 0.0,
        };
        Law { k_roll, mu_s }
    }

    /// Random q with |q| <= 10 (random direction, magnitude uniform in [0, 10] or log-uniform).
    fn random_q(rng: &mut Rng) -> [f64; 3] {
        loop {
            let v = [
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if n > 1e-3 && n <= 1.0 {
                let mag = if rng.below(2) == 0 {
                    rng.range(0.0, 10.0)
                } else {
                    10f64.powf(rng.range(-4.0, 1.0))
                };
                return [v[0] / n * mag, v[1] / n * mag, v[2] / n * mag];
            }
        }
    }

    fn random_problem(rng: &mut Rng) -> Problem {
        let (b, r_i) = random_block(rng);
        let law = random_law(rng, r_i);
        Problem {
            b,
            law,
            q: random_q(rng),
        }
    }

    fn velocity(b: &Block, q: [f64; 3], p: [f64; 3]) -> [f64; 3] {
        let wp = b.apply(p);
        [wp[0] + q[0], wp[1] + q[1], wp[2] + q[2]]
    }

    /// Velocity scale of a problem at impulse p: |q| plus the magnitudes of the terms of W P.
    fn vscale(b: &Block, q: [f64; 3], p: [f64; 3]) -> f64 {
        let qn = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
        let t = [
            (b.wnn * p[0]).abs(),
            (b.wtt * p[1]).abs() + (b.wtr * p[2]).abs(),
            (b.wtr * p[1]).abs() + (b.wrr * p[2]).abs(),
        ];
        qn + t[0].max(t[1]).max(t[2]) + f64::MIN_POSITIVE
    }

    /// One 1D set-valued friction law `-u ∈ N_[-bound, bound](x)` in velocity units
    /// (`w` = diagonal entry), with the case's claimed velocity sign `s`.
    fn check_friction(
        name: &str,
        x: f64,
        u: f64,
        bound: f64,
        w: f64,
        s: i8,
        tol: f64,
    ) -> Result<(), String> {
        if bound.is_finite() && w * (x.abs() - bound) > tol {
            return Err(format!("{name}: |x| = {} > bound {bound}", x.abs()));
        }
        let interior = !bound.is_finite() || w * (bound - x.abs()) > tol;
        if interior && u.abs() > tol {
            return Err(format!("{name}: |x| < bound but u = {u}"));
        }
        if u.abs() > tol && w * (x + bound * u.signum()).abs() > tol {
            return Err(format!("{name}: u = {u} but x = {x}, bound {bound}"));
        }
        // The case label: s ≠ 0 ⇒ x exactly at the opposite bound and u of sign s (up to tol);
        // s = 0 ⇒ u = 0.
        if s == 0 {
            if u.abs() > tol {
                return Err(format!("{name}: case says u = 0, u = {u}"));
            }
        } else if x != -(s as f64) * bound || (s as f64) * u < -tol {
            return Err(format!(
                "{name}: case sign {s} but x = {x}, u = {u}, bound {bound}"
            ));
        }
        Ok(())
    }

    /// Checks every law of the module docs at p, and the case label, to `rel` relative.
    fn check_laws(pr: &Problem, p: [f64; 3], case: Case, rel: f64) -> Result<(), String> {
        let Problem { b, law, q } = *pr;
        let u = velocity(&b, q, p);
        let tol = rel * vscale(&b, q, p);
        let [pn, pt, m] = p;
        if p.iter().any(|x| !x.is_finite()) {
            return Err(format!("non-finite impulse {p:?}"));
        }
        // Signorini.
        if pn < 0.0 || u[0] < -tol || (b.wnn * pn).min(u[0]) > tol {
            return Err(format!("Signorini: P_n = {pn}, u_n = {}", u[0]));
        }
        if pn == 0.0 {
            if case != Case::Open || pt != 0.0 || m != 0.0 {
                return Err(format!("P_n = 0 but P = {p:?}, case {case:?}"));
            }
            return Ok(());
        }
        if case == Case::Open {
            return Err("Open with P_n > 0".into());
        }
        let (st, sr) = case.signs();
        if law.mu_s == f64::INFINITY {
            if st != 0 || u[1].abs() > tol {
                return Err(format!("no-slip: u_t = {}, case {case:?}", u[1]));
            }
        } else {
            check_friction("Coulomb", pt, u[1], law.mu_s * pn, b.wtt, st, tol)?;
        }
        check_friction("rolling", m, u[2], law.k_roll * pn, b.wrr, sr, tol)
    }

    /// Brute-force reference: projected Gauss–Seidel on the three scalar rows, run until a
    /// sweep changes the (W-diagonal scaled) impulse by less than 1e-13 of the velocity scale.
    fn pgs(pr: &Problem) -> [f64; 3] {
        let Problem { b, law, q } = *pr;
        let mut p = [0.0f64; 3];
        let scale = vscale(&b, q, [0.0; 3]);
        for _ in 0..200_000 {
            let old = p;
            // Normal row: u_n = W_nn P_n + q_n (W_nt = W_nr = 0).
            p[0] = (p[0] - (b.wnn * p[0] + q[0]) / b.wnn).max(0.0);
            let a = if p[0] > 0.0 { law.mu_s * p[0] } else { 0.0 };
            let bm = if p[0] > 0.0 { law.k_roll * p[0] } else { 0.0 };
            let ut = b.wtt * p[1] + b.wtr * p[2] + q[1];
            p[1] = clamp(p[1] - ut / b.wtt, a);
            let ur = b.wtr * p[1] + b.wrr * p[2] + q[2];
            p[2] = clamp(p[2] - ur / b.wrr, bm);
            let d = (b.wnn * (p[0] - old[0])).abs()
                + (b.wtt * (p[1] - old[1])).abs()
                + (b.wrr * (p[2] - old[2])).abs();
            if d <= 1e-13 * scale {
                return p;
            }
        }
        panic!("PGS reference did not converge on {pr:?}");
    }

    /// Independent 9-active-set enumeration of the (t, r) box QP (interior, 4 edges, 4
    /// corners). Returns every candidate that satisfies feasibility and KKT to `tol`.
    fn active_sets(pr: &Problem, pn: f64, tol: f64) -> Vec<[f64; 2]> {
        let Problem { b, law, q } = *pr;
        let (a, bb) = (law.mu_s * pn, law.k_roll * pn);
        let (ct, cr) = (q[1], q[2]);
        let ut = |x: [f64; 2]| b.wtt * x[0] + b.wtr * x[1] + ct;
        let ur = |x: [f64; 2]| b.wtr * x[0] + b.wrr * x[1] + cr;
        let mut cands: Vec<([f64; 2], i8, i8)> = Vec::new();
        // Interior: A x = -c by Cramer's rule.
        let det = b.wtt * b.wrr - b.wtr * b.wtr;
        cands.push((
            [
                (-ct * b.wrr + cr * b.wtr) / det,
                (-cr * b.wtt + ct * b.wtr) / det,
            ],
            0,
            0,
        ));
        for s in [-1i8, 1] {
            let sf = s as f64;
            if a.is_finite() {
                // Edge x_t = s a, x_r free.
                cands.push(([sf * a, -(cr + b.wtr * sf * a) / b.wrr], s, 0));
            }
            if bb.is_finite() {
                // Edge x_r = s b, x_t free.
                cands.push(([-(ct + b.wtr * sf * bb) / b.wtt, sf * bb], 0, s));
            }
            if a.is_finite() && bb.is_finite() {
                for t in [-1i8, 1] {
                    cands.push(([sf * a, (t as f64) * bb], s, t));
                }
            }
        }
        cands
            .into_iter()
            .filter(|&(x, s, t)| {
                let feas_t = !a.is_finite() || b.wtt * (x[0].abs() - a) <= tol;
                let feas_r = !bb.is_finite() || b.wrr * (x[1].abs() - bb) <= tol;
                // KKT: free coordinate has u = 0; coordinate at +bound has u <= 0, at -bound u >= 0.
                let kkt = |u: f64, s: i8| {
                    if s == 0 {
                        u.abs() <= tol
                    } else {
                        (s as f64) * u <= tol
                    }
                };
                feas_t && feas_r && kkt(ut(x), s) && kkt(ur(x), t)
            })
            .map(|(x, _, _)| x)
            .collect()
    }

    /// Distance between two impulses in velocity units (W-diagonal scaling).
    fn wdist(b: &Block, p: [f64; 3], r: [f64; 3]) -> f64 {
        (b.wnn * (p[0] - r[0]))
            .abs()
            .max((b.wtt * (p[1] - r[1])).abs())
            .max((b.wrr * (p[2] - r[2])).abs())
    }

    #[test]
    fn for_pair_matches_h_minv_ht() {
        // note §6.2 closed form against the explicit product H M⁻¹ Hᵀ with the H of note §6.1.
        let mut rng = Rng(1);
        for _ in 0..2000 {
            let ang = rng.range(-3.2, 3.2);
            let (nx, ny) = (ang.sin(), ang.cos());
            let (tx, ty) = (-ny, nx);
            let (ri, rj) = (rng.range(0.1, 3.0), rng.range(0.1, 3.0));
            let (imi, iii) = (rng.range(0.0, 5.0), rng.range(0.0, 5.0));
            let (imj, iij) = if rng.below(3) == 0 {
                (0.0, 0.0)
            } else {
                (rng.range(0.0, 5.0), rng.range(0.0, 5.0))
            };
            let hi = [[nx, ny, 0.0], [tx, ty, -ri], [0.0, 0.0, 1.0]];
            let hj = [[-nx, -ny, 0.0], [-tx, -ty, -rj], [0.0, 0.0, -1.0]];
            let (mi, mj) = ([imi, imi, iii], [imj, imj, iij]);
            let mut w = [[0.0; 3]; 3];
            for (r, row) in w.iter_mut().enumerate() {
                for (c, e) in row.iter_mut().enumerate() {
                    *e = (0..3)
                        .map(|k| hi[r][k] * mi[k] * hi[c][k] + hj[r][k] * mj[k] * hj[c][k])
                        .sum();
                }
            }
            let b = Block::for_pair(imi, iii, ri, imj, iij, rj);
            let want = [[b.wnn, 0.0, 0.0], [0.0, b.wtt, b.wtr], [0.0, b.wtr, b.wrr]];
            for r in 0..3 {
                for c in 0..3 {
                    assert!((w[r][c] - want[r][c]).abs() < 1e-12, "{w:?} vs {want:?}");
                }
            }
        }
        // Disk on a fixed disk, uniform (note §6.2): W = [[1/m,0,0],[0,3/m,-2/(m r)],[0,.,2/(m r²)]].
        let (m, r) = (2.0, 0.5);
        let (im, ii) = disk(m, r);
        let b = Block::for_pair(im, ii, r, 0.0, 0.0, 0.7);
        assert!((b.wnn - 1.0 / m).abs() < 1e-15);
        assert!((b.wtt - 3.0 / m).abs() < 1e-15);
        assert!((b.wtr + 2.0 / (m * r)).abs() < 1e-15);
        assert!((b.wrr - 2.0 / (m * r * r)).abs() < 1e-15);
        // Fixed candidate instead: W_tr = +r_j/I_j.
        let b2 = Block::for_pair(0.0, 0.0, 0.7, im, ii, r);
        assert!((b2.wtr - 2.0 / (m * r)).abs() < 1e-15);
        // Equal uniform disks: W = diag(2/m, 6/m, 4/(m r²)), W_tr = 0.
        let b3 = Block::for_pair(im, ii, r, im, ii, r);
        assert_eq!(b3.wtr, 0.0);
        assert!((b3.wtt - 6.0 / m).abs() < 1e-15 && (b3.wrr - 4.0 / (m * r * r)).abs() < 1e-15);
    }

    #[test]
    fn every_case_appears_and_laws_and_residual_hold() {
        let mut rng = Rng(0x5EED);
        let mut count = [0usize; 10];
        let n = 200_000;
        for _ in 0..n {
            let pr = random_problem(&mut rng);
            let (p, case) = solve(&pr.b, &pr.law, pr.q);
            count[case as usize] += 1;
            if let Err(e) = check_laws(&pr, p, case, 1e-10) {
                panic!("{e} on {pr:?}, P = {p:?}, case {case:?}");
            }
            let scale = vscale(&pr.b, pr.q, p);
            let res = residual(&pr.b, &pr.law, pr.q, p);
            assert!(res < 1e-12 * scale, "residual {res} on {pr:?}");
            // Any other impulse violates the laws (the solution is unique): perturb by 1e-6 of
            // the scale, in velocity units, in a random direction.
            let d = [
                rng.range(-1.0, 1.0) * 1e-6 * scale / pr.b.wnn,
                rng.range(-1.0, 1.0) * 1e-6 * scale / pr.b.wtt,
                rng.range(-1.0, 1.0) * 1e-6 * scale / pr.b.wrr,
            ];
            let pp = [p[0] + d[0], p[1] + d[1], p[2] + d[2]];
            assert!(residual(&pr.b, &pr.law, pr.q, pp) > 1e-9 * scale);
            // The prepared path gives bit-identical results.
            assert_eq!(solve_prepared(&pr.b.prepare(), &pr.law, pr.q), (p, case));
        }
        std::println!("case counts over {n}: {count:?}");
        for c in Case::ALL {
            assert!(
                count[c as usize] > 0,
                "case {c:?} never occurred: {count:?}"
            );
        }
    }

    #[test]
    fn residual_detects_violations() {
        let (im, ii) = disk(1.0, 0.5);
        let b = Block::for_pair(im, ii, 0.5, 0.0, 0.0, 0.5);
        let law = Law::paper(0.3, 0.5);
        let q = [-1.0, 0.2, 0.1];
        let (p, _) = solve(&b, &law, q);
        assert!(residual(&b, &law, q, p) < 1e-14);
        // Zero impulse on a closing contact, negative P_n, |M| over its bound, P_t on an open
        // contact: all violate.
        assert!(residual(&b, &law, q, [0.0; 3]) > 0.5);
        assert!(residual(&b, &law, [1.0, 0.0, 0.0], [-0.1, 0.0, 0.0]) > 0.0);
        assert!(residual(&b, &law, q, [p[0], p[1], 1.1 * law.k_roll * p[0]]) > 0.0);
        assert!(residual(&b, &law, [1.0, 0.0, 0.0], [0.0, 0.3, 0.0]) > 0.0);
        let coulomb = Law {
            k_roll: 0.1,
            mu_s: 0.2,
        };
        assert!(residual(&b, &coulomb, [1.0, 0.0, 0.0], [0.0, 0.3, 0.0]) > 0.0);
        assert!(residual(&b, &coulomb, [1.0, 0.0, 0.0], [0.0; 3]) == 0.0);
    }

    #[test]
    fn matches_projected_gauss_seidel_reference() {
        let mut rng = Rng(42);
        let (mut inf, mut fin, mut coupled) = (0, 0, 0);
        while inf < 3000 || fin < 3000 {
            let mut pr = random_problem(&mut rng);
            // Only closed contacts are interesting here.
            pr.q[0] = -pr.q[0].abs();
            if pr.law.mu_s == f64::INFINITY {
                inf += 1;
            } else {
                fin += 1;
            }
            if pr.b.wtr.abs() > 0.1 * (pr.b.wtt * pr.b.wrr).sqrt() {
                coupled += 1;
            }
            let (p, _) = solve(&pr.b, &pr.law, pr.q);
            let r = pgs(&pr);
            let scale = vscale(&pr.b, pr.q, p);
            assert!(
                wdist(&pr.b, p, r) <= 1e-8 * scale,
                "closed form {p:?} vs PGS {r:?} on {pr:?}"
            );
        }
        // W_tr ≠ 0 (unequal radii/masses, fixed antagonists) must be well represented.
        assert!(coupled > 2000, "only {coupled} coupled blocks");
    }

    #[test]
    fn matches_nine_active_set_enumeration() {
        // The two-clamp closed form against the explicit 9-case enumeration of the box QP;
        // exactly one KKT point (up to ties at a = 0 or at a boundary) must exist.
        let mut rng = Rng(7);
        let mut tested = 0;
        while tested < 20_000 {
            let pr = random_problem(&mut rng);
            let (p, _) = solve(&pr.b, &pr.law, pr.q);
            if p[0] == 0.0 {
                continue;
            }
            tested += 1;
            let tol = 1e-11 * vscale(&pr.b, pr.q, p);
            let kkt = active_sets(&pr, p[0], tol);
            assert!(!kkt.is_empty(), "no KKT point for {pr:?}");
            for x in &kkt {
                let d = wdist(&pr.b, p, [p[0], x[0], x[1]]);
                assert!(
                    d <= 1e3 * tol,
                    "KKT point {x:?} vs closed form {p:?} on {pr:?}"
                );
            }
        }
    }

    #[test]
    fn no_slip_scene_never_enters_sliding_branch() {
        let mut rng = Rng(99);
        let before = slide_evals();
        for _ in 0..20_000 {
            let mut pr = random_problem(&mut rng);
            pr.law.mu_s = f64::INFINITY;
            let (_, case) = solve(&pr.b, &pr.law, pr.q);
            assert!(!case.is_sliding());
        }
        assert_eq!(slide_evals(), before);
        // ... while a frictional scene does enter it.
        let law = Law {
            k_roll: 0.1,
            mu_s: 0.0,
        };
        let (im, ii) = disk(1.0, 0.5);
        let b = Block::for_pair(im, ii, 0.5, 0.0, 0.0, 0.5);
        let (_, case) = solve(&b, &law, [-1.0, 1.0, 0.0]);
        assert!(case.is_sliding());
        assert_eq!(slide_evals(), before + 1);
    }

    #[test]
    fn degenerate_laws() {
        let mut rng = Rng(3);
        for _ in 0..20_000 {
            let (b, _) = random_block(&mut rng);
            let mut q = random_q(&mut rng);
            q[0] = -q[0].abs() - 1e-3;
            let pn = -q[0] / b.wnn;
            let scale = vscale(&b, q, [pn, 0.0, 0.0]) + 10.0;
            // k = ∞, mu_s = ∞: full stick, P = -W⁻¹ q, u = 0.
            let (p, c) = solve(&b, &Law::paper(f64::INFINITY, 1.0), q);
            assert_eq!(c, Case::Stick);
            let u = velocity(&b, q, p);
            assert!(u.iter().all(|x| x.abs() <= 1e-12 * scale), "{u:?}");
            // k = 0 (free rolling): M = 0 exactly, u_t = 0 (no slip).
            let (p, c) = solve(&b, &Law::paper(0.0, 1.0), q);
            assert_eq!(p[2], 0.0);
            assert!(velocity(&b, q, p)[1].abs() <= 1e-12 * scale);
            assert!(!c.is_sliding());
            // mu_s = 0 (frictionless): P_t = 0 exactly, rolling law still holds.
            let law = Law {
                k_roll: 0.3,
                mu_s: 0.0,
            };
            let (p, c) = solve(&b, &law, q);
            assert_eq!(p[1], 0.0);
            check_laws(&Problem { b, law, q }, p, c, 1e-10).unwrap();
            // mu_s = 0 and k = 0: only the normal impulse.
            let law = Law {
                k_roll: 0.0,
                mu_s: 0.0,
            };
            let (p, c) = solve(&b, &law, q);
            assert_eq!((p[1], p[2]), (0.0, 0.0));
            assert!((p[0] - pn).abs() <= 1e-15 * pn);
            check_laws(&Problem { b, law, q }, p, c, 1e-10).unwrap();
            // k = ∞, finite mu_s: never rolls.
            let law = Law {
                k_roll: f64::INFINITY,
                mu_s: 0.4,
            };
            let (p, c) = solve(&b, &law, q);
            assert!(!c.is_rolling());
            check_laws(&Problem { b, law, q }, p, c, 1e-10).unwrap();
        }
        // Open contacts give exact zeros whatever the law (no ∞·0).
        let (im, ii) = disk(1.0, 1.0);
        let b = Block::for_pair(im, ii, 1.0, 0.0, 0.0, 1.0);
        for law in [
            Law::paper(f64::INFINITY, 1.0),
            Law {
                k_roll: f64::INFINITY,
                mu_s: 0.0,
            },
        ] {
            for qn in [0.0, -0.0, 1.0] {
                assert_eq!(solve(&b, &law, [qn, 3.0, -2.0]), ([0.0; 3], Case::Open));
                assert_eq!(residual(&b, &law, [qn, 3.0, -2.0], [0.0; 3]), 0.0);
            }
            // q_n < 0 whose P_n = -q_n/W_nn underflows to 0 (W_nn = 4): still Open, no NaN.
            let (im4, ii4) = disk(0.25, 1.0);
            let b4 = Block::for_pair(im4, ii4, 1.0, 0.0, 0.0, 1.0);
            assert_eq!(
                solve(&b4, &law, [-5e-324, 3.0, -2.0]),
                ([0.0; 3], Case::Open)
            );
            // A subnormal but positive P_n is a genuine (finite) closed contact.
            let (p, _) = solve(&b, &law, [-1e-320, 3.0, -2.0]);
            assert!(p[0] > 0.0 && p.iter().all(|x| x.is_finite()));
        }
    }

    #[test]
    fn equal_disks_decouple() {
        // note §6.4: W_tr = 0 ⇒ P_t = -q_t/W_tt, M = clamp(-q_r/W_rr, ±k P_n).
        let (im, ii) = disk(1.5, 0.4);
        let b = Block::for_pair(im, ii, 0.4, im, ii, 0.4);
        let law = Law::paper(0.5, 0.4);
        let mut rng = Rng(11);
        for _ in 0..1000 {
            let mut q = random_q(&mut rng);
            q[0] = -q[0].abs() - 1e-6;
            let (p, _) = solve(&b, &law, q);
            let pn = -q[0] / b.wnn;
            assert!((p[1] + q[1] / b.wtt).abs() <= 1e-14 * (1.0 + p[1].abs()));
            let m = clamp(-q[2] / b.wrr, law.k_roll * pn);
            assert!((p[2] - m).abs() <= 1e-14 * (1.0 + m.abs()));
        }
    }

    /// Disk i (radius r, mass m) on a fixed disk j at the origin, contact direction theta from
    /// the upward vertical. Returns q for one step from rest under gravity (note §6.1 frames).
    struct OnFixed {
        r: f64,
        m: f64,
        g: f64,
        h: f64,
    }

    impl OnFixed {
        fn block(&self) -> Block {
            let (im, ii) = disk(self.m, self.r);
            Block::for_pair(im, ii, self.r, 0.0, 0.0, self.r)
        }
        /// q from the free velocity (v_x, v_y - g h, ω) of i, gap term max(0, gap)/h.
        fn q(&self, n: [f64; 2], gap: f64, v: [f64; 2], w: f64) -> [f64; 3] {
            let vf = [v[0], v[1] - self.g * self.h];
            let t = [-n[1], n[0]];
            [
                n[0] * vf[0] + n[1] * vf[1] + gap.max(0.0) / self.h,
                t[0] * vf[0] + t[1] * vf[1] - self.r * w,
                w,
            ]
        }
        /// Velocity of i after the step: V = V_free + M⁻¹ H_iᵀ P (note §6.1).
        fn after(&self, n: [f64; 2], v: [f64; 2], w: f64, p: [f64; 3]) -> ([f64; 2], f64) {
            let t = [-n[1], n[0]];
            let i = self.m * self.r * self.r / 2.0;
            (
                [
                    v[0] + (p[0] * n[0] + p[1] * t[0]) / self.m,
                    v[1] - self.g * self.h + (p[0] * n[1] + p[1] * t[1]) / self.m,
                ],
                w + (-self.r * p[1] + p[2]) / i,
            )
        }
    }

    #[test]
    fn disk_on_fixed_disk_one_step_sticks_below_and_rolls_above_theta_c() {
        // Paper eq. (2)-(3): static iff |M|/(r_i N) = tan θ <= mu_r = tan θ_c, k = mu_r r_i.
        let s = OnFixed {
            r: 0.5,
            m: 0.785,
            g: 100.0,
            h: 0.003,
        };
        let b = s.block();
        for theta_c_deg in [1.0f64, 10.0, 30.0, 45.0, 60.0, 85.0] {
            let law = Law::paper(theta_c_deg.to_radians().tan(), s.r);
            for (dtheta, sticks) in [(-0.5, true), (0.5, false)] {
                for sign in [1.0, -1.0] {
                    let th = sign * (theta_c_deg + dtheta).to_radians();
                    let n = [th.sin(), th.cos()];
                    let q = s.q(n, 0.0, [0.0, 0.0], 0.0);
                    let (p, case) = solve(&b, &law, q);
                    let (v, w) = s.after(n, [0.0, 0.0], 0.0, p);
                    let gh = s.g * s.h;
                    // Normal impulse balances the approach: P_n = m g h cos θ (eq. (2)).
                    assert!((p[0] - s.m * gh * th.cos()).abs() < 1e-12);
                    if sticks {
                        assert_eq!(case, Case::Stick, "θ_c {theta_c_deg}, θ {th}");
                        // Eq. (2): T = m g sin θ, M = r_i N tan θ (impulses over h).
                        assert!((p[1] - s.m * gh * th.sin()).abs() < 1e-12);
                        assert!((p[2] - s.r * p[0] * th.tan()).abs() < 1e-12);
                        assert!(v[0].abs() < 1e-12 && v[1].abs() < 1e-12 && w.abs() < 1e-10);
                    } else {
                        // Rolls downhill: θ > 0 rolls towards +x, clockwise (ω_i < 0, u_r < 0).
                        let want = if sign > 0.0 {
                            Case::RollNeg
                        } else {
                            Case::RollPos
                        };
                        assert_eq!(case, want, "θ_c {theta_c_deg}, θ {th}");
                        assert!(sign * w < 0.0 && sign * v[0] > 0.0);
                        assert!((p[2].abs() - law.k_roll * p[0]).abs() < 1e-15);
                        // No separation and no slip: u_n = u_t = 0.
                        let u = velocity(&b, q, p);
                        assert!(u[0].abs() < 1e-12 && u[1].abs() < 1e-12);
                    }
                }
            }
        }
    }

    #[test]
    fn disk_on_fixed_disk_slides_above_theta_s_without_rolling_resistance() {
        // Paper section II.B alternative: mu_r = ∞, the sliding angle θ_s as critical angle.
        let s = OnFixed {
            r: 0.5,
            m: 1.0,
            g: 100.0,
            h: 0.003,
        };
        let b = s.block();
        for theta_s_deg in [5.0f64, 30.0, 60.0] {
            let law = Law {
                k_roll: f64::INFINITY,
                mu_s: theta_s_deg.to_radians().tan(),
            };
            for (dtheta, sticks) in [(-0.5, true), (0.5, false)] {
                let th = (theta_s_deg + dtheta).to_radians();
                let n = [th.sin(), th.cos()];
                let q = s.q(n, 0.0, [0.0, 0.0], 0.0);
                let (p, case) = solve(&b, &law, q);
                let (v, w) = s.after(n, [0.0, 0.0], 0.0, p);
                if sticks {
                    assert_eq!(case, Case::Stick);
                    assert!(v[0].abs() < 1e-12 && v[1].abs() < 1e-12 && w.abs() < 1e-10);
                } else {
                    // Slides down to +x without rotating: u_t < 0, P_t = +mu_s P_n.
                    assert_eq!(case, Case::SlideNeg);
                    assert!(w.abs() < 1e-12 && v[0] > 0.0);
                    assert!((p[1] - law.mu_s * p[0]).abs() < 1e-15);
                }
            }
        }
    }

    #[test]
    fn disk_on_fixed_disk_many_steps_reproduces_theta_c() {
        // note §6.5 [measured] claim: r = 0.5, g = 100, h = 0.003, 400 steps from rest, gap 0;
        // with ρ = r_i the disk stays at θ_c - 1° and rolls off at θ_c + 1°; with the reduced
        // radius ρ = r/2 it rolls off at both. Moreau–Jean θ = 1, IQS gap term (note §6.3).
        let s = OnFixed {
            r: 0.5,
            m: 1.0,
            g: 100.0,
            h: 0.003,
        };
        let b = s.block();
        let run = |law: &Law, th0: f64| -> f64 {
            let d0 = 2.0 * s.r;
            let mut x = [d0 * th0.sin(), d0 * th0.cos()];
            let (mut v, mut w) = ([0.0, 0.0], 0.0);
            for _ in 0..400 {
                let dist = (x[0] * x[0] + x[1] * x[1]).sqrt();
                let n = [x[0] / dist, x[1] / dist];
                let gap = dist - d0;
                let q = s.q(n, gap, v, w);
                let p = if gap < 0.05 {
                    solve(&b, law, q).0
                } else {
                    [0.0; 3]
                };
                (v, w) = s.after(n, v, w, p);
                x = [x[0] + s.h * v[0], x[1] + s.h * v[1]];
            }
            x[0].atan2(x[1])
        };
        for mu_r in [0.1f64, 0.3, 0.6] {
            let th_c = mu_r.atan();
            let below = th_c - 1f64.to_radians();
            let above = th_c + 1f64.to_radians();
            let a = Law::paper(mu_r, s.r);
            assert!((run(&a, below) - below).abs() < 1e-9);
            assert!(run(&a, above) - above > 10f64.to_radians());
            let reduced = Law::paper(mu_r, s.r / 2.0);
            assert!(run(&reduced, below) - below > 10f64.to_radians());
        }
    }

    #[test]
    fn case_repr_is_stable() {
        for (i, c) in Case::ALL.iter().enumerate() {
            assert_eq!(*c as u8 as usize, i);
        }
        assert!(Case::SlideNegRollPos.is_sliding() && Case::SlideNegRollPos.is_rolling());
        assert!(!Case::Stick.is_sliding() && !Case::Stick.is_rolling());
    }
}
