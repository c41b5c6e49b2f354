/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * cd_snapshot.c: snapshots of contact-dynamics beds through the C ABI (gb_cd_snapshot_*).
 *
 *   cd_snapshot [width] [theta_c] [seed] [disks] [steps]
 *
 * (a) Resume. Bed R deposits `disks` disks by CD in one gb_cd_deposit call, then takes `steps`
 *     steps: the uninterrupted run. Bed X does the same in chunks (1, 2, 3, ... disks per call,
 *     then one step per call) and is never saved. Bed Y follows X chunk for chunk, but after
 *     every chunk it is saved and restored somewhere else, in turn: into fresh malloc'ed memory
 *     of exactly gb_cd_snapshot_restore_size() bytes (saved capacities), through a file
 *     (bytes written with stdio and read back), into larger disk and contact capacities, and
 *     over a live CD bed of another scene; its old memory is then poisoned and freed. After
 *     every chunk Y's CD state hash equals X's; at the end R, X and Y have the same hash, which
 *     is printed ("hash=0x...", compared with the Rust API by the test that runs this). Bed Z
 *     is cut while disks fall: gb_cd_release, then gb_cd_run_until_settled two steps at a
 *     time, a hop as Y's after every call; it ends on R's hash too.
 * (b) Damage. A snapshot taken mid-deposition, with every byte flipped (one bit, and all
 *     eight) and cut at every length, is refused with GB_STATUS_BAD_SNAPSHOT by
 *     gb_cd_snapshot_restore_size, and by gb_cd_snapshot_restore over a live target bed (its
 *     CD state hash unchanged) and into fresh memory (every byte still the fill pattern),
 *     *out not written; forged fields with the checksum put right are refused too.
 * (c) Capacities and kinds. Too few disk or contact places: GB_STATUS_CAPACITY_EXCEEDED;
 *     capacities gb_cd_size refuses: GB_STATUS_INVALID_ARGUMENT; a CA bed or a CA snapshot
 *     given to the CD functions and a CD bed or snapshot given to the CA ones:
 *     GB_STATUS_WRONG_KIND; NULL, misaligned, too-small and overlapping arguments.
 *
 * Prints one "ok ..." line per check (the loops of (b) count every case and print one line
 * each), then "cd_snapshot: N cases passed"; exits 1 naming the first failure. Run by the test
 * `cd_snapshot_under_sanitizers` (crate granbed-tests) with -fsanitize=address,undefined, and
 * under valgrind by `valgrind_reports_nothing`.
 */
#include <inttypes.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granbed.h"
#include "check.h"

static GbBedDef bdef;
static GbCdDef cdef;
static size_t n_disks = 30, n_steps = 10, base = 0, cap = 0, ccap = 0;

static uint64_t cd_hash(const GbCdBed *b)
{
    uint64_t h = 0;
    OK(gb_cd_state_hash(b, &h));
    return h;
}

/* Aligned memory from malloc (its alignment is at least 8 on the supported targets). */
static void *cd_memory(size_t bytes)
{
    void *m = malloc(bytes);
    if (m == NULL || (uintptr_t)m % gb_cd_align() != 0) FAIL("malloc of %zu bytes", bytes);
    return m;
}

static GbCdBed *new_cd(const GbBedDef *d, size_t dc, size_t cc, void **mem, size_t *bytes)
{
    GbCdBed *b = NULL;
    OK(gb_cd_size(d, &cdef, dc, cc, bytes));
    *mem = cd_memory(*bytes);
    OK(gb_cd_init(*mem, *bytes, d, &cdef, dc, cc, 0, &b));
    return b;
}

static unsigned char *save(const GbCdBed *b, size_t *len)
{
    size_t n = 0, w = 0;
    unsigned char *s;
    OK(gb_cd_snapshot_size(b, &n));
    s = malloc(n + 1);
    if (s == NULL) FAIL("malloc");
    s[n] = 0xEE;
    OK(gb_cd_snapshot_save(b, s, n + 1, &w));
    if (w != n || s[n] != 0xEE) FAIL("gb_cd_snapshot_save wrote %zu of %zu", w, n);
    *len = n;
    return s;
}

