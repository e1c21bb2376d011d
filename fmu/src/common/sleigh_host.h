/*
 * The generic host layer behind both FMI versions and both models (the
 * plant, fmu/src/plant/sleigh_plant.c, and the heading controller,
 * fmu/src/controller/controller_instance.c): everything their four glues
 * (fmi2_glue.c, fmi3_glue.c, controller_fmi2.c, controller_fmi3.c) do
 * alike, written once.  Instantiation and the instance name, the allocator
 * pair, logging through one message buffer, log categories, the interface
 * and phase check on entry (of an instance found in the registry of live
 * instances: a freed, foreign or wild pointer is refused, never
 * dereferenced), the registry of the FMU states an instance
 * allocated and every FMU-state function.  No FMI types and no model: each
 * model describes itself once (a SleighModel: its instance size, its FMU
 * state's payload and how it is saved, restored, serialised and read back,
 * its reset), each glue describes its FMI version once (a
 * SleighHostDialect), passes its mask (allowed interface and phases) on
 * entry and maps the returned SleighStatus to its own.
 *
 * Every function that can refuse validates all of its arguments first,
 * logs exactly one message (prefixed by the calling FMI function's name)
 * and returns SLEIGH_ERROR, changing nothing.
 */
#ifndef SLEIGH_HOST_H
#define SLEIGH_HOST_H

#include <stddef.h>
#include <stdint.h>

/* Size of the message buffers (the log's, and those the plant's core fills). */
#define SLEIGH_MESSAGE_SIZE 1024

/* The numbers of fmi2Status and fmi3Status (each glue checks this at
 * compile time). */
typedef enum { SLEIGH_OK = 0, SLEIGH_WARNING = 1, SLEIGH_DISCARD = 2, SLEIGH_ERROR = 3 } SleighStatus;

typedef enum { SLEIGH_ME = 0, SLEIGH_CS = 1, SLEIGH_N_INTERFACES } SleighInterface;

#define SLEIGH_INTERFACE_BIT(interface) (1u << (interface))

/* ---------------------------------------------------------------- phases */

typedef enum {
    PHASE_INSTANTIATED = 1 << 0,
    PHASE_INITIALIZATION = 1 << 1,
    PHASE_STEP = 1 << 2,        /* co-simulation: step complete / step mode */
    PHASE_STEP_FAILED = 1 << 3, /* co-simulation, after a discarded step */
    PHASE_EVENT = 1 << 4,       /* model exchange */
    PHASE_CONTINUOUS = 1 << 5,  /* model exchange */
    PHASE_TERMINATED = 1 << 6
} Phase;

#define SLEIGH_ALL_PHASES 0x7F
#define SLEIGH_BEFORE_INIT_PHASES (PHASE_INSTANTIATED | PHASE_INITIALIZATION)
#define SLEIGH_INITIALIZED_PHASES \
    (PHASE_STEP | PHASE_STEP_FAILED | PHASE_EVENT | PHASE_CONTINUOUS | PHASE_TERMINATED)
#define SLEIGH_GET_PHASES (PHASE_INITIALIZATION | SLEIGH_INITIALIZED_PHASES)

/* An entry mask: the interface a function belongs to (or any) and the
 * phases it is allowed in. */
#define SLEIGH_ANY_INTERFACE (-1)

/* The phases of each interface's state machine. */
#define SLEIGH_CS_PHASES (SLEIGH_BEFORE_INIT_PHASES | PHASE_STEP | PHASE_STEP_FAILED | PHASE_TERMINATED)
#define SLEIGH_ME_PHASES (SLEIGH_BEFORE_INIT_PHASES | PHASE_EVENT | PHASE_CONTINUOUS | PHASE_TERMINATED)

/* What the FMI versions (and models) call things differently. */
typedef struct {
    const char *real_type;         /* "Real", "Float64" */
    const char *step_phase;        /* name of PHASE_STEP */
    const char *step_failed_phase; /* name of PHASE_STEP_FAILED */
    const char *input_refusal;     /* why the input cannot be set after the simulation */
    const char *token_name;        /* "GUID", "instantiationToken" */
    const char *variable_types;    /* the types the model has variables of */
} SleighDialect;

const char *sleigh_phase_name(const SleighDialect *dialect, unsigned phase);

