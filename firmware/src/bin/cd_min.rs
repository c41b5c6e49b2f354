// SPDX-License-Identifier: MIT OR Apache-2.0
//! A contact-dynamics bed on a microcontroller: 24 disks released one by one over an 8-disk base
//! and settled by CD deposition (Moreau–Jean steps, exact local solves with rolling friction,
//! no sliding), all in static buffers. Prints the scene, the run summary, the metrics and the CD
//! state hash over semihosting without `core::fmt`, then ends QEMU with exit status 0 (1 on any
//! error). `kernel/tests/firmware_qemu.rs` rebuilds the scene on the host from the printed
//! parameters and requires the same hash. Its text size is the CD figure of docs/footprint.md.
#![no_std]
#![no_main]

#[path = "../out.rs"]
mod out;

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use granbed::cd::{Body, CdContact, Slot};
use granbed::metrics::{self, MetricsDef};
use granbed::{BedDef, BedMut, BedState, CdDef, CdLayout, CdMut, CdState, Disk, Error, Layout};
use out::Line;

/// The scene (printed, so the host test rebuilds exactly this bed).
const WIDTH: u32 = 8;
const THETA_C_DEG: u32 = 30;
const SEED: u64 = 1;
const DEPOSITED: usize = 24;
const CAPACITY: usize = WIDTH as usize + DEPOSITED;
/// The contact capacity of the host test's `HeapCd` (3 per disk + 64).
const CONTACTS: usize = 3 * CAPACITY + 64;
/// Grid words for 8 columns and 14 rows (what `Layout::for_def` asks for this capacity).
const GRID_WORDS: usize = 8 * 15;
/// Every byte of the scene, computed at compile time: the three bed arrays, the CD arrays and
/// both state records (`CdLayout::total_bytes` is a `const fn`); `run` checks it against the
/// layout `CdLayout::for_def` computes from the definitions.
const BYTES: usize = CdLayout {
    bed: Layout::from_dims(CAPACITY, 8, 14),
    contacts: CONTACTS,
}
.total_bytes();

#[entry]
fn main() -> ! {
    let ok = run().is_ok();
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    #[allow(clippy::empty_loop)]
    loop {}
}

fn run() -> Result<(), Error> {
    let e = Error::InvalidArgument;
    let disks = cortex_m::singleton!(: [Disk; CAPACITY] = [Disk::ZERO; CAPACITY]).ok_or(e)?;
    let next = cortex_m::singleton!(: [u32; CAPACITY] = [0; CAPACITY]).ok_or(e)?;
    let grid = cortex_m::singleton!(: [u32; GRID_WORDS] = [0; GRID_WORDS]).ok_or(e)?;
    let bodies = cortex_m::singleton!(: [Body; CAPACITY] = [Body::ZERO; CAPACITY]).ok_or(e)?;
    let contacts =
        cortex_m::singleton!(: [CdContact; CONTACTS] = [CdContact::ZERO; CONTACTS]).ok_or(e)?;
    let slots = cortex_m::singleton!(: [Slot; CONTACTS] = [Slot::ZERO; CONTACTS]).ok_or(e)?;
    let def = BedDef {
        width: WIDTH as f64,
        theta_c_deg: THETA_C_DEG as f64,
        seed: SEED,
        ..BedDef::default()
    };
    let cd = CdDef::default();
    let layout = CdLayout::for_def(&def, &cd, CAPACITY, CONTACTS)?;
    if layout.bed.grid_words != GRID_WORDS || layout.total_bytes() != BYTES {
        let mut l = Line::new();
        l.kv("grid words: need", layout.bed.grid_words as i64)
            .kv("have", GRID_WORDS as i64);
        l.print();
        return Err(Error::StorageTooSmall);
    }
    let mut bst = BedState::new(&def, &layout.bed)?;
    let bed = BedMut::init(&mut bst, disks, next, grid, &def, &layout.bed)?;
    let mut cst = CdState::new(&def, &cd, &layout)?;
    let mut bed = CdMut::init(bed, &mut cst, bodies, contacts, slots, &cd, &layout)?;
    let sum = bed.deposit(DEPOSITED)?;
    let m = metrics::measure(&bed.bed(), &MetricsDef::default())?;
    let mut l = Line::new();
    l.s("scene")
        .kv("theta_c_deg", THETA_C_DEG as i64)
        .kv("seed", SEED as i64);
    l.kv("deposited", DEPOSITED as i64)
        .kv("width", WIDTH as i64);
    l.print();
    l.s("cd")
        .kv("steps", sum.steps as i64)
        .kv("sweeps", sum.sweeps as i64);
    l.kv("unconverged", sum.unconverged_steps as i64)
        .kv("cap_hits", sum.settle_cap_hits as i64);
    l.kv("bytes", layout.total_bytes() as i64);
    l.print();
    l.s("metrics")
        .ppm("z_ppm", m.z)
        .kv("contacts", m.contacts as i64);
    l.print();
    l.s("hash=").hex(bed.as_ref().state_hash());
    l.print().ok_or(e)?;
    Ok(())
}

/// A panic is a bug: end QEMU with status 1, without formatting anything.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
