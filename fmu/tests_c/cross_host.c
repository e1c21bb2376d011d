/*
 * A C host for ./build.sh cross, compiled for each platform (linux64
 * natively, win64 with mingw-w64 and run under wine, aarch64-linux with
 * gcc-aarch64-linux-gnu and run under qemu-user): loads one FMU binary,
 * runs the open loop A = 2, Omega = 1 from 0 to 50 s at a communication
 * step of 0.1 s in co-simulation and prints "t u omega theta x y phi
 * phi_dot" at every communication point, %.17g (round-trip exact), for
 * build.sh to compare with the linux64 run.
 *
 *     cross_host 2|3 LIBRARY
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void (*Function)(void);
#ifdef _WIN32
#include <windows.h>
typedef HMODULE Library;
static Library open_library(const char *path) { return LoadLibraryA(path); }
static Function symbol(Library lib, const char *name) { return (Function)GetProcAddress(lib, name); }
#else
#include <dlfcn.h>
typedef void *Library;
static Library open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static Function symbol(Library lib, const char *name)
{
    void *p = dlsym(lib, name);
    Function f;
    memcpy(&f, &p, sizeof f); /* POSIX: a function's address as void * */
    return f;
}
#endif

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

#include "sleigh_variables.h" /* SLEIGH_GUID: the FMI 2.0 GUID, the FMI 3.0 token */

#define STOP_TIME 50.0
#define STEP 0.1
#define N_STEPS 500

/* Value references from the variable table (held against the XML by a test). */
typedef struct {
    unsigned vr;
    const char *name;
    VariableKind kind;
} Row;
#define AS_ROW(vr, name, kind, slot) {vr, name, kind},
static const Row ROWS[] = {SLEIGH_VARIABLES(AS_ROW)};
#define N_ROWS (sizeof ROWS / sizeof ROWS[0])
enum { N_OUT = SLEIGH_N_STATES };
static unsigned STATE_VRS[N_OUT];
static unsigned FORCING_VRS[2];

static unsigned vr_of(const char *name)
{
    size_t i;
    for (i = 0; i < N_ROWS; ++i)
        if (strcmp(ROWS[i].name, name) == 0) return ROWS[i].vr;
    fprintf(stderr, "cross_host: no variable %s\n", name);
    exit(2);
}

static void find_value_references(void)
{
    size_t i;
    int n = 0;
    for (i = 0; i < N_ROWS; ++i)
        if (ROWS[i].kind == VAR_STATE && n < N_OUT) STATE_VRS[n++] = ROWS[i].vr;
    FORCING_VRS[0] = vr_of("forcing_amplitude");
    FORCING_VRS[1] = vr_of("forcing_frequency");
}

static Function need(Library lib, const char *name)
{
    Function f = symbol(lib, name);
    if (f == NULL) {
        fprintf(stderr, "cross_host: %s not exported\n", name);
        exit(2);
    }
    return f;
}

static void check(int status, const char *what)
{
    if (status != 0) {
        fprintf(stderr, "cross_host: %s returned %d\n", what, status);
        exit(3);
    }
}

static void print_row(double t, const double *x)
{
    int i;
    printf("%.17g", t);
    for (i = 0; i < N_OUT; ++i) printf(" %.17g", x[i]);
    printf("\n");
}

static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                    fmi2String category, fmi2String message, ...)
{
    (void)env;
    fprintf(stderr, "[%s %d %s] %s\n", name, (int)status, category, message);
}

