// SPDX-License-Identifier: MIT OR Apache-2.0
//! The contact-dynamics models of the `granbed` binary: `sweep --model cd` and
//! `--model ca-relax` on tiny beds (the CSV parses back with the CD columns, values finite and
//! consistent with the CA run of the same seed, the same bits whatever the thread count),
//! `bed --model cd|ca-relax` (CSV and VTK parse back, forces non-negative and carrying the
//! weight, the state hash is the sweep's), and bad CD flags (exit status 2, a message).

use granbed_cli::model::{CA_COLUMNS, CD_COLUMNS, COMMON_COLUMNS, Model, RELAX_COLUMNS};
use std::collections::HashMap;
use std::path::PathBuf;
use std::process::{Command, Output};

fn bin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_granbed"))
        .args(args)
        .output()
        .expect("run granbed")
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

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("granbed-cd-tests");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// The tiny configuration: width 8, 50 disks (about six layers, so the density band exists),
/// theta_c = 30 and 90, one run each, seed 3.
const TINY: [&str; 10] = [
    "--theta",
    "30,90",
    "--runs",
    "1",
    "--particles",
    "50",
    "--width",
    "8",
    "--seed",
    "3",
];

/// Runs a tiny sweep of `model`; returns the header and the rows as maps column -> text.
fn sweep(model: &str, extra: &[&str]) -> (Vec<String>, Vec<HashMap<String, String>>) {
    let p = tmp(&format!("sweep_{model}_{}.csv", extra.join("_")));
    let mut a = vec!["sweep", "--model", model, "--csv", p.to_str().unwrap()];
    a.extend_from_slice(&TINY);
    a.extend_from_slice(extra);
    let o = bin(&a);
    ok(&o);
    let mut r = csv::Reader::from_path(&p).unwrap();
    let h: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| {
            let x = x.unwrap();
            assert_eq!(x.len(), h.len(), "ragged row");
            h.iter().cloned().zip(x.iter().map(String::from)).collect()
        })
        .collect();
    (h, rows)
}

fn num(r: &HashMap<String, String>, c: &str) -> f64 {
    r[c].parse::<f64>()
        .unwrap_or_else(|e| panic!("column {c} = {:?}: {e}", r[c]))
}

/// Checks what both CD models must satisfy, returns nothing.
fn check_cd_rows(model: Model, h: &[String], rows: &[HashMap<String, String>]) {
    assert_eq!(h, Model::header(model).as_slice());
    assert_eq!(h[..22].join(","), COMMON_COLUMNS.join(","));
    assert_eq!(
        &h[22 + CA_COLUMNS.len()..22 + CA_COLUMNS.len() + 6],
        [
            "steps",
            "sweeps_mean",
            "residual_max",
            "penetration_max",
            "unconverged_steps",
            "settle_cap_hits"
        ]
    );
    assert!(h.contains(&"z_force".to_string()));
    assert_eq!(rows.len(), 2);
    for r in rows {
        assert_eq!(r["model"], model.name());
        // Every numeric column is finite (the hash is hex).
        for c in h
            .iter()
            .filter(|c| !["model", "state_hash"].contains(&c.as_str()))
        {
            assert!(num(r, c).is_finite(), "{c} = {}", r[c]);
        }
        let rho = num(r, "rho");
        assert!(rho > 0.2 && rho < 0.95, "rho {rho}");
        assert_eq!(num(r, "band_valid"), 1.0);
        // The bed settled: every deposited disk bears on at least one contact with a force,
        // and the force-bearing count is at least the deposited disks' supports.
        let zf = num(r, "z_force");
        assert!((1.0..7.0).contains(&zf), "z_force {zf}");
        assert!(num(r, "contacts_force") >= 20.0);
        assert!(num(r, "steps") >= 10.0);
        assert!(num(r, "sweeps_mean") >= 1.0);
        assert!(num(r, "penetration_max") >= 0.0 && num(r, "penetration_max") < 0.5);
        assert!(num(r, "residual_max") >= 0.0);
        assert!(num(r, "unconverged_steps") <= num(r, "steps"));
        assert!(num(r, "contacts_max") >= num(r, "contacts_force"));
        assert_eq!(r["state_hash"].len(), 16);
    }
    // Different angles give different beds.
    assert_ne!(rows[0]["state_hash"], rows[1]["state_hash"]);
}

