/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * cd_bad_input.c: every kind of bad input to the contact-dynamics functions of the C ABI
 * (gb_cd_*), with the status each must return; bad_input.c is its critical-angle twin.
 *
 * For each failing call it checks the status, that the outputs were not written (sentinel
 * values and byte patterns) and that the CD bed is unchanged: its CD state hash (bodies,
 * contacts and impulses, counters) and its bed hash after every case (EXPECT_SAME), and, at the
 * end, that it still steps exactly like a copy taken before all the bad calls (which also
 * covers what the hash leaves out: the CD definition after a refused gb_cd_set_def). Run by the
 * test `cd_bad_input_under_sanitizers` (crate granbed-tests), compiled with -std=c99 -Wall
 * -Wextra -Wpedantic -Werror and -fsanitize=address,undefined.
 *
 * Misaligned pointers are made by offsetting a char pointer and converting it; no access
 * happens through them (the library refuses them first), as in bad_input.c.
 *
 * Prints one "ok <case>" line per case and "cd_bad_input: N cases passed"; exits 1 on the
 * first failure, naming it.
 */
#include <inttypes.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granbed.h"
#include "check.h"

/* A call on (or next to) the reference CD bed must return `want` and leave it unchanged. */
#define EXPECT_SAME(call, want)          \
    do {                                 \
        EXPECT(call, want);              \
        cd_unchanged(#call);             \
    } while (0)

#define DISKS 20
#define WORDS 16384 /* 128 KiB per buffer: enough for the beds below */

static uint64_t mem_a[WORDS], mem_b[WORDS], mem_c[WORDS], zeros[WORDS];
static uint64_t scratch_words[512]; /* 8-aligned, so scratch + k is aligned to gcd(8, k) */
#define scratch ((unsigned char *)scratch_words)

static GbCdBed *bed; /* the reference CD bed, in mem_a */
static uint64_t h0, b0;
static size_t n0;

static uint64_t cd_hash_of(const GbCdBed *b)
{
    uint64_t h = 0;
    if (gb_cd_state_hash(b, &h) != GB_STATUS_OK) FAIL("gb_cd_state_hash on a live CD bed");
    return h;
}

static const GbBed *as_bed(const GbCdBed *b)
{
    const GbBed *v = NULL;
    if (gb_cd_as_bed(b, &v) != GB_STATUS_OK) FAIL("gb_cd_as_bed on a live CD bed");
    return v;
}

static uint64_t bed_hash_of(const GbCdBed *b)
{
    uint64_t h = 0;
    if (gb_bed_state_hash(as_bed(b), &h) != GB_STATUS_OK) FAIL("gb_bed_state_hash of a CD bed");
    return h;
}

static size_t len_of(const GbCdBed *b)
{
    size_t n = 0;
    if (gb_bed_len(as_bed(b), &n) != GB_STATUS_OK) FAIL("gb_bed_len of a CD bed");
    return n;
}

static void cd_unchanged(const char *after)
{
    if (cd_hash_of(bed) != h0 || bed_hash_of(bed) != b0 || len_of(bed) != n0)
        FAIL("CD bed changed after %s", after);
}

static int all_bytes(const void *p, size_t n, unsigned char v)
{
    const unsigned char *c = (const unsigned char *)p;
    size_t k;
    for (k = 0; k < n; k++)
        if (c[k] != v) return 0;
    return 1;
}

/* Offsets of the double fields of GbCdDef: each one NaN must be refused. */
static const size_t double_fields[] = {
    offsetof(GbCdDef, diameter_m),   offsetof(GbCdDef, gravity),     offsetof(GbCdDef, dt),
    offsetof(GbCdDef, v_max),        offsetof(GbCdDef, theta),       offsetof(GbCdDef, density),
    offsetof(GbCdDef, mu_s),         offsetof(GbCdDef, alert_margin), offsetof(GbCdDef, push_out),
    offsetof(GbCdDef, tolerance),    offsetof(GbCdDef, max_factor),  offsetof(GbCdDef, relaxation),
    offsetof(GbCdDef, settle_speed), offsetof(GbCdDef, release_gap), offsetof(GbCdDef, touch),
    offsetof(GbCdDef, projection),   offsetof(GbCdDef, sleep_speed), offsetof(GbCdDef, wake),
};

int main(void)
{
    GbBedDef def = gb_bed_def_default();
    const GbCdDef cdef = gb_cd_def_default();
    GbCdDef bad;
    GbBedDef bdef;
    GbCdBed *out_cd, *small = NULL, *copy = NULL;
    GbCdBed *const sentinel_cd = (GbCdBed *)(void *)scratch;
    GbBed *ca = NULL;
    const GbBed *view = NULL;
    size_t base = 0, bytes = 0, cap, ccap, sz, k;
    uint64_t u;
    GbStepStats st;
    GbRunSummary run;
    uint32_t u32 = 0;
    GbRelaxSummary rs;
    GbCdCounters cnt;
    GbCdInfo info;
    GbBody bodies[DISKS + 64];
    GbContactForce forces[4 * (DISKS + 64)];
    GbNetForce net[DISKS + 64];
    double disp[DISKS + 64];

    def.width = 8;
    def.seed = 7;

    /* ---- the reference CD bed: 5 disks by CD deposition ---- */
    EXPECT(gb_bed_def_base_count(&def, &base), GB_STATUS_OK);
    cap = base + DISKS;
    ccap = 3 * cap + 64;
    EXPECT(gb_cd_size(&def, &cdef, cap, ccap, &bytes), GB_STATUS_OK);
    CHECK(bytes <= sizeof mem_a && bytes % gb_cd_align() == 0 && gb_cd_align() == gb_bed_align());
    {
        /* Exact: one more contact or disk costs more bytes. */
        size_t more = 0;
        EXPECT(gb_cd_size(&def, &cdef, cap, ccap + 1, &more), GB_STATUS_OK);
        CHECK(more > bytes);
        EXPECT(gb_cd_size(&def, &cdef, cap + 1, ccap, &more), GB_STATUS_OK);
        CHECK(more > bytes);
    }
    EXPECT(gb_cd_init(mem_a, sizeof mem_a, &def, &cdef, cap, ccap, 0, &bed), GB_STATUS_OK);
    CHECK((void *)bed == (void *)mem_a);
    EXPECT(gb_cd_deposit(bed, 5, &run), GB_STATUS_OK);
    CHECK(run.disks == 5 && run.steps > 0);
    h0 = cd_hash_of(bed);
    b0 = bed_hash_of(bed);
    n0 = len_of(bed);
    CHECK(n0 == base + 5);
    /* A pristine copy: a bed is plain data. */
    memcpy(mem_c, mem_a, bytes);
    copy = (GbCdBed *)(void *)mem_c;
    CHECK(cd_hash_of(copy) == h0);

    /* ---- status texts ---- */
    CHECK(strcmp(gb_status_string(GB_STATUS_WRONG_KIND),
                 "bed of the wrong kind (critical-angle vs contact-dynamics) for this function") ==
          0);
    CHECK(strcmp(gb_status_string(GB_STATUS_CONTACT_CAPACITY_EXCEEDED),
                 "contact capacity of the contact-dynamics bed exhausted") == 0);

    /* ---- NULL pointers: every pointer argument of every gb_cd_* function ---- */
    sz = 77;
    u = 77;
    out_cd = sentinel_cd;
    view = (const GbBed *)(void *)scratch;
    EXPECT_SAME(gb_cd_size(NULL, &cdef, cap, ccap, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_size(&def, NULL, cap, ccap, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_size(&def, &cdef, cap, ccap, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_init(NULL, sizeof mem_b, &def, &cdef, cap, ccap, 0, &out_cd),
                GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_init(mem_b, sizeof mem_b, NULL, &cdef, cap, ccap, 0, &out_cd),
                GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_init(mem_b, sizeof mem_b, &def, NULL, cap, ccap, 0, &out_cd),
                GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_init(mem_b, sizeof mem_b, &def, &cdef, cap, ccap, 0, NULL),
                GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_deinit(NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_as_bed(NULL, &view), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_as_bed(bed, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_set_def(NULL, &cdef), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_set_def(bed, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_step(NULL, &st), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_step(bed, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_deposit(NULL, 1, &run), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_deposit(bed, 1, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_release(NULL, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_release(bed, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_run_until_settled(NULL, 5, &run, &u32), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_run_until_settled(bed, 5, NULL, &u32), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_run_until_settled(bed, 5, &run, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_relax(NULL, disp, cap, &rs), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_relax(bed, NULL, cap, &rs), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_relax(bed, disp, cap, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_counters(NULL, &cnt), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_counters(bed, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_last_step(NULL, &st), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_last_step(bed, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_info(NULL, &info), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_info(bed, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_state_hash(NULL, &u), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_state_hash(bed, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_force_bearing(NULL, 1e-6, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_force_bearing(bed, 1e-6, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_bodies(NULL, bodies, DISKS, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_bodies(bed, NULL, DISKS, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_bodies(bed, bodies, DISKS, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_forces(NULL, forces, DISKS, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_forces(bed, NULL, DISKS, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_forces(bed, forces, DISKS, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_net_forces(NULL, net, DISKS, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_net_forces(bed, NULL, DISKS, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT_SAME(gb_cd_net_forces(bed, net, DISKS, NULL), GB_STATUS_NULL_ARGUMENT);
    CHECK(sz == 77 && u == 77 && out_cd == sentinel_cd && view == (const GbBed *)(void *)scratch);

    /* ---- definitions: cookies, enums, NaN, infinities, ranges ---- */
    memset(&bad, 0, sizeof bad);
    sz = 77;
    EXPECT_SAME(gb_cd_size(&def, &bad, cap, ccap, &sz), GB_STATUS_UNINITIALIZED_DEF);
    memset(&bdef, 0, sizeof bdef);
    EXPECT_SAME(gb_cd_size(&bdef, &cdef, cap, ccap, &sz), GB_STATUS_UNINITIALIZED_DEF);
    bad = cdef;
    bad.rolling_radius = 4;
    EXPECT_SAME(gb_cd_size(&def, &bad, cap, ccap, &sz), GB_STATUS_INVALID_ENUM);
    EXPECT_SAME(gb_cd_set_def(bed, &bad), GB_STATUS_INVALID_ENUM);
    bad = cdef;
    bad.order = 3;
    EXPECT_SAME(gb_cd_size(&def, &bad, cap, ccap, &sz), GB_STATUS_INVALID_ENUM);
    EXPECT_SAME(gb_cd_set_def(bed, &bad), GB_STATUS_INVALID_ENUM);
    bad = cdef;
    bad.preconditioner = 2;
    EXPECT_SAME(gb_cd_size(&def, &bad, cap, ccap, &sz), GB_STATUS_INVALID_ENUM);
    EXPECT_SAME(gb_cd_set_def(bed, &bad), GB_STATUS_INVALID_ENUM);
    /* The tree preconditioner is a valid choice (the archive carries the `tree` feature). */
    {
        size_t tree_sz = 0;
        bad.preconditioner = GB_PRECONDITIONER_TREE;
        EXPECT(gb_cd_size(&def, &bad, cap, ccap, &tree_sz), GB_STATUS_OK);
        CHECK(tree_sz > 0);
    }
    for (k = 0; k < sizeof double_fields / sizeof double_fields[0]; k++) {
        const double nan = NAN;
        bad = cdef;
        memcpy((unsigned char *)&bad + double_fields[k], &nan, sizeof nan);
        EXPECT_SAME(gb_cd_size(&def, &bad, cap, ccap, &sz), GB_STATUS_NON_FINITE);
        EXPECT_SAME(gb_cd_set_def(bed, &bad), GB_STATUS_NON_FINITE);
        out_cd = sentinel_cd;
        EXPECT_SAME(gb_cd_init(mem_a, sizeof mem_a, &def, &bad, cap, ccap, 0, &out_cd),
                    GB_STATUS_NON_FINITE); /* over the live bed: it stays */
        CHECK(out_cd == sentinel_cd);
    }
    bad = cdef;
    bad.dt = INFINITY;
    EXPECT_SAME(gb_cd_size(&def, &bad, cap, ccap, &sz), GB_STATUS_NON_FINITE);
    bad = cdef;
    bad.gravity = -INFINITY;
    EXPECT_SAME(gb_cd_set_def(bed, &bad), GB_STATUS_NON_FINITE);
    {
        /* Out of range, one field at a time: GB_STATUS_INVALID_ARGUMENT. */
        GbCdDef r[16];
        for (k = 0; k < 16; k++) r[k] = cdef;
        r[0].dt = -0.003;
        r[1].theta = 0.4;
        r[2].theta = 1.01;
        r[3].tolerance = 0;
        r[4].tolerance = 1;
        r[5].max_sweeps = 0;
        r[6].relaxation = 2;
        r[7].settle_steps = 0;
        r[8].mu_s = -1;
        r[9].settle_speed = 1.5;
        r[10].dt = 0.05; /* a disk would cross more than two diameters per step */
        r[11].krylov_every = 0;
        r[12].krylov_growth = 0;
        r[13].sleep_speed = 0;
        r[14].wake = 1.5;
        r[15].wake = -1e-3;
        for (k = 0; k < 16; k++) {
            EXPECT_SAME(gb_cd_size(&def, &r[k], cap, ccap, &sz), GB_STATUS_INVALID_ARGUMENT);
            EXPECT_SAME(gb_cd_set_def(bed, &r[k]), GB_STATUS_INVALID_ARGUMENT);
        }
    }
    bdef = def;
    bdef.theta_c_deg = 91;
    EXPECT_SAME(gb_cd_size(&bdef, &cdef, cap, ccap, &sz), GB_STATUS_THETA_OUT_OF_RANGE);
    bdef = def;
    bdef.width = NAN;
    EXPECT_SAME(gb_cd_size(&bdef, &cdef, cap, ccap, &sz), GB_STATUS_NON_FINITE);
    bdef = def;
    bdef.lateral = 2;
    EXPECT_SAME(gb_cd_size(&bdef, &cdef, cap, ccap, &sz), GB_STATUS_INVALID_ENUM);
    EXPECT_SAME(gb_cd_size(&def, &cdef, base - 1, ccap, &sz), GB_STATUS_INVALID_ARGUMENT);
    EXPECT_SAME(gb_cd_size(&def, &cdef, cap, (size_t)1 << 31, &sz), GB_STATUS_INVALID_ARGUMENT);
    EXPECT_SAME(gb_cd_size(&def, &cdef, SIZE_MAX, ccap, &sz), GB_STATUS_INVALID_ARGUMENT);
    CHECK(sz == 77);
    /* Accepted: infinite mu_s and max_factor (the defaults / "off"). */
    bad = cdef;
    bad.max_factor = INFINITY;
    EXPECT(gb_cd_size(&def, &bad, cap, ccap, &sz), GB_STATUS_OK);
    CHECK(sz == bytes && isinf(cdef.mu_s));

    /* ---- gb_cd_init: nothing written on failure ---- */
    memset(mem_b, 0xA5, sizeof mem_b);
    out_cd = sentinel_cd;
    EXPECT_SAME(gb_cd_init(mem_b, bytes - 1, &def, &cdef, cap, ccap, 0, &out_cd),
                GB_STATUS_BUFFER_TOO_SMALL);
    EXPECT_SAME(gb_cd_init(mem_b, 0, &def, &cdef, cap, ccap, 0, &out_cd),
                GB_STATUS_BUFFER_TOO_SMALL);
    EXPECT_SAME(gb_cd_init((unsigned char *)mem_b + 4, sizeof mem_b - 8, &def, &cdef, cap, ccap,
                           0, &out_cd),
                GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_init(mem_b, sizeof mem_b, &def, &cdef, cap, ccap, 0,
                           (GbCdBed **)(void *)(scratch + 1)),
                GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_init(mem_b, sizeof mem_b, &def, &cdef, cap, ccap, DISKS + 1, &out_cd),
                GB_STATUS_CAPACITY_EXCEEDED);
    EXPECT_SAME(gb_cd_init(mem_b, sizeof mem_b, &def, &cdef, cap, ccap, SIZE_MAX, &out_cd),
                GB_STATUS_CAPACITY_EXCEEDED);
    EXPECT_SAME(gb_cd_init(mem_b, sizeof mem_b, &def, &cdef, cap, ccap, 0,
                           (GbCdBed **)(void *)(mem_b + 8)),
                GB_STATUS_INVALID_ARGUMENT); /* *out inside the new bed */
    CHECK(all_bytes(mem_b, sizeof mem_b, 0xA5));
    CHECK(out_cd == sentinel_cd);
    /* Over the live bed, too short: the bed stays. */
    EXPECT_SAME(gb_cd_init(mem_a, bytes - 8, &def, &cdef, cap, ccap, 0, &out_cd),
                GB_STATUS_BUFFER_TOO_SMALL);

    /* ---- memory that is not a CD bed; beds of the wrong kind ---- */
    st.sweeps = 77;
    EXPECT_SAME(gb_cd_step((GbCdBed *)(void *)zeros, &st), GB_STATUS_NOT_INITIALIZED);
    EXPECT_SAME(gb_cd_state_hash((const GbCdBed *)(void *)zeros, &u), GB_STATUS_NOT_INITIALIZED);
    EXPECT_SAME(gb_cd_step((GbCdBed *)(void *)((unsigned char *)mem_a + 4), &st),
                GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_state_hash((const GbCdBed *)(void *)((unsigned char *)mem_a + 4), &u),
                GB_STATUS_MISALIGNED);
    CHECK(st.sweeps == 77 && u == 77);
    {
        size_t cb = 0;
        EXPECT(gb_bed_size(&def, cap, &cb), GB_STATUS_OK);
        EXPECT(gb_bed_init(mem_b, sizeof mem_b, &def, cap, &ca), GB_STATUS_OK);
        EXPECT(gb_bed_deposit(ca, 5), GB_STATUS_OK);
        EXPECT(gb_cd_step((GbCdBed *)(void *)ca, &st), GB_STATUS_WRONG_KIND);
        EXPECT(gb_cd_deposit((GbCdBed *)(void *)ca, 1, &run), GB_STATUS_WRONG_KIND);
        EXPECT(gb_cd_state_hash((const GbCdBed *)(void *)ca, &u), GB_STATUS_WRONG_KIND);
        EXPECT(gb_cd_bodies((const GbCdBed *)(void *)ca, NULL, 0, &sz), GB_STATUS_WRONG_KIND);
        EXPECT(gb_cd_deinit((GbCdBed *)(void *)ca), GB_STATUS_WRONG_KIND);
        EXPECT(gb_bed_len(ca, &sz), GB_STATUS_OK); /* still a live CA bed */
        CHECK(st.sweeps == 77 && u == 77 && sz == base + 5);
        EXPECT(gb_bed_deinit(ca), GB_STATUS_OK);
    }
    /* The CA writers refuse a CD bed; the CA readers accept it. */
    EXPECT_SAME(gb_cd_as_bed(bed, &view), GB_STATUS_OK);
    CHECK((const void *)view == (const void *)bed);
    EXPECT_SAME(gb_bed_deposit((GbBed *)(void *)bed, 1), GB_STATUS_WRONG_KIND);
    EXPECT_SAME(gb_bed_snapshot_size(view, &sz), GB_STATUS_WRONG_KIND);
    EXPECT_SAME(gb_bed_snapshot_save(view, mem_b, sizeof mem_b, &sz), GB_STATUS_WRONG_KIND);
    EXPECT_SAME(gb_bed_capacity(view, &sz), GB_STATUS_OK);
    CHECK(sz == cap);
    EXPECT_SAME(gb_bed_base_count(view, &sz), GB_STATUS_OK);
    CHECK(sz == base);

    /* ---- outputs: misaligned, inside the bed ---- */
    EXPECT_SAME(gb_cd_step(bed, (GbStepStats *)(void *)(scratch + 4)), GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_deposit(bed, 1, (GbRunSummary *)(void *)(scratch + 4)),
                GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_relax(bed, (double *)(void *)(scratch + 4), cap, &rs), GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_relax(bed, NULL, 0, (GbRelaxSummary *)(void *)(scratch + 4)),
                GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_state_hash(bed, (uint64_t *)(void *)(scratch + 4)), GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_counters(bed, (GbCdCounters *)(void *)(scratch + 4)), GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_info(bed, (GbCdInfo *)(void *)(scratch + 2)), GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_bodies(bed, (GbBody *)(void *)(scratch + 4), DISKS, &sz),
                GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_forces(bed, (GbContactForce *)(void *)(scratch + 4), DISKS, &sz),
                GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_net_forces(bed, (GbNetForce *)(void *)(scratch + 4), DISKS, &sz),
                GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_force_bearing(bed, 1e-6, (size_t *)(void *)(scratch + 1)),
                GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_as_bed(bed, (const GbBed **)(void *)(scratch + 1)), GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_set_def(bed, (const GbCdDef *)(void *)(scratch + 4)), GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_release(bed, (size_t *)(void *)(scratch + 1)), GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_run_until_settled(bed, 5, &run, (uint32_t *)(void *)(scratch + 1)),
                GB_STATUS_MISALIGNED);
    EXPECT_SAME(gb_cd_step(bed, (GbStepStats *)(void *)(mem_a + 64)), GB_STATUS_INVALID_ARGUMENT);
    EXPECT_SAME(gb_cd_release(bed, (size_t *)(void *)(mem_a + 64)), GB_STATUS_INVALID_ARGUMENT);
    EXPECT_SAME(gb_cd_run_until_settled(bed, 5, (GbRunSummary *)(void *)(mem_a + 64), &u32),
                GB_STATUS_INVALID_ARGUMENT);
    EXPECT_SAME(gb_cd_deposit(bed, 1, (GbRunSummary *)(void *)(mem_a + 64)),
                GB_STATUS_INVALID_ARGUMENT);
    EXPECT_SAME(gb_cd_relax(bed, (double *)(void *)(mem_a + 64), cap, &rs),
                GB_STATUS_INVALID_ARGUMENT);
    EXPECT_SAME(gb_cd_state_hash(bed, mem_a + 1), GB_STATUS_INVALID_ARGUMENT);
    EXPECT_SAME(gb_cd_bodies(bed, (GbBody *)(void *)(mem_a + 64), DISKS, &sz),
                GB_STATUS_INVALID_ARGUMENT);
    EXPECT_SAME(gb_cd_forces(bed, forces, DISKS, (size_t *)(void *)(mem_a + 64)),
                GB_STATUS_INVALID_ARGUMENT);
    EXPECT_SAME(gb_cd_net_forces(bed, (GbNetForce *)(void *)(mem_a + 64), DISKS, &sz),
                GB_STATUS_INVALID_ARGUMENT);
    EXPECT_SAME(gb_cd_as_bed(bed, (const GbBed **)(void *)(mem_a + 64)),
                GB_STATUS_INVALID_ARGUMENT);
    EXPECT_SAME(gb_cd_set_def(bed, (const GbCdDef *)(void *)(mem_a + 64)),
                GB_STATUS_INVALID_ARGUMENT);
    EXPECT_SAME(gb_cd_force_bearing(bed, NAN, &sz), GB_STATUS_NON_FINITE);

    /* ---- buffers: the query form, too small (nothing written), exact ---- */
    {
        size_t nb = 0, nf = 0, nn = 0;
        EXPECT_SAME(gb_cd_bodies(bed, NULL, 0, &nb), GB_STATUS_OK);
        EXPECT_SAME(gb_cd_forces(bed, NULL, 0, &nf), GB_STATUS_OK);
        EXPECT_SAME(gb_cd_net_forces(bed, NULL, 0, &nn), GB_STATUS_OK);
        CHECK(nb == n0 && nn == n0 && nf > 0 && nf <= sizeof forces / sizeof forces[0]);
        memset(bodies, 0xA5, sizeof bodies);
        memset(forces, 0xA5, sizeof forces);
        memset(net, 0xA5, sizeof net);
        memset(disp, 0xA5, sizeof disp);
        sz = 77;
        EXPECT_SAME(gb_cd_bodies(bed, bodies, nb - 1, &sz), GB_STATUS_BUFFER_TOO_SMALL);
        EXPECT_SAME(gb_cd_forces(bed, forces, nf - 1, &sz), GB_STATUS_BUFFER_TOO_SMALL);
        EXPECT_SAME(gb_cd_net_forces(bed, net, nn - 1, &sz), GB_STATUS_BUFFER_TOO_SMALL);
        EXPECT_SAME(gb_cd_relax(bed, disp, n0 - 1, &rs), GB_STATUS_BUFFER_TOO_SMALL);
        EXPECT_SAME(gb_cd_relax(bed, disp, 0, &rs), GB_STATUS_BUFFER_TOO_SMALL);
        CHECK(sz == 77);
        CHECK(all_bytes(bodies, sizeof bodies, 0xA5) && all_bytes(forces, sizeof forces, 0xA5) &&
              all_bytes(net, sizeof net, 0xA5) && all_bytes(disp, sizeof disp, 0xA5));
        EXPECT_SAME(gb_cd_bodies(bed, bodies, nb, &sz), GB_STATUS_OK);
        CHECK(sz == nb && all_bytes((unsigned char *)bodies + nb * sizeof bodies[0],
                                    sizeof bodies - nb * sizeof bodies[0], 0xA5));
        for (k = 0; k < nb; k++) REQUIRE(bodies[k].fixed == (k < base ? 1u : 0u));
        EXPECT_SAME(gb_cd_forces(bed, forces, nf, &sz), GB_STATUS_OK);
        CHECK(sz == nf);
        for (k = 0; k < nf; k++) REQUIRE(forces[k].normal >= 0 && forces[k].i >= base);
        EXPECT_SAME(gb_cd_net_forces(bed, net, nn, &sz), GB_STATUS_OK);
        CHECK(sz == nn);
        EXPECT_SAME(gb_cd_info(bed, &info), GB_STATUS_OK);
        CHECK(info.contacts == nf && info.contact_capacity == ccap && info.contacts_needed == 0);
        CHECK(info.alert_distance > 0.28 && info.alert_distance < 0.3 && info.mass_mean > 0);
    }

    /* ---- disk capacity: all or nothing ---- */
    run.steps = 77;
    EXPECT_SAME(gb_cd_deposit(bed, cap - n0 + 1, &run), GB_STATUS_CAPACITY_EXCEEDED);
    EXPECT_SAME(gb_cd_deposit(bed, SIZE_MAX, &run), GB_STATUS_CAPACITY_EXCEEDED);
    CHECK(run.steps == 77);

    /* ---- after every refusal above, the bed steps exactly like the pristine copy ---- */
    EXPECT(gb_cd_step(bed, &st), GB_STATUS_OK);
    {
        GbStepStats st2;
        EXPECT(gb_cd_step(copy, &st2), GB_STATUS_OK);
        CHECK(cd_hash_of(bed) == cd_hash_of(copy) && memcmp(&st, &st2, sizeof st) == 0);
        EXPECT(gb_cd_deposit(bed, 2, &run), GB_STATUS_OK);
        EXPECT(gb_cd_deposit(copy, 2, &run), GB_STATUS_OK);
        CHECK(cd_hash_of(bed) == cd_hash_of(copy));
    }
    h0 = cd_hash_of(bed);
    b0 = bed_hash_of(bed);
    n0 = len_of(bed);

    /* ---- contact capacity: a step is refused whole ---- */
    {
        /* A CA packing of 10 disks with room for 1 contact. */
        size_t sb = 0;
        uint64_t hs;
        EXPECT(gb_cd_size(&def, &cdef, cap, 1, &sb), GB_STATUS_OK);
        EXPECT(gb_cd_init(mem_b, sizeof mem_b, &def, &cdef, cap, 1, 10, &small), GB_STATUS_OK);
        hs = cd_hash_of(small);
        st.sweeps = 77;
        EXPECT(gb_cd_step(small, &st), GB_STATUS_CONTACT_CAPACITY_EXCEEDED);
        CHECK(cd_hash_of(small) == hs && st.sweeps == 77);
        EXPECT(gb_cd_step(small, &st), GB_STATUS_CONTACT_CAPACITY_EXCEEDED);
        CHECK(cd_hash_of(small) == hs);
        EXPECT(gb_cd_info(small, &info), GB_STATUS_OK);
        CHECK(info.contacts_needed > 1 && info.contact_capacity == 1);
        EXPECT(gb_cd_counters(small, &cnt), GB_STATUS_OK);
        CHECK(cnt.capacity_refusals == 2 && cnt.steps == 0);
        /* A relaxation of the CA packing at rest: refused at its first step; the bed was at
         * rest, so the motion reset changes nothing. */
        memset(disp, 0xA5, sizeof disp);
        EXPECT(gb_cd_relax(small, disp, cap, &rs), GB_STATUS_CONTACT_CAPACITY_EXCEEDED);
        CHECK(cd_hash_of(small) == hs && all_bytes(disp, sizeof disp, 0xA5));
        EXPECT(gb_cd_deinit(small), GB_STATUS_OK);
        /* CD deposition with no contact room: the documented partial failure. The first disk
         * is released, its first step refused; the released disk stays. */
        EXPECT(gb_cd_init(mem_b, sizeof mem_b, &def, &cdef, cap, 0, 0, &small), GB_STATUS_OK);
        run.steps = 77;
        EXPECT(gb_cd_deposit(small, 3, &run), GB_STATUS_CONTACT_CAPACITY_EXCEEDED);
        CHECK(run.steps == 77 && len_of(small) == base + 1);
        EXPECT(gb_cd_counters(small, &cnt), GB_STATUS_OK);
        CHECK(cnt.released == 1 && cnt.steps == 0 && cnt.capacity_refusals == 1);
        /* Settling it is refused alike, nothing written; a second release is fine. */
        run.steps = 77;
        u32 = 77;
        EXPECT(gb_cd_run_until_settled(small, 4, &run, &u32), GB_STATUS_CONTACT_CAPACITY_EXCEEDED);
        CHECK(run.steps == 77 && u32 == 77 && len_of(small) == base + 1);
        EXPECT(gb_cd_release(small, &sz), GB_STATUS_OK);
        CHECK(sz == base + 1 && len_of(small) == base + 2);
        EXPECT(gb_cd_deinit(small), GB_STATUS_OK);
    }

    /* ---- released beds ---- */
    memcpy(mem_b, mem_a, bytes);
    small = (GbCdBed *)(void *)mem_b;
    EXPECT(gb_cd_deinit(small), GB_STATUS_OK);
    EXPECT(gb_cd_deinit(small), GB_STATUS_NOT_INITIALIZED);
    EXPECT(gb_cd_step(small, &st), GB_STATUS_NOT_INITIALIZED);
    EXPECT(gb_cd_state_hash(small, &u), GB_STATUS_NOT_INITIALIZED);
    EXPECT(gb_bed_len((const GbBed *)(void *)small, &sz), GB_STATUS_NOT_INITIALIZED);
    cd_unchanged("deinit of a copy");

    /* ---- a corrupted CD header is not a bed ---- */
    memcpy(mem_b, mem_a, bytes);
    {
        /* The CD header follows the CA header and state; flip each of the first 4 KiB of
         * words after the magic in turn and require every call to stay safe: either a status
         * or, when the flipped word is not checked (a state field), success. */
        size_t w;
        for (w = 1; w < 512 && w * 8 < bytes; w++) {
            GbStatus s1;
            memcpy(mem_b, mem_a, bytes);
            mem_b[w] ^= (uint64_t)1 << 40;
            s1 = gb_cd_state_hash((const GbCdBed *)(void *)mem_b, &u);
            REQUIRE(s1 == GB_STATUS_OK || s1 == GB_STATUS_NOT_INITIALIZED);
        }
        PASS("corrupted header words -> GB_STATUS_OK or GB_STATUS_NOT_INITIALIZED");
    }

    /* ---- the bed still works ---- */
    EXPECT(gb_cd_deposit(bed, cap - n0, &run), GB_STATUS_OK);
    CHECK(len_of(bed) == cap);
    EXPECT(gb_cd_deposit(bed, 1, &run), GB_STATUS_CAPACITY_EXCEEDED);
    EXPECT(gb_cd_deposit(bed, 0, &run), GB_STATUS_OK);
    CHECK(run.steps == 0 && run.disks == 0);
    EXPECT(gb_cd_relax(bed, disp, cap, &rs), GB_STATUS_OK);
    CHECK(rs.settled == 1 && rs.run.steps > 0);
    for (k = base; k < cap; k++) REQUIRE(disp[k] >= 0 && disp[k] <= rs.disp_max);
    for (k = 0; k < base; k++) REQUIRE(disp[k] == 0);
    EXPECT(gb_cd_deinit(bed), GB_STATUS_OK);

    printf("cd_bad_input: %d cases passed\n", check_count());
    return 0;
}
