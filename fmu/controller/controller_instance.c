/* The controller's host layer (see controller_instance.h). */
#include "controller_instance.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "controller_variables.h"

#define MESSAGE_SIZE 1024
#define NAME_ROOM 256
#define STATE_VERSION 1u

struct CtrlSavedState {
    CtrlSavedState *next;
    unsigned phase;
    double time, stop_time, theta, omega;
    ControllerParameters params;
    Window window;  /* its own arrays, holding the stored samples */
};

/* ---------------------------------------------------------------- logging */

static void vlog(const CtrlInstance *c, CtrlStatus status, const char *category,
                 const char *function, const char *format, va_list args)
{
    char message[MESSAGE_SIZE];
    size_t used = 0;
    int n;
    if (c->logger == NULL) return;
    if (c->dialect->prefix_instance_name && c->instance_name != NULL) {
        n = snprintf(message, NAME_ROOM, "%s: ", c->instance_name);
        used = n < 0 ? 0 : (size_t)n >= NAME_ROOM ? NAME_ROOM - 1 : (size_t)n;
    }
    if (function != NULL) {
        n = snprintf(message + used, sizeof message - used, "%s: ", function);
        if (n > 0) used += (size_t)n < sizeof message - used ? (size_t)n : sizeof message - used - 1;
    }
    n = vsnprintf(message + used, sizeof message - used, format, args);
    if (n > 0 && (size_t)n >= sizeof message - used)
        memcpy(message + sizeof message - 7, " [...]", 7);
    c->dialect->emit(c, status, category, message);
}

CtrlStatus ctrl_error(const CtrlInstance *c, const char *function, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vlog(c, CTRL_ERROR, "logStatusError", function, format, args);
    va_end(args);
    return CTRL_ERROR;
}

