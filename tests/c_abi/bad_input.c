/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * bad_input.c: every kind of bad input through the C ABI, with the status each must return.
 *
 * For each failing call it checks the status, that the outputs were not written (sentinel
 * values and byte patterns) and, for calls on a live bed, that the bed is unchanged (state hash
 * and length before and after). Run by the test `c_bad_input_under_sanitizers` (crate
 * granbed-tests), compiled with -std=c99 -Wall -Wextra -Wpedantic -Werror and
 * -fsanitize=address,undefined: a single memory error or UB report fails the test.
 *
 * Misaligned pointers are made by offsetting a char pointer and converting it; C leaves such a
 * conversion undefined in theory, but no access happens through it (the library refuses it
 * first), and that is exactly the case being tested.
 *
 * Snapshots: every truncation and every single-bit flip of a good snapshot, restored over a
 * live bed, must give GB_STATUS_BAD_SNAPSHOT and leave that bed as it was.
 *
 * Prints one "ok <case>" line per case and "bad_input: N cases passed"; exits 1 on the first
 * failure, naming it.
 */
#include <inttypes.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granbed.h"
#include "check.h"

#define DISKS 200
#define WORDS 8192 /* 64 KiB per buffer: enough for the scenes below */

static uint64_t mem_a[WORDS], mem_b[WORDS], zeros[WORDS];
static unsigned char snap[32768], snap_bad[32768];
static uint64_t scratch_words[512]; /* 8-aligned, so scratch + k is aligned to gcd(8, k) */
#define scratch ((unsigned char *)scratch_words)

static uint64_t hash_of(const GbBed *bed)
{
    uint64_t h = 0;
    if (gb_bed_state_hash(bed, &h) != GB_STATUS_OK) FAIL("gb_bed_state_hash on a live bed");
    return h;
}

static size_t len_of(const GbBed *bed)
{
    size_t n = 0;
    if (gb_bed_len(bed, &n) != GB_STATUS_OK) FAIL("gb_bed_len on a live bed");
    return n;
}

/* The bed's hash and length at the start of the current group of cases. */
static uint64_t h0;
static size_t n0;

static void bed_unchanged(const GbBed *bed, const char *after)
{
    if (hash_of(bed) != h0 || len_of(bed) != n0) FAIL("bed changed after %s", after);
}

/* The snapshot checksum (FNV-1a 64 over little-endian 8-byte words, the last one zero-padded),
 * to forge a snapshot whose checksum is right but whose content is not. */
static void fix_checksum(unsigned char *b, size_t n)
{
    uint64_t h = 0xcbf29ce484222325ull;
    size_t k, j;
    for (k = 0; k < n - 8; k += 8)
        for (j = 0; j < 8; j++) {
            h ^= (k + j < n - 8) ? b[k + j] : 0u;
            h *= 0x100000001b3ull;
        }
    for (j = 0; j < 8; j++) b[n - 8 + j] = (unsigned char)(h >> (8 * j));
}

static int all_bytes(const void *p, size_t n, unsigned char v)
{
    const unsigned char *c = (const unsigned char *)p;
    size_t k;
    for (k = 0; k < n; k++)
        if (c[k] != v) return 0;
    return 1;
}

