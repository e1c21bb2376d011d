/*
 * libFuzzer harness for the controller FMU, FMI 2.0 (./build.sh fuzz [seconds]).
 *
 * The input is a program: a sequence of FMI 2.0 calls with their arguments
 * (the byte code below).  Every exported function is reachable, with valid
 * or random value references, special reals (NaN, +-inf, +-DBL_MAX,
 * denormals, -0, huge), NULL pointers, calls in the wrong state,
 * terminate/reset/free and re-instantiation, two instances, FMU states
 * shared between them, and deserialisation of arbitrary bytes or of a real
 * serialised state with a few bytes changed.
 *
 * Findings: a crash or sanitizer report; a status other than fmi2OK,
 * fmi2Discard or fmi2Error; an fmi2Error or fmi2Discard without exactly one
 * logged message, or a message with an fmi2OK; a value that is not finite
 * returned with fmi2OK (an output, an input, the time or an output
 * derivative: the plant fuzzers' oracle); a call on a freed instance that is
 * not refused silently; a leak at the end of an input (the harness frees
 * what is left).
 *
 * Byte code (reading past the end yields zeros: every input is valid):
 *   op u8 % N_OPS; slot u8 % 3 (instance 0, 1, NULL); then the op's arguments.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#include "controller_variables.h"
#include "fuzz_reader.h"
#include "sleigh_host.h" /* sleigh_checksum, to reseal changed states */

#define GUID "{5d1c7f0e-2b8a-4c63-9f47-0a6e3b9d2c18}"
#define N_SLOTS 2
#define N_STATES 4

static size_t take_count(Reader *r) { return take_u8(r) % 8; }
static double take_real(Reader *r) { return take_real_with(r, 0.05); }

static const fmi2ValueReference VALID[] = {
    CVR_THETA, CVR_OMEGA, CVR_TAU, CVR_THETA_MEAN, CVR_HEADING_TORQUE, CVR_THETA_REFERENCE,
    CVR_FEEDFORWARD_TORQUE, CVR_FORCING_AMPLITUDE, CVR_FORCING_FREQUENCY, CVR_FORCING_PHASE,
    CVR_LAW, CVR_KI, CVR_KP, CVR_KD, CVR_TORQUE_LIMIT, CVR_TURN_TIME, CVR_HEADING_BEFORE,
    CVR_HEADING_AFTER, CVR_COMMUNICATION_STEP, CVR_TIME,
    /* the noise, the speed loop, the reference schedule (its first and last elements and
     * one past each array) */
    CVR_NOISE_TORQUE, CVR_X, CVR_Y, CVR_AMPLITUDE, CVR_TORQUE_NOISE, CVR_SEED, CVR_SPEED_GAIN,
    CVR_SPEED_START, CVR_TARGET_VNET, CVR_SCHEDULE_COUNT, CVR_SCHEDULE_TIME_FIRST,
    CVR_SCHEDULE_TIME_FIRST + 1, CVR_SCHEDULE_TIME_FIRST + CONTROLLER_SCHEDULE_MAX - 1,
    CVR_SCHEDULE_TIME_FIRST + CONTROLLER_SCHEDULE_MAX, CVR_SCHEDULE_HEADING_FIRST,
    CVR_SCHEDULE_HEADING_FIRST + 1, CVR_SCHEDULE_HEADING_FIRST + CONTROLLER_SCHEDULE_MAX - 1,
    CVR_SCHEDULE_HEADING_FIRST + CONTROLLER_SCHEDULE_MAX,
    /* the waypoints (the count, the first and last elements and one past each array) */
    CVR_U, CVR_X_MEAN, CVR_Y_MEAN, CVR_WAYPOINTS_REACHED, CVR_WAYPOINT_COUNT,
    CVR_ACCEPTANCE_RADIUS, CVR_WHEEL_OFFSET, CVR_WAYPOINT_X_FIRST,
    CVR_WAYPOINT_X_FIRST + CONTROLLER_WAYPOINT_MAX - 1, CVR_WAYPOINT_X_FIRST + CONTROLLER_WAYPOINT_MAX,
    CVR_WAYPOINT_Y_FIRST, CVR_WAYPOINT_Y_FIRST + CONTROLLER_WAYPOINT_MAX - 1,
    CVR_WAYPOINT_Y_FIRST + CONTROLLER_WAYPOINT_MAX};
#define N_VALID (sizeof VALID / sizeof VALID[0])

static fmi2ValueReference take_vr(Reader *r)
{
    const uint8_t s = take_u8(r);
    if (s < 200) return VALID[s % N_VALID];
    return (fmi2ValueReference)take_u64(r);
}

