/* The native master of the harness: a Gauss-Seidel or Jacobi co-simulation of N FMI 2.0 or
 * FMI 3.0 co-simulation instances over a list of connections, on a communication grid, in one
 * call.  Built by ./build.sh into harness/data/ (package data); called once per run from
 * harness/native/master.py through ctypes with the instances' FMI function pointers
 * (resolved from the libraries fmpy loaded) and component pointers.  It steps `sleigh turn`
 * (the plant and the controller FMU) and `sleigh system --master harness` (any SSP).
 *
 * Gauss-Seidel (exchange 0), at each communication point t_k:
 *   the connections in dependency order (the order of the caller's list, except that a
 *   connection whose source output has direct feedthrough comes after every connection
 *   into its source; none exists: an algebraic loop, a bad argument): read the source's
 *   output (fmi2GetReal, and with `derivatives` fmi2GetRealOutputDerivatives of orders 1
 *   and 2), write it into the target (fmi2SetReal, fmi2SetRealInputDerivatives);
 *   each instance's recorded outputs go into row k right after the last read of one of its
 *   outputs (so the row holds the values its connections carried: the plant's before the
 *   controller's tau is set), or after the whole exchange if none of its outputs is read;
 *   if k < count - 1: fmi2DoStep(instance, t_k, t_{k+1} - t_k) for every instance in order.
 *   The inputs at t_k are those of t_k: the exchange error of a step is that of the input
 *   held (or extrapolated by the derivatives) over the step, O(h) held, O(h^3) with
 *   derivatives of orders 1 and 2.
 * Jacobi (exchange 1; libcosim's and fmpy's): every output read after initialisation and
 * recorded (row 0); then per step: every connection's last read value written, every
 * instance stepped, every output read and recorded (row k + 1).  The inputs over
 * [t_k, t_{k+1}] are the outputs at t_k of their sources, read before any of them stepped;
 * an output with feedthrough (the controller's tau) was computed from inputs of t_{k-1}, so
 * the feedback comes a step late on top of the hold: O(h) too.
 * An FMI 3.0 instance (api->fmi_version 3) is called through fmi3GetFloat64 /
 * fmi3SetFloat64 / fmi3GetOutputDerivatives / fmi3DoStep (an early return or a request to
 * terminate is a Discard of the step: there is no event mode here); FMI 3.0 has no input
 * derivatives, so a connection with derivatives into one is a bad argument.
 *
 * Every count, index and pointer from the caller is checked before any FMI call (a bad one
 * returns SLEIGH_MASTER_BAD_ARGUMENT with a message, nothing is read or written out of
 * bounds).  The first FMI call returning fmi2Discard or worse stops the loop: the status,
 * the instance, the call, the point index and its time go into *failure and the status is
 * returned (the FMU's own message went to its logger, i.e. to the harness).
 */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "master.h"

SLEIGH_MASTER_EXPORT int sleigh_master_abi(void) { return SLEIGH_MASTER_ABI; }

static int fail(SleighMasterFailure *failure, int status, long instance, int call, size_t point,
                double time, const char *format, ...) {
    va_list arguments;
    failure->status = status;
    failure->instance = (int)instance;
    failure->call = call;
    failure->point = point;
    failure->time = time;
    va_start(arguments, format);
    vsnprintf(failure->message, sizeof failure->message, format, arguments);
    va_end(arguments);
    return status;
}

#define BAD(...) fail(failure, SLEIGH_MASTER_BAD_ARGUMENT, -1, CALL_ARGUMENTS, 0, 0.0, __VA_ARGS__)

