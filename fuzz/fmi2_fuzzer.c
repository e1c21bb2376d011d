/*
 * libFuzzer harness for the FMI 2.0 FMU (./build.sh fuzz [seconds]).
 *
 * The input is a program: a sequence of FMI 2.0 calls with their
 * arguments, interpreted by the small byte code below.  Every fmi2 function
 * is reachable, with random or valid value references, special reals (NaN,
 * +-inf, +-DBL_MAX, denormals, -0, huge, negative), NULL pointers, wrong
 * array sizes, calls in the wrong state, terminate/reset/free and
 * re-instantiation, two instances at once, FMU states shared between them,
 * and deserialisation of arbitrary bytes or of a real serialised state with
 * a few bytes changed.
 *
 * The harness owns its buffers (each exactly the size it tells the FMU, so
 * AddressSanitizer sees any overrun) and frees whatever is left at the end
 * of an input (LeakSanitizer then reports only what the FMU lost).  The FMU
 * is linked in, compiled with the same sanitizers and coverage.  A return
 * status outside fmi2OK..fmi2Pending or fmi2Fatal is a finding too (abort),
 * and so is a non-finite state returned with fmi2OK: the FMU never accepts
 * one and keeps the last good state when its integrator fails.
 *
 * Byte code (all multi-byte values little-endian; reading past the end
 * yields zeros, so every input is a valid program):
 *   op      u8 % N_OPS                     what to call next
 *   slot    u8 % 3                         instance 0, instance 1, NULL
 *   real    u8 selector, maybe more bytes  see take_real()
 *   vr      u8, maybe u32                  see take_vr()
 *   count   u8 % 12                        array lengths
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define GUID "{0ec39fe8-26c5-4675-a9f0-72b7e14e3145}"
#define N_SLOTS 2
#define MAX_DO_STEPS 4 /* per input: a DoStep can legitimately take ~1e6 RK steps */

#include "fuzz_states.h"

/* ------------------------------------------------------------- the host */

/* Messages logged with status >= fmi2Discard since the current call began. */
static int g_error_messages;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    /* Touch every string: an invalid pointer or a missing terminator shows. */
    volatile size_t n = strlen(name) + strlen(category) + strlen(message);
    (void)env;
    (void)n;
    if (status > fmi2Pending) abort();
    if (status >= fmi2Discard) ++g_error_messages;
    /* The glue validates everything it hands the integrator: this message
     * means it did not. */
    if (strstr(message, "bad integrator argument") != NULL) {
        fprintf(stderr, "the glue passed a bad argument to the integrator: %s\n", message);
        abort();
    }
}

/* An allocator that fails once, after g_fail_after more successes (< 0: never). */
static int g_fail_after = -1;

static void *failing_calloc(size_t n, size_t size)
{
    if (g_fail_after == 0) {
        g_fail_after = -1;
        return NULL;
    }
    if (g_fail_after > 0) --g_fail_after;
    return calloc(n, size);
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};
static const fmi2CallbackFunctions FAILING = {logger, failing_calloc, free, NULL, NULL};
static const fmi2CallbackFunctions NO_LOGGER = {NULL, calloc, free, NULL, NULL};
static const fmi2CallbackFunctions NO_ALLOCATOR = {logger, NULL, free, NULL, NULL};

typedef struct {
    fmi2Component slot[N_SLOTS];
    int has_logger[N_SLOTS];
    StateBook book;
    int do_steps;
} Host;

static void check(fmi2Status s)
{
    if ((int)s < (int)fmi2OK || (int)s > (int)fmi2Pending || s == fmi2Fatal) {
        fprintf(stderr, "unexpected status %d\n", (int)s);
        abort();
    }
}

static const void *g_host;

/* The status is valid, and an instance with a logger logged exactly one
 * error message for a refused call (fmi2Error, fmi2Discard) and none for an
 * accepted one. */
static fmi2Status check_call(fmi2Component c, fmi2Status s);
#define CALL(c, expr) check_call((c), (g_error_messages = 0, (expr)))

static fmi2Status check_call(fmi2Component c, fmi2Status s)
{
    const Host *h = (const Host *)g_host;
    int k, logged = 0;
    check(s);
    if (c == NULL) return s;
    for (k = 0; k < N_SLOTS; ++k)
        if (h->slot[k] == c) logged = h->has_logger[k];
    if (!logged) return s;
    if ((s >= fmi2Discard) != (g_error_messages > 0) || g_error_messages > 1) {
        fprintf(stderr, "status %d with %d error messages\n", (int)s, g_error_messages);
        abort();
    }
    return s;
}

