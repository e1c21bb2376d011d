/*
 * The generic host layer behind both FMI versions; see sleigh_host.h.
 * No FMI types, no mutable global.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "sleigh_host.h"

/* An FMU state: a copy of the model data.  The header words come first so
 * that a host passing the state itself where its address is expected makes
 * the FMU read two non-pointer words, never the registry link. */
struct SleighSavedState {
    uint32_t magic;
    uint32_t interface;
    ModelData data;
    SleighSavedState *next;
};

/* ---------------------------------------------------------------- logging */

static void vlog(const SleighHost *h, SleighStatus status, LogCategory category,
                 const char *prefix, const char *format, va_list args)
{
    static const char ellipsis[] = " [...]";
    /* The instance name (FMI 3.0), cut at SLEIGH_NAME_ROOM, then the body
     * in SLEIGH_LOG_SIZE bytes: long bodies are cut alike in both versions. */
    char text[SLEIGH_NAME_ROOM + SLEIGH_LOG_SIZE];
    char *body = text;
    size_t room = SLEIGH_LOG_SIZE;
    int n = 0, m;
    if (h == NULL || h->logger == NULL || h->dialect == NULL) return;
    if (!sleigh_log_enabled(h->logging, category)) return;
    if (h->dialect->prefix_instance_name) {
        n = snprintf(text, SLEIGH_NAME_ROOM, "%s: ", h->instance_name);
        if (n < 0 || n >= SLEIGH_NAME_ROOM) n = snprintf(text, SLEIGH_NAME_ROOM, "%.*s...: ",
                                                         SLEIGH_NAME_ROOM - 8, h->instance_name);
        body = text + (n > 0 ? n : 0);
    }
    n = prefix != NULL ? snprintf(body, room, "%s: ", prefix) : 0;
    if (n < 0 || (size_t)n >= room) n = 0;
    m = vsnprintf(body + n, room - (size_t)n, format, args);
    if (m < 0 || (size_t)m >= room - (size_t)n) memcpy(body + room - sizeof ellipsis, ellipsis, sizeof ellipsis);
    h->dialect->emit(h, status, sleigh_log_category_name(category), text);
}

void sleigh_host_log(const SleighHost *h, SleighStatus status, LogCategory category,
                     const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vlog(h, status, category, NULL, format, args);
    va_end(args);
}

SleighStatus sleigh_host_error(const SleighHost *h, const char *function, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vlog(h, SLEIGH_ERROR, LOG_STATUS_ERROR, function, format, args);
    va_end(args);
    return SLEIGH_ERROR;
}

/* A message the instance core composed (already prefixed). */
static SleighStatus core_error(const SleighHost *h, const char msg[SLEIGH_MESSAGE_SIZE])
{
    sleigh_host_log(h, SLEIGH_ERROR, LOG_STATUS_ERROR, "%s", msg);
    return SLEIGH_ERROR;
}

const char *sleigh_interface_name(SleighInterface interface)
{
    return interface == SLEIGH_CS ? "co-simulation" : "model-exchange";
}

static const char *phase_name(const SleighHost *h, unsigned phase)
{
    return sleigh_phase_name(&h->dialect->names, phase);
}

/* ---------------------------------------------------------- lifecycle */

/* A stand-in instance whose only use is the host's logger. */
static void make_probe(SleighHost *probe, const SleighHostDialect *dialect,
                       const SleighInstantiation *args)
{
    memset(probe, 0, sizeof *probe);
    probe->dialect = dialect;
    probe->logger = args->logger;
    probe->environment = args->environment;
    probe->instance_name = (char *)(args->instance_name != NULL ? args->instance_name : "?");
    sleigh_log_defaults(probe->logging, 0);
}

void sleigh_host_refuse_instantiation(const SleighHostDialect *dialect,
                                      const SleighInstantiation *args, const char *format, ...)
{
    SleighHost probe;
    va_list list;
    make_probe(&probe, dialect, args);
    va_start(list, format);
    vlog(&probe, SLEIGH_ERROR, LOG_STATUS_ERROR, args->function, format, list);
    va_end(list);
}

