// SPDX-License-Identifier: MIT OR Apache-2.0
//! A critical-angle bed on a microcontroller: deposits 300 disks in static buffers (no heap),
//! measures them and prints the metrics and the state hash over semihosting, then ends QEMU with
//! exit status 0 (1 on any error). The same scene on the host gives the same hash
//! (`kernel/tests/firmware_qemu.rs` checks it on mps2-an386 (Cortex-M4F) and lm3s6965evb
//! (Cortex-M3, 64 KB RAM)).
//!
//! Only integers are printed, by `out.rs` without `core::fmt`: core's float formatter alone costs
//! about 16 KB of flash, its integer formatting several KB.
#![no_std]
#![no_main]

#[path = "../out.rs"]
mod out;

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use granbed::metrics::{self, MetricsDef};
use granbed::{BedDef, BedMut, BedState, Disk, Layout};
use out::Line;

/// The scene (printed, so the host test rebuilds exactly this bed).
const THETA_C_DEG: u32 = 30;
const SEED: u64 = 1;
const DEPOSITED: usize = 300;
const CAPACITY: usize = 32 + DEPOSITED;
/// Grid words for 32 columns and 31 rows (what `Layout::for_def` asks for this capacity).
const GRID_WORDS: usize = 32 * 32;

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

fn run() -> Result<(), granbed::Error> {
    let disks = cortex_m::singleton!(: [Disk; CAPACITY] = [Disk::ZERO; CAPACITY])
        .ok_or(granbed::Error::InvalidArgument)?;
    let next = cortex_m::singleton!(: [u32; CAPACITY] = [0; CAPACITY])
        .ok_or(granbed::Error::InvalidArgument)?;
    let grid = cortex_m::singleton!(: [u32; GRID_WORDS] = [0; GRID_WORDS])
        .ok_or(granbed::Error::InvalidArgument)?;
    let def = BedDef {
        theta_c_deg: THETA_C_DEG as f64,
        seed: SEED,
        ..BedDef::default()
    };
    let layout = Layout::for_def(&def, CAPACITY)?;
    if layout.grid_words != GRID_WORDS {
        let mut l = Line::new();
        l.kv("grid words: need", layout.grid_words as i64)
            .kv("have", GRID_WORDS as i64);
        l.print();
        return Err(granbed::Error::StorageTooSmall);
    }
    let mut state = BedState::new(&def, &layout)?;
    let mut bed = BedMut::init(&mut state, disks, next, grid, &def, &layout)?;
    bed.deposit(DEPOSITED)?;
    let m = metrics::measure(&bed.as_ref(), &MetricsDef::default())?;
    let mut l = Line::new();
    l.s("scene")
        .kv("theta_c_deg", THETA_C_DEG as i64)
        .kv("seed", SEED as i64);
    l.kv("deposited", DEPOSITED as i64).kv("width", 32);
    l.print();
    l.s("metrics")
        .ppm("rho_ppm", m.rho)
        .ppm("z_ppm", m.z)
        .ppm("a_ppm", m.anisotropy);
    l.ppm("theta_f_udeg", m.theta_f_deg)
        .kv("contacts", m.contacts as i64);
    l.kv("bytes", layout.total_bytes() as i64);
    l.print();
    l.s("hash=").hex(bed.as_ref().state_hash());
    l.print().ok_or(granbed::Error::InvalidArgument)?;
    Ok(())
}

/// A panic is a bug (the kernel validates its input and returns errors): end QEMU with status 1
/// without formatting the message, which would pull core's formatting machinery into flash.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
