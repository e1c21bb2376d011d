/* A C host for valgrind (./build.sh valgrind): loads the controller's FMI 2.0 library
 * (or, built with -DCONTROLLER_FMI3, its FMI 3.0 library), runs the turn's law over a
 * synthetic heading for 20 000 steps (the window's ring buffer grows, drops old samples and
 * re-anchors), then after a reset the same with waypoints (the windows of x and y too; a
 * count and an element out of range refused), saves, serialises, deserialises and restores FMU states, resets, refuses
 * bad input, and frees everything.  Exit 0 when every call returned what it should.
 *
 * usage: controller_driver LIBRARY
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef CONTROLLER_FMI3
#include "fmi3Functions.h"
#else
#include "fmi2Functions.h"
#endif

#define TOKEN "{5d1c7f0e-2b8a-4c63-9f47-0a6e3b9d2c18}"
#define STEPS 20000
#define H 0.05

static int failures;
static void *library;

static void *symbol(const char *name)
{
    void *address = dlsym(library, name);
    if (address == NULL) {
        fprintf(stderr, "controller_driver: no %s\n", name);
        exit(2);
    }
    return address;
}
/* POSIX guarantees the object-to-function pointer conversion of dlsym. */
#define LOAD(type, name) type *name; do { void *a = symbol(#name); memcpy(&name, &a, sizeof a); } while (0)

static void check(int ok, const char *what)
{
    if (!ok) {
        fprintf(stderr, "controller_driver: %s failed\n", what);
        ++failures;
    }
}

/* theta, omega, x, y, u */
static void signal_at(double t, double v[5])
{
    v[0] = 0.4 * sin(1.3 * t) + 0.02 * t;
    v[1] = 0.52 * cos(1.3 * t) + 0.02;
    v[2] = 0.2 * t + 0.1 * sin(t);
    v[3] = 2.0 * sin(0.003 * t);
    v[4] = 0.2 + 0.05 * sin(1.7 * t);
}

/* The second round's waypoints: law 2, 3 waypoints on the path (the last far away). */
static const unsigned LAW_VR = 13, COUNT_VR = 28, REACHED_VR = 35, WAYPOINT_X1 = 300,
                      WAYPOINT_Y1 = 400;
#ifdef CONTROLLER_FMI3
static const unsigned ARRAY_VRS3[2] = {42, 43};
#endif
static const double WAYPOINTS_X[3] = {20.0, 60.0, 1e4}, WAYPOINTS_Y[3] = {0.6, 1.55, 0.0};

#ifdef CONTROLLER_FMI3
static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message)
{
    (void)env; (void)status; (void)category; (void)message;
}
#else
static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)env; (void)name; (void)status; (void)category; (void)message;
}
#endif

int main(int argc, char **argv)
{
    const unsigned in_vr[5] = {0, 1, 8, 9, 31}, out_vr[3] = {2, 3, 4}, tau2[2] = {2, 2}, amp_vr = 10;
    const int orders[2] = {1, 2};
    double v[5], out[3], der[2], t = 0.0, saved_out[3], amplitude = -1.1403, nan = NAN;
    int k, round, reached = 0, law = 2, count = 3, too_many = 65;
    unsigned vr_beyond = WAYPOINT_X1 + 64;
    const double one = 1.0;
    unsigned char *bytes;
    size_t size = 0;
    if (argc != 2) return 2;
    library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) {
        fprintf(stderr, "%s\n", dlerror());
        return 2;
    }
#ifdef CONTROLLER_FMI3
    LOAD(fmi3InstantiateCoSimulationTYPE, fmi3InstantiateCoSimulation);
    LOAD(fmi3FreeInstanceTYPE, fmi3FreeInstance);
    LOAD(fmi3EnterInitializationModeTYPE, fmi3EnterInitializationMode);
    LOAD(fmi3ExitInitializationModeTYPE, fmi3ExitInitializationMode);
    LOAD(fmi3ResetTYPE, fmi3Reset);
    LOAD(fmi3SetFloat64TYPE, fmi3SetFloat64);
    LOAD(fmi3GetFloat64TYPE, fmi3GetFloat64);
    LOAD(fmi3SetInt32TYPE, fmi3SetInt32);
    LOAD(fmi3GetInt32TYPE, fmi3GetInt32);
    LOAD(fmi3GetOutputDerivativesTYPE, fmi3GetOutputDerivatives);
    LOAD(fmi3DoStepTYPE, fmi3DoStep);
    LOAD(fmi3GetFMUStateTYPE, fmi3GetFMUState);
    LOAD(fmi3SetFMUStateTYPE, fmi3SetFMUState);
    LOAD(fmi3FreeFMUStateTYPE, fmi3FreeFMUState);
    LOAD(fmi3SerializedFMUStateSizeTYPE, fmi3SerializedFMUStateSize);
    LOAD(fmi3SerializeFMUStateTYPE, fmi3SerializeFMUState);
    LOAD(fmi3DeserializeFMUStateTYPE, fmi3DeserializeFMUState);
    fmi3Instance c = fmi3InstantiateCoSimulation("driver", TOKEN, "", fmi3False, fmi3False,
                                                 fmi3False, fmi3False, NULL, 0, NULL, logger, NULL);
    fmi3FMUState state = NULL, copy = NULL, kept = NULL;
    fmi3Boolean event, terminate, early;
    double last;
