// SPDX-License-Identifier: MIT OR Apache-2.0
//! Compile-time layout checks of every struct C sees.
//!
//! Each line here has a twin in `tests/c_abi/layout.c` (`GB_CHECK_SIZE`/`GB_CHECK_OFFSET`,
//! i.e. `_Static_assert(sizeof/offsetof)`), and the Fortran module's `bind(C)` types are
//! measured against the same numbers by `tests/c_abi/layout.f90`. The test `layout_tables_agree`
//! (crate `granbed-tests`) parses both files and fails if the two lists differ, so a field
//! added on one side only cannot slip through. The numbers hold on every target granbed builds
//! for: 8-byte fields come first, so no padding appears whether `uint64_t` aligns to 8
//! (x86_64, Cortex-M) or to 4 (i686).

use crate::bed::{GbCounters, GbDisk};
use crate::cd::{
    GbBody, GbCdCounters, GbCdDef, GbCdInfo, GbContactForce, GbNetForce, GbRelaxSummary,
    GbRunSummary, GbStepStats,
};
use crate::def::GbBedDef;
use crate::metrics::{GbContact, GbMetrics, GbMetricsDef};
use crate::status::GbStatus;
use core::mem::{offset_of, size_of};

macro_rules! assert_size {
    ($t:ident, $n:expr) => {
        const _: () = assert!(size_of::<$t>() == $n, concat!("size of ", stringify!($t)));
    };
}

macro_rules! assert_offset {
    ($t:ident, $f:ident, $n:expr) => {
        const _: () = assert!(
            offset_of!($t, $f) == $n,
            concat!("offset of ", stringify!($t), ".", stringify!($f))
        );
    };
}

assert_size!(GbStatus, 4);

assert_size!(GbBedDef, 64);
assert_offset!(GbBedDef, width, 0);
assert_offset!(GbBedDef, radius, 8);
assert_offset!(GbBedDef, radius_max, 16);
assert_offset!(GbBedDef, base_radius, 24);
assert_offset!(GbBedDef, theta_c_deg, 32);
assert_offset!(GbBedDef, seed, 40);
assert_offset!(GbBedDef, grid_rows, 48);
assert_offset!(GbBedDef, lateral, 52);
assert_offset!(GbBedDef, bottom, 56);
assert_offset!(GbBedDef, cookie, 60);

assert_size!(GbMetricsDef, 24);
assert_offset!(GbMetricsDef, contact_tol, 0);
assert_offset!(GbMetricsDef, samples_per_d, 8);
assert_offset!(GbMetricsDef, band, 12);
assert_offset!(GbMetricsDef, cookie, 16);
assert_offset!(GbMetricsDef, reserved, 20);

assert_size!(GbDisk, 24);
assert_offset!(GbDisk, x, 0);
assert_offset!(GbDisk, y, 8);
assert_offset!(GbDisk, r, 16);

assert_size!(GbContact, 24);
assert_offset!(GbContact, nx, 0);
assert_offset!(GbContact, ny, 8);
assert_offset!(GbContact, i, 16);
assert_offset!(GbContact, j, 20);

assert_size!(GbCounters, 64);
assert_offset!(GbCounters, stuck_first, 0);
assert_offset!(GbCounters, stuck_after_fall, 8);
assert_offset!(GbCounters, stuck_second, 16);
assert_offset!(GbCounters, local_min, 24);
assert_offset!(GbCounters, floor, 32);
assert_offset!(GbCounters, rolled, 40);
assert_offset!(GbCounters, fell_off, 48);
assert_offset!(GbCounters, event_cap, 56);

