// SPDX-License-Identifier: MIT OR Apache-2.0
//! What the study runs: one [`Experiment`] (a theta_c sweep) per [`Model`], the beds of the
//! pictures (Fig. 5 and Fig. 9), and the analysis options.
//!
//! Three sizes ([`Size`]): the built-in default (about ten minutes on a 2-core machine), the
//! paper's full size (`--full`), and a tiny one for the tests (`--tiny`). Every model of the
//! build has its sizes in [`experiment`]: a new `Model` variant does not compile until it is
//! given them here.

use crate::model::{Model, RunSpec};
use crate::sweep::run_seed;

/// The size of the study.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Size {
    /// A few angles, two runs, small beds: seconds; for the tests.
    Tiny,
    /// The built-in default (about ten minutes on two cores).
    Default,
    /// The paper's size: CA 0..90 in 1 degree steps, 30 runs of 1000 disks; CD 40 angles, 10 runs.
    Full,
}

impl Size {
    /// The name written into the report.
    pub fn name(self) -> &'static str {
        match self {
            Size::Tiny => "tiny",
            Size::Default => "default",
            Size::Full => "full",
        }
    }
}

/// One theta_c sweep of one model: `runs` beds at every angle.
#[derive(Clone, Debug, PartialEq)]
pub struct Experiment {
    /// Name of the experiment's files (`runs_<tag>.csv`, `means_<tag>.csv`): the model's name
    /// for its main sweep, `ca-n<disks>` for a CA sweep matching another model's size.
    pub tag: String,
    /// The model of every bed.
    pub model: Model,
    /// Critical angles, degrees, ascending.
    pub thetas: Vec<f64>,
    /// Beds per angle.
    pub runs: u32,
    /// Disks deposited per bed.
    pub particles: usize,
    /// Bed width in diameters (the paper: 32 base disks).
    pub width: f64,
    /// Base seed: run k uses `seed + k` at every angle (the rule of `granbed sweep`).
    pub seed: u64,
}

impl Experiment {
    /// Every bed of the sweep, sorted by angle and then by run.
    pub fn jobs(&self) -> Vec<RunSpec> {
        self.thetas
            .iter()
            .flat_map(|&t| {
                (0..self.runs).map(move |k| RunSpec {
                    model: self.model,
                    theta_c: t,
                    run: k,
                    seed: run_seed(self.seed, k),
                    width: self.width,
                    particles: self.particles,
                    cd: granbed::cd::CdDef::default(),
                })
            })
            .collect()
    }

    /// Whether this is the model's main sweep (not a size-matched companion).
    pub fn is_main(&self) -> bool {
        self.tag == self.model.name()
    }
}

/// One bed to draw or to histogram.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PictureSpec {
    /// Critical angle, degrees.
    pub theta_c: f64,
    /// Disks deposited.
    pub particles: usize,
    /// Width in diameters.
    pub width: f64,
    /// Seed of the bed (the same drop sequence for every model).
    pub seed: u64,
}

impl PictureSpec {
    /// The kernel definition of this bed (every other field at its default).
    pub fn def(&self) -> granbed::BedDef {
        granbed::BedDef {
            width: self.width,
            theta_c_deg: self.theta_c,
            seed: self.seed,
            ..granbed::BedDef::default()
        }
    }

    /// The run of `model` that builds this bed.
    pub fn spec(&self, model: Model) -> RunSpec {
        RunSpec {
            model,
            theta_c: self.theta_c,
            run: 0,
            seed: self.seed,
            width: self.width,
            particles: self.particles,
            cd: granbed::cd::CdDef::default(),
        }
    }
}

/// The whole study.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyConfig {
    /// Which size this is.
    pub size: Size,
    /// One sweep per model of the build, CA first.
    pub experiments: Vec<Experiment>,
    /// Fig. 5: the bed drawn by every model (paper: theta_c = 40, 500 disks).
    pub fig5: PictureSpec,
    /// Fig. 9: the bed whose contact-angle distribution is drawn (paper: a CD bed at theta_c = 0).
    pub fig9: PictureSpec,
    /// Bins of the Fig. 9 histogram over (-90, 90].
    pub polar_bins: usize,
    /// Bootstrap resamples for the uncertainties of derived quantities.
    pub bootstrap: u32,
    /// Seed of the bootstrap resampling.
    pub bootstrap_seed: u64,
    /// PNG pixels per SVG pixel.
    pub png_scale: f32,
}

/// Width of the tiny study's beds (60 disks on 10 base disks: a few layers, a density band).
pub const TINY_WIDTH: f64 = 10.0;

/// Disks of the Fig. 9 CD bed (theta_c = 0) in the default study; the paper's 1000 with
/// `--full`. A CD deposition at theta_c = 0 costs about N^2.5 (docs/paper.md, "Wall time":
/// 250 disks took 210 s of wall on a loaded machine).
pub const FIG9_DEFAULT_DISKS: usize = 200;

