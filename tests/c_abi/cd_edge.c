/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * cd_edge.c: contact-dynamics inputs at the edge of validity through the C ABI (issue 6);
 * edge.c is its critical-angle twin, cd_bad_input.c covers the invalid inputs.
 *
 * Zero-width and one-disk-wide beds; disk capacity 0 and 1 (and equal to the base count);
 * contact capacity 0, 1, one short of what a step needs, and exactly that; a single free disk
 * that falls and settles (its final position checked against the critical-angle model of the
 * same drop, i.e. against the geometry); gb_cd_relax of a bed with no free disk; stepping with
 * no free disk; gb_cd_deposit(0); parameters at the edges of their documented ranges
 * (kernel/src/cd/def.rs, docs/cd.md section 2): the last accepted value works and gives a
 * checked result, the first refused one returns the documented status with the bed unchanged
 * (gb_cd_state_hash before and after). Every CD figure checked here follows from the geometry
 * or from the scheme's formulas, never from a pinned run.
 *
 * Run by the test `cd_edge_inputs_under_sanitizers` (tests/c_abi/cd_edge.rs), compiled with
 * -std=c99 -Wall -Wextra -Wpedantic -Werror and -fsanitize=address,undefined. Prints one
 * "ok <case>" line per case and "cd_edge: N cases passed"; exits 1 on the first failure.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granbed.h"
#include "check.h"

#define WORDS 65536 /* 512 KiB per buffer */

static uint64_t mem_a[WORDS], mem_b[WORDS], mem_c[WORDS];

/* The bed-unit gravity and velocity barrier of a definition (docs/cd.md: g / d, v_max / d). */
static double g_b(const GbCdDef *c) { return c->gravity / c->diameter_m; }
static double v_b(const GbCdDef *c) { return c->v_max / c->diameter_m; }

/* The documented alert distance (docs/cd.md section 3):
 * 2 h ((1 - theta) v_max + theta (v_max + g h)) + alert_margin, in d. */
static double alert_of(const GbCdDef *c)
{
    double h = c->dt, v = v_b(c), g = g_b(c);
    return 2.0 * h * ((1.0 - c->theta) * v + c->theta * (v + g * h)) + c->alert_margin;
}

static uint64_t cd_hash(const GbCdBed *b)
{
    uint64_t h = 0;
    OK(gb_cd_state_hash(b, &h));
    return h;
}

static const GbBed *view(const GbCdBed *b)
{
    const GbBed *v = NULL;
    OK(gb_cd_as_bed(b, &v));
    return v;
}

static uint64_t bed_hash(const GbCdBed *b)
{
    uint64_t h = 0;
    OK(gb_bed_state_hash(view(b), &h));
    return h;
}

static size_t len_of(const GbCdBed *b)
{
    size_t n = 0;
    OK(gb_bed_len(view(b), &n));
    return n;
}

/* Disk k of a bed. */
static GbDisk disk_of(const GbBed *b, size_t k)
{
    static GbDisk d[256];
    size_t n = 0;
    OK(gb_bed_disks(b, d, 256, &n));
    REQUIRE(k < n);
    return d[k];
}

static GbBody body_of(const GbCdBed *b, size_t k)
{
    static GbBody d[256];
    size_t n = 0;
    OK(gb_cd_bodies(b, d, 256, &n));
    REQUIRE(k < n);
    return d[k];
}

/* A CD bed in `mem` (a 512 KiB buffer). */
static GbCdBed *make(uint64_t *mem, const GbBedDef *def, const GbCdDef *cdef, size_t cap,
                     size_t ccap, size_t ca_disks)
{
    size_t bytes = 0;
    GbCdBed *b = NULL;
    OK(gb_cd_size(def, cdef, cap, ccap, &bytes));
    REQUIRE(bytes <= sizeof mem_a);
    OK(gb_cd_init(mem, bytes, def, cdef, cap, ccap, ca_disks, &b));
    REQUIRE((void *)b == (void *)mem);
    return b;
}

static GbBedDef row_def(double width, double theta_c, uint64_t seed)
{
    GbBedDef d = gb_bed_def_default();
    d.width = width;
    d.theta_c_deg = theta_c;
    d.seed = seed;
    return d;
}

static GbBedDef floor_def(double width, double theta_c, uint64_t seed)
{
    GbBedDef d = row_def(width, theta_c, seed);
    d.bottom = GB_BOTTOM_FLOOR;
    return d;
}

