// SPDX-License-Identifier: MIT OR Apache-2.0
//! The scenes of the contact-dynamics stress cases (issue 6, docs/stability.md), defined once
//! for the kernel's CI tests (`tests/cd_stress.rs`) and the `granbed stress` command
//! (`examples/cli/src/stress/`), which cannot share test code.
//!
//! Not part of the API: hidden from the docs, no stability promise. Plain data (definitions
//! and disk lists), so a program that does not call it carries none of it.

use crate::cd::CdDef;
use crate::def::{BedDef, Bottom};

/// A hand-placed disk: centre x, y, radius, fixed (`CdMut::add_disk`'s arguments).
pub type Placed = (f64, f64, f64, bool);

/// A periodic bed of `width` on a base row, critical angle `theta_c_deg`, everything else
/// default: the deposition cases.
pub fn bed(width: f64, theta_c_deg: f64) -> BedDef {
    BedDef {
        width,
        theta_c_deg,
        ..BedDef::default()
    }
}

/// A small floor bed (no base row, 16 grid rows) for the hand-built scenes.
pub fn floor(width: f64, theta_c_deg: f64) -> BedDef {
    BedDef {
        width,
        theta_c_deg,
        bottom: Bottom::Floor,
        grid_rows: 16,
        ..BedDef::default()
    }
}

/// A polydisperse deposition bed, radii from `radius` to 0.5, critical angle 30°.
pub fn polydisperse(width: f64, radius: f64) -> BedDef {
    BedDef {
        radius,
        radius_max: 0.5,
        ..bed(width, 30.0)
    }
}

/// The deep bed: width 32, θc = 90° (a CA packing there is stable under CD).
pub fn deep() -> BedDef {
    bed(32.0, 90.0)
}

/// Radius of the light disks of [`heavy_on_layers`]: the heavy disk's radius is √1000 times
/// this, so it is 1000 times heavier.
pub const HEAVY_LIGHT_R: f64 = 0.05;

/// The floor bed of [`heavy_on_layers`]: width `width`, critical angle 40°, radii
/// [`HEAVY_LIGHT_R`] to √1000 [`HEAVY_LIGHT_R`].
pub fn heavy_bed(width: f64) -> BedDef {
    BedDef {
        radius: HEAVY_LIGHT_R,
        radius_max: heavy_r(),
        ..floor(width, 40.0)
    }
}

/// Three hexagonal layers of light disks ([`HEAVY_LIGHT_R`]) on the floor of
/// [`heavy_bed`]`(width)`, then one disk 1000 times heavier placed 1e-3 above them at
/// x = width / 2, last. `width` is a multiple of 2 [`HEAVY_LIGHT_R`], at least 6.4 (two heavy diameters).
pub fn heavy_on_layers(width: f64) -> impl Iterator<Item = Placed> {
    let r = HEAVY_LIGHT_R;
    let dy = 2.0 * r * libm::sqrt(0.75);
    let per_row = libm::round(width / (2.0 * r)) as usize;
    let rows = (0..3usize).flat_map(move |row| {
        let (off, n) = if row % 2 == 1 {
            (r, per_row - 1)
        } else {
            (0.0, per_row)
        };
        (0..n).map(move |k| (r + off + 2.0 * r * k as f64, r + row as f64 * dy, r, false))
    });
    let rb = heavy_r();
    rows.chain(core::iter::once((
        width / 2.0,
        layers_top() + rb + 1e-3,
        rb,
        false,
    )))
}

/// Radius of the heavy disk of [`heavy_on_layers`].
fn heavy_r() -> f64 {
    HEAVY_LIGHT_R * libm::sqrt(1000.0)
}

/// Top of the three light layers of [`heavy_on_layers`].
fn layers_top() -> f64 {
    let r = HEAVY_LIGHT_R;
    r + 2.0 * (2.0 * r * libm::sqrt(0.75)) + r
}

/// Initial height of the top of the heavy disk of [`heavy_on_layers`].
pub fn heavy_top() -> f64 {
    layers_top() + 2.0 * heavy_r() + 1e-3
}

/// 20 unit disks stacked exactly vertically at x = 2 on the floor of [`floor`]`(4, θc)`.
pub fn vertical_stack() -> [Placed; 20] {
    core::array::from_fn(|k| (2.0, 0.5 + k as f64, 0.5, false))
}

/// Height of a unit disk resting on two touching unit disks on the floor: 0.5 + √0.75.
fn on_two() -> f64 {
    0.5 + libm::sqrt(0.75)
}

/// A unit disk placed exactly tangent to two touching unit disks on the floor.
pub fn tangent2() -> [Placed; 3] {
    [
        (1.5, 0.5, 0.5, false),
        (2.5, 0.5, 0.5, false),
        (2.0, on_two(), 0.5, false),
    ]
}

/// A unit disk dropped from y = 2 exactly above a symmetric pocket: two fixed supports 1.5 d
/// apart.
pub fn pocket() -> [Placed; 3] {
    [
        (1.25, 0.5, 0.5, true),
        (2.75, 0.5, 0.5, true),
        (2.0, 2.0, 0.5, false),
    ]
}

/// A unit disk resting on two unit disks that touch across the periodic seam of a bed of
/// width 4.
pub fn seam() -> [Placed; 3] {
    [
        (0.5, 0.5, 0.5, false),
        (3.5, 0.5, 0.5, false),
        (0.0, on_two(), 0.5, false),
    ]
}

/// Disk `k` of a fixed row of unit disks at height `y0` (x = k + 0.5): the base of the
/// raised-bed cases.
pub fn row_disk(k: usize, y0: f64) -> Placed {
    (k as f64 + 0.5, y0, 0.5, true)
}

/// The default CD definition with the time step scaled by `k` and the settle rule kept in
/// physical time.
pub fn dt_scaled(k: f64) -> CdDef {
    let mut d = CdDef::default();
    d.dt *= k;
    d.settle.steps = libm::ceil(d.settle.steps as f64 / k).max(1.0) as u32;
    d.settle.max_steps = libm::ceil(d.settle.max_steps as f64 / k).max(1.0) as u32;
    d
}

/// Disks of d = 1 µm with the time step and v_max scaled by 1e-2: the same dimensionless
/// problem as the default 1 cm disks (same α, same g Δt² / d).
pub fn micrometre() -> CdDef {
    let d0 = CdDef::default();
    CdDef {
        diameter_m: 1e-6,
        dt: d0.dt * 1e-2,
        v_max: d0.v_max * 1e-2,
        ..d0
    }
}

/// Definitions beyond the alert rule (alert distance above two largest diameters), which
/// `CdDef::validate` must refuse: a name and the definition.
pub fn beyond_alert_rule() -> [(&'static str, CdDef); 3] {
    [
        ("dt x 10", dt_scaled(10.0)),
        (
            "v_max x 100",
            CdDef {
                v_max: 30.0,
                ..CdDef::default()
            },
        ),
        (
            "d = 1e-6 m, default dt",
            CdDef {
                diameter_m: 1e-6,
                ..CdDef::default()
            },
        ),
    ]
}