SleighHost *sleigh_host_instantiate(const SleighHostDialect *dialect,
                                    const SleighInstantiation *args)
{
    SleighHost probe, *h;
    size_t name_length;
    make_probe(&probe, dialect, args);
    if (args->instance_name == NULL || args->instance_name[0] == '\0') {
        sleigh_host_error(&probe, args->function, "instanceName is empty");
        return NULL;
    }
    if (args->token == NULL || strcmp(args->token, SLEIGH_GUID) != 0) {
        sleigh_host_error(&probe, args->function, "%s \"%s\" does not match this FMU's %s",
                          dialect->names.token_name,
                          args->token != NULL ? args->token : "(null)", SLEIGH_GUID);
        return NULL;
    }
    h = (SleighHost *)args->allocate(1, sizeof *h);
    if (h == NULL) {
        sleigh_host_error(&probe, args->function, "out of memory");
        return NULL;
    }
    memset(h, 0, sizeof *h);
    name_length = strlen(args->instance_name);
    h->instance_name = (char *)args->allocate(name_length + 1, 1);
    if (h->instance_name == NULL) {
        args->release(h);
        sleigh_host_error(&probe, args->function, "out of memory");
        return NULL;
    }
    memcpy(h->instance_name, args->instance_name, name_length + 1);
    h->dialect = dialect;
    h->interface = args->interface;
    h->logger = args->logger;
    h->environment = args->environment;
    h->allocate = args->allocate;
    h->release = args->release;
    sleigh_log_defaults(h->logging, args->logging_on);
    sleigh_reset_data(&h->data);
    return h;
}

void sleigh_host_free(SleighHost *h)
{
    SleighSavedState *s, *next;
    if (h == NULL) return;
    for (s = h->states; s != NULL; s = next) {
        next = s->next;
        s->magic = 0;
        h->release(s);
    }
    h->release(h->instance_name);
    h->release(h);
}

SleighHost *sleigh_host_enter(void *instance, const char *function, int interface,
                              unsigned allowed)
{
    SleighHost *h = (SleighHost *)instance;
    if (h == NULL) return NULL;
    if (interface != SLEIGH_ANY_INTERFACE && (int)h->interface != interface) {
        sleigh_host_error(h, function, "only for %s",
                          interface == SLEIGH_CS ? "co-simulation" : "model exchange");
        return NULL;
    }
    if (!(h->data.phase & allowed)) {
        sleigh_host_error(h, function, "not allowed in %s", phase_name(h, h->data.phase));
        return NULL;
    }
    return h;
}

SleighStatus sleigh_host_set_debug_logging(SleighHost *h, const char *function, int on, size_t n,
                                           const char *const categories[])
{
    size_t bad = 0;
    if (n > 0 && categories == NULL) return sleigh_host_error(h, function, "categories is NULL");
    switch (sleigh_set_logging(h->logging, h->dialect->n_log_categories, on, n, categories, &bad)) {
    case SLEIGH_LOG_NULL_CATEGORY: return sleigh_host_error(h, function, "category %zu is NULL", bad);
    case SLEIGH_LOG_UNKNOWN_CATEGORY:
        return sleigh_host_error(h, function, "unknown log category \"%s\"", categories[bad]);
    default: return SLEIGH_OK;
    }
}

SleighStatus sleigh_host_start(SleighHost *h, const char *function, int tolerance_defined,
                               double tolerance, double start_time, int stop_time_defined,
                               double stop_time)
{
    if (tolerance_defined && (!isfinite(tolerance) || tolerance <= 0.0))
        return sleigh_host_error(h, function, "tolerance %g must be finite and > 0", tolerance);
    if (!isfinite(start_time))
        return sleigh_host_error(h, function, "startTime %g is not finite", start_time);
    if (stop_time_defined && !isfinite(stop_time))
        return sleigh_host_error(h, function, "stopTime %g is not finite", stop_time);
    if (stop_time_defined && stop_time < start_time)
        return sleigh_host_error(h, function, "stopTime %g is before startTime %g", stop_time,
                                 start_time);
    if (tolerance_defined) h->data.params.rel_tol = tolerance;
    h->data.time = start_time;
    h->data.input_time = start_time;
    h->data.last_successful_time = start_time;
    return SLEIGH_OK;
}

SleighStatus sleigh_host_exit_initialization(SleighHost *h, const char *function)
{
    char msg[SLEIGH_MESSAGE_SIZE];
    if (sleigh_exit_initialization(&h->data, h->interface == SLEIGH_CS ? PHASE_STEP : PHASE_EVENT,
                                   function, msg))
        return core_error(h, msg);
    return SLEIGH_OK;
}

