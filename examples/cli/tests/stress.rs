// SPDX-License-Identifier: MIT OR Apache-2.0
//! `granbed stress` on a tiny configuration: every case runs and gets a row; the CSV and the
//! Markdown table parse back; every case whose definition the kernel must refuse is
//! `refused` with the kernel's message, every other case has finite numbers and passes
//! (`pass` or `pass+E`) except the polydisperse 1:30 bed, which fails at 100 disks
//! (docs/stability.md); the resting scenes, the API edges and θc = 90° pass without any
//! energy excess. Before the position projection and the frictionless closing step, θc = 0,
//! μ_r → 0 and μ_r huge, dt × 3, v_max × 10 and the bed at y = 1e6 d failed at 100 disks.

use std::path::PathBuf;
use std::process::Command;

#[test]
fn tiny_stress_run_gives_a_row_per_case() {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("granbed-stress-tiny");
    let _ = std::fs::remove_dir_all(&out);
    let list = Command::new(env!("CARGO_BIN_EXE_granbed"))
        .args(["stress", "--list"])
        .output()
        .unwrap();
    assert!(list.status.success());
    let names: Vec<String> = String::from_utf8(list.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().next().unwrap().to_string())
        .collect();
    assert!(names.len() >= 25, "{names:?}");
    // heavy1000 is a fixed 240-disk scene (minutes); it runs in `granbed stress` only.
    let pick: Vec<&str> = names
        .iter()
        .map(String::as_str)
        .filter(|n| *n != "heavy1000")
        .collect();
    let o = Command::new(env!("CARGO_BIN_EXE_granbed"))
        .args([
            "stress",
            "--out",
            out.to_str().unwrap(),
            "--disks",
            "5",
            "--width",
            "8",
            "--column-disks",
            "8",
            "--deep-disks",
            "100",
            "--threads",
            "2",
            "--cases",
            &pick.join(","),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut r = csv::Reader::from_path(out.join("stress.csv")).unwrap();
    let h: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let c = |n: &str| h.iter().position(|x| x == n).unwrap();
    let rows: Vec<Vec<String>> = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), pick.len());
    for row in &rows {
        let case = &row[c("case")];
        let status = &row[c("status")];
        assert!(
            ["pass", "pass+E", "FAIL", "refused"].contains(&status.as_str()),
            "{row:?}"
        );
        let must_refuse = ["dt_x10", "vmax_x100", "tiny_d_unscaled"].contains(&case.as_str());
        assert_eq!(must_refuse, status == "refused", "{case}: {status}");
        if must_refuse {
            assert_eq!(
                row[c("error")],
                "a parameter is outside its documented range"
            );
            continue;
        }
        assert_eq!(row[c("finite")], "true", "{case}");
        // Every pass condition (finite, overlaps <= 1e-3 d per step and <= 1e-5 d at the
        // end, the case's own check) holds on this tiny configuration.
        if case != "poly30" {
            assert!(status.starts_with("pass"), "{case}: {row:?}");
        }
        for n in ["penetration_transient", "penetration_final", "wall_s"] {
            let v: f64 = row[c(n)].parse().unwrap();
            assert!(v.is_finite() && v >= 0.0, "{case}: {n} = {v}");
        }
        if [
            "vertical30",
            "vertical0",
            "tangent2",
            "seam",
            "pocket",
            "edges",
            "theta90",
            "theta80",
        ]
        .contains(&case.as_str())
        {
            assert_eq!(status, "pass", "{case}: {row:?}");
        }
    }
    let md = std::fs::read_to_string(out.join("stress.md")).unwrap();
    assert_eq!(
        md.lines().filter(|l| l.starts_with("| ")).count(),
        rows.len() + 1
    );
}

#[test]
fn unknown_case_is_a_usage_error() {
    let o = Command::new(env!("CARGO_BIN_EXE_granbed"))
        .args(["stress", "--cases", "nope"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}
