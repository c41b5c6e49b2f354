/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * Inputs at the edge of validity through the C ABI (issue 6), CA beds: zero-width beds,
 * capacity 0 and 1, a capacity with no room above the base row, a single disk on the
 * narrowest periodic bed. Every call returns the documented status, a refused call leaves
 * the bed unchanged (state hash), and the measured results are finite. Built with
 * -fsanitize=address,undefined by tests/c_abi/main.rs. (The CD edges go through the Rust API,
 * kernel/tests/cd_stress.rs: the CD C ABI is being written in parallel.)
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "granbed.h"
#include "check.h"

static uint64_t mem[8192];

static uint64_t hash_of(const GbBed *b)
{
    uint64_t h = 0;
    EXPECT(gb_bed_state_hash(b, &h), GB_STATUS_OK);
    return h;
}

int main(void)
{
    GbBedDef def = gb_bed_def_default();
    GbMetricsDef mdef = gb_metrics_def_default();
    GbBed *bed = NULL;
    GbMetrics m;
    GbDisk d[4];
    size_t sz = 0, n = 0;
    uint64_t h;
    GbStatus st;

    /* Zero width (base row and floor) and a width of one diameter: refused, nothing made. */
    def.width = 0.0;
    EXPECT(gb_bed_size(&def, 8, &sz), GB_STATUS_WIDTH_TOO_SMALL);
    EXPECT(gb_bed_init(mem, sizeof mem, &def, 8, &bed), GB_STATUS_WIDTH_TOO_SMALL);
    CHECK(bed == NULL);
    def.bottom = GB_BOTTOM_FLOOR;
    EXPECT(gb_bed_size(&def, 8, &sz), GB_STATUS_WIDTH_TOO_SMALL);
    def.width = -0.0;
    EXPECT(gb_bed_size(&def, 8, &sz), GB_STATUS_WIDTH_TOO_SMALL);
    def.width = 1.0;
    EXPECT(gb_bed_size(&def, 8, &sz), GB_STATUS_WIDTH_TOO_SMALL);

    /* Capacity 0 (floor bed): a bed with no disk; deposit(0) is fine, deposit(1) refused. */
    def = gb_bed_def_default();
    def.bottom = GB_BOTTOM_FLOOR;
    def.width = 4.0;
    EXPECT(gb_bed_size(&def, 0, &sz), GB_STATUS_OK);
    EXPECT(gb_bed_init(mem, sizeof mem, &def, 0, &bed), GB_STATUS_OK);
    h = hash_of(bed);
    EXPECT(gb_bed_deposit(bed, 0), GB_STATUS_OK);
    EXPECT(gb_bed_deposit(bed, 1), GB_STATUS_CAPACITY_EXCEEDED);
    CHECK(hash_of(bed) == h);
    EXPECT(gb_bed_len(bed, &n), GB_STATUS_OK);
    CHECK(n == 0);
    /* An empty bed measures: nothing deposited, no density band. */
    st = gb_bed_measure(bed, &mdef, &m);
    CHECK(st == GB_STATUS_OK || st == GB_STATUS_BAND_EMPTY);
    if (st == GB_STATUS_OK) CHECK(m.deposited == 0 && m.band_valid == 0);
    EXPECT(gb_bed_disks(bed, d, 4, &n), GB_STATUS_OK);
    CHECK(n == 0);
    EXPECT(gb_bed_deinit(bed), GB_STATUS_OK);

    /* Capacity 1 (floor bed): one disk lands on the floor (y = r), a second is refused. */
    EXPECT(gb_bed_init(mem, sizeof mem, &def, 1, &bed), GB_STATUS_OK);
    EXPECT(gb_bed_deposit(bed, 2), GB_STATUS_CAPACITY_EXCEEDED);
    EXPECT(gb_bed_deposit(bed, 1), GB_STATUS_OK);
    EXPECT(gb_bed_disks(bed, d, 4, &n), GB_STATUS_OK);
    CHECK(n == 1 && fabs(d[0].y - 0.5) < 1e-12 && d[0].x >= 0.0 && d[0].x < 4.0);
    h = hash_of(bed);
    EXPECT(gb_bed_deposit(bed, 1), GB_STATUS_CAPACITY_EXCEEDED);
    CHECK(hash_of(bed) == h);
    st = gb_bed_measure(bed, &mdef, &m);
    CHECK(st == GB_STATUS_OK || st == GB_STATUS_BAND_EMPTY);
    if (st == GB_STATUS_OK) CHECK(m.deposited == 1 && isfinite(m.z) && isfinite(m.h_max));
    EXPECT(gb_bed_deinit(bed), GB_STATUS_OK);

    /* Base row with capacity = base count: no room, deposit refused, bed unchanged. */
    def = gb_bed_def_default();
    def.width = 2.0;
    EXPECT(gb_bed_init(mem, sizeof mem, &def, 2, &bed), GB_STATUS_OK);
    h = hash_of(bed);
    EXPECT(gb_bed_deposit(bed, 1), GB_STATUS_CAPACITY_EXCEEDED);
    CHECK(hash_of(bed) == h);
    EXPECT(gb_bed_deinit(bed), GB_STATUS_OK);

    /* A single disk on the narrowest periodic base row (width 2 = two base disks): it rests
     * in contact with the base (touching both base disks or one of them). */
    EXPECT(gb_bed_init(mem, sizeof mem, &def, 3, &bed), GB_STATUS_OK);
    EXPECT(gb_bed_deposit(bed, 1), GB_STATUS_OK);
    EXPECT(gb_bed_disks(bed, d, 4, &n), GB_STATUS_OK);
    CHECK(n == 3 && isfinite(d[2].x) && isfinite(d[2].y) && d[2].y > 0.5);
    st = gb_bed_measure(bed, &mdef, &m);
    CHECK(st == GB_STATUS_OK || st == GB_STATUS_BAND_EMPTY);
    if (st == GB_STATUS_OK) CHECK(m.deposited == 1 && m.z >= 1.0);
    EXPECT(gb_bed_deinit(bed), GB_STATUS_OK);

    printf("edge: %d cases passed\n", check_count());
    return 0;
}
