/*
 * The FMI 3.0 counterpart of fmu_driver.c, for valgrind memcheck
 * (./build.sh valgrind): dlopens the FMI 3.0 binary and runs a closed loop in
 * co-simulation (60 s, h = 0.05 s), the FMU-state tests (restore and redo bit
 * for bit, serialise into another instance, corrupted bytes), model exchange
 * with directional and adjoint derivatives, reset cycles, refused calls and
 * unsupported functions.  The FMI 3.0 glue allocates with malloc, so leaks
 * are valgrind's to find.  Exit status 0 only when every check passed.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#include "driver_common.h"

#define TOKEN SLEIGH_GUID

static int errors_logged = 0;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message)
{
    (void)env;
    if (status >= fmi3Discard) ++errors_logged;
    if (getenv("FMU_DRIVER_VERBOSE") != NULL) fprintf(stderr, "%d %s: %s\n", (int)status, category, message);
}

#define API(p, X) \
    X(p, InstantiateCoSimulation) \
    X(p, InstantiateModelExchange) \
    X(p, InstantiateScheduledExecution) \
    X(p, FreeInstance) \
    X(p, EnterInitializationMode) \
    X(p, ExitInitializationMode) \
    X(p, Terminate) \
    X(p, Reset) \
    X(p, GetFloat64) \
    X(p, SetFloat64) \
    X(p, GetInt32) \
    X(p, DoStep) \
    X(p, GetFMUState) \
    X(p, SetFMUState) \
    X(p, FreeFMUState) \
    X(p, SerializedFMUStateSize) \
    X(p, SerializeFMUState) \
    X(p, DeserializeFMUState) \
    X(p, GetDirectionalDerivative) \
    X(p, GetAdjointDerivative) \
    X(p, GetOutputDerivatives) \
    X(p, UpdateDiscreteStates) \
    X(p, EnterContinuousTimeMode) \
    X(p, EnterEventMode) \
    X(p, SetTime) \
    X(p, SetContinuousStates) \
    X(p, GetContinuousStateDerivatives) \
    X(p, CompletedIntegratorStep) \
    X(p, EnterConfigurationMode) \
    X(p, GetClock) \
    X(p, SetDebugLogging)
DRIVER_API(fmi3, API)

static const fmi3ValueReference STATES[7] = {1, 2, 3, 4, 5, 6, 7};
static const fmi3ValueReference TAU = 0, AMPLITUDE = 25;

static fmi3Instance instance(const char *name, int cs, double amplitude)
{
    fmi3Instance c = cs ? api.InstantiateCoSimulation(name, TOKEN, "", fmi3False, fmi3False,
                                                      fmi3False, fmi3False, NULL, 0, NULL, logger,
                                                      NULL)
                        : api.InstantiateModelExchange(name, TOKEN, "", fmi3False, fmi3False, NULL,
                                                       logger);
    CHECK(c != NULL);
    if (c == NULL) exit(3);
    CHECK(api.EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0) == fmi3OK);
    CHECK(api.SetFloat64(c, &AMPLITUDE, 1, &amplitude, 1) == fmi3OK);
    CHECK(api.ExitInitializationMode(c) == fmi3OK);
    return c;
}

static void states(fmi3Instance c, double x[7]) { CHECK(api.GetFloat64(c, STATES, 7, x, 7) == fmi3OK); }
static fmi3Status step(fmi3Instance c, double t, double h)
{
    fmi3Boolean event, terminate, early;
    double last;
    return api.DoStep(c, t, h, fmi3True, &event, &terminate, &early, &last);
}

static void run(fmi3Instance c, double t0, double t1, double h)
{
    int k, n = (int)lround((t1 - t0) / h);
    for (k = 0; k < n; ++k) CHECK(step(c, t0 + k * h, h) == fmi3OK);
}

static void closed_loop(void)
{
    enum { WINDOW = 126 };
    const double A = -1.1403253, KI = 0.003, h = 0.05;
    double theta_hist[WINDOW] = {0}, x[7];
    fmi3Instance c = instance("closed_loop", 1, A); /* feedforward: the built-in forcing */
    int k;
    for (k = 0; k < 1200; ++k) {
        double integral = 0.0, tau;
        int i;
        states(c, x);
        theta_hist[k % WINDOW] = x[2];
        for (i = 0; i < WINDOW; ++i) integral += h * theta_hist[i];
        tau = -KI * integral;
        CHECK(api.SetFloat64(c, &TAU, 1, &tau, 1) == fmi3OK);
        CHECK(step(c, k * h, h) == fmi3OK);
    }
    states(c, x);
    for (k = 0; k < 7; ++k) CHECK(isfinite(x[k]));
    {
        const fmi3ValueReference out[2] = {15, 16};
        const fmi3Int32 one[2] = {1, 1};
        double v[2];
        CHECK(api.GetOutputDerivatives(c, out, 2, one, v, 2) == fmi3OK);
    }
    CHECK(api.Terminate(c) == fmi3OK);
    api.FreeInstance(c);
}

