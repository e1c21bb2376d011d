/*
 * The Chaplygin sleigh as a model of the generic host layer; see
 * sleigh_plant.h.  No FMI types, no mutable global.
 */
#include <math.h>
#include <string.h>

#include "sleigh_plant.h"

#define P(h) sleigh_plant(h)
#define PLANT_DIALECT(h) ((const SleighPlantDialect *)(h)->dialect->model_dialect)

SleighPlant *sleigh_plant(SleighHost *h) { return (SleighPlant *)h; }

/* A message the instance core composed (already prefixed). */
static SleighStatus core_error(const SleighHost *h, const char msg[SLEIGH_MESSAGE_SIZE])
{
    sleigh_host_log(h, SLEIGH_ERROR, LOG_STATUS_ERROR, "%s", msg);
    return SLEIGH_ERROR;
}

/* ------------------------------------------------ the model's hooks */

static void plant_init(SleighHost *h) { h->phase = &P(h)->data.phase; }

static void plant_reset(SleighHost *h)
{
    sleigh_reset_data(&P(h)->data);
    memset(&P(h)->stats, 0, sizeof P(h)->stats);
    P(h)->fsal.fsal.valid = 0;
}

/* An FMU state: a copy of the model data. */
static int plant_save(SleighHost *h, void *payload)
{
    *(ModelData *)payload = P(h)->data;
    return 0;
}

static int plant_restore(SleighHost *h, const void *payload)
{
    P(h)->data = *(const ModelData *)payload;
    return 0;
}

static size_t plant_serial_size(const SleighHost *h, const void *payload)
{
    (void)payload;
    return sleigh_serial_size(&((const SleighPlantDialect *)h->dialect->model_dialect)->format);
}

static SleighStatus plant_encode(SleighHost *h, const char *function, SleighInterface interface,
                                 const void *payload, unsigned char *out, size_t size)
{
    const SleighSerialFormat *format = &PLANT_DIALECT(h)->format;
    const size_t needed = sleigh_serial_size(format);
    if (size < needed)
        return sleigh_host_error(h, function, "buffer of %zu bytes, %zu needed", size, needed);
    sleigh_encode(format, format->owner_code[interface], (const ModelData *)payload, out);
    return SLEIGH_OK;
}

/* Why a state of owner code and phase cannot be given to h, or NULL. */
static SleighStatus check_owner_and_phase(SleighHost *h, const char *function, uint32_t owner,
                                          uint32_t phase)
{
    const SleighSerialFormat *format = &PLANT_DIALECT(h)->format;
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
    if (!sleigh_is_phase(phase, SLEIGH_ALL_PHASES))
        return sleigh_host_error(h, function, "invalid phase %u (not one phase)", (unsigned)phase);
    if (!sleigh_is_phase(phase, PLANT_DIALECT(h)->state_phases[h->interface]))
        return sleigh_host_error(h, function, "a state in %s is not a state of a %s instance",
                                 sleigh_phase_name(&h->dialect->names, phase),
                                 sleigh_interface_name(h->interface));
    return SLEIGH_OK;
}

static SleighStatus plant_decode(SleighHost *h, const char *function, const unsigned char *in,
                                 size_t size, void *payload)
{
    const SleighSerialFormat *format = &PLANT_DIALECT(h)->format;
    char msg[SLEIGH_MESSAGE_SIZE];
    uint32_t owner, phase;
    if (sleigh_decode_header(format, in, size, &owner, &phase, function, msg))
        return core_error(h, msg);
    if (check_owner_and_phase(h, function, owner, phase) != SLEIGH_OK) return SLEIGH_ERROR;
    if (sleigh_decode_data(format, in, phase, (ModelData *)payload, function, msg))
        return core_error(h, msg);
    return SLEIGH_OK;
}

/* ---------------------------------------------------------- lifecycle */

SleighStatus sleigh_plant_start(SleighHost *h, const char *function, int tolerance_defined,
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
    if (tolerance_defined) P(h)->data.params.rel_tol = tolerance;
    P(h)->data.time = start_time;
    P(h)->data.input_time = start_time;
    P(h)->data.last_successful_time = start_time;
    return SLEIGH_OK;
}

SleighStatus sleigh_plant_exit_initialization(SleighHost *h, const char *function)
{
    char msg[SLEIGH_MESSAGE_SIZE];
    if (sleigh_exit_initialization(&P(h)->data, h->interface == SLEIGH_CS ? PHASE_STEP : PHASE_EVENT,
                                   function, msg))
        return core_error(h, msg);
    return SLEIGH_OK;
}

SleighStatus sleigh_plant_terminate(SleighHost *h)
{
    sleigh_host_log(h, SLEIGH_OK, LOG_STATISTICS,
                    "integrator statistics: %ld right-hand-side evaluations, %ld accepted and %ld "
                    "rejected steps up to t = %.17g", P(h)->stats.rhs_evaluations,
                    P(h)->stats.accepted_steps, P(h)->stats.rejected_steps, P(h)->data.time);
    P(h)->data.phase = PHASE_TERMINATED;
    return SLEIGH_OK;
}

/* ------------------------------------------------------------ get and set */

static int is_time(const SleighHost *h, unsigned vr)
{
    return h->dialect->has_time_variable && vr == h->dialect->time_vr;
}

