// SPDX-License-Identifier: MIT OR Apache-2.0
//! A contact-dynamics bed whose storage lives in `Vec`s, for the picture beds of the study
//! (Fig. 5: the CA bed relaxed by CD and the CD deposition of the same drop sequence; Fig. 9),
//! which need positions, velocities and contact forces, not only a row of metrics.
//!
//! Contact capacity: 3 N + 64 for N disks (`granbed::cd::CdLayout::for_def`: "a safe capacity").

use crate::error::CliError;
use crate::heap::kernel_err;
use granbed::cd::{Body, CdContact, CdDef, CdLayout, CdMut, CdRef, CdState, Slot, WALL_LEFT};
use granbed::{BedDef, BedMut, BedRef, BedState, Disk};

/// Heap storage of one CD bed: the bed's state and arrays, and the CD state and arrays.
pub struct HeapCd {
    bst: BedState,
    disks: Vec<Disk>,
    next: Vec<u32>,
    grid: Vec<u32>,
    cst: CdState,
    bodies: Vec<Body>,
    contacts: Vec<CdContact>,
    slots: Vec<Slot>,
}

fn alloc<T: Clone>(n: usize, fill: T, what: &str) -> Result<Vec<T>, CliError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| CliError::runtime(format!("cannot allocate {n} {what}")))?;
    v.resize(n, fill);
    Ok(v)
}

impl HeapCd {
    /// A CD bed with room for `deposited` disks above the base; the first `ca_first` of them
    /// deposited by the critical-angle model before the CD state is made (every disk then at
    /// rest): `ca_first = 0` for a CD deposition, `ca_first = deposited` for a CA bed to relax.
    pub fn new(
        def: &BedDef,
        cd: &CdDef,
        deposited: usize,
        ca_first: usize,
    ) -> Result<HeapCd, CliError> {
        let cap = def
            .base_count()
            .checked_add(deposited)
            .ok_or_else(|| CliError::usage("too many particles"))?;
        let layout =
            CdLayout::for_def(def, cd, cap, 3 * cap + 64).map_err(|e| kernel_err("CD bed", e))?;
        let bl = layout.bed;
        let mut bst = BedState::new(def, &bl).map_err(|e| kernel_err("bed", e))?;
        let mut disks = alloc(bl.capacity, Disk::ZERO, "disks")?;
        let mut next = alloc(bl.capacity, 0u32, "links")?;
        let mut grid = alloc(bl.grid_words, 0u32, "grid words")?;
        let mut cst = CdState::new(def, cd, &layout).map_err(|e| kernel_err("CD bed", e))?;
        let mut bodies = alloc(bl.capacity, Body::ZERO, "bodies")?;
        let mut contacts = alloc(layout.contacts, CdContact::ZERO, "contacts")?;
        let mut slots = alloc(layout.contacts, Slot::ZERO, "contact slots")?;
        {
            let mut bed = BedMut::init(&mut bst, &mut disks, &mut next, &mut grid, def, &bl)
                .map_err(|e| kernel_err("bed", e))?;
            if ca_first > 0 {
                bed.deposit(ca_first)
                    .map_err(|e| CliError::runtime(format!("CA deposition: {}", e.as_str())))?;
            }
            CdMut::init(
                bed,
                &mut cst,
                &mut bodies,
                &mut contacts,
                &mut slots,
                cd,
                &layout,
            )
            .map_err(|e| kernel_err("CD bed", e))?;
        }
        Ok(HeapCd {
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

    /// Runs `f` on the mutable CD view.
    pub fn with_mut<T>(
        &mut self,
        f: impl FnOnce(&mut CdMut<'_>) -> Result<T, granbed::Error>,
    ) -> Result<T, CliError> {
        let bed = BedMut::attach(
            &mut self.bst,
            &mut self.disks,
            &mut self.next,
            &mut self.grid,
        )
        .map_err(|e| CliError::runtime(format!("bed: {}", e.as_str())))?;
        let mut cd = CdMut::attach(
            bed,
            &mut self.cst,
            &mut self.bodies,
            &mut self.contacts,
            &mut self.slots,
        )
        .map_err(|e| CliError::runtime(format!("CD bed: {}", e.as_str())))?;
        f(&mut cd).map_err(|e| CliError::runtime(format!("contact dynamics: {}", e.as_str())))
    }

    /// The bed (positions) for metrics.
    pub fn bed(&self) -> BedRef<'_> {
        // The arrays were sized from this state's layout, so the length check cannot fail.
        BedRef::new(&self.bst, &self.disks, &self.next, &self.grid)
            .expect("arrays sized from the layout")
    }

    /// The CD view (bodies, contacts, forces).
    pub fn view(&self) -> CdRef<'_> {
        CdRef::new(self.bed(), &self.cst, &self.bodies, &self.contacts)
            .expect("arrays sized from the layout")
    }
}

/// Whether a CD antagonist index is a disk (not a wall or the floor).
pub fn is_disk(j: u32) -> bool {
    j < WALL_LEFT
}
