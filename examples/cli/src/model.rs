// SPDX-License-Identifier: MIT OR Apache-2.0
//! Models the driver can run, and the row of results one run produces.
//!
//! Adding a model (the contact-dynamics `cd` and `ca-relax` will come this way):
//! 1. add a variant to [`Model`] (clap turns `CaRelax` into `--model ca-relax`) and its arm in
//!    [`Model::name`];
//! 2. list the columns only it reports in [`Model::extra_columns`] (for the CD models:
//!    `steps, sweeps_mean, residual_max, penetration_max, unconverged_steps, settle_cap_hits`);
//! 3. write one function `fn run_<model>(spec: &RunSpec) -> Result<Row, CliError>` that builds
//!    the bed, measures it with [`granbed::metrics::measure`], and puts its own figures into
//!    [`Row::extra`] in the order of step 2; call it from [`Model::run`].
//!
//! The CSV header and records, the summary table and the thread-independence tests then work
//! unchanged.

use crate::error::CliError;
use crate::heap::{HeapBed, kernel_err};
use granbed::BedDef;
use granbed::metrics::{self, Metrics, MetricsDef};
use std::time::Instant;

/// The deposition model of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Model {
    /// The critical-angle model (paper Sec. II.A, conventions.md): `granbed::BedMut::deposit`.
    Ca,
}

impl Model {
    /// The name written in the `model` column (the same as on the command line).
    pub fn name(self) -> &'static str {
        match self {
            Model::Ca => "ca",
        }
    }

    /// Columns only this model reports, appended after [`COMMON_COLUMNS`] and [`CA_COLUMNS`].
    pub fn extra_columns(self) -> &'static [&'static str] {
        match self {
            Model::Ca => &[],
        }
    }

    /// Runs one bed.
    pub fn run(self, spec: &RunSpec) -> Result<Row, CliError> {
        match self {
            Model::Ca => run_ca(spec),
        }
    }

    /// The CSV header of this model's rows.
    pub fn header(self) -> Vec<&'static str> {
        COMMON_COLUMNS
            .iter()
            .chain(CA_COLUMNS.iter())
            .chain(self.extra_columns())
            .copied()
            .collect()
    }
}

/// Everything that defines one run (one bed). `seed` is the kernel seed of this bed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSpec {
    /// The model.
    pub model: Model,
    /// Critical angle, degrees.
    pub theta_c: f64,
    /// Run index k within its angle (0-based).
    pub run: u32,
    /// The bed's seed (`BedDef::seed`).
    pub seed: u64,
    /// Width in diameters.
    pub width: f64,
    /// Disks deposited above the base.
    pub particles: usize,
}

impl RunSpec {
    /// The kernel definition of this run (every other field at its default).
    pub fn def(&self) -> BedDef {
        BedDef {
            width: self.width,
            theta_c_deg: self.theta_c,
            seed: self.seed,
            ..BedDef::default()
        }
    }
}

/// The required leading columns of every row, in this order (the CSV contract).
pub const COMMON_COLUMNS: [&str; 22] = [
    "model",
    "theta_c",
    "run",
    "seed",
    "width",
    "particles",
    "rho",
    "z",
    "a",
    "theta_f",
    "p0",
    "p1",
    "p2",
    "p3",
    "p4",
    "p5",
    "p6",
    "p7",
    "h_min",
    "h_mean",
    "h_max",
    "wall_s",
];

/// Columns every model reports after the common ones: bulk coordination, the density band,
/// contact count, the deposition counters and the state hash (hex) of the bed.
pub const CA_COLUMNS: [&str; 15] = [
    "z_bulk",
    "bulk_disks",
    "contacts",
    "band_valid",
    "band_y0",
    "band_y1",
    "stuck_first",
    "stuck_after_fall",
    "stuck_second",
    "local_min",
    "floor",
    "rolled",
    "fell_off",
    "event_cap",
    "state_hash",
];

/// The results of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// What was run.
    pub spec: RunSpec,
    /// The kernel's metrics of the final bed.
    pub metrics: Metrics,
    /// `BedRef::state_hash` of the final bed.
    pub state_hash: u64,
    /// Model-specific figures, in the order of [`Model::extra_columns`].
    pub extra: Vec<f64>,
    /// Wall-clock seconds of deposition plus measurement (the only non-deterministic field).
    pub wall_s: f64,
}

/// Floats in CSV: Rust's shortest representation that reads back to the same bits.
fn f(v: f64) -> String {
    format!("{v}")
}

impl Row {
    /// The CSV record, matching [`Model::header`] field by field.
    pub fn record(&self) -> Vec<String> {
        let s = &self.spec;
        let m = &self.metrics;
        let c = &m.counters;
        let mut r = vec![
            s.model.name().to_string(),
            f(s.theta_c),
            s.run.to_string(),
            s.seed.to_string(),
            f(s.width),
            s.particles.to_string(),
            f(m.rho),
            f(m.z),
            f(m.anisotropy),
            f(m.theta_f_deg),
        ];
        r.extend(m.p.iter().map(|&p| f(p)));
        r.extend([
            f(m.h_min),
            f(m.h_mean),
            f(m.h_max),
            format!("{:.6}", self.wall_s),
        ]);
        r.extend([
            f(m.z_bulk),
            m.bulk_disks.to_string(),
            m.contacts.to_string(),
            (m.band_valid as u8).to_string(),
            f(m.band_y0),
            f(m.band_y1),
        ]);
        r.extend(
            [
                c.stuck_first,
                c.stuck_after_fall,
                c.stuck_second,
                c.local_min,
                c.floor,
                c.rolled,
                c.fell_off,
                c.event_cap,
            ]
            .iter()
            .map(|v| v.to_string()),
        );
        r.push(format!("{:016x}", self.state_hash));
        r.extend(self.extra.iter().map(|&v| f(v)));
        r
    }
}

/// One critical-angle bed: deposit, measure (default metrics: contact tolerance 1e-6, standard
/// band), hash.
pub fn run_ca(spec: &RunSpec) -> Result<Row, CliError> {
    let t0 = Instant::now();
    let mut bed = HeapBed::new(&spec.def(), spec.particles)?;
    bed.deposit(spec.particles)?;
    let b = bed.bed();
    let metrics =
        metrics::measure(&b, &MetricsDef::default()).map_err(|e| kernel_err("metrics", e))?;
    let state_hash = b.state_hash();
    Ok(Row {
        spec: *spec,
        metrics,
        state_hash,
        extra: Vec::new(),
        wall_s: t0.elapsed().as_secs_f64(),
    })
}
