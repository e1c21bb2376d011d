/*
 * What the two C hosts for valgrind (fmu_driver.c for FMI 2.0,
 * fmu3_driver.c for FMI 3.0) share: the check counter, symbol loading with
 * dlsym and a bit-for-bit state comparison.  Each driver lists the FMI
 * functions it uses once, as an X-macro API(X), and gets from it both its
 * table of function pointers and the code that loads them:
 *
 *   #define API(X) X(Instantiate) X(FreeInstance) ...
 *   DRIVER_API(fmi2, API)
 */
#ifndef DRIVER_COMMON_H
#define DRIVER_COMMON_H

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sleigh_variables.h" /* SLEIGH_GUID: the FMI 2.0 GUID, the FMI 3.0 token */

#include "driver_check.h"

static void *symbol(void *lib, const char *name)
{
    void *p = dlsym(lib, name);
    if (p == NULL) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(2);
    }
    return p;
}

/* dlopen the library named on the command line, or exit 2 saying why. */
static void *open_library(int argc, char **argv, const char *what)
{
    void *lib;
    if (argc != 2) {
        fprintf(stderr, "usage: %s path/to/ChaplyginSleigh.so (%s)\n", argv[0], what);
        exit(2);
    }
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (lib == NULL) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        exit(2);
    }
    return lib;
}

static int same(const double a[7], const double b[7])
{
    return memcmp(a, b, 7 * sizeof(double)) == 0;
}

/* POSIX guarantees the object-to-function pointer conversion of dlsym. */
#define DRIVER_API_FIELD(prefix, name) prefix##name##TYPE *name;
#define DRIVER_API_LOAD(prefix, name) \
    memcpy(&api.name, &(void *){symbol(lib, #prefix #name)}, sizeof(void *));

/* Declares `static Api api;` and `static void load(void *lib)`. */
#define DRIVER_API(prefix, LIST)                                  \
    typedef struct {                                              \
        LIST(prefix, DRIVER_API_FIELD)                            \
    } Api;                                                        \
    static Api api;                                               \
    static void load(void *lib) { LIST(prefix, DRIVER_API_LOAD) }

#endif