/* 1 when phase is exactly one phase bit and one of allowed. */
int sleigh_is_phase(uint32_t phase, unsigned allowed);

/* ------------------------------------------------------- log categories */

typedef enum {
    LOG_STATUS_ERROR, LOG_STATUS_DISCARD, LOG_STATUS_WARNING, LOG_CALLS, LOG_STATISTICS,
    N_LOG_CATEGORIES
} LogCategory;

#define SLEIGH_LOG_BIT(category) (1u << (category))

const char *sleigh_log_category_name(LogCategory category);

/* Errors and discards always on, the categories in on (bits) too, the rest off. */
void sleigh_log_defaults(int logging[N_LOG_CATEGORIES], unsigned on);
int sleigh_log_enabled(const int logging[N_LOG_CATEGORIES], LogCategory category);

typedef enum { SLEIGH_LOG_OK, SLEIGH_LOG_NULL_CATEGORY, SLEIGH_LOG_UNKNOWN_CATEGORY } SleighLogResult;

/* known (bits): this FMU's categories.  n == 0: all of them to on; else
 * those named.  On a NULL or unknown name (index in *bad) nothing
 * changes. */
SleighLogResult sleigh_set_logging(int logging[N_LOG_CATEGORIES], unsigned known, int on, size_t n,
                                   const char *const categories[], size_t *bad);

/* ------------------------------------------------------------ the host */

typedef struct SleighHost SleighHost;
typedef struct SleighSavedState SleighSavedState;

/* Hands one complete, formatted message to the host's logger. */
typedef void (*SleighEmit)(const SleighHost *host, SleighStatus status, const char *category,
                           const char *message);
typedef void *(*SleighAllocate)(size_t n, size_t size);
typedef void (*SleighRelease)(void *p);
typedef void (*SleighGenericFunction)(void);

/* What one model is, once, in its own file.  Its instance is a struct of
 * instance_size bytes with a SleighHost first; an FMU state holds a
 * payload of state_size bytes (zeroed when new) the model fills. */
typedef struct {
    const char *instance_noun;    /* "not a state of this <noun>" */
    unsigned interfaces;          /* the SLEIGH_INTERFACE_BITs it implements */
    size_t instance_size;
    size_t state_size;
    unsigned logging_on;          /* the categories (bits) loggingOn switches on */
    /* Once, on the zeroed instance: sets h->phase (it lives in the model's data). */
    void (*init)(SleighHost *h);
    /* At instantiation (after init) and on fmiReset. */
    void (*reset)(SleighHost *h);
    /* Frees what the instance holds (NULL: nothing). */
    void (*release)(SleighHost *h);
    /* The instance into a payload (new or saved before): 0, or nonzero when
     * out of memory (the payload as it was). */
    int (*save)(SleighHost *h, void *payload);
    /* A payload into the instance: 0, or nonzero when out of memory (the
     * instance as it was). */
    int (*restore)(SleighHost *h, const void *payload);
    /* Frees what a payload holds (NULL: nothing). */
    void (*drop)(SleighHost *h, void *payload);
    size_t (*serial_size)(const SleighHost *h, const void *payload);
    /* A payload saved by an instance of interface into out[size]; checks
     * size (logs and returns SLEIGH_ERROR). */
    SleighStatus (*encode)(SleighHost *h, const char *function, SleighInterface interface,
                           const void *payload, unsigned char *out, size_t size);
    /* in[size] into a zeroed payload for h; on refusal logs once, returns
     * SLEIGH_ERROR and leaves the payload holding nothing. */
    SleighStatus (*decode)(SleighHost *h, const char *function, const unsigned char *in,
                           size_t size, void *payload);
    /* The model's lifecycle and co-simulation functions (sleigh_host_start
     * ... sleigh_host_output_derivatives forward to them). */
    SleighStatus (*start)(SleighHost *h, const char *function, int tolerance_defined,
                          double tolerance, double start_time, int stop_time_defined,
                          double stop_time);
    SleighStatus (*exit_initialization)(SleighHost *h, const char *function);
    SleighStatus (*terminate)(SleighHost *h);
    SleighStatus (*do_step)(SleighHost *h, const char *function, double t, double step,
                            double *last_successful_time);
    SleighStatus (*output_derivatives)(SleighHost *h, const char *function, const unsigned vr[],
                                       size_t nvr, const int32_t order[], double value[]);
} SleighModel;

