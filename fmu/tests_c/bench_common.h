/* Helpers shared by the C reference loops of `sleigh bench` (turn_loop.c, shooting_loop.c):
 * fatal errors, symbol lookup, a monotonic clock and the comparison for qsort.  Each loop
 * defines PROGRAM (its name in messages) before including this file. */
#ifndef BENCH_COMMON_H
#define BENCH_COMMON_H

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static void die(const char *message) {
    fprintf(stderr, "%s: %s\n", PROGRAM, message);
    exit(2);
}

static void *symbol(void *library, const char *name) {
    void *address = dlsym(library, name);
    if (address == NULL) die(name);
    return address;
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int compare(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

#endif
