// SPDX-License-Identifier: MIT OR Apache-2.0
//! Generates `include/granbed.h` (at the workspace root) from this crate with cbindgen 0.29.4,
//! configured by `cbindgen.toml`. The version macros come from `Cargo.toml`, so header,
//! manifest and `gb_version()` cannot disagree.
//!
//! Deterministic by construction: a fixed, explicit list of source files (cbindgen's
//! `with_src`, which runs no `cargo metadata`), items in source order, no timestamps. The file
//! is rewritten only when its bytes change, through a temporary file and a rename, so builds
//! running at the same time (host and thumbv7em, debug and release) never see a half-written
//! header. CI runs the build and then `git diff --exit-code include/`.

use std::path::PathBuf;
use std::{env, fs};

/// Sources cbindgen reads, in header order.
const SOURCES: &[&str] = &[
    "src/status.rs",
    "src/def.rs",
    "src/bed.rs",
    "src/metrics.rs",
    "src/snapshot.rs",
    "src/cd.rs",
    "src/cd_snapshot.rs",
];

fn main() {
    let dir = PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=cbindgen.toml");
    for s in SOURCES {
        println!("cargo:rerun-if-changed={s}");
    }
    // A hand edit or deletion of the header regenerates it (it is rewritten only when its
    // bytes differ, so this settles after one run).
    println!("cargo:rerun-if-changed=../include/granbed.h");

    let mut cfg =
        cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("read cbindgen.toml");
    let v = |k: &str| env::var(k).expect(k);
    let version = format!(
        "/** Major version of the library this header belongs to (Cargo.toml). */\n\
         #define GB_VERSION_MAJOR {}\n\
         /** Minor version. */\n\
         #define GB_VERSION_MINOR {}\n\
         /** Patch version. */\n\
         #define GB_VERSION_PATCH {}\n\
         /** The version as text; equal to what gb_version() returns. */\n\
         #define GB_VERSION_STRING \"{}\"\n",
        v("CARGO_PKG_VERSION_MAJOR"),
        v("CARGO_PKG_VERSION_MINOR"),
        v("CARGO_PKG_VERSION_PATCH"),
        v("CARGO_PKG_VERSION"),
    );
    cfg.after_includes = Some(match cfg.after_includes.take() {
        Some(a) => format!("\n{version}\n{a}"),
        None => format!("\n{version}"),
    });

    let mut b = cbindgen::Builder::new().with_config(cfg);
    for s in SOURCES {
        b = b.with_src(dir.join(s));
    }
    let bindings = b
        .generate()
        .expect("cbindgen failed to generate the header");
    let mut text = Vec::new();
    bindings.write(&mut text);

    let out = dir.join("..").join("include").join("granbed.h");
    if fs::read(&out).ok().as_deref() == Some(&text[..]) {
        return;
    }
    fs::create_dir_all(out.parent().expect("include dir")).expect("create include/");
    let tmp = out.with_extension(format!("h.tmp{}", std::process::id()));
    fs::write(&tmp, &text).expect("write header");
    fs::rename(&tmp, &out).expect("rename header");
}
