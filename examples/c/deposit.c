/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * deposit.c: deposit a critical-angle bed in a static buffer, print its metrics and state hash.
 *
 * The scene is the default definition (width 32, theta_c 30 degrees, seed 1) with 1000
 * deposited disks. The C++, Fortran and Rust drivers print the same lines for the same
 * scene, and the test suite checks that they agree to the last digit and hash bit.
 *
 *   cc -std=c99 -O2 -Iinclude examples/c/deposit.c target/release/libgranbed.a \
 *      -Wl,--gc-sections -o deposit && ./deposit [theta_c] [seed] [disks]
 */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "granbed.h"

/* 64 KiB, enough for the default scene (about 42 KiB); gb_bed_size() says exactly. An array of
 * uint64_t is 8-byte aligned, which is gb_bed_align() on x86_64 and Cortex-M. */
static uint64_t storage[8192];

/* Prints the failing call and its status text, then exits. */
static void check(GbStatus s, const char *what)
{
    if (s != GB_STATUS_OK) {
        fprintf(stderr, "%s: %s (status %u)\n", what, gb_status_string(s), (unsigned)s);
        exit(1);
    }
}

int main(int argc, char **argv)
{
    GbBedDef def = gb_bed_def_default();
    GbMetricsDef mdef = gb_metrics_def_default();
    size_t disks = 1000, base = 0, bytes = 0, len = 0;
    GbBed *bed = NULL;
    GbMetrics m;
    uint64_t hash = 0;
    int q;

    if (argc > 1) def.theta_c_deg = atof(argv[1]);
    if (argc > 2) def.seed = strtoull(argv[2], NULL, 10);
    if (argc > 3) disks = (size_t)strtoull(argv[3], NULL, 10);

    check(gb_bed_def_base_count(&def, &base), "gb_bed_def_base_count");
    check(gb_bed_size(&def, base + disks, &bytes), "gb_bed_size");
    if (bytes > sizeof storage || (uintptr_t)storage % gb_bed_align() != 0) {
        fprintf(stderr, "static buffer too small or misaligned: need %zu bytes\n", bytes);
        return 1;
    }
    check(gb_bed_init(storage, sizeof storage, &def, base + disks, &bed), "gb_bed_init");
    check(gb_bed_deposit(bed, disks), "gb_bed_deposit");
    check(gb_bed_measure(bed, &mdef, &m), "gb_bed_measure");
    check(gb_bed_state_hash(bed, &hash), "gb_bed_state_hash");
    check(gb_bed_len(bed, &len), "gb_bed_len");

    printf("granbed %s\n", gb_version());
    printf("scene width=%.9f theta_c=%.9f seed=%" PRIu64 " disks=%zu\n",
           def.width, def.theta_c_deg, def.seed, disks);
    printf("bed len=%zu base=%zu deposited=%" PRIu64 " contacts=%" PRIu64 " bulk=%" PRIu64 "\n",
           len, base, m.deposited, m.contacts, m.bulk_disks);
    printf("rho=%.9f z=%.9f z_bulk=%.9f\n", m.rho, m.z, m.z_bulk);
    printf("fabric xx=%.9f xy=%.9f yy=%.9f anisotropy=%.9f theta_f=%.9f\n",
           m.fabric[0], m.fabric[1], m.fabric[2], m.anisotropy, m.theta_f_deg);
    printf("envelope h_min=%.9f h_mean=%.9f h_max=%.9f\n", m.h_min, m.h_mean, m.h_max);
    printf("p");
    for (q = 0; q < 8; q++) printf(" %.9f", m.p[q]);
    printf("\n");
    printf("counters stuck_first=%" PRIu64 " stuck_after_fall=%" PRIu64
           " stuck_second=%" PRIu64 " local_min=%" PRIu64 " floor=%" PRIu64
           " rolled=%" PRIu64 " fell_off=%" PRIu64 " event_cap=%" PRIu64 "\n",
           m.counters.stuck_first, m.counters.stuck_after_fall, m.counters.stuck_second,
           m.counters.local_min, m.counters.floor, m.counters.rolled, m.counters.fell_off,
           m.counters.event_cap);
    printf("hash=0x%016" PRIX64 "\n", hash);
    check(gb_bed_deinit(bed), "gb_bed_deinit");
    return 0;
}
