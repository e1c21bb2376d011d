/*
 * The FMI-version-independent core of one FMU instance; see
 * sleigh_instance.h.  No FMI types, no mutable global.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sleigh_instance.h"

/* ----------------------------------------------------- variable registry */

static const VariableInfo VARIABLES[] = {
#define AS_VARIABLE_INFO(vr_, name_, kind_, slot_) \
    {.vr = vr_, .name = name_, .kind = kind_, .slot = slot_},
    SLEIGH_VARIABLES(AS_VARIABLE_INFO)
#undef AS_VARIABLE_INFO
};
#define N_VARIABLES (sizeof(VARIABLES) / sizeof(VARIABLES[0]))

const VariableInfo *sleigh_find_variable(unsigned vr)
{
    size_t i;
    /* The table starts with value references 0, 1, 2, ... (the input, states, derivatives):
     * those, a shooting's every sample reads, without the search. */
    if (vr < N_VARIABLES && VARIABLES[vr].vr == vr) return &VARIABLES[vr];
    for (i = 0; i < N_VARIABLES; ++i)
        if (VARIABLES[i].vr == vr) return &VARIABLES[i];
    return NULL;
}

/* The states follow the input in the table, in state order. */
const char *sleigh_state_name(int state_index)
{
    return VARIABLES[1 + state_index].name;
}

static double *parameter_slot(SleighParameters *p, size_t offset)
{
    return (double *)((char *)p + offset);
}

/* ------------------------------------------------------------ model data */

static void identity_sensitivity(ModelData *d)
{
    d->sensitivity[0] = 1.0;
    d->sensitivity[1] = 0.0;
    d->sensitivity[2] = 0.0;
    d->sensitivity[3] = 1.0;
}

void sleigh_reset_data(ModelData *d)
{
    memset(d, 0, sizeof *d);
    d->phase = PHASE_INSTANTIATED;
    sleigh_default_parameters(&d->params);
    identity_sensitivity(d);
}

double sleigh_input_torque(const ModelData *d, double time)
{
    const double dt = time - d->input_time;
    if (d->tau_rate == 0.0 && d->tau_accel == 0.0) return d->tau;
    return d->tau + dt * (d->tau_rate + 0.5 * dt * d->tau_accel);
}

double sleigh_input_torque_rate(const ModelData *d, double time)
{
    return d->tau_rate + (time - d->input_time) * d->tau_accel;
}

static void rhs(void *context, double time, const double *state, double *derivative)
{
    const ModelData *d = (const ModelData *)context;
    sleigh_derivatives(&d->params, time, state, sleigh_input_torque(d, time), derivative);
}

/* The state and, after it, the sensitivities (SLEIGH_N_STATES + SLEIGH_N_SENSITIVITIES). */
static void rhs_with_sensitivities(void *context, double time, const double *state,
                                   double *derivative)
{
    const ModelData *d = (const ModelData *)context;
    sleigh_derivatives(&d->params, time, state, sleigh_input_torque(d, time), derivative);
    sleigh_variational_derivatives(&d->params, state, state + SLEIGH_N_STATES,
                                   derivative + SLEIGH_N_STATES);
}

void sleigh_state_derivatives(const ModelData *d, double deriv[SLEIGH_N_STATES])
{
    sleigh_derivatives(&d->params, d->time, d->state, sleigh_input_torque(d, d->time), deriv);
}

double sleigh_real_value(const ModelData *d, const VariableInfo *v)
{
    double deriv[SLEIGH_N_STATES];
    const double tau = sleigh_input_torque(d, d->time);
    switch (v->kind) {
    case VAR_INPUT: return d->tau;
    case VAR_STATE: return d->state[v->slot];
    case VAR_DERIVATIVE:
        sleigh_derivatives(&d->params, d->time, d->state, tau, deriv);
        return deriv[v->slot];
    case VAR_OUTPUT:
        if (v->slot == OUTPUT_KINETIC_ENERGY) return sleigh_kinetic_energy(&d->params, d->state);
        if (v->slot >= OUTPUT_SENSITIVITY) return d->sensitivity[v->slot - OUTPUT_SENSITIVITY];
        return sleigh_constraint_force(&d->params, d->time, d->state, tau);
    case VAR_PARAMETER: return *parameter_slot((SleighParameters *)&d->params, v->slot);
    }
    return NAN;
}

