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

// The mirrors have the kernel's layouts, so a future zero-copy reader stays possible.
const _: () = assert!(size_of::<GbDisk>() == size_of::<kernel::Disk>());
const _: () = assert!(size_of::<GbCounters>() == size_of::<kernel::Counters>());
const _: () = assert!(size_of::<GbContact>() == size_of::<kernel::metrics::Contact>());
