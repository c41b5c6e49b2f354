// SPDX-License-Identifier: MIT OR Apache-2.0
//! `granbed paper` on the tiny study (CA: 3 angles × 2 runs × 60 disks; CD, CA relaxed by CD and CA at their size: 3 × 2 × 40): every output file is
//! well formed (SVG parsed back, PNG decoded, VTK and CSV parsed back and counted against the
//! beds they describe), `--resume` after an interruption gives exactly the uninterrupted rows,
//! a folder of another study is refused, and the regime estimate finds known crossings.

use granbed_cli::model::Model;
use granbed_cli::paper::beds::{self, Method};
use granbed_cli::paper::config::{Size, StudyConfig};
use granbed_cli::paper::regimes::{TRANSITIONS, Transition, first_up_crossing};
use granbed_cli::paper::stats::{RunData, by_theta, means_header};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_granbed"))
        .args(args)
        .output()
        .expect("run granbed")
}

fn fresh(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("granbed-paper-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.parent().unwrap()).unwrap();
    d
}

fn tiny(out: &Path, extra: &[&str]) -> Output {
    let mut a = vec!["paper", "--tiny", "--out", out.to_str().unwrap()];
    a.extend_from_slice(extra);
    bin(&a)
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "status {:?}\nstdout {}\nstderr {}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The rows of a CSV file (header first) with the `wall_s` column removed, as a sorted set.
fn rows_without_wall(path: &Path) -> (Vec<String>, BTreeSet<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let w = h.iter().position(|c| c == "wall_s").unwrap();
    let rows = r
        .records()
        .map(|rec| {
            let rec = rec.unwrap();
            assert_eq!(rec.len(), h.len());
            let mut v: Vec<String> = rec.iter().map(String::from).collect();
            v.remove(w);
            v
        })
        .collect();
    (h, rows)
}

/// Parses a legacy VTK POLYDATA file: (points, lines, point fields, cell fields) with each
/// field's name and number of values.
struct Vtk {
    points: usize,
    lines: Vec<(usize, usize)>,
    point_fields: Vec<(String, usize)>,
    cell_fields: Vec<(String, usize)>,
}

fn parse_vtk(text: &str) -> Vtk {
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "# vtk DataFile Version 3.0");
    assert_eq!(lines[2], "ASCII");
    assert_eq!(lines[3], "DATASET POLYDATA");
    let mut k = 4;
    let mut v = Vtk {
        points: 0,
        lines: vec![],
        point_fields: vec![],
        cell_fields: vec![],
    };
    let mut section = "";
    let mut n_section = 0;
    while k < lines.len() {
        let t: Vec<&str> = lines[k].split_whitespace().collect();
        k += 1;
        match t.as_slice() {
            ["POINTS", n, "double"] => {
                v.points = n.parse().unwrap();
                for l in &lines[k..k + v.points] {
                    let xyz: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
                    assert_eq!(xyz.len(), 3);
                    assert!(xyz.iter().all(|x| x.is_finite()));
                }
                k += v.points;
            }
            ["LINES", n, size] => {
                let n: usize = n.parse().unwrap();
                assert_eq!(size.parse::<usize>().unwrap(), 3 * n);
                for l in &lines[k..k + n] {
                    let c: Vec<usize> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
                    assert_eq!(c[0], 2);
                    assert!(c[1] < v.points && c[2] < v.points && c[1] != c[2]);
                    v.lines.push((c[1], c[2]));
                }
                k += n;
            }
            ["POINT_DATA", n] => {
                section = "point";
                n_section = n.parse().unwrap();
            }
            ["CELL_DATA", n] => {
                section = "cell";
                n_section = n.parse().unwrap();
            }
            ["SCALARS", name, _ty, "1"] => {
                assert_eq!(lines[k], "LOOKUP_TABLE default");
                k += 1;
                for l in &lines[k..k + n_section] {
                    assert!(l.trim().parse::<f64>().is_ok(), "{name}: '{l}'");
                }
                k += n_section;
                let f = (name.to_string(), n_section);
                if section == "point" {
                    v.point_fields.push(f)
                } else {
                    v.cell_fields.push(f)
                }
            }
            ["VECTORS", name, _ty] => {
                for l in &lines[k..k + n_section] {
                    assert_eq!(l.split_whitespace().count(), 3);
                }
                k += n_section;
                v.point_fields.push((name.to_string(), n_section));
            }
            [] => {}
            other => panic!("unexpected VTK line {other:?}"),
        }
    }
    v
}

#[test]
fn tiny_study_writes_well_formed_figures_tables_beds_and_report() {
    let out = fresh("full-tiny");
    let o = tiny(&out, &["--threads", "2"]);
    ok(&o);
    let cfg = StudyConfig::new(Size::Tiny, 1);

    // SVG: parses, root is svg, has plot elements and text.
    let mut svgs = 0;
    for e in std::fs::read_dir(&out).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "svg") {
            svgs += 1;
            let text = std::fs::read_to_string(&p).unwrap();
            let doc = roxmltree::Document::parse(&text)
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            let root = doc.root_element();
            assert_eq!(root.tag_name().name(), "svg", "{}", p.display());
            let count = |tag: &str| {
                doc.descendants()
                    .filter(|n| n.tag_name().name() == tag)
                    .count()
            };
            let shapes = count("circle")
                + count("line")
                + count("polyline")
                + count("path")
                + count("rect")
                + count("polygon");
            assert!(shapes > 5, "{}: {shapes} shapes", p.display());
            assert!(count("text") >= 2, "{}: no text", p.display());
            // PNG next to it: decodes, size = 0.5 x the SVG's (tiny scale), not blank, has
            // dark pixels (text, axes).
            let png_path = p.with_extension("png");
            let dec = png::Decoder::new(std::io::BufReader::new(
                std::fs::File::open(&png_path).unwrap(),
            ));
            let mut reader = dec.read_info().unwrap();
            let mut buf = vec![0; reader.output_buffer_size().unwrap()];
            let info = reader.next_frame(&mut buf).unwrap();
            let w: f64 = root.attribute("width").unwrap().parse().unwrap();
            let h: f64 = root.attribute("height").unwrap().parse().unwrap();
            assert_eq!(
                info.width,
                (w * 0.5).round() as u32,
                "{}",
                png_path.display()
            );
            assert_eq!(
                info.height,
                (h * 0.5).round() as u32,
                "{}",
                png_path.display()
            );
            let px = &buf[..info.buffer_size()];
            let ch = info.color_type.samples();
            let first = &px[..ch];
            assert!(
                px.chunks(ch).any(|c| c != first),
                "{}: every pixel the same",
                png_path.display()
            );
            let dark = px
                .chunks(ch)
                .filter(|c| c[..3].iter().all(|&v| v < 80))
                .count();
            assert!(dark > 50, "{}: {dark} dark pixels", png_path.display());
        }
    }
    // Figs. 2, 5(a)-(c), 6-15: 14 figures.
    assert_eq!(svgs, 14);

    // CSV: per-run rows of the model's header, means, regimes, Fig. 9 and 15 tables.
    let runs = out.join("runs_ca.csv");
    let (h, rows) = rows_without_wall(&runs);
    assert_eq!(h, Model::Ca.header());
    assert_eq!(rows.len(), 3 * 2);
    let mut r = csv::Reader::from_path(out.join("means_ca.csv")).unwrap();
    let mh: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(mh, means_header(Model::Ca));
    let recs: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(recs.len(), 3);
    assert!(recs.iter().all(|x| x.len() == mh.len()));
    assert_eq!(
        recs.iter().map(|x| x[2].to_string()).collect::<Vec<_>>(),
        vec!["0", "45", "90"]
    );
    // The CD sweeps: CD deposition, CA relaxed by CD, and the CA sweep of their size.
    assert_eq!(
        cfg.experiments
            .iter()
            .map(|e| e.tag.as_str())
            .collect::<Vec<_>>(),
        ["ca", "cd", "ca-relax", "ca-n40"]
    );
    for (tag, model) in [
        ("cd", Model::Cd),
        ("ca-relax", Model::CaRelax),
        ("ca-n40", Model::Ca),
    ] {
        let (h, rows) = rows_without_wall(&out.join(format!("runs_{tag}.csv")));
        assert_eq!(h, model.header(), "{tag}");
        assert_eq!(rows.len(), 3 * 2, "{tag}");
        let col = |c: &str| h.iter().filter(|x| *x != "wall_s").position(|x| x == c);
        for r in &rows {
            assert_eq!(r[0], model.name());
            assert_eq!(r[col("particles").unwrap()], "40");
            if model.is_cd() {
                for c in ["steps", "sweeps_mean", "z_force", "penetration_max"] {
                    let v: f64 = r[col(c).unwrap()].parse().unwrap();
                    assert!(v.is_finite() && v >= 0.0, "{tag} {c} = {v}");
                }
            }
        }
        let mut r = csv::Reader::from_path(out.join(format!("means_{tag}.csv"))).unwrap();
        let mh: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(mh, means_header(model), "{tag}");
        assert_eq!(r.records().count(), 3, "{tag}");
    }
    let mut r = csv::Reader::from_path(out.join("regimes.csv")).unwrap();
    assert_eq!(r.headers().unwrap().len(), 9);
    assert_eq!(r.records().count(), 3 * cfg.experiments.len());
    let mut r = csv::Reader::from_path(out.join("fig09_histogram.csv")).unwrap();
    let hist: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(hist.len(), cfg.polar_bins);
    // Counts add up to what the densities are normalised by: each density integrates to 1.
    let w = (180.0 / cfg.polar_bins as f64).to_radians();
    for col in [4, 6] {
        let integral: f64 = hist
            .iter()
            .map(|x| x[col].parse::<f64>().unwrap() * w)
            .sum();
        assert!((integral - 1.0).abs() < 1e-12, "column {col}: {integral}");
    }
    assert!(hist.iter().all(|x| x[0] == *"cd"));
    let mut r = csv::Reader::from_path(out.join("fig15_connectivity.csv")).unwrap();
    assert_eq!(r.headers().unwrap().len(), 7 + 16);
    assert_eq!(r.records().count(), 3 * cfg.experiments.len());

    // VTK: the Fig. 5 beds, counted against the same beds built here.
    let ca = beds::build(Method::Ca, &cfg.fig5).unwrap();
    for (m, file) in [
        (Method::Ca, "fig05a_ca.vtk"),
        (Method::CaRelax, "fig05b_ca-relax.vtk"),
        (Method::Cd, "fig05c_cd.vtk"),
    ] {
        let v = parse_vtk(&std::fs::read_to_string(out.join(file)).unwrap());
        assert_eq!(v.points, 10 + cfg.fig5.particles);
        assert!(
            v.lines.len() > cfg.fig5.particles / 2,
            "{file}: {} lines",
            v.lines.len()
        );
        if m == Method::Ca {
            assert_eq!(v.points, ca.disks.len());
            assert_eq!(v.lines.len(), ca.contacts.len());
            assert_eq!(v.lines.len() as u64, ca.metrics.contacts);
        }
        let names: Vec<&str> = v.point_fields.iter().map(|f| f.0.as_str()).collect();
        assert_eq!(
            names,
            ["radius", "contacts", "base", "velocity", "angular_velocity"]
        );
        assert!(v.point_fields.iter().all(|f| f.1 == v.points));
        let names: Vec<&str> = v.cell_fields.iter().map(|f| f.0.as_str()).collect();
        assert_eq!(names, ["normal_force", "periodic", "theta_deg"]);
        assert!(v.cell_fields.iter().all(|f| f.1 == v.lines.len()));
        // CD beds carry forces: in a settled bed the base contacts hold the weight W of the
        // deposited disks, so the normal forces add up to at least W (units of one disk's
        // weight; 5 % for the settle threshold and the solver tolerance).
        let text = std::fs::read_to_string(out.join(file)).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let at = lines
            .iter()
            .position(|l| *l == "SCALARS normal_force double 1")
            .unwrap();
        let forces: f64 = lines[at + 2..at + 2 + v.lines.len()]
            .iter()
            .map(|l| l.parse::<f64>().unwrap())
            .sum();
        if m.has_forces() {
            let w = cfg.fig5.particles as f64;
            assert!(
                forces > 0.95 * w,
                "{file}: total force {forces} < weight {w}"
            );
        } else {
            assert_eq!(forces, 0.0);
        }
    }

    // Report: the table and a line per statement of the paper.
    let rep = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(rep.contains("| quantity | paper | granbed | comment |"));
    for s in [
        "ρ_min",
        "ρ_max",
        "θc ≈ 50°",
        "largest Δρ",
        "z at ρ = 0.8",
        "a at θc = 90°",
        // The CD rows.
        // (The tiny beds are often too thin for a density band: rho may be n/a.)
        "| ρ at θc ≈ 50°, CD (θc = 45°) | 0.6 | ",
        "| ρ at θc = 0°, CD (ρ_max) and ρ(CD) − ρ(CA) |",
        "| ρ at θc = 90°, CD (ρ_min) and ρ(CD) − ρ(CA) |",
        "| θc of the largest Δρ = ρ(CD) − ρ(CA) | ≈ 50° | ",
        "| θc of the largest Δρ = ρ(CA relaxed by CD) − ρ(CA) |",
        "| CD solver over the 6 CD beds |",
        "| CD relaxation raises ρ of the CA bed",
        "| z_force at ρ = 0.8, CD",
        "| z at θc = 90°, CD, force-bearing contacts (z_force) | close to 2 (chains) | ",
        "| regime boundary (a)/(b): P3 overtakes P2, CD |",
        "| CD | 3 angles, 0..90° | 2 | 40 |",
        "| CA relaxed by CD | 3 angles, 0..90° | 2 | 40 |",
    ] {
        assert!(rep.contains(s), "report lacks '{s}'");
    }
    assert!(!rep.contains("CD not available"), "{rep}");
    for t in TRANSITIONS {
        assert!(rep.contains(t.label()), "report lacks {}", t.label());
    }
}