static size_t base_of(const GbBedDef *d)
{
    size_t n = 0;
    OK(gb_bed_def_base_count(d, &n));
    return n;
}

/* The first deposited disk of `def` by the critical-angle model (the same drop as CD's). */
static GbDisk ca_first(const GbBedDef *def)
{
    GbBed *b = NULL;
    size_t base = base_of(def);
    GbDisk d;
    OK(gb_bed_init(mem_c, sizeof mem_c, def, base + 1, &b));
    OK(gb_bed_deposit(b, 1));
    d = disk_of(b, base);
    OK(gb_bed_deinit(b));
    return d;
}

/* Distance of (x, y) from base disk k of a periodic row of width w (centres (k + 1/2, 0)). */
static double dist_base(double x, double y, double k, double w)
{
    double dx = x - (k + 0.5);
    dx -= w * floor(dx / w + 0.5);
    return sqrt(dx * dx + y * y);
}

/* One free disk deposited by CD on a fresh bed of `def`; returns it, checks the run. */
static GbDisk cd_single(const GbBedDef *def, const GbCdDef *cdef, GbRunSummary *run)
{
    size_t base = base_of(def);
    GbCdBed *b = make(mem_a, def, cdef, base + 1, 3 * (base + 1) + 64, 0);
    GbCdCounters c;
    GbDisk d;
    OK(gb_cd_deposit(b, 1, run));
    OK(gb_cd_counters(b, &c));
    REQUIRE(run->disks == 1 && c.released == 1 && run->steps == c.steps);
    REQUIRE(run->unconverged_steps == c.unconverged_steps);
    REQUIRE(run->settle_cap_hits == c.settle_cap_hits);
    d = disk_of(view(b), base);
    REQUIRE(isfinite(d.x) && isfinite(d.y));
    OK(gb_cd_deinit(b));
    return d;
}

/* A single disk on a periodic base row rests where the critical-angle model puts it: the
 * landing point of its drop (theta_c 90: it cannot roll) or the pocket it rolls into, to within
 * the free flight of the impact step, h (1 - theta) v_max (the theta-scheme moves the disk by
 * h (1 - theta) V_k before the contact law acts on V_k+1: 0.045 d with the defaults); and it
 * touches the base (distance 1 d to within 1e-5 d, the final-overlap bound of docs/cd.md). */
static void single_on_row(double theta_c, double sin_theta_c, uint64_t seed)
{
    GbBedDef def = row_def(8.0, theta_c, seed), d90 = row_def(8.0, 90.0, seed);
    GbCdDef cdef = gb_cd_def_default();
    GbRunSummary run;
    GbDisk ca = ca_first(&def), drop = ca_first(&d90), cd = cd_single(&def, &cdef, &run);
    /* Where the drop lands on its base disk (the theta_c 90 bed stops there): offset dx from
     * the base centre, the sine of the landing angle (|dx| <= 1/2 on a contiguous row: every
     * landing is within 30 degrees). The scene must not sit on the stick threshold
     * |dx| = sin theta_c (+-0.03 is about +-2 degrees), or CA and CD could disagree
     * legitimately. (sin theta_c is passed in: the link line of the tests has no libm.) */
    double dx = drop.x - floor(drop.x) - 0.5;
    printf("  single disk, theta_c %g, seed %u: landing offset %.4f, CA (%.6f, %.6f), "
           "CD (%.6f, %.6f), %u steps\n",
           theta_c, (unsigned)seed, dx, ca.x, ca.y, cd.x, cd.y, (unsigned)run.steps);
    if (theta_c < 90.0) REQUIRE(fabs(fabs(dx) - sin_theta_c) > 0.03);
    double tol = cdef.dt * (1.0 - cdef.theta) * v_b(&cdef);
    CHECK(fabs(cd.x - ca.x) < tol && fabs(cd.y - ca.y) < tol);
    /* In contact with the base: 1 d from the nearest base disk. */
    CHECK(fabs(dist_base(cd.x, cd.y, floor(cd.x), 8.0) - 1.0) < 1e-5 ||
          fabs(dist_base(cd.x, cd.y, floor(cd.x) - 1.0, 8.0) - 1.0) < 1e-5);
    CHECK(run.settle_cap_hits == 0);
}

/* Free fall of one disk released 1 d above a floor (release_gap 1) with a time step so short
 * that no barrier or contact acts: after n steps of the theta-scheme from rest,
 * v = -n g h and the drop is g h^2 (n (n - 1) / 2 + n theta) (docs/cd.md section 3). */
