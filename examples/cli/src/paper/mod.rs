// SPDX-License-Identifier: MIT OR Apache-2.0
//! `granbed paper`: the paper's study end to end — every sweep, the per-angle means, the
//! regime transitions, the figures (SVG and PNG), the Fig. 5 beds as VTK, and `REPORT.md`
//! (paper against granbed). See `docs/paper.md`.
//!
//! - [`config`]: what is run (default, `--full`, `--tiny`);
//! - [`run`], [`store`] and [`pictures`]: the runs and the CD picture beds on every core, rows
//!   appended to CSV as they finish, beds stored as snapshots, `--resume`;
//! - [`stats`], [`regimes`], [`analysis`]: means, bootstrap, transitions;
//! - [`figures`], [`plot`], [`png`], [`beds`]: the figures;
//! - [`report`]: the report, `REPORT.md`.

pub mod analysis;
pub mod beds;
pub mod config;
pub mod figures;
pub mod pictures;
pub mod plot;
pub mod png;
pub mod regimes;
pub mod report;
pub mod run;
pub mod stats;
pub mod store;

use crate::error::CliError;
use crate::sweep::progress_bar;
use clap::Parser;
use config::{Size, StudyConfig};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Flags of `granbed paper`.
#[derive(Parser, Clone, Debug, PartialEq)]
#[command(about = "Reproduce the paper's study: sweeps, figures (SVG, PNG), VTK beds, REPORT.md")]
pub struct PaperArgs {
    /// The paper's full size (CA: 91 angles x 30 runs x 1000 disks; CD: 40 angles x 10 runs).
    #[arg(long, conflicts_with = "tiny")]
    pub full: bool,
    /// A tiny study (3 angles x 2 runs x 60 disks), for tests.
    #[arg(long, hide = true)]
    pub tiny: bool,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "results")]
    pub out: PathBuf,
    /// Continue the study in --out: skip the runs already there, redo a cut last row.
    #[arg(long)]
    pub resume: bool,
    /// Worker threads (default: every core). Results do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Run the beds only: no analysis, figures or report (for tests of the run store).
    #[arg(long, hide = true)]
    pub runs_only: bool,
    /// Base seed: run k uses seed + k at every angle; the picture beds use this seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

impl PaperArgs {
    /// The study these flags ask for.
    pub fn config(&self) -> StudyConfig {
        let size = if self.full {
            Size::Full
        } else if self.tiny {
            Size::Tiny
        } else {
            Size::Default
        };
        StudyConfig::new(size, self.seed)
    }
}

/// What a whole study wrote.
#[derive(Clone, Debug, Default)]
pub struct Outcome {
    /// The runs.
    pub runs: run::RunReport,
    /// Every file written by the analysis.
    pub files: Vec<PathBuf>,
    /// Wall seconds of the analysis (figures, report; the CD picture beds are restored from
    /// their snapshots, built by the runs).
    pub analysis_s: f64,
}

