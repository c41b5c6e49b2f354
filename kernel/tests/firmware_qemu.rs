// SPDX-License-Identifier: MIT OR Apache-2.0
//! Determinism across targets: the firmware in `firmware/` deposits beds on an emulated
//! Cortex-M4F (mps2-an386, thumbv7em-none-eabihf, f64 in software) and Cortex-M3 (lm3s6965evb,
//! thumbv7m-none-eabi, 64 KB RAM), and prints metrics and state hashes. These tests build it,
//! run it under QEMU with a timeout, rebuild the same scenes on the host from the parameters the
//! firmware printed, and require the same hashes and the same integer metrics. No hash is
//! typed in: each is computed here, on the host, at test time.
//!
//! - `ca-metrics`, `ca-min`: a critical-angle bed (both machines);
//! - `firmware/c`: the same CA bed through the C ABI, from C built with arm-none-eabi-gcc and
//!   newlib against the thumbv7em `libgranbed.a`;
//! - `cd-min`: CD deposition of 24 disks (no sliding);
//! - `full`: the CA bed with a snapshot round trip and the CD scene with sliding friction.
//!
//! Needs `qemu-system-arm` and the two rustup targets (`.ci/setup.sh` installs them). When they
//! are missing the tests fail and say what to install: they never pass silently. The C test
//! alone skips, with a message, when `arm-none-eabi-gcc` is not installed.
#![cfg(all(feature = "ca", feature = "metrics"))]

#[cfg(feature = "cd")]
#[path = "cd_common/mod.rs"]
mod cd_common;
mod common;
use common::HeapBed;
use granbed::BedDef;
use granbed::metrics::{self, MetricsDef};
use std::path::{Path, PathBuf};
use std::process::Command;

fn field(line: &str, key: &str) -> String {
    line.split_whitespace()
        .find_map(|kv| kv.strip_prefix(&format!("{key}=")))
        .unwrap_or_else(|| panic!("no {key}= in {line:?}"))
        .to_string()
}

fn line<'a>(out: &'a str, prefix: &str) -> &'a str {
    out.lines()
        .find(|l| l.starts_with(prefix))
        .unwrap_or_else(|| panic!("no line starting with {prefix:?} in {out:?}"))
}

fn firmware_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../firmware")
}

