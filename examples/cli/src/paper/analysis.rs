// SPDX-License-Identifier: MIT OR Apache-2.0
//! The study's data read back from the output folder and the quantities derived from it: per
//! model the runs, the per-angle means, the regime transitions; the picture beds.

use super::beds::{self, BedPicture, Method};
use super::config::{Experiment, StudyConfig};
use super::pictures;
use super::regimes;
use super::run::runs_path;
use super::stats::{self, Estimate, RunData, ThetaMean};
use super::store::read_rows;
use crate::error::CliError;
use crate::model::Model;
use std::path::Path;

/// What a model is called in figures and the report.
pub fn label(m: Model) -> &'static str {
    PAPER_MODELS
        .iter()
        .find(|(n, _)| *n == m.name())
        .map_or(m.name(), |(_, l)| *l)
}

/// Every model the paper compares, in its order (CA, CD, CA relaxed by CD), by name: the ones
/// this build does not have are reported as missing.
pub const PAPER_MODELS: [(&str, &str); 3] =
    [("ca", "CA"), ("cd", "CD"), ("ca-relax", "CA relaxed by CD")];

/// The model of this build with `name`, if it has one.
pub fn model_named(name: &str) -> Option<Model> {
    <Model as clap::ValueEnum>::value_variants()
        .iter()
        .copied()
        .find(|m| m.name() == name)
}

/// The note put on a figure or report line that needs a model this build lacks.
pub const CD_MISSING: &str = "CD not available in this build";

/// One model's sweep, analysed.
#[derive(Clone, Debug)]
pub struct MethodData {
    /// The sweep.
    pub exp: Experiment,
    /// Runs by angle (ascending), each sorted by run.
    pub groups: Vec<Vec<RunData>>,
    /// Means per angle.
    pub means: Vec<ThetaMean>,
    /// The three regime transitions (a)/(b), (b)/(c), (c)/(d).
    pub transitions: [Estimate; 3],
}

impl MethodData {
    /// The model.
    pub fn model(&self) -> Model {
        self.exp.model
    }

    /// The per-angle mean at theta_c (exact match).
    pub fn at(&self, theta_c: f64) -> Option<&ThetaMean> {
        self.means.iter().find(|m| m.theta_c == theta_c)
    }

    /// The per-angle mean with theta_c nearest `t`.
    pub fn nearest_theta(&self, t: f64) -> Option<&ThetaMean> {
        self.means
            .iter()
            .min_by(|a, b| (a.theta_c - t).abs().total_cmp(&(b.theta_c - t).abs()))
    }

    /// The per-angle mean whose mean rho is nearest `rho`.
    pub fn nearest_rho(&self, rho: f64) -> Option<&ThetaMean> {
        self.means
            .iter()
            .filter(|m| m.rho.mean.is_finite())
            .min_by(|a, b| {
                (a.rho.mean - rho)
                    .abs()
                    .total_cmp(&(b.rho.mean - rho).abs())
            })
    }

    /// What this sweep is called in figures and the report: the model's label, and its disk
    /// count when the study's sweeps are not all of one size.
    pub fn label(&self, mixed_sizes: bool) -> String {
        if mixed_sizes || !self.exp.is_main() {
            format!("{} ({} disks)", label(self.model()), self.exp.particles)
        } else {
            label(self.model()).to_string()
        }
    }

    /// The transition densities as options.
    pub fn transition_values(&self) -> [Option<f64>; 3] {
        std::array::from_fn(|i| self.transitions[i].value)
    }
}

/// Everything the figures and the report are made from.
#[derive(Clone, Debug)]
pub struct Analysis {
    /// The study.
    pub cfg: StudyConfig,
    /// One entry per model of the study, in study order (CA first).
    pub methods: Vec<MethodData>,
    /// The Fig. 5 beds: CA, CA relaxed by CD, CD.
    pub fig5: Vec<BedPicture>,
    /// The Fig. 9 bed: method used and its contact-direction histograms.
    pub fig9: (Method, beds::AngleHistogram),
    /// Wall seconds of the Fig. 9 bed.
    pub fig9_wall_s: f64,
}

impl Analysis {
    /// The analysed main sweep of `model`, if the study has it.
    pub fn method(&self, model: Model) -> Option<&MethodData> {
        self.methods
            .iter()
            .find(|m| m.model() == model && m.exp.is_main())
    }

    /// The CA sweep of the same beds as `d` (same disk count and angles; CA relaxed by CD
    /// starts from exactly these beds): the size-matched companion, or the main CA sweep.
    pub fn ca_for(&self, d: &MethodData) -> Option<&MethodData> {
        self.methods
            .iter()
            .filter(|m| m.model() == Model::Ca)
            .find(|m| m.exp.particles == d.exp.particles && m.exp.width == d.exp.width)
            .or_else(|| self.method(Model::Ca))
    }

    /// Whether the sweeps are not all of one disk count.
    pub fn mixed_sizes(&self) -> bool {
        self.methods
            .windows(2)
            .any(|w| w[0].exp.particles != w[1].exp.particles)
    }

    /// The label of a sweep in this study.
    pub fn label_of(&self, d: &MethodData) -> String {
        d.label(self.mixed_sizes())
    }

    /// The analysed sweep of the model named `name` (`ca`, `cd`, `ca-relax`), if this build
    /// and study have it.
    pub fn named(&self, name: &str) -> Option<&MethodData> {
        model_named(name).and_then(|m| self.method(m))
    }

    /// The Fig. 5 bed of the model named `name`.
    pub fn fig5_named(&self, name: &str) -> Option<&BedPicture> {
        self.fig5.iter().find(|p| p.method.name() == name)
    }
}

/// Reads the runs of every experiment and the stored picture beds from `out` and derives
/// everything.
pub fn analyse(cfg: &StudyConfig, out: &Path) -> Result<Analysis, CliError> {
    let mut methods = Vec::new();
    for e in &cfg.experiments {
        let rows = read_rows(&runs_path(out, &e.tag))?;
        let data: Vec<RunData> = rows
            .iter()
            .map(|r| RunData::from_record(e.model, r))
            .collect();
        let groups = stats::by_theta(&data);
        let means = stats::means(&groups);
        let transitions = regimes::estimate(&groups, cfg.bootstrap, cfg.bootstrap_seed);
        methods.push(MethodData {
            exp: e.clone(),
            groups,
            means,
            transitions,
        });
    }
    // The picture beds: the CA bed of Fig. 5 (a) is rebuilt (milliseconds), the CD ones are
    // restored from the snapshots the study's workers stored (`pictures`).
    let m9 = Method::Cd; // Fig. 9 is a CD bed in the paper.
    let mut fig5 = vec![beds::build(Method::Ca, &cfg.fig5)?];
    let mut fig9 = None;
    for job in pictures::jobs(cfg) {
        if job.name.starts_with("fig09") {
            fig9 = Some(pictures::load_histogram(&job, out, cfg.polar_bins)?);
        } else {
            fig5.push(pictures::load(&job, out)?);
        }
    }
    let (h9, fig9_wall_s) = fig9.ok_or_else(|| CliError::runtime("the study has no Fig. 9 bed"))?;
    Ok(Analysis {
        cfg: cfg.clone(),
        methods,
        fig5,
        fig9: (m9, h9),
        fig9_wall_s,
    })
}
