// SPDX-License-Identifier: MIT OR Apache-2.0
//! Fuzz target `cd_abi`: see `granbed_fuzz::cd_abi` (fuzz/src/cd_abi.rs) for the calls and the property.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| granbed_fuzz::cd_abi::cd_abi(data));