int main(void)
{
    GbBedDef def = gb_bed_def_default();
    GbMetricsDef mdef = gb_metrics_def_default();
    GbBed *bed = NULL, *out_bed;
    GbBed *const sentinel_bed = (GbBed *)(void *)scratch;
    size_t base = 0, bytes = 0, cap, sz;
    uint64_t u;
    GbMetrics m;
    GbCounters counters;
    GbDisk disks[DISKS + 64];
    GbContact contacts[4 * DISKS];
    uint64_t bins[18];
    char ver[64];

    /* ---- the reference bed ---- */
    EXPECT(gb_bed_def_base_count(&def, &base), GB_STATUS_OK);
    cap = base + DISKS;
    EXPECT(gb_bed_size(&def, cap, &bytes), GB_STATUS_OK);
    CHECK(bytes <= sizeof mem_a && bytes % gb_bed_align() == 0);
    CHECK((uintptr_t)mem_a % gb_bed_align() == 0);
    EXPECT(gb_bed_init(mem_a, sizeof mem_a, &def, cap, &bed), GB_STATUS_OK);
    CHECK((void *)bed == (void *)mem_a);
    EXPECT(gb_bed_deposit(bed, DISKS / 2), GB_STATUS_OK);
    h0 = hash_of(bed);
    n0 = len_of(bed);

    /* ---- version and status texts ---- */
    CHECK(strcmp(gb_version(), GB_VERSION_STRING) == 0);
    sprintf(ver, "%d.%d.%d", GB_VERSION_MAJOR, GB_VERSION_MINOR, GB_VERSION_PATCH);
    CHECK(strcmp(gb_version(), ver) == 0);
    {
        unsigned s;
        for (s = 0; s < 300; s++) REQUIRE(gb_status_string(s) != NULL);
        CHECK(strcmp(gb_status_string(GB_STATUS_OK), "success") == 0);
        CHECK(strcmp(gb_status_string(11), "unknown status") == 0);
        CHECK(strcmp(gb_status_string(0xFFFFFFFFu), "unknown status") == 0);
        CHECK(strcmp(gb_status_string(GB_STATUS_CAPACITY_EXCEEDED), "disk capacity exhausted") == 0);
    }

    /* ---- NULL pointers: every pointer argument of every function ---- */
    sz = 77;
    u = 77;
    out_bed = sentinel_bed;
    EXPECT(gb_bed_def_base_count(NULL, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_def_base_count(&def, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_size(NULL, cap, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_size(&def, cap, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_init(NULL, sizeof mem_b, &def, cap, &out_bed), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_init(mem_b, sizeof mem_b, NULL, cap, &out_bed), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_init(mem_b, sizeof mem_b, &def, cap, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_deinit(NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_deposit(NULL, 1), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_len(NULL, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_len(bed, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_capacity(NULL, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_capacity(bed, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_base_count(NULL, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_base_count(bed, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_counters(NULL, &counters), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_counters(bed, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_state_hash(NULL, &u), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_state_hash(bed, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_disks(NULL, disks, DISKS, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_disks(bed, NULL, DISKS, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_disks(bed, disks, DISKS, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_measure(NULL, &mdef, &m), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_measure(bed, NULL, &m), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_measure(bed, &mdef, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_contacts(NULL, &mdef, contacts, 10, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_contacts(bed, NULL, contacts, 10, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_contacts(bed, &mdef, NULL, 10, &sz), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_contacts(bed, &mdef, contacts, 10, NULL), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_angle_histogram(NULL, &mdef, bins, 18, &u), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_angle_histogram(bed, NULL, bins, 18, &u), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_angle_histogram(bed, &mdef, NULL, 18, &u), GB_STATUS_NULL_ARGUMENT);
    EXPECT(gb_bed_angle_histogram(bed, &mdef, bins, 18, NULL), GB_STATUS_NULL_ARGUMENT);
    CHECK(sz == 77 && u == 77 && out_bed == sentinel_bed);
    bed_unchanged(bed, "NULL arguments");

    /* ---- buffers too small: nothing written ---- */
    memset(mem_b, 0xA5, sizeof mem_b);
    out_bed = sentinel_bed;
    EXPECT(gb_bed_init(mem_b, bytes - 1, &def, cap, &out_bed), GB_STATUS_BUFFER_TOO_SMALL);
    EXPECT(gb_bed_init(mem_b, 0, &def, cap, &out_bed), GB_STATUS_BUFFER_TOO_SMALL);
    {
        size_t k;
        const unsigned char *p = (const unsigned char *)mem_b;
        for (k = 0; k < sizeof mem_b; k++) REQUIRE(p[k] == 0xA5);
    }
    CHECK(out_bed == sentinel_bed);
    memset(disks, 0xA5, sizeof disks);
    sz = 77;
    EXPECT(gb_bed_disks(bed, disks, n0 - 1, &sz), GB_STATUS_BUFFER_TOO_SMALL);
    EXPECT(gb_bed_disks(bed, disks, 0, &sz), GB_STATUS_BUFFER_TOO_SMALL);
    CHECK(sz == 77);
    {
        size_t k;
        const unsigned char *p = (const unsigned char *)disks;
        for (k = 0; k < sizeof disks; k++) REQUIRE(p[k] == 0xA5);
    }
    EXPECT(gb_bed_disks(bed, NULL, 0, &sz), GB_STATUS_OK); /* the query form */
    CHECK(sz == n0);
    EXPECT(gb_bed_contacts(bed, &mdef, NULL, 0, &sz), GB_STATUS_OK);
    CHECK(sz > 1 && sz <= sizeof contacts / sizeof contacts[0]);
    {
        size_t nc = sz, k;
        const unsigned char *p = (const unsigned char *)contacts;
        memset(contacts, 0xA5, sizeof contacts);
        sz = 77;
        EXPECT(gb_bed_contacts(bed, &mdef, contacts, nc - 1, &sz), GB_STATUS_BUFFER_TOO_SMALL);
        CHECK(sz == 77);
        for (k = 0; k < sizeof contacts; k++) REQUIRE(p[k] == 0xA5);
        EXPECT(gb_bed_contacts(bed, &mdef, contacts, nc, &sz), GB_STATUS_OK);
        CHECK(sz == nc);
        EXPECT(gb_bed_measure(bed, &mdef, &m), GB_STATUS_OK);
        CHECK(m.contacts == nc);
        EXPECT(gb_bed_angle_histogram(bed, &mdef, bins, 18, &u), GB_STATUS_OK);
        CHECK(u == nc);
        for (k = 0, u = 0; k < 18; k++) u += bins[k];
        CHECK(u == nc);
    }
    bed_unchanged(bed, "small buffers");

    /* ---- misaligned pointers ---- */
    out_bed = sentinel_bed;
    EXPECT(gb_bed_init((unsigned char *)mem_b + 4, sizeof mem_b - 8, &def, cap, &out_bed),
           GB_STATUS_MISALIGNED);
    EXPECT(gb_bed_init(mem_b, sizeof mem_b, &def, cap, (GbBed **)(void *)(scratch + 1)),
           GB_STATUS_MISALIGNED);
    EXPECT(gb_bed_init(mem_b, sizeof mem_b, (const GbBedDef *)(void *)(scratch + 4), cap, &out_bed),
           GB_STATUS_MISALIGNED);
    EXPECT(gb_bed_size(&def, cap, (size_t *)(void *)(scratch + 1)), GB_STATUS_MISALIGNED);
    EXPECT(gb_bed_len(bed, (size_t *)(void *)(scratch + 4)), GB_STATUS_MISALIGNED);
    EXPECT(gb_bed_state_hash(bed, (uint64_t *)(void *)(scratch + 2)), GB_STATUS_MISALIGNED);
    EXPECT(gb_bed_counters(bed, (GbCounters *)(void *)(scratch + 4)), GB_STATUS_MISALIGNED);
    EXPECT(gb_bed_disks(bed, (GbDisk *)(void *)(scratch + 4), 8, &sz), GB_STATUS_MISALIGNED);
    EXPECT(gb_bed_measure(bed, &mdef, (GbMetrics *)(void *)(scratch + 4)), GB_STATUS_MISALIGNED);
    EXPECT(gb_bed_contacts(bed, &mdef, (GbContact *)(void *)(scratch + 4), 8, &sz),
           GB_STATUS_MISALIGNED);
    EXPECT(gb_bed_angle_histogram(bed, &mdef, (uint64_t *)(void *)(scratch + 4), 8, &u),
           GB_STATUS_MISALIGNED);
    EXPECT(gb_bed_deposit((GbBed *)(void *)((unsigned char *)mem_a + 4), 1), GB_STATUS_MISALIGNED);
    EXPECT(gb_bed_len((const GbBed *)(void *)((unsigned char *)mem_a + 4), &sz), GB_STATUS_MISALIGNED);
    CHECK(out_bed == sentinel_bed);
    bed_unchanged(bed, "misaligned pointers");

    /* ---- capacity exhausted: all or nothing ---- */
    EXPECT(gb_bed_deposit(bed, cap - n0 + 1), GB_STATUS_CAPACITY_EXCEEDED);
    EXPECT(gb_bed_deposit(bed, SIZE_MAX), GB_STATUS_CAPACITY_EXCEEDED);
    bed_unchanged(bed, "capacity exceeded");

    /* ---- bad definitions: NaN, inf, negative, out of range, bad enums, no cookie ----
     * Each is tried on gb_bed_size, gb_bed_def_base_count and on gb_bed_init over the live bed,
     * which must stay intact. */
#define BAD_DEF(field_stmt, want)                                                        \
    do {                                                                                 \
        GbBedDef d = gb_bed_def_default();                                               \
        field_stmt;                                                                      \
        sz = 77;                                                                         \
        out_bed = sentinel_bed;                                                          \
        EXPECT(gb_bed_size(&d, cap, &sz), want);                                         \
        EXPECT(gb_bed_def_base_count(&d, &sz), want);                                    \
        EXPECT(gb_bed_init(mem_a, sizeof mem_a, &d, cap, &out_bed), want);               \
        CHECK(sz == 77 && out_bed == sentinel_bed);                                      \
        bed_unchanged(bed, #field_stmt);                                                 \
    } while (0)
    BAD_DEF(d.width = NAN, GB_STATUS_NON_FINITE);
    BAD_DEF(d.width = INFINITY, GB_STATUS_NON_FINITE);
    BAD_DEF(d.radius = NAN, GB_STATUS_NON_FINITE);
    BAD_DEF(d.radius_max = -INFINITY, GB_STATUS_NON_FINITE);
    BAD_DEF(d.base_radius = INFINITY, GB_STATUS_NON_FINITE);
    BAD_DEF(d.theta_c_deg = NAN, GB_STATUS_NON_FINITE);
    BAD_DEF(d.theta_c_deg = -1.0, GB_STATUS_THETA_OUT_OF_RANGE);
    BAD_DEF(d.theta_c_deg = 90.5, GB_STATUS_THETA_OUT_OF_RANGE);
    BAD_DEF(d.theta_c_deg = 1e300, GB_STATUS_THETA_OUT_OF_RANGE);
    BAD_DEF(d.radius = -0.5, GB_STATUS_INVALID_RADIUS);
    BAD_DEF(d.radius = 0.0, GB_STATUS_INVALID_RADIUS);
    BAD_DEF(d.base_radius = -0.5, GB_STATUS_INVALID_RADIUS);
    BAD_DEF(d.radius_max = 0.25, GB_STATUS_INVALID_RADIUS);
    BAD_DEF(d.width = -32.0, GB_STATUS_WIDTH_TOO_SMALL);
    BAD_DEF(d.width = 1.0, GB_STATUS_WIDTH_TOO_SMALL);
    BAD_DEF(d.width = 32.5, GB_STATUS_WIDTH_NOT_MULTIPLE);
    BAD_DEF(d.width = 1e8, GB_STATUS_INVALID_ARGUMENT);
    BAD_DEF(d.lateral = 2, GB_STATUS_INVALID_ENUM);
    BAD_DEF(d.lateral = 0xFFFFFFFFu, GB_STATUS_INVALID_ENUM);
    BAD_DEF(d.bottom = 2, GB_STATUS_INVALID_ENUM);
    BAD_DEF(d.bottom = 99, GB_STATUS_INVALID_ENUM);
    BAD_DEF(memset(&d, 0, sizeof d), GB_STATUS_UNINITIALIZED_DEF);
    BAD_DEF(memset(&d, 0xFF, sizeof d), GB_STATUS_UNINITIALIZED_DEF);
    BAD_DEF(d.cookie ^= 1u, GB_STATUS_UNINITIALIZED_DEF);
    /* Capacity outside [base count, 2^32 - 2]. */
    sz = 77;
    EXPECT(gb_bed_size(&def, base - 1, &sz), GB_STATUS_INVALID_ARGUMENT);
    EXPECT(gb_bed_size(&def, SIZE_MAX, &sz), GB_STATUS_INVALID_ARGUMENT);
    EXPECT(gb_bed_init(mem_a, sizeof mem_a, &def, base - 1, &out_bed), GB_STATUS_INVALID_ARGUMENT);
    CHECK(sz == 77 && out_bed == sentinel_bed);
    bed_unchanged(bed, "bad capacity");

    /* ---- bad metric definitions ---- */
#define BAD_MDEF(field_stmt, want)                                                       \
    do {                                                                                 \
        GbMetricsDef d = gb_metrics_def_default();                                       \
        GbMetrics before;                                                                \
        field_stmt;                                                                      \
        memset(&m, 0x5A, sizeof m);                                                      \
        memcpy(&before, &m, sizeof m);                                                   \
        memset(bins, 0x5A, sizeof bins);                                                 \
        sz = 77;                                                                         \
        u = 77;                                                                          \
        EXPECT(gb_bed_measure(bed, &d, &m), want);                                       \
        EXPECT(gb_bed_contacts(bed, &d, contacts, 10, &sz), want);                       \
        EXPECT(gb_bed_angle_histogram(bed, &d, bins, 18, &u), want);                     \
        CHECK(memcmp(&m, &before, sizeof m) == 0 && sz == 77 && u == 77);                \
        CHECK(bins[0] == 0x5A5A5A5A5A5A5A5Aull && bins[17] == 0x5A5A5A5A5A5A5A5Aull);     \
        bed_unchanged(bed, #field_stmt);                                                 \
    } while (0)
    BAD_MDEF(d.contact_tol = NAN, GB_STATUS_NON_FINITE);
    BAD_MDEF(d.contact_tol = INFINITY, GB_STATUS_NON_FINITE);
    BAD_MDEF(d.contact_tol = -1e-6, GB_STATUS_INVALID_ARGUMENT);
    BAD_MDEF(d.contact_tol = 0.1, GB_STATUS_INVALID_ARGUMENT);
    BAD_MDEF(d.samples_per_d = 0, GB_STATUS_INVALID_ARGUMENT);
    BAD_MDEF(d.reserved = 1, GB_STATUS_INVALID_ARGUMENT);
    BAD_MDEF(d.band = 2, GB_STATUS_INVALID_ENUM);
    BAD_MDEF(memset(&d, 0, sizeof d), GB_STATUS_UNINITIALIZED_DEF);

    /* ---- outputs pointing into the bed ---- */
    EXPECT(gb_bed_len(bed, (size_t *)(void *)(mem_a + 8)), GB_STATUS_INVALID_ARGUMENT);
    EXPECT(gb_bed_state_hash(bed, mem_a + 9), GB_STATUS_INVALID_ARGUMENT);
    EXPECT(gb_bed_measure(bed, &mdef, (GbMetrics *)(void *)(mem_a + 16)), GB_STATUS_INVALID_ARGUMENT);
    EXPECT(gb_bed_disks(bed, (GbDisk *)(void *)(mem_a + 100), 4, &sz), GB_STATUS_INVALID_ARGUMENT);
    bed_unchanged(bed, "outputs inside the bed");

    /* ---- memory that is not (or no longer) a bed ---- */
    EXPECT(gb_bed_deposit((GbBed *)(void *)zeros, 1), GB_STATUS_NOT_INITIALIZED);
    EXPECT(gb_bed_len((const GbBed *)(void *)zeros, &sz), GB_STATUS_NOT_INITIALIZED);
    EXPECT(gb_bed_measure((const GbBed *)(void *)zeros, &mdef, &m), GB_STATUS_NOT_INITIALIZED);
    EXPECT(gb_bed_deinit((GbBed *)(void *)zeros), GB_STATUS_NOT_INITIALIZED);
    memset(mem_b, 0xA5, sizeof mem_b);
    EXPECT(gb_bed_state_hash((const GbBed *)(void *)mem_b, &u), GB_STATUS_NOT_INITIALIZED);
    /* A byte copy is a bed of its own; corrupting its header makes it "not a bed". */
    memcpy(mem_b, mem_a, bytes);
    CHECK(hash_of((const GbBed *)(void *)mem_b) == h0);
    mem_b[3] ^= 1; /* capacity */
    EXPECT(gb_bed_deposit((GbBed *)(void *)mem_b, 1), GB_STATUS_NOT_INITIALIZED);
    mem_b[3] ^= 1;
    EXPECT(gb_bed_deposit((GbBed *)(void *)mem_b, 1), GB_STATUS_OK);
    CHECK(hash_of((const GbBed *)(void *)mem_b) != h0);
    EXPECT(gb_bed_deinit((GbBed *)(void *)mem_b), GB_STATUS_OK);
    EXPECT(gb_bed_deposit((GbBed *)(void *)mem_b, 1), GB_STATUS_NOT_INITIALIZED);
    EXPECT(gb_bed_state_hash((const GbBed *)(void *)mem_b, &u), GB_STATUS_NOT_INITIALIZED);
    EXPECT(gb_bed_deinit((GbBed *)(void *)mem_b), GB_STATUS_NOT_INITIALIZED);
    bed_unchanged(bed, "copy and release");

    /* ---- snapshots ---- */
    {
        size_t snap_len = 0, rbytes = 0, k;
        GbBed *rb = sentinel_bed;
        EXPECT(gb_bed_snapshot_size(bed, &snap_len), GB_STATUS_OK);
        CHECK(snap_len > 100 && snap_len <= sizeof snap);
        /* NULL pointers. */
        sz = 77;
        EXPECT(gb_bed_snapshot_size(NULL, &sz), GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_bed_snapshot_size(bed, NULL), GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_bed_snapshot_save(NULL, snap, sizeof snap, &sz), GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_bed_snapshot_save(bed, NULL, sizeof snap, &sz), GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_bed_snapshot_save(bed, snap, sizeof snap, NULL), GB_STATUS_NULL_ARGUMENT);
        CHECK(sz == 77);
        /* Too small: nothing written. */
        memset(snap, 0xA5, sizeof snap);
        EXPECT(gb_bed_snapshot_save(bed, snap, snap_len - 1, &sz), GB_STATUS_BUFFER_TOO_SMALL);
        EXPECT(gb_bed_snapshot_save(bed, snap, 0, &sz), GB_STATUS_BUFFER_TOO_SMALL);
        EXPECT(gb_bed_snapshot_save(bed, NULL, 0, &sz), GB_STATUS_BUFFER_TOO_SMALL);
        CHECK(sz == 77 && all_bytes(snap, sizeof snap, 0xA5));
        /* Into the bed itself, misaligned outputs, memory that is not a bed. */
        EXPECT(gb_bed_snapshot_save(bed, mem_a + 100, sizeof mem_a - 800, &sz),
               GB_STATUS_INVALID_ARGUMENT);
        EXPECT(gb_bed_snapshot_save(bed, snap, sizeof snap, (size_t *)(void *)(mem_a + 2)),
               GB_STATUS_INVALID_ARGUMENT);
        EXPECT(gb_bed_snapshot_size(bed, (size_t *)(void *)(scratch + 4)), GB_STATUS_MISALIGNED);
        EXPECT(gb_bed_snapshot_save(bed, snap, sizeof snap, (size_t *)(void *)(scratch + 1)),
               GB_STATUS_MISALIGNED);
        EXPECT(gb_bed_snapshot_size((const GbBed *)(void *)zeros, &sz), GB_STATUS_NOT_INITIALIZED);
        EXPECT(gb_bed_snapshot_save((const GbBed *)(void *)zeros, snap, sizeof snap, &sz),
               GB_STATUS_NOT_INITIALIZED);
        CHECK(sz == 77 && all_bytes(snap, sizeof snap, 0xA5));
        bed_unchanged(bed, "snapshot save errors");
        /* The good snapshot (odd offset: no alignment needed). */
        EXPECT(gb_bed_snapshot_save(bed, snap + 1, sizeof snap - 1, &sz), GB_STATUS_OK);
        CHECK(sz == snap_len && snap[0] == 0xA5 && snap[snap_len + 1] == 0xA5);
        memmove(snap, snap + 1, snap_len);
        bed_unchanged(bed, "snapshot save");
        EXPECT(gb_bed_snapshot_restore_size(snap, snap_len, 0, &rbytes), GB_STATUS_OK);
        CHECK(rbytes == bytes && rbytes <= sizeof mem_b);

        /* Restore: NULLs, alignment, sizes; mem_b (pattern 0xA5) must stay as it is. */
        memset(mem_b, 0xA5, sizeof mem_b);
        sz = 77;
        EXPECT(gb_bed_snapshot_restore_size(NULL, snap_len, 0, &sz), GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_bed_snapshot_restore_size(snap, snap_len, 0, NULL), GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_bed_snapshot_restore_size(snap, snap_len, 0, (size_t *)(void *)(scratch + 2)),
               GB_STATUS_MISALIGNED);
        EXPECT(gb_bed_snapshot_restore(NULL, sizeof mem_b, snap, snap_len, 0, &rb),
               GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_bed_snapshot_restore(mem_b, sizeof mem_b, NULL, snap_len, 0, &rb),
               GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_bed_snapshot_restore(mem_b, sizeof mem_b, snap, snap_len, 0, NULL),
               GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_bed_snapshot_restore((unsigned char *)mem_b + 4, sizeof mem_b - 8, snap, snap_len,
                                       0, &rb),
               GB_STATUS_MISALIGNED);
        EXPECT(gb_bed_snapshot_restore(mem_b, sizeof mem_b, snap, snap_len, 0,
                                       (GbBed **)(void *)(scratch + 4)),
               GB_STATUS_MISALIGNED);
        EXPECT(gb_bed_snapshot_restore(mem_b, rbytes - 1, snap, snap_len, 0, &rb),
               GB_STATUS_BUFFER_TOO_SMALL);
        EXPECT(gb_bed_snapshot_restore(mem_b, 0, snap, snap_len, 0, &rb),
               GB_STATUS_BUFFER_TOO_SMALL);
        /* Capacity below the saved disk count (and below the base count), or absurd. */
        EXPECT(gb_bed_snapshot_restore_size(snap, snap_len, n0 - 1, &sz),
               GB_STATUS_CAPACITY_EXCEEDED);
        EXPECT(gb_bed_snapshot_restore(mem_b, sizeof mem_b, snap, snap_len, n0 - 1, &rb),
               GB_STATUS_CAPACITY_EXCEEDED);
        EXPECT(gb_bed_snapshot_restore(mem_b, sizeof mem_b, snap, snap_len, 1, &rb),
               GB_STATUS_CAPACITY_EXCEEDED);
        EXPECT(gb_bed_snapshot_restore_size(snap, snap_len, SIZE_MAX, &sz),
               GB_STATUS_INVALID_ARGUMENT);
        EXPECT(gb_bed_snapshot_restore(mem_b, sizeof mem_b, snap, snap_len, SIZE_MAX, &rb),
               GB_STATUS_INVALID_ARGUMENT);
        /* Outputs or the snapshot inside the target memory. */
        EXPECT(gb_bed_snapshot_restore(mem_b, sizeof mem_b, snap, snap_len, 0,
                                       (GbBed **)(void *)(mem_b + 3)),
               GB_STATUS_INVALID_ARGUMENT);
        CHECK(sz == 77 && rb == sentinel_bed && all_bytes(mem_b, sizeof mem_b, 0xA5));
        memcpy((unsigned char *)mem_b + 1000, snap, snap_len);
        EXPECT(gb_bed_snapshot_restore(mem_b, sizeof mem_b, (unsigned char *)mem_b + 1000, snap_len,
                                       0, &rb),
               GB_STATUS_INVALID_ARGUMENT);
        CHECK(memcmp((unsigned char *)mem_b + 1000, snap, snap_len) == 0 && rb == sentinel_bed);
        memset(mem_b, 0xA5, sizeof mem_b);

        /* Damaged snapshots, restored over the live bed: refused, the bed untouched. */
        EXPECT(gb_bed_snapshot_restore(mem_a, sizeof mem_a, snap, snap_len - 1, 0, &rb),
               GB_STATUS_BAD_SNAPSHOT);
        EXPECT(gb_bed_snapshot_restore(mem_a, sizeof mem_a, snap, 0, 0, &rb),
               GB_STATUS_BAD_SNAPSHOT);
        EXPECT(gb_bed_snapshot_restore(mem_a, sizeof mem_a, zeros, snap_len, 0, &rb),
               GB_STATUS_BAD_SNAPSHOT);
        EXPECT(gb_bed_snapshot_restore_size(snap, 17, 0, &sz), GB_STATUS_BAD_SNAPSHOT);
        for (k = 0; k < snap_len; k++) {
            if (gb_bed_snapshot_restore(mem_a, sizeof mem_a, snap, k, 0, &rb) !=
                GB_STATUS_BAD_SNAPSHOT)
                FAIL("snapshot truncated to %zu bytes was not refused", k);
        }
        PASS("every truncation (%zu) -> GB_STATUS_BAD_SNAPSHOT", snap_len);
        bed_unchanged(bed, "truncated snapshots");
        for (k = 0; k < snap_len; k++) {
            memcpy(snap_bad, snap, snap_len);
            snap_bad[k] ^= (unsigned char)(1u << (k % 8));
            if (gb_bed_snapshot_restore(mem_a, sizeof mem_a, snap_bad, snap_len, 0, &rb) !=
                GB_STATUS_BAD_SNAPSHOT)
                FAIL("snapshot with byte %zu flipped was not refused", k);
        }
        PASS("every bit flip (%zu bytes) -> GB_STATUS_BAD_SNAPSHOT", snap_len);
        bed_unchanged(bed, "corrupted snapshots");
        /* Checksums put right, content wrong: another version, kind, NaN disk, bad enum. */
        memcpy(snap_bad, snap, snap_len);
        fix_checksum(snap_bad, snap_len);
        CHECK(memcmp(snap_bad, snap, snap_len) == 0); /* the C checksum is the library's */
#define FORGED(stmt)                                                                       \
    do {                                                                                   \
        memcpy(snap_bad, snap, snap_len);                                                  \
        stmt;                                                                              \
        fix_checksum(snap_bad, snap_len);                                                  \
        EXPECT(gb_bed_snapshot_restore(mem_a, sizeof mem_a, snap_bad, snap_len, 0, &rb),   \
               GB_STATUS_BAD_SNAPSHOT);                                                    \
        bed_unchanged(bed, #stmt);                                                         \
    } while (0)
        FORGED(snap_bad[8] = 2);                     /* format version 2 */
        FORGED(snap_bad[12] = 7);                    /* kind 7 */
        FORGED(snap_bad[16] ^= 1);                   /* layout hash */
        FORGED(snap_bad[24] ^= 1);                   /* payload length */
        FORGED(memset(snap_bad + 32, 0xFF, 8));      /* width = NaN */
        FORGED(snap_bad[32 + 5 * 8 + 8 + 4] = 9);    /* lateral = 9 */
        FORGED(memset(snap_bad + snap_len - 8 - 24, 0xFF, 8)); /* last disk x = NaN */
        CHECK(rb == sentinel_bed);

        /* The good snapshot restores: same bed, over the 0xA5 pattern. */
        EXPECT(gb_bed_snapshot_restore(mem_b, sizeof mem_b, snap, snap_len, 0, &rb), GB_STATUS_OK);
        CHECK((void *)rb == (void *)mem_b && hash_of(rb) == h0 && len_of(rb) == n0);
        EXPECT(gb_bed_deinit(rb), GB_STATUS_OK);
    }
    bed_unchanged(bed, "snapshots");

    /* ---- the bed still works after all this ---- */
    EXPECT(gb_bed_deposit(bed, cap - n0), GB_STATUS_OK);
    CHECK(len_of(bed) == cap);
    EXPECT(gb_bed_deposit(bed, 1), GB_STATUS_CAPACITY_EXCEEDED);
    EXPECT(gb_bed_deposit(bed, 0), GB_STATUS_OK);
    EXPECT(gb_bed_counters(bed, &counters), GB_STATUS_OK);
    CHECK(counters.stuck_first + counters.stuck_after_fall + counters.stuck_second +
              counters.local_min + counters.floor ==
          DISKS);
    EXPECT(gb_bed_deinit(bed), GB_STATUS_OK);

    printf("bad_input: %d cases passed\n", check_count());
    return 0;
}
