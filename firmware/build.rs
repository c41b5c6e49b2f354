// SPDX-License-Identifier: MIT OR Apache-2.0
//! Picks the memory map for the target and passes cortex-m-rt's linker script to the binaries.
//! The maps are not called `memory.x` in this folder on purpose: the linker would find that
//! file first and every target would get it (toolchain.md, section 2, gotchas).
use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR"));
    let target = env::var("TARGET").expect("TARGET");
    let src = if target == "thumbv7m-none-eabi" {
        "memory-lm3s6965.x"
    } else {
        "memory-mps2-an386.x"
    };
    fs::copy(src, out.join("memory.x")).expect("copy memory map");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory-mps2-an386.x");
    println!("cargo:rerun-if-changed=memory-lm3s6965.x");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
}
