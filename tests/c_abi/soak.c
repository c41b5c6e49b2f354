/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * soak.c: a large critical-angle bed through the C ABI in caller memory (docs/reliability.md).
 *
 *   cc -std=c99 -O2 -I include tests/c_abi/soak.c target/release/libgranbed.a -Wl,--gc-sections -lm -o soak
 *   /usr/bin/time -v ./soak [disks=100000] [every=1000] [theta_c=30] [seed=1]
 *
 * Three blocks are allocated once, before the first deposition: the bed, a restore target and a
 * snapshot buffer, each sized for the full bed by gb_bed_size / gb_bed_snapshot_size. Deposits
 * in chunks of `every`; after each chunk the length, the counters (adding up to the deposited
 * disks) and every disk read back (finite, inside the width, radius 0.5) are checked, and every
 * ten chunks a snapshot round trip into the second block must give the same hash. At the end
 * the second block holds one uninterrupted deposition of the same scene: same hash. The library
 * never allocates, so the peak RSS is these three blocks plus the disk read-back buffer.
 * Prints a summary; exits 1 naming the first failed check. Not in CI (the Rust soak,
 * tests/soak/soak.rs, checks the geometric invariants; this one the ABI path and the memory).
 */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include <inttypes.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "granbed.h"
#include "check.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static uint64_t hash_of(const GbBed *b)
{
    uint64_t h = 0;
    OK(gb_bed_state_hash(b, &h));
    return h;
}

int main(int argc, char **argv)
{
    GbBedDef def = gb_bed_def_default();
    size_t disks = 100000, every = 1000, base = 0, cap, bytes = 0, done = 0, chunks = 0;
    size_t snap_cap, len, n, k, round_trips = 0;
    void *mem_a, *mem_b;
    unsigned char *snap;
    GbDisk *read_back;
    GbBed *a, *b;
    GbCounters c;
    double t0, t_soak, t1;
    uint64_t h;

    if (argc > 1) disks = (size_t)strtoull(argv[1], NULL, 10);
    if (argc > 2) every = (size_t)strtoull(argv[2], NULL, 10);
    if (argc > 3) def.theta_c_deg = atof(argv[3]);
    if (argc > 4) def.seed = strtoull(argv[4], NULL, 10);
    if (every == 0) every = 1;
    OK(gb_bed_def_base_count(&def, &base));
    cap = base + disks;
    OK(gb_bed_size(&def, cap, &bytes));
    mem_a = malloc(bytes);
    mem_b = malloc(bytes);
    read_back = malloc(cap * sizeof *read_back);
    REQUIRE(mem_a && mem_b && read_back);
    REQUIRE((uintptr_t)mem_a % gb_bed_align() == 0 && (uintptr_t)mem_b % gb_bed_align() == 0);
    OK(gb_bed_init(mem_a, bytes, &def, cap, &a));
    /* The snapshot of the full bed: the size of an empty one plus 24 bytes per disk. */
    OK(gb_bed_snapshot_size(a, &snap_cap));
    snap_cap += 24 * disks;
    snap = malloc(snap_cap);
    REQUIRE(snap != NULL);
    printf("soak (C ABI): %zu disks, check every %zu, theta_c %g, seed %" PRIu64 "\n", disks,
           every, def.theta_c_deg, def.seed);
    printf("memory: bed %zu bytes x 2, snapshot buffer %zu bytes, read-back %zu bytes\n", bytes,
           snap_cap, cap * sizeof *read_back);

    t0 = now();
    while (done < disks) {
        size_t step = disks - done < every ? disks - done : every;
        OK(gb_bed_deposit(a, step));
        done += step;
        chunks++;
        OK(gb_bed_len(a, &len));
        REQUIRE(len == base + done);
        OK(gb_bed_counters(a, &c));
        REQUIRE(c.stuck_first + c.stuck_after_fall + c.stuck_second + c.local_min + c.floor +
                  c.event_cap ==
              done);
        OK(gb_bed_disks(a, read_back, cap, &n));
        REQUIRE(n == len);
        for (k = 0; k < n; k++) {
            const GbDisk *d = &read_back[k];
            REQUIRE(isfinite(d->x) && isfinite(d->y) && d->r == 0.5);
            REQUIRE(d->x >= 0.0 && d->x < def.width && d->y >= 0.0);
        }
        if (chunks % 10 == 0 || done == disks) {
            size_t w = 0;
            OK(gb_bed_snapshot_save(a, snap, snap_cap, &w));
            OK(gb_bed_snapshot_restore(mem_b, bytes, snap, w, 0, &b));
            REQUIRE(hash_of(b) == hash_of(a));
            round_trips++;
        }
    }
    t_soak = now() - t0;
    h = hash_of(a);

    t1 = now();
    OK(gb_bed_init(mem_b, bytes, &def, cap, &b));
    OK(gb_bed_deposit(b, disks));
    REQUIRE(hash_of(b) == h);
    printf("done: %zu disks in %.2f s (%zu chunks checked, %zu snapshot round trips); one call "
           "%.2f s, same hash 0x%016" PRIX64 ", event_cap %" PRIu64 "\n",
           disks, t_soak, chunks, round_trips, now() - t1, h, c.event_cap);
    OK(gb_bed_deinit(a));
    OK(gb_bed_deinit(b));
    free(snap);
    free(read_back);
    free(mem_a);
    free(mem_b);
    return 0;
}