SleighStatus sleigh_plant_get_real(SleighHost *h, const char *function, const unsigned vr[],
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
        value[i] = is_time(h, vr[i]) ? P(h)->data.time
                                     : sleigh_real_value(&P(h)->data, sleigh_find_variable(vr[i]));
    return SLEIGH_OK;
}

SleighStatus sleigh_plant_set_real(SleighHost *h, const char *function, const unsigned vr[],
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
        if (sleigh_check_set_real(&h->dialect->names, &P(h)->data, vr[i], value[i], function, msg))
            return core_error(h, msg);
    }
    for (i = 0; i < nvr; ++i) sleigh_set_real(&P(h)->data, sleigh_find_variable(vr[i]), value[i]);
    return SLEIGH_OK;
}

/* ------------------------------------------------- partial derivatives */

SleighStatus sleigh_plant_derivatives(SleighHost *h, const char *function, int adjoint,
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
    sleigh_sensitivities(&P(h)->data, &s);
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

SleighStatus sleigh_plant_output_derivatives(SleighHost *h, const char *function,
                                             const unsigned vr[], size_t nvr,
                                             const int32_t order[], double value[])
{
    char msg[SLEIGH_MESSAGE_SIZE];
    const ModelData *d = &P(h)->data;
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

SleighStatus sleigh_plant_do_step(SleighHost *h, const char *function, double t, double step,
                                  double *last_successful_time)
{
    char msg[SLEIGH_MESSAGE_SIZE];
    int discarded;
    if (sleigh_check_step(&P(h)->data, t, step, function, msg)) return core_error(h, msg);
    sleigh_host_log(h, SLEIGH_OK, LOG_CALLS, "%s: t = %.17g, h = %.17g", function, t, step);
    discarded = sleigh_step_cached(&P(h)->data, t, step, PLANT_DIALECT(h)->discard_restores_step_start,
                                   &P(h)->stats, &P(h)->fsal, function, msg);
    if (last_successful_time != NULL) *last_successful_time = P(h)->data.last_successful_time;
    if (discarded) {
        if (last_successful_time != NULL) *last_successful_time = P(h)->data.time;
        sleigh_host_log(h, SLEIGH_DISCARD, LOG_STATUS_DISCARD, "%s", msg);
        return SLEIGH_DISCARD;
    }
    return SLEIGH_OK;
}

SleighStatus sleigh_plant_set_input_derivatives(SleighHost *h, const char *function,
                                                const unsigned vr[], size_t nvr,
                                                const int32_t order[], const double value[])
{
    ModelData *d = &P(h)->data;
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

SleighStatus sleigh_plant_set_time(SleighHost *h, const char *function, double time)
{
    if (!isfinite(time)) return sleigh_host_error(h, function, "time %g is not finite", time);
    P(h)->data.time = time;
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

SleighStatus sleigh_plant_get_vector(SleighHost *h, const char *function, SleighStateVector which,
                                     double x[], size_t nx)
{
    size_t i;
    if (check_vector(h, function, x, nx) != SLEIGH_OK) return SLEIGH_ERROR;
    if (which == SLEIGH_GET_DERIVATIVES) {
        sleigh_state_derivatives(&P(h)->data, x);
        return SLEIGH_OK;
    }
    for (i = 0; i < nx; ++i) x[i] = which == SLEIGH_GET_STATES ? P(h)->data.state[i] : 1.0;
    return SLEIGH_OK;
}

SleighStatus sleigh_plant_set_states(SleighHost *h, const char *function, const double x[],
                                     size_t nx)
{
    size_t i;
    if (check_vector(h, function, x, nx) != SLEIGH_OK) return SLEIGH_ERROR;
    for (i = 0; i < nx; ++i)
        if (!isfinite(x[i]))
            return sleigh_host_error(h, function, "%s = %g is not finite; nothing was set",
                                     sleigh_state_name((int)i), x[i]);
    for (i = 0; i < nx; ++i) P(h)->data.state[i] = x[i];
    return SLEIGH_OK;
}

SleighStatus sleigh_plant_event_indicators(SleighHost *h, const char *function, size_t ni)
{
    if (ni != 0) return sleigh_host_error(h, function, "%zu event indicators, the model has none", ni);
    return SLEIGH_OK;
}

SleighStatus sleigh_plant_completed_integrator_step(SleighHost *h, const char *function,
                                                    int outputs_given)
{
    if (!outputs_given) return sleigh_host_error(h, function, "NULL output argument");
    P(h)->data.last_successful_time = P(h)->data.time;
    return SLEIGH_OK;
}

/* ------------------------------------------------------------ the model */

const SleighModel SLEIGH_PLANT_MODEL = {
    .instance_noun = "FMU instance",
    .interfaces = SLEIGH_INTERFACE_BIT(SLEIGH_ME) | SLEIGH_INTERFACE_BIT(SLEIGH_CS),
    .instance_size = sizeof(SleighPlant), .state_size = sizeof(ModelData),
    .logging_on = SLEIGH_LOG_BIT(LOG_STATUS_WARNING),
    .init = plant_init, .reset = plant_reset, .release = NULL,
    .save = plant_save, .restore = plant_restore, .drop = NULL,
    .serial_size = plant_serial_size, .encode = plant_encode, .decode = plant_decode,
    .start = sleigh_plant_start, .exit_initialization = sleigh_plant_exit_initialization,
    .terminate = sleigh_plant_terminate, .do_step = sleigh_plant_do_step,
    .output_derivatives = sleigh_plant_output_derivatives};
