/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * cd.c: a contact-dynamics (CD) bed through libgranbed.a: CD deposition of a small bed, a few
 * more time steps, then the solid fraction, the solver's record, the contact forces and the
 * state hash.
 *
 * The default scene is the CD golden scene of docs/determinism.md: width 8, theta_c 30 degrees,
 * seed 7, 30 disks released one at a time, then 10 steps. The C++, Fortran and Rust drivers
 * print the same lines for the same scene, and the test suite checks that they agree to the
 * last digit and hash bit.
 *
 *   cc -std=c99 -O2 -Iinclude examples/c/cd.c target/release/libgranbed.a \
 *      -Wl,--gc-sections -o cd && ./cd [width] [theta_c] [seed] [disks] [steps]
 */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "granbed.h"

/* Prints the failing call and its status text, then exits. */
static void check(GbStatus s, const char *what)
{
    if (s != GB_STATUS_OK) {
        fprintf(stderr, "%s: %s (status %u)\n", what, gb_status_string(s), (unsigned)s);
        exit(1);
    }
}

static double dabs(double x) { return x < 0 ? -x : x; }

int main(int argc, char **argv)
{
    GbBedDef def = gb_bed_def_default();
    GbCdDef cdef = gb_cd_def_default();
    GbMetricsDef mdef = gb_metrics_def_default();
    size_t disks = 30, steps = 10, base = 0, cap = 0, ccap = 0, bytes = 0, len = 0;
    size_t nforces = 0, nbodies = 0, nnet = 0, bearing = 0, k;
    void *mem = NULL;
    GbCdBed *bed = NULL;
    const GbBed *view = NULL;
    GbRunSummary dep;
    GbStepStats last;
    GbCdCounters cnt;
    GbMetrics m;
    GbContactForce *forces = NULL;
    GbBody *bodies = NULL;
    GbNetForce *net = NULL;
    double sum_normal = 0, net_max = 0;
    uint64_t hash = 0;

    def.width = 8;
    def.seed = 7;
    if (argc > 1) def.width = atof(argv[1]);
    if (argc > 2) def.theta_c_deg = atof(argv[2]);
    if (argc > 3) def.seed = strtoull(argv[3], NULL, 10);
    if (argc > 4) disks = (size_t)strtoull(argv[4], NULL, 10);
    if (argc > 5) steps = (size_t)strtoull(argv[5], NULL, 10);
    /* The bottom-70 % band: the standard band is empty in beds this thin. */
    mdef.band = GB_BAND_BOTTOM70;

    /* Memory: the exact size for base + disks disks and 3 N + 64 contacts, from malloc
     * (aligned for any standard type, so at least gb_cd_align()). */
    check(gb_bed_def_base_count(&def, &base), "gb_bed_def_base_count");
    cap = base + disks;
    ccap = 3 * cap + 64;
    check(gb_cd_size(&def, &cdef, cap, ccap, &bytes), "gb_cd_size");
    mem = malloc(bytes);
    if (mem == NULL || (uintptr_t)mem % gb_cd_align() != 0) {
        fprintf(stderr, "no aligned memory for %zu bytes\n", bytes);
        return 1;
    }
    check(gb_cd_init(mem, bytes, &def, &cdef, cap, ccap, 0, &bed), "gb_cd_init");

    check(gb_cd_deposit(bed, disks, &dep), "gb_cd_deposit");
    for (k = 0; k < steps; k++) check(gb_cd_step(bed, &last), "gb_cd_step");
    check(gb_cd_last_step(bed, &last), "gb_cd_last_step");
    check(gb_cd_counters(bed, &cnt), "gb_cd_counters");

    /* The critical-angle readers work on the bed part of a CD bed. */
    check(gb_cd_as_bed(bed, &view), "gb_cd_as_bed");
    check(gb_bed_len(view, &len), "gb_bed_len");
    check(gb_bed_measure(view, &mdef, &m), "gb_bed_measure");

    /* Contact forces, bodies and net forces: query the count, then read. */
    check(gb_cd_forces(bed, NULL, 0, &nforces), "gb_cd_forces");
    check(gb_cd_bodies(bed, NULL, 0, &nbodies), "gb_cd_bodies");
    forces = malloc((nforces ? nforces : 1) * sizeof *forces);
    bodies = malloc(nbodies * sizeof *bodies);
    net = malloc(nbodies * sizeof *net);
    if (forces == NULL || bodies == NULL || net == NULL) return 1;
    check(gb_cd_forces(bed, forces, nforces, &nforces), "gb_cd_forces");
    check(gb_cd_bodies(bed, bodies, nbodies, &nbodies), "gb_cd_bodies");
    check(gb_cd_net_forces(bed, net, nbodies, &nnet), "gb_cd_net_forces");
    check(gb_cd_force_bearing(bed, 1e-6, &bearing), "gb_cd_force_bearing");
    for (k = 0; k < nforces; k++) sum_normal += forces[k].normal;
    for (k = 0; k < nnet; k++) {
        if (bodies[k].fixed) continue;
        if (dabs(net[k].fx) > net_max) net_max = dabs(net[k].fx);
        if (dabs(net[k].fy) > net_max) net_max = dabs(net[k].fy);
        if (dabs(net[k].torque) > net_max) net_max = dabs(net[k].torque);
    }
    check(gb_cd_state_hash(bed, &hash), "gb_cd_state_hash");

    printf("granbed %s cd\n", gb_version());
    printf("scene width=%.9f theta_c=%.9f seed=%" PRIu64 " disks=%zu steps=%zu\n", def.width,
           def.theta_c_deg, def.seed, disks, steps);
    printf("deposit steps=%" PRIu64 " unconverged=%" PRIu64 " settle_cap_hits=%" PRIu64
           " disks=%" PRIu64 "\n",
           dep.steps, dep.unconverged_steps, dep.settle_cap_hits, dep.disks);
    if (m.band_valid)
        printf("bed len=%zu rho=%.9f\n", len, m.rho);
    else
        printf("bed len=%zu rho=none\n", len);
    printf("last contacts=%u active=%u rolling=%u converged=%u kinetic_energy=%.9f"
           " penetration_max=%.9f\n",
           last.contacts, last.active, last.rolling, last.converged, last.kinetic_energy,
           last.penetration_max);
    printf("forces count=%zu force_bearing=%zu sum_normal=%.9f net_max=%.9f\n", nforces, bearing,
           sum_normal, net_max);
    printf("counters steps=%" PRIu64 " sweeps=%" PRIu64 " unconverged=%" PRIu64
           " stalled=%" PRIu64 " speed_clamps=%" PRIu64 " settle_cap_hits=%" PRIu64
           " released=%" PRIu64 "\n",
           cnt.steps, cnt.sweeps, cnt.unconverged_steps, cnt.stalled_steps, cnt.speed_clamps,
           cnt.settle_cap_hits, cnt.released);
    printf("hash=0x%016" PRIX64 "\n", hash);

    check(gb_cd_deinit(bed), "gb_cd_deinit");
    free(net);
    free(bodies);
    free(forces);
    free(mem);
    return 0;
}