/* The caller's arguments, all of them, before any FMI call. */
static int check_arguments(const SleighMasterInstance *instances, size_t instance_count,
                           const SleighMasterConnection *connections, size_t connection_count,
                           int exchange, const double *grid, size_t count,
                           SleighMasterFailure *failure) {
    size_t i, k;
    if (instance_count == 0 || instance_count > SLEIGH_MASTER_MAX_INSTANCES)
        return BAD("instance_count %zu is outside 1..%d", instance_count,
                   SLEIGH_MASTER_MAX_INSTANCES);
    if (instances == NULL) return BAD("instances is NULL");
    if (connection_count > SLEIGH_MASTER_MAX_CONNECTIONS)
        return BAD("connection_count %zu is above %d", connection_count,
                   SLEIGH_MASTER_MAX_CONNECTIONS);
    if (connection_count > 0 && connections == NULL) return BAD("connections is NULL");
    if (exchange != SLEIGH_GAUSS_SEIDEL && exchange != SLEIGH_JACOBI)
        return BAD("exchange %d is neither 0 (Gauss-Seidel) nor 1 (Jacobi)", exchange);
    if (count == 0) return BAD("the grid is empty");
    if (grid == NULL) return BAD("grid is NULL");
    if (count > SIZE_MAX / 2 / (connection_count + 1) ||
        count > SIZE_MAX / sizeof(double) / SLEIGH_MASTER_MAX_RECORDED)
        return BAD("count %zu is too large", count);
    for (k = 0; k < count; ++k) {
        if (!isfinite(grid[k])) return BAD("grid[%zu] = %g is not finite", k, grid[k]);
        if (k > 0 && !(grid[k] > grid[k - 1]))
            return BAD("grid[%zu] = %.17g is not after grid[%zu] = %.17g", k, grid[k], k - 1,
                       grid[k - 1]);
    }
    for (i = 0; i < instance_count; ++i) {
        const SleighMasterInstance *in = &instances[i];
        if (in->api == NULL) return BAD("instance %zu: api is NULL", i);
        if (in->api->fmi_version == 2) {
            if (in->api->set_real == NULL || in->api->get_real == NULL || in->api->do_step == NULL)
                return BAD("instance %zu: fmi2SetReal, fmi2GetReal or fmi2DoStep is NULL", i);
        } else if (in->api->fmi_version == 3) {
            if (in->api->set_float64 == NULL || in->api->get_float64 == NULL ||
                in->api->do_step3 == NULL)
                return BAD("instance %zu: fmi3SetFloat64, fmi3GetFloat64 or fmi3DoStep is NULL", i);
        } else {
            return BAD("instance %zu: fmi_version %d is neither 2 nor 3", i, in->api->fmi_version);
        }
        if (in->recorded_count > SLEIGH_MASTER_MAX_RECORDED)
            return BAD("instance %zu: recorded_count %zu is above %d", i, in->recorded_count,
                       SLEIGH_MASTER_MAX_RECORDED);
        if (in->recorded_count > 0 && (in->recorded == NULL || in->record == NULL))
            return BAD("instance %zu: recorded or record is NULL", i);
        if (in->recorded_integer_count > SLEIGH_MASTER_MAX_RECORDED)
            return BAD("instance %zu: recorded_integer_count %zu is above %d", i,
                       in->recorded_integer_count, SLEIGH_MASTER_MAX_RECORDED);
        if (in->recorded_integer_count > 0 &&
            (in->recorded_integers == NULL || in->integer_record == NULL ||
             (in->api->fmi_version == 2 ? in->api->get_integer == NULL
                                        : in->api->get_int32 == NULL)))
            return BAD("instance %zu: recorded_integers, integer_record or fmi%dGet%s is NULL", i,
                       in->api->fmi_version, in->api->fmi_version == 2 ? "Integer" : "Int32");
    }
    for (i = 0; i < connection_count; ++i) {
        const SleighMasterConnection *c = &connections[i];
        if (c->source >= instance_count || c->target >= instance_count)
            return BAD("connection %zu: instance %zu -> %zu, but there are %zu instances", i,
                       c->source, c->target, instance_count);
        if (c->derivatives) {
            const SleighMasterApi *source = instances[c->source].api;
            const SleighMasterApi *target = instances[c->target].api;
            if (target->fmi_version == 3)
                return BAD("connection %zu: derivatives into FMI 3.0 instance %zu (FMI 3.0 has "
                           "no input derivatives)", i, c->target);
            if ((source->fmi_version == 2 ? source->get_output_derivatives == NULL
                                          : source->get_output_derivatives3 == NULL) ||
                target->set_input_derivatives == NULL)
                return BAD("connection %zu: derivatives without the source's output derivatives "
                           "or fmi2SetRealInputDerivatives", i);
        }
    }
    return 0;
}

/* The Gauss-Seidel order into order[] (see the top); 0, or BAD for an algebraic loop. */
static int gauss_seidel_order(const SleighMasterConnection *connections, size_t n,
                              size_t instance_count, size_t *order, unsigned char *taken,
                              size_t *pending_into, SleighMasterFailure *failure) {
    size_t placed, i;
    memset(pending_into, 0, instance_count * sizeof *pending_into);
    memset(taken, 0, n);
    for (i = 0; i < n; ++i) pending_into[connections[i].target] += 1;
    for (placed = 0; placed < n; ++placed) {
        for (i = 0; i < n; ++i) {
            const SleighMasterConnection *c = &connections[i];
            if (taken[i]) continue;
            /* ready: no feedthrough, or every connection into its source placed (one from
             * its own output into its own input, with feedthrough, never is) */
            if (!c->feedthrough || pending_into[c->source] == 0) break;
        }
        if (i == n)
            return BAD("the connections form an algebraic loop through direct feedthrough: "
                       "no Gauss-Seidel order exists");
        taken[i] = 1;
        pending_into[connections[i].target] -= 1;
        order[placed] = i;
    }
    return 0;
}