static void log_call(const CtrlInstance *c, const char *function, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static void log_call(const CtrlInstance *c, const char *function, const char *format, ...)
{
    va_list args;
    if (!c->logging_on) return;
    va_start(args, format);
    vlog(c, CTRL_OK, "logCalls", function, format, args);
    va_end(args);
}

/* ---------------------------------------------------------- lifecycle */

static void clear_run(CtrlInstance *c)
{
    window_free(&c->window, c->release);
    c->time = 0.0;
    c->stop_time = -1.0;
    c->theta = 0.0;
    c->omega = 0.0;
    c->outputs_valid = 0;
}

CtrlInstance *ctrl_instantiate(const CtrlDialect *dialect, const CtrlInstantiation *args)
{
    CtrlInstance *c, refuse;
    size_t length;
    memset(&refuse, 0, sizeof refuse);
    refuse.dialect = dialect;
    refuse.logger = args->logger;
    refuse.environment = args->environment;
    refuse.instance_name = (char *)(args->instance_name ? args->instance_name : "?");
    if (args->instance_name == NULL || args->instance_name[0] == '\0') {
        ctrl_error(&refuse, args->function, "instanceName must be a non-empty string");
        return NULL;
    }
    if (args->token == NULL || strcmp(args->token, dialect->token) != 0) {
        ctrl_error(&refuse, args->function, "%s \"%s\" does not match the model description's %s",
                   dialect->token_name, args->token ? args->token : "(null)", dialect->token);
        return NULL;
    }
    c = (CtrlInstance *)args->allocate(1, sizeof *c);
    length = strlen(args->instance_name) + 1;
    if (c != NULL) c->instance_name = (char *)args->allocate(length, 1);
    if (c == NULL || c->instance_name == NULL) {
        if (c != NULL) args->release(c);
        ctrl_error(&refuse, args->function, "out of memory");
        return NULL;
    }
    memcpy(c->instance_name, args->instance_name, length);
    c->dialect = dialect;
    c->logger = args->logger;
    c->environment = args->environment;
    c->allocate = args->allocate;
    c->release = args->release;
    c->logging_on = args->logging_on != 0;
    c->phase = CPHASE_INSTANTIATED;
    c->states = NULL;
    window_init(&c->window);
    controller_default_parameters(&c->params);
    clear_run(c);
    return c;
}

static void free_saved(ControllerRelease release, CtrlSavedState *s)
{
    window_free(&s->window, release);
    release(s);
}

void ctrl_free(CtrlInstance *c)
{
    ControllerRelease release;
    if (c == NULL) return;
    release = c->release;
    while (c->states != NULL) {
        CtrlSavedState *next = c->states->next;
        free_saved(release, c->states);
        c->states = next;
    }
    window_free(&c->window, release);
    release(c->instance_name);
    release(c);
}

static const char *phase_name(unsigned phase)
{
    switch (phase) {
    case CPHASE_INSTANTIATED: return "instantiated";
    case CPHASE_INITIALIZATION: return "initialization mode";
    case CPHASE_STEP: return "step mode";
    default: return "terminated";
    }
}

CtrlInstance *ctrl_enter(void *instance, const char *function, unsigned allowed)
{
    CtrlInstance *c = (CtrlInstance *)instance;
    if (c == NULL) return NULL;
    if ((c->phase & allowed) == 0) {
        ctrl_error(c, function, "not allowed in %s", phase_name(c->phase));
        return NULL;
    }
    return c;
}

CtrlStatus ctrl_set_debug_logging(CtrlInstance *c, const char *function, int on, size_t n,
                                  const char *const categories[])
{
    static const char *const known[] = {"logStatusError", "logCalls"};
    size_t i, j;
    if (n > 0 && categories == NULL) return ctrl_error(c, function, "categories is NULL");
    for (i = 0; i < n; ++i) {
        int found = 0;
        if (categories[i] == NULL) return ctrl_error(c, function, "category %zu is NULL", i);
        for (j = 0; j < sizeof known / sizeof known[0]; ++j)
            if (strcmp(categories[i], known[j]) == 0) found = 1;
        if (!found) return ctrl_error(c, function, "unknown log category \"%s\"", categories[i]);
    }
    c->logging_on = on != 0;
    return CTRL_OK;
}

CtrlStatus ctrl_setup(CtrlInstance *c, const char *function, double start_time,
                      int stop_time_defined, double stop_time)
{
    if (!isfinite(start_time)) return ctrl_error(c, function, "startTime must be finite, got %g", start_time);
    if (stop_time_defined && !(isfinite(stop_time) && stop_time > start_time))
        return ctrl_error(c, function, "stopTime (%g) must be finite and after startTime (%g)",
                          stop_time, start_time);
    c->time = start_time;
    c->stop_time = stop_time_defined ? stop_time : -1.0;
    c->outputs_valid = 0;
    return CTRL_OK;
}

CtrlStatus ctrl_exit_initialization(CtrlInstance *c, const char *function)
{
    const char *problem = controller_check_parameters(&c->params);
    if (problem != NULL) return ctrl_error(c, function, "%s", problem);
    c->phase = CPHASE_STEP;
    return CTRL_OK;
}

CtrlStatus ctrl_terminate(CtrlInstance *c)
{
    c->phase = CPHASE_TERMINATED;
    return CTRL_OK;
}

CtrlStatus ctrl_reset(CtrlInstance *c)
{
    clear_run(c);
    controller_default_parameters(&c->params);
    c->phase = CPHASE_INSTANTIATED;
    return CTRL_OK;
}

/* ------------------------------------------------------------ get and set */

static CtrlStatus update_outputs(CtrlInstance *c, const char *function)
{
    if (c->outputs_valid) return CTRL_OK;
    if (window_reserve(&c->window, c->allocate, c->release) != 0)
        return ctrl_error(c, function, "out of memory (sample window of %llu samples)",
                          (unsigned long long)window_stored(&c->window));
    controller_evaluate(&c->window, &c->params, c->time, c->theta, c->omega, c->stop_time,
                        &c->outputs);
    c->outputs_valid = 1;
    return CTRL_OK;
}

static double *real_parameter(ControllerParameters *p, unsigned vr)
{
    switch (vr) {
    case CVR_FORCING_AMPLITUDE: return &p->forcing_amplitude;
    case CVR_FORCING_FREQUENCY: return &p->forcing_frequency;
    case CVR_FORCING_PHASE: return &p->forcing_phase;
    case CVR_KI: return &p->ki;
    case CVR_KP: return &p->kp;
    case CVR_KD: return &p->kd;
    case CVR_TORQUE_LIMIT: return &p->torque_limit;
    case CVR_TURN_TIME: return &p->turn_time;
    case CVR_HEADING_BEFORE: return &p->heading_before;
    case CVR_HEADING_AFTER: return &p->heading_after;
    case CVR_COMMUNICATION_STEP: return &p->communication_step;
    default: return NULL;
    }
}

static int is_output(unsigned vr) { return vr >= CVR_TAU && vr <= CVR_FEEDFORWARD_TORQUE; }
static int is_input(unsigned vr) { return vr == CVR_THETA || vr == CVR_OMEGA; }

CtrlStatus ctrl_get_real(CtrlInstance *c, const char *function, const unsigned vr[], size_t nvr,
                         double value[])
{
    size_t i;
    int need_outputs = 0;
    ControllerParameters scratch = c->params;
    if (nvr > 0 && (vr == NULL || value == NULL))
        return ctrl_error(c, function, "vr or value is NULL with nvr = %zu", nvr);
    for (i = 0; i < nvr; ++i) {
        if (is_output(vr[i])) need_outputs = 1;
        else if (vr[i] == CVR_TIME && c->dialect->has_time_variable) continue;
        else if (!is_input(vr[i]) && real_parameter(&scratch, vr[i]) == NULL)
            return ctrl_error(c, function, "no Real variable has value reference %u", vr[i]);
    }
    if (need_outputs && update_outputs(c, function) != CTRL_OK) return CTRL_ERROR;
    for (i = 0; i < nvr; ++i) {
        const ControllerOutputs *o = &c->outputs;
        switch (vr[i]) {
        case CVR_THETA: value[i] = c->theta; break;
        case CVR_OMEGA: value[i] = c->omega; break;
        case CVR_TAU: value[i] = o->tau; break;
        case CVR_THETA_MEAN: value[i] = o->theta_mean; break;
        case CVR_HEADING_TORQUE: value[i] = o->heading_torque; break;
        case CVR_THETA_REFERENCE: value[i] = o->theta_reference; break;
        case CVR_FEEDFORWARD_TORQUE: value[i] = o->feedforward_torque; break;
        case CVR_TIME: value[i] = c->time; break;
        default: value[i] = *real_parameter(&c->params, vr[i]); break;
        }
    }
    return CTRL_OK;
}

CtrlStatus ctrl_set_real(CtrlInstance *c, const char *function, const unsigned vr[], size_t nvr,
                         const double value[])
{
    size_t i;
    ControllerParameters next = c->params;
    double theta = c->theta, omega = c->omega;
    const char *problem;
    if (nvr > 0 && (vr == NULL || value == NULL))
        return ctrl_error(c, function, "vr or value is NULL with nvr = %zu", nvr);
    for (i = 0; i < nvr; ++i) {
        double *target = real_parameter(&next, vr[i]);
        if (is_input(vr[i])) {
            if (c->phase == CPHASE_TERMINATED)
                return ctrl_error(c, function, "an input cannot be set after termination");
            if (!isfinite(value[i]))
                return ctrl_error(c, function, "%s must be finite, got %g",
                                  vr[i] == CVR_THETA ? "theta" : "omega", value[i]);
            if (vr[i] == CVR_THETA) theta = value[i];
            else omega = value[i];
        } else if (target != NULL) {
            if (c->phase != CPHASE_INSTANTIATED && c->phase != CPHASE_INITIALIZATION)
                return ctrl_error(c, function, "parameter %u is fixed: it can only be set before "
                                  "initialization ends", vr[i]);
            *target = value[i];
        } else if (is_output(vr[i])) {
            return ctrl_error(c, function, "value reference %u is an output (not settable)", vr[i]);
        } else if (vr[i] == CVR_TIME && c->dialect->has_time_variable) {
            return ctrl_error(c, function, "time (value reference %u) is not settable", vr[i]);
        } else {
            return ctrl_error(c, function, "no Real variable has value reference %u", vr[i]);
        }
    }
    problem = controller_check_parameters(&next);
    if (problem != NULL) return ctrl_error(c, function, "%s", problem);
    c->params = next;
    c->theta = theta;
    c->omega = omega;
    c->outputs_valid = 0;
    return CTRL_OK;
}

CtrlStatus ctrl_get_integer(CtrlInstance *c, const char *function, const unsigned vr[],
                            size_t nvr, int32_t value[])
{
    size_t i;
    if (nvr > 0 && (vr == NULL || value == NULL))
        return ctrl_error(c, function, "vr or value is NULL with nvr = %zu", nvr);
    for (i = 0; i < nvr; ++i)
        if (vr[i] != CVR_LAW) return ctrl_error(c, function, "no Integer variable has value reference %u", vr[i]);
    for (i = 0; i < nvr; ++i) value[i] = (int32_t)c->params.law;
    return CTRL_OK;
}

CtrlStatus ctrl_set_integer(CtrlInstance *c, const char *function, const unsigned vr[],
                            size_t nvr, const int32_t value[])
{
    size_t i;
    ControllerParameters next = c->params;
    const char *problem;
    if (nvr > 0 && (vr == NULL || value == NULL))
        return ctrl_error(c, function, "vr or value is NULL with nvr = %zu", nvr);
    for (i = 0; i < nvr; ++i) {
        if (vr[i] != CVR_LAW) return ctrl_error(c, function, "no Integer variable has value reference %u", vr[i]);
        if (c->phase != CPHASE_INSTANTIATED && c->phase != CPHASE_INITIALIZATION)
            return ctrl_error(c, function, "parameter law is fixed: it can only be set before "
                              "initialization ends");
        next.law = (int)value[i];
    }
    problem = controller_check_parameters(&next);
    if (problem != NULL) return ctrl_error(c, function, "%s, got %d", problem, next.law);
    c->params = next;
    c->outputs_valid = 0;
    return CTRL_OK;
}

CtrlStatus ctrl_no_such_variables(CtrlInstance *c, const char *function, const char *type,
                                  const unsigned vr[], size_t nvr, const void *values)
{
    if (nvr == 0) return CTRL_OK;
    if (vr == NULL || values == NULL)
        return ctrl_error(c, function, "vr or value is NULL with nvr = %zu", nvr);
    return ctrl_error(c, function, "no %s variable has value reference %u", type, vr[0]);
}

CtrlStatus ctrl_output_derivatives(CtrlInstance *c, const char *function, const unsigned vr[],
                                   size_t nvr, const int32_t order[], double value[])
{
    size_t i;
    if (nvr > 0 && (vr == NULL || order == NULL || value == NULL))
        return ctrl_error(c, function, "vr, order or value is NULL with nvr = %zu", nvr);
    for (i = 0; i < nvr; ++i) {
        if (vr[i] != CVR_TAU)
            return ctrl_error(c, function, "only tau (value reference %u) has output derivatives, "
                              "not %u", (unsigned)CVR_TAU, vr[i]);
        if (order[i] < 1 || order[i] > 2)
            return ctrl_error(c, function, "order must be 1 or 2 (maxOutputDerivativeOrder), got %d",
                              (int)order[i]);
    }
    if (update_outputs(c, function) != CTRL_OK) return CTRL_ERROR;
    for (i = 0; i < nvr; ++i) value[i] = order[i] == 1 ? c->outputs.tau_rate : c->outputs.tau_accel;
    return CTRL_OK;
}

CtrlStatus ctrl_do_step(CtrlInstance *c, const char *function, double t, double step)
{
    double tolerance = 1e-9 * (fabs(c->time) > 1.0 ? fabs(c->time) : 1.0);
    if (!isfinite(t) || fabs(t - c->time) > tolerance)
        return ctrl_error(c, function, "currentCommunicationPoint %.17g is not the instance's time %.17g",
                          t, c->time);
    if (!(isfinite(step) && step > 0.0))
        return ctrl_error(c, function, "communicationStepSize must be finite and > 0, got %g", step);
    if (!isfinite(c->time + step) || !(c->time + step > c->time))
        return ctrl_error(c, function, "t + h = %g + %g is not a later finite time", c->time, step);
    if (window_reserve(&c->window, c->allocate, c->release) != 0)
        return ctrl_error(c, function, "out of memory (sample window of %llu samples)",
                          (unsigned long long)window_stored(&c->window));
    controller_commit(&c->window, &c->params, c->time, c->theta, c->omega);
    log_call(c, function, "sample (t = %.17g, theta = %.17g, omega = %.17g), step %.17g", c->time,
             c->theta, c->omega, step);
    c->time = c->time + step;
    c->outputs_valid = 0;
    return CTRL_OK;
}

/* ---------------------------------------------------------------- FMU state */

static CtrlSavedState *find_state(const CtrlInstance *c, const void *state, CtrlSavedState ***link)
{
    CtrlSavedState **p;
    for (p = (CtrlSavedState **)&c->states; *p != NULL; p = &(*p)->next)
        if ((const void *)*p == state) {
            if (link != NULL) *link = p;
            return *p;
        }
    return NULL;
}

/* Copies the stored samples of src into dst (its own exact-size arrays). */
static int copy_window(Window *dst, const Window *src, ControllerAllocate allocate,
                       ControllerRelease release)
{
    uint64_t k;
    Window fresh = *src; /* counters and sums; arrays of its own, room for base .. n */
    fresh.capacity = 0;
    fresh.t = fresh.v = fresh.s = fresh.w = NULL;
    if (window_reserve(&fresh, allocate, release) != 0) return -1;
    for (k = src->base; k < src->n; ++k) {
        uint64_t from = k & (src->capacity - 1u), to = k & (fresh.capacity - 1u);
        fresh.t[to] = src->t[from];
        fresh.v[to] = src->v[from];
        fresh.s[to] = src->s[from];
        fresh.w[to] = src->w[from];
    }
    window_free(dst, release);
    *dst = fresh;
    return 0;
}

CtrlStatus ctrl_get_state(CtrlInstance *c, const char *function, void **state)
{
    CtrlSavedState *s;
    if (state == NULL) return ctrl_error(c, function, "FMUstate is NULL");
    if (*state != NULL) {
        s = find_state(c, *state, NULL);
        if (s == NULL) return ctrl_error(c, function, "*FMUstate is not a state of this instance");
    } else {
        s = (CtrlSavedState *)c->allocate(1, sizeof *s);
        if (s == NULL) return ctrl_error(c, function, "out of memory");
        window_init(&s->window);
        s->next = NULL;
    }
    if (copy_window(&s->window, &c->window, c->allocate, c->release) != 0) {
        if (*state == NULL) free_saved(c->release, s);
        return ctrl_error(c, function, "out of memory");
    }
    s->phase = c->phase;
    s->time = c->time;
    s->stop_time = c->stop_time;
    s->theta = c->theta;
    s->omega = c->omega;
    s->params = c->params;
    if (*state == NULL) {
        s->next = c->states;
        c->states = s;
        *state = s;
    }
    return CTRL_OK;
}

CtrlStatus ctrl_set_state(CtrlInstance *c, const char *function, const void *state)
{
    const CtrlSavedState *s = find_state(c, state, NULL);
    if (s == NULL) return ctrl_error(c, function, "FMUstate is not a state of this instance");
    if (copy_window(&c->window, &s->window, c->allocate, c->release) != 0)
        return ctrl_error(c, function, "out of memory");
    c->phase = s->phase;
    c->time = s->time;
    c->stop_time = s->stop_time;
    c->theta = s->theta;
    c->omega = s->omega;
    c->params = s->params;
    c->outputs_valid = 0;
    return CTRL_OK;
}

CtrlStatus ctrl_free_state(CtrlInstance *c, const char *function, void **state)
{
    CtrlSavedState **link = NULL, *s;
    if (state == NULL) return ctrl_error(c, function, "FMUstate is NULL");
    if (*state == NULL) return CTRL_OK;
    s = find_state(c, *state, &link);
    if (s == NULL) return ctrl_error(c, function, "*FMUstate is not a state of this instance");
    *link = s->next;
    free_saved(c->release, s);
    *state = NULL;
    return CTRL_OK;
}

/* The serialised layout: 4 words (magic, version, phase, law), 15 doubles
 * (time, stop_time, theta, omega, the 11 real parameters), 4 counters
 * (base, n, first, since_anchor), 4 doubles (t0, v0, sum, compensation),
 * then per stored sample t, v, s, w.  Host byte order. */
#define N_REAL_PARAMETERS 11
#define HEADER_SIZE (4 * 4 + (4 + N_REAL_PARAMETERS) * 8 + 4 * 8 + 4 * 8)
#define SAMPLE_SIZE (4 * 8)

static const unsigned REAL_PARAMETER_VRS[N_REAL_PARAMETERS] = {
    CVR_FORCING_AMPLITUDE, CVR_FORCING_FREQUENCY, CVR_FORCING_PHASE, CVR_KI, CVR_KP, CVR_KD,
    CVR_TORQUE_LIMIT, CVR_TURN_TIME, CVR_HEADING_BEFORE, CVR_HEADING_AFTER, CVR_COMMUNICATION_STEP};

static size_t serialized_size(const CtrlSavedState *s)
{
    return HEADER_SIZE + (size_t)(s->window.n - s->window.base) * SAMPLE_SIZE;
}

CtrlStatus ctrl_state_size(CtrlInstance *c, const char *function, const void *state, size_t *size)
{
    const CtrlSavedState *s = find_state(c, state, NULL);
    if (s == NULL) return ctrl_error(c, function, "FMUstate is not a state of this instance");
    if (size == NULL) return ctrl_error(c, function, "size is NULL");
    *size = serialized_size(s);
    return CTRL_OK;
}

static unsigned char *put(unsigned char *p, const void *x, size_t n)
{
    memcpy(p, x, n);
    return p + n;
}

static const unsigned char *take(const unsigned char *p, void *x, size_t n)
{
    memcpy(x, p, n);
    return p + n;
}

CtrlStatus ctrl_serialize(CtrlInstance *c, const char *function, const void *state,
                          unsigned char *out, size_t size)
{
    const CtrlSavedState *s = find_state(c, state, NULL);
    uint32_t words[4];
    uint64_t counters[4], k;
    double reals[4 + N_REAL_PARAMETERS], sums[4];
    ControllerParameters params;
    int i;
    if (s == NULL) return ctrl_error(c, function, "FMUstate is not a state of this instance");
    if (out == NULL) return ctrl_error(c, function, "serializedState is NULL");
    if (size != serialized_size(s))
        return ctrl_error(c, function, "size %zu is not the state's serialized size %zu", size,
                          serialized_size(s));
    params = s->params;
    words[0] = c->dialect->state_magic;
    words[1] = STATE_VERSION;
    words[2] = s->phase;
    words[3] = (uint32_t)(int32_t)params.law;
    reals[0] = s->time;
    reals[1] = s->stop_time;
    reals[2] = s->theta;
    reals[3] = s->omega;
    for (i = 0; i < N_REAL_PARAMETERS; ++i) reals[4 + i] = *real_parameter(&params, REAL_PARAMETER_VRS[i]);
    counters[0] = s->window.base;
    counters[1] = s->window.n;
    counters[2] = s->window.cursor.first;
    counters[3] = s->window.cursor.since_anchor;
    sums[0] = s->window.t0;
    sums[1] = s->window.v0;
    sums[2] = s->window.cursor.sum;
    sums[3] = s->window.cursor.compensation;
    out = put(out, words, sizeof words);
    out = put(out, reals, sizeof reals);
    out = put(out, counters, sizeof counters);
    out = put(out, sums, sizeof sums);
    for (k = s->window.base; k < s->window.n; ++k) {
        uint64_t j = k & (s->window.capacity - 1u);
        double sample[4];
        sample[0] = s->window.t[j];
        sample[1] = s->window.v[j];
        sample[2] = s->window.s[j];
        sample[3] = s->window.w[j];
        out = put(out, sample, sizeof sample);
    }
    return CTRL_OK;
}

CtrlStatus ctrl_deserialize(CtrlInstance *c, const char *function, const unsigned char *in,
                            size_t size, void **state)
{
    uint32_t words[4];
    uint64_t counters[4], stored, k;
    double reals[4 + N_REAL_PARAMETERS], sums[4], previous = -HUGE_VAL;
    const unsigned char *p = in, *samples;
    CtrlSavedState *s;
    const char *problem;
    int i;
    if (in == NULL || state == NULL) return ctrl_error(c, function, "serializedState or FMUstate is NULL");
    if (size < HEADER_SIZE) return ctrl_error(c, function, "%zu bytes are too few for a state (at least %d)",
                                              size, HEADER_SIZE);
    p = take(p, words, sizeof words);
    p = take(p, reals, sizeof reals);
    p = take(p, counters, sizeof counters);
    p = take(p, sums, sizeof sums);
    samples = p;
    if (words[0] != c->dialect->state_magic || words[1] != STATE_VERSION)
        return ctrl_error(c, function, "not a serialized state of this FMU (magic or version)");
    if (words[2] != CPHASE_INSTANTIATED && words[2] != CPHASE_INITIALIZATION &&
        words[2] != CPHASE_STEP && words[2] != CPHASE_TERMINATED)
        return ctrl_error(c, function, "bad phase %u in the serialized state", (unsigned)words[2]);
    {
        ControllerParameters params;
        params.law = (int)(int32_t)words[3];
        for (i = 0; i < N_REAL_PARAMETERS; ++i) *real_parameter(&params, REAL_PARAMETER_VRS[i]) = reals[4 + i];
        problem = controller_check_parameters(&params);
        if (problem != NULL) return ctrl_error(c, function, "serialized state: %s", problem);
    }
    for (i = 0; i < 4; ++i)
        if (!isfinite(reals[i]) || !isfinite(sums[i]))
            return ctrl_error(c, function, "serialized state: a non-finite time, input or sum");
    if (counters[1] < counters[0] || counters[2] > counters[1] ||
        counters[0] != (counters[2] > 0 ? counters[2] - 1 : 0))
        return ctrl_error(c, function, "serialized state: inconsistent sample counters");
    stored = counters[1] - counters[0];
    if (stored > (size - HEADER_SIZE) / SAMPLE_SIZE || size != HEADER_SIZE + stored * SAMPLE_SIZE)
        return ctrl_error(c, function, "%zu bytes do not hold the %llu samples the state names", size,
                          (unsigned long long)stored);
    for (k = 0; k < stored; ++k) {
        double sample[4];
        take(samples + k * SAMPLE_SIZE, sample, sizeof sample);
        if (!isfinite(sample[0]) || !isfinite(sample[1]) || !isfinite(sample[2]) || !isfinite(sample[3]) ||
            !(sample[0] > previous))
            return ctrl_error(c, function, "serialized state: sample %llu is not finite or not later",
                              (unsigned long long)(counters[0] + k));
        previous = sample[0];
    }
    if (stored > 0 && !(reals[0] > previous))
        return ctrl_error(c, function, "serialized state: the time is not after the last sample");
    s = (CtrlSavedState *)c->allocate(1, sizeof *s);
    if (s == NULL) return ctrl_error(c, function, "out of memory");
    window_init(&s->window);
    s->window.base = counters[0];
    s->window.n = counters[1];
    if (window_reserve(&s->window, c->allocate, c->release) != 0) {
        free_saved(c->release, s);
        return ctrl_error(c, function, "out of memory");
    }
    for (k = 0; k < stored; ++k) {
        double sample[4];
        uint64_t j = (counters[0] + k) & (s->window.capacity - 1u);
        take(samples + k * SAMPLE_SIZE, sample, sizeof sample);
        s->window.t[j] = sample[0];
        s->window.v[j] = sample[1];
        s->window.s[j] = sample[2];
        s->window.w[j] = sample[3];
    }
    s->window.cursor.first = counters[2];
    s->window.cursor.since_anchor = counters[3];
    s->window.t0 = sums[0];
    s->window.v0 = sums[1];
    s->window.cursor.sum = sums[2];
    s->window.cursor.compensation = sums[3];
    s->phase = words[2];
    s->time = reals[0];
    s->stop_time = reals[1];
    s->theta = reals[2];
    s->omega = reals[3];
    s->params.law = (int)(int32_t)words[3];
    for (i = 0; i < N_REAL_PARAMETERS; ++i) *real_parameter(&s->params, REAL_PARAMETER_VRS[i]) = reals[4 + i];
    s->next = c->states;
    c->states = s;
    *state = s;
    return CTRL_OK;
}