/* What one FMI version of one model is, once, in its glue. */
typedef struct {
    SleighDialect names;
    const char *token;            /* the model description's GUID / instantiationToken */
    uint32_t state_magic;         /* first word of an in-memory FMU state */
    unsigned log_categories;      /* the LogCategory bits this version knows */
    int prefix_instance_name;     /* the logger is not given the name */
    int has_time_variable;        /* "time" readable at time_vr */
    unsigned time_vr;
    SleighEmit emit;
    const SleighModel *model;
    const void *model_dialect;    /* what the model needs to know of the version, or NULL */
} SleighHostDialect;

struct SleighHost {
    SleighInterface interface;
    const SleighHostDialect *dialect;
    SleighGenericFunction logger; /* the glue's own logger type, cast back by its emit */
    void *environment;
    SleighAllocate allocate;
    SleighRelease release;
    char *instance_name;
    int logging[N_LOG_CATEGORIES];
    unsigned *phase;          /* the model's phase, in its data (set by its init) */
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
/* "model exchange and co-simulation", "co-simulation" (interfaces: bits). */
const char *sleigh_interfaces_name(unsigned interfaces);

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

/* A new instance, or NULL after logging why (through the given logger):
 * an interface the model does not implement, an empty name, a wrong token,
 * no memory. */
SleighHost *sleigh_host_instantiate(const SleighHostDialect *dialect,
                                    const SleighInstantiation *args);
/* Logs through a would-be instance's logger (refusals before instantiate). */
void sleigh_host_refuse_instantiation(const SleighHostDialect *dialect,
                                      const SleighInstantiation *args, const char *format, ...)
    SLEIGH_PRINTF(3, 4);
/* Frees the instance and every FMU state it still holds; a pointer that is
 * not a live instance of this binary (freed already, foreign, wild) is left
 * alone. */
void sleigh_host_free(SleighHost *h);

/* The instance, or NULL when the call is not allowed now: a NULL pointer or
 * one that is not a live instance (looked up in the registry of live
 * instances before anything is read through it; nothing is logged, there
 * is no logger to log through), or, after logging why, the wrong interface
 * or a phase outside allowed. */
SleighHost *sleigh_host_enter(void *instance, const char *function, int interface,
                              unsigned allowed);

SleighStatus sleigh_host_set_debug_logging(SleighHost *h, const char *function, int on, size_t n,
                                           const char *const categories[]);
/* The model's reset, start (setup of the experiment), end of
 * initialisation, termination, step and output derivatives. */
SleighStatus sleigh_host_reset(SleighHost *h);
SleighStatus sleigh_host_start(SleighHost *h, const char *function, int tolerance_defined,
                               double tolerance, double start_time, int stop_time_defined,
                               double stop_time);
SleighStatus sleigh_host_exit_initialization(SleighHost *h, const char *function);
SleighStatus sleigh_host_terminate(SleighHost *h);
/* *last_successful_time (if not NULL): the time the instance is at afterwards. */
SleighStatus sleigh_host_do_step(SleighHost *h, const char *function, double t, double step,
                                 double *last_successful_time);
SleighStatus sleigh_host_output_derivatives(SleighHost *h, const char *function,
                                            const unsigned vr[], size_t nvr,
                                            const int32_t order[], double value[]);
/* Moves to phase (a transition the mask has already allowed). */
SleighStatus sleigh_host_enter_phase(SleighHost *h, unsigned phase);

/* A getter or setter of a type the FMU has no variable of. */
SleighStatus sleigh_host_no_such_variables(SleighHost *h, const char *function, const char *type,
                                           const unsigned vr[], size_t nvr, const void *values,
                                           size_t n_values);
SleighStatus sleigh_host_unsupported(SleighHost *h, const char *function, const char *why);
/* outputs_given: the glue's output pointers are all non-NULL. */
SleighStatus sleigh_host_check_outputs(SleighHost *h, const char *function, int outputs_given);

/* ---------------------------------------------------------------- FMU state */

/* The checksum of both FMUs' serialised states (the last 8 bytes of each,
 * little-endian): 64-bit FNV-1a of the n bytes at p.  Every step is a
 * bijection of the running hash, so any change to one byte changes it. */
uint64_t sleigh_checksum(const unsigned char *p, size_t n);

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

#endif
