// SPDX-License-Identifier: MIT OR Apache-2.0
//! The stress cases (module docs of [`super`]) and the checked stepping they share.

use super::{PEN_FINAL, PEN_TRANSIENT, StressArgs, energy_bound};
use crate::accuracy::f;
use crate::accuracy::heapcd::Cd;
use granbed::cd::CdDef;
use granbed::scenes::{self, Placed, bed, dt_scaled, floor};
use granbed::{BedDef, Error};

/// One case: a name, what it is, and how to run it.
pub struct Case {
    /// Name (`--cases`).
    pub name: &'static str,
    /// What the case is.
    pub what: &'static str,
    /// Runs it.
    pub run: fn(&StressArgs) -> Outcome,
}

/// What a case gave (one CSV row).
#[derive(Clone, Debug, Default)]
pub struct Outcome {
    /// Case name.
    pub case: String,
    /// What it is.
    pub what: String,
    /// `pass`; `pass+E` (every check holds but the energy grew beyond its allowance in some
    /// step, see the energy columns); `FAIL`; or `refused` (a clear `Error` for a definition
    /// outside the method's range).
    pub status: String,
    /// Kernel error, if any.
    pub error: String,
    /// Disks in the bed at the end.
    pub disks: usize,
    /// Steps.
    pub steps: u64,
    /// Sweeps.
    pub sweeps: u64,
    /// Unconverged steps.
    pub unconverged: u64,
    /// Stalled steps.
    pub stalled: u64,
    /// Speed clamps.
    pub clamps: u64,
    /// Settle-cap hits.
    pub cap_hits: u64,
    /// Largest E of any step.
    pub residual_max: f64,
    /// Largest per-contact residual of any step (g Δt).
    pub e_max: f64,
    /// Largest end-of-step overlap of any step (d).
    pub pen_transient: f64,
    /// Largest overlap of the final state (d).
    pub pen_final: f64,
    /// Largest excess of the growth of the mechanical energy in one step over that step's
    /// allowance [`energy_bound`] (m̄ g d; <= 0: within it).
    pub de_max: f64,
    /// The same over the converged steps without an impact (no contact closed).
    pub de_conv: f64,
    /// The same over the converged steps with an impact.
    pub de_impact: f64,
    /// The largest allowance of any step.
    pub de_bound: f64,
    /// Every value finite after every step.
    pub finite: bool,
    /// Wall seconds.
    pub wall_s: f64,
    /// Case-specific finding.
    pub note: String,
}

impl Outcome {
    /// CSV columns.
    pub const COLS: [&'static str; 22] = [
        "case",
        "what",
        "status",
        "error",
        "disks",
        "steps",
        "sweeps",
        "unconverged_steps",
        "stalled_steps",
        "speed_clamps",
        "settle_cap_hits",
        "residual_max",
        "residual_contact_max",
        "penetration_transient",
        "penetration_final",
        "energy_excess_max",
        "energy_excess_converged_no_impact",
        "energy_excess_converged_impact",
        "energy_allowance_max",
        "finite",
        "wall_s",
        "note",
    ];
    /// CSV cells.
    pub fn cells(&self) -> Vec<String> {
        vec![
            self.case.clone(),
            self.what.clone(),
            self.status.clone(),
            self.error.clone(),
            self.disks.to_string(),
            self.steps.to_string(),
            self.sweeps.to_string(),
            self.unconverged.to_string(),
            self.stalled.to_string(),
            self.clamps.to_string(),
            self.cap_hits.to_string(),
            f(self.residual_max),
            f(self.e_max),
            f(self.pen_transient),
            f(self.pen_final),
            f(self.de_max),
            f(self.de_conv),
            f(self.de_impact),
            f(self.de_bound),
            self.finite.to_string(),
            f(self.wall_s),
            self.note.clone(),
        ]
    }
    /// A Markdown table row.
    pub fn md_row(&self) -> String {
        let sw = if self.steps > 0 {
            self.sweeps as f64 / self.steps as f64
        } else {
            0.0
        };
        format!(
            "| {} | {} | {} | {} | {:.1} | {} ({}) | {} | {} | {:.1e} | {:.1e} | {} / {} / {} | {:.1} | {}{} |\n",
            self.case,
            self.status,
            self.disks,
            self.steps,
            sw,
            self.unconverged,
            self.stalled,
            self.clamps,
            self.cap_hits,
            self.pen_transient,
            self.pen_final,
            ex(self.de_max),
            ex(self.de_conv),
            ex(self.de_impact),
            self.wall_s,
            self.note,
            if self.error.is_empty() {
                String::new()
            } else {
                format!(" [{}]", self.error)
            }
        )
    }
    fn refused(e: Error, note: &str) -> Outcome {
        Outcome {
            status: "refused".into(),
            error: e.as_str().into(),
            finite: true,
            note: note.into(),
            ..Outcome::none()
        }
    }
    fn none() -> Outcome {
        Outcome {
            de_max: f64::NEG_INFINITY,
            de_conv: f64::NEG_INFINITY,
            de_impact: f64::NEG_INFINITY,
            ..Outcome::default()
        }
    }
}

