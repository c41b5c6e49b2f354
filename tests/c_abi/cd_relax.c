/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * cd_relax.c: relaxation of a critical-angle bed by contact dynamics through the C ABI.
 * gb_cd_init deposits `disks` disks by the critical-angle model (ca_disks), gb_cd_relax runs
 * it until settled; prints the run's counts, every disk's displacement as the 16 hex digits of
 * its bit pattern, and the CD state hash. The test `cd_relax_matches_rust` compares this with
 * the same relaxation through the kernel's Rust API (granbed_tests::cd_relax_report).
 *
 *   ./cd_relax [width] [theta_c] [seed] [disks]
 */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granbed.h"
#include "check.h"

int main(int argc, char **argv)
{
    GbBedDef def = gb_bed_def_default();
    GbCdDef cdef = gb_cd_def_default();
    size_t disks = 30, base = 0, cap = 0, ccap = 0, bytes = 0, len = 0, k;
    void *mem;
    GbCdBed *bed = NULL;
    const GbBed *view = NULL;
    GbRelaxSummary s;
    double *disp;
    uint64_t hash = 0;

    def.width = 8;
    def.seed = 7;
    if (argc > 1) def.width = atof(argv[1]);
    if (argc > 2) def.theta_c_deg = atof(argv[2]);
    if (argc > 3) def.seed = strtoull(argv[3], NULL, 10);
    if (argc > 4) disks = (size_t)strtoull(argv[4], NULL, 10);

    OK(gb_bed_def_base_count(&def, &base));
    cap = base + disks;
    ccap = 3 * cap + 64;
    OK(gb_cd_size(&def, &cdef, cap, ccap, &bytes));
    mem = malloc(bytes);
    disp = malloc(cap * sizeof *disp);
    if (mem == NULL || disp == NULL) return 1;
    OK(gb_cd_init(mem, bytes, &def, &cdef, cap, ccap, disks, &bed));
    OK(gb_cd_as_bed(bed, &view));
    OK(gb_bed_len(view, &len));
    /* Written only on success: fill with a pattern the relaxation must overwrite. */
    memset(disp, 0xAB, cap * sizeof *disp);
    OK(gb_cd_relax(bed, disp, cap, &s));
    OK(gb_cd_state_hash(bed, &hash));

    printf("relax len=%zu steps=%" PRIu64 " unconverged=%" PRIu64 " settled=%u\n", len,
           s.run.steps, s.run.unconverged_steps, s.settled);
    for (k = 0; k < len; k++) {
        uint64_t bits;
        memcpy(&bits, &disp[k], sizeof bits);
        printf("%zu %016" PRIX64 "\n", k, bits);
    }
    printf("hash=0x%016" PRIX64 "\n", hash);
    OK(gb_cd_deinit(bed));
    free(disp);
    free(mem);
    return 0;
}
