// SPDX-License-Identifier: MIT OR Apache-2.0
//! Everything the kernel offers, in one firmware: the critical-angle bed of `ca_metrics.rs`
//! (deposition and metrics), a snapshot of it saved and restored into second storage (same
//! hash), and the CD scene of `cd_min.rs`, with 12 disks and finite Coulomb sliding friction (mu_s = 0.5,
//! needs `--features sliding`). Prints both state hashes without `core::fmt`; exit status 0, or 1
//! on any error. Its text size is the "everything" figure of docs/footprint.md, and
//! `kernel/tests/firmware_qemu.rs` checks both hashes against the host.
#![no_std]
#![no_main]

#[path = "../out.rs"]
mod out;

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use granbed::cd::{Body, CdContact, Slot};
use granbed::metrics::{self, MetricsDef};
use granbed::{
    BedDef, BedMut, BedState, CdDef, CdLayout, CdMut, CdState, Disk, Error, Layout, snapshot,
};
use out::Line;

const CA_DEPOSITED: usize = 300;
const CA_CAPACITY: usize = 32 + CA_DEPOSITED;
const CA_GRID_WORDS: usize = 32 * 32;
const SNAP_BYTES: usize = 16384;

const WIDTH: u32 = 8;
const THETA_C_DEG: u32 = 30;
const SEED: u64 = 1;
/// Sliding friction of the CD scene, in thousandths.
const MU_S_MILLI: u32 = 500;
const DEPOSITED: usize = 12;
const CAPACITY: usize = WIDTH as usize + DEPOSITED;
const CONTACTS: usize = 3 * CAPACITY + 64;
/// Grid words for 8 columns and 10 rows (what `Layout::for_def` asks for this capacity).
const GRID_WORDS: usize = 8 * 11;

#[entry]
fn main() -> ! {
    let ok = ca().is_ok() && cd().is_ok();
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    #[allow(clippy::empty_loop)]
    loop {}
}

fn ca() -> Result<(), Error> {
    let e = Error::InvalidArgument;
    let disks = cortex_m::singleton!(: [Disk; CA_CAPACITY] = [Disk::ZERO; CA_CAPACITY]).ok_or(e)?;
    let next = cortex_m::singleton!(: [u32; CA_CAPACITY] = [0; CA_CAPACITY]).ok_or(e)?;
    let grid = cortex_m::singleton!(: [u32; CA_GRID_WORDS] = [0; CA_GRID_WORDS]).ok_or(e)?;
    let disks2 =
        cortex_m::singleton!(: [Disk; CA_CAPACITY] = [Disk::ZERO; CA_CAPACITY]).ok_or(e)?;
    let next2 = cortex_m::singleton!(: [u32; CA_CAPACITY] = [0; CA_CAPACITY]).ok_or(e)?;
    let grid2 = cortex_m::singleton!(: [u32; CA_GRID_WORDS] = [0; CA_GRID_WORDS]).ok_or(e)?;
    let snap = cortex_m::singleton!(: [u8; SNAP_BYTES] = [0; SNAP_BYTES]).ok_or(e)?;
    let def = BedDef {
        theta_c_deg: THETA_C_DEG as f64,
        seed: SEED,
        ..BedDef::default()
    };
    let layout = Layout::for_def(&def, CA_CAPACITY)?;
    if layout.grid_words != CA_GRID_WORDS {
        return Err(Error::StorageTooSmall);
    }
    let mut state = BedState::new(&def, &layout)?;
    let mut bed = BedMut::init(&mut state, disks, next, grid, &def, &layout)?;
    bed.deposit(CA_DEPOSITED)?;
    let m = metrics::measure(&bed.as_ref(), &MetricsDef::default())?;
    let n = snapshot::save(&bed.as_ref(), snap)?;
    let mut state2 = BedState::new(&def, &layout)?;
    let back = snapshot::restore(&snap[..n], &mut state2, disks2, next2, grid2, &layout)?;
    let h = bed.as_ref().state_hash();
    if back.as_ref().state_hash() != h {
        return Err(Error::BadSnapshot);
    }
    let mut l = Line::new();
    l.s("ca")
        .kv("theta_c_deg", THETA_C_DEG as i64)
        .kv("seed", SEED as i64);
    l.kv("deposited", CA_DEPOSITED as i64)
        .ppm("rho_ppm", m.rho)
        .kv("snapshot_bytes", n as i64);
    l.s(" hash=").hex(h);
    l.print().ok_or(e)
}

fn cd() -> Result<(), Error> {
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
    let cd = CdDef {
        mu_s: MU_S_MILLI as f64 / 1000.0,
        ..CdDef::default()
    };
    let layout = CdLayout::for_def(&def, &cd, CAPACITY, CONTACTS)?;
    if layout.bed.grid_words != GRID_WORDS {
        return Err(Error::StorageTooSmall);
    }
    let mut bst = BedState::new(&def, &layout.bed)?;
    let bed = BedMut::init(&mut bst, disks, next, grid, &def, &layout.bed)?;
    let mut cst = CdState::new(&def, &cd, &layout)?;
    let mut bed = CdMut::init(bed, &mut cst, bodies, contacts, slots, &cd, &layout)?;
    let sum = bed.deposit(DEPOSITED)?;
    let mut l = Line::new();
    l.s("cd")
        .kv("theta_c_deg", THETA_C_DEG as i64)
        .kv("seed", SEED as i64);
    l.kv("deposited", DEPOSITED as i64)
        .kv("width", WIDTH as i64)
        .kv("mu_s_milli", MU_S_MILLI as i64);
    l.kv("steps", sum.steps as i64);
    l.s(" hash=").hex(bed.as_ref().state_hash());
    l.print().ok_or(e)
}

/// A panic is a bug: end QEMU with status 1, without formatting anything.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