assert_size!(GbMetrics, 328);
assert_offset!(GbMetrics, deposited, 0);
assert_offset!(GbMetrics, contacts, 8);
assert_offset!(GbMetrics, z, 16);
assert_offset!(GbMetrics, p, 24);
assert_offset!(GbMetrics, bulk_disks, 88);
assert_offset!(GbMetrics, z_bulk, 96);
assert_offset!(GbMetrics, p_bulk, 104);
assert_offset!(GbMetrics, fabric, 168);
assert_offset!(GbMetrics, anisotropy, 192);
assert_offset!(GbMetrics, theta_f_deg, 200);
assert_offset!(GbMetrics, rho, 208);
assert_offset!(GbMetrics, band_y0, 216);
assert_offset!(GbMetrics, band_y1, 224);
assert_offset!(GbMetrics, h_min, 232);
assert_offset!(GbMetrics, h_mean, 240);
assert_offset!(GbMetrics, h_max, 248);
assert_offset!(GbMetrics, counters, 256);
assert_offset!(GbMetrics, band_valid, 320);
assert_offset!(GbMetrics, reserved, 324);

assert_size!(GbCdDef, 216);
assert_offset!(GbCdDef, diameter_m, 0);
assert_offset!(GbCdDef, gravity, 8);
assert_offset!(GbCdDef, dt, 16);
assert_offset!(GbCdDef, v_max, 24);
assert_offset!(GbCdDef, theta, 32);
assert_offset!(GbCdDef, density, 40);
assert_offset!(GbCdDef, mu_s, 48);
assert_offset!(GbCdDef, alert_margin, 56);
assert_offset!(GbCdDef, push_out, 64);
assert_offset!(GbCdDef, tolerance, 72);
assert_offset!(GbCdDef, max_factor, 80);
assert_offset!(GbCdDef, relaxation, 88);
assert_offset!(GbCdDef, settle_speed, 96);
assert_offset!(GbCdDef, release_gap, 104);
assert_offset!(GbCdDef, rolling_radius, 112);
assert_offset!(GbCdDef, order, 116);
assert_offset!(GbCdDef, max_sweeps, 120);
assert_offset!(GbCdDef, cold_max_sweeps, 124);
assert_offset!(GbCdDef, check_interval, 128);
assert_offset!(GbCdDef, stall_sweeps, 132);
assert_offset!(GbCdDef, krylov, 136);
assert_offset!(GbCdDef, krylov_every, 140);
assert_offset!(GbCdDef, settle_steps, 144);
assert_offset!(GbCdDef, settle_max_steps, 148);
assert_offset!(GbCdDef, relax_max_steps, 152);
assert_offset!(GbCdDef, krylov_growth, 156);
assert_offset!(GbCdDef, touch, 160);
assert_offset!(GbCdDef, projection, 168);
assert_offset!(GbCdDef, projection_sweeps, 176);
assert_offset!(GbCdDef, closing, 180);
assert_offset!(GbCdDef, sleep_speed, 184);
assert_offset!(GbCdDef, wake, 192);
assert_offset!(GbCdDef, sleep_steps, 200);
assert_offset!(GbCdDef, preconditioner, 204);
assert_offset!(GbCdDef, cookie, 208);

assert_size!(GbStepStats, 72);
assert_offset!(GbStepStats, residual, 0);
assert_offset!(GbStepStats, residual_max, 8);
assert_offset!(GbStepStats, penetration_max, 16);
assert_offset!(GbStepStats, kinetic_energy, 24);
assert_offset!(GbStepStats, max_speed, 32);
assert_offset!(GbStepStats, sweeps, 40);
assert_offset!(GbStepStats, contacts, 44);
assert_offset!(GbStepStats, active, 48);
assert_offset!(GbStepStats, rolling, 52);
assert_offset!(GbStepStats, converged, 56);
assert_offset!(GbStepStats, stalled, 60);
assert_offset!(GbStepStats, clamped, 64);
assert_offset!(GbStepStats, reserved, 68);

assert_size!(GbRunSummary, 80);
assert_offset!(GbRunSummary, steps, 0);
assert_offset!(GbRunSummary, sweeps_mean, 8);
assert_offset!(GbRunSummary, residual_max, 16);
assert_offset!(GbRunSummary, penetration_max, 24);
assert_offset!(GbRunSummary, unconverged_steps, 32);
assert_offset!(GbRunSummary, settle_cap_hits, 40);
assert_offset!(GbRunSummary, sweeps, 48);
assert_offset!(GbRunSummary, residual_contact_max, 56);
assert_offset!(GbRunSummary, disks, 64);
assert_offset!(GbRunSummary, contacts_max, 72);

