/*
 * libFuzzer harness for the FMI 3.0 FMU (./build.sh fuzz [seconds]), beside
 * fmi2_fuzzer.c.  The input is a program: a sequence of FMI 3.0 calls with
 * their arguments (the byte code of fuzz_input.h).  Every fmi3 function is
 * reachable: model exchange, co-simulation and (refused) scheduled
 * execution instances, the time variable, special reals, NULL pointers,
 * nValues that do not match, calls in the wrong state, terminate, reset,
 * free and re-instantiation, two instances, FMU states handed to the wrong
 * instance, after their free or not states at all, deserialisation of
 * arbitrary or slightly changed bytes, and every unsupported function.
 *
 * Findings (abort): a status outside fmi3OK..fmi3Error, a refused call
 * without exactly one error message (or an accepted one with any), a
 * non-finite state returned with fmi3OK, and an fmi3Discard from fmi3DoStep
 * that changed the FMU ("the same state as before the call").  The harness
 * owns its buffers, each exactly the size it tells the FMU, and frees all
 * it holds at the end of an input, so the sanitizers see overruns and leaks.
 */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#include "fuzz_states.h"

#define N_SLOTS 2
#define MAX_DO_STEPS 4
#define TIME_VR 1000u

static int g_error_messages;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message)
{
    volatile size_t n = strlen(category) + strlen(message);
    (void)env;
    (void)n;
    if ((int)status < 0 || status > fmi3Error) abort();
    if (status >= fmi3Discard) ++g_error_messages;
    if (strstr(message, "bad integrator argument") != NULL) abort();
}

typedef struct {
    fmi3Instance slot[N_SLOTS];
    int has_logger[N_SLOTS];
    StateBook book;
    int do_steps;
} Host;

static const Host *g_host;

static int slot_of(const Host *h, fmi3Instance c)
{
    int k;
    for (k = 0; k < N_SLOTS; ++k)
        if (c != NULL && h->slot[k] == c) return k;
    return -1;
}

static fmi3Status check_call(fmi3Instance c, fmi3Status s)
{
    const int k = slot_of(g_host, c);
    if ((int)s < (int)fmi3OK || (int)s > (int)fmi3Error) {
        fprintf(stderr, "unexpected status %d\n", (int)s);
        abort();
    }
    if (k < 0 || !g_host->has_logger[k]) return s;
    if ((s >= fmi3Discard) != (g_error_messages > 0) || g_error_messages > 1) {
        fprintf(stderr, "status %d with %d error messages\n", (int)s, g_error_messages);
        abort();
    }
    return s;
}
#define CALL(c, expr) check_call((c), (g_error_messages = 0, (expr)))

static void *array(size_t n, size_t element, int null)
{
    if (null) return NULL;
    return calloc(n == 0 ? 1 : n, element);
}

static fmi3Instance pick(Host *h, Reader *r)
{
    const unsigned k = take_u8(r) % 3;
    return k < N_SLOTS ? h->slot[k] : NULL;
}

static fmi3ValueReference take_vr3(Reader *r)
{
    return (take_u8(r) & 0x1F) == 0x1F ? TIME_VR : take_vr(r);
}

/* ------------------------------------------------------- FMU-state books */

/* Free every state through its owner: that must always work. */
static void free_states(Host *h)
{
    int k;
    for (k = 0; k < N_STATES; ++k)
        if (h->book.state[k] != NULL &&
            (fmi3FreeFMUState(h->slot[h->book.owner[k]], &h->book.state[k]) != fmi3OK ||
             h->book.state[k] != NULL)) {
            fprintf(stderr, "a live state was not freed by its instance\n");
            abort();
        }
}

static void own(Host *h, fmi3FMUState *s, fmi3Instance c, int status)
{
    book_own(&h->book, s, slot_of(h, c), status == fmi3OK);
}

/* A freed instance (not reused by a live one): refused, nothing logged and,
 * under AddressSanitizer, nothing read through it; freeing it again too. */
static void check_freed(const Host *h, fmi3Instance freed)
{
    const fmi3ValueReference vr = 1;
    double value, last;
    fmi3Boolean flags[3];
    int k;
    for (k = 0; k < N_SLOTS; ++k)
        if (h->slot[k] == freed) return;
    g_error_messages = 0;
    if (fmi3DoStep(freed, 0.0, 0.1, fmi3True, &flags[0], &flags[1], &flags[2], &last) != fmi3Error ||
        fmi3GetFloat64(freed, &vr, 1, &value, 1) != fmi3Error || g_error_messages != 0) {
        fprintf(stderr, "a call on a freed instance was not refused silently\n");
        abort();
    }
    fmi3FreeInstance(freed);
}