SleighStatus sleigh_host_terminate(SleighHost *h)
{
    sleigh_host_log(h, SLEIGH_OK, LOG_STATISTICS,
                    "integrator statistics: %ld right-hand-side evaluations, %ld accepted and %ld "
                    "rejected steps up to t = %.17g", h->stats.rhs_evaluations,
                    h->stats.accepted_steps, h->stats.rejected_steps, h->data.time);
    h->data.phase = PHASE_TERMINATED;
    return SLEIGH_OK;
}

SleighStatus sleigh_host_reset(SleighHost *h)
{
    sleigh_reset_data(&h->data);
    memset(&h->stats, 0, sizeof h->stats);
    return SLEIGH_OK;
}

SleighStatus sleigh_host_enter_phase(SleighHost *h, unsigned phase)
{
    h->data.phase = phase;
    return SLEIGH_OK;
}

/* ------------------------------------------------------------ get and set */

static int is_time(const SleighHost *h, unsigned vr)
{
    return h->dialect->has_time_variable && vr == h->dialect->time_vr;
}

SleighStatus sleigh_host_get_real(SleighHost *h, const char *function, const unsigned vr[],
                                  size_t nvr, double value[])
{
    size_t i;
    if (nvr > 0 && (vr == NULL || value == NULL))
        return sleigh_host_error(h, function, "NULL array for %zu values", nvr);
    for (i = 0; i < nvr; ++i)
        if (!is_time(h, vr[i]) && sleigh_find_variable(vr[i]) == NULL)
            return sleigh_host_error(h, function, "no %s variable has value reference %u",
                                     h->dialect->names.real_type, vr[i]);
    for (i = 0; i < nvr; ++i)
        value[i] = is_time(h, vr[i]) ? h->data.time
                                     : sleigh_real_value(&h->data, sleigh_find_variable(vr[i]));
    return SLEIGH_OK;
}

SleighStatus sleigh_host_set_real(SleighHost *h, const char *function, const unsigned vr[],
                                  size_t nvr, const double value[])
{
    char msg[SLEIGH_MESSAGE_SIZE];
    size_t i;
    if (nvr > 0 && (vr == NULL || value == NULL))
        return sleigh_host_error(h, function, "NULL array for %zu values", nvr);
    for (i = 0; i < nvr; ++i) {
        if (is_time(h, vr[i]))
            return sleigh_host_error(h, function,
                                     "time is the independent variable and cannot be set");
        if (sleigh_check_set_real(&h->dialect->names, &h->data, vr[i], value[i], function, msg))
            return core_error(h, msg);
    }
    for (i = 0; i < nvr; ++i) sleigh_set_real(&h->data, sleigh_find_variable(vr[i]), value[i]);
    return SLEIGH_OK;
}

SleighStatus sleigh_host_no_such_variables(SleighHost *h, const char *function, const char *type,
                                           const unsigned vr[], size_t nvr, const void *values,
                                           size_t n_values)
{
    if (nvr == 0 && n_values == 0) return SLEIGH_OK;
    if (vr == NULL || values == NULL || nvr == 0)
        return sleigh_host_error(h, function, "NULL array or %zu values for %zu value references",
                                 n_values, nvr);
    return sleigh_host_error(h, function, "no %s variable has value reference %u (this FMU has "
                             "only %s variables)", type, vr[0], h->dialect->names.real_type);
}

SleighStatus sleigh_host_unsupported(SleighHost *h, const char *function, const char *why)
{
    return sleigh_host_error(h, function, "not supported: %s", why);
}

/* ---------------------------------------------------------------- FMU state */

/* The live state at address p, or NULL; p is compared, never dereferenced. */
static SleighSavedState *live_state(const SleighHost *h, const void *p)
{
    SleighSavedState *s;
    for (s = h->states; s != NULL; s = s->next)
        if ((const void *)s == p) return s;
    return NULL;
}

static const char NOT_LIVE[] =
    "not a state of this FMU instance (foreign, already freed or another instance's)";

/* Into the live state *slot, or a new one; NULL after logging why. */
static SleighSavedState *state_to_fill(SleighHost *h, const char *function, void **slot)
{
    SleighSavedState *s;
    if (*slot != NULL) {
        s = live_state(h, *slot);
        if (s == NULL) sleigh_host_error(h, function, "the given state is %s", NOT_LIVE);
        return s;
    }
    s = (SleighSavedState *)h->allocate(1, sizeof *s);
    if (s == NULL) {
        sleigh_host_error(h, function, "out of memory");
        return NULL;
    }
    memset(s, 0, sizeof *s);
    s->magic = h->dialect->state_magic;
    s->interface = (uint32_t)h->interface;
    s->next = h->states;
    h->states = s;
    return s;
}