static void free_fall(double theta, double dt)
{
    GbBedDef def = floor_def(4.0, 30.0, 3);
    GbCdDef cdef = gb_cd_def_default();
    GbCdBed *b;
    GbRunSummary run;
    GbStepStats st;
    GbDisk d;
    GbBody body;
    const int n = 20;
    int k;
    double g, drop, want;
    cdef.theta = theta;
    cdef.dt = dt;
    cdef.release_gap = 1.0;
    cdef.settle_max_steps = 1; /* deposit = release + one step */
    b = make(mem_a, &def, &cdef, 1, 16, 0);
    OK(gb_cd_deposit(b, 1, &run));
    REQUIRE(run.steps == 1 && run.settle_cap_hits == 1);
    for (k = 1; k < n; k++) OK(gb_cd_step(b, &st));
    REQUIRE(st.contacts == 0 && st.clamped == 0);
    d = disk_of(view(b), 0);
    body = body_of(b, 0);
    g = g_b(&cdef);
    drop = 1.5 - d.y;
    want = g * dt * dt * (n * (n - 1) / 2.0 + n * theta);
    printf("  free fall theta %g dt %g: drop %.17g, formula %.17g, vy %.17g\n", theta, dt, drop,
           want, body.vy);
    CHECK(fabs(drop - want) <= 1e-6 * want); /* round-off of y ~ 1e-14, theta 0.5 vs 1: 5 % */
    CHECK(fabs(body.vy + n * g * dt) <= 1e-12 * n * g * dt);
    CHECK(body.vx == 0.0 && body.w == 0.0);
    OK(gb_cd_deinit(b));
}

/* One disk on a floor with `cdef`: it settles on the floor (y = r within `tol`, x the drop's,
 * i.e. the critical-angle disk's), everything finite. */
static void on_floor(const GbCdDef *cdef, double tol, const char *what)
{
    GbBedDef def = floor_def(4.0, 30.0, 5);
    GbRunSummary run;
    GbDisk ca = ca_first(&def), cd = cd_single(&def, cdef, &run);
    printf("  %s: y - 0.5 = %.3e, x - x_CA = %.3e, %u steps, %u unconverged\n", what, cd.y - 0.5,
           cd.x - ca.x, (unsigned)run.steps, (unsigned)run.unconverged_steps);
    CHECK(fabs(cd.y - 0.5) <= tol && fabs(cd.x - ca.x) <= 1e-12);
    CHECK(isfinite(run.residual_max) && isfinite(run.penetration_max) && run.steps >= 1);
}

/* `bad` is refused with `want` by gb_cd_size and by gb_cd_set_def on the live bed `live`,
 * which stays as it was. */
static void refused(GbCdBed *live, const GbBedDef *def, const GbCdDef *bad, GbStatus want)
{
    uint64_t h = cd_hash(live);
    size_t sz = 77;
    EXPECT(gb_cd_size(def, bad, base_of(def) + 1, 16, &sz), want);
    EXPECT(gb_cd_set_def(live, bad), want);
    CHECK(sz == 77 && cd_hash(live) == h);
}

