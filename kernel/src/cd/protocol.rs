// SPDX-License-Identifier: MIT OR Apache-2.0
//! The paper's two CD protocols (Sec. IV.A):
//!
//! - **CD deposition** ([`CdMut::deposit`]): the disks of the bed's drop sequence
//!   (`storage::next_drop` on the bed's own DROP and RADIUS streams, so a CA bed and a CD bed
//!   made from the same `BedDef` get the same positions and radii) are released one at a time,
//!   at rest, just above the bed: centre height = (highest point of the bed over
//!   [x - r, x + r]) + r + `release_gap`, so the released disk overlaps nothing. The next disk
//!   is released when the bed has settled (every mobile disk below `speed · v_max` in |v| and
//!   |ω| r for `steps` consecutive steps) or after `max_steps` steps (a settle-cap hit).
//! - **Relaxation of a CA bed** ([`CdMut::relax`]): the packing as it is, every disk at rest,
//!   stepped until settled (or `relax_max_steps`); reports the solid fraction before and
//!   after (`metrics::measure` with the default options) and the displacement of every disk.

use super::state::{CdMut, StepStats};
use crate::error::Error;
use crate::grid::{GridMut, Scan};
use crate::metrics::{self, MetricsDef};
use crate::storage::{Disk, next_drop};

/// Summary of a run of steps (a deposition or a relaxation). The first six fields are the CSV
/// columns `steps,sweeps_mean,residual_max,penetration_max,unconverged_steps,settle_cap_hits`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct RunSummary {
    /// Steps applied.
    pub steps: u64,
    /// Mean sweeps per step.
    pub sweeps_mean: f64,
    /// Largest final relative residual E of any step.
    pub residual_max: f64,
    /// Largest end-of-step overlap of any step, in diameters.
    pub penetration_max: f64,
    /// Steps that stopped at `max_sweeps`.
    pub unconverged_steps: u64,
    /// Released disks that reached the per-disk step cap.
    pub settle_cap_hits: u64,
    /// Total sweeps.
    pub sweeps: u64,
    /// Largest per-contact residual of any step, in units of g Δt.
    pub residual_contact_max: f64,
    /// Disks released (deposition) or 0 (relaxation).
    pub disks: u64,
    /// Largest number of contacts in any step.
    pub contacts_max: u64,
}

impl RunSummary {
    /// Adds one step.
    pub fn add(&mut self, s: &StepStats) {
        self.steps += 1;
        self.sweeps += s.sweeps as u64;
        self.sweeps_mean = self.sweeps as f64 / self.steps as f64;
        self.residual_max = self.residual_max.max(s.residual);
        self.residual_contact_max = self.residual_contact_max.max(s.residual_max);
        self.penetration_max = self.penetration_max.max(s.penetration_max);
        self.contacts_max = self.contacts_max.max(s.contacts as u64);
        if s.converged == 0 {
            self.unconverged_steps += 1;
        }
    }
}

/// What [`CdMut::relax`] reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct RelaxSummary {
    /// The steps.
    pub run: RunSummary,
    /// Solid fraction before (NaN if the density band is empty).
    pub rho_before: f64,
    /// Solid fraction after.
    pub rho_after: f64,
    /// Largest displacement of a disk, in diameters.
    pub disp_max: f64,
    /// Mean displacement of the mobile disks, in diameters.
    pub disp_mean: f64,
    /// 1 if the bed settled, 0 if the step cap stopped it.
    pub settled: u32,
    /// Reserved, 0.
    pub reserved: u32,
}

fn rho_of(bed: &crate::storage::BedRef<'_>) -> f64 {
    match metrics::measure(bed, &MetricsDef::default()) {
        Ok(m) if m.band_valid => m.rho,
        _ => f64::NAN,
    }
}

