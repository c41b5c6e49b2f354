// SPDX-License-Identifier: MIT OR Apache-2.0
//! A critical-angle bed on a microcontroller: deposits 300 disks in static buffers (no heap),
//! measures them and prints the metrics and the state hash over semihosting, then ends QEMU with
//! exit status 0 (1 on any error). The same scene on the host gives the same hash
//! (`kernel/tests/firmware_qemu.rs` checks it on mps2-an386 (Cortex-M4F) and lm3s6965evb
//! (Cortex-M3, 64 KB RAM)).
//!
//! Only integers are printed: core's float formatter alone costs about 16 KB of flash.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use granbed::metrics::{self, MetricsDef};
use granbed::{BedDef, BedMut, BedState, Disk, Layout};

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
    debug::exit(if ok { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE });
    #[allow(clippy::empty_loop)]
    loop {}
}

fn run() -> Result<(), granbed::Error> {
    let disks = cortex_m::singleton!(: [Disk; CAPACITY] = [Disk::ZERO; CAPACITY]).ok_or(granbed::Error::InvalidArgument)?;
    let next = cortex_m::singleton!(: [u32; CAPACITY] = [0; CAPACITY]).ok_or(granbed::Error::InvalidArgument)?;
    let grid = cortex_m::singleton!(: [u32; GRID_WORDS] = [0; GRID_WORDS]).ok_or(granbed::Error::InvalidArgument)?;
    let def = BedDef { theta_c_deg: THETA_C_DEG as f64, seed: SEED, ..BedDef::default() };
    let layout = Layout::for_def(&def, CAPACITY)?;
    if layout.grid_words != GRID_WORDS {
        hprintln!("grid words: need {}, have {}", layout.grid_words, GRID_WORDS);
        return Err(granbed::Error::StorageTooSmall);
    }
    let mut state = BedState::new(&def, &layout)?;
    let mut bed = BedMut::init(&mut state, disks, next, grid, &def, &layout)?;
    bed.deposit(DEPOSITED)?;
    let m = metrics::measure(&bed.as_ref(), &MetricsDef::default())?;
    let ppm = |v: f64| (v * 1e6) as i64;
    hprintln!("scene theta_c_deg={} seed={} deposited={} width=32", THETA_C_DEG, SEED, DEPOSITED);
    hprintln!(
        "metrics rho_ppm={} z_ppm={} a_ppm={} theta_f_udeg={} contacts={} bytes={}",
        ppm(m.rho),
        ppm(m.z),
        ppm(m.anisotropy),
        ppm(m.theta_f_deg),
        m.contacts,
        layout.total_bytes()
    );
    hprintln!("hash=0x{:016x}", bed.as_ref().state_hash());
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