const char *sleigh_set_refusal(const SleighDialect *dialect, const ModelData *d,
                               const VariableInfo *v)
{
    const unsigned phase = d->phase;
    switch (v->kind) {
    case VAR_INPUT:
        if (phase & (SLEIGH_BEFORE_INIT_PHASES | PHASE_STEP | PHASE_EVENT | PHASE_CONTINUOUS)) return NULL;
        return dialect->input_refusal;
    case VAR_STATE:
        if (phase & SLEIGH_BEFORE_INIT_PHASES) return NULL;
        return "an output can only be set (as a start value) before initialization ends";
    case VAR_PARAMETER:
        if (phase & SLEIGH_BEFORE_INIT_PHASES) return NULL;
        return "a fixed parameter cannot be set after initialization";
    case VAR_DERIVATIVE:
    case VAR_OUTPUT: return "a calculated variable cannot be set";
    }
    return "unknown variable kind";
}

int sleigh_check_set_real(const SleighDialect *dialect, const ModelData *d, unsigned vr,
                          double value, const char *function, char msg[SLEIGH_MESSAGE_SIZE])
{
    const VariableInfo *v = sleigh_find_variable(vr);
    const char *refusal;
    if (v == NULL) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE, "%s: no %s variable has value reference %u", function,
                 dialect->real_type, vr);
        return 1;
    }
    refusal = sleigh_set_refusal(dialect, d, v);
    if (refusal != NULL) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE, "%s: %s: %s in %s", function, v->name, refusal,
                 sleigh_phase_name(dialect, d->phase));
        return 1;
    }
    if (!isfinite(value)) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE, "%s: %s = %g is not finite; nothing was set", function,
                 v->name, value);
        return 1;
    }
    return 0;
}

void sleigh_set_real(ModelData *d, const VariableInfo *v, double value)
{
    switch (v->kind) {
    case VAR_INPUT:
        /* A new value starts a new Taylor polynomial: derivatives set
         * earlier belong to the old one. */
        d->tau = value;
        d->tau_rate = 0.0;
        d->tau_accel = 0.0;
        d->input_time = d->time;
        break;
    case VAR_STATE: d->state[v->slot] = value; break;
    case VAR_PARAMETER: *parameter_slot(&d->params, v->slot) = value; break;
    default: break;
    }
}

int sleigh_exit_initialization(ModelData *d, unsigned next_phase, const char *function,
                               char msg[SLEIGH_MESSAGE_SIZE])
{
    const char *problem = sleigh_validate_parameters(&d->params);
    int i;
    if (problem != NULL) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE, "%s: invalid parameter: %s", function, problem);
        return 1;
    }
    for (i = 0; i < SLEIGH_N_STATES; ++i)
        if (!isfinite(d->state[i])) {
            snprintf(msg, SLEIGH_MESSAGE_SIZE, "%s: state %s is not finite", function,
                     sleigh_state_name(i));
            return 1;
        }
    d->step_hint = 0.0;
    d->last_successful_time = d->time;
    identity_sensitivity(d);
    d->phase = next_phase;
    return 0;
}

/* ------------------------------------------------- partial derivatives */

void sleigh_sensitivities(const ModelData *d, Sensitivities *s)
{
    const double tau = sleigh_input_torque(d, d->time);
    sleigh_jacobian(&d->params, d->time, d->state, tau, s->jac, s->jac_tau);
    sleigh_kinetic_energy_gradient(&d->params, d->state, s->grad_energy);
    sleigh_constraint_force_gradient(&d->params, d->state, s->grad_force, &s->force_tau);
}

double sleigh_partial(const Sensitivities *s, const VariableInfo *unknown,
                      const VariableInfo *known)
{
    const int from_tau = known->kind == VAR_INPUT;
    const size_t j = known->slot;
    switch (unknown->kind) {
    case VAR_DERIVATIVE: return from_tau ? s->jac_tau[unknown->slot] : s->jac[unknown->slot][j];
    case VAR_STATE: return (!from_tau && unknown->slot == j) ? 1.0 : 0.0;
    case VAR_OUTPUT:
        if (unknown->slot == OUTPUT_KINETIC_ENERGY) return from_tau ? 0.0 : s->grad_energy[j];
        if (unknown->slot >= OUTPUT_SENSITIVITY) return 0.0; /* a state of its own */
        return from_tau ? s->force_tau : s->grad_force[j];
    default: return 0.0;
    }
}

