/*
 * A C host for ./build.sh cross, compiled for each platform (linux64
 * natively, win64 with mingw-w64 and run under wine, aarch64-linux with
 * gcc-aarch64-linux-gnu and run under qemu-user).  It prints one row per
 * communication point, %.17g (round-trip exact), for build.sh to compare
 * with the linux64 run:
 *
 *     cross_host 2|3 PLANT
 *         the plant alone, open loop A = 2, Omega = 1 from 0 to 50 s at a
 *         communication step of 0.1 s: "t u omega theta x y phi phi_dot";
 *     cross_host turn 2|3 PLANT CONTROLLER
 *         the plant and the controller FMU in closed loop (the turn: the
 *         feedforward A = 2, Omega = 1 plus the integral heading law, the
 *         reference switching from 0 to pi/2 at 20 s) from 0 to 50 s at
 *         0.05 s, Gauss-Seidel (the controller first, from the plant's
 *         outputs at the step's start): "t u omega theta x y phi phi_dot
 *         tau theta_mean heading_torque theta_reference".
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

#include "controller_variables.h" /* the controller's value references */
#include "sleigh_variables.h"     /* SLEIGH_GUID: the FMI 2.0 GUID, the FMI 3.0 token */

/* The controller's FMI 2.0 GUID and FMI 3.0 token (controller_fmi2.c, controller_fmi3.c: it
 * refuses any other, so a stale copy here fails ./build.sh cross). */
#define CONTROLLER_GUID "{5d1c7f0e-2b8a-4c63-9f47-0a6e3b9d2c18}"

#define STOP_TIME 50.0
#define OPEN_LOOP_STEP 0.1
#define OPEN_LOOP_STEPS 500
#define TURN_STEP 0.05
#define TURN_STEPS 1000

/* Value references from the variable table (held against the XML by a test). */
typedef struct {
    unsigned vr;
    const char *name;
    VariableKind kind;
    size_t slot;
} Row;
#define AS_ROW(vr, name, kind, slot) {vr, name, kind, slot},
static const Row ROWS[] = {SLEIGH_VARIABLES(AS_ROW)};
#define N_ROWS (sizeof ROWS / sizeof ROWS[0])
enum { N_OUT = SLEIGH_N_STATES, N_CONTROLLER_OUT = 4 };
static unsigned STATE_VRS[N_OUT];
static unsigned FORCING_VRS[2];
static unsigned TAU_VR;
static const unsigned CONTROLLER_INPUT_VRS[2] = {CVR_THETA, CVR_OMEGA};
static const unsigned CONTROLLER_OUTPUT_VRS[N_CONTROLLER_OUT] = {
    CVR_TAU, CVR_THETA_MEAN, CVR_HEADING_TORQUE, CVR_THETA_REFERENCE};
/* The turn's controller parameters: A, Omega, turn_time, heading_after, communication_step. */
static const unsigned CONTROLLER_PARAMETER_VRS[5] = {
    CVR_FORCING_AMPLITUDE, CVR_FORCING_FREQUENCY, CVR_TURN_TIME, CVR_HEADING_AFTER,
    CVR_COMMUNICATION_STEP};
static const double CONTROLLER_PARAMETERS[5] = {2.0, 1.0, 20.0, 1.5707963267948966, TURN_STEP};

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
    for (i = 0; i < N_ROWS; ++i) /* STATE_VRS in state order: x[SLEIGH_THETA] is theta */
        if (ROWS[i].kind == VAR_STATE && ROWS[i].slot < N_OUT) STATE_VRS[ROWS[i].slot] = ROWS[i].vr;
    FORCING_VRS[0] = vr_of("forcing_amplitude");
    FORCING_VRS[1] = vr_of("forcing_frequency");
    TAU_VR = vr_of("tau");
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

static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                    fmi2String category, fmi2String message, ...)
{
    (void)env;
    fprintf(stderr, "[%s %d %s] %s\n", name, (int)status, category, message);
}

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                    fmi3String message)
{
    (void)env;
    fprintf(stderr, "[%d %s] %s\n", (int)status, category, message);
}

/* One co-simulation instance of FMI 2.0 or 3.0 behind the same few calls. */
typedef struct {
    int version;
    void *c;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step2;
    fmi2ExitInitializationModeTYPE *exit2;
    fmi2TerminateTYPE *terminate2;
    fmi2FreeInstanceTYPE *free2;
    fmi3SetFloat64TYPE *set_float64;
    fmi3GetFloat64TYPE *get_float64;
    fmi3DoStepTYPE *do_step3;
    fmi3ExitInitializationModeTYPE *exit3;
    fmi3TerminateTYPE *terminate3;
    fmi3FreeInstanceTYPE *free3;
} Fmu;

