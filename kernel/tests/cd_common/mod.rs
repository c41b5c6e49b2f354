// SPDX-License-Identifier: MIT OR Apache-2.0
//! Shared helpers of the contact-dynamics tests: CD beds on the heap of any size.
#![allow(dead_code)]

use granbed::cd::{Body, CdContact, Slot};
use granbed::{BedDef, BedMut, BedRef, BedState, CdDef, CdLayout, CdMut, CdRef, CdState, Disk};

/// A CD bed whose storage lives in `Vec`s (tests and drivers only; the kernel never allocates).
#[derive(Clone)]
pub struct HeapCd {
    pub st: BedState,
    pub disks: Vec<Disk>,
    pub next: Vec<u32>,
    pub grid: Vec<u32>,
    pub cst: CdState,
    pub bodies: Vec<Body>,
    pub contacts: Vec<CdContact>,
    pub slots: Vec<Slot>,
}

impl HeapCd {
    /// A bed with room for `extra` disks above the base, with `ca` of them deposited by the CA
    /// model first, and a contact capacity of `3 * capacity + 64`.
    pub fn new(def: &BedDef, cd: &CdDef, extra: usize, ca: usize) -> HeapCd {
        let cap = def.base_count() + extra;
        Self::with_contacts(def, cd, extra, ca, 3 * cap + 64)
    }

    /// [`HeapCd::new`] with a contact capacity of `contacts`.
    pub fn with_contacts(
        def: &BedDef,
        cd: &CdDef,
        extra: usize,
        ca: usize,
        contacts: usize,
    ) -> HeapCd {
        let cap = def.base_count() + extra;
        let layout = CdLayout::for_def(def, cd, cap, contacts).expect("layout");
        let mut st = BedState::new(def, &layout.bed).expect("state");
        let mut disks = vec![Disk::ZERO; cap];
        let mut next = vec![0u32; cap];
        let mut grid = vec![0u32; layout.bed.grid_words];
        {
            let mut b =
                BedMut::init(&mut st, &mut disks, &mut next, &mut grid, def, &layout.bed).unwrap();
            b.deposit(ca).unwrap();
        }
        let mut cst = CdState::new(def, cd, &layout).unwrap();
        let mut bodies = vec![Body::ZERO; cap];
        let mut contacts = vec![CdContact::ZERO; layout.contacts];
        let mut slots = vec![Slot::ZERO; layout.contacts];
        {
            let bed = BedMut::attach(&mut st, &mut disks, &mut next, &mut grid).unwrap();
            CdMut::init(
                bed,
                &mut cst,
                &mut bodies,
                &mut contacts,
                &mut slots,
                cd,
                &layout,
            )
            .unwrap();
        }
        HeapCd {
            st,
            disks,
            next,
            grid,
            cst,
            bodies,
            contacts,
            slots,
        }
    }

    pub fn cd(&mut self) -> CdMut<'_> {
        let bed = BedMut::attach(
            &mut self.st,
            &mut self.disks,
            &mut self.next,
            &mut self.grid,
        )
        .unwrap();
        CdMut::attach(
            bed,
            &mut self.cst,
            &mut self.bodies,
            &mut self.contacts,
            &mut self.slots,
        )
        .unwrap()
    }

    pub fn view(&self) -> CdRef<'_> {
        let bed = BedRef::new(&self.st, &self.disks, &self.next, &self.grid).unwrap();
        CdRef::new(bed, &self.cst, &self.bodies, &self.contacts).unwrap()
    }

    pub fn bed(&self) -> BedRef<'_> {
        BedRef::new(&self.st, &self.disks, &self.next, &self.grid).unwrap()
    }
}

/// A small floor bed of width `w` (no base row) for hand-built scenes: the stress cases'
/// `granbed::scenes::floor`.
pub fn floor_def(w: f64, theta_c_deg: f64) -> BedDef {
    granbed::scenes::floor(w, theta_c_deg)
}

/// Speed of a body in m/s (|v| and |ω| r, whichever is larger).
pub fn speed_m(cd: &CdDef, b: &Body, r: f64) -> f64 {
    ((b.vx * b.vx + b.vy * b.vy).sqrt()).max((b.w * r).abs()) * cd.diameter_m
}
