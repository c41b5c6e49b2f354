// SPDX-License-Identifier: MIT OR Apache-2.0
//! Metrics as C sees them: `GbMetricsDef`, `GbMetrics` (a mirror of the kernel's `Metrics`),
//! `gb_bed_measure`, the contact list and the contact-angle histogram.
//!
//! Definitions of every quantity: `../shared/design/conventions.md` and the kernel's
//! `metrics.rs` (paper Sec. III.B and V; fabric tensor eq. 5).

use crate::bed::{GbBed, GbCounters, view};
use crate::ptr;
use crate::status::GbStatus;
use kernel::metrics::{Band, Contact, Metrics, MetricsDef};

/// The kernel's metric computations, or `GB_STATUS_UNSUPPORTED` in a build without the
/// `metrics` feature (the functions stay in the header either way).
mod k {
    use super::*;
    use kernel::BedRef;

    #[cfg(feature = "metrics")]
    pub(super) fn measure(b: &BedRef<'_>, d: &MetricsDef) -> Result<Metrics, GbStatus> {
        Ok(kernel::metrics::measure(b, d)?)
    }
    #[cfg(feature = "metrics")]
    pub(super) fn for_each_contact(
        b: &BedRef<'_>,
        tol: f64,
        f: impl FnMut(Contact),
    ) -> Result<(), GbStatus> {
        kernel::metrics::for_each_contact(b, tol, f);
        Ok(())
    }
    #[cfg(feature = "metrics")]
    pub(super) fn angle_histogram(
        b: &BedRef<'_>,
        tol: f64,
        bins: &mut [u64],
    ) -> Result<u64, GbStatus> {
        Ok(kernel::metrics::angle_histogram(b, tol, bins))
    }
    #[cfg(not(feature = "metrics"))]
    pub(super) fn measure(_: &BedRef<'_>, _: &MetricsDef) -> Result<Metrics, GbStatus> {
        Err(GbStatus::Unsupported)
    }
    #[cfg(not(feature = "metrics"))]
    pub(super) fn for_each_contact(
        _: &BedRef<'_>,
        _: f64,
        _: impl FnMut(Contact),
    ) -> Result<(), GbStatus> {
        Err(GbStatus::Unsupported)
    }
    #[cfg(not(feature = "metrics"))]
    pub(super) fn angle_histogram(_: &BedRef<'_>, _: f64, _: &mut [u64]) -> Result<u64, GbStatus> {
        Err(GbStatus::Unsupported)
    }
}

/// Cookie of a `GbMetricsDef` filled by `gb_metrics_def_default()` ("GBMD").
pub(crate) const METRICS_DEF_COOKIE: u32 = 0x444D_4247;

/// Band of the solid fraction (the values of `GbMetricsDef::band`).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GbBand {
    /// [d, h_min - d]: from one mean diameter above the base to one below the lowest point of
    /// the surface (the default).
    Standard = 0,
    /// [d, 0.7 h_mean]: the bottom 70 % of the mean height.
    Bottom70 = 1,
}

/// Options of `gb_bed_measure()`, `gb_bed_contacts()` and `gb_bed_angle_histogram()`.
/// Get one from `gb_metrics_def_default()`, then change fields.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GbMetricsDef {
    /// Relative contact tolerance: two disks touch when their centre distance is below
    /// (r_i + r_j)(1 + contact_tol). Dimensionless, in [0, 0.1) (default 1e-6).
    pub contact_tol: f64,
    /// Envelope samples per mean diameter for h_mean (default 64; at least 1). `gb_bed_measure`
    /// refuses more than 2^22 samples across the width (`GB_STATUS_INVALID_ARGUMENT`).
    pub samples_per_d: u32,
    /// Band of the solid fraction, a `GbBand` value (default `GB_BAND_STANDARD`).
    pub band: u32,
    /// Set by `gb_metrics_def_default()`; leave it alone. Any other value gives
    /// `GB_STATUS_UNINITIALIZED_DEF`.
    pub cookie: u32,
    /// Reserved, must be 0 (`GB_STATUS_INVALID_ARGUMENT` otherwise). Keeps the struct free of
    /// padding and leaves room for flags.
    pub reserved: u32,
}

impl GbMetricsDef {
    /// The C mirror of a kernel metrics definition, cookie set.
    pub fn from_kernel(d: &MetricsDef) -> GbMetricsDef {
        // Exhaustive destructuring (no `..`) here and in `to_kernel`: a field added to either
        // struct does not compile until both conversions handle it.
        let MetricsDef {
            contact_tol,
            band,
            samples_per_d,
        } = *d;
        GbMetricsDef {
            contact_tol,
            samples_per_d,
            band: match band {
                Band::Standard => GbBand::Standard as u32,
                Band::Bottom70 => GbBand::Bottom70 as u32,
            },
            cookie: METRICS_DEF_COOKIE,
            reserved: 0,
        }
    }

