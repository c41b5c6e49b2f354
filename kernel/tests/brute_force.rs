// SPDX-License-Identifier: MIT OR Apache-2.0
//! The closed-form critical-angle deposition (`kernel/src/deposition.rs`) against an
//! independent brute-force implementation of the same rules (conventions.md, "CA model
//! rules"), written here without the kernel's grid, geometry helpers or closed forms:
//!
//! - every query is an O(N) scan of all disks with the periodic minimum image;
//! - a disk moves in small steps (at least [`H_MIN`], or the current clearance, which cannot
//!   create an overlap); the first overlap deeper than [`OVERLAP`] is located by bisection,
//!   and the contact by a second bisection on that disk's gap = 0, to ~1e-14 d;
//! - falling is motion along x = const; rolling is motion by angle around the pivot; reaching
//!   the horizontal around the pivot means falling again (the pivot just left is ignored);
//! - stop rules at each contact event, over every disk touching the moving disk there: stick
//!   if some contact other than the pivot has |theta| < theta_c (strict), local minimum if some
//!   contact lies on the other side of the vertical through the centre from the pivot (or from
//!   the first contact after a fall); otherwise roll around the new contact in the same
//!   direction. The roll direction after a fall is the side of the contact, and the tie
//!   stream decides an exact apex landing, as in the kernel;
//! - a disk touching the mover at the start of a motion is a contact at once if the motion
//!   approaches it (a finite-difference probe), and is ignored until it has clearly separated
//!   if the motion leaves it.
//!
//! Both see the same drop sequence (`granbed::storage::next_drop` over the DROP and RADIUS
//! streams) and each builds its own bed; every deposited centre must agree to 1e-9 d. Random
//! beds: several seeds, monodisperse and polydisperse (radius 0.35..0.65), theta_c in
//! {10, 30, 50, 70}, widths 8..12, 40..80 disks.

mod common;
use common::HeapBed;
use granbed::rng::{self, Stream};
use granbed::storage::next_drop;
use granbed::{BedDef, Counters, Disk};
use std::f64::consts::FRAC_PI_2;

/// Smallest step of a motion, in d: an overlap region shorter than this along the path (a
/// graze within ~1e-9 d of tangency) can be stepped over, which the kernel calls a pass.
const H_MIN: f64 = 1e-4;
/// Overlap that counts as a collision, in d: a path that dips less than this into a disk
/// grazes past it. Exact tangency is this model's numerical trap (conventions.md): a disk
/// falling into a slot exactly one diameter wide, or rolling off a lattice site, meets its
/// neighbours at a distance of rr minus a few ulp, and counting that round-off residue as a
/// collision wedges it ~1e-7 d above its site. The kernel decides the same case with its
/// relative `GRAZE = 1e-12` on the offset; this is the brute-force form of that rule.
const OVERLAP: f64 = 1e-12;
/// Bisection stops when the bracket is this long along the path, in d.
const BISECT: f64 = 1e-14;
/// Relative gap below which a disk counts as touching at an event.
const TOUCH: f64 = 1e-10;
/// A disk left at the start of a motion is ignored until its gap exceeds this (d).
const ARM: f64 = 1e-9;
/// Length of the direction probe at the start of a motion (d).
const PROBE: f64 = 1e-6;
/// Agreement required between kernel and reference centres (d).
const AGREE: f64 = 1e-9;

/// `GRANBED_BRUTE_FORCE_TRACE=1` prints every event of the reference (for a failing case).
fn trace() -> bool {
    std::env::var_os("GRANBED_BRUTE_FORCE_TRACE").is_some()
}

#[derive(Clone, Copy, Debug)]
struct P {
    x: f64,
    y: f64,
}

struct Reference {
    disks: Vec<Disk>,
    width: f64,
    theta_c: f64,
}

enum Roll {
    Contact(P, usize),
    Horizontal(P),
}

