/* The controller's value references: the one C table (the model
 * descriptions use the same numbers; a test checks they agree). */
#ifndef CONTROLLER_VARIABLES_H
#define CONTROLLER_VARIABLES_H

enum {
    /* inputs */
    CVR_THETA = 0,
    CVR_OMEGA = 1,
    /* outputs */
    CVR_TAU = 2,
    CVR_THETA_MEAN = 3,
    CVR_HEADING_TORQUE = 4,
    CVR_THETA_REFERENCE = 5,
    CVR_FEEDFORWARD_TORQUE = 6,
    /* parameters (law is an integer) */
    CVR_FORCING_AMPLITUDE = 10,
    CVR_FORCING_FREQUENCY = 11,
    CVR_FORCING_PHASE = 12,
    CVR_LAW = 13,
    CVR_KI = 14,
    CVR_KP = 15,
    CVR_KD = 16,
    CVR_TORQUE_LIMIT = 17,
    CVR_TURN_TIME = 18,
    CVR_HEADING_BEFORE = 19,
    CVR_HEADING_AFTER = 20,
    CVR_COMMUNICATION_STEP = 21,
    /* the independent variable (FMI 3.0 only) */
    CVR_TIME = 1000
};

#endif
