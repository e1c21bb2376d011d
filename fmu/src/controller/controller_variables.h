/* The controller's value references: the one C table (the model
 * descriptions use the same numbers; a test checks they agree); the
 * parameters' come from the parameter table. */
#ifndef CONTROLLER_VARIABLES_H
#define CONTROLLER_VARIABLES_H

#include "controller_parameters.h"

enum {
    /* inputs */
    CVR_THETA = 0,
    CVR_OMEGA = 1,
    CVR_X = 8,
    CVR_Y = 9,
    CVR_U = 31,
    /* outputs */
    CVR_TAU = 2,
    CVR_THETA_MEAN = 3,
    CVR_HEADING_TORQUE = 4,
    CVR_THETA_REFERENCE = 5,
    CVR_FEEDFORWARD_TORQUE = 6,
    CVR_NOISE_TORQUE = 7,
    CVR_AMPLITUDE = 30,
    CVR_X_MEAN = 33,
    CVR_Y_MEAN = 34,
    CVR_WAYPOINTS_REACHED = 35, /* Integer / Int32 */
    /* parameters: the table's (controller_parameters.h) */
#define CONTROLLER_PARAMETER_VR(arg, enum_, vr, name, field, kind, start, type, unit, min, max, \
                                rule, description)                                            \
    enum_ = vr,
    CONTROLLER_PARAMETERS(CONTROLLER_PARAMETER_VR, ~)
#undef CONTROLLER_PARAMETER_VR
    /* array parameters: the FMI 3.0 array's value reference, and FMI 2.0's first element's */
#define CONTROLLER_ARRAY_VR(arg, enum_, vr, first, size, count, name, field, start, type, \
                            unit, rule, description)                                   \
    enum_ = vr, enum_##_FIRST = first,
    CONTROLLER_ARRAYS(CONTROLLER_ARRAY_VR, ~)
#undef CONTROLLER_ARRAY_VR
    /* the independent variable (FMI 3.0 only) */
    CVR_TIME = 1000
};

#endif