typedef struct {
    const SleighMasterInstance *instances;
    size_t instance_count;
    const SleighMasterConnection *connections;
    size_t connection_count;
    double *values;          /* connection_count: the last value read */
    double *rates;           /* connection_count x 2: the last derivatives read */
    double *derivative_record;
    SleighMasterFailure *failure;
} Loop;

#define FMI(expression, instance, call, k, t)                                          \
    do {                                                                               \
        int status_ = (expression);                                                    \
        if (status_ >= (int)fmi2Discard)                                               \
            return fail(loop->failure, status_, (long)(instance), call, k, t,     \
                        "instance %zu: call %d returned status %d", (size_t)(instance), \
                        call, (int)status_);                                           \
    } while (0)

static const fmi2Integer ORDERS[2] = {1, 2};
static const fmi3Int32 ORDERS3[2] = {1, 2};

/* The calls by FMI version; the status values of FMI 2.0 and 3.0 are the same numbers. */
static int get_values(const SleighMasterInstance *in, const fmi2ValueReference *vr, size_t n,
                      double *values) {
    return in->api->fmi_version == 2
               ? (int)in->api->get_real(in->component, vr, n, values)
               : (int)in->api->get_float64(in->component, vr, n, values, n);
}

/* fmi2Integer is int, which is 32 bits wherever this library is built (checked here). */
typedef char integer_is_32_bits[sizeof(fmi2Integer) == sizeof(int32_t) ? 1 : -1];

static int get_integers(const SleighMasterInstance *in, size_t k) {
    const size_t n = in->recorded_integer_count;
    int32_t *row = in->integer_record + k * n;
    return in->api->fmi_version == 2
               ? (int)in->api->get_integer(in->component, in->recorded_integers, n,
                                           (fmi2Integer *)row)
               : (int)in->api->get_int32(in->component, in->recorded_integers, n, row, n);
}

static int set_values(const SleighMasterInstance *in, const fmi2ValueReference *vr, size_t n,
                      const double *values) {
    return in->api->fmi_version == 2
               ? (int)in->api->set_real(in->component, vr, n, values)
               : (int)in->api->set_float64(in->component, vr, n, values, n);
}

static int get_rates(const SleighMasterInstance *in, const fmi2ValueReference *vr,
                     double *values) {
    return in->api->fmi_version == 2
               ? (int)in->api->get_output_derivatives(in->component, vr, 2, ORDERS, values)
               : (int)in->api->get_output_derivatives3(in->component, vr, 2, ORDERS3, values, 2);
}

/* fmi3DoStep's early return or request to terminate is a failure (Discard) of the step:
 * the master has no event mode to go to. */
static int do_step(const SleighMasterInstance *in, double t, double h) {
    fmi3Boolean event = fmi3False, terminate = fmi3False, early = fmi3False;
    fmi3Float64 last = t;
    int status;
    if (in->api->fmi_version == 2) return (int)in->api->do_step(in->component, t, h, fmi2True);
    status = (int)in->api->do_step3(in->component, t, h, fmi3True, &event, &terminate, &early,
                                    &last);
    if (status < (int)fmi2Discard && (terminate || early)) return (int)fmi2Discard;
    return status;
}

static int read_connection(const Loop *loop, size_t j, size_t k, double t) {
    const SleighMasterConnection *c = &loop->connections[j];
    const SleighMasterInstance *s = &loop->instances[c->source];
    FMI(get_values(s, &c->source_vr, 1, &loop->values[j]), c->source, CALL_GET_REAL, k, t);
    if (c->derivatives) {
        const fmi2ValueReference twice[2] = {c->source_vr, c->source_vr};
        FMI(get_rates(s, twice, &loop->rates[2 * j]), c->source, CALL_GET_OUTPUT_DERIVATIVES,
            k, t);
    }
    if (loop->derivative_record != NULL) {
        double *row = loop->derivative_record + (k * loop->connection_count + j) * 2;
        row[0] = c->derivatives ? loop->rates[2 * j] : 0.0;
        row[1] = c->derivatives ? loop->rates[2 * j + 1] : 0.0;
    }
    return 0;
}

static int write_connection(const Loop *loop, size_t j, size_t k, double t) {
    const SleighMasterConnection *c = &loop->connections[j];
    const SleighMasterInstance *d = &loop->instances[c->target];
    FMI(set_values(d, &c->target_vr, 1, &loop->values[j]), c->target, CALL_SET_REAL, k, t);
    if (c->derivatives) {
        const fmi2ValueReference twice[2] = {c->target_vr, c->target_vr};
        FMI((int)d->api->set_input_derivatives(d->component, twice, 2, ORDERS,
                                               &loop->rates[2 * j]),
            c->target, CALL_SET_INPUT_DERIVATIVES, k, t);
    }
    return 0;
}

