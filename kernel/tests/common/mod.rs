// SPDX-License-Identifier: MIT OR Apache-2.0
//! Shared helpers of the kernel's integration tests: beds on the heap of any size.
#![allow(dead_code)]

use granbed::{BedDef, BedMut, BedRef, BedState, Disk, Layout};

/// A bed whose storage lives in `Vec`s (tests and drivers only; the kernel never allocates).
pub struct HeapBed {
    pub st: BedState,
    pub disks: Vec<Disk>,
    pub next: Vec<u32>,
    pub grid: Vec<u32>,
}

impl HeapBed {
    pub fn new(def: &BedDef, deposited: usize) -> HeapBed {
        let layout = Layout::for_def(def, def.base_count() + deposited).expect("layout");
        let mut st = BedState::new(def, &layout).expect("state");
        let mut disks = vec![Disk::ZERO; layout.capacity];
        let mut next = vec![0u32; layout.capacity];
        let mut grid = vec![0u32; layout.grid_words];
        BedMut::init(&mut st, &mut disks, &mut next, &mut grid, def, &layout).expect("init");
        HeapBed {
            st,
            disks,
            next,
            grid,
        }
    }
    pub fn deposit(&mut self, n: usize) -> Result<(), granbed::Error> {
        BedMut::attach(
            &mut self.st,
            &mut self.disks,
            &mut self.next,
            &mut self.grid,
        )
        .unwrap()
        .deposit(n)
    }
    pub fn bed(&self) -> BedRef<'_> {
        BedRef::new(&self.st, &self.disks, &self.next, &self.grid).unwrap()
    }
    pub fn filled(def: &BedDef, n: usize) -> HeapBed {
        let mut b = HeapBed::new(def, n);
        b.deposit(n).unwrap();
        b
    }
}

/// Minimum-image distance between two disks of a periodic bed of width `l`.
pub fn dist(a: &Disk, b: &Disk, l: f64) -> f64 {
    let mut dx = (a.x - b.x).abs();
    if dx > l / 2.0 {
        dx = l - dx;
    }
    (dx * dx + (a.y - b.y) * (a.y - b.y)).sqrt()
}
