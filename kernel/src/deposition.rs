// SPDX-License-Identifier: MIT OR Apache-2.0
//! The critical-angle (CA) deposition model of Bratberg, Radjai & Hansen, Sec. II.A, with the
//! rules of `../shared/design/conventions.md`:
//!
//! 1. a disk falls along x = const (uniform random x from the drop stream) to its first contact,
//!    found in closed form: over the disks j with |dx| < r_i + r_j, the highest
//!    `y_j + sqrt((r_i + r_j)^2 - dx^2)`;
//! 2. strict stick test |theta| < theta_c, theta = atan2(dx, dy) of the line j -> i;
//! 3. otherwise it rolls downhill around j (direction sign(theta); theta == 0 exactly: a draw from
//!    the tie stream) on the circle of radius r_i + r_j about j, to the first disk k it touches,
//!    found in closed form as the nearest circle-circle intersection ahead of it;
//! 4. at k: freeze if |psi| < theta_c (rule 1); freeze if j and k lie on opposite sides of the
//!    vertical through the disk's centre (rule 2, a local minimum); otherwise roll around k in the
//!    same direction (rule 3);
//! 5. a disk that reaches the horizontal around its pivot leaves it and falls vertically again;
//!    its next first contact is tested with the stick rule.
//!
//! Options: a flat floor (a disk touching it stops: the floor is a stable support whatever
//! theta_c is) and side walls (a wall is never a support; rolling into one is a local minimum,
//! since the wall is on the far side of the pivot).
//!
//! Exact tangency. When a disk arrives where it touches several disks at once (every site of the
//! theta_c = 0 crystal), deciding contact by the sign of a round-off residue breaks the lattice.
//! Here "touching now" means a centre distance within a relative [`TOUCH`] of contact, decided
//! once per event, and a touching disk is handled by the direction of motion instead of by root
//! finding: if the disk moves towards it, it is the next contact at once (no motion); if it moves
//! away, only the other intersection root can be a later contact. Positions come from
//! circle-circle intersections (a square root of a well-conditioned difference), never from `acos`
//! near 1, so the theta_c = 0 crystal stays on its lattice to ~1e-15 d.
//!
//! Cost. Every query is a box of a few grid cells around the disk; the fall starts at the
//! highest disk of the three columns below the drop and stops two rows under the best contact.
//! The work per disk is bounded by the number of roll events, independent of the bed size.
//!
//! Measurement hook. Every safeguard branch (the [`TOUCH`] and [`GRAZE`] tolerances, the angle
//! slack of a roll root, the direction-of-motion rule for a disk touching at the start of a
//! roll) goes through a `Guard` type parameter. The deposition of [`crate::BedMut::deposit`]
//! uses `Shipping`, a guard whose constants select the safeguards and whose `fire` is empty, so
//! the compiled code is that of the functions without the hook (instruction counts under
//! callgrind: `docs/accuracy.md`). The doc-hidden [`probe`] module, for
//! `kernel/benches/deposition.rs` only, counts how often each branch fires and runs the same
//! deposition with every safeguard replaced by the plain formula (tolerances zero).

use crate::geometry::{circle_intersections, wrap, wrap_pos};
use crate::grid::{Aabb, GridMut, GridRef, Scan};
use crate::rng::Stream;
use crate::storage::{BedMut, Counters, Disk};
use core::f64::consts::FRAC_PI_2;
use core::marker::PhantomData;
use glam::DVec2;

/// Relative tolerance for "touching now": centre distance <= (r_i + r_j)(1 + TOUCH).
/// Far below the metric tolerance 1e-6 of conventions.md, far above round-off (~1e-16).
pub const TOUCH: f64 = 1e-9;

