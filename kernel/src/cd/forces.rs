// SPDX-License-Identifier: MIT OR Apache-2.0
//! Readers of the last step's contact forces, for force-chain pictures and balance checks.
//!
//! Forces are the step's impulses divided by Δt (the mean force over the step), in units of
//! the weight m g of a mean disk (m = density π (a² + ab + b²)/3 for radii uniform in [a, b]);
//! torques are in units of m g d. The frame is the one the solver used (the predicted
//! configuration of that step): `n` from the antagonist to the candidate, `t = (-n_y, n_x)`.

use super::local::{Block, residual};
use super::state::{CdRef, FLOOR, WALL_LEFT, WALL_RIGHT};
use super::step::{case_of, inv_mass, law_for, qgap_for};

/// One contact force of the last step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct ContactForce {
    /// Normal x component (from `j` to `i`).
    pub nx: f64,
    /// Normal y component.
    pub ny: f64,
    /// Normal force N on `i`, units of m g (>= 0).
    pub normal: f64,
    /// Tangential force T on `i` along t = (-n_y, n_x), units of m g.
    pub tangential: f64,
    /// Contact torque M on `i`, units of m g d.
    pub torque: f64,
    /// |M| / (mu_r rho N): 1 at the rolling threshold, 0 with no torque or no force
    /// (NaN-free; 0 when mu_r is infinite).
    pub mobilisation: f64,
    /// Candidate disk.
    pub i: u32,
    /// Antagonist disk, or a wall/floor code (`cd::WALL_LEFT`, `cd::WALL_RIGHT`, `cd::FLOOR`).
    pub j: u32,
    /// `local::Case` of the solution, as a number.
    pub case: u32,
    /// Periodic image of `j` (0 nearest).
    pub image: i32,
}

impl<'a> CdRef<'a> {
    fn force_unit(&self) -> f64 {
        let u = &self.st.u;
        1.0 / (u.h * u.mass_mean * u.g)
    }

    /// The rolling length rho of a stored contact (as the solver used it).
    fn rho(&self, i: u32, j: u32) -> f64 {
        let d = self.bed.disks();
        let ri = d[i as usize].r;
        if j >= WALL_LEFT {
            return ri;
        }
        let rj = d[j as usize].r;
        use super::def::RollingRadius::*;
        match self.st.def.rolling_radius {
            Candidate => ri,
            Reduced => ri * rj / (ri + rj),
            Mean => 0.5 * (ri + rj),
            Max => ri.max(rj),
        }
    }

    /// Calls `f` for every contact of the last step.
    pub fn for_each_force(&self, mut f: impl FnMut(ContactForce)) {
        let k = self.force_unit();
        let mu_r = self.st.u.mu_r;
        for c in self.contacts {
            let bound = match c.j {
                WALL_LEFT | WALL_RIGHT => 0.0,
                FLOOR => f64::INFINITY,
                _ => mu_r * self.rho(c.i, c.j),
            } * c.pn;
            let mob = if c.pn > 0.0 && bound.is_finite() && bound > 0.0 {
                c.m.abs() / bound
            } else {
                0.0
            };
            f(ContactForce {
                nx: c.nx,
                ny: c.ny,
                normal: c.pn * k,
                tangential: c.pt * k,
                torque: c.m * k,
                mobilisation: mob,
                i: c.i,
                j: c.j,
                case: case_of(c.case) as u32,
                image: c.image,
            });
        }
    }

    /// Copies the contact forces into `out` (as many as fit); returns how many contacts there are.
    pub fn forces_into(&self, out: &mut [ContactForce]) -> usize {
        let mut n = 0;
        self.for_each_force(|c| {
            if let Some(o) = out.get_mut(n) {
                *o = c;
            }
            n += 1;
        });
        n
    }

    /// Contacts carrying a normal force above `threshold` (units of m g; e.g. 1e-6).
    pub fn force_bearing(&self, threshold: f64) -> usize {
        let k = self.force_unit();
        self.contacts
            .iter()
            .filter(|c| c.pn * k > threshold)
            .count()
    }

