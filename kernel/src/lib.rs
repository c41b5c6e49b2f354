// SPDX-License-Identifier: MIT OR Apache-2.0
//! # granbed
//!
//! An allocation-free `no_std` kernel that builds and measures two-dimensional granular beds by
//! random deposition, after Bratberg, Radjai & Hansen, *Dynamic rearrangements and packing
//! regimes in randomly deposited two-dimensional granular beds* (the specification; "the paper").
//!
//! - [`BedDef`] describes a bed (width, radii, critical angle, boundaries, seed);
//! - [`Bed`] owns its storage with the capacity in the type; [`BedMut`]/[`BedRef`] run the same
//!   algorithms over storage a caller owns, sized by [`Layout::for_def`];
//! - [`BedMut::deposit`] runs the critical-angle model ([`deposition`]);
//! - [`metrics::measure`] computes solid fraction, coordination, connectivity, fabric and the
//!   surface envelope of any bed.
//!
//! Cargo features (all default): `ca` (critical-angle deposition), `metrics`, `snapshot`, `cd`
//! (contact dynamics; needs `metrics`), `sliding` (finite Coulomb sliding friction in CD; without
//! it a finite `CdDef::mu_s` is refused with [`Error::Unsupported`]);
//! `validate` (off) checks invariants after every deposition. A build without a feature carries
//! none of its code.
//!
//! ```
//! # #[cfg(all(feature = "ca", feature = "metrics"))] {
//! use granbed::{Bed, BedDef, metrics};
//! let def = BedDef { theta_c_deg: 40.0, seed: 7, ..BedDef::default() };
//! let mut bed: Box<Bed<832, 8192>> = Box::new(Bed::new(&def).unwrap());
//! bed.deposit(800).unwrap();
//! let m = metrics::measure(&bed.view(), &metrics::MetricsDef::default()).unwrap();
//! assert!(m.band_valid && m.rho > 0.3 && m.rho < 0.9);
//! # }
//! ```
#![no_std]
#![deny(missing_docs)]
#![forbid(unsafe_code)]

#[cfg(test)]
extern crate std;

#[cfg(feature = "cd")]
pub mod cd;
pub mod def;
#[cfg(feature = "ca")]
pub mod deposition;
pub mod error;
pub mod geometry;
pub mod grid;
pub mod metrics;
pub mod rng;
#[cfg(feature = "cd")]
#[doc(hidden)]
pub mod scenes;
#[cfg(feature = "snapshot")]
pub mod snapshot;
pub mod storage;
pub mod validate;

#[cfg(feature = "cd")]
pub use cd::{CdBed, CdDef, CdLayout, CdMut, CdRef, CdState, SettleDef, SolverDef, StepStats};
pub use def::{BedDef, Bottom, Lateral};
pub use error::{Error, Invariant};
pub use metrics::{Metrics, MetricsDef};
pub use storage::{Bed, BedMut, BedRef, BedState, Counters, Disk, Layout, grid_words_default};

/// The library version, from `Cargo.toml`.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