/* ------------------------------------------------------------- the host */

static int g_errors, g_messages;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    volatile size_t n = strlen(name) + strlen(category) + strlen(message);
    (void)env;
    (void)n;
    if (status > fmi2Error) abort();
    ++g_messages;
    if (status >= fmi2Discard) ++g_errors;
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

/* Every call: a status in OK..Error; an error with exactly one message; OK
 * with no error message (a NULL instance logs nothing). */
static void checked(fmi2Component c, fmi2Status s)
{
    if (s != fmi2OK && s != fmi2Discard && s != fmi2Error) abort();
    if (c != NULL && s != fmi2OK && g_errors != 1) abort();
    if (s == fmi2OK && g_errors != 0) abort();
}

/* Every Real but the parameters (torque_limit may be INF) is finite when returned with OK. */
static int must_be_finite(fmi2ValueReference vr)
{
    return vr == CVR_THETA || vr == CVR_OMEGA || vr == CVR_X || vr == CVR_Y ||
           (vr >= CVR_TAU && vr <= CVR_NOISE_TORQUE) || vr == CVR_AMPLITUDE || vr == CVR_TIME;
}

static void check_finite(fmi2Status s, const fmi2ValueReference vr[], size_t n, const double x[],
                         int derivatives)
{
    size_t k;
    if (s != fmi2OK || x == NULL) return;
    for (k = 0; k < n; ++k)
        if ((derivatives || must_be_finite(vr[k])) && !isfinite(x[k])) {
            fprintf(stderr, "%s of value reference %u = %g returned with fmi2OK\n",
                    derivatives ? "derivative" : "value", (unsigned)vr[k], x[k]);
            abort();
        }
}

/* A freed instance (not reused by a live one): refused, nothing logged and,
 * under AddressSanitizer, nothing read through it; freeing it again too. */
static void check_freed(fmi2Component freed)
{
    const fmi2ValueReference vr = CVR_TAU;
    double value;
    g_errors = g_messages = 0;
    if (fmi2DoStep(freed, 0.0, 0.05, fmi2True) != fmi2Error ||
        fmi2GetReal(freed, &vr, 1, &value) != fmi2Error || g_messages != 0) {
        fprintf(stderr, "a call on a freed instance was not refused silently\n");
        abort();
    }
    fmi2FreeInstance(freed);
}
#define CALL(c, expr) do { g_errors = 0; g_messages = 0; checked((c), (expr)); } while (0)

typedef struct {
    fmi2Component slot[N_SLOTS];
    fmi2FMUstate states[N_SLOTS][N_STATES];
    unsigned char *serialized;
    size_t serialized_size;
    double time[N_SLOTS]; /* each instance's time as the harness believes it */
} Host;

static void free_slot(Host *host, int i)
{
    fmi2Component freed = host->slot[i];
    int k;
    if (freed == NULL) return;
    for (k = 0; k < N_STATES; ++k)
        if (host->states[i][k] != NULL) fmi2FreeFMUstate(freed, &host->states[i][k]);
    fmi2FreeInstance(freed);
    host->slot[i] = NULL;
    memset(host->states[i], 0, sizeof host->states[i]);
    if (freed != host->slot[1 - i]) check_freed(freed);
}

enum { OP_INSTANTIATE, OP_FREE, OP_SETUP, OP_ENTER_INIT, OP_EXIT_INIT, OP_TERMINATE, OP_RESET,
       OP_SET_REAL, OP_GET_REAL, OP_SET_INTEGER, OP_GET_INTEGER, OP_OUTPUT_DERIVATIVES,
       OP_INPUT_DERIVATIVES, OP_DO_STEP, OP_DO_STEPS, OP_STATE, OP_DESERIALIZE, OP_OTHER, N_OPS };

static void op_state(Host *host, Reader *r, int i)
{
    fmi2Component c = host->slot[i];
    fmi2FMUstate *s = &host->states[take_bool(r) ? 1 - i : i][take_u8(r) % N_STATES];
    size_t size = 0;
    if (c == NULL) return;
    switch (take_u8(r) % 5) {
    case 0:
        if (s == &host->states[i][0] || s == &host->states[i][1] || s == &host->states[i][2] ||
            s == &host->states[i][3])
            CALL(c, fmi2GetFMUstate(c, s));
        break;
    case 1: CALL(c, fmi2SetFMUstate(c, *s)); break;
    case 2:
        if (*s != NULL && fmi2FreeFMUstate(c, s) == fmi2OK) *s = NULL;
        break;
    case 3:
        if (fmi2SerializedFMUstateSize(c, *s, &size) == fmi2OK && size < (1u << 24)) {
            unsigned char *bytes = malloc(size ? size : 1);
            if (bytes != NULL && fmi2SerializeFMUstate(c, *s, (fmi2Byte *)bytes, size) == fmi2OK) {
                free(host->serialized);
                host->serialized = bytes;
                host->serialized_size = size;
            } else {
                free(bytes);
            }
        }
        break;
    default: CALL(c, fmi2SerializedFMUstateSize(c, *s, take_bool(r) ? NULL : &size)); break;
    }
}