/// Relative tolerance for a grazing pass: a disk falling with |dx| >= (r_i + r_j)(1 - GRAZE)
/// slides past j instead of landing on its side. In exact arithmetic |dx| = r_i + r_j is a
/// tangency that cannot stop a vertical fall; in floating point it is where a disk dropping
/// into a slot exactly one diameter wide (every vacancy of the theta_c = 0 crystal) would
/// "land" a few ulp from the horizontal and stay wedged 3e-8 d above its lattice site.
/// The largest overlap a pass can leave is GRAZE (r_i + r_j), far below the 1e-9 of the
/// no-overlap tests.
pub const GRAZE: f64 = 1e-12;

/// A safeguard branch of the deposition, as counted by [`probe::Counts`].
#[doc(hidden)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Site {
    /// Fall: a disk with r_i + r_j (1 - GRAZE) <= |dx| < r_i + r_j passed (a grazing pass).
    FallGraze = 0,
    /// Fall after leaving a pivot: a landing accepted only within TOUCH above the start
    /// height (disk or floor).
    FallTouch = 1,
    /// Roll: a disk counted as touching at the start only within the TOUCH band
    /// (r_i + r_k < distance <= (r_i + r_k)(1 + TOUCH)).
    RollTouchBand = 2,
    /// Roll: a disk touching at the start (within TOUCH) towards which the disk moves: the
    /// next contact at once, no root finding.
    RollImmediate = 3,
    /// Roll: a disk touching at the start that the disk moves away from: its root at the start
    /// skipped (angle slack 1e-7).
    RollAway = 4,
    /// Roll: a path circle tangent to a contact circle within GRAZE (and meeting it) skipped:
    /// a kiss, not a crossing.
    RollGraze = 5,
    /// Roll: a root accepted within the angle slack 1e-12 behind the start angle.
    RollSlack = 6,
    /// Roll: the floor or a wall touching at the start within TOUCH r.
    RollFlatTouch = 7,
    /// Stop rules: a neighbour, the floor or a wall counted as touching only within the TOUCH
    /// band.
    AssessBand = 8,
    /// An exact apex landing (dx == 0): the roll direction drawn from the tie stream (a rule of
    /// conventions.md, kept in both modes; counted only).
    Tie = 9,
}

/// Number of [`Site`]s.
#[doc(hidden)]
pub const SITES: usize = 10;

/// The safeguard hook of the deposition (module docs). `EXACT` selects the safeguards (else
/// the plain formulas, tolerances zero), `COUNT` the counting in `fire`. Every item is
/// associated (no receiver), so the closures of `roll` and `assess` capture nothing more than
/// without the hook: a captured guard, even a zero-sized one, cost up to 1 % more
/// instructions (callgrind).
pub(crate) trait Guard {
    /// The safeguards (`true`) or the plain formulas (`false`).
    const EXACT: bool;
    /// Whether `fire` counts (the extra tests are compiled only then).
    const COUNT: bool;
    /// A safeguard branch fired.
    #[inline(always)]
    fn fire(_site: Site) {}
    /// [`TOUCH`], or 0 for the plain formulas.
    #[inline(always)]
    fn touch() -> f64 {
        if Self::EXACT { TOUCH } else { 0.0 }
    }
    /// [`GRAZE`], or 0 for the plain formulas.
    #[inline(always)]
    fn graze() -> f64 {
        if Self::EXACT { GRAZE } else { 0.0 }
    }
}

/// The guard of the shipping deposition: the safeguards, no counting.
pub(crate) struct Shipping;

impl Guard for Shipping {
    const EXACT: bool = true;
    const COUNT: bool = false;
}

/// Doc-hidden measurement hooks for `kernel/benches/deposition.rs` (module docs): not part of
/// the API, no stability promise.
#[doc(hidden)]
pub mod probe {
    use super::{Guard, SITES, Site};
    use crate::error::Error;
    use crate::storage::BedMut;
    use core::sync::atomic::{AtomicU32, Ordering};

    /// The counters of the counting deposition: global, because the hook has no receiver (see
    /// [`Guard`]); 32-bit so that they exist on every target, drained into [`Counts`] every 64
    /// disks; relaxed loads and stores, so one counting deposition at a time.
    static COUNTS: [AtomicU32; SITES] = [const { AtomicU32::new(0) }; SITES];

