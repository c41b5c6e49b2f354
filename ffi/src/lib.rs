// SPDX-License-Identifier: MIT OR Apache-2.0
//! # granbed C ABI
//!
//! The static library `libgranbed.a` and its header `include/granbed.h` (generated from this
//! crate by cbindgen 0.29.4 in `build.rs`). Everything `extern "C"`, every raw pointer and
//! every `unsafe` of granbed lives here; the kernel (`kernel/`, crate `granbed`) forbids
//! `unsafe`.
//!
//! ## Shape (after rustls-ffi and Box2D; `/work/shared/STYLE.md` items 15-22)
//! - Definitions (`GbBedDef`, `GbMetricsDef`) are `#[repr(C)]` plain data filled by
//!   `gb_*_def_default()`, which also sets a trailing `cookie`: a definition that did not come
//!   from the default function is refused with `GB_STATUS_UNINITIALIZED_DEF`.
//! - Enum-valued fields are `uint32_t` and validated (`GB_STATUS_INVALID_ENUM`): a bad
//!   discriminant read as a Rust enum would be undefined behaviour.
//! - Beds live in memory the caller owns: `gb_bed_size()` + `gb_bed_align()` say how much,
//!   `gb_bed_init()` places a bed there. The library never allocates.
//! - Snapshots (`gb_bed_snapshot_*`, `snapshot.rs`) are byte buffers the caller owns; a restore
//!   places a bed like `gb_bed_init` and writes nothing unless the whole snapshot checks out.
//! - Every fallible function returns a `GbStatus` (0 = `GB_STATUS_OK`). Outputs are written
//!   only on success, and a failed call leaves the bed unchanged.
//!
//! ## Panics
//! The kernel does not panic on input: it validates and returns `Err`, which becomes a
//! status here. A panic can only come from a bug. The archive is `no_std` and built with
//! `panic = "abort"` (workspace profiles); its panic handler calls libc `abort()` on hosted
//! targets and spins on bare-metal targets (`target_os = "none"`, where there is no process
//! to end). So a panic ends the program at once, it never unwinds into C, and
//! `GB_STATUS_PANIC` is reserved for a future hosted (`std`) build that would catch panics.
#![cfg_attr(not(any(test, feature = "fuzzing")), no_std)]
#![deny(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(clippy::undocumented_unsafe_blocks)]

pub mod bed;
pub mod cd;
pub mod cd_snapshot;
pub mod def;
#[cfg(feature = "fuzzing")]
pub mod fuzzing;
pub mod layout;
pub mod metrics;
mod ptr;
pub mod snapshot;
pub mod status;

#[cfg(test)]
mod tests;
#[cfg(all(test, feature = "cd"))]
mod tests_cd;
#[cfg(all(test, not(feature = "cd")))]
mod tests_no_cd;

/// The panic strategy of the `no_std` archive: end the program, never unwind into C.
///
/// Hosted targets call libc `abort()` (`SIGABRT`, exit status 134 from a shell). Bare-metal
/// targets have no process to end, so the core spins; a watchdog or debugger takes over.
#[cfg(not(any(test, feature = "fuzzing")))]
#[panic_handler]
fn panic(_info: &core::panic::PanicInfo<'_>) -> ! {
    #[cfg(not(target_os = "none"))]
    {
        unsafe extern "C" {
            fn abort() -> !;
        }
        // Safety: libc `abort()` takes no arguments, touches no Rust state and never returns.
        unsafe { abort() }
    }
    #[cfg(target_os = "none")]
    loop {
        core::hint::spin_loop();
    }
}