    /// Net force and torque on every disk from the last step's impulses plus its weight,
    /// `(F_x, F_y, τ)` in units of m g and m g d: zero for a disk in static equilibrium (the
    /// paper's "calculated forces exactly balance all particles", Sec. IV.A). Writes the first
    /// `min(len, out.len())` disks; fixed disks get only their contact forces (no weight).
    /// Returns the number of disks.
    pub fn net_forces_into(&self, out: &mut [[f64; 3]]) -> usize {
        let disks = self.bed.disks();
        let n = disks.len().min(out.len());
        let k = self.force_unit();
        let u = &self.st.u;
        let density = self.st.def.density;
        for (o, (d, b)) in out[..n].iter_mut().zip(disks.iter().zip(self.bodies)) {
            let m = density * core::f64::consts::PI * d.r * d.r;
            *o = if b.fixed != 0 {
                [0.0; 3]
            } else {
                [0.0, -m / u.mass_mean, 0.0]
            };
        }
        for c in self.contacts {
            let (nx, ny) = (c.nx, c.ny);
            let fx = (c.pn * nx - c.pt * ny) * k;
            let fy = (c.pn * ny + c.pt * nx) * k;
            let ri = disks[c.i as usize].r;
            if let Some(o) = out.get_mut(c.i as usize) {
                o[0] += fx;
                o[1] += fy;
                o[2] += (c.m - ri * c.pt) * k;
            }
            if c.j < WALL_LEFT {
                let rj = disks[c.j as usize].r;
                if let Some(o) = out.get_mut(c.j as usize) {
                    o[0] -= fx;
                    o[1] -= fy;
                    o[2] -= (rj * c.pt + c.m) * k;
                }
            }
        }
        disks.len()
    }

    /// Natural-map residual of every contact of the last step at the final velocities, in
    /// units of g Δt (the per-contact quantity behind `StepStats::residual_max`, here at the
    /// end of the solve). Writes the first `min(n, out.len())`; returns the number of contacts.
    pub fn residuals_into(&self, out: &mut [f64]) -> usize {
        let disks = self.bed.disks();
        let u = &self.st.u;
        let cd = &self.st.def;
        let gh = u.g * u.h;
        for (o, c) in out.iter_mut().zip(self.contacts) {
            let ra = disks[c.i as usize].r;
            let b_mobile = c.j < WALL_LEFT && self.bodies[c.j as usize].fixed == 0;
            let rb = if c.j < WALL_LEFT {
                disks[c.j as usize].r
            } else {
                0.0
            };
            let (im_a, ii_a) = inv_mass(cd.density, ra);
            let (im_b, ii_b) = if b_mobile {
                inv_mass(cd.density, rb)
            } else {
                (0.0, 0.0)
            };
            let blk = Block::for_pair(im_a, ii_a, ra, im_b, ii_b, rb);
            let law = law_for(cd, u, c.j, ra, rb);
            let ba = &self.bodies[c.i as usize];
            let (mut dvx, mut dvy, mut wb) = (ba.vx, ba.vy, 0.0);
            if b_mobile {
                let bb = &self.bodies[c.j as usize];
                dvx -= bb.vx;
                dvy -= bb.vy;
                wb = bb.w;
            }
            let (nx, ny) = (c.nx, c.ny);
            let un = nx * dvx + ny * dvy + qgap_for(u, c.gap, ra + if rb > 0.0 { rb } else { ra });
            let ut = -ny * dvx + nx * dvy - ra * ba.w - rb * wb;
            let ur = ba.w - wb;
            let p = [c.pn, c.pt, c.m];
            let wp = blk.apply(p);
            let q = [un - wp[0], ut - wp[1], ur - wp[2]];
            *o = residual(&blk, &law, q, p) / gh;
        }
        self.contacts.len()
    }
}