int sleigh_check_output_derivative(unsigned vr, int order, const char *function,
                                   char msg[SLEIGH_MESSAGE_SIZE])
{
    const VariableInfo *v = sleigh_find_variable(vr);
    if (v == NULL || (v->kind != VAR_STATE && v->kind != VAR_OUTPUT)) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE, "%s: value reference %u is not an output", function, vr);
        return 1;
    }
    if (order != 1) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE,
                 "%s: order %d of %s not supported (maxOutputDerivativeOrder is 1)", function,
                 order, v->name);
        return 1;
    }
    return 0;
}

double sleigh_output_derivative(const ModelData *d, const VariableInfo *v,
                                const double deriv[SLEIGH_N_STATES], double torque_rate)
{
    double grad[SLEIGH_N_STATES], force_tau, sum = 0.0;
    int j;
    if (v->kind == VAR_STATE) {
        sum = deriv[v->slot];
    } else if (v->slot >= OUTPUT_SENSITIVITY) {
        double dphi[SLEIGH_N_SENSITIVITIES];
        if (d->params.sensitivities != 1.0) return 0.0; /* the identity throughout */
        sleigh_variational_derivatives(&d->params, d->state, d->sensitivity, dphi);
        sum = dphi[v->slot - OUTPUT_SENSITIVITY];
    } else if (v->slot == OUTPUT_KINETIC_ENERGY) {
        sleigh_kinetic_energy_gradient(&d->params, d->state, grad);
        for (j = 0; j < SLEIGH_N_STATES; ++j) sum += grad[j] * deriv[j];
    } else {
        sleigh_constraint_force_gradient(&d->params, d->state, grad, &force_tau);
        for (j = 0; j < SLEIGH_N_STATES; ++j) sum += grad[j] * deriv[j];
        sum += force_tau * torque_rate;
    }
    return sum;
}

/* --------------------------------------------------------- co-simulation */

/* Hosts may compute communication points as t0 + n*h rather than by
 * accumulation; accept that much rounding and adopt the host's time. */
static int same_time(double a, double b)
{
    return fabs(a - b) <= 1e-9 * fmax(1.0, fmax(fabs(a), fabs(b)));
}

#ifndef MAX_STEPS_PER_DO_STEP /* the fuzzer lowers it: same code path, less time */
#define MAX_STEPS_PER_DO_STEP 1000000L
#endif

int sleigh_check_step(const ModelData *d, double t, double h, const char *function,
                      char msg[SLEIGH_MESSAGE_SIZE])
{
    const double t_end = t + h;
    if (!isfinite(h) || h <= 0.0) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE, "%s: communicationStepSize %g must be finite and > 0",
                 function, h);
        return 1;
    }
    if (!isfinite(t) || !same_time(t, d->time)) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE,
                 "%s: currentCommunicationPoint %.17g is not the FMU's time %.17g", function, t,
                 d->time);
        return 1;
    }
    if (!isfinite(t_end)) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE,
                 "%s: the step from t = %g by %g ends past the largest double", function, t, h);
        return 1;
    }
    if (!(t_end > t)) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE,
                 "%s: communicationStepSize %g is below the time resolution at t = %g", function,
                 h, t);
        return 1;
    }
    return 0;
}

int sleigh_step(ModelData *d, double t, double h, int restore, DopriStats *stats,
                const char *function, char msg[SLEIGH_MESSAGE_SIZE])
{
    return sleigh_step_cached(d, t, h, restore, stats, NULL, function, msg);
}

/* Whether f is the same function at the same point for a and b: the time, the state, the
 * input's polynomial and the parameters are the same bits. */
static int same_derivative_inputs(const ModelData *a, const ModelData *b)
{
    return memcmp(&a->time, &b->time, sizeof a->time) == 0
           && memcmp(a->state, b->state, sizeof a->state) == 0
           && memcmp(a->sensitivity, b->sensitivity, sizeof a->sensitivity) == 0
           && memcmp(&a->tau, &b->tau, sizeof a->tau) == 0
           && memcmp(&a->tau_rate, &b->tau_rate, sizeof a->tau_rate) == 0
           && memcmp(&a->tau_accel, &b->tau_accel, sizeof a->tau_accel) == 0
           && memcmp(&a->input_time, &b->input_time, sizeof a->input_time) == 0
           && memcmp(&a->params, &b->params, sizeof a->params) == 0;
}

