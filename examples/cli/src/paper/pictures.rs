// SPDX-License-Identifier: MIT OR Apache-2.0
//! The contact-dynamics picture beds — Fig. 5 (b) the CA bed relaxed by CD, Fig. 5 (c) the CD
//! deposition, Fig. 9 the CD bed whose contact directions are drawn — as jobs of the study's
//! worker pool ([`super::run`]), kept in the output folder so that `--resume` does not build
//! them again.
//!
//! Each finished bed is two files in the output folder, written in this order, each to a
//! temporary file and then renamed:
//! - `bed_<name>.snap`: the kernel's CD snapshot of the bed (`granbed::cd::snapshot`: every
//!   disk, body, contact and impulse), from which the pictures, the VTK file and the Fig. 9
//!   histogram are made exactly as from the bed just built;
//! - `bed_<name>.csv`: one row (pandas reads it): the bed's definition, the CD steps, settle-cap
//!   hits, build wall seconds, the CD state hash, and rho, z, z_force of the bed.
//!
//! The `.csv` is written last, so its presence means the bed is done. On `--resume` a bed is
//! reused when its `.csv` describes this study's bed (another one refuses the resume, as for
//! the runs) and its snapshot restores to the state hash the `.csv` records; a snapshot that is
//! missing or unreadable (cut, or written by a build with another CD layout) is built again.
//! Fig. 5 (a), the CA bed, costs milliseconds and is always rebuilt.

use super::beds::{self, BedPicture, Method};
use super::config::{PictureSpec, StudyConfig};
use crate::cd::{Protocol, build};
use crate::error::CliError;
use crate::heap::kernel_err;
use crate::model::{Model, RunSpec};
use granbed::cd::{Body, CdContact, CdDef, CdLayout, CdRef, CdState, Slot, snapshot};
use granbed::{BedRef, BedState, Disk};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One CD picture bed of the study.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PictureJob {
    /// File stem (`fig05b_ca-relax`, `fig05c_cd`, `fig09_cd`).
    pub name: &'static str,
    /// How it is built.
    pub method: Method,
    /// The bed.
    pub spec: PictureSpec,
}

/// The columns of a picture bed's `.csv`.
pub const META_HEADER: [&str; 13] = [
    "bed",
    "model",
    "theta_c",
    "particles",
    "width",
    "seed",
    "steps",
    "cap_hits",
    "wall_s",
    "state_hash",
    "rho",
    "z",
    "z_force",
];

impl PictureJob {
    /// The CLI model that builds this bed.
    pub fn model(&self) -> Model {
        match self.method {
            Method::Ca => Model::Ca,
            Method::CaRelax => Model::CaRelax,
            Method::Cd => Model::Cd,
        }
    }

    /// The bed as a sweep run (for the cost estimate of [`super::run::bed_cost`]).
    pub fn run_spec(&self) -> RunSpec {
        self.spec.spec(self.model())
    }

    /// Path of the bed's snapshot in `out`.
    pub fn snap_path(&self, out: &Path) -> PathBuf {
        out.join(format!("bed_{}.snap", self.name))
    }

    /// Path of the bed's one-row CSV in `out`.
    pub fn meta_path(&self, out: &Path) -> PathBuf {
        out.join(format!("bed_{}.csv", self.name))
    }
}

/// The CD picture beds of `cfg`: Fig. 5 (b), Fig. 5 (c), Fig. 9.
pub fn jobs(cfg: &StudyConfig) -> Vec<PictureJob> {
    vec![
        PictureJob {
            name: "fig05b_ca-relax",
            method: Method::CaRelax,
            spec: cfg.fig5,
        },
        PictureJob {
            name: "fig05c_cd",
            method: Method::Cd,
            spec: cfg.fig5,
        },
        PictureJob {
            name: "fig09_cd",
            method: Method::Cd,
            spec: cfg.fig9,
        },
    ]
}

/// What a picture bed's `.csv` records about its build.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Meta {
    /// CD steps taken.
    pub steps: u64,
    /// Settle-cap hits (deposition) or 1 for a relaxation stopped at its cap.
    pub cap_hits: u64,
    /// Wall seconds of the build.
    pub wall_s: f64,
    /// `CdRef::state_hash` of the bed.
    pub state_hash: u64,
}