static void op_deserialize(Host *host, Reader *r, int i)
{
    fmi2Component c = host->slot[i];
    fmi2FMUstate *s = &host->states[i][take_u8(r) % N_STATES];
    unsigned char buffer[512];
    size_t n, k;
    if (c == NULL) return;
    if (take_bool(r) && host->serialized != NULL) {
        unsigned char *copy = malloc(host->serialized_size);
        if (copy == NULL) return;
        memcpy(copy, host->serialized, host->serialized_size);
        for (k = take_count(r); k > 0; --k)
            copy[(size_t)take_u64(r) % host->serialized_size] ^= take_u8(r);
        n = host->serialized_size - (take_bool(r) ? take_u8(r) % (host->serialized_size + 1) : 0);
        if (take_bool(r) && n >= 8) { /* resealed: the checks behind the checksum */
            const uint64_t checksum = sleigh_checksum(copy, n - 8);
            for (k = 0; k < 8; ++k) copy[n - 8 + k] = (unsigned char)(checksum >> (8 * k));
        }
        CALL(c, fmi2DeSerializeFMUstate(c, (const fmi2Byte *)copy, n, s));
        free(copy);
    } else {
        n = take_u8(r) * 2u;
        if (n > sizeof buffer) n = sizeof buffer;
        for (k = 0; k < n; ++k) buffer[k] = take_u8(r);
        CALL(c, fmi2DeSerializeFMUstate(c, (const fmi2Byte *)buffer, n, s));
    }
}

