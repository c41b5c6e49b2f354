/* SPDX-License-Identifier: MIT OR Apache-2.0 */
/*
 * check.h: the assertion macros shared by the C test drivers in tests/c_abi (C99, header only).
 *
 *   FAIL(fmt, ...)      print "FAILED file:line: ..." to stderr and exit(1)
 *   CHECK(cond)         cond must hold; counts a case and prints "ok <cond>"
 *   EXPECT(call, want)  call must return the GbStatus want; counts a case, prints "ok ..."
 *   OK(call)            call must return GB_STATUS_OK (not counted, nothing printed)
 *   REQUIRE(cond)       cond must hold (not counted, nothing printed): the CHECK of loops and
 *                       of drivers whose stdout is compared verbatim
 *   PASS(fmt, ...)      a case checked by hand passed: counts it and prints "ok <fmt>"
 *
 * `check_cases` counts the cases; a driver prints it at the end (`check_count()` reads it).
 * Include after granbed.h.
 */
#ifndef GRANBED_TESTS_CHECK_H
#define GRANBED_TESTS_CHECK_H

#include <stdio.h>
#include <stdlib.h>

static int check_cases = 0;

/* The number of cases so far. (It also keeps check_cases "used" in a driver that calls only OK
 * and REQUIRE, which -Wall -Werror would otherwise refuse.) */
static inline int check_count(void) { return check_cases; }

#define FAIL(...)                                              \
    do {                                                       \
        fprintf(stderr, "FAILED %s:%d: ", __FILE__, __LINE__); \
        fprintf(stderr, __VA_ARGS__);                          \
        fprintf(stderr, "\n");                                 \
        exit(1);                                               \
    } while (0)

#define CHECK(cond)                     \
    do {                                \
        if (!(cond)) FAIL("%s", #cond); \
        check_cases++;                  \
        printf("ok %s\n", #cond);       \
    } while (0)

#define EXPECT(call, want)                                                          \
    do {                                                                            \
        GbStatus got_ = (call);                                                     \
        if (got_ != (GbStatus)(want))                                               \
            FAIL("%s returned %u (%s), want %u (%s)", #call, (unsigned)got_,        \
                 gb_status_string(got_), (unsigned)(want), gb_status_string(want)); \
        check_cases++;                                                              \
        printf("ok %s -> %s\n", #call, #want);                                      \
    } while (0)

#define OK(call)                                                                       \
    do {                                                                               \
        GbStatus s_ = (call);                                                          \
        if (s_ != GB_STATUS_OK) FAIL("%s: %s", #call, gb_status_string(s_));           \
    } while (0)

#define REQUIRE(cond)                   \
    do {                                \
        if (!(cond)) FAIL("%s", #cond); \
    } while (0)

#define PASS(...)                \
    do {                         \
        check_cases++;           \
        printf("ok ");           \
        printf(__VA_ARGS__);     \
        printf("\n");            \
    } while (0)

#endif