#[test]
fn resume_after_an_interruption_yields_exactly_the_uninterrupted_rows() {
    // The runs only (the figures and picture beds are the other test's).
    let tiny = |out: &Path, extra: &[&str]| {
        let mut a = vec!["--runs-only"];
        a.extend_from_slice(extra);
        tiny(out, &a)
    };
    let a = fresh("resume-a");
    ok(&tiny(&a, &[]));
    let (_, want) = rows_without_wall(&a.join("runs_ca.csv"));
    let (_, want_cd) = rows_without_wall(&a.join("runs_cd.csv"));
    let (_, want_relax) = rows_without_wall(&a.join("runs_ca-relax.csv"));

    // A folder interrupted mid-row: header, two complete rows and half of the third, of the
    // CA and of the CD sweep; the other sweeps not started.
    let b = fresh("resume-b");
    std::fs::create_dir_all(&b).unwrap();
    let cut_copy = |name: &str| {
        let text = std::fs::read_to_string(a.join(name)).unwrap();
        let ends: Vec<usize> = text.match_indices('\n').map(|(i, _)| i + 1).collect();
        let cut = ends[2] + (ends[3] - ends[2]) / 2;
        std::fs::write(b.join(name), &text[..cut]).unwrap();
        text[..cut].to_string()
    };
    let cut_ca = cut_copy("runs_ca.csv");
    cut_copy("runs_cd.csv");

    // Without --resume the folder is refused (usage error, nothing touched).
    let o = tiny(&b, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    assert_eq!(
        std::fs::read_to_string(b.join("runs_ca.csv")).unwrap(),
        cut_ca
    );

    let o = tiny(&b, &["--resume"]);
    ok(&o);
    let msg = String::from_utf8_lossy(&o.stdout);
    // 4 experiments of 6 beds; 2 rows kept in each of the two cut files.
    assert!(msg.contains("20 beds run"), "{msg}");
    assert!(msg.contains("4 skipped"), "{msg}");
    assert_eq!(msg.matches("dropped a cut last row").count(), 2, "{msg}");
    let (_, got) = rows_without_wall(&b.join("runs_ca.csv"));
    assert_eq!(got, want);
    assert_eq!(rows_without_wall(&b.join("runs_cd.csv")).1, want_cd);
    assert_eq!(
        rows_without_wall(&b.join("runs_ca-relax.csv")).1,
        want_relax
    );
    // Sorted by (theta_c, run) once complete: the files are identical but for wall_s.
    let strip = |p: &Path| {
        let mut r = csv::Reader::from_path(p).unwrap();
        r.records()
            .map(|x| {
                let x = x.unwrap();
                let mut v: Vec<String> = x.iter().map(String::from).collect();
                v.remove(21);
                v
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(&b.join("runs_ca.csv")), strip(&a.join("runs_ca.csv")));

    // A second resume runs nothing and leaves the rows as they are.
    let o = tiny(&b, &["--resume"]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("0 beds run"));
    assert_eq!(rows_without_wall(&b.join("runs_ca.csv")).1, want);

    // A resume of another study (another seed) is refused, the file left as it is.
    let before = std::fs::read(b.join("runs_ca.csv")).unwrap();
    let o = tiny(&b, &["--resume", "--seed", "7"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a file of this study"));
    assert_eq!(std::fs::read(b.join("runs_ca.csv")).unwrap(), before);
}

fn synthetic(rho: f64, theta: f64, run: u32, noise: f64) -> RunData {
    // P2 = 0.9 - rho, P3 = rho - 0.3 (cross at 0.6); P4 = 2 rho - 1 (crosses P3 at 0.7);
    // z = 10 rho - 4 (crosses 4 at 0.8).
    let mut p = [0.0; 8];
    p[2] = 0.9 - rho + noise;
    p[3] = rho - 0.3 - noise;
    p[4] = 2.0 * rho - 1.0;
    RunData {
        theta_c: theta,
        run,
        rho,
        z: 10.0 * rho - 4.0,
        a: 0.5,
        theta_f: 30.0,
        p,
        h_mean: 10.0,
        wall_s: 0.0,
        extra: vec![],
    }
}

#[test]
fn regime_transitions_of_synthetic_connectivity_curves() {
    // Densities off the crossings, falling with theta_c like a real sweep; identical runs.
    let rows: Vec<RunData> = (0..31)
        .flat_map(|k| {
            let rho = 0.9137 - 0.0173 * k as f64;
            (0..3).map(move |r| synthetic(rho, 3.0 * k as f64, r, 0.0))
        })
        .collect();
    let groups = by_theta(&rows);
    let est = granbed_cli::paper::regimes::estimate(&groups, 50, 1);
    for (e, want) in est.iter().zip([0.6, 0.7, 0.8]) {
        let v = e.value.expect("crossing found");
        assert!((v - want).abs() < 1e-12, "{v} vs {want}");
        assert_eq!(e.found, 50);
        assert!(e.se < 1e-12, "identical runs: no spread, got {}", e.se);
    }
    assert_eq!(Transition::P3OverP2.paper(), 0.6);

    // Noisy runs (P2 and P3 shifted by ±0.02, alternating): the mean curves are the same
    // lines, so the estimate is unchanged, and the bootstrap now has a spread.
    let rows: Vec<RunData> = (0..31)
        .flat_map(|k| {
            let rho = 0.9137 - 0.0173 * k as f64;
            (0..2)
                .map(move |r| synthetic(rho, 3.0 * k as f64, r, if r == 0 { 0.02 } else { -0.02 }))
        })
        .collect();
    let est = granbed_cli::paper::regimes::estimate(&by_theta(&rows), 200, 1);
    let v = est[0].value.unwrap();
    assert!((v - 0.6).abs() < 1e-12, "{v}");
    assert!(est[0].se > 1e-4 && est[0].se < 0.05, "se {}", est[0].se);

    // No crossing: P3 below P2 everywhere.
    let rows: Vec<RunData> = (0..10)
        .map(|k| {
            let mut r = synthetic(0.4 + 0.01 * k as f64, k as f64, 0, 0.0);
            r.p[3] = 0.0;
            r
        })
        .collect();
    let est = granbed_cli::paper::regimes::estimate(&by_theta(&rows), 10, 1);
    assert_eq!(est[0].value, None);
    assert_eq!(est[0].found, 0);

    // The first upward crossing, scanning from low rho, of a curve that crosses twice.
    assert_eq!(
        first_up_crossing(&[0.5, 0.6, 0.7, 0.8], &[-2.0, 2.0, -1.0, 1.0]),
        Some(0.55)
    );
}

/// The bytes of every stored picture bed file (`bed_*.snap`, `bed_*.csv`) in `dir`, by name.
fn picture_files(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy().to_string();
            n.starts_with("bed_") && (n.ends_with(".snap") || n.ends_with(".csv"))
        })
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().to_string(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect()
}

#[test]
fn resume_reuses_the_stored_picture_beds_and_rebuilds_only_missing_ones() {
    let runs_only = |out: &Path, extra: &[&str]| {
        let mut a = vec!["--runs-only"];
        a.extend_from_slice(extra);
        tiny(out, &a)
    };
    let d = fresh("pictures-resume");
    let o = runs_only(&d, &[]);
    ok(&o);
    let msg = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(msg.contains("picture beds: 3 built"), "{msg}");
    let first = picture_files(&d);
    // Three beds, a snapshot and a one-row CSV each.
    assert_eq!(
        first.keys().map(String::as_str).collect::<Vec<_>>(),
        [
            "bed_fig05b_ca-relax.csv",
            "bed_fig05b_ca-relax.snap",
            "bed_fig05c_cd.csv",
            "bed_fig05c_cd.snap",
            "bed_fig09_cd.csv",
            "bed_fig09_cd.snap",
        ]
    );

    // A resume of the complete folder builds nothing and leaves the files as they are.
    let o = runs_only(&d, &["--resume"]);
    ok(&o);
    let msg = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(msg.contains("0 beds run"), "{msg}");
    assert!(
        msg.contains("picture beds: 0 built, 3 reused (fig05b_ca-relax, fig05c_cd, fig09_cd)"),
        "{msg}"
    );
    assert_eq!(picture_files(&d), first);

    // The whole study (figures, report) on the complete folder reuses them too.
    let o = tiny(&d, &["--resume"]);
    ok(&o);
    let msg = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(msg.contains("picture beds: 0 built, 3 reused"), "{msg}");
    assert!(d.join("fig05c_cd.png").exists() && d.join("fig09_polar.png").exists());
    assert_eq!(picture_files(&d), first);

    // A missing snapshot and a cut one (an interrupted write) are built again, and only
    // those; the rebuilt files are the same bytes (the builds are deterministic).
    std::fs::remove_file(d.join("bed_fig09_cd.snap")).unwrap();
    let snap = d.join("bed_fig05c_cd.snap");
    let bytes = std::fs::read(&snap).unwrap();
    std::fs::write(&snap, &bytes[..bytes.len() / 2]).unwrap();
    let o = runs_only(&d, &["--resume"]);
    ok(&o);
    let msg = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(msg.contains("0 beds run"), "{msg}");
    assert!(msg.contains("picture beds: 2 built"), "{msg}");
    assert!(msg.contains("1 reused (fig05b_ca-relax)"), "{msg}");
    let again = picture_files(&d);
    for (name, b) in &first {
        if name.ends_with(".snap") {
            assert_eq!(&again[name], b, "{name}");
        }
    }

    // Without --resume a folder holding picture beds is refused, nothing touched.
    let e = fresh("pictures-only");
    std::fs::create_dir_all(&e).unwrap();
    for (name, b) in &first {
        std::fs::write(e.join(name), b).unwrap();
    }
    let o = runs_only(&e, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    // Picture beds of another study (another seed) refuse the resume.
    let o = runs_only(&e, &["--resume", "--seed", "7"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("bed_fig05b_ca-relax.csv: another bed"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(picture_files(&e), first);
}

#[test]
fn a_stored_picture_bed_loads_back_as_the_bed_that_was_built() {
    use granbed_cli::paper::pictures;
    let d = fresh("pictures-load");
    std::fs::create_dir_all(&d).unwrap();
    let cfg = StudyConfig::new(Size::Tiny, 3);
    for job in pictures::jobs(&cfg) {
        let built = pictures::build_and_store(&job, &d).unwrap();
        let loaded = pictures::load(&job, &d).unwrap();
        // Everything, wall seconds included (stored in the bed's CSV); Debug compares NaN too.
        assert_eq!(format!("{loaded:?}"), format!("{built:?}"), "{}", job.name);
        // And the same bed as a fresh build.
        let fresh_pic = beds::build(job.method, &job.spec).unwrap();
        assert_eq!(fresh_pic.state_hash, built.state_hash, "{}", job.name);
        assert_eq!(fresh_pic.disks, built.disks, "{}", job.name);
        assert_eq!(fresh_pic.contacts, built.contacts, "{}", job.name);
        // The histogram from the stored bed is the one of a fresh build.
        let (h, _) = pictures::load_histogram(&job, &d, cfg.polar_bins).unwrap();
        assert_eq!(
            h,
            beds::angle_histogram(job.method, &job.spec, cfg.polar_bins).unwrap()
        );
        // The one-row CSV is readable as a table with the documented header.
        let mut r = csv::Reader::from_path(job.meta_path(&d)).unwrap();
        let h: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(h, pictures::META_HEADER);
        let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
        assert_eq!(rows.len(), 1);
        assert_eq!(&rows[0][0], job.name);
        assert_eq!(rows[0][9], format!("{:016x}", built.state_hash));
    }
}

#[test]
fn the_workers_take_the_picture_beds_first_then_the_runs_longest_first() {
    use granbed_cli::paper::run::{Job, plan};
    for size in [Size::Tiny, Size::Default, Size::Full] {
        let cfg = StudyConfig::new(size, 1);
        let jobs = plan(&cfg);
        let runs: usize = cfg.experiments.iter().map(|e| e.jobs().len()).sum();
        assert_eq!(jobs.len(), 3 + runs, "{size:?}");
        // The three CD picture beds first.
        assert!(jobs[..3].iter().all(Job::is_picture), "{size:?}");
        assert!(!jobs[3..].iter().any(Job::is_picture), "{size:?}");
        // Then the runs by non-increasing estimated cost, a CD deposition first.
        assert!(
            jobs[3..].windows(2).all(|w| w[0].cost() >= w[1].cost()),
            "{size:?}"
        );
        assert!(
            matches!(&jobs[3], Job::Run { spec, .. } if spec.model == Model::Cd),
            "{size:?}"
        );
        // Every run of every experiment exactly once.
        let mut keys: Vec<(usize, u64, u32)> = jobs
            .iter()
            .filter_map(|j| match j {
                Job::Run { experiment, spec } => {
                    Some((*experiment, spec.theta_c.to_bits(), spec.run))
                }
                Job::Picture(_) => None,
            })
            .collect();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), runs, "{size:?}");
    }
    // The default draws smaller picture beds than --full, which has the paper's.
    let (d, f) = (
        StudyConfig::new(Size::Default, 1),
        StudyConfig::new(Size::Full, 1),
    );
    assert_eq!((f.fig5.particles, f.fig9.particles), (500, 1000));
    assert_eq!((f.fig5.theta_c, f.fig9.theta_c), (40.0, 0.0));
    assert!(d.fig5.particles < f.fig5.particles && d.fig9.particles < f.fig9.particles);
}