/// Disks of the Fig. 5 beds (theta_c = 40, CA, CA relaxed by CD, CD) in the default study; the
/// paper's 500 with `--full`. The CD deposition of this bed is the longest job of the default
/// study (250 disks: 129 s of CPU; 500 disks: 1588 s of wall, docs/paper.md, "Wall time").
pub const FIG5_DEFAULT_DISKS: usize = 250;

/// Disks of the Fig. 5 beds with `--full` (the paper's).
pub const FIG5_FULL_DISKS: usize = 500;

/// Disks of the Fig. 9 bed with `--full` (the paper's CD beds).
pub const FIG9_FULL_DISKS: usize = 1000;

/// The angles `0, step, 2 step, ..., 90`.
pub fn grid(step: f64) -> Vec<f64> {
    let n = (90.0 / step).round() as usize;
    (0..=n).map(|i| (i as f64 * step).min(90.0)).collect()
}

/// `n` angles evenly spread over [0, 90], both ends included, rounded to 1e-9 degree.
pub fn spread(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| ((90.0 * i as f64 / (n - 1) as f64) * 1e9).round() / 1e9)
        .collect()
}

/// The sizes (angles, runs per angle, disks per bed) of the sweep of the model named `name`
/// (`ca`, `cd`, `ca-relax`: `Model::name`) at `size`; `None` for a model the study does not
/// run. Keyed by name, so the CD models plug in as soon as the CLI has them.
///
/// CD sizes: the paper's (40 angles, 10 runs of 1000 disks) with `--full`; the default
/// ([`CD_DEFAULT_ANGLE_STEP`], [`CD_DEFAULT_RUNS`], [`CD_DEFAULT_DISKS`], on
/// [`CD_DEFAULT_WIDTH`]) is sized for the ten minutes on two cores with the solver of this
/// build: one CD deposition of 150 disks on width 32 costs 1.6 s (theta_c = 90) to 30 s
/// (theta_c = 10) of CPU, 13 s on average over the 10 angles, a relaxation of the 150-disk CA
/// bed up to 28 s, and width 16 up to 5 times more at the loose angles (docs/paper.md,
/// "Wall time"). Raise the constants when the solver gets faster.
pub fn sizes(name: &str, size: Size) -> Option<(Vec<f64>, u32, usize)> {
    match (name, size) {
        ("ca", Size::Tiny) => Some((vec![0.0, 45.0, 90.0], 2, 60)),
        ("ca", Size::Default | Size::Full) => Some((grid(1.0), 30, 1000)),
        ("cd" | "ca-relax", Size::Tiny) => Some((vec![0.0, 45.0, 90.0], 2, CD_TINY_DISKS)),
        ("cd" | "ca-relax", Size::Default) => Some((
            grid(CD_DEFAULT_ANGLE_STEP),
            CD_DEFAULT_RUNS,
            CD_DEFAULT_DISKS,
        )),
        ("cd" | "ca-relax", Size::Full) => Some((spread(40), 10, 1000)),
        _ => None,
    }
}

/// Disks per bed of the tiny CD sweeps (the tests; a CD bed of 60 disks at theta_c = 0 costs
/// seconds, of 40 a fraction of one).
pub const CD_TINY_DISKS: usize = 40;

/// Disks per bed of the default CD sweeps (the CD cost grows about as N^3, docs/paper.md).
pub const CD_DEFAULT_DISKS: usize = 150;

/// Runs per angle of the default CD sweeps.
pub const CD_DEFAULT_RUNS: u32 = 2;

/// Width of the default CD sweeps' beds, diameters. Not the paper's 32: 150 disks on 32 base
/// disks are under five disks per column, and at the loose angles (theta_c >= 40) the top
/// envelope dips so deep that the density band [d, h_min - d] is empty (rho undefined) in
/// most runs; on 16 base disks the same 150 disks stand about twice as high. The size-matched
/// CA sweep (`ca-n150`) has the same width, so each CD model is compared with CA beds of its
/// own size and width.
pub const CD_DEFAULT_WIDTH: f64 = 16.0;

/// Angle step of the default CD sweeps, degrees (0, 10, ..., 90: 10 angles).
pub const CD_DEFAULT_ANGLE_STEP: f64 = 10.0;

/// The sweep of `model` at `size`, with base seed `seed`; `None` if the model is not part of
/// the study.
pub fn experiment(model: Model, size: Size, seed: u64) -> Option<Experiment> {
    let (thetas, runs, particles) = sizes(model.name(), size)?;
    Some(Experiment {
        tag: model.name().to_string(),
        model,
        thetas,
        runs,
        particles,
        width: match size {
            Size::Tiny => TINY_WIDTH,
            Size::Default if model.is_cd() => CD_DEFAULT_WIDTH,
            _ => 32.0,
        },
        seed,
    })
}

