/*
 * A small FMI 2.0 host in C for valgrind memcheck (./build.sh valgrind):
 * dlopens the FMU's shared library and runs
 *   1. a closed loop (tau = A sin t + T_I, T_I = -K_I * window integral of
 *      theta, with input derivatives), 60 s at h = 0.05 s;
 *   2. the FMU-state tests: get/set (restore and redo bit for bit), reuse of
 *      a state, serialise/deserialise into another instance, corrupted and
 *      truncated bytes, free;
 *   3. model exchange: states, derivatives, directional derivatives;
 *   4. reset and re-initialisation, terminate, instantiate/free cycles;
 *   5. bad input of every kind (NULL, NaN, wrong phase, wrong GUID).
 * Every allocation the FMU makes goes through this host's counting
 * allocator, so besides valgrind's own leak check the driver itself checks
 * that the FMU freed everything it allocated.  Exit status 0 only when every
 * check passed.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#include "driver_common.h"

#define GUID SLEIGH_GUID

static long live_blocks = 0;
static int errors_logged = 0;

/* ------------------------------------------------------------- callbacks */

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    char text[1024];
    va_list args;
    (void)env;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    if (status >= fmi2Discard) ++errors_logged;
    if (getenv("FMU_DRIVER_VERBOSE") != NULL)
        fprintf(stderr, "[%s] %d %s: %s\n", name, (int)status, category, text);
}

static void *counting_calloc(size_t n, size_t size)
{
    void *p = calloc(n, size);
    if (p != NULL) ++live_blocks;
    return p;
}

static void counting_free(void *p)
{
    if (p != NULL) --live_blocks;
    free(p);
}

static const fmi2CallbackFunctions CALLBACKS = {logger, counting_calloc, counting_free, NULL, NULL};

/* ------------------------------------------------------------- the API */

#define API(p, X) \
    X(p, Instantiate) \
    X(p, FreeInstance) \
    X(p, SetupExperiment) \
    X(p, EnterInitializationMode) \
    X(p, ExitInitializationMode) \
    X(p, Terminate) \
    X(p, Reset) \
    X(p, SetDebugLogging) \
    X(p, GetReal) \
    X(p, SetReal) \
    X(p, GetInteger) \
    X(p, SetString) \
    X(p, GetFMUstate) \
    X(p, SetFMUstate) \
    X(p, FreeFMUstate) \
    X(p, SerializedFMUstateSize) \
    X(p, SerializeFMUstate) \
    X(p, DeSerializeFMUstate) \
    X(p, GetDirectionalDerivative) \
    X(p, SetRealInputDerivatives) \
    X(p, GetRealOutputDerivatives) \
    X(p, DoStep) \
    X(p, CancelStep) \
    X(p, GetStatus) \
    X(p, GetRealStatus) \
    X(p, EnterEventMode) \
    X(p, NewDiscreteStates) \
    X(p, EnterContinuousTimeMode) \
    X(p, CompletedIntegratorStep) \
    X(p, SetTime) \
    X(p, SetContinuousStates) \
    X(p, GetDerivatives) \
    X(p, GetContinuousStates)
DRIVER_API(fmi2, API)

/* ------------------------------------------------------------- helpers */

static const fmi2ValueReference STATES[7] = {1, 2, 3, 4, 5, 6, 7};
static const fmi2ValueReference TAU = 0;

static fmi2Component instance(const char *name, fmi2Type type, double amplitude)
{
    const fmi2ValueReference vr = 25; /* forcing_amplitude */
    fmi2Component c = api.Instantiate(name, type, GUID, "", &CALLBACKS, fmi2False, fmi2False);
    CHECK(c != NULL);
    if (c == NULL) exit(3);
    CHECK(api.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK);
    CHECK(api.EnterInitializationMode(c) == fmi2OK);
    CHECK(api.SetReal(c, &vr, 1, &amplitude) == fmi2OK);
    CHECK(api.ExitInitializationMode(c) == fmi2OK);
    return c;
}

static void states(fmi2Component c, double x[7]) { CHECK(api.GetReal(c, STATES, 7, x) == fmi2OK); }

static void run(fmi2Component c, double t0, double t1, double h)
{
    int k, n = (int)lround((t1 - t0) / h);
    for (k = 0; k < n; ++k) CHECK(api.DoStep(c, t0 + k * h, h, fmi2True) == fmi2OK);
}

/* ------------------------------------------------------------- scenarios */

