// SPDX-License-Identifier: MIT OR Apache-2.0
//! Models the driver can run, and the row of results one run produces.
//!
//! Three models: the critical-angle model `ca`, the contact-dynamics deposition `cd` of the
//! same drop sequence, and `ca-relax` (a CA bed relaxed by contact dynamics); see
//! [`crate::cd`] and docs/cd.md.
//!
//! Metrics of a CD bed are those of a CA bed (`granbed::metrics::measure`, default options:
//! contacts counted geometrically with the same relative tolerance 1e-6), so `z`, `a`,
//! `theta_f` and `p0..p7` of the models compare directly; the CD models add `z_force`, the
//! coordination over force-bearing contacts (normal force above
//! [`crate::cd::FORCE_BEARING`] = 1e-6 mean disk weights), which is what the paper's CD
//! figures count. For a CD bed the `state_hash` column is the CD state hash
//! (`CdRef::state_hash`: bed, bodies, contacts, counters), and the CA counters are those of
//! the bed's CA depositions (all zero for `cd`, the CA bed's for `ca-relax`).
//!
//! Adding a model:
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

use crate::cd::{self, Built, FORCE_BEARING, Protocol};
use crate::error::CliError;
use crate::heap::{HeapBed, kernel_err};
use granbed::BedDef;
use granbed::cd::CdDef;
use granbed::metrics::{self, Metrics, MetricsDef};
use std::time::Instant;

/// The deposition model of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Model {
    /// The critical-angle model (paper Sec. II.A, conventions.md): `granbed::BedMut::deposit`.
    Ca,
    /// Contact-dynamics deposition of the same drop sequence (paper Sec. IV.A):
    /// `granbed::cd::CdMut::deposit`.
    Cd,
    /// The CA bed of the same seed, relaxed by contact dynamics (paper Sec. IV.A):
    /// `granbed::cd::CdMut::relax`.
    CaRelax,
}

/// The columns of both CD models: the run's `granbed::cd::RunSummary` (the first six: steps,
/// mean Gauss-Seidel sweeps per step, largest relative residual E, largest overlap in
/// diameters, steps that stopped unconverged, disks released that hit the settle cap), then
/// the force-bearing coordination and contact count ([`crate::cd::force_z`]), the largest
/// per-contact residual (units of g dt), the largest contact count of a step and the CD
/// counters' speed clamps.
pub const CD_COLUMNS: [&str; 11] = [
    "steps",
    "sweeps_mean",
    "residual_max",
    "penetration_max",
    "unconverged_steps",
    "settle_cap_hits",
    "z_force",
    "contacts_force",
    "residual_contact_max",
    "contacts_max",
    "speed_clamps",
];

/// The columns `ca-relax` adds after [`CD_COLUMNS`] (`granbed::cd::RelaxSummary`): the solid
/// fraction of the CA bed before the relaxation, the change `rho - rho_before`, the mean and
/// the largest displacement of the deposited disks (diameters), and 1 if the bed settled
/// (0: stopped at the step cap).
pub const RELAX_COLUMNS: [&str; 5] = ["rho_before", "drho", "disp_mean", "disp_max", "settled"];

impl Model {
    /// The name written in the `model` column (the same as on the command line).
    pub fn name(self) -> &'static str {
        match self {
            Model::Ca => "ca",
            Model::Cd => "cd",
            Model::CaRelax => "ca-relax",
        }
    }

    /// Columns only this model reports, appended after [`COMMON_COLUMNS`] and [`CA_COLUMNS`].
    pub fn extra_columns(self) -> &'static [&'static str] {
        match self {
            Model::Ca => &[],
            Model::Cd => &CD_COLUMNS,
            Model::CaRelax => &EXTRA_RELAX,
        }
    }

    /// Runs one bed.
    pub fn run(self, spec: &RunSpec) -> Result<Row, CliError> {
        match self {
            Model::Ca => run_ca(spec),
            Model::Cd => run_cd(spec, Protocol::Deposit),
            Model::CaRelax => run_cd(spec, Protocol::Relax),
        }
    }

    /// Whether the model is a contact-dynamics one (has forces, velocities, CD columns).
    pub fn is_cd(self) -> bool {
        self != Model::Ca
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

const EXTRA_RELAX: [&str; 16] = {
    let mut a = [""; 16];
    let mut i = 0;
    while i < CD_COLUMNS.len() {
        a[i] = CD_COLUMNS[i];
        i += 1;
    }
    while i < 16 {
        a[i] = RELAX_COLUMNS[i - CD_COLUMNS.len()];
        i += 1;
    }
    a
};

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
    /// Contact-dynamics parameters (used by the CD models only; `CdDef::default()` otherwise).
    pub cd: CdDef,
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

/// One contact-dynamics bed (`cd` or `ca-relax`): build it by `protocol`, measure it like a CA
/// bed, count its force-bearing contacts, hash the CD state.
pub fn run_cd(spec: &RunSpec, protocol: Protocol) -> Result<Row, CliError> {
    let t0 = Instant::now();
    let def = spec.def();
    let (hb, built) = cd::build(protocol, &def, &spec.cd, spec.particles, &mut [])?;
    let v = hb.view();
    let metrics =
        metrics::measure(&v.bed(), &MetricsDef::default()).map_err(|e| kernel_err("metrics", e))?;
    let (contacts_force, z_force) = cd::force_z(&v, FORCE_BEARING);
    let s = built.run();
    let mut extra = vec![
        s.steps as f64,
        s.sweeps_mean,
        s.residual_max,
        s.penetration_max,
        s.unconverged_steps as f64,
        built.cap_hits() as f64,
        z_force,
        contacts_force as f64,
        s.residual_contact_max,
        s.contacts_max as f64,
        v.state().counters().speed_clamps as f64,
    ];
    if let Built::Relax(r) = built {
        extra.extend([
            r.rho_before,
            metrics.rho - r.rho_before,
            r.disp_mean,
            r.disp_max,
            r.settled as f64,
        ]);
    }
    Ok(Row {
        spec: *spec,
        metrics,
        state_hash: v.state_hash(),
        extra,
        wall_s: t0.elapsed().as_secs_f64(),
    })
}