    /// How often each [`Site`] fired in a [`Mode::Exact`] deposition.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub struct Counts {
        n: [u64; SITES],
    }

    impl Counts {
        /// The count of `site`.
        pub fn get(&self, site: Site) -> u64 {
            self.n[site as usize]
        }
    }

    /// Which deposition to run.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Mode {
        /// The shipping code, counting the safeguard branches.
        Exact,
        /// Every safeguard replaced by the plain formula: TOUCH, GRAZE and the angle slacks
        /// zero, touching decided by the exact comparison, the start root of a touching disk
        /// excluded by a strict `>`. Counts nothing.
        Plain,
    }

    struct Counting;

    impl Guard for Counting {
        const EXACT: bool = true;
        const COUNT: bool = true;
        #[inline(always)]
        fn fire(site: Site) {
            let c = &COUNTS[site as usize];
            c.store(c.load(Ordering::Relaxed).wrapping_add(1), Ordering::Relaxed);
        }
    }

    struct Plain;

    impl Guard for Plain {
        const EXACT: bool = false;
        const COUNT: bool = false;
    }

    /// [`BedMut::deposit`] in `mode`; returns how often each safeguard fired (all zero for
    /// [`Mode::Plain`]).
    pub fn deposit(bed: &mut BedMut<'_>, n: usize, mode: Mode) -> Result<Counts, Error> {
        if n > bed.st.capacity as usize - bed.st.len as usize {
            return Err(Error::CapacityExceeded);
        }
        for c in &COUNTS {
            c.store(0, Ordering::Relaxed);
        }
        let mut out = Counts::default();
        let mut left = n;
        while left > 0 {
            // 64 disks at most MAX_EVENTS events each, a few fires per event: no wrap.
            let k = left.min(64);
            for _ in 0..k {
                match mode {
                    Mode::Exact => super::deposit_one_with::<Counting>(bed)?,
                    Mode::Plain => super::deposit_one_with::<Plain>(bed)?,
                }
            }
            for (o, c) in out.n.iter_mut().zip(&COUNTS) {
                *o += u64::from(c.load(Ordering::Relaxed));
                c.store(0, Ordering::Relaxed);
            }
            left -= k;
        }
        Ok(out)
    }
}

/// Events (landings and roll stops) after which a deposition is stopped where it is; only a
/// degenerate loop could reach it, and it is counted in [`Counters::event_cap`].
pub const MAX_EVENTS: u32 = 4096;

/// Something a disk can touch.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Obs {
    /// Disk `k` whose periodic image has centre `c` in the moving disk's frame.
    Disk {
        k: u32,
        c: DVec2,
        r: f64,
    },
    Floor,
    WallLeft,
    WallRight,
}

impl Obs {
    /// Direction from the obstacle to a disk centred at `p` (not normalised).
    fn normal_to(&self, p: DVec2) -> DVec2 {
        match *self {
            Obs::Disk { c, .. } => p - c,
            Obs::Floor => DVec2::Y,
            Obs::WallLeft => DVec2::X,
            Obs::WallRight => DVec2::NEG_X,
        }
    }
    /// Horizontal position of the obstacle relative to `p` (its side of p's vertical).
    fn side(&self, p: DVec2) -> f64 {
        match *self {
            Obs::Disk { c, .. } => c.x - p.x,
            Obs::Floor => 0.0,
            Obs::WallLeft => -1.0,
            Obs::WallRight => 1.0,
        }
    }
    fn same(&self, o: &Obs) -> bool {
        match (self, o) {
            // Periodic images of one disk are a whole width (>= 4 radii) apart.
            (Obs::Disk { k: a, c: ca, r, .. }, Obs::Disk { k: b, c: cb, .. }) => {
                a == b && (ca.x - cb.x).abs() < *r
            }
            _ => core::mem::discriminant(self) == core::mem::discriminant(o),
        }
    }
}

enum Roll {
    Contact(DVec2, Obs),
    Horizontal(DVec2),
}