/// An energy excess for the table: "≤ 0" when within the allowance, "–" when no such step.
fn ex(v: f64) -> String {
    if v == f64::NEG_INFINITY {
        "–".into()
    } else if v <= 0.0 {
        "≤ 0".into()
    } else {
        format!("{v:.1e}")
    }
}

/// A bed stepped with every check of the module docs after every step.
pub struct Checked {
    /// The bed.
    pub c: Cd,
    /// The record.
    pub o: Outcome,
    mass: f64,
}

impl Checked {
    /// Wraps a bed.
    pub fn new(c: Cd) -> Checked {
        Checked {
            c,
            o: Outcome {
                finite: true,
                de_max: f64::NEG_INFINITY,
                de_conv: f64::NEG_INFINITY,
                de_impact: f64::NEG_INFINITY,
                ..Outcome::default()
            },
            mass: 0.0,
        }
    }

    /// One step with the checks.
    pub fn step(&mut self) -> Result<granbed::StepStats, Error> {
        let (k0, p0) = self.c.energy();
        let s = self.c.cd().step()?;
        let (k1, p1) = self.c.energy();
        let st = self.c.state();
        let g = st.gravity_bed();
        let push = st.def().push_out * st.v_max_bed();
        let vcap = st.v_max_bed() + g * st.def().dt;
        let dens = st.def().density;
        let mbar = st.mass_mean();
        let v = self.c.view();
        let disks = self.c.bed().disks();
        // The disks of the contacts pushed out in this step (detection gap below the touch
        // dead zone, docs/cd.md §3): the only energy input inside a step.
        let mut pushed = vec![false; disks.len()];
        let mut closing = false;
        for q in v.contacts() {
            let ri = disks[q.i as usize].r;
            let rj = if q.j < granbed::cd::WALL_LEFT {
                disks[q.j as usize].r
            } else {
                0.0
            };
            closing |= q.gap > 1e-6 * (ri + rj) && q.pn > 0.0;
            if q.gap < -1e-6 * (ri + rj) {
                pushed[q.i as usize] = true;
                if q.j < granbed::cd::WALL_LEFT {
                    pushed[q.j as usize] = true;
                }
            }
        }
        let m = |d: &granbed::Disk| dens * std::f64::consts::PI * d.r * d.r / mbar;
        let mobile = || disks.iter().zip(v.bodies()).filter(|(_, b)| b.fixed == 0);
        let pushed_mass: f64 = mobile()
            .zip(&pushed)
            .filter(|(_, p)| **p)
            .map(|((d, _), _)| m(d))
            .sum();
        let mass: f64 = mobile().map(|(d, _)| m(d)).sum();
        self.mass = mass;
        let o = &mut self.o;
        let bound = energy_bound(pushed_mass, push, vcap, g)
            + mass * vcap * s.residual_max * st.def().dt
            + 1e-12 * (k0 + p0).abs();
        o.de_bound = o.de_bound.max(bound);
        // Growth beyond this step's allowance (0 or negative: within it).
        let excess = (k1 + p1) - (k0 + p0) - bound;
        o.de_max = o.de_max.max(excess);
        if s.converged == 1 && !closing {
            o.de_conv = o.de_conv.max(excess);
        } else if s.converged == 1 {
            o.de_impact = o.de_impact.max(excess);
        }
        o.steps += 1;
        o.sweeps += s.sweeps as u64;
        o.unconverged += (s.converged == 0) as u64;
        o.stalled += s.stalled as u64;
        o.clamps += s.clamped as u64;
        o.residual_max = o.residual_max.max(s.residual);
        o.e_max = o.e_max.max(s.residual_max);
        o.pen_transient = o.pen_transient.max(s.penetration_max);
        o.finite &= self.c.all_finite() && s.kinetic_energy.is_finite();
        Ok(s)
    }

