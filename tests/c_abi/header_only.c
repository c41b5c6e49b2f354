/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * header_only.c: granbed.h on its own, compiled (not linked) as C99, C11, C17 and as C++11/17
 * with every warning an error (test `header_compiles_as_c_and_cpp`). Uses each type and the
 * macros so that a broken declaration cannot hide behind "unused".
 */
#include "granbed.h"

#if GB_VERSION_MAJOR < 0 || GB_VERSION_MINOR < 0 || GB_VERSION_PATCH < 0
#error "version macros must be non-negative integers"
#endif

int gb_header_only_probe(void);

int gb_header_only_probe(void)
{
    GbBedDef def = gb_bed_def_default();
    GbMetricsDef mdef = gb_metrics_def_default();
    GbMetrics m;
    GbDisk d;
    GbContact c;
    GbCounters k;
    GbStatus s = GB_STATUS_OK;
    GbLateral lat = GB_LATERAL_WALLS;
    GbBottom bot = GB_BOTTOM_FLOOR;
    GbBand band = GB_BAND_BOTTOM70;
    GbBed *bed = 0;
    const char *v = GB_VERSION_STRING;
    def.lateral = (uint32_t)lat;
    def.bottom = (uint32_t)bot;
    mdef.band = (uint32_t)band;
    m.band_valid = 0;
    d.x = 0.0;
    c.i = 0;
    k.floor = 0;
    (void)bed;
    return (int)(s + def.lateral + def.bottom + mdef.band + m.band_valid + (unsigned)d.x + c.i +
                 (unsigned)k.floor + (unsigned)v[0]);
}
