/*
 * The generic host layer behind both FMI versions: everything the FMI 2.0
 * and FMI 3.0 glue (fmi2_glue.c, fmi3_glue.c) do alike, written once.
 * Instantiation and the instance name, the allocator pair, logging through
 * one message buffer, the phase check on entry, integrator statistics, the
 * registry of the FMU states an instance allocated and every FMU-state
 * function, and the bodies of the get/set, initialisation, stepping, model
 * exchange and derivative functions.  No FMI types: each glue describes
 * its version once (a SleighHostDialect), passes its mask (allowed phases
 * and interface) on entry and maps the returned SleighStatus to its own.
 *
 * Every function that can refuse validates all of its arguments first,
 * logs exactly one message (prefixed by the calling FMI function's name)
 * and returns SLEIGH_ERROR, changing nothing.
 */
#ifndef SLEIGH_HOST_H
#define SLEIGH_HOST_H

#include <stddef.h>
#include <stdint.h>

#include "sleigh_instance.h"

/* The numbers of fmi2Status and fmi3Status (each glue checks this at
 * compile time). */
typedef enum { SLEIGH_OK = 0, SLEIGH_WARNING = 1, SLEIGH_DISCARD = 2, SLEIGH_ERROR = 3 } SleighStatus;

typedef enum { SLEIGH_ME = 0, SLEIGH_CS = 1, SLEIGH_N_INTERFACES } SleighInterface;

/* An entry mask: the interface a function belongs to (or any) and the
 * phases it is allowed in. */
#define SLEIGH_ANY_INTERFACE (-1)

/* The phases of each interface's state machine. */
#define SLEIGH_CS_PHASES (BEFORE_INIT_PHASES | PHASE_STEP | PHASE_STEP_FAILED | PHASE_TERMINATED)
#define SLEIGH_ME_PHASES (BEFORE_INIT_PHASES | PHASE_EVENT | PHASE_CONTINUOUS | PHASE_TERMINATED)

typedef struct SleighHost SleighHost;
typedef struct SleighSavedState SleighSavedState;

/* Hands one complete, formatted message to the host's logger. */
typedef void (*SleighEmit)(const SleighHost *host, SleighStatus status, const char *category,
                           const char *message);
typedef void *(*SleighAllocate)(size_t n, size_t size);
typedef void (*SleighRelease)(void *p);
typedef void (*SleighGenericFunction)(void);

/* What one FMI version is, once, in its glue. */
typedef struct {
    SleighDialect names;
    SleighSerialFormat format;
    uint32_t state_magic;                        /* first word of an in-memory FMU state */
    unsigned state_phases[SLEIGH_N_INTERFACES];  /* phases a deserialised state may have */
    int n_log_categories;                        /* the first n of LogCategory */
    int prefix_instance_name;                    /* the logger is not given the name */
    int has_time_variable;                       /* "time" readable at time_vr */
    unsigned time_vr;
    /* fmi3Discard: "the FMU is in the same state as before the call";
     * otherwise (FMI 2.0) the state is kept at the last good time and the
     * instance enters PHASE_STEP_FAILED. */
    int discard_restores_step_start;
    SleighEmit emit;
} SleighHostDialect;

struct SleighHost {
    ModelData data;
    SleighInterface interface;
    const SleighHostDialect *dialect;
    SleighGenericFunction logger; /* the glue's own logger type, cast back by its emit */
    void *environment;
    SleighAllocate allocate;
    SleighRelease release;
    char *instance_name;
    int logging[N_LOG_CATEGORIES];
    DopriStats stats;
    SleighSavedState *states; /* every FMU state this instance allocated and has not freed */
};

/* ---------------------------------------------------------------- logging */

/* printf-style checking of the formats (MinGW: its C99 printf, built with
 * __USE_MINGW_ANSI_STDIO=1). */
#if defined(__MINGW32__)
#define SLEIGH_PRINTF(f, a) __attribute__((format(gnu_printf, f, a)))
#elif defined(__GNUC__)
#define SLEIGH_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define SLEIGH_PRINTF(f, a)
#endif

/* Size of the one message buffer; a longer message is cut, ending in
 * " [...]".  An instance name the logger is not given (FMI 3.0) comes
 * before it, cut at SLEIGH_NAME_ROOM bytes. */
#define SLEIGH_LOG_SIZE SLEIGH_MESSAGE_SIZE
#define SLEIGH_NAME_ROOM 256

void sleigh_host_log(const SleighHost *h, SleighStatus status, LogCategory category,
                     const char *format, ...) SLEIGH_PRINTF(4, 5);
/* Logs "function: ..." in logStatusError; returns SLEIGH_ERROR. */
SleighStatus sleigh_host_error(const SleighHost *h, const char *function, const char *format, ...)
    SLEIGH_PRINTF(3, 4);

const char *sleigh_interface_name(SleighInterface interface);

/* ---------------------------------------------------------- lifecycle */

typedef struct {
    const char *function;
    SleighInterface interface;
    const char *instance_name;
    const char *token;
    int logging_on;
    SleighGenericFunction logger;
    void *environment;
    SleighAllocate allocate;
    SleighRelease release;
} SleighInstantiation;

