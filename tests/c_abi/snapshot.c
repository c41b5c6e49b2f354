/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * snapshot.c: a snapshot taken mid-deposition, restored into fresh memory, continues exactly
 * like the uninterrupted run.
 *
 *   snapshot [theta_c] [seed] [disks] [cut]
 *
 * Deposits `disks` disks in one bed without interruption. In a second bed it deposits `cut`
 * disks, saves a snapshot, writes it to a file and reads it back (bytes through stdio, as a
 * checkpoint would), then restores it three ways: into fresh malloc'ed memory with the saved
 * capacity (capacity 0), into memory with a larger capacity, and over a live bed of another
 * scene. Each restored bed must have the saved bed's hash and, after the remaining
 * `disks - cut` depositions, the uninterrupted bed's hash. Prints "hash=0x..." of the
 * uninterrupted bed (compared with the Rust API by the test `c_snapshot_resumes_bit_for_bit`)
 * and "snapshot: ok". Exits 1 naming the first failed check. Run under ASan/UBSan and valgrind.
 */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granbed.h"
#include "check.h"

static uint64_t hash_of(const GbBed *bed)
{
    uint64_t h = 0;
    OK(gb_bed_state_hash(bed, &h));
    return h;
}

/* Aligned bed memory from malloc (its alignment is at least 8 on the supported targets). */
static void *bed_memory(size_t bytes)
{
    void *m = malloc(bytes);
    REQUIRE(m != NULL && (uintptr_t)m % gb_bed_align() == 0);
    return m;
}

static GbBed *new_bed(const GbBedDef *def, size_t capacity, void **mem)
{
    size_t bytes = 0;
    GbBed *bed = NULL;
    OK(gb_bed_size(def, capacity, &bytes));
    *mem = bed_memory(bytes);
    OK(gb_bed_init(*mem, bytes, def, capacity, &bed));
    return bed;
}

int main(int argc, char **argv)
{
    GbBedDef def = gb_bed_def_default();
    size_t disks = 600, cut = 250, base = 0, cap, snap_len = 0, written = 0, bytes = 0, n;
    void *mem_full, *mem_part, *mem_a, *mem_b, *mem_c;
    GbBed *full, *part, *a, *b, *c;
    unsigned char *snap, *back;
    uint64_t h_full, h_cut;
    FILE *f;

    if (argc > 1) def.theta_c_deg = atof(argv[1]);
    if (argc > 2) def.seed = strtoull(argv[2], NULL, 10);
    if (argc > 3) disks = (size_t)strtoull(argv[3], NULL, 10);
    if (argc > 4) cut = (size_t)strtoull(argv[4], NULL, 10);
    REQUIRE(cut <= disks);
    OK(gb_bed_def_base_count(&def, &base));
    cap = base + disks;

    /* The uninterrupted run. */
    full = new_bed(&def, cap, &mem_full);
    OK(gb_bed_deposit(full, disks));
    h_full = hash_of(full);

    /* The interrupted one: cut disks, then a snapshot. */
    part = new_bed(&def, cap, &mem_part);
    OK(gb_bed_deposit(part, cut));
    h_cut = hash_of(part);
    OK(gb_bed_snapshot_size(part, &snap_len));
    snap = malloc(snap_len + 16);
    REQUIRE(snap != NULL);
    memset(snap, 0xEE, snap_len + 16);
    /* An odd offset: snapshots need no alignment. */
    OK(gb_bed_snapshot_save(part, snap + 1, snap_len + 15, &written));
    REQUIRE(written == snap_len);
    REQUIRE(snap[0] == 0xEE && snap[snap_len + 1] == 0xEE);
    REQUIRE(hash_of(part) == h_cut);

    /* Through a file and back. */
    f = tmpfile();
    REQUIRE(f != NULL);
    REQUIRE(fwrite(snap + 1, 1, snap_len, f) == snap_len);
    rewind(f);
    back = malloc(snap_len);
    REQUIRE(back != NULL);
    REQUIRE(fread(back, 1, snap_len, f) == snap_len);
    fclose(f);
    REQUIRE(memcmp(back, snap + 1, snap_len) == 0);
    free(snap);
    /* The source bed is gone before any restore. */
    OK(gb_bed_deinit(part));
    memset(mem_part, 0, 64);
    free(mem_part);

    /* 1. Fresh memory, saved capacity (0). */
    OK(gb_bed_snapshot_restore_size(back, snap_len, 0, &bytes));
    {
        size_t init_bytes = 0;
        OK(gb_bed_size(&def, cap, &init_bytes));
        REQUIRE(bytes == init_bytes); /* same definition and capacity: same block */
    }
    mem_a = bed_memory(bytes);
    OK(gb_bed_snapshot_restore(mem_a, bytes, back, snap_len, 0, &a));
    REQUIRE((void *)a == mem_a);
    REQUIRE(hash_of(a) == h_cut);
    OK(gb_bed_capacity(a, &n));
    REQUIRE(n == cap);
    OK(gb_bed_deposit(a, disks - cut));
    REQUIRE(hash_of(a) == h_full);

    /* 2. A larger capacity: the same continuation (the grid is an index, not a result). */
    OK(gb_bed_snapshot_restore_size(back, snap_len, cap + 500, &bytes));
    mem_b = bed_memory(bytes);
    OK(gb_bed_snapshot_restore(mem_b, bytes, back, snap_len, cap + 500, &b));
    REQUIRE(hash_of(b) == h_cut);
    OK(gb_bed_deposit(b, disks - cut));
    REQUIRE(hash_of(b) == h_full);
    OK(gb_bed_deposit(b, 500));
    OK(gb_bed_len(b, &n));
    REQUIRE(n == cap + 500);

    /* 3. Over a live bed of another scene, in memory large enough for both. */
    {
        GbBedDef other = def;
        size_t need = 0;
        other.seed += 1000;
        other.theta_c_deg = 10.0;
        c = new_bed(&other, cap + 500, &mem_c);
        OK(gb_bed_deposit(c, 100));
        OK(gb_bed_size(&other, cap + 500, &need));
        OK(gb_bed_snapshot_restore_size(back, snap_len, 0, &bytes));
        REQUIRE(bytes <= need);
        OK(gb_bed_snapshot_restore(mem_c, need, back, snap_len, 0, &c));
        REQUIRE(hash_of(c) == h_cut);
        OK(gb_bed_deposit(c, disks - cut));
        REQUIRE(hash_of(c) == h_full);
    }

    /* A snapshot of the finished bed equals one of the restored-and-finished bed, byte for
     * byte (the format has no padding and no timestamps). */
    {
        size_t la = 0, lf = 0;
        unsigned char *sa, *sf;
        OK(gb_bed_snapshot_size(a, &la));
        OK(gb_bed_snapshot_size(full, &lf));
        REQUIRE(la == lf);
        sa = malloc(la);
        sf = malloc(lf);
        REQUIRE(sa != NULL && sf != NULL);
        OK(gb_bed_snapshot_save(a, sa, la, &la));
        OK(gb_bed_snapshot_save(full, sf, lf, &lf));
        REQUIRE(memcmp(sa, sf, la) == 0);
        free(sa);
        free(sf);
    }

    printf("hash=0x%016" PRIX64 "\n", h_full);
    printf("snapshot: ok\n");
    OK(gb_bed_deinit(a));
    OK(gb_bed_deinit(b));
    OK(gb_bed_deinit(c));
    OK(gb_bed_deinit(full));
    free(back);
    free(mem_a);
    free(mem_b);
    free(mem_c);
    free(mem_full);
    return 0;
}
