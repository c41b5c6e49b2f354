// SPDX-License-Identifier: MIT OR Apache-2.0
//! Determinism across targets: the firmware in `firmware/` deposits a critical-angle bed on an
//! emulated Cortex-M4F (mps2-an386, thumbv7em-none-eabihf, f64 in software) and Cortex-M3
//! (lm3s6965evb, thumbv7m-none-eabi, 64 KB RAM), and prints its metrics and state hash. This test
//! builds it, runs it under QEMU with a timeout, rebuilds the same scene on the host from the
//! parameters the firmware printed, and requires the same hash and the same integer metrics.
//!
//! Needs `qemu-system-arm` and the two rustup targets (`.ci/setup.sh` installs them). When they
//! are missing the test fails and says what to install: it never passes silently.
#![cfg(all(feature = "ca", feature = "metrics"))]

mod common;
use common::HeapBed;
use granbed::BedDef;
use granbed::metrics::{self, MetricsDef};
use std::path::PathBuf;
use std::process::Command;

fn field(line: &str, key: &str) -> String {
    line.split_whitespace()
        .find_map(|kv| kv.strip_prefix(&format!("{key}=")))
        .unwrap_or_else(|| panic!("no {key}= in {line:?}"))
        .to_string()
}

fn run_firmware(target: &str, bin: &str) -> String {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../firmware");
    let cargo = env!("CARGO");
    let build = Command::new(cargo)
        .current_dir(&dir)
        .args(["build", "-q", "--release", "--target", target, "--bin", bin])
        .env_remove("CARGO_TARGET_DIR")
        .status()
        .expect("run cargo for the firmware");
    assert!(
        build.success(),
        "firmware build for {target} failed (is the target installed? `rustup target add {target}`)"
    );
    let machine = if target == "thumbv7m-none-eabi" {
        ["lm3s6965evb", "cortex-m3"]
    } else {
        ["mps2-an386", "cortex-m4"]
    };
    let elf = dir.join(format!("target/{target}/release/{bin}"));
    let out = Command::new("timeout")
        .arg("60")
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
        .arg(&elf)
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run qemu-system-arm ({e}); install it: apt-get install qemu-system-arm")
        });
    assert!(
        out.status.success(),
        "firmware on {} exited with {:?}: {}",
        machine[0],
        out.status,
        String::from_utf8_lossy(&out.stdout)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn check(target: &str) {
    let out = run_firmware(target, "ca-metrics");
    let lines: Vec<&str> = out.lines().collect();
    let scene = lines
        .iter()
        .find(|l| l.starts_with("scene "))
        .expect("scene line");
    let mline = lines
        .iter()
        .find(|l| l.starts_with("metrics "))
        .expect("metrics line");
    let hline = lines
        .iter()
        .find(|l| l.starts_with("hash="))
        .expect("hash line");
    let def = BedDef {
        theta_c_deg: field(scene, "theta_c_deg").parse().unwrap(),
        seed: field(scene, "seed").parse().unwrap(),
        width: field(scene, "width").parse().unwrap(),
        ..BedDef::default()
    };
    let n: usize = field(scene, "deposited").parse().unwrap();
    let bed = HeapBed::filled(&def, n);
    let b = bed.bed();
    assert_eq!(
        field(hline, "hash"),
        format!("0x{:016x}", b.state_hash()),
        "state hash on {target} vs host"
    );
    let m = metrics::measure(&b, &MetricsDef::default()).unwrap();
    let ppm = |v: f64| ((v * 1e6) as i64).to_string();
    assert_eq!(field(mline, "rho_ppm"), ppm(m.rho));
    assert_eq!(field(mline, "z_ppm"), ppm(m.z));
    assert_eq!(field(mline, "a_ppm"), ppm(m.anisotropy));
    assert_eq!(field(mline, "theta_f_udeg"), ppm(m.theta_f_deg));
    assert_eq!(field(mline, "contacts"), m.contacts.to_string());
    // The minimal firmware (no core::fmt) deposits the same scene.
    let min = run_firmware(target, "ca-min");
    assert_eq!(
        min.trim(),
        format!("hash=0x{:016x}", b.state_hash()),
        "ca-min on {target}"
    );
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