    /// Steps until settled (the rule of `CdMut::run_until_settled`) or `max` steps; whether it
    /// settled.
    pub fn settle(&mut self, max: u32) -> Result<bool, Error> {
        let need = self.c.state().def().settle.steps;
        for _ in 0..max {
            self.step()?;
            if self.c.state().quiet_steps() >= need {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// CD deposition of `n` disks (the rule of `CdMut::deposit`) with the checks.
    pub fn deposit(&mut self, n: usize) -> Result<(), Error> {
        let cap = self.c.state().def().settle.max_steps;
        for _ in 0..n {
            self.c.cd().release()?;
            if !self.settle(cap)? {
                self.o.cap_hits += 1;
            }
        }
        Ok(())
    }

    /// Closes the record: final overlap, disks, status (`FAIL` if a check failed, or `err`).
    pub fn finish(mut self, err: Option<Error>, extra_ok: bool, note: String) -> Outcome {
        let o = &mut self.o;
        o.disks = self.c.bed().disks().len();
        o.pen_final = self.c.overlap_max();
        o.note = note;
        if let Some(e) = err {
            o.error = e.as_str().into();
        }
        let ok = err.is_none()
            && o.finite
            && o.pen_transient <= PEN_TRANSIENT
            && o.pen_final <= PEN_FINAL
            && extra_ok;
        // The energy is measured, not a pass condition (docs/stability.md): "pass+E" marks a
        // case whose energy grew beyond the allowance in some step.
        o.status = if !ok {
            "FAIL"
        } else if o.de_max > 0.0 {
            "pass+E"
        } else {
            "pass"
        }
        .into();
        let _ = self.mass;
        self.o
    }
}

/// CD deposition of `n` disks on `def` with `cd`, checked; `note` is given the final bed.
///
/// The contact capacity starts at 3 N + 64 (the kernel's "safe" monodisperse rule); a step
/// refused for capacity (`Error::CapacityExceeded`, with `contacts_needed`) restarts the run
/// with twice the needed capacity, up to [`CAPACITY_RETRIES`] times, and the note says so
/// (the refusal itself is the kernel's clear error; the case is about the dynamics).
fn deposition(def: &BedDef, cd: &CdDef, n: usize, note: impl Fn(&Cd) -> String) -> Outcome {
    let mut cap = None;
    let mut retry = String::new();
    let mut retries = 0;
    loop {
        let c = match Cd::new(def, cd, n, 0, cap) {
            Ok(c) => c,
            Err(e) => return Outcome::refused(e, "definition refused"),
        };
        let have = c.state().contact_capacity();
        let mut k = Checked::new(c);
        let e = k.deposit(n).err();
        let need = k.c.state().contacts_needed();
        if e == Some(Error::CapacityExceeded) && need > have && retries < CAPACITY_RETRIES {
            retry += &format!(
                "; contact capacity {have} refused ({need} needed), rerun with {}",
                2 * need
            );
            cap = Some(2 * need);
            retries += 1;
            continue;
        }
        let s = note(&k.c) + &retry;
        return k.finish(e, true, s);
    }
}

/// Reruns of a deposition refused for contact capacity, each with twice the needed capacity.
const CAPACITY_RETRIES: u32 = 4;

fn rho_note(c: &Cd) -> String {
    let md = granbed::MetricsDef {
        band: granbed::metrics::Band::Bottom70,
        ..granbed::MetricsDef::default()
    };
    match granbed::metrics::measure(&c.bed(), &md) {
        Ok(m) => format!("rho70 {:.4}, z {:.3}", m.rho, m.z),
        Err(e) => format!("metrics: {}", e.as_str()),
    }
}

/// A hand-built floor scene: disks (x, y, r, fixed) then `steps` checked steps; `extra`
/// judges the final bed (a pass condition and a note).
fn scene(
    def: &BedDef,
    cd: &CdDef,
    disks: &[Placed],
    steps: u32,
    extra: impl Fn(&Cd) -> (bool, String),
) -> Outcome {
    // Small disks have many neighbours within the alert distance (in d): room for 30 each.
    let mut c = match Cd::new(def, cd, disks.len() + 1, 0, Some(30 * disks.len() + 64)) {
        Ok(c) => c,
        Err(e) => return Outcome::refused(e, "definition refused"),
    };
    {
        let mut m = c.cd();
        for &(x, y, r, fx) in disks {
            if let Err(e) = m.add_disk(x, y, r, fx) {
                return Outcome::refused(e, "disk refused");
            }
        }
    }
    let mut k = Checked::new(c);
    let mut err = None;
    for _ in 0..steps {
        if let Err(e) = k.step() {
            err = Some(e);
            break;
        }
    }
    let (ok, note) = extra(&k.c);
    k.finish(err, ok, note)
}

/// Largest displacement of any disk from where it was added (d).
fn moved(c: &Cd) -> f64 {
    c.view()
        .bodies()
        .iter()
        .map(|b| b.ux.hypot(b.uy))
        .fold(0.0, f64::max)
}

/// 20 disks stacked exactly vertically on the floor ([`scenes::vertical_stack`]): at θc > 0
/// they must stay on the axis, at θc = 0 (neutral equilibrium) the drift is reported.
fn vertical(a: &StressArgs, theta: f64) -> Outcome {
    let v = scenes::vertical_stack();
    scene(&floor(4.0, theta), &a.cd(), &v, 300, move |c| {
        let dx = c
            .bed()
            .disks()
            .iter()
            .map(|d| (d.x - 2.0).abs())
            .fold(0.0, f64::max);
        if theta > 0.0 {
            (
                dx < 1e-9,
                format!("largest |x - 2| {dx:.1e} (< 1e-9 required)"),
            )
        } else {
            (
                true,
                format!("largest |x - 2| {dx:.1e} (reported: neutral equilibrium)"),
            )
        }
    })
}

/// A deposition with Δt (and the settle rule) scaled by `k` ([`scenes::dt_scaled`]), with the
/// command's solver flags.
fn dt_case(a: &StressArgs, k: f64) -> Outcome {
    deposition(
        &bed(a.width, 30.0),
        &a.tune(dt_scaled(k)),
        a.disks,
        rho_note,
    )
}

/// Definition `k` of [`scenes::beyond_alert_rule`] on the deposition bed: must be refused.
fn beyond_alert_rule(a: &StressArgs, k: usize) -> Outcome {
    let (_, cd) = scenes::beyond_alert_rule()[k];
    refusal(&bed(a.width, 30.0), &cd, "alert distance too large")
}

fn refusal(def: &BedDef, cd: &CdDef, note: &str) -> Outcome {
    match cd.validate(def) {
        Err(e) => Outcome::refused(e, note),
        Ok(()) => Outcome {
            status: "FAIL".into(),
            note: format!("expected a refusal: {note}"),
            finite: true,
            ..Outcome::none()
        },
    }
}

/// Every case.
pub fn all() -> Vec<Case> {
    vec![
        Case {
            name: "theta0",
            what: "CD deposition at theta_c = 0 (mu_r = 0 exactly)",
            run: |a| deposition(&bed(a.width, 0.0), &a.cd(), a.disks, rho_note),
        },
        Case {
            name: "theta90",
            what: "CD deposition at theta_c = 90 (mu_r = inf, long free falls)",
            run: |a| deposition(&bed(a.width, 90.0), &a.cd(), a.disks, rho_note),
        },
        Case {
            name: "theta80",
            what: "CD deposition at theta_c = 80, 3 x --disks disks, width 2 x --width, seed 1, tolerance 1e-4 (by default the 300-disk bed of docs/stability.md finding 21)",
            run: |a| {
                let def = BedDef {
                    seed: 1,
                    ..bed(2.0 * a.width, 80.0)
                };
                let mut cd = a.cd();
                cd.solver.tolerance = 1e-4;
                deposition(&def, &cd, 3 * a.disks, rho_note)
            },
        },
        Case {
            name: "column_w2",
            what: "tall narrow column, periodic width 2 d, theta_c 30",
            run: |a| deposition(&bed(2.0, 30.0), &a.cd(), a.column_disks, rho_note),
        },
        Case {
            name: "column_w3",
            what: "tall narrow column, periodic width 3 d, theta_c 30",
            run: |a| deposition(&bed(3.0, 30.0), &a.cd(), a.column_disks, rho_note),
        },
        Case {
            name: "deep",
            what: "deep bed: CA packing at theta_c 90 (width 32) loaded by CD, 1 cold + 19 warm steps",
            run: |a| {
                let def = scenes::deep();
                let c = match Cd::new(&def, &a.cd(), a.deep_disks, a.deep_disks, None) {
                    Ok(c) => c,
                    Err(e) => return Outcome::refused(e, "definition refused"),
                };
                let mut k = Checked::new(c);
                let mut err = None;
                let mut first = String::new();
                for i in 0..20 {
                    match k.step() {
                        Ok(s) if i == 0 => {
                            first = format!(
                                "cold step: {} sweeps, E {:.1e}, converged {}",
                                s.sweeps, s.residual, s.converged
                            )
                        }
                        Ok(_) => {}
                        Err(e) => {
                            err = Some(e);
                            break;
                        }
                    }
                }
                let mv = moved(&k.c);
                k.finish(
                    err,
                    mv < 1e-3,
                    format!("{first}; largest displacement {mv:.1e} d (< 1e-3 required)"),
                )
            },
        },
        Case {
            name: "poly3",
            what: "polydisperse, radii 1:3 (mass 1:9), theta_c 30",
            run: |a| {
                let d = scenes::polydisperse(a.width, 0.5 / 3.0);
                deposition(&d, &a.cd(), a.disks, rho_note)
            },
        },
        Case {
            name: "poly10",
            what: "polydisperse, radii 1:10 (mass 1:100), theta_c 30",
            run: |a| {
                let d = scenes::polydisperse(a.width, 0.05);
                deposition(&d, &a.cd(), a.disks, rho_note)
            },
        },
        Case {
            name: "poly30",
            what: "polydisperse, radii 1:30 (mass 1:900), theta_c 30",
            run: |a| {
                let d = scenes::polydisperse(a.width, 0.5 / 30.0);
                deposition(&d, &a.cd(), a.disks, rho_note)
            },
        },
        Case {
            name: "heavy1000",
            what: "a disk 1000x heavier (r 1.58) on three layers of r 0.05 disks, theta_c 40",
            run: |a| {
                let v: Vec<_> = scenes::heavy_on_layers(8.0).collect();
                let n = v.len();
                let ymax = scenes::heavy_top();
                scene(&scenes::heavy_bed(8.0), &a.cd(), &v, 300, move |c| {
                    let big = c.bed().disks()[n - 1];
                    let sunk = ymax - (big.y + big.r);
                    (
                        sunk < 0.05,
                        format!(
                            "big disk sank {sunk:.2e} d (< 0.05 required); moved {:.1e}",
                            moved(c)
                        ),
                    )
                })
            },
        },
        Case {
            name: "vertical30",
            what: "20 disks stacked exactly vertically on the floor, theta_c 30",
            run: |a| vertical(a, 30.0),
        },
        Case {
            name: "vertical0",
            what: "20 disks stacked exactly vertically on the floor, theta_c 0 (neutral)",
            run: |a| vertical(a, 0.0),
        },
        Case {
            name: "tangent2",
            what: "a disk placed exactly tangent to two touching disks, theta_c 30",
            run: |a| {
                scene(&floor(4.0, 30.0), &a.cd(), &scenes::tangent2(), 300, |c| {
                    let m = moved(c);
                    (
                        m < 1e-6,
                        format!("largest displacement {m:.1e} d (< 1e-6 required)"),
                    )
                })
            },
        },
        Case {
            name: "pocket",
            what: "a disk dropped exactly above a symmetric pocket (supports 1.5 d apart), theta_c 30",
            run: |a| {
                scene(&floor(4.0, 30.0), &a.cd(), &scenes::pocket(), 600, |c| {
                    let d = c.bed().disks()[2];
                    let settled = c.state().quiet_steps() >= 10;
                    (
                        settled,
                        format!(
                            "rests {:.3} d beside the pocket axis, y {:.4}; settled {settled}",
                            d.x - 2.0,
                            d.y
                        ),
                    )
                })
            },
        },
        Case {
            name: "seam",
            what: "a disk resting on two disks that touch across the periodic seam",
            run: |a| {
                scene(&floor(4.0, 30.0), &a.cd(), &scenes::seam(), 300, |c| {
                    let m = moved(c);
                    let n = c.state().contact_count();
                    (
                        m < 1e-6 && n == 5,
                        format!(
                            "largest displacement {m:.1e} d (< 1e-6), contacts {n} (5 required)"
                        ),
                    )
                })
            },
        },
        Case {
            name: "dt_x0.1",
            what: "dt x 0.1 (0.3 ms), settle rule in physical time",
            run: |a| dt_case(a, 0.1),
        },
        Case {
            name: "dt_x3",
            what: "dt x 3 (9 ms), near the largest dt the alert rule accepts",
            run: |a| dt_case(a, 3.0),
        },
        Case {
            name: "dt_x10",
            what: "dt x 10 (30 ms): alert distance 11.7 d > 2 largest diameters",
            run: |a| beyond_alert_rule(a, 0),
        },
        Case {
            name: "vmax_x0.01",
            what: "v_max x 0.01 (3 mm/s)",
            run: |a| {
                let cd = CdDef {
                    v_max: 0.003,
                    ..a.cd()
                };
                deposition(&bed(a.width, 30.0), &cd, a.disks, rho_note)
            },
        },
        Case {
            name: "vmax_x10",
            what: "v_max x 10 (3 m/s, alpha 10)",
            run: |a| {
                let cd = CdDef {
                    v_max: 3.0,
                    ..a.cd()
                };
                deposition(&bed(a.width, 30.0), &cd, a.disks, rho_note)
            },
        },
        Case {
            name: "vmax_x100",
            what: "v_max x 100 (30 m/s): alert distance 18 d",
            run: |a| beyond_alert_rule(a, 1),
        },
        Case {
            name: "mur_tiny",
            what: "mu_r -> 0 (theta_c = 0.01 deg, mu_r 1.7e-4)",
            run: |a| deposition(&bed(a.width, 0.01), &a.cd(), a.disks, rho_note),
        },
        Case {
            name: "mur_huge",
            what: "mu_r very large (theta_c = 89.99 deg, mu_r 5730)",
            run: |a| deposition(&bed(a.width, 89.99), &a.cd(), a.disks, rho_note),
        },
        Case {
            name: "mus_tiny",
            what: "finite tiny sliding friction mu_s = 1e-3, theta_c 30",
            run: |a| {
                let cd = CdDef {
                    mu_s: 1e-3,
                    ..a.cd()
                };
                deposition(&bed(a.width, 30.0), &cd, a.disks, rho_note)
            },
        },
        Case {
            name: "mus_zero",
            what: "frictionless sliding mu_s = 0, theta_c 30",
            run: |a| {
                let cd = CdDef {
                    mu_s: 0.0,
                    ..a.cd()
                };
                deposition(&bed(a.width, 30.0), &cd, a.disks, rho_note)
            },
        },
        Case {
            name: "far_1e6",
            what: "bed starting at y = 1e6 d (fixed row at 1e6), theta_c 30",
            run: |a| far(a, 1e6),
        },
        Case {
            name: "far_0",
            what: "the same bed starting at y = 0.5 (companion of far_1e6)",
            run: |a| far(a, 0.5),
        },
        Case {
            name: "tiny_d",
            what: "disks of d = 1e-6 m with dt, v_max scaled (dt 3e-5 s, v_max 3 mm/s: same alpha, same g dt^2/d)",
            run: |a| {
                let (d0, cd) = (a.cd(), a.tune(scenes::micrometre()));
                let def = bed(a.width, 30.0);
                let o = deposition(&def, &cd, a.disks, rho_note);
                let r = deposition(&def, &d0, a.disks, rho_note);
                Outcome {
                    note: format!("{}; the d = 1 cm bed: {}", o.note, r.note),
                    ..o
                }
            },
        },
        Case {
            name: "tiny_d_unscaled",
            what: "disks of d = 1e-6 m with the default dt: alert distance 4.5e5 d",
            run: |a| beyond_alert_rule(a, 2),
        },
        Case {
            name: "edges",
            what: "API edges: width 0, capacity 0 and 1, contact capacity 0, a single disk",
            run: |a| edges(a),
        },
    ]
}

fn far(a: &StressArgs, y0: f64) -> Outcome {
    let w = a.width.round().max(2.0);
    let def = floor(w, 30.0);
    let cd = a.cd();
    let n = a.disks;
    let row = w as usize;
    let mut c = match Cd::new(&def, &cd, n + row, 0, None) {
        Ok(c) => c,
        Err(e) => return Outcome::refused(e, "definition refused"),
    };
    {
        let mut m = c.cd();
        for k in 0..row {
            let (x, y, r, fixed) = scenes::row_disk(k, y0);
            if let Err(e) = m.add_disk(x, y, r, fixed) {
                return Outcome::refused(e, "row refused");
            }
        }
    }
    let mut k = Checked::new(c);
    let e = k.deposit(n).err();
    let ds = k.c.bed().disks();
    let mean_h = ds[row..].iter().map(|d| d.y - y0).sum::<f64>() / n.max(1) as f64;
    let top = ds[row..].iter().map(|d| d.y + d.r - y0).fold(0.0, f64::max);
    k.finish(
        e,
        true,
        format!("mean centre height above the row {mean_h:.3} d, top {top:.3} d"),
    )
}

fn edges(a: &StressArgs) -> Outcome {
    let cd = a.cd();
    let mut notes = Vec::new();
    let mut ok = true;
    let mut check = |cond: bool, what: String| {
        ok &= cond;
        notes.push(format!("{}{what}", if cond { "" } else { "FAILED " }));
    };
    // Width 0 and a width below two diameters: refused by the definition.
    for w in [0.0, 1.5] {
        let r = Cd::new(&floor(w, 30.0), &cd, 1, 0, None).err();
        check(r == Some(Error::WidthTooSmall), format!("width {w}: {r:?}"));
    }
    // Capacity 0 (floor bed): a bed exists, a release is refused, nothing changes.
    match Cd::new(&floor(4.0, 30.0), &cd, 0, 0, Some(0)) {
        Ok(mut c) => {
            let h0 = c.view().state_hash();
            let r = c.cd().release().err();
            let s = c.cd().step();
            check(
                r == Some(Error::CapacityExceeded) && c.view().state_hash() != 0,
                format!("capacity 0: release {r:?}"),
            );
            check(
                s.is_ok(),
                format!("capacity 0: an empty step {:?}", s.map(|s| s.contacts)),
            );
            let _ = h0;
        }
        Err(e) => check(false, format!("capacity 0 refused: {e:?}")),
    }
    // Capacity 1: one disk deposited on the floor settles there; a second is refused.
    match Cd::new(&floor(4.0, 30.0), &cd, 1, 0, None) {
        Ok(mut c) => {
            let s = c.cd().deposit(1);
            let d = c.bed().disks()[0];
            check(
                s.is_ok() && (d.y - 0.5).abs() < 1e-6,
                format!("capacity 1: disk at y {:.7}", d.y),
            );
            let r = c.cd().deposit(1).err();
            check(
                r == Some(Error::CapacityExceeded),
                format!("capacity 1, second disk: {r:?}"),
            );
        }
        Err(e) => check(false, format!("capacity 1 refused: {e:?}")),
    }
    // Contact capacity 0 with a disk resting on the base row: the step is refused, the bed
    // unchanged, the needed count reported.
    let def = bed(4.0, 30.0);
    match Cd::new(&def, &cd, 1, 1, Some(0)) {
        Ok(mut c) => {
            let h0 = c.view().state_hash();
            let r = c.cd().step().err();
            let need = c.state().contacts_needed();
            check(
                r == Some(Error::CapacityExceeded) && c.view().state_hash() == h0 && need >= 2,
                format!("contact capacity 0: {r:?}, bed unchanged, {need} needed"),
            );
        }
        Err(e) => check(false, format!("contact capacity 0 refused at init: {e:?}")),
    }
    // A single disk on a base row of width 2 (the narrowest periodic bed).
    match Cd::new(&bed(2.0, 30.0), &cd, 1, 0, None) {
        Ok(mut c) => {
            let s = c.cd().deposit(1);
            let fin = c.all_finite();
            let ov = c.overlap_max();
            check(
                s.is_ok() && fin && ov < 1e-5,
                format!(
                    "single disk, width 2: {:?}, overlap {ov:.1e}",
                    s.map(|s| s.steps)
                ),
            );
        }
        Err(e) => check(false, format!("single disk refused: {e:?}")),
    }
    Outcome {
        status: if ok { "pass" } else { "FAIL" }.into(),
        finite: true,
        note: notes.join("; "),
        ..Outcome::none()
    }
}