/// Runs `elf` on the machine of `target` under `timeout secs`; returns stdout (exit 0 required).
fn qemu(target: &str, elf: &Path, secs: u32) -> String {
    let machine = if target == "thumbv7m-none-eabi" {
        ["lm3s6965evb", "cortex-m3"]
    } else {
        ["mps2-an386", "cortex-m4"]
    };
    let out = Command::new("timeout")
        .arg(secs.to_string())
        .arg("qemu-system-arm")
        .args([
            "-machine",
            machine[0],
            "-cpu",
            machine[1],
            "-nographic",
            "-semihosting-config",
            "enable=on,target=native",
            "-kernel",
        ])
        .arg(elf)
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run qemu-system-arm ({e}); install it: apt-get install qemu-system-arm")
        });
    assert!(
        out.status.success(),
        "{} on {} exited with {:?} (124: the {secs} s timeout): {}",
        elf.display(),
        machine[0],
        out.status,
        String::from_utf8_lossy(&out.stdout)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn run_firmware(target: &str, bin: &str, features: &str, secs: u32) -> String {
    let dir = firmware_dir();
    let mut args = vec!["build", "-q", "--release", "--target", target, "--bin", bin];
    if !features.is_empty() {
        args.extend(["--features", features]);
    }
    let build = Command::new(env!("CARGO"))
        .current_dir(&dir)
        .args(&args)
        .env_remove("CARGO_TARGET_DIR")
        .status()
        .expect("run cargo for the firmware");
    assert!(
        build.success(),
        "firmware build for {target} failed (is the target installed? `rustup target add {target}`)"
    );
    qemu(
        target,
        &dir.join(format!("target/{target}/release/{bin}")),
        secs,
    )
}

/// The CA scene a `scene` line describes, deposited on the host.
fn host_ca(scene: &str) -> HeapBed {
    let def = BedDef {
        theta_c_deg: field(scene, "theta_c_deg").parse().unwrap(),
        seed: field(scene, "seed").parse().unwrap(),
        width: field(scene, "width").parse().unwrap(),
        ..BedDef::default()
    };
    HeapBed::filled(&def, field(scene, "deposited").parse().unwrap())
}

/// The `scene`, `metrics` and `hash=` lines of a CA firmware against the host.
fn check_ca_output(out: &str, what: &str) -> u64 {
    let host = host_ca(line(out, "scene "));
    let b = host.bed();
    let mline = line(out, "metrics ");
    assert_eq!(
        field(line(out, "hash="), "hash"),
        format!("0x{:016x}", b.state_hash()),
        "state hash of {what} vs host"
    );
    let m = metrics::measure(&b, &MetricsDef::default()).unwrap();
    let ppm = |v: f64| ((v * 1e6) as i64).to_string();
    assert_eq!(field(mline, "rho_ppm"), ppm(m.rho), "{what}");
    assert_eq!(field(mline, "z_ppm"), ppm(m.z), "{what}");
    assert_eq!(field(mline, "a_ppm"), ppm(m.anisotropy), "{what}");
    assert_eq!(field(mline, "theta_f_udeg"), ppm(m.theta_f_deg), "{what}");
    assert_eq!(field(mline, "contacts"), m.contacts.to_string(), "{what}");
    b.state_hash()
}

fn check(target: &str) {
    let out = run_firmware(target, "ca-metrics", "", 60);
    let h = check_ca_output(&out, &format!("ca-metrics on {target}"));
    // The minimal firmware (hash only) deposits the same scene.
    let min = run_firmware(target, "ca-min", "", 60);
    assert_eq!(min.trim(), format!("hash=0x{h:016x}"), "ca-min on {target}");
}

#[test]
#[cfg_attr(miri, ignore = "large scene or external process; see miri_scenes.rs")]
fn cortex_m4f_firmware_matches_the_host_bit_for_bit() {
    check("thumbv7em-none-eabihf");
}

#[test]
#[cfg_attr(miri, ignore = "large scene or external process; see miri_scenes.rs")]
fn cortex_m3_firmware_with_64k_ram_matches_the_host_bit_for_bit() {
    check("thumbv7m-none-eabi");
}

/// The C firmware (`firmware/c`) through the C ABI: builds the thumbv7em archive (its own target
/// directory under firmware/target, so this never waits on the outer cargo's lock), links it with
/// arm-none-eabi-gcc and newlib, runs it on mps2-an386.
#[test]
#[cfg_attr(miri, ignore = "external process")]
fn c_firmware_through_the_c_abi_matches_the_host_bit_for_bit() {
    let gcc_ok = Command::new("arm-none-eabi-gcc")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !gcc_ok {
        eprintln!(
            "SKIPPED: arm-none-eabi-gcc is not installed \
             (apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi; .ci/setup.sh does it)"
        );
        return;
    }
    let fw = firmware_dir();
    let target = "thumbv7em-none-eabihf";
    let tdir = fw.join("target/ffi");
    let build = Command::new(env!("CARGO"))
        .current_dir(fw.join(".."))
        .args([
            "build",
            "-q",
            "--release",
            "-p",
            "granbed-ffi",
            "--target",
            target,
        ])
        .arg("--target-dir")
        .arg(&tdir)
        .env_remove("CARGO_TARGET_DIR")
        // Size-optimised like the Rust firmware (docs/footprint.md): 52 KB of text, not 81 KB.
        .env("CARGO_PROFILE_RELEASE_OPT_LEVEL", "z")
        .status()
        .expect("run cargo for the archive");
    assert!(build.success(), "thumbv7em build of granbed-ffi failed");
    let lib = tdir.join(format!("{target}/release/libgranbed.a"));
    let elf = fw.join("target/c-firmware.elf");
    let cc = Command::new("bash")
        .arg(fw.join("c/build.sh"))
        .arg(&lib)
        .arg(&elf)
        .status()
        .expect("run firmware/c/build.sh");
    assert!(cc.success(), "arm-none-eabi-gcc build of firmware/c failed");
    let out = qemu(target, &elf, 60);
    check_ca_output(&out, "the C firmware");
}

/// Deposits the CD scene a `cd-min`/`full` line describes on the host; returns its state hash.
#[cfg(feature = "cd")]
fn host_cd(scene: &str, mu_s: f64) -> (u64, granbed::cd::RunSummary) {
    let def = BedDef {
        width: field(scene, "width").parse().unwrap(),
        theta_c_deg: field(scene, "theta_c_deg").parse().unwrap(),
        seed: field(scene, "seed").parse().unwrap(),
        ..BedDef::default()
    };
    let cd = granbed::CdDef {
        mu_s,
        ..granbed::CdDef::default()
    };
    let n: usize = field(scene, "deposited").parse().unwrap();
    let mut h = cd_common::HeapCd::new(&def, &cd, n, 0);
    let sum = h.cd().deposit(n).unwrap();
    (h.view().state_hash(), sum)
}

#[test]
#[cfg(feature = "cd")]
#[cfg_attr(miri, ignore = "external process")]
fn cd_firmware_matches_the_host_bit_for_bit() {
    // About 30 s of emulation on an idle machine (software f64, thousands of NLGS sweeps).
    let out = run_firmware("thumbv7em-none-eabihf", "cd-min", "", 400);
    let (h, sum) = host_cd(line(&out, "scene "), f64::INFINITY);
    let run = line(&out, "cd ");
    assert_eq!(field(run, "steps"), sum.steps.to_string(), "CD steps");
    assert_eq!(field(run, "sweeps"), sum.sweeps.to_string(), "NLGS sweeps");
    assert_eq!(field(run, "unconverged"), sum.unconverged_steps.to_string());
    assert_eq!(
        field(line(&out, "hash="), "hash"),
        format!("0x{h:016x}"),
        "CD state hash of cd-min vs host"
    );
}

#[test]
#[cfg(all(feature = "cd", feature = "sliding"))]
#[cfg_attr(miri, ignore = "external process")]
fn full_firmware_with_sliding_matches_the_host_bit_for_bit() {
    let out = run_firmware("thumbv7em-none-eabihf", "full", "sliding", 400);
    let ca = line(&out, "ca ");
    let host = host_ca(&format!("{ca} width=32"));
    assert_eq!(
        field(ca, "hash"),
        format!("0x{:016x}", host.bed().state_hash()),
        "CA hash of full vs host"
    );
    let cd = line(&out, "cd ");
    let mu_s = field(cd, "mu_s_milli").parse::<f64>().unwrap() / 1000.0;
    assert!(
        mu_s.is_finite(),
        "the full firmware uses finite sliding friction"
    );
    assert_eq!(
        field(cd, "hash"),
        format!("0x{:016x}", host_cd(cd, mu_s).0),
        "CD (sliding) hash of full vs host"
    );
}