/* A freed instance (not reused by a live one): refused, nothing logged and,
 * under AddressSanitizer, nothing read through it; freeing it again too. */
static void check_freed(fmi2Component freed)
{
    const fmi2ValueReference vr = 1;
    double value;
    g_error_messages = 0;
    if (fmi2DoStep(freed, 0.0, 0.1, fmi2True) != fmi2Error ||
        fmi2GetReal(freed, &vr, 1, &value) != fmi2Error || g_error_messages != 0) {
        fprintf(stderr, "a call on a freed instance was not refused silently\n");
        abort();
    }
    fmi2FreeInstance(freed);
}

/* An array of exactly n elements, or NULL. */
static void *array(size_t n, size_t element, int null)
{
    if (null) return NULL;
    return calloc(n == 0 ? 1 : n, element);
}

static fmi2Component *choose(Host *h, Reader *r, fmi2Component *null_slot)
{
    const unsigned k = take_u8(r) % 3;
    *null_slot = NULL;
    return k < N_SLOTS ? &h->slot[k] : null_slot;
}

static int slot_of(const Host *h, fmi2Component c)
{
    int k;
    for (k = 0; k < N_SLOTS; ++k)
        if (c != NULL && h->slot[k] == c) return k;
    return -1;
}

/* Free every state through its owner: that must always work. */
static void free_states(Host *h)
{
    int k;
    for (k = 0; k < N_STATES; ++k)
        if (h->book.state[k] != NULL &&
            (fmi2FreeFMUstate(h->slot[h->book.owner[k]], &h->book.state[k]) != fmi2OK ||
             h->book.state[k] != NULL)) {
            fprintf(stderr, "a live state was not freed by its instance\n");
            abort();
        }
}

static void own(Host *h, fmi2FMUstate *s, fmi2Component c, int status)
{
    book_own(&h->book, s, slot_of(h, c), status == fmi2OK);
}

static void op_instantiate(Host *h, Reader *r)
{
    fmi2Component null_slot, *c = choose(h, r, &null_slot);
    const uint8_t how = take_u8(r);
    const fmi2Type type = (how & 1) ? fmi2CoSimulation : fmi2ModelExchange;
    const char *name = (how & 0x06) == 0x02 ? "" : (how & 0x06) == 0x04 ? NULL : "fuzz";
    const char *guid = (how & 0x18) == 0x08 ? "{wrong}" : (how & 0x18) == 0x10 ? NULL : GUID;
    const fmi2CallbackFunctions *cb0 = (how & 0x60) == 0x20   ? &NO_LOGGER
                                      : (how & 0x60) == 0x40 ? &NO_ALLOCATOR
                                      : (how & 0x60) == 0x60 && (how & 0x80) ? NULL
                                                                             : &CALLBACKS;
    const fmi2CallbackFunctions *cb = cb0;
    const uint8_t extra = take_u8(r);
    const fmi2Type odd_type = (fmi2Type)(int)(extra % 5 == 0 ? 7 : type);
    const int visible = take_bool(r), logging_on = take_bool(r);
    if (c == &null_slot) return;
    if (*c != NULL) {
        book_forget(&h->book, (int)(c - h->slot));
        fmi2FreeInstance(*c);
    }
    if ((extra & 0x30) == 0x30 && cb == &CALLBACKS) { /* out of memory, now or later */
        cb = &FAILING;
        g_fail_after = extra >> 6;
    }
    g_error_messages = 0;
    *c = fmi2Instantiate(name, odd_type, guid, "file:///nowhere", cb, visible, logging_on);
    h->has_logger[c - h->slot] = cb != NULL && cb->logger != NULL;
    if (*c == NULL && (cb == &CALLBACKS || cb == &FAILING) && g_error_messages != 1) {
        fprintf(stderr, "fmi2Instantiate returned NULL with %d error messages\n", g_error_messages);
        abort();
    }
}

