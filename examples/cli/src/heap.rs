// SPDX-License-Identifier: MIT OR Apache-2.0
//! A bed whose storage lives in `Vec`s: the driver owns the memory, the kernel only borrows it
//! (the kernel itself never allocates). Allocation uses `try_reserve_exact`, so a bed too large
//! for the machine is an error message, not an abort.

use crate::error::CliError;
use granbed::{BedDef, BedMut, BedRef, BedState, Disk, Layout};

/// Heap storage of one bed: the state record and its three arrays.
pub struct HeapBed {
    st: BedState,
    disks: Vec<Disk>,
    next: Vec<u32>,
    grid: Vec<u32>,
    layout: Layout,
}

fn zeroed<T: Clone>(n: usize, fill: T, what: &str) -> Result<Vec<T>, CliError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| CliError::runtime(format!("cannot allocate {n} {what}")))?;
    v.resize(n, fill);
    Ok(v)
}

/// A kernel refusal as a usage error (it comes from the flags the bed was made from).
pub fn kernel_err(context: &str, e: granbed::Error) -> CliError {
    CliError::usage(format!("{context}: {}", e.as_str()))
}

impl HeapBed {
    /// An empty bed (base row placed) with room for `deposited` disks above the base.
    pub fn new(def: &BedDef, deposited: usize) -> Result<HeapBed, CliError> {
        let cap = def
            .base_count()
            .checked_add(deposited)
            .ok_or_else(|| CliError::usage("too many particles"))?;
        let layout = Layout::for_def(def, cap).map_err(|e| kernel_err("bed", e))?;
        let mut st = BedState::new(def, &layout).map_err(|e| kernel_err("bed", e))?;
        let mut disks = zeroed(layout.capacity, Disk::ZERO, "disks")?;
        let mut next = zeroed(layout.capacity, 0u32, "links")?;
        let mut grid = zeroed(layout.grid_words, 0u32, "grid words")?;
        BedMut::init(&mut st, &mut disks, &mut next, &mut grid, def, &layout)
            .map_err(|e| kernel_err("bed", e))?;
        Ok(HeapBed {
            st,
            disks,
            next,
            grid,
            layout,
        })
    }

    /// Deposits `n` disks by the critical-angle model.
    pub fn deposit(&mut self, n: usize) -> Result<(), CliError> {
        BedMut::attach(
            &mut self.st,
            &mut self.disks,
            &mut self.next,
            &mut self.grid,
        )
        .and_then(|mut b| b.deposit(n))
        .map_err(|e| CliError::runtime(format!("deposition: {}", e.as_str())))
    }

    /// Read-only view for metrics and output.
    pub fn bed(&self) -> BedRef<'_> {
        // The arrays were sized from this state's layout, so the length check cannot fail.
        BedRef::new(&self.st, &self.disks, &self.next, &self.grid)
            .expect("arrays sized from the layout")
    }

    /// The array sizes the bed was made with.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }
}