/// Heap storage of a CD bed restored from a snapshot.
pub struct CdStore {
    bst: BedState,
    disks: Vec<Disk>,
    next: Vec<u32>,
    grid: Vec<u32>,
    cst: CdState,
    bodies: Vec<Body>,
    contacts: Vec<CdContact>,
}

impl CdStore {
    /// Restores the CD snapshot `bytes` into storage of the saved capacities.
    pub fn restore(bytes: &[u8]) -> Result<CdStore, granbed::Error> {
        let info = snapshot::info(bytes)?;
        let layout = CdLayout::for_def(
            &info.bed_def,
            &info.cd_def,
            info.capacity,
            info.contact_capacity,
        )?;
        let bl = layout.bed;
        let mut s = CdStore {
            bst: BedState::new(&info.bed_def, &bl)?,
            disks: vec![Disk::ZERO; bl.capacity],
            next: vec![0; bl.capacity],
            grid: vec![0; bl.grid_words],
            cst: CdState::new(&info.bed_def, &info.cd_def, &layout)?,
            bodies: vec![Body::ZERO; bl.capacity],
            contacts: vec![CdContact::ZERO; layout.contacts],
        };
        let mut slots = vec![Slot::ZERO; layout.contacts];
        snapshot::restore(
            bytes,
            &mut s.bst,
            &mut s.disks,
            &mut s.next,
            &mut s.grid,
            &mut s.cst,
            &mut s.bodies,
            &mut s.contacts,
            &mut slots,
            &layout,
        )?;
        Ok(s)
    }

    /// The CD view of the restored bed.
    pub fn view(&self) -> Result<CdRef<'_>, granbed::Error> {
        let bed = BedRef::new(&self.bst, &self.disks, &self.next, &self.grid)?;
        CdRef::new(bed, &self.cst, &self.bodies, &self.contacts)
    }
}

fn io(path: &Path, what: &str, e: std::io::Error) -> CliError {
    CliError::runtime(format!("{what} {}: {e}", path.display()))
}

/// Writes `bytes` to `path` through a temporary file and a rename.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).map_err(|e| io(&tmp, "cannot write", e))?;
    std::fs::rename(&tmp, path).map_err(|e| io(path, "cannot replace", e))
}

/// Builds the bed of `job` and stores it in `out` (snapshot, then its `.csv`); returns its
/// picture.
pub fn build_and_store(job: &PictureJob, out: &Path) -> Result<BedPicture, CliError> {
    let t0 = Instant::now();
    let protocol = match job.method {
        Method::Ca => return Err(CliError::runtime("the CA picture bed is not stored")),
        Method::CaRelax => Protocol::Relax,
        Method::Cd => Protocol::Deposit,
    };
    let cd = CdDef::default();
    let (hb, built) = build(protocol, &job.spec.def(), &cd, job.spec.particles, &mut [])?;
    let wall_s = t0.elapsed().as_secs_f64();
    let v = hb.view();
    let pic = beds::from_cd(
        job.method,
        &job.spec,
        &v,
        built.run().steps,
        built.cap_hits(),
        wall_s,
    )?;
    let mut buf = vec![0u8; snapshot::size(&v)];
    let n = snapshot::save(&v, &mut buf).map_err(|e| kernel_err("CD snapshot", e))?;
    buf.truncate(n);
    write_atomic(&job.snap_path(out), &buf)?;
    let s = &job.spec;
    let row: Vec<String> = vec![
        job.name.to_string(),
        job.model().name().to_string(),
        format!("{}", s.theta_c),
        s.particles.to_string(),
        format!("{}", s.width),
        s.seed.to_string(),
        pic.steps.to_string(),
        pic.cap_hits.to_string(),
        format!("{}", pic.wall_s),
        format!("{:016x}", pic.state_hash),
        format!("{}", pic.metrics.rho),
        format!("{}", pic.metrics.z),
        format!("{}", pic.z_force),
    ];
    let header: Vec<String> = META_HEADER.iter().map(|h| h.to_string()).collect();
    let mut text = super::store::line(&header)?;
    text.extend(super::store::line(&row)?);
    write_atomic(&job.meta_path(out), &text)?;
    Ok(pic)
}