static void fmu_state(void)
{
    fmi3Instance a = instance("state_a", 1, 2.0), b = instance("state_b", 1, 0.5);
    fmi3FMUState s = NULL, from_bytes = NULL, bogus = NULL;
    double first[7], again[7], other[7];
    size_t size = 0;
    unsigned char *bytes;
    run(a, 0.0, 10.0, 0.5);
    CHECK(api.GetFMUState(a, &s) == fmi3OK);
    CHECK(api.GetFMUState(a, &s) == fmi3OK);
    run(a, 10.0, 20.0, 0.5);
    states(a, first);
    CHECK(api.SetFMUState(a, s) == fmi3OK);
    run(a, 10.0, 20.0, 0.5);
    states(a, again);
    CHECK(same(first, again));
    CHECK(api.SerializedFMUStateSize(a, s, &size) == fmi3OK);
    bytes = (unsigned char *)malloc(size);
    CHECK(api.SerializeFMUState(a, s, bytes, size) == fmi3OK);
    CHECK(api.DeserializeFMUState(b, bytes, size, &from_bytes) == fmi3OK);
    CHECK(api.SetFMUState(b, from_bytes) == fmi3OK);
    run(b, 10.0, 20.0, 0.5);
    states(b, other);
    CHECK(same(first, other));
    CHECK(api.DeserializeFMUState(b, bytes, size, &from_bytes) == fmi3OK); /* reused */
    bytes[size / 3] ^= 0x08;
    CHECK(api.DeserializeFMUState(b, bytes, size, &bogus) == fmi3Error && bogus == NULL);
    CHECK(api.DeserializeFMUState(b, bytes, size - 1, &bogus) == fmi3Error && bogus == NULL);
    free(bytes);
    CHECK(api.FreeFMUState(a, &s) == fmi3OK && s == NULL);
    CHECK(api.FreeFMUState(b, &from_bytes) == fmi3OK);
    api.FreeInstance(a);
    api.FreeInstance(b);
}

static void model_exchange(void)
{
    fmi3Instance c = instance("me", 0, 2.0);
    fmi3Boolean f[5], enter, stop;
    double next, x[7] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7}, dx[7];
    const fmi3ValueReference unknowns[3] = {8, 9, 16}, knowns[3] = {0, 1, 2};
    const double seed[3] = {1.0, 0.5, -1.0};
    double sens[3];
    int k;
    CHECK(api.UpdateDiscreteStates(c, &f[0], &f[1], &f[2], &f[3], &f[4], &next) == fmi3OK);
    CHECK(api.EnterContinuousTimeMode(c) == fmi3OK);
    for (k = 0; k < 100; ++k) {
        CHECK(api.SetTime(c, 0.01 * k) == fmi3OK);
        CHECK(api.SetContinuousStates(c, x, 7) == fmi3OK);
        CHECK(api.GetContinuousStateDerivatives(c, dx, 7) == fmi3OK);
        CHECK(api.GetDirectionalDerivative(c, unknowns, 3, knowns, 3, seed, 3, sens, 3) == fmi3OK);
        CHECK(api.GetAdjointDerivative(c, unknowns, 3, knowns, 3, seed, 3, sens, 3) == fmi3OK);
        CHECK(api.CompletedIntegratorStep(c, fmi3True, &enter, &stop) == fmi3OK);
        x[0] += 0.01 * dx[0];
    }
    CHECK(api.EnterEventMode(c) == fmi3OK);
    CHECK(api.Terminate(c) == fmi3OK);
    api.FreeInstance(c);
}

