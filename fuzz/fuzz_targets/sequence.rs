// SPDX-License-Identifier: MIT OR Apache-2.0
//! Fuzz target `sequence`: see `granbed_fuzz::sequence` (fuzz/src/lib.rs) for the calls and the property.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| granbed_fuzz::sequence(data));