#[test]
fn sweep_model_cd_writes_the_cd_columns() {
    let (h, rows) = sweep("cd", &["--threads", "2"]);
    check_cd_rows(Model::Cd, &h, &rows);
    assert_eq!(h.len(), 22 + CA_COLUMNS.len() + CD_COLUMNS.len());
    for r in &rows {
        // A CD deposition releases every disk: settle-cap hits are counted among them, and
        // no CA deposition took place (its counters are zero).
        assert!(num(r, "settle_cap_hits") <= 50.0);
        for c in ["stuck_first", "stuck_after_fall", "rolled", "event_cap"] {
            assert_eq!(num(r, c), 0.0, "{c}");
        }
    }
    // Same seed, same bits, whatever the thread count (wall_s aside).
    let (_, one) = sweep("cd", &["--threads", "1"]);
    for (a, b) in rows.iter().zip(&one) {
        let mut a = a.clone();
        let mut b = b.clone();
        a.remove("wall_s");
        b.remove("wall_s");
        assert_eq!(a, b);
    }
}

#[test]
fn sweep_model_ca_relax_starts_from_the_ca_bed_of_the_same_seed() {
    let (h, rows) = sweep("ca-relax", &[]);
    check_cd_rows(Model::CaRelax, &h, &rows);
    assert_eq!(
        h[h.len() - RELAX_COLUMNS.len()..].join(","),
        RELAX_COLUMNS.join(",")
    );
    let (_, ca) = sweep("ca", &[]);
    for (r, c) in rows.iter().zip(&ca) {
        // The relaxation starts from exactly the CA bed: its rho, its CA counters.
        assert_eq!(num(r, "rho_before"), num(c, "rho"));
        for k in [
            "stuck_first",
            "stuck_second",
            "local_min",
            "rolled",
            "fell_off",
        ] {
            assert_eq!(r[k], c[k], "{k}");
        }
        let drho = num(r, "drho");
        assert!((num(r, "rho") - num(r, "rho_before") - drho).abs() < 1e-12);
        assert!(num(r, "disp_max") >= num(r, "disp_mean") && num(r, "disp_mean") >= 0.0);
        assert!([0.0, 1.0].contains(&num(r, "settled")));
        assert_eq!(num(r, "settled") == 0.0, num(r, "settle_cap_hits") == 1.0);
        // The relaxation moves disks (the CA bed is not in equilibrium) unless it already is.
        if num(r, "disp_max") > 1e-3 {
            assert_ne!(r["state_hash"], c["state_hash"]);
        }
    }
}

/// A parsed legacy VTK file: points, lines, and the cell scalars `normal_force`.
struct Vtk {
    points: Vec<[f64; 2]>,
    lines: Vec<(usize, usize)>,
    normal_force: Vec<f64>,
    contacts: Vec<u32>,
}

fn parse_vtk(text: &str) -> Vtk {
    let l: Vec<&str> = text.lines().collect();
    assert_eq!(l[0], "# vtk DataFile Version 3.0");
    assert_eq!((l[2], l[3]), ("ASCII", "DATASET POLYDATA"));
    let find = |p: &str| l.iter().position(|x| x.starts_with(p)).unwrap();
    let at = find("POINTS ");
    let n: usize = l[at].split(' ').nth(1).unwrap().parse().unwrap();
    let points = l[at + 1..at + 1 + n]
        .iter()
        .map(|s| {
            let v: Vec<f64> = s.split(' ').map(|x| x.parse().unwrap()).collect();
            assert_eq!(v.len(), 3);
            [v[0], v[1]]
        })
        .collect();
    let at = find("LINES ");
    let m: usize = l[at].split(' ').nth(1).unwrap().parse().unwrap();
    let lines = l[at + 1..at + 1 + m]
        .iter()
        .map(|s| {
            let v: Vec<usize> = s.split(' ').map(|x| x.parse().unwrap()).collect();
            assert_eq!((v.len(), v[0]), (3, 2));
            (v[1], v[2])
        })
        .collect();
    let at = find("SCALARS normal_force");
    let normal_force = l[at + 2..at + 2 + m]
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
    let at = find("SCALARS contacts");
    let contacts = l[at + 2..at + 2 + n]
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
    Vtk {
        points,
        lines,
        normal_force,
        contacts,
    }
}

fn read_csv(p: &PathBuf) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut r = csv::Reader::from_path(p).unwrap();
    let h = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    (h, rows)
}