/* The bytes written to a file and read back, as a checkpoint would. */
static unsigned char *through_file(const unsigned char *s, size_t len)
{
    FILE *f = tmpfile();
    unsigned char *r = malloc(len);
    if (f == NULL || r == NULL) FAIL("tmpfile");
    if (fwrite(s, 1, len, f) != len) FAIL("fwrite");
    rewind(f);
    if (fread(r, 1, len, f) != len) FAIL("fread");
    fclose(f);
    return r;
}

static void deposit(GbCdBed *b, size_t n)
{
    GbRunSummary run;
    OK(gb_cd_deposit(b, n, &run));
    if (run.disks != n) FAIL("deposit released %" PRIu64 " of %zu", run.disks, n);
}

static void step(GbCdBed *b)
{
    GbStepStats st;
    OK(gb_cd_step(b, &st));
}

/* The live CD bed of another scene that one hop restores over (width 6, walls). */
static void *other_mem;
static size_t other_bytes;

/* Saves `y` and restores it by hop kind `k`; frees (after poisoning) y's memory. */
static GbCdBed *hop(GbCdBed *y, void **ymem, size_t *ybytes, int k)
{
    size_t len = 0, need = 0;
    unsigned char *s = save(y, &len), *t = NULL;
    uint64_t h = cd_hash(y);
    size_t dc = 0, cc = 0;
    GbCdBed *r = (GbCdBed *)(void *)ymem; /* a sentinel: must be overwritten */
    void *m;
    if (k == 1) t = through_file(s, len);
    if (k == 2) {
        dc = cap + 7;
        cc = ccap + 40;
    }
    OK(gb_cd_snapshot_restore_size(t ? t : s, len, dc, cc, &need));
    if (k == 2) {
        size_t want = 0;
        OK(gb_cd_size(&bdef, &cdef, dc, cc, &want));
        CHECK(need == want);
    }
    if (k == 3 && other_mem != NULL && other_bytes >= need) {
        m = other_mem; /* over a live bed */
        other_mem = NULL;
    } else {
        m = cd_memory(need);
    }
    EXPECT(gb_cd_snapshot_restore(m, need - 8, t ? t : s, len, dc, cc, &r),
           GB_STATUS_BUFFER_TOO_SMALL);
    CHECK(r == (GbCdBed *)(void *)ymem);
    EXPECT(gb_cd_snapshot_restore(m, need, t ? t : s, len, dc, cc, &r), GB_STATUS_OK);
    CHECK((void *)r == m);
    CHECK(cd_hash(r) == h);
    memset(*ymem, 0xA5, *ybytes);
    free(*ymem);
    *ymem = m;
    *ybytes = need; /* (over the live bed: the bytes the restored bed uses) */
    free(s);
    free(t);
    return r;
}

/* (a), cut while a disk falls: bed Z releases each disk with gb_cd_release and settles it with
 * gb_cd_run_until_settled, two steps per call (the settle cap of the definition in all), and
 * is saved and restored by the hops of Y after every call, mid-fall included; then the same
 * `n_steps` steps, one hop after each. Returns Z's hash (Y's memory is reused for Z). */
