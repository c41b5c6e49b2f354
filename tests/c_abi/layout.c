/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * layout.c: the size and every field offset of each struct of granbed.h, checked at compile
 * time with _Static_assert (so this file is C11) and printed at run time.
 *
 * GB_LAYOUT mirrors the const asserts of ffi/src/layout.rs line for line; the test
 * `layout_tables_agree` (crate granbed-tests) parses both and fails if they differ, and
 * compares this program's output with tests/c_abi/layout.f90's (the Fortran module's
 * bind(C) types), so C, Rust and Fortran agree on every byte.
 */
#include <stddef.h>
#include <stdio.h>

#include "granbed.h"

#define GB_LAYOUT(SIZE, OFFSET) \
    SIZE(GbStatus, 4)                       \
    SIZE(GbBedDef, 64)                      \
    OFFSET(GbBedDef, width, 0)              \
    OFFSET(GbBedDef, radius, 8)             \
    OFFSET(GbBedDef, radius_max, 16)        \
    OFFSET(GbBedDef, base_radius, 24)       \
    OFFSET(GbBedDef, theta_c_deg, 32)       \
    OFFSET(GbBedDef, seed, 40)              \
    OFFSET(GbBedDef, grid_rows, 48)         \
    OFFSET(GbBedDef, lateral, 52)           \
    OFFSET(GbBedDef, bottom, 56)            \
    OFFSET(GbBedDef, cookie, 60)            \
    SIZE(GbMetricsDef, 24)                  \
    OFFSET(GbMetricsDef, contact_tol, 0)    \
    OFFSET(GbMetricsDef, samples_per_d, 8)  \
    OFFSET(GbMetricsDef, band, 12)          \
    OFFSET(GbMetricsDef, cookie, 16)        \
    OFFSET(GbMetricsDef, reserved, 20)      \
    SIZE(GbDisk, 24)                        \
    OFFSET(GbDisk, x, 0)                    \
    OFFSET(GbDisk, y, 8)                    \
    OFFSET(GbDisk, r, 16)                   \
    SIZE(GbContact, 24)                     \
    OFFSET(GbContact, nx, 0)                \
    OFFSET(GbContact, ny, 8)                \
    OFFSET(GbContact, i, 16)                \
    OFFSET(GbContact, j, 20)                \
    SIZE(GbCounters, 64)                    \
    OFFSET(GbCounters, stuck_first, 0)      \
    OFFSET(GbCounters, stuck_after_fall, 8) \
    OFFSET(GbCounters, stuck_second, 16)    \
    OFFSET(GbCounters, local_min, 24)       \
    OFFSET(GbCounters, floor, 32)           \
    OFFSET(GbCounters, rolled, 40)          \
    OFFSET(GbCounters, fell_off, 48)        \
    OFFSET(GbCounters, event_cap, 56)       \
    SIZE(GbMetrics, 328)                    \
    OFFSET(GbMetrics, deposited, 0)         \
    OFFSET(GbMetrics, contacts, 8)          \
    OFFSET(GbMetrics, z, 16)                \
    OFFSET(GbMetrics, p, 24)                \
    OFFSET(GbMetrics, bulk_disks, 88)       \
    OFFSET(GbMetrics, z_bulk, 96)           \
    OFFSET(GbMetrics, p_bulk, 104)          \
    OFFSET(GbMetrics, fabric, 168)          \
    OFFSET(GbMetrics, anisotropy, 192)      \
    OFFSET(GbMetrics, theta_f_deg, 200)     \
    OFFSET(GbMetrics, rho, 208)             \
    OFFSET(GbMetrics, band_y0, 216)         \
    OFFSET(GbMetrics, band_y1, 224)         \
    OFFSET(GbMetrics, h_min, 232)           \
    OFFSET(GbMetrics, h_mean, 240)          \
    OFFSET(GbMetrics, h_max, 248)           \
    OFFSET(GbMetrics, counters, 256)        \
    OFFSET(GbMetrics, band_valid, 320)      \
    OFFSET(GbMetrics, reserved, 324)        \

#define GB_CHECK_SIZE(T, n) _Static_assert(sizeof(T) == (n), "size of " #T);
#define GB_CHECK_OFFSET(T, f, n) _Static_assert(offsetof(T, f) == (n), "offset of " #T "." #f);
GB_LAYOUT(GB_CHECK_SIZE, GB_CHECK_OFFSET)

#define GB_PRINT_SIZE(T, n) printf("%s size %zu\n", #T, sizeof(T));
#define GB_PRINT_OFFSET(T, f, n) printf("%s.%s %zu\n", #T, #f, offsetof(T, f));

int main(void)
{
    GB_LAYOUT(GB_PRINT_SIZE, GB_PRINT_OFFSET)
    return 0;
}
