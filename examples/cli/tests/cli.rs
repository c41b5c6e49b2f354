// SPDX-License-Identifier: MIT OR Apache-2.0
//! The `granbed` binary against its contract: CSV header order, thread-count independence,
//! the default sweep's configuration, the seed rule, flag validation (clear message, exit
//! status 2, never a panic) and the `bed` files.

use clap::Parser;
use granbed_cli::model::{COMMON_COLUMNS, Model};
use granbed_cli::sweep::{SweepArgs, SweepConfig, run_seed};
use granbed_cli::{Cli, Command};
use std::path::PathBuf;
use std::process::{Command as Proc, Output};

fn bin(args: &[&str]) -> Output {
    Proc::new(env!("CARGO_BIN_EXE_granbed"))
        .args(args)
        .output()
        .expect("run granbed")
}

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("granbed-cli-tests");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// The CSV rows as lists of fields, with the `wall_s` column removed.
fn rows_without_wall(path: &PathBuf) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let w = header.iter().position(|h| h == "wall_s").unwrap();
    let rows = lines
        .map(|l| {
            let mut f: Vec<String> = l.split(',').map(String::from).collect();
            assert_eq!(f.len(), header.len(), "ragged row {l}");
            f.remove(w);
            f
        })
        .collect();
    (header, rows)
}

const REQUIRED: &str = "model,theta_c,run,seed,width,particles,rho,z,a,theta_f,p0,p1,p2,p3,p4,p5,p6,p7,h_min,h_mean,h_max,wall_s";

#[test]
fn csv_header_starts_with_the_required_columns_in_order() {
    assert_eq!(COMMON_COLUMNS.join(","), REQUIRED);
    let h = Model::Ca.header();
    assert_eq!(h[..22].join(","), REQUIRED);
    let mut seen = std::collections::HashSet::new();
    assert!(
        h.iter().all(|c| seen.insert(*c)),
        "duplicate column in {h:?}"
    );
}