static void op_other(Reader *r, fmi2Component c)
{
    fmi2ValueReference vr[8];
    fmi2Boolean b[8] = {0};
    fmi2String str[8] = {0};
    fmi2Real x[8] = {0};
    fmi2Integer order[8] = {0};
    fmi2Status st;
    const fmi2String categories[2] = {"logCalls", "logWrong"};
    size_t n = take_count(r), k;
    for (k = 0; k < n; ++k) vr[k] = take_vr(r);
    switch (take_u8(r) % 9) {
    case 0: CALL(c, fmi2GetBoolean(c, vr, n, b)); break;
    case 1: CALL(c, fmi2SetBoolean(c, vr, n, b)); break;
    case 2: CALL(c, fmi2GetString(c, vr, n, str)); break;
    case 3: CALL(c, fmi2SetString(c, vr, n, str)); break;
    case 4: CALL(c, fmi2GetDirectionalDerivative(c, vr, n, vr, n, x, x)); break;
    case 5: CALL(c, fmi2SetDebugLogging(c, take_bool(r), take_u8(r) % 3, categories)); break;
    case 6: CALL(c, fmi2CancelStep(c)); break;
    case 7: CALL(c, fmi2GetStatus(c, fmi2DoStepStatus, take_bool(r) ? NULL : &st)); break;
    default: (void)order; CALL(c, fmi2GetRealStatus(c, fmi2LastSuccessfulTime, x)); break;
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    Reader reader = {data, size, 0}, *r = &reader;
    Host host;
    int i, steps = 0;
    memset(&host, 0, sizeof host);
    while (r->pos < r->size) {
        const int op = take_u8(r) % N_OPS, which = take_u8(r) % 3, i0 = which < 2 ? which : 0;
        fmi2Component c = which < 2 ? host.slot[which] : NULL;
        fmi2ValueReference vr[8];
        fmi2Real x[8];
        fmi2Integer iv[8];
        size_t n, k;
        switch (op) {
        case OP_INSTANTIATE:
            if (which < 2 && host.slot[which] == NULL) {
                g_errors = 0;
                host.slot[which] = fmi2Instantiate(take_bool(r) ? "" : "fuzz",
                                                   take_bool(r) ? fmi2ModelExchange : fmi2CoSimulation,
                                                   take_bool(r) ? "{bad}" : GUID, "", &CALLBACKS,
                                                   fmi2False, take_bool(r));
                if (host.slot[which] == NULL && g_errors != 1) abort();
                host.time[which] = 0.0;
            }
            break;
        case OP_FREE:
            if (which < 2) free_slot(&host, which);
            break;
        case OP_SETUP: {
            const double start = take_bool(r) ? 0.0 : take_real(r), stop = take_real(r);
            const int tolerance_defined = take_bool(r);
            const double tolerance = take_real(r);
            fmi2Status st;
            g_errors = 0;
            st = fmi2SetupExperiment(c, tolerance_defined, tolerance, start, take_bool(r), stop);
            checked(c, st);
            if (st == fmi2OK) host.time[i0] = start;
            break;
        }
        case OP_ENTER_INIT: CALL(c, fmi2EnterInitializationMode(c)); break;
        case OP_EXIT_INIT: CALL(c, fmi2ExitInitializationMode(c)); break;
        case OP_TERMINATE: CALL(c, fmi2Terminate(c)); break;
        case OP_RESET:
            CALL(c, fmi2Reset(c));
            if (which < 2) host.time[i0] = 0.0;
            break;
        case OP_SET_REAL:
            n = take_count(r);
            for (k = 0; k < n; ++k) { vr[k] = take_vr(r); x[k] = take_real(r); }
            CALL(c, fmi2SetReal(c, take_bool(r) && n ? NULL : vr, n, x));
            break;
        case OP_GET_REAL: {
            double *out;
            fmi2Status st;
            n = take_count(r);
            for (k = 0; k < n; ++k) vr[k] = take_vr(r);
            out = take_bool(r) && n ? NULL : x;
            g_errors = 0;
            st = fmi2GetReal(c, vr, n, out);
            checked(c, st);
            check_finite(st, vr, n, out, 0);
            break;
        }
        case OP_SET_INTEGER:
            n = take_count(r);
            for (k = 0; k < n; ++k) { vr[k] = take_bool(r) ? CVR_LAW : take_vr(r); iv[k] = (fmi2Integer)take_u64(r) % 5 - 1; }
            CALL(c, fmi2SetInteger(c, vr, n, iv));
            break;
        case OP_GET_INTEGER:
            n = take_count(r);
            for (k = 0; k < n; ++k) vr[k] = take_bool(r) ? CVR_LAW : take_vr(r);
            CALL(c, fmi2GetInteger(c, vr, n, iv));
            break;
        case OP_OUTPUT_DERIVATIVES:
        case OP_INPUT_DERIVATIVES:
            n = take_count(r);
            for (k = 0; k < n; ++k) { vr[k] = take_bool(r) ? CVR_TAU : take_vr(r); iv[k] = take_u8(r) % 4; x[k] = take_real(r); }
            if (op == OP_OUTPUT_DERIVATIVES) {
                fmi2Status st;
                g_errors = 0;
                st = fmi2GetRealOutputDerivatives(c, vr, n, take_bool(r) && n ? NULL : iv, x);
                checked(c, st);
                check_finite(st, vr, n, x, 1);
            } else
                CALL(c, fmi2SetRealInputDerivatives(c, vr, n, iv, x));
            break;
        case OP_DO_STEP: {
            const double t = take_bool(r) ? take_real(r) : host.time[i0], h = take_real(r);
            fmi2Status st;
            g_errors = 0;
            st = fmi2DoStep(c, t, h, take_bool(r));
            checked(c, st);
            if (st == fmi2OK) host.time[i0] = t + h;
            break;
        }
        case OP_DO_STEPS: /* a run of steps with inputs, while they succeed */
            if (c != NULL) {
                const double h = take_bool(r) ? 0.05 : fabs(take_real(r));
                double t = host.time[i0];
                const fmi2ValueReference in[2] = {CVR_THETA, CVR_OMEGA};
                for (k = take_u8(r) * 4u; k > 0 && steps < 20000; --k, ++steps) {
                    double v[2];
                    v[0] = sin(t) + 0.01 * t;
                    v[1] = cos(t) + 0.01;
                    if (fmi2SetReal(c, in, 2, v) != fmi2OK) break;
                    {
                        const fmi2ValueReference out[2] = {CVR_TAU, CVR_THETA_MEAN};
                        double y[2];
                        check_finite(fmi2GetReal(c, out, 2, y), out, 2, y, 0);
                    }
                    if (fmi2DoStep(c, t, h, fmi2True) != fmi2OK) break;
                    t += h;
                    host.time[i0] = t;
                }
            }
            break;
        case OP_STATE:
            if (which < 2) op_state(&host, r, i0);
            break;
        case OP_DESERIALIZE:
            if (which < 2) op_deserialize(&host, r, i0);
            break;
        default: op_other(r, c); break;
        }
    }
    for (i = 0; i < N_SLOTS; ++i) free_slot(&host, i);
    free(host.serialized);
    return 0;
}