static void free_instance(Host *h, int slot)
{
    fmi3Instance freed = h->slot[slot];
    book_forget(&h->book, slot);
    fmi3FreeInstance(freed);
    h->slot[slot] = NULL;
    if (freed != NULL) check_freed(h, freed);
}

/* ------------------------------------------------------------------ ops */

static void op_instantiate(Host *h, Reader *r)
{
    const unsigned k = take_u8(r) % 3;
    const uint8_t how = take_u8(r), extra = take_u8(r);
    const char *name = (how & 0x06) == 0x02 ? "" : (how & 0x06) == 0x04 ? NULL : "fuzz3";
    const char *token = (how & 0x18) == 0x08 ? "{wrong}" : (how & 0x18) == 0x10 ? NULL : SLEIGH_GUID;
    const int with_logger = (how & 0x20) == 0;
    const fmi3LogMessageCallback log = with_logger ? logger : NULL;
    const bool visible = take_bool(r), logging_on = take_bool(r);
    const fmi3ValueReference required[1] = {0};
    fmi3Instance c;
    if (k >= N_SLOTS) return;
    if (h->slot[k] != NULL) free_instance(h, (int)k);
    g_error_messages = 0;
    switch (extra % 4) {
    case 0: c = fmi3InstantiateModelExchange(name, token, NULL, visible, logging_on, NULL, log); break;
    case 3:
        c = fmi3InstantiateScheduledExecution(name, token, NULL, visible, logging_on, NULL, log,
                                              NULL, NULL, NULL);
        if (c != NULL) abort();
        break;
    default:
        c = fmi3InstantiateCoSimulation(name, token, NULL, visible, logging_on,
                                        (extra & 0x10) != 0 && (extra & 0x20) != 0,
                                        (extra & 0x40) != 0, required,
                                        (extra & 0x80) && (extra & 0x10) ? 1 : 0, NULL, log,
                                        NULL);
        break;
    }
    h->slot[k] = c;
    h->has_logger[k] = with_logger;
    if (c == NULL && with_logger && g_error_messages != 1) {
        fprintf(stderr, "instantiation returned NULL with %d error messages\n", g_error_messages);
        abort();
    }
}

static void op_float64(Reader *r, fmi3Instance c, int set)
{
    const size_t n = take_count(r);
    const uint8_t how = take_u8(r);
    const size_t nv = (how & 0x0E) == 0x0E ? n + 1 : n;
    fmi3ValueReference *vr = (fmi3ValueReference *)array(n, sizeof *vr, how == 1);
    double *v = (double *)array(nv, sizeof *v, how == 3);
    size_t i;
    fmi3Status status;
    for (i = 0; i < n; ++i) {
        if (vr) vr[i] = take_vr3(r);
        if (v && set) v[i] = take_real(r);
    }
    if (set) {
        CALL(c, fmi3SetFloat64(c, vr, n, v, nv));
    } else {
        status = CALL(c, fmi3GetFloat64(c, vr, n, v, nv));
        for (i = 0; status == fmi3OK && i < n; ++i)
            if (vr[i] >= 1 && vr[i] <= 7 && !isfinite(v[i])) {
                fprintf(stderr, "state %u = %g returned with fmi3OK\n", (unsigned)vr[i], v[i]);
                abort();
            }
    }
    free(vr);
    free(v);
}

static void op_output_derivatives(Reader *r, fmi3Instance c)
{
    const size_t n = take_count(r) % 4;
    const uint8_t how = take_u8(r);
    fmi3ValueReference *vr = (fmi3ValueReference *)array(n, sizeof *vr, how == 1);
    fmi3Int32 *order = (fmi3Int32 *)array(n, sizeof *order, how == 2);
    double *v = (double *)array(n, sizeof *v, how == 3);
    size_t i;
    for (i = 0; i < n; ++i) {
        if (vr) vr[i] = take_vr3(r);
        if (order) order[i] = (fmi3Int32)(take_u8(r) % 5) - 1;
    }
    CALL(c, fmi3GetOutputDerivatives(c, vr, n, order, v, (how & 0x30) == 0x30 ? n + 1 : n));
    free(vr);
    free(order);
    free(v);
}

/* Every Float64 of the instance (time first), or 0 if not readable now. */
static int snapshot(fmi3Instance c, double out[32])
{
    fmi3ValueReference vrs[32];
    size_t n = 0, i;
    vrs[n++] = TIME_VR;
    for (i = 0; i < sizeof VALID_VRS / sizeof VALID_VRS[0] && n < 32; ++i) vrs[n++] = VALID_VRS[i];
    memset(out, 0, 32 * sizeof *out);
    return fmi3GetFloat64(c, vrs, n, out, n) == fmi3OK;
}

