/*
 * The FMI-version-independent core of one FMU instance, shared by the FMI
 * 2.0 and FMI 3.0 glue (fmi2_glue.c, fmi3_glue.c) through sleigh_plant.c:
 * the instance's data and phase, the variable registry, reading and setting
 * values, the FMU-state serialisation codec, partial derivatives and the
 * co-simulation step.  No FMI types and
 * no globals but constant tables: every function works on the ModelData it
 * is given.  Functions that can refuse return 0 on success, else nonzero
 * with the complete message (prefixed by the calling FMI function's name)
 * in msg; the glue logs it and translates the status.
 */
#ifndef SLEIGH_INSTANCE_H
#define SLEIGH_INSTANCE_H

#include <stddef.h>
#include <stdint.h>

#include "dopri54.h"
#include "sleigh_host.h"
#include "sleigh_model.h"
#include "sleigh_variables.h"

/* Phases, the names of things per FMI version, log categories and
 * SLEIGH_MESSAGE_SIZE (the size of the message buffers the functions below
 * fill) are the generic host layer's. */

/* ----------------------------------------------------- variable registry */

typedef struct {
    unsigned vr;
    const char *name;
    VariableKind kind;
    size_t slot;
} VariableInfo;

const VariableInfo *sleigh_find_variable(unsigned vr);
const char *sleigh_state_name(int state_index);

/* -------------------------------------------------------------- the data */

/* Everything that defines the model's state at one instant.  Plain values
 * only (no pointers), so an FMU state is a copy of it and serialisation
 * writes its fields one by one in a fixed, versioned format.  The input is
 * a Taylor polynomial
 *   tau(t) = tau + tau_rate (t - input_time) + tau_accel (t - input_time)^2 / 2;
 * FMI 3.0 has no input derivatives, so there tau_rate = tau_accel = 0. */
typedef struct {
    unsigned phase;
    double time;
    double state[SLEIGH_N_STATES];
    double sensitivity[SLEIGH_N_SENSITIVITIES]; /* Phi (sleigh_model.h): the identity at the
                                                 * end of initialisation, integrated with the
                                                 * state when params.sensitivities is 1 */
    double tau, tau_rate, tau_accel, input_time;
    SleighParameters params;
    double step_hint;             /* integrator's proposed next step, s */
    double last_successful_time;  /* s */
} ModelData;

void sleigh_reset_data(ModelData *d);
double sleigh_input_torque(const ModelData *d, double time);
double sleigh_input_torque_rate(const ModelData *d, double time);
/* The state derivatives at d->time. */
void sleigh_state_derivatives(const ModelData *d, double deriv[SLEIGH_N_STATES]);
double sleigh_real_value(const ModelData *d, const VariableInfo *v);

/* Why v cannot be set in d's phase, or NULL. */
const char *sleigh_set_refusal(const SleighDialect *dialect, const ModelData *d,
                               const VariableInfo *v);
/* Whether vr can be set to value now. */
int sleigh_check_set_real(const SleighDialect *dialect, const ModelData *d, unsigned vr,
                          double value, const char *function, char msg[SLEIGH_MESSAGE_SIZE]);
/* Sets a checked variable; a new input value starts a new Taylor polynomial. */
void sleigh_set_real(ModelData *d, const VariableInfo *v, double value);

/* Parameters valid and states finite: enter next_phase. */
int sleigh_exit_initialization(ModelData *d, unsigned next_phase, const char *function,
                               char msg[SLEIGH_MESSAGE_SIZE]);

/* ------------------------------------------------- partial derivatives */

typedef struct {
    double jac[SLEIGH_N_STATES][SLEIGH_N_STATES], jac_tau[SLEIGH_N_STATES];
    double grad_energy[SLEIGH_N_STATES], grad_force[SLEIGH_N_STATES], force_tau;
} Sensitivities;

void sleigh_sensitivities(const ModelData *d, Sensitivities *s);

/* d unknown / d known; unknown: state, derivative or output; known: state
 * or input. */
double sleigh_partial(const Sensitivities *s, const VariableInfo *unknown,
                      const VariableInfo *known);

/* Whether the first-order derivative of vr can be given (order: asked). */
int sleigh_check_output_derivative(unsigned vr, int order, const char *function,
                                   char msg[SLEIGH_MESSAGE_SIZE]);
/* d v / dt of a checked output; deriv: the state derivatives, torque_rate:
 * d(tau_total)/dt. */
double sleigh_output_derivative(const ModelData *d, const VariableInfo *v,
                                const double deriv[SLEIGH_N_STATES], double torque_rate);

/* --------------------------------------------------------- co-simulation */

/* Whether a step of size h from t is acceptable now (changes nothing). */
int sleigh_check_step(const ModelData *d, double t, double h, const char *function,
                      char msg[SLEIGH_MESSAGE_SIZE]);
/* Integrates a checked step.  Nonzero: discarded, msg says why; with
 * restore, *d is as before the call (FMI 3.0's fmi3Discard), else the
 * state is at the last good time and the phase is PHASE_STEP_FAILED. */
int sleigh_step(ModelData *d, double t, double h, int restore, DopriStats *stats,
                const char *function, char msg[SLEIGH_MESSAGE_SIZE]);

/* The integrator's first-same-as-last stage kept between steps (not part of an FMU state):
 * f at the end of the last successful step and the model data it was computed from.  A
 * step starting from bit for bit the same time, state, input and parameters uses it instead
 * of evaluating f again (the same numbers: f is a pure function of them), e.g. each of the
 * 256 doSteps of a sampled period. */
typedef struct {
    ModelData key;
    DopriFsal fsal;
} SleighFsalCache;

/* sleigh_step with cache (may be NULL). */
int sleigh_step_cached(ModelData *d, double t, double h, int restore, DopriStats *stats,
                       SleighFsalCache *cache, const char *function,
                       char msg[SLEIGH_MESSAGE_SIZE]);

/* --------------------------------------------------------- serialisation */

/*
 * Serialised format, version 2, all integers and doubles little-endian:
 *   magic (4 bytes) | u32 version | u32 total size | u32 owner type | u32 phase |
 *   n x f64 (IEEE 754 bits) | u64 FNV-1a of all bytes before it
 * The doubles: time, the states, the four sensitivities (Phi row-major), the input (tau alone, or with input
 * derivatives tau, tau_rate, tau_accel, input_time), the parameters (in the
 * order of the parameter table, sleigh_parameters.h),
 * step_hint, last_successful_time.
 */
typedef struct {
    char magic[4];         /* "CSLG" (FMI 2.0), "CSL3" (FMI 3.0) */
    int input_derivatives; /* 1: the whole Taylor polynomial of the input */
    uint32_t owner_code[2]; /* the owner field of a model-exchange, a co-simulation state */
} SleighSerialFormat;

size_t sleigh_serial_size(const SleighSerialFormat *format);
/* out: sleigh_serial_size(format) bytes. */
void sleigh_encode(const SleighSerialFormat *format, uint32_t owner, const ModelData *d,
                   unsigned char *out);
/* Size, magic, version, size field and checksum; the owner type and phase. */
int sleigh_decode_header(const SleighSerialFormat *format, const unsigned char *in, size_t size,
                         uint32_t *owner, uint32_t *phase, const char *function,
                         char msg[SLEIGH_MESSAGE_SIZE]);
/* The fields of a checked buffer into *d, with phase; all finite and, if
 * initialised, valid parameters. */
int sleigh_decode_data(const SleighSerialFormat *format, const unsigned char *in, uint32_t phase,
                       ModelData *d, const char *function, char msg[SLEIGH_MESSAGE_SIZE]);

#endif