static void run_fmi2(Library lib)
{
    fmi2InstantiateTYPE *instantiate = (fmi2InstantiateTYPE *)need(lib, "fmi2Instantiate");
    fmi2SetupExperimentTYPE *setup = (fmi2SetupExperimentTYPE *)need(lib, "fmi2SetupExperiment");
    fmi2EnterInitializationModeTYPE *enter =
        (fmi2EnterInitializationModeTYPE *)need(lib, "fmi2EnterInitializationMode");
    fmi2ExitInitializationModeTYPE *exit_init =
        (fmi2ExitInitializationModeTYPE *)need(lib, "fmi2ExitInitializationMode");
    fmi2SetRealTYPE *set_real = (fmi2SetRealTYPE *)need(lib, "fmi2SetReal");
    fmi2GetRealTYPE *get_real = (fmi2GetRealTYPE *)need(lib, "fmi2GetReal");
    fmi2DoStepTYPE *do_step = (fmi2DoStepTYPE *)need(lib, "fmi2DoStep");
    fmi2TerminateTYPE *terminate = (fmi2TerminateTYPE *)need(lib, "fmi2Terminate");
    fmi2FreeInstanceTYPE *free_instance = (fmi2FreeInstanceTYPE *)need(lib, "fmi2FreeInstance");
    const fmi2CallbackFunctions callbacks = {logger2, calloc, free, NULL, NULL};
    const fmi2Real forcing_values[2] = {2.0, 1.0};
    double x[N_OUT];
    int k;
    fmi2Component c = instantiate("cross", fmi2CoSimulation, SLEIGH_GUID, "file:///nowhere",
                                  &callbacks, fmi2False, fmi2False);
    if (c == NULL) check(1, "fmi2Instantiate");
    check(setup(c, fmi2False, 0.0, 0.0, fmi2True, STOP_TIME), "fmi2SetupExperiment");
    check(enter(c), "fmi2EnterInitializationMode");
    check(set_real(c, FORCING_VRS, 2, forcing_values), "fmi2SetReal");
    check(exit_init(c), "fmi2ExitInitializationMode");
    check(get_real(c, STATE_VRS, N_OUT, x), "fmi2GetReal");
    print_row(0.0, x);
    for (k = 0; k < N_STEPS; ++k) {
        check(do_step(c, k * STEP, STEP, fmi2True), "fmi2DoStep");
        check(get_real(c, STATE_VRS, N_OUT, x), "fmi2GetReal");
        print_row((k + 1) * STEP, x);
    }
    check(terminate(c), "fmi2Terminate");
    free_instance(c);
}

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                    fmi3String message)
{
    (void)env;
    fprintf(stderr, "[%d %s] %s\n", (int)status, category, message);
}

static void run_fmi3(Library lib)
{
    fmi3InstantiateCoSimulationTYPE *instantiate =
        (fmi3InstantiateCoSimulationTYPE *)need(lib, "fmi3InstantiateCoSimulation");
    fmi3EnterInitializationModeTYPE *enter =
        (fmi3EnterInitializationModeTYPE *)need(lib, "fmi3EnterInitializationMode");
    fmi3ExitInitializationModeTYPE *exit_init =
        (fmi3ExitInitializationModeTYPE *)need(lib, "fmi3ExitInitializationMode");
    fmi3SetFloat64TYPE *set = (fmi3SetFloat64TYPE *)need(lib, "fmi3SetFloat64");
    fmi3GetFloat64TYPE *get = (fmi3GetFloat64TYPE *)need(lib, "fmi3GetFloat64");
    fmi3DoStepTYPE *do_step = (fmi3DoStepTYPE *)need(lib, "fmi3DoStep");
    fmi3TerminateTYPE *terminate = (fmi3TerminateTYPE *)need(lib, "fmi3Terminate");
    fmi3FreeInstanceTYPE *free_instance = (fmi3FreeInstanceTYPE *)need(lib, "fmi3FreeInstance");
    const fmi3Float64 forcing_values[2] = {2.0, 1.0};
    double x[N_OUT], last;
    fmi3Boolean event, stop, early;
    int k;
    fmi3Instance c = instantiate("cross", SLEIGH_GUID, NULL, fmi3False, fmi3False, fmi3False,
                                 fmi3False, NULL, 0, NULL, logger3, NULL);
    if (c == NULL) check(1, "fmi3InstantiateCoSimulation");
    check(enter(c, fmi3False, 0.0, 0.0, fmi3True, STOP_TIME), "fmi3EnterInitializationMode");
    check(set(c, FORCING_VRS, 2, forcing_values, 2), "fmi3SetFloat64");
    check(exit_init(c), "fmi3ExitInitializationMode");
    check(get(c, STATE_VRS, N_OUT, x, N_OUT), "fmi3GetFloat64");
    print_row(0.0, x);
    for (k = 0; k < N_STEPS; ++k) {
        check(do_step(c, k * STEP, STEP, fmi3True, &event, &stop, &early, &last), "fmi3DoStep");
        check(get(c, STATE_VRS, N_OUT, x, N_OUT), "fmi3GetFloat64");
        print_row((k + 1) * STEP, x);
    }
    check(terminate(c), "fmi3Terminate");
    free_instance(c);
}

int main(int argc, char **argv)
{
    Library lib;
    if (argc != 3 || (strcmp(argv[1], "2") != 0 && strcmp(argv[1], "3") != 0)) {
        fprintf(stderr, "usage: cross_host 2|3 LIBRARY\n");
        return 2;
    }
    find_value_references();
    lib = open_library(argv[2]);
    if (lib == NULL) {
        fprintf(stderr, "cross_host: cannot load %s\n", argv[2]);
        return 2;
    }
    if (argv[1][0] == '2') run_fmi2(lib);
    else run_fmi3(lib);
    return 0;
}