static void lifecycle_and_bad_input(void)
{
    fmi3Instance c = instance("cycle", 1, 2.0);
    const double nan = NAN, inf = INFINITY;
    const fmi3ValueReference bad = 999;
    const fmi3String nope = "nope";
    double before[7], after[7], v;
    fmi3Int32 i32;
    fmi3Clock clock;
    int k;
    run(c, 0.0, 5.0, 0.5);
    states(c, before);
    for (k = 0; k < 3; ++k) {
        const double amplitude = 2.0;
        CHECK(api.Reset(c) == fmi3OK);
        CHECK(api.EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0) == fmi3OK);
        CHECK(api.SetFloat64(c, &AMPLITUDE, 1, &amplitude, 1) == fmi3OK);
        CHECK(api.ExitInitializationMode(c) == fmi3OK);
        run(c, 0.0, 5.0, 0.5);
        states(c, after);
        CHECK(same(before, after));
    }
    errors_logged = 0;
    CHECK(api.SetFloat64(c, &TAU, 1, &nan, 1) == fmi3Error);
    CHECK(api.SetFloat64(c, &TAU, 1, &inf, 1) == fmi3Error);
    CHECK(api.SetFloat64(c, &TAU, 1, &v, 2) == fmi3Error);
    CHECK(api.GetFloat64(c, &bad, 1, &v, 1) == fmi3Error);
    CHECK(api.GetInt32(c, &bad, 1, &i32, 1) == fmi3Error);
    CHECK(api.GetClock(c, &bad, 1, &clock) == fmi3Error);
    CHECK(api.EnterConfigurationMode(c) == fmi3Error);
    CHECK(api.EnterEventMode(c) == fmi3Error);
    CHECK(step(c, 5.0, -1.0) == fmi3Error);
    CHECK(step(c, 1.0, 1.0) == fmi3Error);
    CHECK(api.DoStep(c, 5.0, 1.0, fmi3True, NULL, NULL, NULL, NULL) == fmi3Error);
    CHECK(api.SetDebugLogging(c, fmi3True, 1, &nope) == fmi3Error);
    CHECK(api.GetFMUState(c, NULL) == fmi3Error);
    CHECK(errors_logged == 13);
    states(c, after);
    CHECK(same(before, after));
    CHECK(api.Terminate(c) == fmi3OK);
    api.FreeInstance(c);
    /* A freed instance: refused without a read through it (memcheck would
     * report one), nothing logged; a second free does nothing. */
    CHECK(step(c, 0.0, 0.5) == fmi3Error && api.Reset(c) == fmi3Error);
    CHECK(errors_logged == 13);
    api.FreeInstance(c);
    api.FreeInstance(NULL);
    CHECK(api.InstantiateCoSimulation("x", "{wrong}", "", 0, 0, 0, 0, NULL, 0, NULL, logger, NULL) == NULL);
    CHECK(api.InstantiateCoSimulation("x", TOKEN, "", 0, 0, fmi3True, 0, NULL, 0, NULL, logger, NULL) == NULL);
    CHECK(api.InstantiateModelExchange("", TOKEN, "", 0, 0, NULL, logger) == NULL);
    CHECK(api.InstantiateModelExchange(NULL, TOKEN, "", 0, 0, NULL, NULL) == NULL);
    CHECK(api.InstantiateScheduledExecution("x", TOKEN, "", 0, 0, NULL, logger, NULL, NULL, NULL) == NULL);
    for (k = 0; k < 20; ++k) {
        fmi3Instance d = api.InstantiateModelExchange("short", TOKEN, "", 0, 1, NULL, NULL);
        CHECK(d != NULL);
        api.FreeInstance(d);
    }
}

int main(int argc, char **argv)
{
    void *lib = open_library(argc, argv, "FMI 3.0");
    load(lib);
    closed_loop();
    fmu_state();
    model_exchange();
    lifecycle_and_bad_input();
    dlclose(lib);
    if (failures) {
        fprintf(stderr, "fmu3_driver: %d check(s) failed\n", failures);
        return 1;
    }
    printf("fmu3_driver: all checks passed\n");
    return 0;
}