static void op_set_real(Host *h, Reader *r, fmi2Component c)
{
    const size_t n = take_count(r);
    fmi2ValueReference *vr = (fmi2ValueReference *)array(n, sizeof *vr, take_u8(r) == 1);
    double *v = (double *)array(n, sizeof *v, take_u8(r) == 1);
    size_t i;
    for (i = 0; i < n; ++i) {
        if (vr) vr[i] = take_vr(r);
        if (v) v[i] = take_real(r);
    }
    CALL(c, fmi2SetReal(c, vr, n, v));
    free(vr);
    free(v);
    (void)h;
}

static void op_get_real(Reader *r, fmi2Component c)
{
    const size_t n = take_count(r);
    fmi2ValueReference *vr = (fmi2ValueReference *)array(n, sizeof *vr, take_u8(r) == 1);
    double *v = (double *)array(n, sizeof *v, take_u8(r) == 1);
    size_t i;
    fmi2Status status;
    for (i = 0; vr && i < n; ++i) vr[i] = take_vr(r);
    status = CALL(c, fmi2GetReal(c, vr, n, v));
    for (i = 0; status == fmi2OK && i < n; ++i)
        if (vr[i] >= 1 && vr[i] <= 7 && !isfinite(v[i])) {
            fprintf(stderr, "state %u = %g returned with fmi2OK\n", (unsigned)vr[i], v[i]);
            abort();
        }
    free(vr);
    free(v);
}

static void op_input_derivatives(Reader *r, fmi2Component c, int output)
{
    const size_t n = take_count(r) % 4;
    fmi2ValueReference *vr = (fmi2ValueReference *)array(n, sizeof *vr, take_u8(r) == 1);
    fmi2Integer *order = (fmi2Integer *)array(n, sizeof *order, take_u8(r) == 1);
    double *v = (double *)array(n, sizeof *v, take_u8(r) == 1);
    size_t i;
    for (i = 0; i < n; ++i) {
        if (vr) vr[i] = take_vr(r);
        if (order) order[i] = (fmi2Integer)(take_u8(r) % 5) - 1;
        if (v) v[i] = take_real(r);
    }
    if (output)
        CALL(c, fmi2GetRealOutputDerivatives(c, vr, n, order, v));
    else
        CALL(c, fmi2SetRealInputDerivatives(c, vr, n, order, v));
    free(vr);
    free(order);
    free(v);
}

static void op_do_step(Host *h, Reader *r, fmi2Component c)
{
    double t = 0.0, step;
    const uint8_t how = take_u8(r);
    int no_set_prior;
    /* Mostly the FMU's own time, so that runs make progress. */
    if (c != NULL && (how & 3) != 3) {
        if (fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &t) != fmi2OK) t = 0.0;
    } else {
        t = take_real(r);
    }
    step = (how & 4) ? take_real(r) : (double)(1 + take_u8(r) % 20) / 10.0;
    no_set_prior = take_bool(r);
    if (h->do_steps++ >= MAX_DO_STEPS) return;
    CALL(c, fmi2DoStep(c, t, step, no_set_prior));
}

/* Not an FMU state: the FMU must notice (it reads only the first word). */
static double g_not_a_state[32];

static void op_state(Host *h, Reader *r, fmi2Component c)
{
    fmi2FMUstate bogus = g_not_a_state;
    fmi2FMUstate *s = (fmi2FMUstate *)book_choose(&h->book, r);
    if ((take_u8(r) & 0x0F) == 9 && *s == NULL) {
        g_not_a_state[0] = take_real(r);
        s = &bogus;
    }
    switch (take_u8(r) % 4) {
    case 0: {
        fmi2FMUstate *out = take_u8(r) == 7 ? NULL : s;
        own(h, out, c, CALL(c, fmi2GetFMUstate(c, out)));
        break;
    }
    case 1: CALL(c, fmi2SetFMUstate(c, take_u8(r) == 7 ? NULL : *s)); break;
    case 2: CALL(c, fmi2FreeFMUstate(c, take_u8(r) == 7 ? NULL : s)); break;
    default: {
        size_t size = 0;
        fmi2Status status = CALL(c, fmi2SerializedFMUstateSize(c, *s, take_u8(r) == 7 ? NULL : &size));
        if (status == fmi2OK) {
            const size_t give = size - (take_u8(r) == 3 ? 1 : 0);
            unsigned char *buffer = (unsigned char *)malloc(give);
            status = CALL(c, fmi2SerializeFMUstate(c, *s, (fmi2Byte *)buffer, give));
            if (status == fmi2OK) book_keep_serialized(&h->book, buffer, give);
            else free(buffer);
        }
    }
    }
}