static const fmi2CallbackFunctions CALLBACKS2 = {logger2, calloc, free, NULL, NULL};

/* Instantiates and enters initialization mode. */
static Fmu fmu_open(int version, const char *path, const char *name, const char *guid)
{
    Fmu f;
    Library lib = open_library(path);
    memset(&f, 0, sizeof f);
    f.version = version;
    if (lib == NULL) {
        fprintf(stderr, "cross_host: cannot load %s\n", path);
        exit(2);
    }
    if (version == 2) {
        fmi2InstantiateTYPE *instantiate = (fmi2InstantiateTYPE *)need(lib, "fmi2Instantiate");
        fmi2SetupExperimentTYPE *setup = (fmi2SetupExperimentTYPE *)need(lib, "fmi2SetupExperiment");
        fmi2EnterInitializationModeTYPE *enter =
            (fmi2EnterInitializationModeTYPE *)need(lib, "fmi2EnterInitializationMode");
        f.set_real = (fmi2SetRealTYPE *)need(lib, "fmi2SetReal");
        f.get_real = (fmi2GetRealTYPE *)need(lib, "fmi2GetReal");
        f.do_step2 = (fmi2DoStepTYPE *)need(lib, "fmi2DoStep");
        f.exit2 = (fmi2ExitInitializationModeTYPE *)need(lib, "fmi2ExitInitializationMode");
        f.terminate2 = (fmi2TerminateTYPE *)need(lib, "fmi2Terminate");
        f.free2 = (fmi2FreeInstanceTYPE *)need(lib, "fmi2FreeInstance");
        f.c = instantiate(name, fmi2CoSimulation, guid, "file:///nowhere", &CALLBACKS2, fmi2False,
                          fmi2False);
        if (f.c == NULL) check(1, "fmi2Instantiate");
        check(setup(f.c, fmi2False, 0.0, 0.0, fmi2True, STOP_TIME), "fmi2SetupExperiment");
        check(enter(f.c), "fmi2EnterInitializationMode");
    } else {
        fmi3InstantiateCoSimulationTYPE *instantiate =
            (fmi3InstantiateCoSimulationTYPE *)need(lib, "fmi3InstantiateCoSimulation");
        fmi3EnterInitializationModeTYPE *enter =
            (fmi3EnterInitializationModeTYPE *)need(lib, "fmi3EnterInitializationMode");
        f.set_float64 = (fmi3SetFloat64TYPE *)need(lib, "fmi3SetFloat64");
        f.get_float64 = (fmi3GetFloat64TYPE *)need(lib, "fmi3GetFloat64");
        f.do_step3 = (fmi3DoStepTYPE *)need(lib, "fmi3DoStep");
        f.exit3 = (fmi3ExitInitializationModeTYPE *)need(lib, "fmi3ExitInitializationMode");
        f.terminate3 = (fmi3TerminateTYPE *)need(lib, "fmi3Terminate");
        f.free3 = (fmi3FreeInstanceTYPE *)need(lib, "fmi3FreeInstance");
        f.c = instantiate(name, guid, NULL, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0,
                          NULL, logger3, NULL);
        if (f.c == NULL) check(1, "fmi3InstantiateCoSimulation");
        check(enter(f.c, fmi3False, 0.0, 0.0, fmi3True, STOP_TIME), "fmi3EnterInitializationMode");
    }
    return f;
}

static void fmu_set(const Fmu *f, const unsigned *vrs, size_t n, const double *values)
{
    if (f->version == 2) check(f->set_real(f->c, vrs, n, values), "fmi2SetReal");
    else check(f->set_float64(f->c, vrs, n, values, n), "fmi3SetFloat64");
}

static void fmu_get(const Fmu *f, const unsigned *vrs, size_t n, double *values)
{
    if (f->version == 2) check(f->get_real(f->c, vrs, n, values), "fmi2GetReal");
    else check(f->get_float64(f->c, vrs, n, values, n), "fmi3GetFloat64");
}

static void fmu_exit_initialization(const Fmu *f)
{
    if (f->version == 2) check(f->exit2(f->c), "fmi2ExitInitializationMode");
    else check(f->exit3(f->c), "fmi3ExitInitializationMode");
}

