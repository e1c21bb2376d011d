/*
 * The sleigh controller as a model of the plant's generic host layer
 * (fmu/src/common/sleigh_host.h, which does instantiation, logging, the entry
 * checks and the FMU-state registry for both FMUs): the controller's
 * instance (the host's part, its data and the cached outputs), its FMU
 * state (a copy of the data whose sample window has arrays of its own)
 * with a checked serialisation, and the bodies of the get/set,
 * initialisation, step and output-derivative functions both controller
 * glues (controller_fmi2.c, controller_fmi3.c) forward to.  No FMI types;
 * the law itself is controller_core's.
 *
 * Every function that can refuse validates all of its arguments first,
 * logs exactly one message (prefixed by the calling FMI function's name)
 * and returns SLEIGH_ERROR, changing nothing.
 */
#ifndef CONTROLLER_INSTANCE_H
#define CONTROLLER_INSTANCE_H

#include <stddef.h>
#include <stdint.h>

#include "controller_core.h"
#include "sleigh_host.h"

/* Everything an FMU state holds. */
typedef struct {
    unsigned phase;
    double time, stop_time;       /* stop_time < 0: none */
    double theta, omega, x, y, u; /* the inputs */
    SpeedLoop speed;              /* the speed loop's state */
    WaypointState waypoints;      /* its windows' arrays its own (waypoint_count > 0) */
    ControllerParameters params;
    Window window;                /* its own arrays, holding the stored samples */
} CtrlData;

typedef struct {
    SleighHost host;              /* first: a SleighHost * is a CtrlInstance * */
    CtrlData d;
    ControllerOutputs outputs;
    int outputs_valid;
} CtrlInstance;

extern const SleighModel CTRL_MODEL;

SleighStatus ctrl_setup(SleighHost *h, const char *function, int tolerance_defined,
                        double tolerance, double start_time, int stop_time_defined,
                        double stop_time);
SleighStatus ctrl_exit_initialization(SleighHost *h, const char *function);
SleighStatus ctrl_terminate(SleighHost *h);

SleighStatus ctrl_get_real(SleighHost *h, const char *function, const unsigned vr[], size_t nvr,
                           double value[]);
SleighStatus ctrl_set_real(SleighHost *h, const char *function, const unsigned vr[], size_t nvr,
                           const double value[]);
SleighStatus ctrl_get_integer(SleighHost *h, const char *function, const unsigned vr[],
                              size_t nvr, int32_t value[]);
SleighStatus ctrl_set_integer(SleighHost *h, const char *function, const unsigned vr[],
                              size_t nvr, const int32_t value[]);
SleighStatus ctrl_output_derivatives(SleighHost *h, const char *function, const unsigned vr[],
                                     size_t nvr, const int32_t order[], double value[]);
/* *last_successful_time (if not NULL): the instance's time afterwards. */
SleighStatus ctrl_do_step(SleighHost *h, const char *function, double t, double step,
                          double *last_successful_time);

#endif