SleighStatus sleigh_host_get_state(SleighHost *h, const char *function, void **state)
{
    SleighSavedState *s;
    if (state == NULL) return sleigh_host_error(h, function, "FMUstate is NULL");
    s = state_to_fill(h, function, state);
    if (s == NULL) return SLEIGH_ERROR;
    s->data = h->data;
    *state = s;
    return SLEIGH_OK;
}

SleighStatus sleigh_host_set_state(SleighHost *h, const char *function, const void *state)
{
    const SleighSavedState *s;
    if (state == NULL) return sleigh_host_error(h, function, "FMUstate is NULL");
    s = live_state(h, state);
    if (s == NULL) return sleigh_host_error(h, function, "%s", NOT_LIVE);
    h->data = s->data;
    return SLEIGH_OK;
}

SleighStatus sleigh_host_free_state(SleighHost *h, const char *function, void **state)
{
    SleighSavedState **link;
    if (state == NULL) return sleigh_host_error(h, function, "FMUstate is NULL");
    if (*state == NULL) return SLEIGH_OK;
    for (link = &h->states; *link != NULL; link = &(*link)->next)
        if ((void *)*link == *state) {
            SleighSavedState *s = *link;
            *link = s->next;
            s->magic = 0;
            h->release(s);
            *state = NULL;
            return SLEIGH_OK;
        }
    return sleigh_host_error(h, function, "%s", NOT_LIVE);
}

SleighStatus sleigh_host_state_size(SleighHost *h, const char *function, const void *state,
                                    size_t *size)
{
    if (state == NULL || size == NULL)
        return sleigh_host_error(h, function, "NULL FMUstate or size");
    if (live_state(h, state) == NULL) return sleigh_host_error(h, function, "%s", NOT_LIVE);
    *size = sleigh_serial_size(&h->dialect->format);
    return SLEIGH_OK;
}

SleighStatus sleigh_host_serialize(SleighHost *h, const char *function, const void *state,
                                   unsigned char *out, size_t size)
{
    const SleighSerialFormat *format = &h->dialect->format;
    const size_t needed = sleigh_serial_size(format);
    const SleighSavedState *s;
    if (state == NULL || out == NULL)
        return sleigh_host_error(h, function, "NULL FMUstate or buffer");
    s = live_state(h, state);
    if (s == NULL) return sleigh_host_error(h, function, "%s", NOT_LIVE);
    if (size < needed)
        return sleigh_host_error(h, function, "buffer of %zu bytes, %zu needed", size, needed);
    sleigh_encode(format, format->owner_code[s->interface], &s->data, out);
    return SLEIGH_OK;
}

/* Why a state of owner code and phase cannot be given to h, or NULL. */
static SleighStatus check_owner_and_phase(SleighHost *h, const char *function, uint32_t owner,
                                          uint32_t phase)
{
    const SleighSerialFormat *format = &h->dialect->format;
    int k, interface = -1;
    for (k = 0; k < SLEIGH_N_INTERFACES; ++k)
        if (format->owner_code[k] == owner) interface = k;
    if (interface < 0)
        return sleigh_host_error(h, function, "a state of no interface type (owner code %u)",
                                 (unsigned)owner);
    if (interface != (int)h->interface)
        return sleigh_host_error(h, function, "a %s state given to a %s instance",
                                 sleigh_interface_name((SleighInterface)interface),
                                 sleigh_interface_name(h->interface));
    if (!sleigh_is_phase(phase, ALL_PHASES))
        return sleigh_host_error(h, function, "invalid phase %u (not one phase)", (unsigned)phase);
    if (!sleigh_is_phase(phase, h->dialect->state_phases[h->interface]))
        return sleigh_host_error(h, function, "a state in %s is not a state of a %s instance",
                                 phase_name(h, phase), sleigh_interface_name(h->interface));
    return SLEIGH_OK;
}

SleighStatus sleigh_host_deserialize(SleighHost *h, const char *function, const unsigned char *in,
                                     size_t size, void **state)
{
    const SleighSerialFormat *format = &h->dialect->format;
    char msg[SLEIGH_MESSAGE_SIZE];
    ModelData data;
    SleighSavedState *s;
    uint32_t owner, phase;
    if (in == NULL || state == NULL)
        return sleigh_host_error(h, function, "NULL buffer or FMUstate");
    if (sleigh_decode_header(format, in, size, &owner, &phase, function, msg))
        return core_error(h, msg);
    if (check_owner_and_phase(h, function, owner, phase) != SLEIGH_OK) return SLEIGH_ERROR;
    if (sleigh_decode_data(format, in, phase, &data, function, msg)) return core_error(h, msg);
    s = state_to_fill(h, function, state);
    if (s == NULL) return SLEIGH_ERROR;
    s->data = data;
    *state = s;
    return SLEIGH_OK;
}