static int record_instance(const Loop *loop, size_t i, size_t k, double t) {
    const SleighMasterInstance *in = &loop->instances[i];
    if (in->recorded_count > 0)
        FMI(get_values(in, in->recorded, in->recorded_count,
                       in->record + k * in->recorded_count), i, CALL_GET_REAL, k, t);
    if (in->recorded_integer_count > 0) FMI(get_integers(in, k), i, CALL_GET_INTEGER, k, t);
    return 0;
}

static int step_all(const Loop *loop, size_t k, double t, double h) {
    size_t i;
    for (i = 0; i < loop->instance_count; ++i) {
        const SleighMasterInstance *in = &loop->instances[i];
        FMI(do_step(in, t, h), i, CALL_DO_STEP, k, t);
    }
    return 0;
}

#define RUN(expression)                   \
    do {                                  \
        int status_ = (expression);       \
        if (status_ != 0) return status_; \
    } while (0)

static int gauss_seidel(const Loop *loop, const size_t *order, const size_t *last_read,
                        const double *grid, size_t count) {
    size_t k, j, i;
    for (k = 0; k < count; ++k) {
        double t = grid[k];
        for (j = 0; j < loop->connection_count; ++j) {
            size_t c = order[j];
            RUN(read_connection(loop, c, k, t));
            /* an instance whose last read this was: its row now */
            if (last_read[loop->connections[c].source] == j)
                RUN(record_instance(loop, loop->connections[c].source, k, t));
            RUN(write_connection(loop, c, k, t));
        }
        for (i = 0; i < loop->instance_count; ++i)
            if (last_read[i] == SIZE_MAX) RUN(record_instance(loop, i, k, t));
        if (k + 1 < count) RUN(step_all(loop, k, t, grid[k + 1] - t));
    }
    return 0;
}

static int jacobi(const Loop *loop, const double *grid, size_t count) {
    size_t k, j, i;
    for (k = 0; k < count; ++k) {
        double t = grid[k];
        if (k > 0) {
            double previous = grid[k - 1];
            for (j = 0; j < loop->connection_count; ++j)
                RUN(write_connection(loop, j, k - 1, previous));
            RUN(step_all(loop, k - 1, previous, t - previous));
        }
        for (j = 0; j < loop->connection_count; ++j) RUN(read_connection(loop, j, k, t));
        for (i = 0; i < loop->instance_count; ++i) RUN(record_instance(loop, i, k, t));
    }
    return 0;
}

SLEIGH_MASTER_EXPORT int sleigh_master_run(
    const SleighMasterInstance *instances, size_t instance_count,
    const SleighMasterConnection *connections, size_t connection_count, int exchange,
    const double *grid, size_t count, double *derivative_record, SleighMasterFailure *failure) {
    size_t order_size = connection_count > 0 ? connection_count : 1;
    size_t *order = NULL, *pending_into = NULL, last_read[SLEIGH_MASTER_MAX_INSTANCES];
    unsigned char *taken = NULL;
    double *buffer = NULL;
    size_t i, j;
    int status;
    Loop loop;

    if (failure == NULL) return SLEIGH_MASTER_BAD_ARGUMENT;
    memset(failure, 0, sizeof *failure);
    failure->instance = -1;
    failure->call = -1;
    status = check_arguments(instances, instance_count, connections, connection_count, exchange,
                             grid, count, failure);
    if (status != 0) return status;
    failure->time = grid[0];
    order = malloc(order_size * sizeof *order);
    pending_into = malloc(instance_count * sizeof *pending_into);
    taken = malloc(order_size);
    buffer = calloc(order_size * 3, sizeof *buffer);
    if (order == NULL || pending_into == NULL || taken == NULL || buffer == NULL) {
        status = BAD("out of memory");
        goto done;
    }
    for (j = 0; j < connection_count; ++j) order[j] = j;
    if (exchange == SLEIGH_GAUSS_SEIDEL) {
        status = gauss_seidel_order(connections, connection_count, instance_count, order, taken,
                                    pending_into, failure);
        if (status != 0) goto done;
    }
    for (i = 0; i < instance_count; ++i) last_read[i] = SIZE_MAX;
    for (j = 0; j < connection_count; ++j) last_read[connections[order[j]].source] = j;
    loop.instances = instances;
    loop.instance_count = instance_count;
    loop.connections = connections;
    loop.connection_count = connection_count;
    loop.values = buffer;
    loop.rates = buffer + order_size;
    loop.derivative_record = derivative_record;
    loop.failure = failure;
    status = exchange == SLEIGH_GAUSS_SEIDEL
                 ? gauss_seidel(&loop, order, last_read, grid, count)
                 : jacobi(&loop, grid, count);
done:
    free(order);
    free(pending_into);
    free(taken);
    free(buffer);
    return status;
}