#[derive(Default)]
struct Assess {
    stick: bool,
    floor: bool,
    local_min: bool,
}

/// Read-only geometry of the bed during one deposition, with its safeguard hook.
struct Ctx<'b, G: Guard> {
    disks: &'b [Disk],
    grid: GridRef<'b>,
    width: f64,
    periodic: bool,
    floor: bool,
    walls: bool,
    rmax: f64,
    theta_c: f64,
    guard: PhantomData<G>,
}

impl<'b, G: Guard> Ctx<'b, G> {
    /// Every periodic image of every disk in the box `b` (see [`GridRef::for_each_image`]).
    #[inline]
    fn near(&self, p: DVec2, b: Aabb, reach: f64, f: impl FnMut(DVec2, f64, u32)) {
        self.grid.for_each_image(self.disks, p, b, reach, f);
    }

    /// First contact of a disk of radius `r` falling from `(x, y_start)` (closed form, rule 1
    /// of the module doc). `exclude` is the pivot it just left.
    fn fall(&self, x: f64, y_start: f64, r: f64, exclude: Option<Obs>) -> Option<(DVec2, Obs)> {
        let mut best_y = f64::NEG_INFINITY;
        let mut best: Option<Obs> = None;
        if self.floor && r <= y_start + G::touch() * r {
            if G::COUNT && r > y_start {
                G::fire(Site::FallTouch);
            }
            best_y = r;
            best = Some(Obs::Floor);
        }
        let disks = self.disks;
        self.grid.scan_down(
            disks,
            Scan {
                x,
                reach: r + self.rmax,
                y_cap: y_start,
                y_floor: -2.0 * self.rmax,
            },
            &mut best_y,
            |k, best_y| {
                let d = disks[k as usize];
                let dx = if self.periodic {
                    wrap(x - d.x, self.width)
                } else {
                    x - d.x
                };
                let rr = r + d.r;
                if G::COUNT && dx.abs() < rr && dx.abs() >= rr * (1.0 - GRAZE) {
                    G::fire(Site::FallGraze);
                }
                if dx.abs() < rr * (1.0 - G::graze()) {
                    let yc = d.y + libm::sqrt(rr * rr - dx * dx);
                    if G::COUNT && yc > y_start && yc <= y_start + TOUCH * rr && yc > *best_y {
                        G::fire(Site::FallTouch);
                    }
                    if yc <= y_start + G::touch() * rr && yc > *best_y {
                        let o = Obs::Disk {
                            k,
                            c: DVec2::new(x - dx, d.y),
                            r: d.r,
                        };
                        if exclude.is_none_or(|e| !e.same(&o)) {
                            *best_y = yc;
                            best = Some(o);
                        }
                    }
                }
            },
        );
        best.map(|o| (DVec2::new(x, best_y), o))
    }