static void op_do_step(Host *h, Reader *r, fmi3Instance c)
{
    const uint8_t how = take_u8(r);
    const fmi3ValueReference time_vr = TIME_VR;
    double t = 0.0, step, before[32], after[32];
    bool flags[3];
    double last = 0.0;
    int null = (how & 0x38) == 0x38, readable;
    fmi3Status status;
    if (c != NULL && (how & 3) != 3) {
        if (fmi3GetFloat64(c, &time_vr, 1, &t, 1) != fmi3OK) t = 0.0;
    } else {
        t = take_real(r);
    }
    step = (how & 4) ? take_real(r) : (double)(1 + take_u8(r) % 20) / 10.0;
    if (h->do_steps++ >= MAX_DO_STEPS) return;
    readable = c != NULL && snapshot(c, before);
    status = CALL(c, fmi3DoStep(c, t, step, take_bool(r), null ? NULL : &flags[0], &flags[1],
                                &flags[2], &last));
    if (status == fmi3Discard) {
        /* "the FMU is in the same state as before the call" */
        if (!readable || !snapshot(c, after) || memcmp(before, after, sizeof before) != 0) {
            fprintf(stderr, "fmi3Discard changed the FMU\n");
            abort();
        }
    }
}

static fmi3FMUState g_not_a_state[8];

static void op_state(Host *h, Reader *r, fmi3Instance c)
{
    fmi3FMUState bogus = g_not_a_state;
    fmi3FMUState *s = (fmi3FMUState *)book_choose(&h->book, r);
    const uint8_t how = take_u8(r);
    if ((how & 0x0F) == 9 && *s == NULL) s = &bogus;
    switch (take_u8(r) % 5) {
    case 0: {
        fmi3FMUState *out = how == 7 ? NULL : s;
        own(h, out, c, CALL(c, fmi3GetFMUState(c, out)));
        break;
    }
    case 1: CALL(c, fmi3SetFMUState(c, how == 7 ? NULL : *s)); break;
    case 2: CALL(c, fmi3FreeFMUState(c, how == 7 ? NULL : s)); break;
    case 3: CALL(c, fmi3FreeFMUState(c, (fmi3FMUState *)*s)); break; /* the state, not its address */
    default: {
        size_t size = 0;
        fmi3Status status = CALL(c, fmi3SerializedFMUStateSize(c, *s, how == 7 ? NULL : &size));
        if (status == fmi3OK) {
            const size_t give = size - (take_u8(r) == 3 ? 1 : 0);
            unsigned char *buffer = (unsigned char *)malloc(give);
            status = CALL(c, fmi3SerializeFMUState(c, *s, buffer, give));
            if (status == fmi3OK) book_keep_serialized(&h->book, buffer, give);
            else free(buffer);
        }
    }
    }
}

static void op_deserialize(Host *h, Reader *r, fmi3Instance c)
{
    fmi3FMUState *s = (fmi3FMUState *)book_choose(&h->book, r);
    const uint8_t how = take_u8(r);
    size_t n;
    unsigned char *bytes;
    bytes = book_bytes(&h->book, r, how, 150, &n);
    own(h, s, c, CALL(c, fmi3DeserializeFMUState(c, (how & 0x80) ? NULL : bytes, n,
                                                 (how & 0x40) ? NULL : s)));
    free(bytes);
}

static void op_derivatives(Reader *r, fmi3Instance c)
{
    const size_t nu = take_count(r), nk = take_count(r);
    const uint8_t how = take_u8(r);
    const int adjoint = how & 1;
    const size_t n_seed = (adjoint ? nu : nk) + ((how & 6) == 6), n_out = adjoint ? nk : nu;
    fmi3ValueReference *u = (fmi3ValueReference *)array(nu, sizeof *u, (how & 0x18) == 0x08);
    fmi3ValueReference *k = (fmi3ValueReference *)array(nk, sizeof *k, (how & 0x18) == 0x10);
    double *seed = (double *)array(n_seed, sizeof *seed, (how & 0x60) == 0x20);
    double *out = (double *)array(n_out, sizeof *out, (how & 0x60) == 0x40);
    size_t i;
    for (i = 0; u && i < nu; ++i) u[i] = take_vr3(r);
    for (i = 0; k && i < nk; ++i) k[i] = take_vr3(r);
    for (i = 0; seed && i < n_seed; ++i) seed[i] = take_real(r);
    if (adjoint)
        CALL(c, fmi3GetAdjointDerivative(c, u, nu, k, nk, seed, n_seed, out, n_out));
    else
        CALL(c, fmi3GetDirectionalDerivative(c, u, nu, k, nk, seed, n_seed, out, n_out));
    free(u);
    free(k);
    free(seed);
    free(out);
}