    /// The kernel definition after checking the cookie, the enum, the reserved field, and the
    /// ranges the kernel's `measure` enforces (so that the contact list and the histogram,
    /// which the kernel does not validate, refuse the same values).
    pub fn to_kernel(&self) -> Result<MetricsDef, GbStatus> {
        let GbMetricsDef {
            contact_tol,
            samples_per_d,
            band,
            cookie,
            reserved,
        } = *self;
        if cookie != METRICS_DEF_COOKIE {
            return Err(GbStatus::UninitializedDef);
        }
        let band = match band {
            0 => Band::Standard,
            1 => Band::Bottom70,
            _ => return Err(GbStatus::InvalidEnum),
        };
        if !contact_tol.is_finite() {
            return Err(GbStatus::NonFinite);
        }
        if !(0.0..0.1).contains(&contact_tol) || samples_per_d == 0 || reserved != 0 {
            return Err(GbStatus::InvalidArgument);
        }
        Ok(MetricsDef {
            contact_tol,
            band,
            samples_per_d,
        })
    }
}

/// Metric options with every field at its default (contact_tol 1e-6, 64 samples per diameter,
/// standard band) and the cookie set.
#[unsafe(no_mangle)]
pub extern "C" fn gb_metrics_def_default() -> GbMetricsDef {
    GbMetricsDef::from_kernel(&MetricsDef::default())
}

/// Everything `gb_bed_measure()` reports (a mirror of the kernel's `Metrics`). Lengths in
/// diameters, angles in degrees; "deposited" excludes the base disks.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GbMetrics {
    /// Deposited (non-base) disks.
    pub deposited: u64,
    /// Contacts with at least one deposited disk (base-base contacts never count).
    pub contacts: u64,
    /// Coordination number z: mean contacts of a deposited disk (NaN with none).
    pub z: f64,
    /// Connectivity P_q: fraction of deposited disks with q contacts, q = 0..7 (7: seven or more).
    pub p: [f64; 8],
    /// Deposited disks whose centre lies in the density band.
    pub bulk_disks: u64,
    /// z over the bulk disks (NaN when there are none).
    pub z_bulk: f64,
    /// P_q over the bulk disks (zeros when there are none).
    pub p_bulk: [f64; 8],
    /// Fabric tensor (phi_xx, phi_xy, phi_yy), paper eq. 5.
    pub fabric: [f64; 3],
    /// Anisotropy a = 2 (phi_1 - phi_2).
    pub anisotropy: f64,
    /// Major principal direction of the fabric, in [0, 90] degrees from the vertical.
    pub theta_f_deg: f64,
    /// Solid fraction in the band (NaN when the band is empty).
    pub rho: f64,
    /// Lower edge y0 of the band.
    pub band_y0: f64,
    /// Upper edge y1 of the band.
    pub band_y1: f64,
    /// Minimum of the top envelope h(x).
    pub h_min: f64,
    /// Mean of the top envelope (midpoint rule).
    pub h_mean: f64,
    /// Maximum of the top envelope (highest disk top).
    pub h_max: f64,
    /// The bed's deposition counters.
    pub counters: GbCounters,
    /// 1 when the band is not empty (then `rho` is a number), else 0.
    pub band_valid: u32,
    /// Always 0 (keeps the struct free of padding).
    pub reserved: u32,
}

impl From<Metrics> for GbMetrics {
    fn from(m: Metrics) -> Self {
        // Exhaustive destructuring (no `..`): a field added to either struct does not compile
        // until this conversion handles it.
        let Metrics {
            deposited,
            contacts,
            z,
            p,
            bulk_disks,
            z_bulk,
            p_bulk,
            fabric,
            anisotropy,
            theta_f_deg,
            rho,
            band_valid,
            band_y0,
            band_y1,
            h_min,
            h_mean,
            h_max,
            counters,
        } = m;
        GbMetrics {
            deposited,
            contacts,
            z,
            p,
            bulk_disks,
            z_bulk,
            p_bulk,
            fabric,
            anisotropy,
            theta_f_deg,
            rho,
            band_y0,
            band_y1,
            h_min,
            h_mean,
            h_max,
            counters: counters.into(),
            band_valid: band_valid as u32,
            reserved: 0,
        }
    }
}

/// One contact, oriented from the lower disk `j` to the upper disk `i`: the unit normal
/// (nx, ny) has ny >= 0, and theta = atan2(nx, ny) is in (-90, 90] degrees.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GbContact {
    /// Unit normal, x component.
    pub nx: f64,
    /// Unit normal, y component (>= 0).
    pub ny: f64,
    /// Index of the upper disk (as in `gb_bed_disks()`).
    pub i: u32,
    /// Index of the lower disk.
    pub j: u32,
}

impl From<Contact> for GbContact {
    fn from(c: Contact) -> Self {
        // Exhaustive destructuring (no `..`): a field added to either struct does not compile
        // until this conversion handles it.
        let Contact { nx, ny, i, j } = c;
        GbContact { nx, ny, i, j }
    }
}