/* tau = A sin t + T_I, T_I = -K_I * int_{t-T}^{t} theta (trapezoid over a
 * ring buffer of one period), with the exact derivatives of the sinusoid. */
static void closed_loop(void)
{
    enum { WINDOW = 126 }; /* T / h = 2 pi / 0.05 */
    const double A = -1.1403253, KI = 0.003, h = 0.05;
    const fmi2ValueReference tau2[2] = {TAU, TAU};
    const fmi2Integer orders[2] = {1, 2};
    double theta_hist[WINDOW] = {0}, x[7], last;
    fmi2Component c = instance("closed_loop", fmi2CoSimulation, 0.0);
    int k;
    for (k = 0; k < 1200; ++k) {
        const double t = k * h;
        double integral = 0.0, tau, d[2];
        int i;
        states(c, x);
        theta_hist[k % WINDOW] = x[2];
        for (i = 0; i < WINDOW; ++i) integral += h * theta_hist[i];
        tau = A * sin(t) - KI * integral;
        d[0] = A * cos(t);
        d[1] = -A * sin(t);
        CHECK(api.SetReal(c, &TAU, 1, &tau) == fmi2OK);
        CHECK(api.SetRealInputDerivatives(c, tau2, 2, orders, d) == fmi2OK);
        CHECK(api.DoStep(c, t, h, fmi2True) == fmi2OK);
    }
    states(c, x);
    for (k = 0; k < 7; ++k) CHECK(isfinite(x[k]));
    CHECK(fabs(x[2]) < 1.0); /* the heading is held near 0 */
    CHECK(api.GetRealStatus(c, fmi2LastSuccessfulTime, &last) == fmi2OK);
    CHECK(fabs(last - 60.0) < 1e-9);
    {
        const fmi2ValueReference out[2] = {15, 16};
        const fmi2Integer one[2] = {1, 1};
        double v[2];
        CHECK(api.GetRealOutputDerivatives(c, out, 2, one, v) == fmi2OK);
    }
    CHECK(api.Terminate(c) == fmi2OK);
    api.FreeInstance(c);
}

static void fmu_state(void)
{
    fmi2Component a = instance("state_a", fmi2CoSimulation, 2.0);
    fmi2Component b = instance("state_b", fmi2CoSimulation, 0.5);
    fmi2FMUstate s = NULL, s2 = NULL, from_bytes = NULL, bogus = NULL;
    double first[7], again[7], other[7];
    size_t size = 0;
    unsigned char *bytes;
    run(a, 0.0, 10.0, 0.5);
    CHECK(api.GetFMUstate(a, &s) == fmi2OK);
    CHECK(api.GetFMUstate(a, &s) == fmi2OK); /* overwrite in place, no new block */
    run(a, 10.0, 20.0, 0.5);
    states(a, first);
    CHECK(api.SetFMUstate(a, s) == fmi2OK);
    run(a, 10.0, 20.0, 0.5);
    states(a, again);
    CHECK(same(first, again));

    CHECK(api.SerializedFMUstateSize(a, s, &size) == fmi2OK);
    CHECK(size > 0 && size < 4096);
    bytes = (unsigned char *)malloc(size);
    CHECK(api.SerializeFMUstate(a, s, (fmi2Byte *)bytes, size) == fmi2OK);
    CHECK(api.SerializeFMUstate(a, s, (fmi2Byte *)bytes, size - 1) == fmi2Error);
    CHECK(api.DeSerializeFMUstate(b, (const fmi2Byte *)bytes, size, &from_bytes) == fmi2OK);
    CHECK(api.SetFMUstate(b, from_bytes) == fmi2OK);
    run(b, 10.0, 20.0, 0.5);
    states(b, other);
    CHECK(same(first, other));
    /* Deserialise into an existing state: reused, not reallocated. */
    CHECK(api.GetFMUstate(b, &s2) == fmi2OK);
    CHECK(api.DeSerializeFMUstate(b, (const fmi2Byte *)bytes, size, &s2) == fmi2OK);
    /* Corrupted, truncated, oversized: refused, nothing allocated. */
    bytes[size / 2] ^= 0x10;
    CHECK(api.DeSerializeFMUstate(b, (const fmi2Byte *)bytes, size, &bogus) == fmi2Error);
    CHECK(bogus == NULL);
    CHECK(api.DeSerializeFMUstate(b, (const fmi2Byte *)bytes, size - 1, &bogus) == fmi2Error);
    CHECK(api.DeSerializeFMUstate(b, (const fmi2Byte *)bytes, 0, &bogus) == fmi2Error);
    CHECK(bogus == NULL);
    free(bytes);

    CHECK(api.FreeFMUstate(a, &s) == fmi2OK && s == NULL);
    CHECK(api.FreeFMUstate(a, &s) == fmi2OK); /* NULL state: nothing to do */
    CHECK(api.FreeFMUstate(b, &s2) == fmi2OK);
    CHECK(api.FreeFMUstate(b, &from_bytes) == fmi2OK);
    api.FreeInstance(a);
    api.FreeInstance(b);
}

