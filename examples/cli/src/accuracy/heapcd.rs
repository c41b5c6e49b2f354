// SPDX-License-Identifier: MIT OR Apache-2.0
//! A cloneable contact-dynamics bed on the heap (a copy of the small part of
//! `paper::cdbed::HeapCd` this study needs, plus `Clone`, so one settled bed can be stepped
//! many times from the same state), and the energy and finiteness readers of the stress cases.

use crate::error::CliError;
use granbed::cd::{Body, CdContact, CdDef, CdLayout, CdMut, CdRef, CdState, Slot, SolverDef};
use granbed::{BedDef, BedMut, BedRef, BedState, Disk};

/// Heap storage of one CD bed (bed arrays and CD arrays), cloneable.
#[derive(Clone)]
pub struct Cd {
    bst: BedState,
    disks: Vec<Disk>,
    next: Vec<u32>,
    grid: Vec<u32>,
    cst: CdState,
    bodies: Vec<Body>,
    contacts: Vec<CdContact>,
    slots: Vec<Slot>,
}

/// A kernel error with its context, as a run-time error of the driver.
pub fn kerr(context: &str, e: granbed::Error) -> CliError {
    CliError::runtime(format!("{context}: {}", e.as_str()))
}

impl Cd {
    /// A CD bed with room for `extra` disks above the base, the first `ca_first` of them
    /// deposited by the CA model; contact capacity `contacts` (None: 3 × capacity + 64, the
    /// paper driver's choice).
    pub fn new(
        def: &BedDef,
        cd: &CdDef,
        extra: usize,
        ca_first: usize,
        contacts: Option<usize>,
    ) -> Result<Cd, granbed::Error> {
        let cap = def
            .base_count()
            .checked_add(extra)
            .ok_or(granbed::Error::InvalidArgument)?;
        let cc = contacts.unwrap_or(3 * cap + 64);
        let layout = CdLayout::for_def(def, cd, cap, cc)?;
        let bl = layout.bed;
        let mut bst = BedState::new(def, &bl)?;
        let mut disks = vec![Disk::ZERO; bl.capacity];
        let mut next = vec![0u32; bl.capacity];
        let mut grid = vec![0u32; bl.grid_words];
        let mut cst = CdState::new(def, cd, &layout)?;
        let mut bodies = vec![Body::ZERO; bl.capacity];
        let mut contacts = vec![CdContact::ZERO; layout.contacts];
        let mut slots = vec![Slot::ZERO; layout.contacts];
        {
            let mut bed = BedMut::init(&mut bst, &mut disks, &mut next, &mut grid, def, &bl)?;
            if ca_first > 0 {
                bed.deposit(ca_first)?;
            }
            CdMut::init(
                bed,
                &mut cst,
                &mut bodies,
                &mut contacts,
                &mut slots,
                cd,
                &layout,
            )?;
        }
        Ok(Cd {
            bst,
            disks,
            next,
            grid,
            cst,
            bodies,
            contacts,
            slots,
        })
    }

    /// The mutable CD view.
    pub fn cd(&mut self) -> CdMut<'_> {
        let bed = BedMut::attach(
            &mut self.bst,
            &mut self.disks,
            &mut self.next,
            &mut self.grid,
        )
        .expect("arrays sized from the layout");
        CdMut::attach(
            bed,
            &mut self.cst,
            &mut self.bodies,
            &mut self.contacts,
            &mut self.slots,
        )
        .expect("arrays sized from the layout")
    }

    /// The bed (positions).
    pub fn bed(&self) -> BedRef<'_> {
        BedRef::new(&self.bst, &self.disks, &self.next, &self.grid)
            .expect("arrays sized from the layout")
    }

    /// The CD view.
    pub fn view(&self) -> CdRef<'_> {
        CdRef::new(self.bed(), &self.cst, &self.bodies, &self.contacts)
            .expect("arrays sized from the layout")
    }

    /// The CD state record.
    pub fn state(&self) -> &CdState {
        &self.cst
    }

    /// Replaces the solver options (the bed and its warm start are kept).
    pub fn set_solver(&mut self, s: SolverDef) -> Result<(), granbed::Error> {
        self.cst.set_solver(s)
    }

    /// Replaces the whole CD definition (`CdMut::set_def`: the warm start is rescaled to the
    /// new weight impulse).
    pub fn set_def(&mut self, d: &CdDef) -> Result<(), granbed::Error> {
        self.cd().set_def(d)
    }

    /// Mechanical energy of the mobile disks, kinetic + potential (m_i g y_i), in units of
    /// m̄ g d as `StepStats::kinetic_energy`: m_i / m̄ = π ρ r_i² / m̄, ½ I ω² = ¼ m r² ω².
    pub fn energy(&self) -> (f64, f64) {
        let st = &self.cst;
        let g = st.gravity_bed();
        let dens = st.def().density;
        let mbar = st.mass_mean();
        let (mut ke, mut pe) = (0.0, 0.0);
        for (d, b) in self.disks[..self.bst.len()].iter().zip(&self.bodies) {
            if b.fixed != 0 {
                continue;
            }
            let m = dens * std::f64::consts::PI * d.r * d.r / mbar;
            ke += m * (0.5 * (b.vx * b.vx + b.vy * b.vy) + 0.25 * d.r * d.r * b.w * b.w) / g;
            pe += m * d.y;
        }
        (ke, pe)
    }

    /// Every position, radius, velocity, angle and impulse is finite.
    pub fn all_finite(&self) -> bool {
        let n = self.bst.len();
        self.disks[..n]
            .iter()
            .all(|d| d.x.is_finite() && d.y.is_finite() && d.r.is_finite())
            && self.bodies[..n].iter().all(|b| {
                b.vx.is_finite()
                    && b.vy.is_finite()
                    && b.w.is_finite()
                    && b.angle.is_finite()
                    && b.ux.is_finite()
                    && b.uy.is_finite()
            })
            && self.contacts[..self.cst.contact_count()]
                .iter()
                .all(|c| c.pn.is_finite() && c.pt.is_finite() && c.m.is_finite())
    }

    /// Largest overlap (d) over every pair of disks closer than their radii (brute force
    /// through the grid-free list; fine for the study's sizes), minimum image in x.
    pub fn overlap_max(&self) -> f64 {
        let n = self.bst.len();
        let def = self.bst.def();
        let w = def.width;
        let periodic = def.lateral == granbed::Lateral::Periodic;
        let d = &self.disks[..n];
        let mut idx: Vec<usize> = (0..n).collect();
        idx.sort_by(|&a, &b| d[a].y.total_cmp(&d[b].y));
        let rmax = def.max_radius();
        let mut worst = 0.0f64;
        for (p, &a) in idx.iter().enumerate() {
            for &b in &idx[p + 1..] {
                if d[b].y - d[a].y > 2.0 * rmax {
                    break;
                }
                let mut dx = d[b].x - d[a].x;
                if periodic {
                    dx -= w * (dx / w).round();
                }
                let dy = d[b].y - d[a].y;
                let ov = d[a].r + d[b].r - (dx * dx + dy * dy).sqrt();
                worst = worst.max(ov);
            }
        }
        worst
    }
}
