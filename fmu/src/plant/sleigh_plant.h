/*
 * The Chaplygin sleigh as a model of the generic host layer
 * (sleigh_host.h): its instance (the host's part, the model data and the
 * integrator statistics), its FMU state (a copy of the model data) with the
 * serialisation of sleigh_instance.c, and the bodies of the get/set,
 * initialisation, stepping, model exchange and derivative functions both
 * plant glues (fmi2_glue.c, fmi3_glue.c) forward to.  No FMI types.
 *
 * Every function that can refuse validates all of its arguments first,
 * logs exactly one message (prefixed by the calling FMI function's name)
 * and returns SLEIGH_ERROR, changing nothing.
 */
#ifndef SLEIGH_PLANT_H
#define SLEIGH_PLANT_H

#include <stddef.h>
#include <stdint.h>

#include "sleigh_host.h"
#include "sleigh_instance.h"

typedef struct {
    SleighHost host; /* first: a SleighHost * is a SleighPlant * */
    ModelData data;
    DopriStats stats;
    SleighFsalCache fsal; /* between doSteps only: not part of an FMU state */
} SleighPlant;

/* What the plant needs to know of an FMI version (the dialect's model_dialect). */
typedef struct {
    SleighSerialFormat format;
    unsigned state_phases[SLEIGH_N_INTERFACES];  /* phases a deserialised state may have */
    /* fmi3Discard: "the FMU is in the same state as before the call";
     * otherwise (FMI 2.0) the state is kept at the last good time and the
     * instance enters PHASE_STEP_FAILED. */
    int discard_restores_step_start;
} SleighPlantDialect;

extern const SleighModel SLEIGH_PLANT_MODEL;

SleighPlant *sleigh_plant(SleighHost *h);

/* ---------------------------------------------------------- lifecycle */

SleighStatus sleigh_plant_start(SleighHost *h, const char *function, int tolerance_defined,
                                double tolerance, double start_time, int stop_time_defined,
                                double stop_time);
SleighStatus sleigh_plant_exit_initialization(SleighHost *h, const char *function);
SleighStatus sleigh_plant_terminate(SleighHost *h);

/* ------------------------------------------------------------ get and set */

SleighStatus sleigh_plant_get_real(SleighHost *h, const char *function, const unsigned vr[],
                                   size_t nvr, double value[]);
SleighStatus sleigh_plant_set_real(SleighHost *h, const char *function, const unsigned vr[],
                                   size_t nvr, const double value[]);

/* ------------------------------------------------- partial derivatives */

/* sensitivity[i] = sum_j d unknown_i / d known_j seed[j] (adjoint: 0,
 * sensitivity[j] = sum_i seed[i] d unknown_i / d known_j). */
SleighStatus sleigh_plant_derivatives(SleighHost *h, const char *function, int adjoint,
                                      const unsigned unknowns[], size_t n_unknowns,
                                      const unsigned knowns[], size_t n_knowns,
                                      const double seed[], double sensitivity[]);
SleighStatus sleigh_plant_output_derivatives(SleighHost *h, const char *function,
                                             const unsigned vr[], size_t nvr,
                                             const int32_t order[], double value[]);

/* --------------------------------------------------------- co-simulation */

/* *last_successful_time: the time the instance is at afterwards. */
SleighStatus sleigh_plant_do_step(SleighHost *h, const char *function, double t, double step,
                                  double *last_successful_time);
SleighStatus sleigh_plant_set_input_derivatives(SleighHost *h, const char *function,
                                                const unsigned vr[], size_t nvr,
                                                const int32_t order[], const double value[]);

/* -------------------------------------------------------- model exchange */

SleighStatus sleigh_plant_set_time(SleighHost *h, const char *function, double time);
typedef enum { SLEIGH_GET_STATES, SLEIGH_GET_DERIVATIVES, SLEIGH_GET_NOMINALS } SleighStateVector;
SleighStatus sleigh_plant_get_vector(SleighHost *h, const char *function, SleighStateVector which,
                                     double x[], size_t nx);
SleighStatus sleigh_plant_set_states(SleighHost *h, const char *function, const double x[],
                                     size_t nx);
SleighStatus sleigh_plant_event_indicators(SleighHost *h, const char *function, size_t ni);
/* outputs_given: the glue's output pointers are all non-NULL (it then
 * writes false to them on SLEIGH_OK). */
SleighStatus sleigh_plant_completed_integrator_step(SleighHost *h, const char *function,
                                                    int outputs_given);

#endif