static void model_exchange(void)
{
    fmi2Component c = instance("me", fmi2ModelExchange, 2.0);
    fmi2EventInfo info;
    fmi2Boolean enter, stop;
    double x[7] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7}, dx[7], y[7];
    const fmi2ValueReference unknowns[2] = {8, 9}, knowns[2] = {1, 2};
    const double seed[2] = {1.0, 0.5};
    double dv[2];
    fmi2FMUstate s = NULL;
    int k;
    CHECK(api.NewDiscreteStates(c, &info) == fmi2OK);
    CHECK(api.EnterContinuousTimeMode(c) == fmi2OK);
    for (k = 0; k < 100; ++k) {
        CHECK(api.SetTime(c, 0.01 * k) == fmi2OK);
        CHECK(api.SetContinuousStates(c, x, 7) == fmi2OK);
        CHECK(api.GetDerivatives(c, dx, 7) == fmi2OK);
        CHECK(api.GetDirectionalDerivative(c, unknowns, 2, knowns, 2, seed, dv) == fmi2OK);
        CHECK(api.CompletedIntegratorStep(c, fmi2True, &enter, &stop) == fmi2OK);
        x[0] += 0.01 * dx[0];
    }
    CHECK(api.GetContinuousStates(c, y, 7) == fmi2OK);
    CHECK(api.GetFMUstate(c, &s) == fmi2OK);
    CHECK(api.EnterEventMode(c) == fmi2OK);
    CHECK(api.SetFMUstate(c, s) == fmi2OK);
    CHECK(api.FreeFMUstate(c, &s) == fmi2OK);
    CHECK(api.Terminate(c) == fmi2OK);
    api.FreeInstance(c);
}

static void lifecycle(void)
{
    int k;
    fmi2Component c = instance("cycle", fmi2CoSimulation, 2.0);
    double before[7], after[7];
    run(c, 0.0, 5.0, 0.5);
    states(c, before);
    for (k = 0; k < 5; ++k) {
        const fmi2ValueReference vr = 25;
        const double amplitude = 2.0;
        CHECK(api.Reset(c) == fmi2OK);
        CHECK(api.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK);
        CHECK(api.EnterInitializationMode(c) == fmi2OK);
        CHECK(api.SetReal(c, &vr, 1, &amplitude) == fmi2OK);
        CHECK(api.ExitInitializationMode(c) == fmi2OK);
        run(c, 0.0, 5.0, 0.5);
        states(c, after);
        CHECK(same(before, after));
    }
    CHECK(api.Terminate(c) == fmi2OK);
    CHECK(api.Reset(c) == fmi2OK); /* reset after terminate */
    api.FreeInstance(c);
    /* A freed instance: refused without a read through it (memcheck would
     * report one); a second free does nothing. */
    CHECK(api.DoStep(c, 0.0, 0.5, fmi2True) == fmi2Error);
    CHECK(api.Reset(c) == fmi2Error);
    api.FreeInstance(c);
    for (k = 0; k < 20; ++k) { /* instantiate/free cycles, never initialised */
        fmi2Component d = api.Instantiate("short", fmi2CoSimulation, GUID, "", &CALLBACKS,
                                          fmi2False, fmi2True);
        CHECK(d != NULL);
        api.FreeInstance(d);
    }
    api.FreeInstance(NULL);
}

