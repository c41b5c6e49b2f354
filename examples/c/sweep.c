/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * sweep.c: sweep the critical angle theta_c and write one CSV row per (theta_c, seed) run.
 *
 *   sweep [-o FILE] [-n DISKS] [-s SEEDS] [THETA_FROM THETA_TO THETA_STEP]
 *
 * Defaults: 1000 disks, seeds 1..3, theta_c = 0, 10, ..., 90 degrees, CSV on stdout. The bed
 * memory comes from malloc (once, sized for the run) and is reused by gb_bed_init for every
 * run: the library itself never allocates.
 *
 *   cc -std=c99 -O2 -Iinclude examples/c/sweep.c target/release/libgranbed.a \
 *      -Wl,--gc-sections -o sweep && ./sweep -o sweep.csv
 */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granbed.h"

static int fail(GbStatus s, const char *what)
{
    fprintf(stderr, "%s: %s (status %u)\n", what, gb_status_string(s), (unsigned)s);
    return 1;
}

static void usage(void)
{
    fprintf(stderr, "usage: sweep [-o FILE] [-n DISKS] [-s SEEDS] [THETA_FROM THETA_TO THETA_STEP]\n");
}

int main(int argc, char **argv)
{
    const char *path = NULL;
    size_t disks = 1000, base = 0, bytes = 0;
    uint64_t seeds = 3, seed;
    double from = 0.0, to = 90.0, step = 10.0, theta;
    GbBedDef def = gb_bed_def_default();
    GbMetricsDef mdef = gb_metrics_def_default();
    FILE *out = stdout;
    void *mem;
    GbStatus s;
    int i, k, rc = 0;

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-o") == 0 && i + 1 < argc) {
            path = argv[++i];
        } else if (strcmp(argv[i], "-n") == 0 && i + 1 < argc) {
            disks = (size_t)strtoull(argv[++i], NULL, 10);
        } else if (strcmp(argv[i], "-s") == 0 && i + 1 < argc) {
            seeds = strtoull(argv[++i], NULL, 10);
        } else if (i + 2 < argc && argv[i][0] != '-') {
            from = atof(argv[i]);
            to = atof(argv[i + 1]);
            step = atof(argv[i + 2]);
            i += 2;
        } else {
            usage();
            return 2;
        }
    }
    if (!(step > 0.0)) {
        usage();
        return 2;
    }

    /* Every run has the same width and radii, so the same size: one buffer serves them all. */
    s = gb_bed_def_base_count(&def, &base);
    if (s != GB_STATUS_OK) return fail(s, "gb_bed_def_base_count");
    s = gb_bed_size(&def, base + disks, &bytes);
    if (s != GB_STATUS_OK) return fail(s, "gb_bed_size");
    mem = malloc(bytes); /* malloc's alignment (16 on x86_64) >= gb_bed_align() */
    if (mem == NULL) {
        fprintf(stderr, "out of memory (%zu bytes)\n", bytes);
        return 1;
    }
    if (path != NULL && (out = fopen(path, "w")) == NULL) {
        perror(path);
        free(mem);
        return 1;
    }

    fprintf(out, "theta_c,seed,deposited,contacts,rho,z,z_bulk,anisotropy,theta_f,h_mean,hash\n");
    for (k = 0; rc == 0 && (theta = from + k * step) <= to + 1e-9; k++) {
        for (seed = 1; seed <= seeds; seed++) {
            GbBed *bed = NULL;
            GbMetrics m;
            uint64_t hash = 0;
            def.theta_c_deg = theta;
            def.seed = seed;
            if ((s = gb_bed_init(mem, bytes, &def, base + disks, &bed)) != GB_STATUS_OK ||
                (s = gb_bed_deposit(bed, disks)) != GB_STATUS_OK ||
                (s = gb_bed_measure(bed, &mdef, &m)) != GB_STATUS_OK ||
                (s = gb_bed_state_hash(bed, &hash)) != GB_STATUS_OK) {
                rc = fail(s, "run");
                break;
            }
            fprintf(out, "%.6f,%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,0x%016" PRIX64 "\n",
                    theta, seed, m.deposited, m.contacts, m.rho, m.z, m.z_bulk, m.anisotropy,
                    m.theta_f_deg, m.h_mean, hash);
        }
    }
    if (out != stdout && fclose(out) != 0) {
        perror(path);
        rc = 1;
    }
    free(mem);
    return rc;
}
