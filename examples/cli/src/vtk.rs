// SPDX-License-Identifier: MIT OR Apache-2.0
//! Beds as legacy-format VTK files (ASCII `POLYDATA`, "VTK User's Guide", 11th ed., Kitware,
//! ch. 19 "VTK File Formats"), which ParaView and VisIt open directly.
//!
//! - `POINTS`: the disk centres (z = 0), base disks first, then in deposition order;
//! - `POINT_DATA`: `radius` (diameters), `contacts` (geometric contact count, conventions.md),
//!   `base` (1 for a fixed base disk), `velocity` (vx, vy, 0; zero for CA) and
//!   `angular_velocity` (zero for CA);
//! - `LINES`: one two-point cell per contact (lower disk, upper disk);
//! - `CELL_DATA`: `normal_force` (in disk weights; zero for a model without forces),
//!   `periodic` (1 when the contact crosses the periodic seam: its line then spans the bed, and
//!   a `Threshold` on it hides those lines), `theta_deg` (contact direction from the vertical).
//!
//! In ParaView: open the file, apply `Glyph` (sphere or 2D disk, scale by `radius`, factor 2)
//! to see disks, and colour the lines by `normal_force` (`Tube` with varying radius for force
//! chains).

use crate::paper::beds::BedPicture;
use std::io::{self, Write};

/// Writes `pic` as a legacy VTK file; `title` is the one-line header (at most 255 characters,
/// newlines removed).
pub fn write_vtk<W: Write>(mut w: W, pic: &BedPicture, title: &str) -> io::Result<()> {
    let title: String = title
        .chars()
        .map(|c| if c == '\n' || c == '\r' { ' ' } else { c })
        .take(255)
        .collect();
    let n = pic.disks.len();
    let m = pic.contacts.len();
    writeln!(w, "# vtk DataFile Version 3.0")?;
    writeln!(w, "{title}")?;
    writeln!(w, "ASCII")?;
    writeln!(w, "DATASET POLYDATA")?;
    writeln!(w, "POINTS {n} double")?;
    for d in &pic.disks {
        writeln!(w, "{} {} 0", d.x, d.y)?;
    }
    if m > 0 {
        writeln!(w, "LINES {m} {}", 3 * m)?;
        for c in &pic.contacts {
            writeln!(w, "2 {} {}", c.j, c.i)?;
        }
    }
    writeln!(w, "POINT_DATA {n}")?;
    writeln!(w, "SCALARS radius double 1")?;
    writeln!(w, "LOOKUP_TABLE default")?;
    for d in &pic.disks {
        writeln!(w, "{}", d.r)?;
    }
    writeln!(w, "SCALARS contacts int 1")?;
    writeln!(w, "LOOKUP_TABLE default")?;
    for q in &pic.contact_count {
        writeln!(w, "{q}")?;
    }
    writeln!(w, "SCALARS base int 1")?;
    writeln!(w, "LOOKUP_TABLE default")?;
    for k in 0..n {
        writeln!(w, "{}", (k < pic.base_count) as u8)?;
    }
    writeln!(w, "VECTORS velocity double")?;
    for v in &pic.velocity {
        writeln!(w, "{} {} 0", v[0], v[1])?;
    }
    writeln!(w, "SCALARS angular_velocity double 1")?;
    writeln!(w, "LOOKUP_TABLE default")?;
    for v in &pic.velocity {
        writeln!(w, "{}", v[2])?;
    }
    if m > 0 {
        let l = pic.spec.width;
        writeln!(w, "CELL_DATA {m}")?;
        writeln!(w, "SCALARS normal_force double 1")?;
        writeln!(w, "LOOKUP_TABLE default")?;
        for c in &pic.contacts {
            writeln!(w, "{}", c.normal_force)?;
        }
        writeln!(w, "SCALARS periodic int 1")?;
        writeln!(w, "LOOKUP_TABLE default")?;
        for c in &pic.contacts {
            let dx = pic.disks[c.i as usize].x - pic.disks[c.j as usize].x;
            writeln!(w, "{}", (dx.abs() > l / 2.0) as u8)?;
        }
        writeln!(w, "SCALARS theta_deg double 1")?;
        writeln!(w, "LOOKUP_TABLE default")?;
        for c in &pic.contacts {
            writeln!(w, "{}", c.nx.atan2(c.ny).to_degrees())?;
        }
    }
    w.flush()
}
