/*
 * The controller's host layer: what the FMI 2.0 and FMI 3.0 glue
 * (controller_fmi2.c, controller_fmi3.c) do alike, written once and with no
 * FMI types, on the pattern of the plant's fmu/src/sleigh_host.[ch]
 * (which is bound to the plant's ModelData and integrator, so it is not
 * reused): instantiation, one formatted message per refusal through the
 * glue's logger, the phase check on entry, get/set with validation, the
 * step, output derivatives, and FMU states with a registry and a checked
 * serialisation.
 *
 * Every function that can refuse validates all of its arguments first,
 * logs exactly one message (prefixed by the calling FMI function's name)
 * and returns CTRL_ERROR, changing nothing.
 */
#ifndef CONTROLLER_INSTANCE_H
#define CONTROLLER_INSTANCE_H

#include <stddef.h>
#include <stdint.h>

#include "controller_core.h"

typedef enum { CTRL_OK = 0, CTRL_WARNING = 1, CTRL_DISCARD = 2, CTRL_ERROR = 3 } CtrlStatus;

#define CPHASE_INSTANTIATED 1u
#define CPHASE_INITIALIZATION 2u
#define CPHASE_STEP 4u
#define CPHASE_TERMINATED 8u
#define CPHASE_ANY 15u

typedef struct CtrlInstance CtrlInstance;
typedef struct CtrlSavedState CtrlSavedState;
typedef void (*CtrlGenericFunction)(void);
typedef void (*CtrlEmit)(const CtrlInstance *c, CtrlStatus status, const char *category,
                         const char *message);

/* What one FMI version is, once, in its glue. */
typedef struct {
    const char *token;            /* the model description's GUID / instantiationToken */
    const char *token_name;       /* "GUID" / "instantiationToken" */
    uint32_t state_magic;         /* first word of a serialised state */
    int prefix_instance_name;     /* the logger is not given the name (FMI 3.0) */
    int has_time_variable;        /* "time" readable at CVR_TIME (FMI 3.0) */
    CtrlEmit emit;
} CtrlDialect;

struct CtrlInstance {
    const CtrlDialect *dialect;
    CtrlGenericFunction logger;   /* the glue's own logger type, cast back by its emit */
    void *environment;
    ControllerAllocate allocate;
    ControllerRelease release;
    char *instance_name;
    int logging_on;
    unsigned phase;
    double time, stop_time;       /* stop_time < 0: none */
    double theta, omega;          /* the inputs */
    ControllerParameters params;
    Window window;
    ControllerOutputs outputs;
    int outputs_valid;
    CtrlSavedState *states;
};

typedef struct {
    const char *function;
    const char *instance_name;
    const char *token;
    int logging_on;
    CtrlGenericFunction logger;
    void *environment;
    ControllerAllocate allocate;
    ControllerRelease release;
} CtrlInstantiation;

/* A new instance or NULL (after logging why, if there is a logger). */
CtrlInstance *ctrl_instantiate(const CtrlDialect *dialect, const CtrlInstantiation *args);
void ctrl_free(CtrlInstance *c);
/* The instance, or NULL (after logging why) when the call is not allowed now. */
CtrlInstance *ctrl_enter(void *instance, const char *function, unsigned allowed);
CtrlStatus ctrl_error(const CtrlInstance *c, const char *function, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

CtrlStatus ctrl_set_debug_logging(CtrlInstance *c, const char *function, int on, size_t n,
                                  const char *const categories[]);
CtrlStatus ctrl_setup(CtrlInstance *c, const char *function, double start_time,
                      int stop_time_defined, double stop_time);
CtrlStatus ctrl_exit_initialization(CtrlInstance *c, const char *function);
CtrlStatus ctrl_terminate(CtrlInstance *c);
CtrlStatus ctrl_reset(CtrlInstance *c);

CtrlStatus ctrl_get_real(CtrlInstance *c, const char *function, const unsigned vr[], size_t nvr,
                         double value[]);
CtrlStatus ctrl_set_real(CtrlInstance *c, const char *function, const unsigned vr[], size_t nvr,
                         const double value[]);
CtrlStatus ctrl_get_integer(CtrlInstance *c, const char *function, const unsigned vr[],
                            size_t nvr, int32_t value[]);
CtrlStatus ctrl_set_integer(CtrlInstance *c, const char *function, const unsigned vr[],
                            size_t nvr, const int32_t value[]);
/* A getter or setter of a type the controller has no variable of. */
CtrlStatus ctrl_no_such_variables(CtrlInstance *c, const char *function, const char *type,
                                  const unsigned vr[], size_t nvr, const void *values);
CtrlStatus ctrl_output_derivatives(CtrlInstance *c, const char *function, const unsigned vr[],
                                   size_t nvr, const int32_t order[], double value[]);
CtrlStatus ctrl_do_step(CtrlInstance *c, const char *function, double t, double step);

CtrlStatus ctrl_get_state(CtrlInstance *c, const char *function, void **state);
CtrlStatus ctrl_set_state(CtrlInstance *c, const char *function, const void *state);
CtrlStatus ctrl_free_state(CtrlInstance *c, const char *function, void **state);
CtrlStatus ctrl_state_size(CtrlInstance *c, const char *function, const void *state,
                           size_t *size);
CtrlStatus ctrl_serialize(CtrlInstance *c, const char *function, const void *state,
                          unsigned char *out, size_t size);
CtrlStatus ctrl_deserialize(CtrlInstance *c, const char *function, const unsigned char *in,
                            size_t size, void **state);

#endif