    /// Rolls a disk of radius `r` at `p` around the disk `pivot` in direction `s` (+1 towards
    /// +x) until it touches something or reaches the horizontal (rules 3 and 5).
    fn roll(&self, pivot: Obs, p: DVec2, r: f64, s: f64) -> Roll {
        let Obs::Disk {
            k: kj,
            c: cj,
            r: rj,
        } = pivot
        else {
            return Roll::Horizontal(p);
        };
        let rr = r + rj;
        let d = p - cj;
        let a0 = libm::atan2(s * d.x, d.y).max(0.0);
        if a0 >= FRAC_PI_2 {
            return Roll::Horizontal(p);
        }
        // Motion direction at the start: d/da of cj + rr (s sin a, cos a), i.e. (s cos a0, -sin a0),
        // taken from the offset itself (d = rr (s sin a0, cos a0)), so no sin/cos is evaluated.
        let (sin0, cos0) = ((s * d.x / rr).max(0.0), d.y / rr);
        let tan0 = DVec2::new(s * cos0, -sin0);
        let pend = cj + DVec2::new(s * rr, 0.0);
        let reach = r + self.rmax;
        let (xa, xb) = (p.x.min(pend.x) - reach, p.x.max(pend.x) + reach);
        let (ya, yb) = (cj.y - reach, p.y + reach);
        let mut best_a = f64::INFINITY;
        let mut best: Option<(DVec2, Obs)> = None;
        let mut immediate: Option<(f64, Obs)> = None;
        let angle = |q: DVec2| libm::atan2(s * (q.x - cj.x), q.y - cj.y);
        self.near(
            cj,
            Aabb {
                x0: xa,
                x1: xb,
                y0: ya,
                y1: yb,
            },
            rr + reach,
            |ck, rk, k| {
                let o = Obs::Disk { k, c: ck, r: rk };
                if pivot.same(&o) || (k == kj && (ck - cj).length_squared() < 1e-24) {
                    return;
                }
                let rik = r + rk;
                let dp = p - ck;
                let touching =
                    dp.length_squared() <= (rik * (1.0 + G::touch())) * (rik * (1.0 + G::touch()));
                if G::COUNT && touching && dp.length_squared() > rik * rik {
                    G::fire(Site::RollTouchBand);
                }
                if touching {
                    let rate = dp.dot(tan0);
                    if G::COUNT {
                        G::fire(if rate < 0.0 {
                            Site::RollImmediate
                        } else {
                            Site::RollAway
                        });
                    }
                    if rate < 0.0 {
                        if immediate.is_none_or(|(best_rate, _)| rate < best_rate) {
                            immediate = Some((rate, o));
                        }
                        return;
                    }
                }
                // A path circle tangent to k's contact circle only kisses it (no crossing); its
                // root is smeared by sqrt(eps) R, so it is a grazing pass, as in the fall.
                let dc = (ck - cj).length();
                if rr + rik - dc <= G::graze() * (rr + rik)
                    || dc - (rr - rik).abs() <= G::graze() * (rr + rik)
                {
                    // Counted only where the plain test would find roots (the circles meet).
                    if G::COUNT && dc <= rr + rik && dc >= (rr - rik).abs() {
                        G::fire(Site::RollGraze);
                    }
                    return;
                }
                if let Some(roots) = circle_intersections(cj, rr, ck, rik) {
                    for q in roots {
                        let a = angle(q);
                        // A touching disk we move away from: its root at the start is not a contact.
                        // (Plain formulas: no slack, the start root itself excluded when touching.)
                        let lo = match (G::EXACT, touching) {
                            (true, true) => a0 + 1e-7,
                            (true, false) => a0 - 1e-12,
                            (false, _) => a0,
                        };
                        let ahead = if !G::EXACT && touching {
                            a > lo
                        } else {
                            a >= lo
                        };
                        if G::COUNT && !touching && a < a0 && ahead && a <= FRAC_PI_2 && a < best_a
                        {
                            G::fire(Site::RollSlack);
                        }
                        if ahead && a <= FRAC_PI_2 && a < best_a {
                            best_a = a;
                            best = Some((q, o));
                        }
                    }
                }
            },
        );
        if self.floor {
            if p.y - r <= G::touch() * r && tan0.y < 0.0 {
                if G::COUNT && p.y - r > 0.0 {
                    G::fire(Site::RollFlatTouch);
                }
                return Roll::Contact(p, Obs::Floor);
            }
            let cf = (r - cj.y) / rr;
            if (0.0..=cos0).contains(&cf) {
                let a = libm::acos(cf);
                if a < best_a {
                    best_a = a;
                    best = Some((
                        DVec2::new(cj.x + s * rr * libm::sqrt(1.0 - cf * cf), r),
                        Obs::Floor,
                    ));
                }
            }
        }
        if self.walls {
            let (xw, wall) = if s > 0.0 {
                (self.width - r, Obs::WallRight)
            } else {
                (r, Obs::WallLeft)
            };
            if s * (xw - p.x) <= G::touch() * r {
                if G::COUNT && s * (xw - p.x) > 0.0 {
                    G::fire(Site::RollFlatTouch);
                }
                return Roll::Contact(p, wall);
            }
            let sw = s * (xw - cj.x) / rr;
            if (sin0..=1.0).contains(&sw) {
                let a = libm::asin(sw);
                if a < best_a {
                    best = Some((DVec2::new(xw, cj.y + rr * libm::sqrt(1.0 - sw * sw)), wall));
                }
            }
        }
        if let Some((_, o)) = immediate {
            return Roll::Contact(p, o);
        }
        match best {
            Some((q, o)) => Roll::Contact(q, o),
            None => Roll::Horizontal(pend),
        }
    }