#[test]
fn same_seed_same_bits_whatever_the_thread_count() {
    let mut tables = Vec::new();
    let mut files = Vec::new();
    for t in ["1", "2"] {
        let p = tmp(&format!("threads{t}.csv"));
        let out = bin(&[
            "sweep",
            "--theta",
            "0,35,90",
            "--runs",
            "4",
            "--particles",
            "150",
            "--width",
            "16",
            "--seed",
            "5",
            "--threads",
            t,
            "--csv",
            p.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        tables.push(String::from_utf8(out.stdout).unwrap());
        files.push(p);
    }
    let (h1, r1) = rows_without_wall(&files[0]);
    let (h2, r2) = rows_without_wall(&files[1]);
    assert_eq!(h1.join(","), Model::Ca.header().join(","));
    assert_eq!(h1, h2);
    assert_eq!(r1.len(), 12);
    assert_eq!(r1, r2, "rows differ between 1 and 2 threads");
    assert_eq!(tables[0], tables[1], "summary tables differ");
    // Rows are sorted by theta_c, then run; run k has seed 5 + k at every angle.
    let col = |name: &str| {
        h1.iter()
            .filter(|c| *c != "wall_s")
            .position(|c| c == name)
            .unwrap()
    };
    let (ti, ki, si, hi) = (col("theta_c"), col("run"), col("seed"), col("state_hash"));
    for (n, r) in r1.iter().enumerate() {
        assert_eq!(r[ti], ["0", "35", "90"][n / 4]);
        assert_eq!(r[ki], (n % 4).to_string());
        assert_eq!(r[si], (5 + n % 4).to_string());
    }
    // Different seeds and angles give different beds.
    let hashes: std::collections::HashSet<&String> = r1.iter().map(|r| &r[hi]).collect();
    assert_eq!(hashes.len(), 12);
    assert!(
        tables[0].contains("theta_c") && tables[0].lines().count() == 5,
        "{}",
        tables[0]
    );
}

#[test]
fn default_command_is_the_fig2_sweep() {
    let cfg = SweepConfig::from_args(&SweepArgs::default()).unwrap();
    assert_eq!(cfg.model, Model::Ca);
    let expect: Vec<f64> = (0..=18).map(|i| 5.0 * i as f64).collect();
    assert_eq!(cfg.thetas, expect);
    assert_eq!(
        (cfg.runs, cfg.particles, cfg.width, cfg.seed),
        (30, 1000, 32.0, 1)
    );
    assert_eq!((cfg.csv.clone(), cfg.threads), (None, None));
    assert_eq!(cfg.jobs().len(), 19 * 30);
    // Bare `granbed` means the default sweep, and `granbed sweep` parses to the same flags.
    assert!(Cli::try_parse_from(["granbed"]).unwrap().command.is_none());
    match Cli::try_parse_from(["granbed", "sweep"]).unwrap().command {
        Some(Command::Sweep(a)) => assert_eq!(a, SweepArgs::default()),
        other => panic!("{other:?}"),
    }
}

#[test]
fn run_k_uses_seed_plus_k_at_every_angle() {
    let a = SweepArgs::try_parse_from(["sweep", "--theta", "10,80", "--runs", "3", "--seed", "40"])
        .unwrap();
    let cfg = SweepConfig::from_args(&a).unwrap();
    for (t, k) in [(0, 0), (0, 2), (1, 1)] {
        assert_eq!(cfg.spec(t, k).seed, 40 + k as u64);
    }
    assert_eq!(run_seed(40, 2), 42);
}

#[test]
fn theta_lists_on_the_command_line() {
    let parse = |s: &str| SweepArgs::try_parse_from(["sweep", "--theta", s]).map(|a| a.theta.0);
    assert_eq!(parse("0,30,90").unwrap(), vec![0.0, 30.0, 90.0]);
    assert_eq!(parse("80:90:5").unwrap(), vec![80.0, 85.0, 90.0]);
    assert_eq!(parse("0:10:4").unwrap(), vec![0.0, 4.0, 8.0]);
    assert!(parse("0:95:5").is_err() && parse("x").is_err() && parse("10:0:5").is_err());
}

#[test]
fn bad_flags_exit_2_with_a_message_and_no_panic() {
    for args in [
        &["sweep", "--theta", "0:100:10"][..],
        &["sweep", "--theta", "-1"],
        &["sweep", "--theta", "a,b"],
        &["sweep", "--theta", "0:90:0"],
        &["sweep", "--runs", "0"],
        &["sweep", "--particles", "0"],
        &["sweep", "--width", "0"],
        &["sweep", "--width", "31.5"],
        &["sweep", "--width", "nan"],
        &["sweep", "--threads", "0"],
        &["sweep", "--model", "dem"],
        &["sweep", "--seed", "18446744073709551615", "--runs", "2"],
        &["sweep", "--particles", "999999999999999"],
        &["bed", "--theta", "95"],
        &["bed", "--width", "1"],
        &["frobnicate"],
    ] {
        let out = bin(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.starts_with("error:"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn bed_writes_disks_and_contacts() {
    let p = tmp("bed40.csv");
    let out = bin(&[
        "bed",
        "--theta",
        "40",
        "--particles",
        "120",
        "--seed",
        "3",
        "--out",
        p.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let disks = std::fs::read_to_string(&p).unwrap();
    let mut l = disks.lines();
    assert_eq!(l.next(), Some("i,x,y,r,base,vx,vy,w,contacts"));
    let d: Vec<Vec<f64>> = l
        .map(|s| s.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(d.len(), 32 + 120);
    assert_eq!(d.iter().filter(|r| r[4] == 1.0).count(), 32);
    assert!(d.iter().all(|r| r[1] >= 0.0 && r[1] < 32.0 && r[3] == 0.5));
    // CA disks are at rest.
    assert!(d.iter().all(|r| r[5] == 0.0 && r[6] == 0.0 && r[7] == 0.0));
    let c = std::fs::read_to_string(tmp("bed40_contacts.csv")).unwrap();
    let mut l = c.lines();
    assert_eq!(
        l.next(),
        Some("i,j,nx,ny,theta_deg,normal_force,tangential_force,torque,force_bearing")
    );
    let mut n = 0;
    let mut q = vec![0.0; d.len()];
    for s in l {
        let v: Vec<f64> = s.split(',').map(|v| v.parse().unwrap()).collect();
        let (i, j) = (v[0] as usize, v[1] as usize);
        // Upper disk i rests on lower disk j; the normal is a unit vector at |theta| <= 90.
        assert!(i >= 32 && d[i][2] >= d[j][2] - 1e-12, "{s}");
        assert!(
            (v[2].hypot(v[3]) - 1.0).abs() < 1e-12 && v[4].abs() <= 90.0,
            "{s}"
        );
        // No forces in the CA model.
        assert_eq!(&v[5..], [0.0, 0.0, 0.0, 0.0], "{s}");
        q[i] += 1.0;
        q[j] += 1.0;
        n += 1;
    }
    // Every deposited disk touches at least one other (it came to rest on something).
    assert!(n >= 120, "{n} contacts");
    // The contact column counts the geometric contacts of every disk.
    assert!(d.iter().zip(&q).all(|(r, q)| r[8] == *q));
    // The VTK file has the same disks and contacts.
    let vtk = std::fs::read_to_string(p.with_extension("vtk")).unwrap();
    assert!(vtk.starts_with("# vtk DataFile Version 3.0\n"));
    assert!(vtk.contains(&format!("POINTS {} double\n", 32 + 120)));
    assert!(vtk.contains(&format!("LINES {n} {}\n", 3 * n)));
    // The printed state hash is the one the sweep reports for the same seed and angle.
    let stdout = String::from_utf8_lossy(&out.stdout);
    let sp = tmp("bed40_sweep.csv");
    let sw = bin(&[
        "sweep",
        "--theta",
        "40",
        "--runs",
        "1",
        "--particles",
        "120",
        "--seed",
        "3",
        "--csv",
        sp.to_str().unwrap(),
    ]);
    assert!(sw.status.success());
    let (h, r) = rows_without_wall(&sp);
    let hi = h
        .iter()
        .filter(|c| *c != "wall_s")
        .position(|c| c == "state_hash")
        .unwrap();
    assert!(
        stdout.contains(&format!("state_hash {}", r[0][hi])),
        "{stdout}"
    );
}
