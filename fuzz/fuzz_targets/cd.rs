// SPDX-License-Identifier: MIT OR Apache-2.0
//! Fuzz target `cd`: see `granbed_fuzz::cd` (fuzz/src/cd.rs) for the calls and the property.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| granbed_fuzz::cd::cd(data));