/// Measures the bed: solid fraction, coordination, connectivity, fabric, surface envelope and
/// counters, written to `*out` on success.
///
/// # Safety
/// `bed` as in `gb_bed_len` (a reader); `def` must be NULL or point to a readable
/// `GbMetricsDef`; `out` must be NULL or point to a writable `GbMetrics` outside the bed.
/// Calling with NULL is fine. `*out` is written only on success.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_measure(
    bed: *const GbBed,
    def: *const GbMetricsDef,
    out: *mut GbMetrics,
) -> GbStatus {
    ptr::status((|| {
        // Safety: checked by `input`; readability is the caller's contract.
        let def = unsafe { ptr::input(def) }?;
        let out = ptr::output(out)?;
        // Safety: forwarded contract.
        let (b, span) = unsafe { view(bed) }?;
        span.disjoint(out.cast_const(), 1)?;
        let m = k::measure(&b, &def.to_kernel()?)?;
        // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
        unsafe { out.write(m.into()) };
        Ok(())
    })())
}

/// Lists the contacts with at least one deposited disk (tolerance `def->contact_tol`) into
/// `out[0..count)` and sets `*out_count = count`, in a fixed order (by deposited disk, then by
/// neighbour scan).
///
/// With `out = NULL` and `cap = 0` it only counts. With `cap < count` it fails with
/// `GB_STATUS_BUFFER_TOO_SMALL` and writes nothing, so query the count first.
///
/// # Safety
/// As `gb_bed_measure`; `out` must be NULL (with `cap == 0`) or point to `cap` writable
/// `GbContact`s outside the bed; `out_count` must point to a writable `size_t`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_contacts(
    bed: *const GbBed,
    def: *const GbMetricsDef,
    out: *mut GbContact,
    cap: usize,
    out_count: *mut usize,
) -> GbStatus {
    ptr::status((|| {
        // Safety: checked by `input`; readability is the caller's contract.
        let def = unsafe { ptr::input(def) }?;
        ptr::buffer(out, cap)?;
        let out_count = ptr::output(out_count)?;
        // Safety: forwarded contract.
        let (b, span) = unsafe { view(bed) }?;
        span.disjoint(out.cast_const(), cap)?;
        span.disjoint(out_count.cast_const(), 1)?;
        let tol = def.to_kernel()?.contact_tol;
        // First pass counts, so that nothing is written when the buffer is too small.
        let mut count = 0usize;
        k::for_each_contact(&b, tol, |_| count += 1)?;
        if !out.is_null() {
            if cap < count {
                return Err(GbStatus::BufferTooSmall);
            }
            let mut k = 0usize;
            self::k::for_each_contact(&b, tol, |c| {
                if k < count {
                    // Safety: k < count <= cap; `out` is aligned and points to `cap` writable
                    // `GbContact`s outside the bed (checks and contract).
                    unsafe { out.add(k).write(c.into()) };
                }
                k += 1;
            })?;
        }
        // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
        unsafe { out_count.write(count) };
        Ok(())
    })())
}

/// Histogram of contact directions theta over (-90, 90] degrees in `nbins` equal bins (bin b
/// covers (-90 + b w, -90 + (b + 1) w], w = 180 / nbins), contacts as in `gb_bed_contacts()`.
/// `bins[0..nbins)` is overwritten and `*out_total` set to the number of contacts.
/// `bins` may be NULL when `nbins == 0` (only the total is reported).
///
/// # Safety
/// As `gb_bed_measure`; `bins` must be NULL (with `nbins == 0`) or point to `nbins` writable
/// `uint64_t` outside the bed; `out_total` must point to a writable `uint64_t`.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gb_bed_angle_histogram(
    bed: *const GbBed,
    def: *const GbMetricsDef,
    bins: *mut u64,
    nbins: usize,
    out_total: *mut u64,
) -> GbStatus {
    ptr::status((|| {
        // Safety: checked by `input`; readability is the caller's contract.
        let def = unsafe { ptr::input(def) }?;
        ptr::buffer(bins, nbins)?;
        let out_total = ptr::output(out_total)?;
        // Safety: forwarded contract.
        let (b, span) = unsafe { view(bed) }?;
        span.disjoint(bins.cast_const(), nbins)?;
        span.disjoint(out_total.cast_const(), 1)?;
        let tol = def.to_kernel()?.contact_tol;
        let total = if bins.is_null() {
            k::angle_histogram(&b, tol, &mut [])?
        } else {
            // Safety: `bins` is non-NULL, aligned, outside the bed, and points to `nbins`
            // writable `u64` (checks and contract); zeroing first makes them initialised
            // before the slice is formed.
            let bins = unsafe {
                core::ptr::write_bytes(bins, 0, nbins);
                core::slice::from_raw_parts_mut(bins, nbins)
            };
            k::angle_histogram(&b, tol, bins)?
        };
        // Safety: non-NULL, aligned, outside the bed (checked), writable (contract).
        unsafe { out_total.write(total) };
        Ok(())
    })())
}