static void op_deserialize(Host *h, Reader *r, fmi2Component c)
{
    fmi2FMUstate *s = (fmi2FMUstate *)book_choose(&h->book, r);
    const uint8_t how = take_u8(r);
    size_t n;
    unsigned char *bytes;
    bytes = book_bytes(&h->book, r, how, 170, &n);
    own(h, s, c, CALL(c, fmi2DeSerializeFMUstate(c, (how & 0x80) ? NULL : (const fmi2Byte *)bytes,
                                               n, (how & 0x40) ? NULL : s)));
    free(bytes);
}

static void op_directional(Reader *r, fmi2Component c)
{
    const size_t nu = take_count(r), nk = take_count(r);
    fmi2ValueReference *u = (fmi2ValueReference *)array(nu, sizeof *u, take_u8(r) == 1);
    fmi2ValueReference *k = (fmi2ValueReference *)array(nk, sizeof *k, take_u8(r) == 1);
    double *seed = (double *)array(nk, sizeof *seed, take_u8(r) == 1);
    double *out = (double *)array(nu, sizeof *out, take_u8(r) == 1);
    size_t i;
    for (i = 0; u && i < nu; ++i) u[i] = take_vr(r);
    for (i = 0; i < nk; ++i) {
        if (k) k[i] = take_vr(r);
        if (seed) seed[i] = take_real(r);
    }
    CALL(c, fmi2GetDirectionalDerivative(c, u, nu, k, nk, seed, out));
    free(u);
    free(k);
    free(seed);
    free(out);
}

static void op_model_exchange(Reader *r, fmi2Component c)
{
    const size_t n = take_u8(r) % 10; /* the model has 7 states */
    const int null = take_u8(r) == 1;
    double *x = (double *)array(n, sizeof *x, null);
    size_t i;
    fmi2EventInfo info;
    fmi2Boolean a, b;
    for (i = 0; x && i < n; ++i) x[i] = take_real(r);
    switch (take_u8(r) % 10) {
    case 0: CALL(c, fmi2EnterEventMode(c)); break;
    case 1: CALL(c, fmi2NewDiscreteStates(c, null ? NULL : &info)); break;
    case 2: CALL(c, fmi2EnterContinuousTimeMode(c)); break;
    case 3: CALL(c, fmi2CompletedIntegratorStep(c, take_bool(r), null ? NULL : &a, &b)); break;
    case 4: CALL(c, fmi2SetTime(c, take_real(r))); break;
    case 5: CALL(c, fmi2SetContinuousStates(c, x, n)); break;
    case 6: CALL(c, fmi2GetDerivatives(c, x, n)); break;
    case 7: CALL(c, fmi2GetEventIndicators(c, x, n)); break;
    case 8: CALL(c, fmi2GetContinuousStates(c, x, n)); break;
    default: CALL(c, fmi2GetNominalsOfContinuousStates(c, x, n)); break;
    }
    free(x);
}

static void op_status(Reader *r, fmi2Component c)
{
    const fmi2StatusKind kind = (fmi2StatusKind)(int)(take_u8(r) % 6);
    const int null = take_u8(r) == 1;
    fmi2Status s;
    fmi2Real v;
    fmi2Integer i;
    fmi2Boolean b;
    fmi2String str;
    switch (take_u8(r) % 6) {
    case 0: CALL(c, fmi2GetStatus(c, kind, null ? NULL : &s)); break;
    case 1: CALL(c, fmi2GetRealStatus(c, kind, null ? NULL : &v)); break;
    case 2: CALL(c, fmi2GetIntegerStatus(c, kind, null ? NULL : &i)); break;
    case 3: CALL(c, fmi2GetBooleanStatus(c, kind, null ? NULL : &b)); break;
    case 4:
        if (CALL(c, fmi2GetStringStatus(c, kind, null ? NULL : &str)) == fmi2OK && !null) {
            volatile size_t len = strlen(str);
            (void)len;
        }
        break;
    default: CALL(c, fmi2CancelStep(c)); break;
    }
}

static void op_logging(Reader *r, fmi2Component c)
{
    static const char *const NAMES[] = {"logStatusError", "logStatusDiscard", "logStatusWarning",
                                        "logCalls", "logStatistics", "", "nope", NULL};
    const size_t n = take_count(r) % 6;
    fmi2String *names = (fmi2String *)array(n, sizeof *names, take_u8(r) == 1);
    size_t i;
    for (i = 0; names && i < n; ++i) names[i] = NAMES[take_u8(r) % 8];
    CALL(c, fmi2SetDebugLogging(c, take_bool(r), n, names));
    free(names);
}