#[test]
fn bed_model_cd_and_ca_relax_write_forces_as_csv_and_vtk() {
    for model in ["cd", "ca-relax"] {
        let p = tmp(&format!("bed_{model}.csv"));
        let o = bin(&[
            "bed",
            "--model",
            model,
            "--theta",
            "30",
            "--particles",
            "40",
            "--width",
            "8",
            "--seed",
            "3",
            "--out",
            p.to_str().unwrap(),
        ]);
        ok(&o);
        let (h, disks) = read_csv(&p);
        assert_eq!(h.join(","), "i,x,y,r,base,vx,vy,w,contacts");
        assert_eq!(disks.len(), 8 + 40);
        assert_eq!(disks.iter().filter(|d| d[4] == 1.0).count(), 8);
        assert!(
            disks
                .iter()
                .all(|d| d[1] >= 0.0 && d[1] < 8.0 && d[3] == 0.5)
        );
        // Settled: every speed below the settle threshold (1e-2 v_max = 0.3 d/s).
        assert!(disks.iter().all(|d| d[5].hypot(d[6]) < 0.3), "{model}");
        let (h, contacts) = read_csv(&tmp(&format!("bed_{model}_contacts.csv")));
        assert_eq!(
            h.join(","),
            "i,j,nx,ny,theta_deg,normal_force,tangential_force,torque,force_bearing"
        );
        let mut total = 0.0;
        for c in &contacts {
            assert!(c[5] >= 0.0 && c[5].is_finite(), "{model}: N = {}", c[5]);
            assert!((c[2].hypot(c[3]) - 1.0).abs() < 1e-9);
            assert_eq!(c[8] == 1.0, c[5] > 1e-6);
            total += c[5];
        }
        // The base contacts hold the weight of the 40 deposited disks (disk weights; 5 % for
        // the settle threshold and the solver tolerance).
        assert!(total > 0.95 * 40.0, "{model}: total normal force {total}");
        // Contact counts are the force-bearing contacts.
        let mut q = vec![0u32; disks.len()];
        for c in contacts.iter().filter(|c| c[8] == 1.0) {
            q[c[0] as usize] += 1;
            q[c[1] as usize] += 1;
        }
        for (k, d) in disks.iter().enumerate() {
            assert_eq!(d[8] as u32, q[k], "{model}: disk {k}");
        }
        // The VTK file: the same disks, contacts and forces.
        let v = parse_vtk(&std::fs::read_to_string(p.with_extension("vtk")).unwrap());
        assert_eq!(v.points.len(), disks.len());
        for (a, d) in v.points.iter().zip(&disks) {
            assert_eq!((a[0], a[1]), (d[1], d[2]));
        }
        assert_eq!(v.lines.len(), contacts.len());
        for ((l, n), c) in v.lines.iter().zip(&v.normal_force).zip(&contacts) {
            assert_eq!(*l, (c[1] as usize, c[0] as usize));
            assert_eq!(*n, c[5]);
        }
        assert_eq!(v.contacts, q);
        // The printed state hash is the sweep's for the same seed and angle.
        let stdout = String::from_utf8_lossy(&o.stdout);
        let sp = tmp(&format!("bed_{model}_sweep.csv"));
        ok(&bin(&[
            "sweep",
            "--model",
            model,
            "--theta",
            "30",
            "--runs",
            "1",
            "--particles",
            "40",
            "--width",
            "8",
            "--seed",
            "3",
            "--csv",
            sp.to_str().unwrap(),
        ]));
        let mut r = csv::Reader::from_path(&sp).unwrap();
        let hi = r
            .headers()
            .unwrap()
            .iter()
            .position(|c| c == "state_hash")
            .unwrap();
        let hash = r.records().next().unwrap().unwrap()[hi].to_string();
        assert!(
            stdout.contains(&format!("state_hash {hash}")),
            "{model}: {stdout}"
        );
    }
}

#[test]
fn bad_cd_flags_exit_2_with_a_message_and_no_panic() {
    for args in [
        &["sweep", "--model", "cd", "--cd-tol", "0"][..],
        &["sweep", "--model", "cd", "--cd-tol", "1.5"],
        &["sweep", "--model", "cd", "--cd-tol", "nan"],
        &["sweep", "--model", "cd", "--cd-dt", "-0.003"],
        &["sweep", "--model", "cd", "--cd-dt", "inf"],
        &["sweep", "--model", "cd", "--cd-dt", "1"],
        &["sweep", "--model", "ca-relax", "--cd-vmax", "0"],
        &["sweep", "--model", "cd", "--cd-max-sweeps", "0"],
        &["sweep", "--model", "cd", "--cd-settle-max-steps", "0"],
        &["sweep", "--model", "cd", "--cd-krylov-growth", "0"],
        &["sweep", "--model", "cd", "--cd-stall", "-1"],
        &[
            "sweep",
            "--model",
            "ca-relax",
            "--cd-projection-sweeps",
            "0",
        ],
        &["sweep", "--model", "cd", "--cd-tol", "x"],
        &["sweep", "--cd-tol", "0"],
        &["bed", "--model", "cd", "--cd-vmax", "-1"],
        &["bed", "--model", "ca-relax", "--cd-dt", "0"],
        &["bed", "--model", "cd", "--width", "1"],
        &["bed", "--model", "md"],
    ] {
        let o = bin(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.starts_with("error:"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}