    /// Applies the stop rules at `p`, where the disk has just touched `event` (after rolling on
    /// `pivot`, or landing when `pivot` is `None`). Every obstacle touching the disk counts, so
    /// that simultaneous contacts (exact pockets, lattice sites) are decided consistently.
    fn assess(&self, p: DVec2, r: f64, event: Obs, pivot: Option<Obs>) -> Assess {
        let mut a = Assess::default();
        let j0 = pivot.unwrap_or(event);
        let side_ref = j0.side(p);
        let check = |o: &Obs, a: &mut Assess| {
            if *o == Obs::Floor {
                a.floor = true;
            }
            let n = o.normal_to(p);
            if libm::atan2(n.x, n.y).abs() < self.theta_c {
                a.stick = true;
            }
            if !o.same(&j0) && side_ref * o.side(p) < 0.0 {
                a.local_min = true;
            }
        };
        check(&event, &mut a);
        // Without a floor, a stick decided by the event contact is final (settle tests floor,
        // then stick, then local minimum), so the neighbour scan below cannot change the outcome.
        if a.stick && !self.floor {
            return a;
        }
        let reach = r + self.rmax;
        self.near(p, Aabb::around(p.x, p.y, reach), reach, |c, rk, k| {
            let o = Obs::Disk { k, c, r: rk };
            if o.same(&event) || pivot.is_some_and(|pv| pv.same(&o)) {
                return;
            }
            let rik = r + rk;
            let d2 = (p - c).length_squared();
            if d2 <= (rik * (1.0 + G::touch())) * (rik * (1.0 + G::touch())) {
                if G::COUNT && d2 > rik * rik {
                    G::fire(Site::AssessBand);
                }
                check(&o, &mut a);
            }
        });
        if self.floor && event != Obs::Floor && p.y - r <= G::touch() * r {
            if G::COUNT && p.y - r > 0.0 {
                G::fire(Site::AssessBand);
            }
            check(&Obs::Floor, &mut a);
        }
        if self.walls {
            for (touch, w) in [
                (p.x - r <= G::touch() * r, Obs::WallLeft),
                (self.width - r - p.x <= G::touch() * r, Obs::WallRight),
            ] {
                if touch && w != event && pivot != Some(w) {
                    if G::COUNT && (p.x - r).min(self.width - r - p.x) > 0.0 {
                        G::fire(Site::AssessBand);
                    }
                    check(&w, &mut a);
                }
            }
        }
        a
    }
}

/// How one deposition ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Outcome {
    StuckFirst,
    StuckAfterFall,
    StuckSecond,
    LocalMin,
    Floor,
    EventCap,
}