static uint64_t falling(void **zm, size_t *zb, int k)
{
    size_t i, s, idx = 0, len = 0;
    int mid_fall = 0;
    GbCdBed *z;
    free(*zm);
    z = new_cd(&bdef, cap, ccap, zm, zb);
    for (i = 0; i < n_disks; i++) {
        uint32_t left = cdef.settle_max_steps, settled = 0;
        GbRunSummary run;
        const GbBed *v = NULL;
        OK(gb_cd_as_bed(z, &v));
        OK(gb_bed_len(v, &len));
        OK(gb_cd_release(z, &idx));
        CHECK(idx == len);
        while (left > 0 && !settled) {
            uint32_t chunk = left < 2 ? left : 2;
            OK(gb_cd_run_until_settled(z, chunk, &run, &settled));
            CHECK(run.steps >= 1 && run.steps <= chunk && run.disks == 0);
            left -= (uint32_t)run.steps;
            mid_fall += !settled;
            z = hop(z, zm, zb, k++ % 4);
        }
    }
    CHECK(mid_fall > 0);
    for (s = 0; s < n_steps; s++) {
        step(z);
        z = hop(z, zm, zb, k++ % 4);
    }
    return cd_hash(z);
}

/* (a) */
static uint64_t resume(void)
{
    void *rm, *xm, *ym;
    size_t rb, xb, yb, done = 0, chunk = 1, s;
    int k = 0;
    GbBedDef od = gb_bed_def_default();
    GbCdBed *r = new_cd(&bdef, cap, ccap, &rm, &rb);
    GbCdBed *x = new_cd(&bdef, cap, ccap, &xm, &xb);
    GbCdBed *y = new_cd(&bdef, cap, ccap, &ym, &yb);
    GbCdBed *o;
    od.width = 6;
    od.lateral = GB_LATERAL_WALLS;
    o = new_cd(&od, 6 + 4 * n_disks, 3 * (6 + 4 * n_disks) + 64, &other_mem, &other_bytes);
    deposit(o, 2);
    deposit(r, n_disks);
    for (s = 0; s < n_steps; s++) step(r);
    while (done < n_disks) {
        size_t n = chunk < n_disks - done ? chunk : n_disks - done;
        deposit(x, n);
        deposit(y, n);
        done += n;
        chunk++;
        CHECK(cd_hash(x) == cd_hash(y));
        y = hop(y, &ym, &yb, k++ % 4);
    }
    for (s = 0; s < n_steps; s++) {
        step(x);
        step(y);
        CHECK(cd_hash(x) == cd_hash(y));
        y = hop(y, &ym, &yb, k++ % 4);
    }
    CHECK(cd_hash(r) == cd_hash(x));
    CHECK(cd_hash(r) == cd_hash(y));
    {
        uint64_t h = cd_hash(r);
        GbCdCounters kr;
        OK(gb_cd_counters(r, &kr));
        /* Z equals R bit for bit only if no disk of R reached the settle cap (which only
         * gb_cd_deposit counts): this scene settles every disk well inside it. */
        CHECK(kr.settle_cap_hits == 0);
        CHECK(falling(&ym, &yb, k) == h);
        free(rm);
        free(xm);
        free(ym);
        free(other_mem);
        return h;
    }
}

/* FNV-1a 64 over little-endian 8-byte words, the last one zero-padded: the snapshot checksum,
 * to forge snapshots whose checksum is right (as in bad_input.c). */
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

static void put_u32(unsigned char *p, uint32_t v)
{
    int j;
    for (j = 0; j < 4; j++) p[j] = (unsigned char)(v >> (8 * j));
}

static void put_f64(unsigned char *p, double v)
{
    uint64_t u;
    int j;
    memcpy(&u, &v, 8);
    for (j = 0; j < 8; j++) p[j] = (unsigned char)(u >> (8 * j));
}

/* The targets of (b): a live CD bed (and a copy of its memory, to put it back after a good
 * restore), and fresh memory of the same size filled with 0x5A. The live bed is compared by its
 * hash, the fresh memory byte for byte (a bed block has padding bytes that are never written,
 * so memcmp of a bed reads bytes valgrind rightly calls uninitialised). */
static void *tm, *pm;
static size_t tb;
static unsigned char *tcopy;