#define BEGIN() (fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3True, 2000.0) == fmi3OK && \
                 fmi3SetFloat64(c, &amp_vr, 1, &amplitude, 1) == fmi3OK)
#define END() (fmi3ExitInitializationMode(c) == fmi3OK)
#define SET_INT(vr, x) fmi3SetInt32(c, &(vr), 1, x, 1)
#define GET_INT(vr, x) fmi3GetInt32(c, &(vr), 1, x, 1)
/* FMI 3.0: the arrays' own references (42, 43), 64 values each */
#define SET_ARRAYS(xs, ys, values) ((void)(xs), (void)(ys), fmi3SetFloat64(c, ARRAY_VRS3, 2, values, 128))
#define SET_REALS(vr, n, x) fmi3SetFloat64(c, vr, n, x, n)
#define SET_IN(x) fmi3SetFloat64(c, in_vr, 5, x, 5)
#define GET_OUT(x) fmi3GetFloat64(c, out_vr, 3, x, 3)
#define GET_DER(x) fmi3GetOutputDerivatives(c, tau2, 2, orders, x, 2)
#define STEP(t) fmi3DoStep(c, t, H, fmi3True, &event, &terminate, &early, &last)
#define GET_STATE(s) fmi3GetFMUState(c, s)
#define SET_STATE(s) fmi3SetFMUState(c, s)
#define FREE_STATE(s) fmi3FreeFMUState(c, s)
#define STATE_SIZE(s, n) fmi3SerializedFMUStateSize(c, s, n)
#define SERIALIZE(s, b, n) fmi3SerializeFMUState(c, s, b, n)
#define DESERIALIZE(b, n, s) fmi3DeserializeFMUState(c, b, n, s)
#define RESET() fmi3Reset(c)
#define FREE() fmi3FreeInstance(c)
#define OK fmi3OK
#define ERR fmi3Error
#else
    LOAD(fmi2InstantiateTYPE, fmi2Instantiate);
    LOAD(fmi2FreeInstanceTYPE, fmi2FreeInstance);
    LOAD(fmi2SetupExperimentTYPE, fmi2SetupExperiment);
    LOAD(fmi2EnterInitializationModeTYPE, fmi2EnterInitializationMode);
    LOAD(fmi2ExitInitializationModeTYPE, fmi2ExitInitializationMode);
    LOAD(fmi2ResetTYPE, fmi2Reset);
    LOAD(fmi2SetRealTYPE, fmi2SetReal);
    LOAD(fmi2GetRealTYPE, fmi2GetReal);
    LOAD(fmi2SetIntegerTYPE, fmi2SetInteger);
    LOAD(fmi2GetIntegerTYPE, fmi2GetInteger);
    LOAD(fmi2GetRealOutputDerivativesTYPE, fmi2GetRealOutputDerivatives);
    LOAD(fmi2DoStepTYPE, fmi2DoStep);
    LOAD(fmi2GetFMUstateTYPE, fmi2GetFMUstate);
    LOAD(fmi2SetFMUstateTYPE, fmi2SetFMUstate);
    LOAD(fmi2FreeFMUstateTYPE, fmi2FreeFMUstate);
    LOAD(fmi2SerializedFMUstateSizeTYPE, fmi2SerializedFMUstateSize);
    LOAD(fmi2SerializeFMUstateTYPE, fmi2SerializeFMUstate);
    LOAD(fmi2DeSerializeFMUstateTYPE, fmi2DeSerializeFMUstate);
    const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("driver", fmi2CoSimulation, TOKEN, "", &callbacks,
                                      fmi2False, fmi2False);
    fmi2FMUstate state = NULL, copy = NULL, kept = NULL;
#define BEGIN() (fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, 2000.0) == fmi2OK && \
                 fmi2EnterInitializationMode(c) == fmi2OK && \
                 fmi2SetReal(c, &amp_vr, 1, &amplitude) == fmi2OK)