/// Where a disk dropped at `x0` with radius `r` comes to rest, and how. Draws from `tie` only at
/// an exact apex landing.
fn settle<G: Guard>(
    ctx: &Ctx<'_, G>,
    x0: f64,
    r: f64,
    tie: &mut Stream,
    counters: &mut Counters,
) -> (DVec2, Outcome) {
    let Some((mut p, mut event)) = ctx.fall(x0, f64::INFINITY, r, None) else {
        // Unreachable with a base row or a floor (validated); stop at the floor height.
        return (DVec2::new(x0, r), Outcome::EventCap);
    };
    let mut pivot: Option<Obs> = None;
    let mut first = true;
    let mut rolled = false;
    let mut s = 1.0;
    for _ in 0..MAX_EVENTS {
        let a = ctx.assess(p, r, event, pivot);
        if a.floor {
            return (p, Outcome::Floor);
        }
        if a.stick {
            let o = match (pivot, first) {
                (Some(_), _) => Outcome::StuckSecond,
                (None, true) => Outcome::StuckFirst,
                (None, false) => Outcome::StuckAfterFall,
            };
            return (p, o);
        }
        if a.local_min {
            return (p, Outcome::LocalMin);
        }
        let Obs::Disk { c, .. } = event else {
            // A wall is never a support; touching one without a support opposite is a pocket.
            return (p, Outcome::LocalMin);
        };
        if pivot.is_none() {
            let dx = p.x - c.x;
            s = if dx > 0.0 {
                1.0
            } else if dx < 0.0 {
                -1.0
            } else {
                if G::COUNT {
                    G::fire(Site::Tie);
                }
                tie.sign()
            };
        }
        if !rolled {
            rolled = true;
            counters.rolled += 1;
        }
        match ctx.roll(event, p, r, s) {
            Roll::Contact(q, o) => {
                pivot = Some(event);
                p = q;
                event = o;
            }
            Roll::Horizontal(q) => {
                counters.fell_off += 1;
                first = false;
                match ctx.fall(q.x, q.y, r, Some(event)) {
                    Some((q2, o)) => {
                        p = q2;
                        event = o;
                        pivot = None;
                    }
                    None => return (q, Outcome::EventCap),
                }
            }
        }
    }
    (p, Outcome::EventCap)
}

/// Deposits one disk by the CA model (capacity already checked by the caller). In validation
/// mode the new disk is checked before it is inserted; a refused disk changes nothing (its
/// counters are a local delta, and its draws are given back to the streams).
pub(crate) fn deposit_one(bed: &mut BedMut<'_>) -> Result<(), crate::Error> {
    deposit_one_with::<Shipping>(bed)
}

/// [`deposit_one`] with the safeguard hook `guard` (module docs).
fn deposit_one_with<G: Guard>(bed: &mut BedMut<'_>) -> Result<(), crate::Error> {
    #[cfg(feature = "validate")]
    let streams = (
        bed.st.drop.clone(),
        bed.st.radius.clone(),
        bed.st.tie.clone(),
    );
    let (x0, r) = bed.st.next_drop();
    let def = bed.st.def;
    let idx = bed.st.len;
    let mut delta = Counters::default();
    let (p, outcome) = {
        let ctx = Ctx {
            disks: &bed.disks[..idx as usize],
            grid: GridRef {
                dims: bed.st.dims,
                words: bed.grid,
                next: bed.next,
            },
            width: def.width,
            periodic: bed.st.dims.periodic,
            floor: def.bottom == crate::def::Bottom::Floor,
            walls: def.lateral == crate::def::Lateral::Walls,
            rmax: def.max_radius(),
            theta_c: bed.st.theta_c,
            guard: PhantomData::<G>,
        };
        settle(&ctx, x0, r, &mut bed.st.tie, &mut delta)
    };
    match outcome {
        Outcome::StuckFirst => delta.stuck_first += 1,
        Outcome::StuckAfterFall => delta.stuck_after_fall += 1,
        Outcome::StuckSecond => delta.stuck_second += 1,
        Outcome::LocalMin => delta.local_min += 1,
        Outcome::Floor => delta.floor += 1,
        Outcome::EventCap => delta.event_cap += 1,
    }
    let x = if bed.st.dims.periodic {
        wrap_pos(p.x, def.width)
    } else {
        p.x
    };
    let disk = Disk { x, y: p.y, r };
    #[cfg(feature = "validate")]
    if let Err(e) = crate::validate::check_new_disk(&bed.as_ref(), &disk) {
        (bed.st.drop, bed.st.radius, bed.st.tie) = streams;
        return Err(e);
    }
    bed.st.counters.add(&delta);
    bed.disks[idx as usize] = disk;
    bed.st.len += 1;
    GridMut {
        dims: bed.st.dims,
        words: bed.grid,
        next: bed.next,
    }
    .insert(bed.disks, idx);
    Ok(())
}