int sleigh_step_cached(ModelData *d, double t, double h, int restore, DopriStats *stats,
                       SleighFsalCache *cache, const char *function,
                       char msg[SLEIGH_MESSAGE_SIZE])
{
    const double t_start = t, t_end = t + h;
    const ModelData before = *d;
    const int with_sensitivities = d->params.sensitivities == 1.0;
    double y[SLEIGH_N_STATES + SLEIGH_N_SENSITIVITIES];
    DopriSettings settings;
    DopriStatus status;
    int i;
    if (d->input_time == d->time) d->input_time = t;
    d->time = t;
    settings.rel_tol = d->params.rel_tol;
    settings.abs_tol = d->params.abs_tol;
    settings.max_steps = MAX_STEPS_PER_DO_STEP;
    settings.error_dim = SLEIGH_N_STATES; /* the sensitivities ride along: the same state */
    if (cache != NULL && cache->fsal.valid && !same_derivative_inputs(&cache->key, d))
        cache->fsal.valid = 0;
    if (with_sensitivities) {
        for (i = 0; i < SLEIGH_N_STATES; ++i) y[i] = d->state[i];
        for (i = 0; i < SLEIGH_N_SENSITIVITIES; ++i) y[SLEIGH_N_STATES + i] = d->sensitivity[i];
        status = dopri54_integrate_fsal(rhs_with_sensitivities, d,
                                        SLEIGH_N_STATES + SLEIGH_N_SENSITIVITIES, &t, t_end, y,
                                        &d->step_hint, &settings, stats,
                                        cache != NULL ? &cache->fsal : NULL);
        for (i = 0; i < SLEIGH_N_STATES; ++i) d->state[i] = y[i];
        for (i = 0; i < SLEIGH_N_SENSITIVITIES; ++i) d->sensitivity[i] = y[SLEIGH_N_STATES + i];
    } else {
        status = dopri54_integrate_fsal(rhs, d, SLEIGH_N_STATES, &t, t_end, d->state,
                                        &d->step_hint, &settings, stats,
                                        cache != NULL ? &cache->fsal : NULL);
    }
    d->time = t;
    d->last_successful_time = t;
    if (cache != NULL && status == DOPRI_SUCCESS) cache->key = *d;
    if (status == DOPRI_SUCCESS) return 0;
    if (restore) {
        *d = before;
        snprintf(msg, SLEIGH_MESSAGE_SIZE,
                 "%s: %s (reached t = %.17g of the step %.17g to %.17g); the FMU is in the same "
                 "state as before the call: retry with a smaller communicationStepSize or "
                 "restore a saved FMU state",
                 function, dopri54_status_message(status), t, t_start, t_end);
        return 1;
    }
    d->phase = PHASE_STEP_FAILED;
    snprintf(msg, SLEIGH_MESSAGE_SIZE,
             "%s: %s; the state is kept at the last good time t = %.17g "
             "(step was %.17g to %.17g)",
             function, dopri54_status_message(status), t, t_start, t_end);
    return 1;
}

/* --------------------------------------------------------- serialisation */

#define SERIAL_VERSION 2u
#define SERIAL_HEADER 20u
#define MAX_SERIAL_DOUBLES (1 + SLEIGH_N_STATES + SLEIGH_N_SENSITIVITIES + 4 + SLEIGH_N_PARAMETERS + 2)

/* Little-endian unsigned integers of `bytes` bytes, whatever the host. */
static void put_le(unsigned char *p, uint64_t v, int bytes)
{
    int i;
    for (i = 0; i < bytes; ++i) p[i] = (unsigned char)(v >> (8 * i));
}
static uint64_t get_le(const unsigned char *p, int bytes)
{
    uint64_t v = 0;
    int i;
    for (i = 0; i < bytes; ++i) v |= (uint64_t)p[i] << (8 * i);
    return v;
}

/* The doubles of ModelData in their serialised order; their number. */
static int serial_fields(const SleighSerialFormat *format, ModelData *d,
                         double *fields[MAX_SERIAL_DOUBLES])
{
    int k = 0, i;
    SleighParameters *p = &d->params;
    fields[k++] = &d->time;
    for (i = 0; i < SLEIGH_N_STATES; ++i) fields[k++] = &d->state[i];
    for (i = 0; i < SLEIGH_N_SENSITIVITIES; ++i) fields[k++] = &d->sensitivity[i];
    fields[k++] = &d->tau;
    if (format->input_derivatives) {
        fields[k++] = &d->tau_rate;
        fields[k++] = &d->tau_accel;
        fields[k++] = &d->input_time;
    }
#define SERIAL_FIELD(arg, vr, name, field, start, type, unit, min, max, causality, variability, \
                     rule, description)                                                        \
    fields[k++] = &p->field;
    SLEIGH_PARAMETERS(SERIAL_FIELD, ~) /* in table order */