static void bad_input(void)
{
    fmi2Component c = instance("bad", fmi2CoSimulation, 2.0);
    const double nan = NAN, inf = INFINITY;
    const fmi2ValueReference bad_vr = 999, m = 20;
    const fmi2String unknown_category = "nope";
    double v[7], x[7], y[7];
    fmi2Integer i;
    fmi2Status status;
    states(c, x);
    errors_logged = 0;
    CHECK(api.SetReal(c, &TAU, 1, &nan) == fmi2Error);
    CHECK(api.SetReal(c, &TAU, 1, &inf) == fmi2Error);
    CHECK(api.SetReal(c, &m, 1, v) == fmi2Error);     /* fixed parameter after init */
    CHECK(api.SetReal(c, NULL, 1, v) == fmi2Error);
    CHECK(api.GetReal(c, &bad_vr, 1, v) == fmi2Error);
    CHECK(api.GetReal(c, STATES, 7, NULL) == fmi2Error);
    CHECK(api.GetInteger(c, &bad_vr, 1, &i) == fmi2Error);
    CHECK(api.SetString(c, &bad_vr, 1, &unknown_category) == fmi2Error);
    CHECK(api.DoStep(c, 0.0, -1.0, fmi2True) == fmi2Error);
    CHECK(api.DoStep(c, 0.0, nan, fmi2True) == fmi2Error);
    CHECK(api.DoStep(c, 3.0, 1.0, fmi2True) == fmi2Error);
    CHECK(api.CancelStep(c) == fmi2Error);
    CHECK(api.GetStatus(c, fmi2DoStepStatus, NULL) == fmi2Error);
    CHECK(api.GetStatus(c, fmi2DoStepStatus, &status) == fmi2OK && status == fmi2OK);
    CHECK(api.SetDebugLogging(c, fmi2True, 1, &unknown_category) == fmi2Error);
    CHECK(api.SetDebugLogging(c, fmi2True, 1, NULL) == fmi2Error);
    CHECK(api.EnterInitializationMode(c) == fmi2Error); /* wrong phase */
    CHECK(api.SetTime(c, 1.0) == fmi2Error);            /* model exchange only */
    CHECK(api.GetFMUstate(c, NULL) == fmi2Error);
    CHECK(api.SetFMUstate(c, NULL) == fmi2Error);
    CHECK(api.DeSerializeFMUstate(c, NULL, 10, NULL) == fmi2Error);
    CHECK(errors_logged == 20); /* one message per refused call */
    states(c, y);
    CHECK(same(x, y)); /* nothing changed */
    /* The integrator fails: a discard, then only what is allowed after it. */
    {
        const fmi2ValueReference omega = 2;
        const double huge = 1e150;
        fmi2Component d = api.Instantiate("discard", fmi2CoSimulation, GUID, "", &CALLBACKS,
                                          fmi2False, fmi2False);
        CHECK(api.SetupExperiment(d, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK);
        CHECK(api.EnterInitializationMode(d) == fmi2OK);
        CHECK(api.SetReal(d, &omega, 1, &huge) == fmi2OK);
        CHECK(api.ExitInitializationMode(d) == fmi2OK);
        CHECK(api.DoStep(d, 0.0, 1.0, fmi2True) == fmi2Discard);
        CHECK(api.GetStatus(d, fmi2DoStepStatus, &status) == fmi2OK && status == fmi2Discard);
        CHECK(api.DoStep(d, 0.0, 1.0, fmi2True) == fmi2Error);
        CHECK(api.Terminate(d) == fmi2OK);
        api.FreeInstance(d);
    }
    api.FreeInstance(c);
    /* Instantiation failures allocate nothing (or free it). */
    CHECK(api.Instantiate("x", fmi2CoSimulation, "{wrong}", "", &CALLBACKS, 0, 0) == NULL);
    CHECK(api.Instantiate("", fmi2CoSimulation, GUID, "", &CALLBACKS, 0, 0) == NULL);
    CHECK(api.Instantiate(NULL, fmi2CoSimulation, GUID, "", &CALLBACKS, 0, 0) == NULL);
    CHECK(api.Instantiate("x", (fmi2Type)7, GUID, "", &CALLBACKS, 0, 0) == NULL);
    CHECK(api.Instantiate("x", fmi2CoSimulation, GUID, "", NULL, 0, 0) == NULL);
}

int main(int argc, char **argv)
{
    void *lib = open_library(argc, argv, "FMI 2.0");
    load(lib);
    closed_loop();
    fmu_state();
    model_exchange();
    lifecycle();
    bad_input();
    CHECK(live_blocks == 0);
    dlclose(lib);
    if (failures) {
        fprintf(stderr, "fmu_driver: %d check(s) failed (FMU blocks still allocated: %ld)\n",
                failures, live_blocks);
        return 1;
    }
    printf("fmu_driver: all checks passed; every block the FMU allocated was freed\n");
    return 0;
}