/* ------------------------------------------------- partial derivatives */

SleighStatus sleigh_host_derivatives(SleighHost *h, const char *function, int adjoint,
                                     const unsigned unknowns[], size_t n_unknowns,
                                     const unsigned knowns[], size_t n_knowns,
                                     const double seed[], double sensitivity[])
{
    const size_t n_seed = adjoint ? n_unknowns : n_knowns;
    const size_t n_out = adjoint ? n_knowns : n_unknowns;
    Sensitivities s;
    size_t i, j;
    if ((n_unknowns > 0 && unknowns == NULL) || (n_knowns > 0 && knowns == NULL) ||
        (n_seed > 0 && seed == NULL) || (n_out > 0 && sensitivity == NULL))
        return sleigh_host_error(h, function, "NULL array");
    for (j = 0; j < n_knowns; ++j) {
        const VariableInfo *v = sleigh_find_variable(knowns[j]);
        if (v == NULL || (v->kind != VAR_STATE && v->kind != VAR_INPUT))
            return sleigh_host_error(h, function, "known %u is not a continuous state or input",
                                     knowns[j]);
    }
    for (i = 0; i < n_unknowns; ++i) {
        const VariableInfo *v = sleigh_find_variable(unknowns[i]);
        if (v == NULL || v->kind == VAR_PARAMETER || v->kind == VAR_INPUT)
            return sleigh_host_error(h, function,
                                     "unknown %u is not a derivative, state or output",
                                     unknowns[i]);
    }
    for (i = 0; i < n_seed; ++i)
        if (!isfinite(seed[i]))
            return sleigh_host_error(h, function, "seed %zu for %s is not finite", i,
                                     sleigh_find_variable(adjoint ? unknowns[i] : knowns[i])->name);
    sleigh_sensitivities(&h->data, &s);
    for (i = 0; i < n_out; ++i) sensitivity[i] = 0.0;
    for (i = 0; i < n_unknowns; ++i)
        for (j = 0; j < n_knowns; ++j) {
            const double partial = sleigh_partial(&s, sleigh_find_variable(unknowns[i]),
                                                  sleigh_find_variable(knowns[j]));
            if (adjoint) sensitivity[j] += seed[i] * partial;
            else sensitivity[i] += partial * seed[j];
        }
    return SLEIGH_OK;
}

SleighStatus sleigh_host_output_derivatives(SleighHost *h, const char *function,
                                            const unsigned vr[], size_t nvr,
                                            const int32_t order[], double value[])
{
    char msg[SLEIGH_MESSAGE_SIZE];
    const ModelData *d = &h->data;
    double deriv[SLEIGH_N_STATES], torque_rate;
    size_t i;
    if (nvr > 0 && (vr == NULL || order == NULL || value == NULL))
        return sleigh_host_error(h, function, "NULL array");
    for (i = 0; i < nvr; ++i)
        if (sleigh_check_output_derivative(vr[i], (int)order[i], function, msg))
            return core_error(h, msg);
    sleigh_state_derivatives(d, deriv);
    /* The input's rate is zero where the input is held (FMI 3.0). */
    torque_rate = sleigh_input_torque_rate(d, d->time) + sleigh_forcing_rate(&d->params, d->time);
    for (i = 0; i < nvr; ++i)
        value[i] = sleigh_output_derivative(d, sleigh_find_variable(vr[i]), deriv, torque_rate);
    return SLEIGH_OK;
}

/* --------------------------------------------------------- co-simulation */

SleighStatus sleigh_host_do_step(SleighHost *h, const char *function, double t, double step,
                                 double *last_successful_time)
{
    char msg[SLEIGH_MESSAGE_SIZE];
    int discarded;
    if (sleigh_check_step(&h->data, t, step, function, msg)) return core_error(h, msg);
    sleigh_host_log(h, SLEIGH_OK, LOG_CALLS, "%s: t = %.17g, h = %.17g", function, t, step);
    discarded = sleigh_step(&h->data, t, step, h->dialect->discard_restores_step_start, &h->stats,
                            function, msg);
    if (last_successful_time != NULL) *last_successful_time = h->data.last_successful_time;
    if (discarded) {
        if (last_successful_time != NULL) *last_successful_time = h->data.time;
        sleigh_host_log(h, SLEIGH_DISCARD, LOG_STATUS_DISCARD, "%s", msg);
        return SLEIGH_DISCARD;
    }
    return SLEIGH_OK;
}

