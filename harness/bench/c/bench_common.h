/* Helpers shared by the C reference loops of `sleigh bench` (turn_loop.c, shooting_loop.c):
 * fatal errors, symbol lookup, the FMI 2.0 entry points they call (loaded once, here), a
 * monotonic clock and the comparison for qsort.  Each loop
 * defines PROGRAM (its name in messages) before including this file. */
#ifndef BENCH_COMMON_H
#define BENCH_COMMON_H

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

static void die(const char *message) {
    fprintf(stderr, "%s: %s\n", PROGRAM, message);
    exit(2);
}

static void *symbol(void *library, const char *name) {
    void *address = dlsym(library, name);
    if (address == NULL) die(name);
    return address;
}

/* The FMI 2.0 functions the loops call. */
typedef struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_init;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2ResetTYPE *reset;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealInputDerivativesTYPE *set_derivatives;
    fmi2DoStepTYPE *do_step;
} Api;

/* The functions of Api from the loaded library (POSIX guarantees the object-to-function
 * pointer conversion of dlsym; memcpy keeps ISO C's -Wpedantic quiet). */
static Api load_api(void *library) {
    Api api;
#define LOAD(field, name) do { void *address = symbol(library, name); \
        memcpy(&api.field, &address, sizeof address); } while (0)
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(free_instance, "fmi2FreeInstance");
    LOAD(setup_experiment, "fmi2SetupExperiment");
    LOAD(enter_init, "fmi2EnterInitializationMode");
    LOAD(exit_init, "fmi2ExitInitializationMode");
    LOAD(reset, "fmi2Reset");
    LOAD(set_real, "fmi2SetReal");
    LOAD(get_real, "fmi2GetReal");
    LOAD(set_derivatives, "fmi2SetRealInputDerivatives");
    LOAD(do_step, "fmi2DoStep");
#undef LOAD
    return api;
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
