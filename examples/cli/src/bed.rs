// SPDX-License-Identifier: MIT OR Apache-2.0
//! `granbed bed`: one bed written out for pictures, by any model (`--model ca|cd|ca-relax`).
//!
//! Three files:
//! - the disks, CSV `i,x,y,r,base,vx,vy,w,contacts`: index (base disks first, then in
//!   deposition order), centre, radius (diameters), 1 for a fixed base disk, velocity (d/s)
//!   and angular velocity (rad/s; zero for CA), contact count (CA: geometric contacts,
//!   conventions.md; CD: force-bearing contacts, normal force above
//!   [`crate::cd::FORCE_BEARING`] mean disk weights);
//! - the contacts, CSV `i,j,nx,ny,theta_deg,normal_force,tangential_force,torque,force_bearing`:
//!   CA: every geometric contact with a deposited disk at the tolerance 1e-6 of
//!   conventions.md, upper disk i resting on lower disk j, forces zero; CD: every disk-disk
//!   contact of the last step (candidate i, antagonist j, `granbed::cd::CdRef::for_each_force`),
//!   forces in mean disk weights (torque in weights × d), N >= 0, `force_bearing` 1 when N is
//!   above the threshold. Unit normal j -> i and its angle from the vertical;
//! - the same bed as legacy VTK ([`crate::vtk`]: disks as points with radius, contact count and
//!   velocity; contacts as lines with normal force), for ParaView.
//!
//! Periodic beds: x is in [0, width) and a contact across the seam joins disks near x = 0 and
//! x = width.

use crate::cd::{CdArgs, FORCE_BEARING};
use crate::error::CliError;
use crate::heap::kernel_err;
use crate::model::Model;
use crate::paper::beds::{self, Method};
use crate::paper::config::PictureSpec;
use crate::theta::parse_theta;
use clap::Parser;
use std::path::{Path, PathBuf};

/// Flags of `granbed bed`.
#[derive(Parser, Clone, Debug, PartialEq)]
#[command(about = "Build one bed and write its disks and contacts (CSV, VTK)")]
pub struct BedArgs {
    /// Deposition model.
    #[arg(long, value_enum, default_value_t = Model::Ca)]
    pub model: Model,
    /// Critical angle in degrees, in [0, 90].
    #[arg(long, default_value = "30", value_parser = parse_theta)]
    pub theta: f64,
    /// Disks deposited (at least 1).
    #[arg(long, default_value_t = 500, value_parser = clap::value_parser!(u64).range(1..))]
    pub particles: u64,
    /// Bed width in diameters.
    #[arg(long, default_value_t = 32.0)]
    pub width: f64,
    /// Seed of the bed (a sweep's `seed` column rebuilds that run).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Disk file.
    #[arg(long, value_name = "PATH", default_value = "bed.csv")]
    pub out: PathBuf,
    /// Contact file (default: the disk file's name with `_contacts` before the extension).
    #[arg(long, value_name = "PATH")]
    pub contacts: Option<PathBuf>,
    /// VTK file (default: the disk file's name with the extension `.vtk`).
    #[arg(long, value_name = "PATH")]
    pub vtk: Option<PathBuf>,
    /// Contact-dynamics parameters (models `cd` and `ca-relax`).
    #[command(flatten)]
    pub cd: CdArgs,
}

/// The default contact file next to `out`: `bed.csv` -> `bed_contacts.csv`.
pub fn contacts_path(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match out.extension() {
        Some(e) => format!("{stem}_contacts.{}", e.to_string_lossy()),
        None => format!("{stem}_contacts"),
    };
    out.with_file_name(name)
}

fn create(p: &Path) -> Result<csv::Writer<std::fs::File>, CliError> {
    csv::Writer::from_path(p)
        .map_err(|e| CliError::runtime(format!("cannot create {}: {e}", p.display())))
}