assert_size!(GbRelaxSummary, 120);
assert_offset!(GbRelaxSummary, run, 0);
assert_offset!(GbRelaxSummary, rho_before, 80);
assert_offset!(GbRelaxSummary, rho_after, 88);
assert_offset!(GbRelaxSummary, disp_max, 96);
assert_offset!(GbRelaxSummary, disp_mean, 104);
assert_offset!(GbRelaxSummary, settled, 112);
assert_offset!(GbRelaxSummary, reserved, 116);

assert_size!(GbCdCounters, 64);
assert_offset!(GbCdCounters, steps, 0);
assert_offset!(GbCdCounters, sweeps, 8);
assert_offset!(GbCdCounters, unconverged_steps, 16);
assert_offset!(GbCdCounters, stalled_steps, 24);
assert_offset!(GbCdCounters, speed_clamps, 32);
assert_offset!(GbCdCounters, settle_cap_hits, 40);
assert_offset!(GbCdCounters, released, 48);
assert_offset!(GbCdCounters, capacity_refusals, 56);

assert_size!(GbCdInfo, 56);
assert_offset!(GbCdInfo, alert_distance, 0);
assert_offset!(GbCdInfo, mu_r, 8);
assert_offset!(GbCdInfo, mass_mean, 16);
assert_offset!(GbCdInfo, contacts, 24);
assert_offset!(GbCdInfo, contact_capacity, 32);
assert_offset!(GbCdInfo, contacts_needed, 40);
assert_offset!(GbCdInfo, quiet_steps, 48);
assert_offset!(GbCdInfo, reserved, 52);

assert_size!(GbBody, 56);
assert_offset!(GbBody, vx, 0);
assert_offset!(GbBody, vy, 8);
assert_offset!(GbBody, w, 16);
assert_offset!(GbBody, angle, 24);
assert_offset!(GbBody, ux, 32);
assert_offset!(GbBody, uy, 40);
assert_offset!(GbBody, fixed, 48);
assert_offset!(GbBody, rest, 52);

assert_size!(GbContactForce, 64);
assert_offset!(GbContactForce, nx, 0);
assert_offset!(GbContactForce, ny, 8);
assert_offset!(GbContactForce, normal, 16);
assert_offset!(GbContactForce, tangential, 24);
assert_offset!(GbContactForce, torque, 32);
assert_offset!(GbContactForce, mobilisation, 40);
assert_offset!(GbContactForce, i, 48);
assert_offset!(GbContactForce, j, 52);
assert_offset!(GbContactForce, local_case, 56);
assert_offset!(GbContactForce, image, 60);

assert_size!(GbNetForce, 24);
assert_offset!(GbNetForce, fx, 0);
assert_offset!(GbNetForce, fy, 8);
assert_offset!(GbNetForce, torque, 16);

// The mirrors have the kernel's layouts, so a future zero-copy reader stays possible.
const _: () = assert!(size_of::<GbDisk>() == size_of::<kernel::Disk>());
const _: () = assert!(size_of::<GbCounters>() == size_of::<kernel::Counters>());
const _: () = assert!(size_of::<GbContact>() == size_of::<kernel::metrics::Contact>());
#[cfg(feature = "cd")]
mod cd_mirrors {
    use super::*;
    const _: () = assert!(size_of::<GbStepStats>() == size_of::<kernel::cd::StepStats>());
    const _: () = assert!(size_of::<GbRunSummary>() == size_of::<kernel::cd::RunSummary>());
    const _: () = assert!(size_of::<GbRelaxSummary>() == size_of::<kernel::cd::RelaxSummary>());
    const _: () = assert!(size_of::<GbCdCounters>() == size_of::<kernel::cd::CdCounters>());
    const _: () = assert!(size_of::<GbContactForce>() == size_of::<kernel::cd::ContactForce>());
}