impl Reference {
    /// Minimum-image offset of `p` from disk `k`'s centre.
    fn offset(&self, p: P, k: usize) -> (f64, f64) {
        let d = self.disks[k];
        let mut dx = p.x - d.x;
        dx -= self.width * (dx / self.width).round();
        (dx, p.y - d.y)
    }

    fn gap(&self, p: P, r: f64, k: usize) -> f64 {
        let (dx, dy) = self.offset(p, k);
        dx.hypot(dy) - (r + self.disks[k].r)
    }

    /// Smallest gap over the disks `active` accepts, and the disk that has it.
    fn clearance(&self, p: P, r: f64, active: &impl Fn(usize) -> bool) -> (f64, usize) {
        let mut best = (f64::INFINITY, usize::MAX);
        for k in 0..self.disks.len() {
            if active(k) {
                let g = self.gap(p, r, k);
                if g < best.0 {
                    best = (g, k);
                }
            }
        }
        best
    }

    /// Moves a disk of radius `r` along `pos(t)`, t from `t0` to `t1` (`speed` bounds the
    /// displacement per unit t), ignoring disk `skip`. Returns the parameter of the first
    /// contact and the disk touched, or `None` when the path ends free.
    fn advance(
        &self,
        pos: impl Fn(f64) -> P,
        t0: f64,
        t1: f64,
        speed: f64,
        r: f64,
        skip: Option<usize>,
    ) -> Option<(f64, usize)> {
        let n = self.disks.len();
        let p0 = pos(t0);
        let mut ignored = vec![false; n];
        let mut immediate: Option<(f64, usize)> = None;
        for k in (0..n).filter(|&k| Some(k) != skip) {
            let g0 = self.gap(p0, r, k);
            if g0 <= TOUCH * (r + self.disks[k].r) {
                let rate = self.gap(pos(t0 + PROBE / speed), r, k) - g0;
                if rate < 0.0 {
                    if immediate.is_none_or(|(best, _)| rate < best) {
                        immediate = Some((rate, k));
                    }
                } else {
                    ignored[k] = true;
                }
            }
        }
        if let Some((_, k)) = immediate {
            return Some((t0, k));
        }
        let mut t = t0;
        loop {
            let p = pos(t);
            for (k, ig) in ignored.iter_mut().enumerate() {
                if *ig && self.gap(p, r, k) > ARM {
                    *ig = false;
                }
            }
            let active = |k: usize| Some(k) != skip && !ignored[k];
            let (c, _) = self.clearance(p, r, &active);
            let tn = (t + c.max(H_MIN) / speed).min(t1);
            let (cn, _) = self.clearance(pos(tn), r, &active);
            if cn < -OVERLAP {
                let (mut lo, mut hi) = (t, tn);
                // First bisection: the first point where some disk dips deeper than OVERLAP.
                while (hi - lo) * speed > BISECT {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    if self.clearance(pos(mid), r, &active).0 < -OVERLAP {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                // `k` dips deeper than OVERLAP at `hi`: the contact is where its gap reaches
                // zero, the last point before `hi` with gap >= 0 (bisection again).
                let (_, k) = self.clearance(pos(hi), r, &active);
                let mut lo = t;
                if self.gap(pos(lo), r, k) < 0.0 {
                    return Some((lo, k));
                }
                while (hi - lo) * speed > BISECT {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    if self.gap(pos(mid), r, k) < 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return Some((lo, k));
            }
            if tn >= t1 {
                return None;
            }
            t = tn;
        }
    }

    /// Falls from `p` along x = p.x to the first contact (rule 1).
    fn fall(&self, p: P, r: f64, skip: Option<usize>) -> (P, usize) {
        let depth = p.y + 4.0;
        let pos = |t: f64| P { x: p.x, y: p.y - t };
        let (t, k) = self
            .advance(pos, 0.0, depth, 1.0, r, skip)
            .expect("a falling disk always meets the base row");
        (pos(t), k)
    }

    /// Rolls around `j` in direction `s` from `p` until a contact or the horizontal (rule 3, 5).
    fn roll(&self, j: usize, p: P, r: f64, s: f64) -> Roll {
        let (dx, dy) = self.offset(p, j);
        let c = P {
            x: p.x - dx,
            y: p.y - dy,
        };
        let rr = r + self.disks[j].r;
        let a0 = (s * dx).atan2(dy).max(0.0);
        if a0 >= FRAC_PI_2 {
            return Roll::Horizontal(p);
        }
        let pos = |a: f64| P {
            x: c.x + s * rr * a.sin(),
            y: c.y + rr * a.cos(),
        };
        match self.advance(pos, a0, FRAC_PI_2, rr, r, Some(j)) {
            Some((a, k)) => Roll::Contact(if a == a0 { p } else { pos(a) }, k),
            None => Roll::Horizontal(P {
                x: c.x + s * rr,
                y: c.y,
            }),
        }
    }

    /// Where a disk dropped at `x0` with radius `r` comes to rest.
    fn settle(&self, x0: f64, r: f64, tie: &mut Stream) -> P {
        let top = self
            .disks
            .iter()
            .map(|d| d.y + d.r)
            .fold(f64::NEG_INFINITY, f64::max);
        let (mut p, mut event) = self.fall(
            P {
                x: x0,
                y: top + r + 1.0,
            },
            r,
            None,
        );
        let mut pivot: Option<usize> = None;
        let mut s = 1.0;
        for _ in 0..10_000 {
            let j0 = pivot.unwrap_or(event);
            let side_ref = self.offset(p, j0).0;
            let (mut stick, mut local_min) = (false, false);
            for k in 0..self.disks.len() {
                let touching = k == event || self.gap(p, r, k) <= TOUCH * (r + self.disks[k].r);
                if !touching || Some(k) == pivot {
                    continue;
                }
                let (dx, dy) = self.offset(p, k);
                if dx.atan2(dy).abs() < self.theta_c {
                    stick = true;
                }
                // Offsets are disk -> mover, so opposite sides means opposite signs.
                if k != j0 && side_ref * dx < 0.0 {
                    local_min = true;
                }
            }
            if trace() {
                let near: Vec<(usize, f64)> = (0..self.disks.len())
                    .map(|k| (k, self.gap(p, r, k)))
                    .filter(|&(_, g)| g < 1e-6)
                    .collect();
                eprintln!(
                    "  event at ({:.17}, {:.17}): contact {event}, pivot {pivot:?}, \
                     stick {stick}, local min {local_min}, gaps < 1e-6: {near:?}",
                    p.x, p.y
                );
            }
            if stick || local_min {
                return p;
            }
            if pivot.is_none() {
                let dx = self.offset(p, event).0;
                s = if dx > 0.0 {
                    1.0
                } else if dx < 0.0 {
                    -1.0
                } else {
                    tie.sign()
                };
            }
            match self.roll(event, p, r, s) {
                Roll::Contact(q, k) => {
                    pivot = Some(event);
                    p = q;
                    event = k;
                }
                Roll::Horizontal(q) => {
                    let (q2, k) = self.fall(q, r, Some(event));
                    p = q2;
                    event = k;
                    pivot = None;
                }
            }
        }
        panic!("reference: no rest after 10000 events");
    }

    fn deposit(&mut self, x0: f64, r: f64, tie: &mut Stream) -> Disk {
        let p = self.settle(x0, r, tie);
        let x = p.x - self.width * (p.x / self.width).floor();
        let d = Disk {
            x: if x >= self.width { 0.0 } else { x },
            y: p.y,
            r,
        };
        self.disks.push(d);
        d
    }
}

/// Builds the bed with the kernel and with the reference; returns the worst centre distance
/// and the kernel's counters, and panics with the first disagreement beyond [`AGREE`].
fn compare(def: &BedDef, n: usize) -> (f64, Counters) {
    let kernel = HeapBed::filled(def, n);
    let kd = kernel.bed().disks();
    let nb = def.base_count();
    assert_eq!(kd.len(), nb + n);
    let mut reference = Reference {
        disks: kd[..nb].to_vec(),
        width: def.width,
        theta_c: def.theta_c_deg.to_radians(),
    };
    let mut drop = Stream::new(def.seed, rng::DROP);
    let mut radius = Stream::new(def.seed, rng::RADIUS);
    let mut tie = Stream::new(def.seed, rng::TIE);
    let mut worst: f64 = 0.0;
    for (i, &want) in kd.iter().enumerate().skip(nb) {
        let (x0, r) = next_drop(def, &mut drop, &mut radius);
        assert_eq!(r, want.r, "radius of disk {i}");
        if trace() {
            eprintln!("disk {i}: drop x {x0}, r {r}");
        }
        let got = reference.deposit(x0, r, &mut tie);
        let mut dx = got.x - want.x;
        dx -= def.width * (dx / def.width).round();
        let err = dx.hypot(got.y - want.y);
        assert!(
            err < AGREE,
            "disk {i} of {def:?}: drop x {x0}, r {r}: kernel ({}, {}), reference ({}, {}), \
             |diff| {err:e}",
            want.x,
            want.y,
            got.x,
            got.y
        );
        worst = worst.max(err);
    }
    assert_eq!(
        tie.draws(),
        kernel.bed().state().tie_stream().draws(),
        "tie draws"
    );
    (worst, *kernel.bed().state().counters())
}

/// The beds of the test: for each theta_c in {10, 30, 50, 70}, `seeds` seeds (3 by default;
/// set `GRANBED_BRUTE_FORCE_SEEDS` for a longer search), widths cycling over 8, 10, 12 and
/// 40, 60, 80 disks.
fn cases(poly: bool) -> Vec<(BedDef, usize)> {
    let seeds: u64 = std::env::var("GRANBED_BRUTE_FORCE_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let mut v = Vec::new();
    for (t, theta) in [10.0, 30.0, 50.0, 70.0].into_iter().enumerate() {
        for seed in 1..=seeds {
            let c = t as u64 + seed;
            let def = BedDef {
                width: [8.0, 10.0, 12.0][(c % 3) as usize],
                theta_c_deg: theta,
                seed: 1000 * seed + t as u64 + if poly { 500 } else { 0 },
                radius: if poly { 0.35 } else { 0.5 },
                radius_max: if poly { 0.65 } else { 0.5 },
                ..BedDef::default()
            };
            v.push((def, [40, 60, 80][((c + 1) % 3) as usize]));
        }
    }
    v
}

/// Runs every case; checks that the beds exercised every rule (so that agreement means
/// something) and that the worst disagreement is below [`AGREE`].
fn run_cases(poly: bool) {
    let mut worst: f64 = 0.0;
    let mut total = Counters::default();
    for (def, n) in cases(poly) {
        let (w, c) = compare(&def, n);
        worst = worst.max(w);
        total.stuck_first += c.stuck_first;
        total.stuck_after_fall += c.stuck_after_fall;
        total.stuck_second += c.stuck_second;
        total.local_min += c.local_min;
        total.rolled += c.rolled;
        total.fell_off += c.fell_off;
        total.event_cap += c.event_cap;
    }
    eprintln!("worst |kernel - reference| = {worst:e} d; kernel counters {total:?}");
    assert!(worst < AGREE, "{worst:e}");
    assert_eq!(total.event_cap, 0);
    for (name, v) in [
        ("stuck_first", total.stuck_first),
        ("stuck_after_fall", total.stuck_after_fall),
        ("stuck_second", total.stuck_second),
        ("local_min", total.local_min),
        ("fell_off", total.fell_off),
    ] {
        assert!(v > 0, "no disk took the path {name}: {total:?}");
    }
}

#[test]
fn closed_form_matches_brute_force_monodisperse() {
    run_cases(false);
}

#[test]
fn closed_form_matches_brute_force_polydisperse() {
    run_cases(true);
}
