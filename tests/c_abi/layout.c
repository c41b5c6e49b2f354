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
    SIZE(GbStatus, 4)                           \
    SIZE(GbBedDef, 64)                          \
    OFFSET(GbBedDef, width, 0)                  \
    OFFSET(GbBedDef, radius, 8)                 \
    OFFSET(GbBedDef, radius_max, 16)            \
    OFFSET(GbBedDef, base_radius, 24)           \
    OFFSET(GbBedDef, theta_c_deg, 32)           \
    OFFSET(GbBedDef, seed, 40)                  \
    OFFSET(GbBedDef, grid_rows, 48)             \
    OFFSET(GbBedDef, lateral, 52)               \
    OFFSET(GbBedDef, bottom, 56)                \
    OFFSET(GbBedDef, cookie, 60)                \
    SIZE(GbMetricsDef, 24)                      \
    OFFSET(GbMetricsDef, contact_tol, 0)        \
    OFFSET(GbMetricsDef, samples_per_d, 8)      \
    OFFSET(GbMetricsDef, band, 12)              \
    OFFSET(GbMetricsDef, cookie, 16)            \
    OFFSET(GbMetricsDef, reserved, 20)          \
    SIZE(GbDisk, 24)                            \
    OFFSET(GbDisk, x, 0)                        \
    OFFSET(GbDisk, y, 8)                        \
    OFFSET(GbDisk, r, 16)                       \
    SIZE(GbContact, 24)                         \
    OFFSET(GbContact, nx, 0)                    \
    OFFSET(GbContact, ny, 8)                    \
    OFFSET(GbContact, i, 16)                    \
    OFFSET(GbContact, j, 20)                    \
    SIZE(GbCounters, 64)                        \
    OFFSET(GbCounters, stuck_first, 0)          \
    OFFSET(GbCounters, stuck_after_fall, 8)     \
    OFFSET(GbCounters, stuck_second, 16)        \
    OFFSET(GbCounters, local_min, 24)           \
    OFFSET(GbCounters, floor, 32)               \
    OFFSET(GbCounters, rolled, 40)              \
    OFFSET(GbCounters, fell_off, 48)            \
    OFFSET(GbCounters, event_cap, 56)           \
    SIZE(GbMetrics, 328)                        \
    OFFSET(GbMetrics, deposited, 0)             \
    OFFSET(GbMetrics, contacts, 8)              \
    OFFSET(GbMetrics, z, 16)                    \
    OFFSET(GbMetrics, p, 24)                    \
    OFFSET(GbMetrics, bulk_disks, 88)           \
    OFFSET(GbMetrics, z_bulk, 96)               \
    OFFSET(GbMetrics, p_bulk, 104)              \
    OFFSET(GbMetrics, fabric, 168)              \
    OFFSET(GbMetrics, anisotropy, 192)          \
    OFFSET(GbMetrics, theta_f_deg, 200)         \
    OFFSET(GbMetrics, rho, 208)                 \
    OFFSET(GbMetrics, band_y0, 216)             \
    OFFSET(GbMetrics, band_y1, 224)             \
    OFFSET(GbMetrics, h_min, 232)               \
    OFFSET(GbMetrics, h_mean, 240)              \
    OFFSET(GbMetrics, h_max, 248)               \
    OFFSET(GbMetrics, counters, 256)            \
    OFFSET(GbMetrics, band_valid, 320)          \
    OFFSET(GbMetrics, reserved, 324)            \
    SIZE(GbCdDef, 216)                          \
    OFFSET(GbCdDef, diameter_m, 0)              \
    OFFSET(GbCdDef, gravity, 8)                 \
    OFFSET(GbCdDef, dt, 16)                     \
    OFFSET(GbCdDef, v_max, 24)                  \
    OFFSET(GbCdDef, theta, 32)                  \
    OFFSET(GbCdDef, density, 40)                \
    OFFSET(GbCdDef, mu_s, 48)                   \
    OFFSET(GbCdDef, alert_margin, 56)           \
    OFFSET(GbCdDef, push_out, 64)               \
    OFFSET(GbCdDef, tolerance, 72)              \
    OFFSET(GbCdDef, max_factor, 80)             \
    OFFSET(GbCdDef, relaxation, 88)             \
    OFFSET(GbCdDef, settle_speed, 96)           \
    OFFSET(GbCdDef, release_gap, 104)           \
    OFFSET(GbCdDef, rolling_radius, 112)        \
    OFFSET(GbCdDef, order, 116)                 \
    OFFSET(GbCdDef, max_sweeps, 120)            \
    OFFSET(GbCdDef, cold_max_sweeps, 124)       \
    OFFSET(GbCdDef, check_interval, 128)        \
    OFFSET(GbCdDef, stall_sweeps, 132)          \
    OFFSET(GbCdDef, krylov, 136)                \
    OFFSET(GbCdDef, krylov_every, 140)          \
    OFFSET(GbCdDef, settle_steps, 144)          \
    OFFSET(GbCdDef, settle_max_steps, 148)      \
    OFFSET(GbCdDef, relax_max_steps, 152)       \
    OFFSET(GbCdDef, krylov_growth, 156)         \
    OFFSET(GbCdDef, touch, 160)                 \
    OFFSET(GbCdDef, projection, 168)            \
    OFFSET(GbCdDef, projection_sweeps, 176)     \
    OFFSET(GbCdDef, closing, 180)               \
    OFFSET(GbCdDef, sleep_speed, 184)           \
    OFFSET(GbCdDef, wake, 192)                  \
    OFFSET(GbCdDef, sleep_steps, 200)           \
    OFFSET(GbCdDef, preconditioner, 204)        \
    OFFSET(GbCdDef, cookie, 208)                \
    SIZE(GbStepStats, 72)                       \
    OFFSET(GbStepStats, residual, 0)            \
    OFFSET(GbStepStats, residual_max, 8)        \
    OFFSET(GbStepStats, penetration_max, 16)    \
    OFFSET(GbStepStats, kinetic_energy, 24)     \
    OFFSET(GbStepStats, max_speed, 32)          \
    OFFSET(GbStepStats, sweeps, 40)             \
    OFFSET(GbStepStats, contacts, 44)           \
    OFFSET(GbStepStats, active, 48)             \
    OFFSET(GbStepStats, rolling, 52)            \
    OFFSET(GbStepStats, converged, 56)          \
    OFFSET(GbStepStats, stalled, 60)            \
    OFFSET(GbStepStats, clamped, 64)            \
    OFFSET(GbStepStats, reserved, 68)           \
    SIZE(GbRunSummary, 80)                      \
    OFFSET(GbRunSummary, steps, 0)              \
    OFFSET(GbRunSummary, sweeps_mean, 8)        \
    OFFSET(GbRunSummary, residual_max, 16)      \
    OFFSET(GbRunSummary, penetration_max, 24)   \
    OFFSET(GbRunSummary, unconverged_steps, 32) \
    OFFSET(GbRunSummary, settle_cap_hits, 40)   \
    OFFSET(GbRunSummary, sweeps, 48)            \
    OFFSET(GbRunSummary, residual_contact_max, 56) \
    OFFSET(GbRunSummary, disks, 64)             \
    OFFSET(GbRunSummary, contacts_max, 72)      \
    SIZE(GbRelaxSummary, 120)                   \
    OFFSET(GbRelaxSummary, run, 0)              \
    OFFSET(GbRelaxSummary, rho_before, 80)      \
    OFFSET(GbRelaxSummary, rho_after, 88)       \
    OFFSET(GbRelaxSummary, disp_max, 96)        \
    OFFSET(GbRelaxSummary, disp_mean, 104)      \
    OFFSET(GbRelaxSummary, settled, 112)        \
    OFFSET(GbRelaxSummary, reserved, 116)       \
    SIZE(GbCdCounters, 64)                      \
    OFFSET(GbCdCounters, steps, 0)              \
    OFFSET(GbCdCounters, sweeps, 8)             \
    OFFSET(GbCdCounters, unconverged_steps, 16) \
    OFFSET(GbCdCounters, stalled_steps, 24)     \
    OFFSET(GbCdCounters, speed_clamps, 32)      \
    OFFSET(GbCdCounters, settle_cap_hits, 40)   \
    OFFSET(GbCdCounters, released, 48)          \
    OFFSET(GbCdCounters, capacity_refusals, 56) \
    SIZE(GbCdInfo, 56)                          \
    OFFSET(GbCdInfo, alert_distance, 0)         \
    OFFSET(GbCdInfo, mu_r, 8)                   \
    OFFSET(GbCdInfo, mass_mean, 16)             \
    OFFSET(GbCdInfo, contacts, 24)              \
    OFFSET(GbCdInfo, contact_capacity, 32)      \
    OFFSET(GbCdInfo, contacts_needed, 40)       \
    OFFSET(GbCdInfo, quiet_steps, 48)           \
    OFFSET(GbCdInfo, reserved, 52)              \
    SIZE(GbBody, 56)                            \
    OFFSET(GbBody, vx, 0)                       \
    OFFSET(GbBody, vy, 8)                       \
    OFFSET(GbBody, w, 16)                       \
    OFFSET(GbBody, angle, 24)                   \
    OFFSET(GbBody, ux, 32)                      \
    OFFSET(GbBody, uy, 40)                      \
    OFFSET(GbBody, fixed, 48)                   \
    OFFSET(GbBody, rest, 52)                    \
    SIZE(GbContactForce, 64)                    \
    OFFSET(GbContactForce, nx, 0)               \
    OFFSET(GbContactForce, ny, 8)               \
    OFFSET(GbContactForce, normal, 16)          \
    OFFSET(GbContactForce, tangential, 24)      \
    OFFSET(GbContactForce, torque, 32)          \
    OFFSET(GbContactForce, mobilisation, 40)    \
    OFFSET(GbContactForce, i, 48)               \
    OFFSET(GbContactForce, j, 52)               \
    OFFSET(GbContactForce, local_case, 56)      \
    OFFSET(GbContactForce, image, 60)           \
    SIZE(GbNetForce, 24)                        \
    OFFSET(GbNetForce, fx, 0)                   \
    OFFSET(GbNetForce, fy, 8)                   \
    OFFSET(GbNetForce, torque, 16)              \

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