static void op_model_exchange(Reader *r, fmi3Instance c)
{
    const size_t n = take_u8(r) % 10;
    const int null = take_u8(r) == 1;
    double *x = (double *)array(n, sizeof *x, null);
    bool b[5];
    double next;
    size_t count;
    size_t i;
    for (i = 0; x && i < n; ++i) x[i] = take_real(r);
    switch (take_u8(r) % 12) {
    case 0: CALL(c, fmi3EnterEventMode(c)); break;
    case 1:
        CALL(c, fmi3UpdateDiscreteStates(c, null ? NULL : &b[0], &b[1], &b[2], &b[3], &b[4], &next));
        break;
    case 2: CALL(c, fmi3EnterContinuousTimeMode(c)); break;
    case 3: CALL(c, fmi3CompletedIntegratorStep(c, take_bool(r), null ? NULL : &b[0], &b[1])); break;
    case 4: CALL(c, fmi3SetTime(c, take_real(r))); break;
    case 5: CALL(c, fmi3SetContinuousStates(c, x, n)); break;
    case 6: CALL(c, fmi3GetContinuousStateDerivatives(c, x, n)); break;
    case 7: CALL(c, fmi3GetEventIndicators(c, x, n)); break;
    case 8: CALL(c, fmi3GetContinuousStates(c, x, n)); break;
    case 9: CALL(c, fmi3GetNominalsOfContinuousStates(c, x, n)); break;
    case 10: CALL(c, fmi3GetNumberOfContinuousStates(c, null ? NULL : &count)); break;
    default: CALL(c, fmi3GetNumberOfEventIndicators(c, null ? NULL : &count)); break;
    }
    free(x);
}

static void op_logging(Reader *r, fmi3Instance c)
{
    static const char *const NAMES[] = {"logStatusError", "logStatusDiscard", "logStatusWarning",
                                        "logCalls", "logStatistics", "", "nope", NULL};
    const size_t n = take_count(r) % 6;
    fmi3String *names = (fmi3String *)array(n, sizeof *names, take_u8(r) == 1);
    size_t i;
    for (i = 0; names && i < n; ++i) names[i] = NAMES[take_u8(r) % 8];
    CALL(c, fmi3SetDebugLogging(c, take_bool(r), n, names));
    free(names);
}

static void op_other_types(Reader *r, fmi3Instance c)
{
    const size_t n = take_count(r) % 4;
    const uint8_t how = take_u8(r);
    fmi3ValueReference *vr = (fmi3ValueReference *)array(n, sizeof *vr, how == 1);
    const size_t nv = (how & 6) == 6 ? n + 1 : n;
    int32_t iv[5] = {0};
    bool bv[5] = {0};
    fmi3String sv[5] = {"a", "b", "c", "d", "e"};
    size_t sizes[5] = {0};
    fmi3Binary bin[5] = {0};
    size_t i;
    for (i = 0; vr && i < n; ++i) vr[i] = take_vr3(r);
    switch (take_u8(r) % 8) {
    case 0: CALL(c, fmi3GetInt32(c, vr, n, iv, nv)); break;
    case 1: CALL(c, fmi3SetInt32(c, vr, n, iv, nv)); break;
    case 2: CALL(c, fmi3GetBoolean(c, vr, n, bv, nv)); break;
    case 3: CALL(c, fmi3SetBoolean(c, vr, n, bv, nv)); break;
    case 4: CALL(c, fmi3GetString(c, vr, n, sv, nv)); break;
    case 5: CALL(c, fmi3SetString(c, vr, n, sv, nv)); break;
    case 6: CALL(c, fmi3GetBinary(c, vr, n, (how & 8) ? NULL : sizes, bin, nv)); break;
    default: CALL(c, fmi3SetBinary(c, vr, n, (how & 8) ? NULL : sizes, bin, nv)); break;
    }
    free(vr);
}