impl<'a> CdMut<'a> {
    /// Steps until the bed is settled or `max_steps` steps were applied; returns whether it
    /// settled. Steps are added to `sum`.
    pub fn run_until_settled(
        &mut self,
        max_steps: u32,
        sum: &mut RunSummary,
    ) -> Result<bool, Error> {
        let need = self.st.def.settle.steps;
        for _ in 0..max_steps {
            let s = self.step()?;
            sum.add(&s);
            if self.st.quiet >= need {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Highest point of the bed over [x - r, x + r] (0 with a floor, -inf on an empty bed).
    fn top_over(&self, x: f64, r: f64) -> f64 {
        let bst = &*self.bed.st;
        let def = bst.def;
        let disks = &self.bed.disks[..bst.len()];
        let periodic = bst.dims.periodic;
        let mut best = if def.bottom == crate::def::Bottom::Floor {
            0.0
        } else {
            f64::NEG_INFINITY
        };
        let rmax = def.max_radius();
        let grid = crate::grid::GridRef {
            dims: bst.dims,
            words: self.bed.grid,
            next: self.bed.next,
        };
        grid.scan_down(
            disks,
            Scan {
                x,
                reach: r + rmax,
                y_cap: f64::INFINITY,
                y_floor: -2.0 * rmax,
            },
            &mut best,
            |k, best| {
                let d = disks[k as usize];
                let dx = if periodic {
                    crate::geometry::wrap(x - d.x, def.width)
                } else {
                    x - d.x
                };
                let a = dx.abs();
                let top = if a <= r {
                    d.y + d.r
                } else if a < r + d.r {
                    let s = a - r;
                    d.y + libm::sqrt(d.r * d.r - s * s)
                } else {
                    return;
                };
                if top > *best {
                    *best = top;
                }
            },
        );
        best
    }

    /// Releases the next disk of the drop sequence at rest above the bed; returns its index.
    pub fn release(&mut self) -> Result<usize, Error> {
        self.sync_bodies();
        let k = self.bed.st.len();
        if k >= self.bed.st.capacity() {
            return Err(Error::CapacityExceeded);
        }
        let def = self.bed.st.def;
        let (x, r) = {
            let st = &mut *self.bed.st;
            next_drop(&def, &mut st.drop, &mut st.radius)
        };
        let top = self.top_over(x, r);
        let y = top.max(0.0) + r + self.st.def.settle.release_gap;
        self.bed.disks[k] = Disk { x, y, r };
        self.bodies[k] = super::state::Body::ZERO;
        self.bed.st.len += 1;
        self.st.bodies_len += 1;
        GridMut {
            dims: self.bed.st.dims,
            words: self.bed.grid,
            next: self.bed.next,
        }
        .insert(self.bed.disks, k as u32);
        self.st.counters.released += 1;
        self.st.quiet = 0;
        self.st.repeat = super::state::RepeatHint(0);
        Ok(k)
    }

    /// CD deposition of `n` disks (module docs). Refused as a whole (bed unchanged) when
    /// fewer than `n` disk places are left. A step refused for contact capacity stops the run
    /// with `Err(CapacityExceeded)`: the disks released before stay, the refused step is not
    /// applied, the counters keep the record.
    pub fn deposit(&mut self, n: usize) -> Result<RunSummary, Error> {
        if n > self.bed.st.capacity() - self.bed.st.len() {
            return Err(Error::CapacityExceeded);
        }
        let mut sum = RunSummary::default();
        let cap = self.st.def.settle.max_steps;
        for _ in 0..n {
            self.release()?;
            sum.disks += 1;
            if !self.run_until_settled(cap, &mut sum)? {
                sum.settle_cap_hits += 1;
                self.st.counters.settle_cap_hits += 1;
            }
        }
        Ok(sum)
    }

    /// Relaxes the bed as it is (module docs): every velocity and displacement set to zero,
    /// steps until settled (at least `SettleDef::steps`, at most `relax_max_steps`). Writes
    /// the displacement magnitude of disk k (d) to `displacement[k]` for the first
    /// `min(len, displacement.len())` disks (pass `&mut []` to skip).
    pub fn relax(&mut self, displacement: &mut [f64]) -> Result<RelaxSummary, Error> {
        self.reset_motion();
        let rho_before = rho_of(&self.bed.as_ref());
        let mut run = RunSummary::default();
        let settled = self.run_until_settled(self.st.def.settle.relax_max_steps, &mut run)?;
        let rho_after = rho_of(&self.bed.as_ref());
        let (mut dmax, mut dsum, mut nm) = (0.0f64, 0.0, 0u64);
        for (k, b) in self.bodies[..self.st.bodies_len as usize]
            .iter()
            .enumerate()
        {
            let d = libm::sqrt(b.ux * b.ux + b.uy * b.uy);
            if let Some(o) = displacement.get_mut(k) {
                *o = d;
            }
            if b.fixed == 0 {
                dmax = dmax.max(d);
                dsum += d;
                nm += 1;
            }
        }
        Ok(RelaxSummary {
            run,
            rho_before,
            rho_after,
            disp_max: dmax,
            disp_mean: if nm > 0 { dsum / nm as f64 } else { 0.0 },
            settled: settled as u32,
            reserved: 0,
        })
    }
}