static void op_other_types(Reader *r, fmi2Component c)
{
    const size_t n = take_count(r) % 4;
    const int null = take_u8(r) == 1;
    fmi2ValueReference *vr = (fmi2ValueReference *)array(n, sizeof *vr, null);
    fmi2Integer iv[4] = {0};
    fmi2Boolean bv[4] = {0};
    fmi2String sv[4] = {"a", "b", "c", "d"};
    size_t i;
    for (i = 0; vr && i < n; ++i) vr[i] = take_vr(r);
    switch (take_u8(r) % 6) {
    case 0: CALL(c, fmi2GetInteger(c, vr, n, iv)); break;
    case 1: CALL(c, fmi2SetInteger(c, vr, n, iv)); break;
    case 2: CALL(c, fmi2GetBoolean(c, vr, n, bv)); break;
    case 3: CALL(c, fmi2SetBoolean(c, vr, n, bv)); break;
    case 4: CALL(c, fmi2GetString(c, vr, n, sv)); break;
    default: CALL(c, fmi2SetString(c, vr, n, sv)); break;
    }
    free(vr);
}

enum {
    OP_INSTANTIATE, OP_FREE, OP_SETUP, OP_ENTER_INIT, OP_EXIT_INIT, OP_TERMINATE, OP_RESET,
    OP_SET_REAL, OP_GET_REAL, OP_INPUT_DERIVATIVES, OP_OUTPUT_DERIVATIVES, OP_DO_STEP, OP_STATE,
    OP_DESERIALIZE, OP_DIRECTIONAL, OP_MODEL_EXCHANGE, OP_STATUS, OP_LOGGING, OP_OTHER_TYPES,
    OP_VERSION, N_OPS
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
        fmi2Component null_slot, c;
        if (op == OP_INSTANTIATE) {
            op_instantiate(&host, r);
            continue;
        }
        c = *choose(&host, r, &null_slot);
        switch (op) {
        case OP_FREE:
            if (slot_of(&host, c) >= 0) {
                book_forget(&host.book, slot_of(&host, c));
                host.slot[slot_of(&host, c)] = NULL;
            }
            fmi2FreeInstance(c);
            if (c != NULL && slot_of(&host, c) < 0) check_freed(c);
            break;
        case OP_SETUP: {
            const int tol = take_bool(r), stop = take_bool(r);
            const double t0 = take_real(r), t1 = take_real(r), eps = take_real(r);
            CALL(c, fmi2SetupExperiment(c, tol, eps, t0, stop, t1));
            break;
        }
        case OP_ENTER_INIT: CALL(c, fmi2EnterInitializationMode(c)); break;
        case OP_EXIT_INIT: CALL(c, fmi2ExitInitializationMode(c)); break;
        case OP_TERMINATE: CALL(c, fmi2Terminate(c)); break;
        case OP_RESET: CALL(c, fmi2Reset(c)); break;
        case OP_SET_REAL: op_set_real(&host, r, c); break;
        case OP_GET_REAL: op_get_real(r, c); break;
        case OP_INPUT_DERIVATIVES: op_input_derivatives(r, c, 0); break;
        case OP_OUTPUT_DERIVATIVES: op_input_derivatives(r, c, 1); break;
        case OP_DO_STEP: op_do_step(&host, r, c); break;
        case OP_STATE: op_state(&host, r, c); break;
        case OP_DESERIALIZE: op_deserialize(&host, r, c); break;
        case OP_DIRECTIONAL: op_directional(r, c); break;
        case OP_MODEL_EXCHANGE: op_model_exchange(r, c); break;
        case OP_STATUS: op_status(r, c); break;
        case OP_LOGGING: op_logging(r, c); break;
        case OP_OTHER_TYPES: op_other_types(r, c); break;
        default:
            if (strcmp(fmi2GetVersion(), "2.0") != 0 || strcmp(fmi2GetTypesPlatform(), "default") != 0)
                abort();
            break;
        }
    }
    free_states(&host);
    for (k = 0; k < N_SLOTS; ++k) fmi2FreeInstance(host.slot[k]);
    free(host.book.serialized);
    return 0;
}
