/* dlopen and dlsym for the C hosts that load a library by path (the master's and the
 * shooting kernel's drivers): any failure ends the host with exit status 2. */
#ifndef DL_LOAD_H
#define DL_LOAD_H

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void *open_or_die(const char *path) {
    void *library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        exit(2);
    }
    return library;
}

/* POSIX guarantees the object-to-function pointer conversion of dlsym. */
static void load(void *library, const char *name, void *field) {
    void *address = dlsym(library, name);
    if (address == NULL) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(2);
    }
    memcpy(field, &address, sizeof address);
}

#endif