static void op_unsupported(Reader *r, fmi3Instance c)
{
    fmi3ValueReference vr[2] = {0, 1};
    double d[2] = {0};
    uint64_t u[2] = {0};
    fmi3IntervalQualifier q[2];
    bool clocks[2] = {0};
    size_t sizes[2] = {0}, count = 0;
    fmi3DependencyKind kinds[2];
    switch (take_u8(r) % 18) {
    case 0: CALL(c, fmi3EnterConfigurationMode(c)); break;
    case 1: CALL(c, fmi3ExitConfigurationMode(c)); break;
    case 2: CALL(c, fmi3EnterStepMode(c)); break;
    case 3: CALL(c, fmi3EvaluateDiscreteStates(c)); break;
    case 4: CALL(c, fmi3GetClock(c, vr, 2, clocks)); break;
    case 5: CALL(c, fmi3SetClock(c, vr, 2, clocks)); break;
    case 6: CALL(c, fmi3GetIntervalDecimal(c, vr, 2, d, q)); break;
    case 7: CALL(c, fmi3GetIntervalFraction(c, vr, 2, u, u, q)); break;
    case 8: CALL(c, fmi3GetShiftDecimal(c, vr, 2, d)); break;
    case 9: CALL(c, fmi3GetShiftFraction(c, vr, 2, u, u)); break;
    case 10: CALL(c, fmi3SetIntervalDecimal(c, vr, 2, d)); break;
    case 11: CALL(c, fmi3SetIntervalFraction(c, vr, 2, u, u)); break;
    case 12: CALL(c, fmi3SetShiftDecimal(c, vr, 2, d)); break;
    case 13: CALL(c, fmi3SetShiftFraction(c, vr, 2, u, u)); break;
    case 14: CALL(c, fmi3GetNumberOfVariableDependencies(c, take_vr3(r), &count)); break;
    case 15: CALL(c, fmi3GetVariableDependencies(c, take_vr3(r), sizes, vr, sizes, kinds, 2)); break;
    case 16: CALL(c, fmi3ActivateModelPartition(c, take_vr3(r), take_real(r))); break;
    default:
        if (strcmp(fmi3GetVersion(), "3.0") != 0) abort();
        break;
    }
}

enum {
    OP_INSTANTIATE, OP_FREE, OP_ENTER_INIT, OP_EXIT_INIT, OP_TERMINATE, OP_RESET, OP_SET,
    OP_GET, OP_OUTPUT_DERIVATIVES, OP_DO_STEP, OP_STATE, OP_DESERIALIZE, OP_DERIVATIVES,
    OP_MODEL_EXCHANGE, OP_LOGGING, OP_OTHER_TYPES, OP_UNSUPPORTED, N_OPS
};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    Reader reader = {data, size, 0};
    Reader *r = &reader;
    Host host;
    int k, ops = 0;
    memset(&host, 0, sizeof host);
    g_host = &host;
    while (r->pos < r->size && ops++ < 256) {
        const int op = take_u8(r) % N_OPS;
        fmi3Instance c;
        if (op == OP_INSTANTIATE) {
            op_instantiate(&host, r);
            continue;
        }
        c = pick(&host, r);
        switch (op) {
        case OP_FREE:
            if (slot_of(&host, c) >= 0) free_instance(&host, slot_of(&host, c));
            else fmi3FreeInstance(NULL);
            break;
        case OP_ENTER_INIT: {
            const bool tol = take_bool(r), stop = take_bool(r);
            const double t0 = take_real(r), t1 = take_real(r), eps = take_real(r);
            CALL(c, fmi3EnterInitializationMode(c, tol, eps, t0, stop, t1));
            break;
        }
        case OP_EXIT_INIT: CALL(c, fmi3ExitInitializationMode(c)); break;
        case OP_TERMINATE: CALL(c, fmi3Terminate(c)); break;
        case OP_RESET: CALL(c, fmi3Reset(c)); break;
        case OP_SET: op_float64(r, c, 1); break;
        case OP_GET: op_float64(r, c, 0); break;
        case OP_OUTPUT_DERIVATIVES: op_output_derivatives(r, c); break;
        case OP_DO_STEP: op_do_step(&host, r, c); break;
        case OP_STATE: op_state(&host, r, c); break;
        case OP_DESERIALIZE: op_deserialize(&host, r, c); break;
        case OP_DERIVATIVES: op_derivatives(r, c); break;
        case OP_MODEL_EXCHANGE: op_model_exchange(r, c); break;
        case OP_LOGGING: op_logging(r, c); break;
        case OP_OTHER_TYPES: op_other_types(r, c); break;
        default: op_unsupported(r, c); break;
        }
    }
    free_states(&host);
    for (k = 0; k < N_SLOTS; ++k) fmi3FreeInstance(host.slot[k]);
    free(host.book.serialized);
    return 0;
}