impl StudyConfig {
    /// The study of the given size for every model of this build, base seed `seed`.
    pub fn new(size: Size, seed: u64) -> StudyConfig {
        let mut experiments: Vec<Experiment> = <Model as clap::ValueEnum>::value_variants()
            .iter()
            .filter_map(|&m| experiment(m, size, seed))
            .collect();
        // A CA sweep at the size of every other model whose beds differ from the main CA
        // sweep's, so that each model is compared with CA beds of its own size.
        let main_ca = experiments.iter().find(|e| e.model == Model::Ca).cloned();
        if let Some(ca) = main_ca {
            let mut extra: Vec<Experiment> = Vec::new();
            for e in experiments.iter().filter(|e| e.model != Model::Ca) {
                let same = e.particles == ca.particles
                    && e.width == ca.width
                    && e.thetas == ca.thetas
                    && e.runs <= ca.runs;
                let tag = format!("ca-n{}", e.particles);
                if !same && !extra.iter().any(|x| x.tag == tag) {
                    extra.push(Experiment {
                        tag,
                        model: Model::Ca,
                        ..e.clone()
                    });
                }
            }
            experiments.extend(extra);
        }
        let (fig5, fig9) = match size {
            Size::Tiny => (
                PictureSpec {
                    theta_c: 40.0,
                    particles: 60,
                    width: TINY_WIDTH,
                    seed,
                },
                PictureSpec {
                    theta_c: 0.0,
                    particles: 60,
                    width: TINY_WIDTH,
                    seed,
                },
            ),
            Size::Default | Size::Full => (
                PictureSpec {
                    theta_c: 40.0,
                    particles: if size == Size::Full {
                        FIG5_FULL_DISKS
                    } else {
                        FIG5_DEFAULT_DISKS
                    },
                    width: 32.0,
                    seed,
                },
                PictureSpec {
                    theta_c: 0.0,
                    particles: if size == Size::Full {
                        FIG9_FULL_DISKS
                    } else {
                        FIG9_DEFAULT_DISKS
                    },
                    width: 32.0,
                    seed,
                },
            ),
        };
        StudyConfig {
            size,
            experiments,
            fig5,
            fig9,
            polar_bins: 36,
            bootstrap: match size {
                Size::Tiny => 50,
                _ => 400,
            },
            bootstrap_seed: 20_020_731,
            png_scale: match size {
                Size::Tiny => 0.5,
                _ => 1.5,
            },
        }
    }

    /// The main sweep of `model`, if the study has one.
    pub fn experiment(&self, model: Model) -> Option<&Experiment> {
        self.experiments
            .iter()
            .find(|e| e.model == model && e.is_main())
    }

    /// Every model with a main sweep in this study.
    pub fn models(&self) -> Vec<Model> {
        self.experiments
            .iter()
            .filter(|e| e.is_main())
            .map(|e| e.model)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids() {
        let g = grid(1.0);
        assert_eq!(g.len(), 91);
        assert_eq!((g[0], g[90]), (0.0, 90.0));
        assert_eq!(grid(5.0).len(), 19);
        let s = spread(40);
        assert_eq!(s.len(), 40);
        assert_eq!((s[0], s[39]), (0.0, 90.0));
        assert!(s.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn cd_sizes_are_the_papers_with_full() {
        let (t, runs, n) = sizes("cd", Size::Full).unwrap();
        assert_eq!((t.len(), runs, n), (40, 10, 1000));
        assert_eq!(sizes("ca-relax", Size::Full), sizes("cd", Size::Full));
        let (t, runs, n) = sizes("cd", Size::Default).unwrap();
        assert_eq!((t.len(), runs, n), (10, CD_DEFAULT_RUNS, CD_DEFAULT_DISKS));
        assert_eq!(sizes("other", Size::Full), None);
    }

    #[test]
    fn default_cd_sweeps_and_their_ca_companion() {
        let c = StudyConfig::new(Size::Default, 1);
        let tags: Vec<&str> = c.experiments.iter().map(|e| e.tag.as_str()).collect();
        assert_eq!(tags, ["ca", "cd", "ca-relax", "ca-n150"]);
        for e in &c.experiments[1..] {
            assert_eq!(
                (e.thetas.len(), e.runs, e.particles, e.width),
                (10, CD_DEFAULT_RUNS, CD_DEFAULT_DISKS, CD_DEFAULT_WIDTH)
            );
        }
        assert_eq!(c.experiments[0].width, 32.0);
        // --full: every sweep on the paper's 32 base disks, no companion needed.
        let f = StudyConfig::new(Size::Full, 1);
        assert!(f.experiments.iter().all(|e| e.width == 32.0));
    }

    #[test]
    fn full_ca_is_the_papers_sweep() {
        let e = experiment(Model::Ca, Size::Full, 1).unwrap();
        assert_eq!(
            (e.thetas.len(), e.runs, e.particles, e.width),
            (91, 30, 1000, 32.0)
        );
        let jobs = e.jobs();
        assert_eq!(jobs.len(), 91 * 30);
        assert_eq!((jobs[31].theta_c, jobs[31].run, jobs[31].seed), (1.0, 1, 2));
    }
}