SleighStatus sleigh_host_set_input_derivatives(SleighHost *h, const char *function,
                                               const unsigned vr[], size_t nvr,
                                               const int32_t order[], const double value[])
{
    ModelData *d = &h->data;
    size_t i;
    if (nvr > 0 && (vr == NULL || order == NULL || value == NULL))
        return sleigh_host_error(h, function, "NULL array");
    for (i = 0; i < nvr; ++i) {
        const VariableInfo *v = sleigh_find_variable(vr[i]);
        if (v == NULL || v->kind != VAR_INPUT)
            return sleigh_host_error(h, function, "value reference %u is not an input", vr[i]);
        if (order[i] != 1 && order[i] != 2)
            return sleigh_host_error(h, function, "order %d of %s not supported (1 or 2)",
                                     (int)order[i], v->name);
        if (!isfinite(value[i]))
            return sleigh_host_error(h, function,
                                     "derivative %d of %s = %g is not finite; nothing was set",
                                     (int)order[i], v->name, value[i]);
    }
    if (nvr > 0 && d->input_time != d->time) {
        /* Re-expand the polynomial about the current time before replacing
         * one of its coefficients. */
        d->tau = sleigh_input_torque(d, d->time);
        d->tau_rate = sleigh_input_torque_rate(d, d->time);
        d->input_time = d->time;
    }
    for (i = 0; i < nvr; ++i) {
        if (order[i] == 1) d->tau_rate = value[i];
        else d->tau_accel = value[i];
    }
    return SLEIGH_OK;
}

/* -------------------------------------------------------- model exchange */

SleighStatus sleigh_host_set_time(SleighHost *h, const char *function, double time)
{
    if (!isfinite(time)) return sleigh_host_error(h, function, "time %g is not finite", time);
    h->data.time = time;
    return SLEIGH_OK;
}

static SleighStatus check_vector(SleighHost *h, const char *function, const void *x, size_t nx)
{
    if (x == NULL) return sleigh_host_error(h, function, "array is NULL");
    if (nx != SLEIGH_N_STATES)
        return sleigh_host_error(h, function, "%zu states given, the model has %d", nx,
                                 SLEIGH_N_STATES);
    return SLEIGH_OK;
}

SleighStatus sleigh_host_get_vector(SleighHost *h, const char *function, SleighStateVector which,
                                    double x[], size_t nx)
{
    size_t i;
    if (check_vector(h, function, x, nx) != SLEIGH_OK) return SLEIGH_ERROR;
    if (which == SLEIGH_GET_DERIVATIVES) {
        sleigh_state_derivatives(&h->data, x);
        return SLEIGH_OK;
    }
    for (i = 0; i < nx; ++i) x[i] = which == SLEIGH_GET_STATES ? h->data.state[i] : 1.0;
    return SLEIGH_OK;
}

SleighStatus sleigh_host_set_states(SleighHost *h, const char *function, const double x[],
                                    size_t nx)
{
    size_t i;
    if (check_vector(h, function, x, nx) != SLEIGH_OK) return SLEIGH_ERROR;
    for (i = 0; i < nx; ++i)
        if (!isfinite(x[i]))
            return sleigh_host_error(h, function, "%s = %g is not finite; nothing was set",
                                     sleigh_state_name((int)i), x[i]);
    for (i = 0; i < nx; ++i) h->data.state[i] = x[i];
    return SLEIGH_OK;
}

SleighStatus sleigh_host_event_indicators(SleighHost *h, const char *function, size_t ni)
{
    if (ni != 0) return sleigh_host_error(h, function, "%zu event indicators, the model has none", ni);
    return SLEIGH_OK;
}

SleighStatus sleigh_host_check_outputs(SleighHost *h, const char *function, int outputs_given)
{
    if (!outputs_given) return sleigh_host_error(h, function, "NULL output argument");
    return SLEIGH_OK;
}

SleighStatus sleigh_host_completed_integrator_step(SleighHost *h, const char *function,
                                                   int outputs_given)
{
    if (!outputs_given) return sleigh_host_error(h, function, "NULL output argument");
    h->data.last_successful_time = h->data.time;
    return SLEIGH_OK;
}