static void fmu_step(const Fmu *f, double t, double h)
{
    if (f->version == 2) {
        check(f->do_step2(f->c, t, h, fmi2True), "fmi2DoStep");
    } else {
        fmi3Boolean event, stop, early;
        double last;
        check(f->do_step3(f->c, t, h, fmi3True, &event, &stop, &early, &last), "fmi3DoStep");
    }
}

static void fmu_close(const Fmu *f)
{
    if (f->version == 2) {
        check(f->terminate2(f->c), "fmi2Terminate");
        f->free2(f->c);
    } else {
        check(f->terminate3(f->c), "fmi3Terminate");
        f->free3(f->c);
    }
}

static void print_row(double t, const double *x, size_t n, const double *more, size_t n_more)
{
    size_t i;
    printf("%.17g", t);
    for (i = 0; i < n; ++i) printf(" %.17g", x[i]);
    for (i = 0; i < n_more; ++i) printf(" %.17g", more[i]);
    printf("\n");
}

static void run_open_loop(int version, const char *plant_path)
{
    const double forcing_values[2] = {2.0, 1.0};
    double x[N_OUT];
    int k;
    Fmu plant = fmu_open(version, plant_path, "cross", SLEIGH_GUID);
    fmu_set(&plant, FORCING_VRS, 2, forcing_values);
    fmu_exit_initialization(&plant);
    fmu_get(&plant, STATE_VRS, N_OUT, x);
    print_row(0.0, x, N_OUT, NULL, 0);
    for (k = 0; k < OPEN_LOOP_STEPS; ++k) {
        fmu_step(&plant, k * OPEN_LOOP_STEP, OPEN_LOOP_STEP);
        fmu_get(&plant, STATE_VRS, N_OUT, x);
        print_row((k + 1) * OPEN_LOOP_STEP, x, N_OUT, NULL, 0);
    }
    fmu_close(&plant);
}

/* The controller's outputs at t from the plant's states x at t (theta, omega), then tau to the plant. */
static void exchange(const Fmu *plant, const Fmu *controller, const double *x, double *out)
{
    const double inputs[2] = {x[SLEIGH_THETA], x[SLEIGH_OMEGA]};
    fmu_set(controller, CONTROLLER_INPUT_VRS, 2, inputs);
    fmu_get(controller, CONTROLLER_OUTPUT_VRS, N_CONTROLLER_OUT, out);
    fmu_set(plant, &TAU_VR, 1, &out[0]);
}

static void run_turn(int version, const char *plant_path, const char *controller_path)
{
    double x[N_OUT], out[N_CONTROLLER_OUT];
    int k;
    Fmu plant = fmu_open(version, plant_path, "plant", SLEIGH_GUID);
    Fmu controller = fmu_open(version, controller_path, "controller", CONTROLLER_GUID);
    fmu_set(&controller, CONTROLLER_PARAMETER_VRS, 5, CONTROLLER_PARAMETERS);
    fmu_exit_initialization(&plant);
    fmu_exit_initialization(&controller);
    fmu_get(&plant, STATE_VRS, N_OUT, x);
    exchange(&plant, &controller, x, out);
    print_row(0.0, x, N_OUT, out, N_CONTROLLER_OUT);
    for (k = 0; k < TURN_STEPS; ++k) {
        fmu_step(&controller, k * TURN_STEP, TURN_STEP);
        fmu_step(&plant, k * TURN_STEP, TURN_STEP);
        fmu_get(&plant, STATE_VRS, N_OUT, x);
        exchange(&plant, &controller, x, out);
        print_row((k + 1) * TURN_STEP, x, N_OUT, out, N_CONTROLLER_OUT);
    }
    fmu_close(&controller);
    fmu_close(&plant);
}

static int version_of(const char *text)
{
    if (strcmp(text, "2") == 0) return 2;
    if (strcmp(text, "3") == 0) return 3;
    return 0;
}

int main(int argc, char **argv)
{
    find_value_references();
    if (argc == 3 && version_of(argv[1])) {
        run_open_loop(version_of(argv[1]), argv[2]);
        return 0;
    }
    if (argc == 5 && strcmp(argv[1], "turn") == 0 && version_of(argv[2])) {
        run_turn(version_of(argv[2]), argv[3], argv[4]);
        return 0;
    }
    fprintf(stderr, "usage: cross_host 2|3 PLANT\n       cross_host turn 2|3 PLANT CONTROLLER\n");
    return 2;
}