int main(void)
{
    const GbCdDef cdef0 = gb_cd_def_default();
    GbCdDef cdef = cdef0, c;
    GbBedDef def;
    GbCdBed *bed = NULL, *out;
    GbCdBed *const sentinel = (GbCdBed *)(void *)mem_c;
    GbStepStats st;
    GbRunSummary run;
    GbRelaxSummary rs;
    GbCdCounters cnt;
    GbCdInfo info;
    GbMetrics m;
    GbMetricsDef mdef = gb_metrics_def_default();
    GbStatus s;
    double disp[64];
    size_t sz, base, k, n, needed;
    uint64_t h, hb;

    /* ---- zero width, one disk wide: refused, nothing made, a live bed untouched ---- */
    def = floor_def(4.0, 30.0, 1);
    bed = make(mem_b, &def, &cdef, 4, 16, 0);
    OK(gb_cd_deposit(bed, 2, &run));
    h = cd_hash(bed);
    {
        const double widths[] = {0.0, -0.0, 1.0, 1.999999999999};
        const GbBottom bottoms[] = {GB_BOTTOM_BASE_ROW, GB_BOTTOM_FLOOR};
        size_t i, j;
        for (i = 0; i < 4; i++)
            for (j = 0; j < 2; j++) {
                GbBedDef w = row_def(widths[i], 30.0, 1);
                w.bottom = bottoms[j];
                sz = 77;
                out = sentinel;
                EXPECT(gb_cd_size(&w, &cdef, 8, 16, &sz), GB_STATUS_WIDTH_TOO_SMALL);
                EXPECT(gb_cd_init(mem_b, sizeof mem_b, &w, &cdef, 8, 16, 0, &out),
                       GB_STATUS_WIDTH_TOO_SMALL);
                CHECK(sz == 77 && out == sentinel && cd_hash(bed) == h);
            }
        /* Walls, one disk wide. */
        def = floor_def(1.0, 30.0, 1);
        def.lateral = GB_LATERAL_WALLS;
        EXPECT(gb_cd_size(&def, &cdef, 8, 16, &sz), GB_STATUS_WIDTH_TOO_SMALL);
    }
    OK(gb_cd_deinit(bed));

    /* The narrowest accepted beds (width 2 d = two diameters): a periodic row of two base
     * disks, and a box with walls on a floor. One disk falls and settles. */
    {
        GbRunSummary r;
        GbDisk d;
        def = row_def(2.0, 30.0, 1);
        EXPECT(gb_cd_size(&def, &cdef, 3, 16, &sz), GB_STATUS_OK);
        d = cd_single(&def, &cdef, &r);
        /* On the base: 1 d from base disk 0 or 1 (periodic), above it. */
        CHECK(d.y > 0.5 && (fabs(dist_base(d.x, d.y, 0.0, 2.0) - 1.0) < 1e-5 ||
                            fabs(dist_base(d.x, d.y, 1.0, 2.0) - 1.0) < 1e-5));
        def = floor_def(2.0, 30.0, 1);
        def.lateral = GB_LATERAL_WALLS;
        d = cd_single(&def, &cdef, &r);
        CHECK(fabs(d.y - 0.5) < 1e-5 && d.x >= 0.5 - 1e-9 && d.x <= 1.5 + 1e-9);
        CHECK(fabs(d.x - ca_first(&def).x) <= 1e-12);
    }

    /* ---- disk capacity equal to the base count: no free disk ---- */
    def = row_def(4.0, 30.0, 1);
    base = base_of(&def);
    EXPECT(gb_cd_size(&def, &cdef, base - 1, 16, &sz), GB_STATUS_INVALID_ARGUMENT);
    EXPECT(gb_cd_size(&def, &cdef, base, 16, &sz), GB_STATUS_OK);
    out = sentinel;
    EXPECT(gb_cd_init(mem_a, sizeof mem_a, &def, &cdef, base, 16, 1, &out),
           GB_STATUS_CAPACITY_EXCEEDED);
    CHECK(out == sentinel);
    bed = make(mem_a, &def, &cdef, base, 16, 0);
    h = cd_hash(bed);
    hb = bed_hash(bed);
    EXPECT(gb_cd_deposit(bed, 1, &run), GB_STATUS_CAPACITY_EXCEEDED);
    CHECK(cd_hash(bed) == h);
    memset(&run, 0x5A, sizeof run);
    EXPECT(gb_cd_deposit(bed, 0, &run), GB_STATUS_OK);
    CHECK(run.steps == 0 && run.disks == 0 && run.sweeps == 0 && run.unconverged_steps == 0);
    CHECK(cd_hash(bed) == h);
    /* Stepping with no free disk: nothing moves, nothing to solve. */
    EXPECT(gb_cd_step(bed, &st), GB_STATUS_OK);
    CHECK(st.converged == 1 && st.kinetic_energy == 0.0 && st.max_speed == 0.0 &&
          st.penetration_max <= 0.0 && st.clamped == 0 && st.active == 0);
    CHECK(bed_hash(bed) == hb);
    OK(gb_cd_counters(bed, &cnt));
    CHECK(cnt.steps == 1 && cnt.unconverged_steps == 0 && cnt.released == 0);
    /* Relaxing it: settled after exactly settle_steps quiet steps, nothing displaced. */
    memset(disp, 0x5A, sizeof disp);
    EXPECT(gb_cd_relax(bed, disp, 64, &rs), GB_STATUS_OK);
    CHECK(rs.settled == 1 && rs.run.steps == cdef.settle_steps && rs.disp_max == 0.0 &&
          rs.disp_mean == 0.0 && rs.run.unconverged_steps == 0);
    for (k = 0; k < base; k++) REQUIRE(disp[k] == 0.0);
    CHECK(isnan(rs.rho_before) && isnan(rs.rho_after)); /* no band in a bare base row */
    CHECK(bed_hash(bed) == hb);
    OK(gb_cd_deinit(bed));

    /* ---- gb_cd_relax of a CA bed with no deposited disk (room for 20) ---- */
    def = row_def(8.0, 30.0, 7);
    base = base_of(&def);
    bed = make(mem_a, &def, &cdef, base + 20, 3 * (base + 20) + 64, 0);
    hb = bed_hash(bed);
    EXPECT(gb_cd_relax(bed, NULL, 0, &rs), GB_STATUS_OK);
    CHECK(rs.settled == 1 && rs.run.steps == cdef.settle_steps && rs.disp_max == 0.0);
    CHECK(bed_hash(bed) == hb && len_of(bed) == base);
    /* deposit(0) on it: nothing at all. */
    h = cd_hash(bed);
    EXPECT(gb_cd_deposit(bed, 0, &run), GB_STATUS_OK);
    CHECK(run.steps == 0 && run.disks == 0 && cd_hash(bed) == h);
    OK(gb_cd_deinit(bed));

    /* ---- floor bed, disk capacity 0: a bed with no disk at all ---- */
    def = floor_def(4.0, 30.0, 1);
    EXPECT(gb_cd_size(&def, &cdef, 0, 0, &sz), GB_STATUS_OK);
    bed = make(mem_a, &def, &cdef, 0, 0, 0);
    h = cd_hash(bed);
    CHECK(len_of(bed) == 0);
    EXPECT(gb_cd_deposit(bed, 1, &run), GB_STATUS_CAPACITY_EXCEEDED);
    CHECK(cd_hash(bed) == h);
    EXPECT(gb_cd_deposit(bed, 0, &run), GB_STATUS_OK);
    CHECK(run.steps == 0 && cd_hash(bed) == h);
    EXPECT(gb_cd_step(bed, &st), GB_STATUS_OK);
    CHECK(st.contacts == 0 && st.converged == 1 && st.sweeps <= 1 && st.kinetic_energy == 0.0);
    EXPECT(gb_cd_bodies(bed, NULL, 0, &n), GB_STATUS_OK);
    CHECK(n == 0);
    EXPECT(gb_cd_forces(bed, NULL, 0, &n), GB_STATUS_OK);
    CHECK(n == 0);
    EXPECT(gb_cd_net_forces(bed, NULL, 0, &n), GB_STATUS_OK);
    CHECK(n == 0);
    EXPECT(gb_cd_force_bearing(bed, 1e-6, &n), GB_STATUS_OK);
    CHECK(n == 0);
    EXPECT(gb_cd_relax(bed, NULL, 0, &rs), GB_STATUS_OK);
    CHECK(rs.settled == 1 && rs.run.steps == cdef.settle_steps && isnan(rs.rho_before));
    s = gb_bed_measure(view(bed), &mdef, &m);
    CHECK(s == GB_STATUS_OK || s == GB_STATUS_BAND_EMPTY);
    if (s == GB_STATUS_OK) CHECK(m.deposited == 0 && m.band_valid == 0);
    OK(gb_cd_deinit(bed));

    /* ---- floor bed, disk capacity 1: the disk settles on the floor under its drop point ---- */
    on_floor(&cdef, 1e-5, "capacity 1, defaults");
    bed = make(mem_a, &def, &cdef, 1, 16, 0);
    OK(gb_cd_deposit(bed, 1, &run));
    h = cd_hash(bed);
    EXPECT(gb_cd_deposit(bed, 1, &run), GB_STATUS_CAPACITY_EXCEEDED);
    CHECK(cd_hash(bed) == h && len_of(bed) == 1);
    OK(gb_cd_counters(bed, &cnt));
    CHECK(cnt.released == 1 && cnt.settle_cap_hits == 0);
    OK(gb_cd_deinit(bed));

    /* ---- contact capacity ---- */
    /* 0 with one disk to release over the floor: the documented partial failure. */
    bed = make(mem_a, &def, &cdef, 1, 0, 0);
    EXPECT(gb_cd_deposit(bed, 1, &run), GB_STATUS_CONTACT_CAPACITY_EXCEEDED);
    OK(gb_cd_info(bed, &info));
    OK(gb_cd_counters(bed, &cnt));
    CHECK(info.contact_capacity == 0 && info.contacts_needed == 1); /* the floor contact */
    CHECK(cnt.released == 1 && cnt.steps == 0 && cnt.capacity_refusals == 1 && len_of(bed) == 1);
    OK(gb_cd_deinit(bed));
    /* 1: the same disk settles (one floor contact is all it needs). */
    bed = make(mem_a, &def, &cdef, 1, 1, 0);
    EXPECT(gb_cd_deposit(bed, 1, &run), GB_STATUS_OK);
    CHECK(run.contacts_max == 1 && run.settle_cap_hits == 0 &&
          fabs(disk_of(view(bed), 0).y - 0.5) < 1e-5);
    OK(gb_cd_deinit(bed));
    /* A CA packing of 20 disks: find the contacts its first step needs (capacity 0), then one
     * short of it (refused, unchanged) and exactly it (the step runs). */
    def = row_def(8.0, 30.0, 7);
    base = base_of(&def);
    bed = make(mem_a, &def, &cdef, base + 20, 0, 20);
    h = cd_hash(bed);
    EXPECT(gb_cd_step(bed, &st), GB_STATUS_CONTACT_CAPACITY_EXCEEDED);
    OK(gb_cd_info(bed, &info));
    needed = (size_t)info.contacts_needed;
    CHECK(needed > 20 && needed <= 3 * (base + 20) && cd_hash(bed) == h);
    OK(gb_cd_deinit(bed));
    {
        /* 1, and one short of the need: refused whole, the bed unchanged. */
        const size_t caps[] = {1, needed - 1};
        size_t i;
        for (i = 0; i < 2; i++) {
            bed = make(mem_a, &def, &cdef, base + 20, caps[i], 20);
            h = cd_hash(bed);
            memset(&st, 0x5A, sizeof st);
            EXPECT(gb_cd_step(bed, &st), GB_STATUS_CONTACT_CAPACITY_EXCEEDED);
            CHECK(cd_hash(bed) == h && st.sweeps == 0x5A5A5A5Au);
            OK(gb_cd_info(bed, &info));
            CHECK(info.contacts_needed == needed && info.contact_capacity == caps[i]);
            /* The packing is at rest, so relax's motion reset changes nothing either. */
            memset(disp, 0x5A, sizeof disp);
            EXPECT(gb_cd_relax(bed, disp, 64, &rs), GB_STATUS_CONTACT_CAPACITY_EXCEEDED);
            CHECK(cd_hash(bed) == h && ((unsigned char *)disp)[0] == 0x5A);
            OK(gb_cd_counters(bed, &cnt));
            CHECK(cnt.capacity_refusals == 2 && cnt.steps == 0);
            OK(gb_cd_deinit(bed));
        }
    }
    /* Exactly the need: the step runs. */
    bed = make(mem_a, &def, &cdef, base + 20, needed, 20);
    EXPECT(gb_cd_step(bed, &st), GB_STATUS_OK);
    OK(gb_cd_info(bed, &info));
    CHECK(st.contacts == needed && info.contacts == needed && info.contacts_needed == 0);
    OK(gb_cd_deinit(bed));

    /* ---- a single free disk falls and settles on the base row where the geometry says ---- */
    single_on_row(90.0, 1.0, 1);       /* it cannot roll: it stays where it lands */
    single_on_row(30.0, 0.5, 2);       /* landing at 16.8 degrees: it sticks */
    single_on_row(10.0, 0.173648, 1);  /* 3.8 degrees: it sticks */
    single_on_row(10.0, 0.173648, 3);  /* 23.5 degrees: it rolls into the pocket */
    {
        /* Frictionless sliding (mu_s = 0, theta_c 90: no rolling) takes it into the pocket the
         * theta_c = 0 critical-angle disk rolls into. */
        GbBedDef d0 = row_def(8.0, 0.0, 1), d90 = row_def(8.0, 90.0, 1);
        GbDisk ca, cd;
        c = cdef0;
        c.mu_s = 0.0;
        ca = ca_first(&d0);
        cd = cd_single(&d90, &c, &run);
        printf("  sliding into the pocket: CA (%.6f, %.6f), CD (%.6f, %.6f)\n", ca.x, ca.y, cd.x,
               cd.y);
        CHECK(fabs(cd.x - ca.x) < 1e-4 && fabs(cd.y - ca.y) < 1e-4);
    }

    /* ---- parameters at the edges of their ranges ---- */
    def = floor_def(4.0, 30.0, 5);
    bed = make(mem_b, &def, &cdef, 2, 16, 0);
    OK(gb_cd_deposit(bed, 1, &run));

    /* theta in [0.5, 1]: both ends integrate a free fall exactly; outside refused. */
    free_fall(0.5, 1e-6);
    free_fall(1.0, 1e-6);
    c = cdef0;
    c.theta = nextafter(0.5, 0.0);
    refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);
    c.theta = nextafter(1.0, 2.0);
    refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);

    /* dt: the largest step the alert rule accepts (alert < 4 r_max = 2 d), from the documented
     * formula: 2 theta g h^2 + 2 v h + margin - 2 = 0. Just below it works; just above it is
     * refused; the reported alert distance is the formula's. */
    {
        double v = v_b(&cdef0), g = g_b(&cdef0), th = cdef0.theta, m0 = cdef0.alert_margin;
        double hmax = (-2.0 * v + sqrt(4.0 * v * v - 8.0 * th * g * (m0 - 2.0))) / (4.0 * th * g);
        GbCdBed *b2;
        c = cdef0;
        c.dt = hmax * (1.0 + 1e-9);
        refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);
        c.dt = hmax * (1.0 - 1e-9);
        printf("  largest dt %.9g s (%.2f x the default)\n", c.dt, c.dt / cdef0.dt);
        b2 = make(mem_a, &def, &c, 1, 16, 0);
        OK(gb_cd_info(b2, &info));
        CHECK(info.alert_distance < 2.0 && fabs(info.alert_distance - alert_of(&c)) < 1e-12);
        OK(gb_cd_deinit(b2));
        on_floor(&c, 1e-5, "largest dt");
        /* The tiniest: DBL_MIN s. Nothing can move by a representable amount. */
        c = cdef0;
        c.dt = DBL_MIN;
        c.settle_max_steps = 3;
        {
            GbBedDef fd = floor_def(4.0, 30.0, 5);
            GbDisk d;
            b2 = make(mem_a, &fd, &c, 1, 16, 0);
            OK(gb_cd_deposit(b2, 1, &run));
            d = disk_of(view(b2), 0);
            CHECK(run.steps == 3 && d.y == 0.5 + c.release_gap && isfinite(body_of(b2, 0).vy));
            OK(gb_cd_deinit(b2));
        }
    }

    /* density: only ratios matter; 1e300 and 1e-300 give the bed of density 1 (to round-off),
     * 1e308 and 1e-308 make inverse masses or inertias non-normal and are refused. */
    {
        GbBedDef rd = row_def(8.0, 30.0, 2);
        GbDisk d1, d2;
        const double dens[] = {1e300, 1e-300};
        size_t i;
        c = cdef0;
        d1 = cd_single(&rd, &c, &run);
        for (i = 0; i < 2; i++) {
            c.density = dens[i];
            d2 = cd_single(&rd, &c, &run);
            printf("  density %g: dx %.3e dy %.3e\n", dens[i], d2.x - d1.x, d2.y - d1.y);
            CHECK(fabs(d2.x - d1.x) < 1e-9 && fabs(d2.y - d1.y) < 1e-9);
        }
        c.density = 1e308;
        refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);
        c.density = 1e-308;
        refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);
    }

    /* Tiny disks: d = 1e-6 m with dt and v_max scaled (same alpha and g dt^2 / d). */
    c = cdef0;
    c.diameter_m = 1e-6;
    c.dt = cdef0.dt * 1e-2;
    c.v_max = cdef0.v_max * 1e-2;
    on_floor(&c, 1e-5, "d = 1e-6 m, dt and v_max scaled");
    c.dt = cdef0.dt; /* unscaled: the alert distance explodes */
    refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);

    /* The solver's ranges. */
    c = cdef0;
    c.tolerance = 1e-300;
    c.max_sweeps = 50;
    on_floor(&c, 1e-5, "tolerance 1e-300, 50 sweeps");
    c = cdef0;
    c.tolerance = nextafter(1.0, 0.0);
    on_floor(&c, 1e-5, "tolerance 1 - ulp");
    c = cdef0;
    c.relaxation = 0.1; /* kernel RELAXATION_MIN */
    on_floor(&c, 1e-5, "relaxation 0.1");
    c.relaxation = nextafter(0.1, 0.0);
    refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);
    c.relaxation = 1.9; /* kernel RELAXATION_MAX */
    on_floor(&c, 1e-5, "relaxation 1.9");
    /* Finding 9 (docs/stability.md): omega = 2 - ulp was accepted and let a disk fall 390 d
     * through the floor; the kernel now refuses omega > 1.9. */
    c.relaxation = nextafter(1.9, 2.0);
    refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);
    c.relaxation = nextafter(2.0, 0.0);
    refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);
    c.relaxation = 2.0;
    refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);
    c = cdef0;
    c.max_factor = DBL_MIN;
    c.max_sweeps = 50;
    on_floor(&c, 1e-5, "max_factor DBL_MIN, 50 sweeps");
    c = cdef0;
    c.max_sweeps = UINT32_MAX;
    c.cold_max_sweeps = UINT32_MAX;
    c.krylov_every = UINT32_MAX;
    c.krylov_growth = UINT32_MAX;
    c.stall_sweeps = UINT32_MAX;
    on_floor(&c, 1e-5, "sweep caps, Krylov interval and growth, stall window UINT32_MAX");
    c = cdef0;
    c.check_interval = UINT32_MAX;
    c.max_sweeps = 20;
    on_floor(&c, 1e-5, "check_interval UINT32_MAX (only the last sweep is checked)");
    c = cdef0;
    c.max_sweeps = 1;
    c.cold_max_sweeps = 1;
    c.krylov = 0;
    c.stall_sweeps = 0;
    on_floor(&c, 1e-5, "one sweep per step, Krylov and stall guard off");
    c = cdef0;
    c.check_interval = 0;
    refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);

    /* touch in [0, 1e-2]; -0.0 compares equal to 0 and is accepted. */
    c = cdef0;
    c.touch = 0.0;
    on_floor(&c, 1e-5, "touch 0");
    c.touch = -0.0;
    on_floor(&c, 1e-5, "touch -0");
    c.touch = 1e-2;
    on_floor(&c, 1.1e-2, "touch 1e-2");
    c.touch = nextafter(1e-2, 1.0);
    refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);

    /* Margins and gaps at 0; release_gap 0 releases the disk touching the floor. */
    c = cdef0;
    c.alert_margin = 0.0;
    c.push_out = 0.0;
    on_floor(&c, 1e-5, "alert_margin 0, push_out 0");
    c = cdef0;
    c.release_gap = 0.0;
    on_floor(&c, 1e-12, "release_gap 0");
    c.release_gap = -DBL_MIN;
    refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);

    /* Settling: speed 1 (the largest) settles after settle_steps steps; a speed of DBL_MIN is
     * never reached while the disk moves, so the step cap stops it; caps of one step. */
    c = cdef0;
    c.settle_speed = 1.0;
    c.settle_steps = 1;
    on_floor(&c, 1e-2, "settle_speed 1, settle_steps 1");
    c.settle_speed = nextafter(1.0, 2.0);
    refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);
    c = cdef0;
    c.settle_speed = DBL_MIN;
    c.settle_max_steps = 200;
    {
        GbBedDef fd = floor_def(4.0, 30.0, 5);
        GbDisk d = cd_single(&fd, &c, &run);
        /* Quiet only at exactly zero speed: the cap, or a disk exactly at rest. */
        printf("  settle_speed DBL_MIN: %u steps, %u cap hits\n", (unsigned)run.steps,
               (unsigned)run.settle_cap_hits);
        CHECK((run.steps == 200 && run.settle_cap_hits == 1) ||
              (run.steps < 200 && run.settle_cap_hits == 0));
        CHECK(fabs(d.y - 0.5) < 1e-5);
    }
    c = cdef0;
    c.relax_max_steps = 1;
    c.settle_steps = UINT32_MAX;
    {
        GbBedDef rd = row_def(8.0, 30.0, 7);
        GbCdBed *b2 = make(mem_a, &rd, &c, base_of(&rd) + 10, 3 * (base_of(&rd) + 10) + 64, 10);
        EXPECT(gb_cd_relax(b2, NULL, 0, &rs), GB_STATUS_OK);
        CHECK(rs.run.steps == 1 && rs.settled == 0 && isfinite(rs.disp_max));
        OK(gb_cd_deinit(b2));
    }

    /* mu_s: 0 (frictionless) and tiny work on a floor; negative refused. */
    c = cdef0;
    c.mu_s = 0.0;
    on_floor(&c, 1e-5, "mu_s 0");
    c.mu_s = DBL_MIN;
    on_floor(&c, 1e-5, "mu_s DBL_MIN");
    c.mu_s = -0.0;
    on_floor(&c, 1e-5, "mu_s -0");
    c.mu_s = -DBL_MIN;
    refused(bed, &def, &c, GB_STATUS_INVALID_ARGUMENT);

    /* The live bed behind every refusal still steps. */
    EXPECT(gb_cd_step(bed, &st), GB_STATUS_OK);
    OK(gb_cd_deinit(bed));

    printf("cd_edge: %d cases passed\n", check_count());
    return 0;
}