#undef SERIAL_FIELD
    fields[k++] = &d->step_hint;
    fields[k++] = &d->last_successful_time;
    return k;
}

static int n_serial_doubles(const SleighSerialFormat *format)
{
    return MAX_SERIAL_DOUBLES - (format->input_derivatives ? 0 : 3);
}

size_t sleigh_serial_size(const SleighSerialFormat *format)
{
    return SERIAL_HEADER + 8u * (size_t)n_serial_doubles(format) + 8u;
}

void sleigh_encode(const SleighSerialFormat *format, uint32_t owner, const ModelData *d,
                   unsigned char *out)
{
    const size_t size = sleigh_serial_size(format);
    double *fields[MAX_SERIAL_DOUBLES];
    ModelData copy = *d;
    int k, n;
    n = serial_fields(format, &copy, fields);
    memcpy(out, format->magic, 4);
    put_le(out + 4, SERIAL_VERSION, 4);
    put_le(out + 8, (uint32_t)size, 4);
    put_le(out + 12, owner, 4);
    put_le(out + 16, (uint32_t)copy.phase, 4);
    for (k = 0; k < n; ++k) {
        uint64_t bits;
        memcpy(&bits, fields[k], 8);
        put_le(out + SERIAL_HEADER + 8u * (unsigned)k, bits, 8);
    }
    put_le(out + size - 8u, sleigh_checksum(out, size - 8u), 8);
}

int sleigh_decode_header(const SleighSerialFormat *format, const unsigned char *in, size_t size,
                         uint32_t *owner, uint32_t *phase, const char *function,
                         char msg[SLEIGH_MESSAGE_SIZE])
{
    const size_t expected = sleigh_serial_size(format);
    if (size != expected) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE, "%s: %zu bytes, a serialized state has %u", function,
                 size, (unsigned)expected);
        return 1;
    }
    if (memcmp(in, format->magic, 4) != 0) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE, "%s: not a serialized state of this FMU", function);
        return 1;
    }
    if ((uint32_t)get_le(in + 4, 4) != SERIAL_VERSION) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE, "%s: format version %u, this FMU reads %u", function,
                 (unsigned)get_le(in + 4, 4), SERIAL_VERSION);
        return 1;
    }
    if ((uint32_t)get_le(in + 8, 4) != expected) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE, "%s: size field %u does not match", function,
                 (unsigned)get_le(in + 8, 4));
        return 1;
    }
    if (get_le(in + expected - 8u, 8) != sleigh_checksum(in, expected - 8u)) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE, "%s: checksum mismatch (corrupted state)", function);
        return 1;
    }
    *owner = (uint32_t)get_le(in + 12, 4);
    *phase = (uint32_t)get_le(in + 16, 4);
    return 0;
}

int sleigh_decode_data(const SleighSerialFormat *format, const unsigned char *in, uint32_t phase,
                       ModelData *d, const char *function, char msg[SLEIGH_MESSAGE_SIZE])
{
    double *fields[MAX_SERIAL_DOUBLES];
    ModelData data;
    const char *problem;
    int k, n;
    memset(&data, 0, sizeof data);
    data.phase = phase;
    n = serial_fields(format, &data, fields);
    for (k = 0; k < n; ++k) {
        const uint64_t bits = get_le(in + SERIAL_HEADER + 8u * (unsigned)k, 8);
        memcpy(fields[k], &bits, 8);
        if (!isfinite(*fields[k])) {
            snprintf(msg, SLEIGH_MESSAGE_SIZE, "%s: field %d is not finite", function, k);
            return 1;
        }
    }
    problem = sleigh_validate_parameters(&data.params);
    if (problem != NULL && (phase & SLEIGH_INITIALIZED_PHASES)) {
        snprintf(msg, SLEIGH_MESSAGE_SIZE, "%s: invalid parameter: %s", function, problem);
        return 1;
    }
    *d = data;
    return 0;
}