static int all_5a(const void *p, size_t n)
{
    const unsigned char *c = (const unsigned char *)p;
    size_t k;
    for (k = 0; k < n; k++)
        if (c[k] != 0x5A) return 0;
    return 1;
}
static GbCdBed *tbed;
static uint64_t th;

/* `s` must be refused with `want` by both restore functions, the target left exactly as is. */
static int refused(const unsigned char *s, size_t len, size_t dc, size_t cc, GbStatus want)
{
    size_t n = 77;
    GbCdBed *out = (GbCdBed *)(void *)&n;
    if (gb_cd_snapshot_restore_size(s, len, dc, cc, &n) != want || n != 77) return 0;
    if (gb_cd_snapshot_restore(tm, tb, s, len, dc, cc, &out) != want) return 0;
    if (out != (GbCdBed *)(void *)&n || cd_hash(tbed) != th) return 0;
    if (gb_cd_snapshot_restore(pm, tb, s, len, dc, cc, &out) != want) return 0;
    return out == (GbCdBed *)(void *)&n && all_5a(pm, tb);
}

/* (b) */
static void damage(void)
{
    void *m;
    size_t b, len, i, cut, dep = n_disks < 4 ? n_disks : 4;
    int bit, flips = 0, cuts = 0;
    GbCdBed *src = new_cd(&bdef, cap, ccap, &m, &b);
    unsigned char *s, *f;
    GbCdInfo info;
    deposit(src, dep);
    step(src);
    s = save(src, &len);
    OK(gb_cd_info(src, &info));
    tbed = new_cd(&bdef, cap, ccap, &tm, &tb);
    deposit(tbed, 1);
    th = cd_hash(tbed);
    tcopy = malloc(tb);
    if (tcopy == NULL) FAIL("malloc");
    memcpy(tcopy, tm, tb);
    pm = cd_memory(tb);
    memset(pm, 0x5A, tb);
    f = malloc(len);
    if (f == NULL) FAIL("malloc");
    /* The good snapshot restores over the target (and changes it): the checks below are not
     * vacuous. The target is then put back (a bed is plain data). */
    {
        GbCdBed *o = NULL;
        EXPECT(gb_cd_snapshot_restore(tm, tb, s, len, 0, 0, &o), GB_STATUS_OK);
        CHECK((void *)o == tm && cd_hash(o) == cd_hash(src) && cd_hash(o) != th);
        memcpy(tm, tcopy, tb);
        CHECK(cd_hash(tbed) == th);
    }
    for (i = 0; i < len; i++) {
        for (bit = 0; bit < 9; bit++) {
            memcpy(f, s, len);
            f[i] ^= bit < 8 ? (unsigned char)(1u << bit) : 0xFF;
            if (!refused(f, len, 0, 0, GB_STATUS_BAD_SNAPSHOT))
                FAIL("byte %zu flipped with 0x%02X: not refused, or the target changed", i,
                     bit < 8 ? 1u << bit : 0xFFu);
            check_cases++;
            flips++;
        }
    }
    printf("ok every byte of a %zu-byte CD snapshot flipped (8 single bits and all 8): %d "
           "cases -> GB_STATUS_BAD_SNAPSHOT\n", len, flips);
    for (cut = 0; cut < len; cut++) {
        if (!refused(s, cut, 0, 0, GB_STATUS_BAD_SNAPSHOT))
            FAIL("snapshot cut to %zu bytes: not refused, or the target changed", cut);
        check_cases++;
        cuts++;
    }
    printf("ok every truncation of the snapshot (0..%zu bytes): %d cases -> "
           "GB_STATUS_BAD_SNAPSHOT\n", len - 1, cuts);
    /* One byte more than the snapshot: the length field says where it ends; accepted. */
    {
        unsigned char *g = malloc(len + 1);
        size_t n = 0;
        if (g == NULL) FAIL("malloc");
        memcpy(g, s, len);
        g[len] = 0x42;
        EXPECT(gb_cd_snapshot_restore_size(g, len + 1, 0, 0, &n), GB_STATUS_OK);
        free(g);
    }
    /* Forged fields, checksum put right. Offsets: header 32 bytes (magic 8, version 4, kind 4,
     * layout hash 8, payload length 8); payload: bed 172, CD definition 208, counts 24 (contact
     * capacity, contacts, bodies, contacts needed, quiet steps, pad), SWEEP draws 8, counters
     * 64, last step 72, then 24 bytes per disk. */
    {
        const size_t counts = 32 + 172 + 208, disks = counts + 24 + 8 + 64 + 72;
        const size_t first = disks + 24 * base; /* the first deposited disk */
        memcpy(f, s, len);
        fix_checksum(f, len);
        CHECK(memcmp(f, s, len) == 0); /* the forger is right */
#define FORGED(what, edit)                                                          \
    do {                                                                            \
        memcpy(f, s, len);                                                          \
        edit;                                                                       \
        fix_checksum(f, len);                                                       \
        if (!refused(f, len, 0, 0, GB_STATUS_BAD_SNAPSHOT)) FAIL("forged %s", what); \
        check_cases++;                                                              \
        printf("ok forged %s -> GB_STATUS_BAD_SNAPSHOT\n", what);                   \
    } while (0)
        FORGED("version 2", put_u32(f + 8, 2));
        FORGED("kind 1 (CA) on CD bytes", put_u32(f + 12, 1));
        FORGED("kind 3", put_u32(f + 12, 3));
        FORGED("layout hash", f[16] ^= 1);
        FORGED("payload length + 24", put_u32(f + 24, (uint32_t)(len - 40 + 24)));
        FORGED("contacts above the contact capacity", put_u32(f + counts + 4, (uint32_t)ccap + 1));
        FORGED("bodies above the disks", put_u32(f + counts + 8, (uint32_t)cap + 1));
        FORGED("pad word", put_u32(f + counts + 20, 1));
        FORGED("first deposited disk x = NaN", put_f64(f + first, NAN));
        FORGED("first deposited disk y = 1e300", put_f64(f + first + 8, 1e300));
        FORGED("first deposited disk r = 1e-200", put_f64(f + first + 16, 1e-200));
        FORGED("base disk moved", put_f64(f + disks, 0.25));
        FORGED("CD dt = -1", put_f64(f + 32 + 172 + 16, -1.0));
        FORGED("CD tolerance = NaN", put_f64(f + 32 + 172 + 72, NAN));
        FORGED("rolling radius 9", put_u32(f + 32 + 172 + 144, 9));
        FORGED("closing law 2", put_u32(f + 32 + 172 + 144 + 13 * 4, 2));
#undef FORGED
    }
    /* (c) Capacities below the saved counts, or refused by gb_cd_size. */
    CHECK(dep > 0 && refused(s, len, base + dep - 1, 0, GB_STATUS_CAPACITY_EXCEEDED));
    if (info.contacts > 1) {
        CHECK(refused(s, len, 0, (size_t)info.contacts - 1, GB_STATUS_CAPACITY_EXCEEDED));
    }
    CHECK(refused(s, len, (size_t)1 << 33, 0, GB_STATUS_INVALID_ARGUMENT));
    CHECK(refused(s, len, 0, (size_t)1 << 31, GB_STATUS_INVALID_ARGUMENT));
    CHECK(refused(s, len, SIZE_MAX, SIZE_MAX, GB_STATUS_INVALID_ARGUMENT));
    /* Larger capacities are fine. */
    {
        size_t n = 0;
        EXPECT(gb_cd_snapshot_restore_size(s, len, cap + 100, ccap + 100, &n), GB_STATUS_OK);
    }
    /* Kinds: a CA bed and its snapshot, the CD bed and its snapshot. */
    {
        GbBed *ca = NULL;
        const GbBed *view = NULL;
        void *cm;
        size_t cb = 0, n = 77, cl = 0;
        unsigned char cs[16384];
        GbBed *outb = (GbBed *)(void *)&n;
        OK(gb_bed_size(&bdef, cap, &cb));
        cm = cd_memory(cb);
        OK(gb_bed_init(cm, cb, &bdef, cap, &ca));
        OK(gb_bed_deposit(ca, 3));
        EXPECT(gb_cd_snapshot_size((const GbCdBed *)(const void *)ca, &n), GB_STATUS_WRONG_KIND);
        EXPECT(gb_cd_snapshot_save((const GbCdBed *)(const void *)ca, cs, sizeof cs, &n),
               GB_STATUS_WRONG_KIND);
        CHECK(n == 77);
        OK(gb_bed_snapshot_save(ca, cs, sizeof cs, &cl));
        CHECK(refused(cs, cl, 0, 0, GB_STATUS_WRONG_KIND));
        CHECK(refused(cs, cl - 1, 0, 0, GB_STATUS_BAD_SNAPSHOT));
        EXPECT(gb_bed_snapshot_restore_size(s, len, 0, &n), GB_STATUS_WRONG_KIND);
        EXPECT(gb_bed_snapshot_restore(tm, tb, s, len, 0, &outb), GB_STATUS_WRONG_KIND);
        CHECK(outb == (GbBed *)(void *)&n && cd_hash(tbed) == th);
        EXPECT(gb_bed_snapshot_restore_size(s, len - 1, 0, &n), GB_STATUS_BAD_SNAPSHOT);
        OK(gb_cd_as_bed(tbed, &view));
        EXPECT(gb_bed_snapshot_size(view, &n), GB_STATUS_WRONG_KIND);
        CHECK(n == 77);
        free(cm);
    }
    /* Pointers: NULL, misaligned, too small, overlapping the bed. */
    {
        size_t n = 77, need = 0;
        GbCdBed *out = (GbCdBed *)(void *)&n;
        unsigned char *buf = malloc(len + 16);
        void *fresh;
        char *mis;
        if (buf == NULL) FAIL("malloc");
        memset(buf, 0, len + 16); /* memory that is not a bed (and initialised, for valgrind) */
        OK(gb_cd_snapshot_restore_size(s, len, 0, 0, &need));
        fresh = cd_memory(need + 16);
        mis = (char *)fresh + 4;
        EXPECT(gb_cd_snapshot_size(NULL, &n), GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_cd_snapshot_size(tbed, NULL), GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_cd_snapshot_size((const GbCdBed *)(const void *)mis, &n), GB_STATUS_MISALIGNED);
        EXPECT(gb_cd_snapshot_size(tbed, (size_t *)(void *)mis), GB_STATUS_MISALIGNED);
        EXPECT(gb_cd_snapshot_size(tbed, (size_t *)tm + 3), GB_STATUS_INVALID_ARGUMENT);
        EXPECT(gb_cd_snapshot_size((const GbCdBed *)(const void *)buf, &n),
               GB_STATUS_NOT_INITIALIZED);
        EXPECT(gb_cd_snapshot_save(tbed, NULL, 100, &n), GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_cd_snapshot_save(tbed, NULL, 0, &n), GB_STATUS_BUFFER_TOO_SMALL);
        EXPECT(gb_cd_snapshot_save(tbed, buf, 10, &n), GB_STATUS_BUFFER_TOO_SMALL);
        EXPECT(gb_cd_snapshot_save(tbed, buf, len, NULL), GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_cd_snapshot_save(tbed, (char *)tm + 64, tb - 64, &n), GB_STATUS_INVALID_ARGUMENT);
        EXPECT(gb_cd_snapshot_save(tbed, buf, len + 16, (size_t *)tm + 5),
               GB_STATUS_INVALID_ARGUMENT);
        CHECK(n == 77 && cd_hash(tbed) == th);
        EXPECT(gb_cd_snapshot_restore_size(NULL, len, 0, 0, &n), GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_cd_snapshot_restore_size(s, len, 0, 0, NULL), GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_cd_snapshot_restore_size(s, len, 0, 0, (size_t *)(void *)mis),
               GB_STATUS_MISALIGNED);
        EXPECT(gb_cd_snapshot_restore_size(s, SIZE_MAX, 0, 0, &n), GB_STATUS_INVALID_ARGUMENT);
        EXPECT(gb_cd_snapshot_restore(NULL, need, s, len, 0, 0, &out), GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_cd_snapshot_restore(fresh, need, NULL, len, 0, 0, &out),
               GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_cd_snapshot_restore(fresh, need, s, len, 0, 0, NULL), GB_STATUS_NULL_ARGUMENT);
        EXPECT(gb_cd_snapshot_restore(mis, need, s, len, 0, 0, &out), GB_STATUS_MISALIGNED);
        EXPECT(gb_cd_snapshot_restore(fresh, need, s, len, 0, 0, (GbCdBed **)(void *)mis),
               GB_STATUS_MISALIGNED);
        EXPECT(gb_cd_snapshot_restore(fresh, need - 1, s, len, 0, 0, &out),
               GB_STATUS_BUFFER_TOO_SMALL);
        EXPECT(gb_cd_snapshot_restore(fresh, need, s, len, 0, 0, (GbCdBed **)fresh + 2),
               GB_STATUS_INVALID_ARGUMENT);
        /* The snapshot inside the target memory. */
        memcpy(tcopy, tm, tb);
        {
            GbCdBed *o2 = NULL;
            size_t n2 = 0;
            unsigned char *inside;
            void *big;
            OK(gb_cd_snapshot_restore_size(s, len, 0, 0, &n2));
            big = cd_memory(n2 + len + 8);
            inside = (unsigned char *)big + n2 - 64;
            memmove(inside, s, len);
            EXPECT(gb_cd_snapshot_restore(big, n2 + len + 8, inside, len, 0, 0, &o2),
                   GB_STATUS_INVALID_ARGUMENT);
            CHECK(o2 == NULL);
            free(big);
        }
        CHECK(out == (GbCdBed *)(void *)&n && n == 77);
        /* A released CD bed. */
        {
            GbCdBed *o3 = NULL;
            OK(gb_cd_snapshot_restore(fresh, need, s, len, 0, 0, &o3));
            CHECK(cd_hash(o3) == cd_hash(src));
            OK(gb_cd_deinit(o3));
            EXPECT(gb_cd_snapshot_size(o3, &n), GB_STATUS_NOT_INITIALIZED);
            EXPECT(gb_cd_snapshot_save(o3, buf, len, &n), GB_STATUS_NOT_INITIALIZED);
        }
        free(buf);
        free(fresh);
    }
    CHECK(cd_hash(tbed) == th && all_5a(pm, tb));
    free(s);
    free(f);
    free(m);
    free(tm);
    free(tcopy);
    free(pm);
}

int main(int argc, char **argv)
{
    uint64_t h;
    bdef = gb_bed_def_default();
    cdef = gb_cd_def_default();
    bdef.width = 8;
    bdef.seed = 7;
    if (argc > 1) bdef.width = atof(argv[1]);
    if (argc > 2) bdef.theta_c_deg = atof(argv[2]);
    if (argc > 3) bdef.seed = strtoull(argv[3], NULL, 10);
    if (argc > 4) n_disks = strtoul(argv[4], NULL, 10);
    if (argc > 5) n_steps = strtoul(argv[5], NULL, 10);
    OK(gb_bed_def_base_count(&bdef, &base));
    cap = base + n_disks;
    ccap = 3 * cap + 64;
    h = resume();
    printf("hash=0x%016" PRIX64 "\n", h);
    damage();
    printf("cd_snapshot: %d cases passed\n", check_cases);
    return 0;
}
