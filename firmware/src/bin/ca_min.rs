// SPDX-License-Identifier: MIT OR Apache-2.0
//! The smallest critical-angle firmware: deposits the scene of `ca_metrics.rs` in static buffers
//! and prints its state hash over semihosting without `core::fmt` (hand-made hex), so its text size
//! measures what a CA-only scene costs in flash. Exit status 0, or 1 on any error.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};
use granbed::{BedDef, BedMut, BedState, Disk, Layout};

const THETA_C_DEG: u32 = 30;
const SEED: u64 = 1;
const DEPOSITED: usize = 300;
const CAPACITY: usize = 32 + DEPOSITED;
const GRID_WORDS: usize = 32 * 32;

#[entry]
fn main() -> ! {
    let ok = run().is_some();
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    #[allow(clippy::empty_loop)]
    loop {}
}

fn run() -> Option<()> {
    let disks = cortex_m::singleton!(: [Disk; CAPACITY] = [Disk::ZERO; CAPACITY])?;
    let next = cortex_m::singleton!(: [u32; CAPACITY] = [0; CAPACITY])?;
    let grid = cortex_m::singleton!(: [u32; GRID_WORDS] = [0; GRID_WORDS])?;
    let def = BedDef {
        theta_c_deg: THETA_C_DEG as f64,
        seed: SEED,
        ..BedDef::default()
    };
    let layout = Layout::for_def(&def, CAPACITY).ok()?;
    if layout.grid_words != GRID_WORDS {
        return None;
    }
    let mut state = BedState::new(&def, &layout).ok()?;
    let mut bed = BedMut::init(&mut state, disks, next, grid, &def, &layout).ok()?;
    bed.deposit(DEPOSITED).ok()?;
    let h = bed.as_ref().state_hash();
    let mut line = *b"hash=0x0000000000000000\n";
    for i in 0..16 {
        let nib = ((h >> (60 - 4 * i)) & 0xf) as u8;
        line[7 + i] = if nib < 10 {
            b'0' + nib
        } else {
            b'a' + nib - 10
        };
    }
    hio::hstdout().ok()?.write_all(&line).ok()
}

/// A panic is a bug: end QEMU with status 1, without formatting anything.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
