/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * main.c: the critical-angle scene of firmware/src/bin/ca_metrics.rs, through the C ABI, on an
 * emulated Cortex-M4F (mps2-an386): deposits 300 disks over the 32-disk base in a static
 * buffer, measures them and prints the metrics and the state hash over semihosting (newlib's
 * rdimon), then returns 0 from main (QEMU exits 0). Built by build.sh with arm-none-eabi-gcc
 * against the thumbv7em-none-eabihf libgranbed.a; kernel/tests/firmware_qemu.rs runs it and
 * requires the host's hash and metrics.
 *
 * Only integers are printed (parts per million; the hash as two 32-bit halves), so neither
 * newlib's float printf nor its long long support is needed.
 */
#include <stdint.h>
#include <stdio.h>

#include "granbed.h"

#define THETA_C_DEG 30
#define SEED 1
#define DEPOSITED 300

/* 32 KiB, 8-byte aligned (gb_bed_align() on Cortex-M); gb_bed_size() says what the bed uses. */
static uint64_t storage[4096];

static int ok(GbStatus s, const char *what)
{
    if (s != GB_STATUS_OK) {
        printf("%s: %s (status %u)\n", what, gb_status_string(s), (unsigned)s);
        return 0;
    }
    return 1;
}

/* Truncates towards zero like Rust's `as i64` (every printed value fits in 32 bits). */
static long ppm(double v)
{
    return (long)(v * 1e6);
}

int main(void)
{
    GbBedDef def = gb_bed_def_default();
    GbMetricsDef mdef = gb_metrics_def_default();
    size_t base = 0, bytes = 0;
    GbBed *bed = NULL;
    GbMetrics m;
    uint64_t h = 0;

    def.theta_c_deg = THETA_C_DEG;
    def.seed = SEED;
    if (!ok(gb_bed_def_base_count(&def, &base), "gb_bed_def_base_count")) return 1;
    if (!ok(gb_bed_size(&def, base + DEPOSITED, &bytes), "gb_bed_size")) return 1;
    if (bytes > sizeof storage) {
        printf("static buffer too small: need %lu bytes\n", (unsigned long)bytes);
        return 1;
    }
    if (!ok(gb_bed_init(storage, sizeof storage, &def, base + DEPOSITED, &bed), "gb_bed_init")) return 1;
    if (!ok(gb_bed_deposit(bed, DEPOSITED), "gb_bed_deposit")) return 1;
    if (!ok(gb_bed_measure(bed, &mdef, &m), "gb_bed_measure")) return 1;
    if (!ok(gb_bed_state_hash(bed, &h), "gb_bed_state_hash")) return 1;
    printf("scene theta_c_deg=%d seed=%d deposited=%d width=%ld\n", THETA_C_DEG, SEED, DEPOSITED,
           (long)def.width);
    printf("metrics rho_ppm=%ld z_ppm=%ld a_ppm=%ld theta_f_udeg=%ld contacts=%lu bytes=%lu\n",
           ppm(m.rho), ppm(m.z), ppm(m.anisotropy), ppm(m.theta_f_deg), (unsigned long)m.contacts,
           (unsigned long)bytes);
    printf("hash=0x%08lx%08lx\n", (unsigned long)(h >> 32), (unsigned long)(h & 0xffffffffu));
    if (!ok(gb_bed_deinit(bed), "gb_bed_deinit")) return 1;
    return 0;
}