/* A new instance, or NULL after logging why (through the given logger). */
SleighHost *sleigh_host_instantiate(const SleighHostDialect *dialect,
                                    const SleighInstantiation *args);
/* Logs through a would-be instance's logger (refusals before instantiate). */
void sleigh_host_refuse_instantiation(const SleighHostDialect *dialect,
                                      const SleighInstantiation *args, const char *format, ...)
    SLEIGH_PRINTF(3, 4);
/* Frees the instance and every FMU state it still holds. */
void sleigh_host_free(SleighHost *h);

/* The instance, or NULL (after logging why) when the call is not allowed
 * now: a NULL instance, the wrong interface, a phase outside allowed. */
SleighHost *sleigh_host_enter(void *instance, const char *function, int interface,
                              unsigned allowed);

SleighStatus sleigh_host_set_debug_logging(SleighHost *h, const char *function, int on, size_t n,
                                           const char *const categories[]);
SleighStatus sleigh_host_start(SleighHost *h, const char *function, int tolerance_defined,
                               double tolerance, double start_time, int stop_time_defined,
                               double stop_time);
SleighStatus sleigh_host_exit_initialization(SleighHost *h, const char *function);
SleighStatus sleigh_host_terminate(SleighHost *h);
SleighStatus sleigh_host_reset(SleighHost *h);
/* Moves to phase (a transition the mask has already allowed). */
SleighStatus sleigh_host_enter_phase(SleighHost *h, unsigned phase);

/* ------------------------------------------------------------ get and set */

SleighStatus sleigh_host_get_real(SleighHost *h, const char *function, const unsigned vr[],
                                  size_t nvr, double value[]);
SleighStatus sleigh_host_set_real(SleighHost *h, const char *function, const unsigned vr[],
                                  size_t nvr, const double value[]);
/* A getter or setter of a type the FMU has no variable of. */
SleighStatus sleigh_host_no_such_variables(SleighHost *h, const char *function, const char *type,
                                           const unsigned vr[], size_t nvr, const void *values,
                                           size_t n_values);
SleighStatus sleigh_host_unsupported(SleighHost *h, const char *function, const char *why);

/* ---------------------------------------------------------------- FMU state */

/* Each checks that a handle is one of this instance's live states (by
 * address, in its registry: a foreign, freed or other instance's handle is
 * never dereferenced). */
SleighStatus sleigh_host_get_state(SleighHost *h, const char *function, void **state);
SleighStatus sleigh_host_set_state(SleighHost *h, const char *function, const void *state);
SleighStatus sleigh_host_free_state(SleighHost *h, const char *function, void **state);
SleighStatus sleigh_host_state_size(SleighHost *h, const char *function, const void *state,
                                    size_t *size);
SleighStatus sleigh_host_serialize(SleighHost *h, const char *function, const void *state,
                                   unsigned char *out, size_t size);
SleighStatus sleigh_host_deserialize(SleighHost *h, const char *function, const unsigned char *in,
                                     size_t size, void **state);

/* ------------------------------------------------- partial derivatives */

/* sensitivity[i] = sum_j d unknown_i / d known_j seed[j] (adjoint: 0,
 * sensitivity[j] = sum_i seed[i] d unknown_i / d known_j). */
SleighStatus sleigh_host_derivatives(SleighHost *h, const char *function, int adjoint,
                                     const unsigned unknowns[], size_t n_unknowns,
                                     const unsigned knowns[], size_t n_knowns,
                                     const double seed[], double sensitivity[]);
SleighStatus sleigh_host_output_derivatives(SleighHost *h, const char *function,
                                            const unsigned vr[], size_t nvr,
                                            const int32_t order[], double value[]);

/* --------------------------------------------------------- co-simulation */

/* *last_successful_time: the time the instance is at afterwards. */
SleighStatus sleigh_host_do_step(SleighHost *h, const char *function, double t, double step,
                                 double *last_successful_time);
SleighStatus sleigh_host_set_input_derivatives(SleighHost *h, const char *function,
                                               const unsigned vr[], size_t nvr,
                                               const int32_t order[], const double value[]);

/* -------------------------------------------------------- model exchange */

SleighStatus sleigh_host_set_time(SleighHost *h, const char *function, double time);
typedef enum { SLEIGH_GET_STATES, SLEIGH_GET_DERIVATIVES, SLEIGH_GET_NOMINALS } SleighStateVector;
SleighStatus sleigh_host_get_vector(SleighHost *h, const char *function, SleighStateVector which,
                                    double x[], size_t nx);
SleighStatus sleigh_host_set_states(SleighHost *h, const char *function, const double x[],
                                    size_t nx);
SleighStatus sleigh_host_event_indicators(SleighHost *h, const char *function, size_t ni);
/* outputs_given: the glue's output pointers are all non-NULL (it then
 * writes false to them on SLEIGH_OK). */
SleighStatus sleigh_host_check_outputs(SleighHost *h, const char *function, int outputs_given);
SleighStatus sleigh_host_completed_integrator_step(SleighHost *h, const char *function,
                                                   int outputs_given);

#endif
