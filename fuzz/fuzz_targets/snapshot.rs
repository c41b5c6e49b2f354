// SPDX-License-Identifier: MIT OR Apache-2.0
//! Fuzz target `snapshot`: see `granbed_fuzz::snapshot` (fuzz/src/lib.rs) for the calls and the property.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| granbed_fuzz::snapshot(data));