/// The whole `bed` command.
pub fn bed(a: &BedArgs) -> Result<(), CliError> {
    let particles =
        usize::try_from(a.particles).map_err(|_| CliError::usage("--particles too large"))?;
    let spec = PictureSpec {
        theta_c: a.theta,
        particles,
        width: a.width,
        seed: a.seed,
    };
    let def = spec.def();
    def.validate()
        .map_err(|e| kernel_err(&format!("--width {}", a.width), e))?;
    granbed::Layout::for_def(&def, def.base_count().saturating_add(particles))
        .map_err(|e| kernel_err("--particles/--width", e))?;
    let cd = a.cd.def();
    // Always, so that a bad CD flag is an error even when the model does not use it.
    a.cd.validate(&def)?;
    if a.model.is_cd() {
        crate::cd::layout(&def, &cd, particles)?;
    }
    let pic = beds::build_with(Method::of(a.model), &spec, &cd)?;
    let cpath = a.contacts.clone().unwrap_or_else(|| contacts_path(&a.out));
    let vpath = a.vtk.clone().unwrap_or_else(|| a.out.with_extension("vtk"));
    let werr = |e: csv::Error| CliError::runtime(format!("writing CSV: {e}"));
    let f = |v: f64| format!("{v}");

    let mut w = create(&a.out)?;
    w.write_record(["i", "x", "y", "r", "base", "vx", "vy", "w", "contacts"])
        .map_err(werr)?;
    for (i, d) in pic.disks.iter().enumerate() {
        let v = pic.velocity[i];
        w.write_record([
            i.to_string(),
            f(d.x),
            f(d.y),
            f(d.r),
            ((i < pic.base_count) as u8).to_string(),
            f(v[0]),
            f(v[1]),
            f(v[2]),
            pic.contact_count[i].to_string(),
        ])
        .map_err(werr)?;
    }
    w.flush()
        .map_err(|e| CliError::runtime(format!("writing CSV: {e}")))?;

    let mut w = create(&cpath)?;
    w.write_record([
        "i",
        "j",
        "nx",
        "ny",
        "theta_deg",
        "normal_force",
        "tangential_force",
        "torque",
        "force_bearing",
    ])
    .map_err(werr)?;
    for c in &pic.contacts {
        w.write_record([
            c.i.to_string(),
            c.j.to_string(),
            f(c.nx),
            f(c.ny),
            f(c.nx.atan2(c.ny).to_degrees()),
            f(c.normal_force),
            f(c.tangential_force),
            f(c.torque),
            ((pic.has_forces && c.normal_force > FORCE_BEARING) as u8).to_string(),
        ])
        .map_err(werr)?;
    }
    w.flush()
        .map_err(|e| CliError::runtime(format!("writing CSV: {e}")))?;

    let vf = std::fs::File::create(&vpath)
        .map_err(|e| CliError::runtime(format!("cannot create {}: {e}", vpath.display())))?;
    crate::vtk::write_vtk(
        std::io::BufWriter::new(vf),
        &pic,
        &format!(
            "granbed {} bed theta_c {} particles {} width {} seed {}",
            a.model.name(),
            a.theta,
            particles,
            a.width,
            a.seed
        ),
    )
    .map_err(|e| CliError::runtime(format!("writing {}: {e}", vpath.display())))?;

    let m = &pic.metrics;
    println!(
        "{} disks ({} base) -> {}; {} contacts -> {}; VTK -> {}",
        pic.disks.len(),
        pic.base_count,
        a.out.display(),
        pic.contacts.len(),
        cpath.display(),
        vpath.display()
    );
    let cd_note = if pic.has_forces {
        format!(
            " z_force {:.3} CD steps {} cap_hits {}",
            pic.z_force, pic.steps, pic.cap_hits
        )
    } else {
        String::new()
    };
    println!(
        "{} theta_c {} seed {}: rho {:.4} z {:.3} a {:.3} theta_f {:.2} h_mean {:.2}{cd_note} state_hash {:016x}",
        a.model.name(),
        a.theta,
        a.seed,
        m.rho,
        m.z,
        m.anisotropy,
        m.theta_f_deg,
        m.h_mean,
        pic.state_hash
    );
    Ok(())
}
