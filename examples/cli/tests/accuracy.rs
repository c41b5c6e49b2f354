// SPDX-License-Identifier: MIT OR Apache-2.0
//! `granbed accuracy` on a tiny configuration (seconds): every CSV parses back with the
//! expected columns and rows, every number in it is finite where it must be, the reference
//! solve of every scene converged, a tighter tolerance never leaves a larger velocity error
//! than the loosest one, and every figure exists as SVG (parsed, with curves and text) and PNG
//! (decoded, 1.5 × the SVG's size, not blank).

use std::path::{Path, PathBuf};
use std::process::Command;

fn fresh(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("granbed-accuracy-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.parent().unwrap()).unwrap();
    d
}

fn read_csv(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let h = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (h, rows)
}

fn col(h: &[String], name: &str) -> usize {
    h.iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s:?}"))
}

/// Every SVG parses with curves and text; its PNG decodes at 1.5 × and is not blank.
pub fn check_figures(out: &Path, want: &[&str]) {
    for stem in want {
        let svg = out.join(format!("{stem}.svg"));
        let text =
            std::fs::read_to_string(&svg).unwrap_or_else(|e| panic!("{}: {e}", svg.display()));
        let doc = roxmltree::Document::parse(&text).unwrap();
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        let count = |t: &str| {
            doc.descendants()
                .filter(|n| n.tag_name().name() == t)
                .count()
        };
        assert!(
            count("polyline") + count("path") + count("circle") > 2,
            "{stem}: no curve"
        );
        assert!(count("text") >= 3, "{stem}: no text");
        let dec = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(out.join(format!("{stem}.png"))).unwrap(),
        ));
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        let w: f64 = root.attribute("width").unwrap().parse().unwrap();
        assert_eq!(info.width, (w * 1.5).round() as u32, "{stem}");
        let first = buf[0];
        assert!(buf.iter().any(|&b| b != first), "{stem}: blank PNG");
    }
}

#[test]
fn tiny_accuracy_study_writes_parseable_csv_and_figures() {
    let out = fresh("tiny");
    let o = Command::new(env!("CARGO_BIN_EXE_granbed"))
        .args([
            "accuracy",
            "--out",
            out.to_str().unwrap(),
            "--step-disks",
            "12",
            "--step-width",
            "4",
            "--tols",
            "1e-1,1e-3,1e-6",
            "--caps",
            "1,10",
            "--dep-disks",
            "4",
            "--dep-width",
            "4",
            "--seeds",
            "2",
            "--dep-tols",
            "1e-3,1e-6",
            "--dep-dts",
            "0.5,1",
            "--angles",
            "30,60",
            "--ca-sizes",
            "20,40",
            "--ca-runs",
            "2,4",
            "--threads",
            "2",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // One step: 2 scenes x 2 starts x (3 tolerances + 2 caps).
    let (h, rows) = read_csv(&out.join("step.csv"));
    assert_eq!(rows.len(), 2 * 2 * 5);
    for r in &rows {
        for c in [
            "wall_s",
            "residual",
            "residual_max",
            "vel_err",
            "force_max",
            "penetration_max",
        ] {
            let v = num(&r[col(&h, c)]);
            assert!(v.is_finite() && v >= 0.0, "{c} = {v}");
        }
        assert_eq!(
            r[col(&h, "ref_converged")],
            "1",
            "reference solve unconverged: {r:?}"
        );
    }
    // Per scene and start, the tightest tolerance is no worse than the loosest.
    for scene in ["settled", "fresh"] {
        for start in ["cold", "warm"] {
            let e: Vec<f64> = rows
                .iter()
                .filter(|r| r[0] == scene && r[1] == start && r[2] == "default")
                .map(|r| num(&r[col(&h, "vel_err")]))
                .collect();
            assert_eq!(e.len(), 3);
            assert!(e[2] <= e[0], "{scene} {start}: {e:?}");
        }
    }
    // Variants: 2 scenes x 7 variants x 3 tolerances.
    let (_, vr) = read_csv(&out.join("variants.csv"));
    assert_eq!(vr.len(), 2 * 7 * 3);

    // Deposition: (1 ref + 2 tol + 2 dt) settings x 2 angles x 2 seeds + (7 variants + 3
    // sleeping variants) x 2 seeds.
    let (h, runs) = read_csv(&out.join("deposition_runs.csv"));
    assert_eq!(runs.len(), 5 * 2 * 2 + 10 * 2);
    assert!(
        runs.iter()
            .any(|r| r.iter().any(|c| c == "sleep, wake 1e-1"))
    );
    for r in &runs {
        for c in ["z", "wall_s", "penetration_max"] {
            assert!(num(&r[col(&h, c)]).is_finite(), "{c}: {r:?}");
        }
    }
    let (h, sum) = read_csv(&out.join("deposition.csv"));
    assert_eq!(sum.len(), 5 * 2 + 10);
    for r in sum.iter().filter(|r| r[col(&h, "kind")] == "ref") {
        assert_eq!(num(&r[col(&h, "dz")]), 0.0, "reference against itself");
    }

    // CA: 2 sizes x 2 run counts; the standard error is finite.
    let (h, ca) = read_csv(&out.join("ca.csv"));
    assert_eq!(ca.len(), 4);
    for r in &ca {
        assert!(num(&r[col(&h, "z_se")]).is_finite() && num(&r[col(&h, "a_se")]).is_finite());
    }

    check_figures(
        &out,
        &[
            "step_error_time",
            "step_residual_time",
            "step_caps_time",
            "variants_settled",
            "variants_fresh",
            "variants_deposition",
            "deposition_rho_time",
            "deposition_z_time",
            "ca_rho_time",
            "ca_z_time",
            "ca_a_time",
        ],
    );
}

#[test]
fn bad_flags_are_usage_errors() {
    for args in [
        &["accuracy", "--parts", "nope"][..],
        &["accuracy", "--tols", "2"][..],
        &["accuracy", "--dep-dts", "-1"][..],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_granbed"))
            .args(args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    }
}