/// Reads the `.csv` of `job` in `out`: `None` when there is none; a usage error when it is not
/// the `.csv` of this bed (another study's folder).
pub fn read_meta(job: &PictureJob, out: &Path) -> Result<Option<Meta>, CliError> {
    let path = job.meta_path(out);
    let bytes = match std::fs::read(&path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io(&path, "cannot read", e)),
    };
    let bad = |what: &str| {
        CliError::usage(format!(
            "{}: {what}; it is not a file of this study (a picture bed of another size or \
             seed?): choose another --out or remove it",
            path.display()
        ))
    };
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(&bytes[..]);
    let header: Vec<String> = rdr
        .headers()
        .map_err(|_| bad("unreadable header"))?
        .iter()
        .map(String::from)
        .collect();
    if header != META_HEADER {
        return Err(bad("its header is not this build's"));
    }
    let rec = match rdr.records().next() {
        Some(Ok(r)) => r,
        _ => return Err(bad("no row")),
    };
    let get = |c: &str| {
        META_HEADER
            .iter()
            .position(|h| *h == c)
            .and_then(|i| rec.get(i))
            .unwrap_or("")
    };
    let s = &job.spec;
    let same = get("bed") == job.name
        && get("model") == job.model().name()
        && get("theta_c").parse::<f64>().ok() == Some(s.theta_c)
        && get("particles") == s.particles.to_string()
        && get("width").parse::<f64>().ok() == Some(s.width)
        && get("seed") == s.seed.to_string();
    if !same {
        return Err(bad("another bed (angle, disks, width or seed)"));
    }
    let parsed = (|| {
        Some(Meta {
            steps: get("steps").parse().ok()?,
            cap_hits: get("cap_hits").parse().ok()?,
            wall_s: get("wall_s").parse().ok()?,
            state_hash: u64::from_str_radix(get("state_hash"), 16).ok()?,
        })
    })();
    parsed.map(Some).ok_or_else(|| bad("unreadable fields"))
}

/// The stored bed of `job` in `out`, if it is complete: its `.csv` is this bed's (else a usage
/// error) and its snapshot restores to the recorded state hash (else `None`: build it again).
pub fn load_store(job: &PictureJob, out: &Path) -> Result<Option<(CdStore, Meta)>, CliError> {
    let Some(meta) = read_meta(job, out)? else {
        return Ok(None);
    };
    let Ok(bytes) = std::fs::read(job.snap_path(out)) else {
        return Ok(None);
    };
    let Ok(store) = CdStore::restore(&bytes) else {
        return Ok(None);
    };
    let ok = store.view().is_ok_and(|v| {
        v.state_hash() == meta.state_hash
            && v.bed().state().base_count() + job.spec.particles == v.bed().disks().len()
    });
    Ok(ok.then_some((store, meta)))
}

/// The picture of the stored bed of `job` (an error if it is not in `out`).
pub fn load(job: &PictureJob, out: &Path) -> Result<BedPicture, CliError> {
    let (store, meta) = load_store(job, out)?.ok_or_else(|| missing(job, out))?;
    let v = store.view().map_err(|e| kernel_err("CD snapshot", e))?;
    beds::from_cd(
        job.method,
        &job.spec,
        &v,
        meta.steps,
        meta.cap_hits,
        meta.wall_s,
    )
}

/// The contact-direction histograms of the stored bed of `job`, and its build wall seconds.
pub fn load_histogram(
    job: &PictureJob,
    out: &Path,
    bins: usize,
) -> Result<(beds::AngleHistogram, f64), CliError> {
    let (store, meta) = load_store(job, out)?.ok_or_else(|| missing(job, out))?;
    let v = store.view().map_err(|e| kernel_err("CD snapshot", e))?;
    Ok((beds::cd_histogram(&v, bins), meta.wall_s))
}

fn missing(job: &PictureJob, out: &Path) -> CliError {
    CliError::runtime(format!(
        "the picture bed {} is not in {} (run the study first)",
        job.name,
        out.display()
    ))
}
