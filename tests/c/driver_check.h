/* The check counter of the C hosts for valgrind (fmu_driver.c, fmu3_driver.c,
 * master_driver.c, shooting_driver.c): CHECK(cond) reports a failed condition with its line and counts it;
 * a host exits non-zero when failures > 0. */
#ifndef DRIVER_CHECK_H
#define DRIVER_CHECK_H

#include <stdio.h>

static int failures = 0;

#define CHECK(cond)                                                                  \
    do {                                                                             \
        if (!(cond)) {                                                               \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            ++failures;                                                              \
        }                                                                            \
    } while (0)

/* The host's exit status: 1 with the count of failed checks on stderr, else 0 with
 * `summary` (what was checked) on stdout. */
#define CHECKS_DONE(...)                                                  \
    (failures ? (fprintf(stderr, "%d check(s) failed\n", failures), 1)    \
              : (printf(__VA_ARGS__), 0))

#endif