#define END() (fmi2ExitInitializationMode(c) == fmi2OK)
#define SET_INT(vr, x) fmi2SetInteger(c, &(vr), 1, x)
#define GET_INT(vr, x) fmi2GetInteger(c, &(vr), 1, x)
/* FMI 2.0: the elements waypoint_x[1] .. [64], waypoint_y[1] .. [64] */
#define SET_ARRAYS(xs, ys, values) fmi2SetReal(c, xs, 128, values)
#define SET_REALS(vr, n, x) fmi2SetReal(c, vr, n, x)
#define SET_IN(x) fmi2SetReal(c, in_vr, 5, x)
#define GET_OUT(x) fmi2GetReal(c, out_vr, 3, x)
#define GET_DER(x) fmi2GetRealOutputDerivatives(c, tau2, 2, orders, x)
#define STEP(t) fmi2DoStep(c, t, H, fmi2True)
#define GET_STATE(s) fmi2GetFMUstate(c, s)
#define SET_STATE(s) fmi2SetFMUstate(c, s)
#define FREE_STATE(s) fmi2FreeFMUstate(c, s)
#define STATE_SIZE(s, n) fmi2SerializedFMUstateSize(c, s, n)
#define SERIALIZE(s, b, n) fmi2SerializeFMUstate(c, s, (fmi2Byte *)b, n)
#define DESERIALIZE(b, n, s) fmi2DeSerializeFMUstate(c, (const fmi2Byte *)b, n, s)
#define RESET() fmi2Reset(c)
#define FREE() fmi2FreeInstance(c)
#define OK fmi2OK
#define ERR fmi2Error
#endif
    if (c == NULL) return 2;
    for (round = 0; round < 2; ++round) {  /* the second round after a reset */
        check(BEGIN(), "initialisation");
        if (round == 1) {
            unsigned elements[128];
            double values[128] = {0.0};
            for (k = 0; k < 64; ++k) {
                elements[k] = WAYPOINT_X1 + (unsigned)k;
                elements[64 + k] = WAYPOINT_Y1 + (unsigned)k;
            }
            for (k = 0; k < 3; ++k) {
                values[k] = WAYPOINTS_X[k];
                values[64 + k] = WAYPOINTS_Y[k];
            }
            check(SET_INT(COUNT_VR, &too_many) == ERR, "refuse waypoint_count 65");
            check(SET_REALS(&vr_beyond, 1, &one) == ERR, "refuse waypoint_x[65]");
            check(SET_INT(LAW_VR, &law) == OK && SET_INT(COUNT_VR, &count) == OK &&
                  SET_ARRAYS(elements, elements + 64, values) == OK,
                  "waypoints");
        }
        check(END(), "end of initialisation");
        t = 0.0;
        for (k = 0; k < STEPS; ++k) {
            signal_at(t, v);
            check(SET_IN(v) == OK, "set inputs");
            check(GET_OUT(out) == OK && GET_DER(der) == OK, "outputs");
            if (k == STEPS / 2) {
                check(GET_STATE(&state) == OK, "get state");
                check(GET_STATE(&kept) == OK, "second state");
                memcpy(saved_out, out, sizeof out);
            }
            check(STEP(t) == OK, "step");
            t += H;
        }
        check(GET_INT(REACHED_VR, &reached) == OK && reached == (round == 1 ? 2 : 0),
              "waypoints reached");
        check(STATE_SIZE(state, &size) == OK, "state size");
        bytes = malloc(size);
        check(bytes != NULL && SERIALIZE(state, bytes, size) == OK, "serialise");
        check(DESERIALIZE(bytes, size, &copy) == OK, "deserialise");
        bytes[0] ^= 0xFF;
        check(DESERIALIZE(bytes, size, &copy) == ERR, "refuse a corrupted state");
        check(DESERIALIZE(bytes, 7, &copy) == ERR, "refuse a short state");
        free(bytes);
        check(SET_STATE(copy) == OK, "set state");
        check(GET_OUT(out) == OK && memcmp(out, saved_out, sizeof out) == 0, "restored outputs");
        check(SET_IN(&nan) == ERR, "refuse NaN");
        check(FREE_STATE(&state) == OK && FREE_STATE(&copy) == OK, "free states");
        /* kept: overwritten in place by the next round's fmiGetFMUState, then freed */
        if (round == 1) check(FREE_STATE(&kept) == OK, "free the kept state");
        check(RESET() == OK, "reset");
    }
    FREE();
    /* A freed instance: refused without a read through it (memcheck would
     * report one), and a second free does nothing. */
    check(STEP(0.0) == ERR && SET_IN(v) == ERR && RESET() == ERR, "refuse a freed instance");
    FREE();
    dlclose(library);
    if (failures) return 1;
    printf("controller_driver: OK\n");
    return 0;
}