fn write_csv(path: &Path, header: &[String], rows: &[Vec<String>]) -> Result<PathBuf, CliError> {
    let err = |e: csv::Error| CliError::runtime(format!("{}: {e}", path.display()));
    let mut w = csv::Writer::from_path(path).map_err(err)?;
    w.write_record(header).map_err(err)?;
    for r in rows {
        w.write_record(r).map_err(err)?;
    }
    w.flush()
        .map_err(|e| CliError::runtime(format!("{}: {e}", path.display())))?;
    Ok(path.to_path_buf())
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// Writes every derived file (means, regimes, histograms, VTK beds, figures, report).
pub fn write_outputs(
    a: &analysis::Analysis,
    out: &Path,
    wall: &str,
) -> Result<Vec<PathBuf>, CliError> {
    let mut files = Vec::new();
    for d in &a.methods {
        let p = out.join(format!("means_{}.csv", d.exp.tag));
        let f = std::fs::File::create(&p)
            .map_err(|e| CliError::runtime(format!("{}: {e}", p.display())))?;
        stats::write_means(std::io::BufWriter::new(f), &d.exp.tag, d.model(), &d.means)?;
        files.push(p);
    }
    let rows: Vec<Vec<String>> = a.methods.iter().flat_map(report::regime_rows).collect();
    files.push(write_csv(
        &out.join("regimes.csv"),
        &strings(&[
            "sweep",
            "model",
            "particles",
            "transition",
            "paper_rho",
            "rho",
            "rho_sd",
            "found",
            "resamples",
        ]),
        &rows,
    )?);
    let (m9, h9) = &a.fig9;
    let bins = h9.geometric.len();
    let w = 180.0 / bins as f64;
    let dens = |c: u64, n: u64| c as f64 / (n as f64).max(1.0) / w.to_radians();
    let rows: Vec<Vec<String>> = (0..bins)
        .map(|b| {
            let g = h9.geometric[b];
            let f = h9.force.get(b).copied().unwrap_or(0);
            vec![
                m9.name().to_string(),
                format!("{}", -90.0 + b as f64 * w),
                format!("{}", -90.0 + (b + 1) as f64 * w),
                g.to_string(),
                format!("{}", dens(g, h9.geometric_n)),
                f.to_string(),
                format!("{}", dens(f, h9.force_n)),
            ]
        })
        .collect();
    files.push(write_csv(
        &out.join("fig09_histogram.csv"),
        &strings(&[
            "model",
            "theta_lo",
            "theta_hi",
            "count",
            "density_per_rad",
            "force_bearing_count",
            "force_bearing_density_per_rad",
        ]),
        &rows,
    )?);
    let mut rows = Vec::new();
    for t in figures::FIG15_RHO {
        for d in &a.methods {
            if let Some(m) = d.nearest_rho(t) {
                let mut r = vec![
                    format!("{t}"),
                    d.exp.tag.clone(),
                    d.model().name().to_string(),
                    d.exp.particles.to_string(),
                    format!("{}", m.theta_c),
                    format!("{}", m.rho.mean),
                    format!("{}", m.rho.se),
                ];
                for q in 0..8 {
                    r.push(format!("{}", m.p[q].mean));
                    r.push(format!("{}", m.p[q].se));
                }
                rows.push(r);
            }
        }
    }
    let mut h = strings(&[
        "target_rho",
        "sweep",
        "model",
        "particles",
        "theta_c",
        "rho",
        "rho_se",
    ]);
    for q in 0..8 {
        h.push(format!("p{q}"));
        h.push(format!("p{q}_se"));
    }
    files.push(write_csv(&out.join("fig15_connectivity.csv"), &h, &rows)?);
    for p in &a.fig5 {
        let letter = match p.method {
            beds::Method::Ca => 'a',
            beds::Method::CaRelax => 'b',
            beds::Method::Cd => 'c',
        };
        let path = out.join(format!("fig05{letter}_{}.vtk", p.method.name()));
        let f = std::fs::File::create(&path)
            .map_err(|e| CliError::runtime(format!("{}: {e}", path.display())))?;
        crate::vtk::write_vtk(
            std::io::BufWriter::new(f),
            p,
            &format!(
                "granbed {} bed theta_c {} particles {} width {} seed {}",
                p.method.name(),
                p.spec.theta_c,
                p.spec.particles,
                p.spec.width,
                p.spec.seed
            ),
        )
        .map_err(|e| CliError::runtime(format!("{}: {e}", path.display())))?;
        files.push(path);
    }
    files.extend(figures::all(a, out)?);
    let rp = out.join("REPORT.md");
    std::fs::write(&rp, report::report(a, wall))
        .map_err(|e| CliError::runtime(format!("{}: {e}", rp.display())))?;
    files.push(rp);
    Ok(files)
}

/// Runs the study `cfg` into `out` (missing runs only with `resume`), then writes every
/// derived file. `pb` shows the progress of the runs.
pub fn run_paper(
    cfg: &StudyConfig,
    out: &Path,
    resume: bool,
    threads: Option<usize>,
    pb: &indicatif::ProgressBar,
) -> Result<Outcome, CliError> {
    let runs = run::run_study(cfg, out, resume, threads, pb)?;
    pb.finish_and_clear();
    let t0 = std::time::Instant::now();
    let a = analysis::analyse(cfg, out)?;
    let per_run: Vec<String> = a
        .methods
        .iter()
        .map(|d| {
            let s = crate::sweep::Stat::of(d.means.iter().map(|m| m.wall_s.mean));
            format!(
                "{}: {:.4} s per bed (mean over angles of the per-angle mean wall_s, one core)",
                analysis::label(d.model()),
                s.mean
            )
        })
        .collect();
    let pics: Vec<String> = a
        .fig5
        .iter()
        .map(|p| format!("Fig. 5 {} {:.1} s", p.method.label(), p.wall_s))
        .chain(std::iter::once(format!(
            "Fig. 9 {} bed {:.1} s",
            a.fig9.0.label(),
            a.fig9_wall_s
        )))
        .collect();
    let wall = format!(
        "This invocation ran {} of {} sweep beds and built {} of {} picture beds in {:.1} s on {} \
         threads ({} sweep beds and {} picture beds were already done). {}. Picture beds (built \
         on the same workers as the sweep beds, the picture beds first, one core each; wall \
         seconds of the build that made them): {}.",
        runs.ran,
        runs.planned,
        runs.pictures_built.len(),
        runs.pictures_built.len() + runs.pictures_reused.len(),
        runs.wall_s,
        runs.threads,
        runs.skipped,
        runs.pictures_reused.len(),
        per_run.join("; "),
        pics.join(", ")
    );
    let files = write_outputs(&a, out, &wall)?;
    Ok(Outcome {
        runs,
        files,
        analysis_s: t0.elapsed().as_secs_f64(),
    })
}

/// "picture beds: N built (names), M reused (names)".
fn pictures_line(r: &run::RunReport) -> String {
    let names = |v: &[String]| {
        if v.is_empty() {
            String::new()
        } else {
            format!(" ({})", v.join(", "))
        }
    };
    format!(
        "picture beds: {} built{}, {} reused{}",
        r.pictures_built.len(),
        names(&r.pictures_built),
        r.pictures_reused.len(),
        names(&r.pictures_reused)
    )
}

/// The whole `paper` command.
pub fn paper(a: &PaperArgs) -> Result<(), CliError> {
    let cfg = a.config();
    let pb = progress_bar(1000, "paper");
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{msg} [{elapsed_precise}] {wide_bar} {percent}% of the work (eta {eta})",
    ) {
        pb.set_style(style);
    }
    let threads = a.threads.map(|t| t as usize);
    if a.runs_only {
        let r = run::run_study(&cfg, &a.out, a.resume, threads, &pb)?;
        pb.finish_and_clear();
        println!(
            "granbed paper ({}): {} beds run in {:.1} s, {} skipped (already in {}); {}",
            cfg.size.name(),
            r.ran,
            r.wall_s,
            r.skipped,
            a.out.display(),
            pictures_line(&r)
        );
        for (p, b) in &r.dropped {
            println!("  dropped a cut last row ({b} bytes) of {}", p.display());
        }
        return Ok(());
    }
    let o = run_paper(&cfg, &a.out, a.resume, threads, &pb)?;
    let mut so = std::io::stdout().lock();
    let _ = writeln!(
        so,
        "granbed paper ({}): {} beds run in {:.1} s, {} skipped (already in {}); {}; analysis {:.1} s",
        cfg.size.name(),
        o.runs.ran,
        o.runs.wall_s,
        o.runs.skipped,
        a.out.display(),
        pictures_line(&o.runs),
        o.analysis_s
    );
    for (p, b) in &o.runs.dropped {
        let _ = writeln!(
            so,
            "  dropped a cut last row ({b} bytes) of {}",
            p.display()
        );
    }
    if png::font_family().is_none() {
        let _ = writeln!(
            so,
            "  warning: no font found; the PNGs have no text (the SVGs do)"
        );
    }
    let _ = writeln!(
        so,
        "  {} files; see {}",
        o.files.len(),
        a.out.join("REPORT.md").display()
    );
    Ok(())
}
