/*
 * The one table of the controller's parameters, as fmu/src/plant/sleigh_parameters.h is the
 * plant's.  It generates the fields of ControllerParameters and their defaults
 * (controller_core.[ch]), the per-parameter validation (controller_check_parameters; the
 * checks that tie two parameters together follow it by hand), the value references
 * (controller_variables.h), the get/set of each parameter and the order of the parameters
 * in the serialised FMU state (controller_instance.c: the INTEGER rows as 32-bit words, then
 * the REAL rows as doubles, each in the table's order).  tests/test_controller_parameter_table.py
 * holds the parameter rows of both model descriptions against it attribute by attribute,
 * and harness/defaults.py and the scenario reader's rules against its starts and rules.
 *
 * P(arg, enum, value reference, name, field, kind, start, declared type, unit, min, max,
 *   rule, description)
 * kind is REAL (double; Real / Float64) or INTEGER (int; Integer / Int32).  min and max are
 * the XML's attributes ("" where absent; FMI's min is inclusive); rule is what
 * fmi*ExitInitializationMode, the setters and deserialisation check:
 *   FINITE       finite;
 *   NONNEGATIVE  finite and >= 0 (min "0");
 *   POSITIVE     finite and > 0 (min "5e-324", the smallest positive double);
 *   FREQUENCY    finite and >= CONTROLLER_MIN_FORCING_FREQUENCY (min "1e-06");
 *   LIMIT        > 0, INF allowed (min "5e-324", the smallest positive double);
 *   LAW          an integer 0, 1 or 2 (min "0", max "2");
 *   SEED         an integer >= 0 (min "0", max "2147483647", Int32's largest);
 *   SCHEDULE_COUNT an integer 0 .. CONTROLLER_SCHEDULE_MAX (min "0", max "16");
 *   WAYPOINT_COUNT an integer 0 .. CONTROLLER_WAYPOINT_MAX (min "0", max "64").
 * Every parameter is causality="parameter" variability="fixed" initial="exact".  arg is
 * passed through to P unchanged.  The order is the serialised order (state format version
 * 4): do not change it without a new format version.
 */
#ifndef CONTROLLER_PARAMETERS_H
#define CONTROLLER_PARAMETERS_H

#define CONTROLLER_PARAMETERS(P, arg)                                                         \
    P(arg, CVR_FORCING_AMPLITUDE, 10, "forcing_amplitude", forcing_amplitude, REAL, 0.0,       \
      "Torque", "N.m", "", "", FINITE,                                                        \
      "Feedforward amplitude A (harmonic balance or exact, computed by the harness)")          \
    P(arg, CVR_FORCING_FREQUENCY, 11, "forcing_frequency", forcing_frequency, REAL, 1.0,       \
      "AngularVelocity", "rad/s", "1e-06", "", FREQUENCY,                                     \
      "Forcing frequency Omega, at least 1e-6 rad/s; the window is T = 2 pi / Omega")          \
    P(arg, CVR_FORCING_PHASE, 12, "forcing_phase", forcing_phase, REAL, 0.0, "Angle", "rad",   \
      "", "", FINITE, "Feedforward phase")                                                    \
    P(arg, CVR_LAW, 13, "law", law, INTEGER, 1, "", "", "0", "2", LAW,                         \
      "Heading law: 0 none, 1 integral (25)-(26), 2 saturated PD on the period means")         \
    P(arg, CVR_KI, 14, "ki", ki, REAL, 0.003, "IntegralGain", "N.m/(rad.s)", "0", "",          \
      NONNEGATIVE, "Integral gain K_I (law 1)")                                               \
    P(arg, CVR_KP, 15, "kp", kp, REAL, 0.12, "ProportionalGain", "N.m/rad", "0", "",           \
      NONNEGATIVE, "Proportional gain on theta_mean - theta_r (law 2)")                       \
    P(arg, CVR_KD, 16, "kd", kd, REAL, 0.6, "DerivativeGain", "N.m.s/rad", "0", "",            \
      NONNEGATIVE, "Gain on the period-mean yaw rate (theta(t) - theta(t-T))/T (law 2)")       \
    P(arg, CVR_TORQUE_LIMIT, 17, "torque_limit", torque_limit, REAL, HUGE_VAL, "Torque",       \
      "N.m", "5e-324", "", LIMIT, "|T_I| saturation, > 0 (INF: none)")                        \
    P(arg, CVR_TURN_TIME, 18, "turn_time", turn_time, REAL, 150.0, "Time", "s", "", "",        \
      FINITE, "Time the reference switches to heading_after")                                 \
    P(arg, CVR_HEADING_BEFORE, 19, "heading_before", heading_before, REAL, 0.0, "Angle",       \
      "rad", "", "", FINITE, "Reference before turn_time")                                    \
    P(arg, CVR_HEADING_AFTER, 20, "heading_after", heading_after, REAL, 1.5707963267948966,    \
      "Angle", "rad", "", "", FINITE, "Reference from turn_time on")                          \
    P(arg, CVR_COMMUNICATION_STEP, 21, "communication_step", communication_step, REAL, 0.05,   \
      "Time", "s", "0", "", NONNEGATIVE,                                                      \
      "Step the output derivatives are built for (the grid of multiples of it with "          \
      "turn_time and turn_time + T inserted); 0: exact Taylor derivatives of the feedforward") \
    P(arg, CVR_TORQUE_NOISE, 22, "torque_noise", torque_noise, REAL, 0.0, "Torque", "N.m", "0", \
      "", NONNEGATIVE,                                                                        \
      "Standard deviation of a Gaussian torque drawn at each communication point and held "   \
      "over the step, added to tau")                                                          \
    P(arg, CVR_SEED, 23, "seed", seed, INTEGER, 0, "", "", "0", "2147483647", SEED,           \
      "Seed of the torque noise (splitmix64 and Box-Muller, docs/scenarios.md)")              \
    P(arg, CVR_SPEED_GAIN, 24, "speed_gain", speed_gain, REAL, 0.0, "SpeedGain", "N.s", "0", "", \
      NONNEGATIVE,                                                                            \
      "Speed loop: once per period |A| += speed_gain (target_vnet - v_net of the last period)") \
    P(arg, CVR_SPEED_START, 25, "speed_start", speed_start, REAL, 0.0, "Time", "s", "0", "",   \
      NONNEGATIVE, "The speed loop corrects A only from this time on")                        \
    P(arg, CVR_TARGET_VNET, 26, "target_vnet", target_vnet, REAL, 0.2, "Velocity", "m/s",      \
      "5e-324", "", POSITIVE, "The net speed v_net the speed loop holds")                     \
    P(arg, CVR_SCHEDULE_COUNT, 27, "schedule_count", schedule_count, INTEGER, 0, "", "", "0",   \
      "16", SCHEDULE_COUNT,                                                                   \
      "Steps of the reference schedule (0: the turn of turn_time, heading_before, "           \
      "heading_after)")                                                                      \
    P(arg, CVR_WAYPOINT_COUNT, 28, "waypoint_count", waypoint_count, INTEGER, 0, "", "", "0",   \
      "64", WAYPOINT_COUNT,                                                                   \
      "Waypoints to follow with law 2 (0: none); the targets are waypoint_x, waypoint_y")     \
    P(arg, CVR_ACCEPTANCE_RADIUS, 29, "acceptance_radius", acceptance_radius, REAL, 1.0,       \
      "Length", "m", "5e-324", "", POSITIVE,                                                  \
      "A waypoint is reached when the period-mean position is closer than this")             \
    P(arg, CVR_WHEEL_OFFSET, 32, "wheel_offset", wheel_offset, REAL, 1.0, "Length", "m", "0",  \
      "", NONNEGATIVE,                                                                        \
      "The plant's b, for the slopes (4)-(5) of x and y in their period means (waypoints)")

/* The array parameters: FMI 3.0 arrays of size elements; FMI 2.0 scalars name[1] .. name[size]
 * with value references first .. first + size - 1.
 * A(arg, enum (FMI 3.0 value reference), value reference, first element's value reference,
 *   size, count (the field of the count of elements in use), name, field, start (of element
 *   i = 0 .. size - 1, an expression in i), declared type, unit, rule, description).  The
 *   default times 0, 1, .., 15 s increase, so any schedule_count is valid with the defaults.
 * Only the first count elements are checked (and used); serialised after the scalars, in
 * this order, each array whole. */
#define CONTROLLER_SCHEDULE_MAX 16
#define CONTROLLER_WAYPOINT_MAX 64
/* The largest size of an array (FMI 3.0 value-reference expansion buffers). */
#define CONTROLLER_ARRAY_MAX CONTROLLER_WAYPOINT_MAX
#define CONTROLLER_ARRAYS(A, arg)                                                             \
    A(arg, CVR_SCHEDULE_TIME, 40, 100, CONTROLLER_SCHEDULE_MAX, schedule_count,               \
      "schedule_time", schedule_time, (double)(i), "Time", "s", FINITE,                       \
      "Times t_i of the reference schedule's steps (strictly increasing)")                    \
    A(arg, CVR_SCHEDULE_HEADING, 41, 200, CONTROLLER_SCHEDULE_MAX, schedule_count,            \
      "schedule_heading", schedule_heading, 0.0, "Angle", "rad", FINITE,                      \
      "Headings theta_i of the reference schedule: theta_r = theta_i on [t_i, t_i+1), "        \
      "theta_0 before t_0")                                                                   \
    A(arg, CVR_WAYPOINT_X, 42, 300, CONTROLLER_WAYPOINT_MAX, waypoint_count, "waypoint_x",    \
      waypoint_x, 0.0, "Length", "m", FINITE, "x of the waypoints, in the order followed")   \
    A(arg, CVR_WAYPOINT_Y, 43, 400, CONTROLLER_WAYPOINT_MAX, waypoint_count, "waypoint_y",    \
      waypoint_y, 0.0, "Length", "m", FINITE, "y of the waypoints, in the order followed")

/* What each rule says in a refusal ("ki must be finite and >= 0"). */
#define CONTROLLER_RULE_TEXT_FINITE "finite"
#define CONTROLLER_RULE_TEXT_NONNEGATIVE "finite and >= 0"
#define CONTROLLER_RULE_TEXT_POSITIVE "finite and > 0"
#define CONTROLLER_RULE_TEXT_FREQUENCY "finite and >= 1e-6 rad/s"
#define CONTROLLER_RULE_TEXT_LIMIT "> 0 (INF for none)"
#define CONTROLLER_RULE_TEXT_LAW "0 (none), 1 (integral) or 2 (PD)"
#define CONTROLLER_RULE_TEXT_SEED "an integer >= 0"
#define CONTROLLER_RULE_TEXT_SCHEDULE_COUNT "an integer 0 .. 16"
#define CONTROLLER_RULE_TEXT_WAYPOINT_COUNT "an integer 0 .. 64"

/* The C type of each kind. */
#define CONTROLLER_CTYPE_REAL double
#define CONTROLLER_CTYPE_INTEGER int

#define CONTROLLER_COUNT_REAL_REAL +1
#define CONTROLLER_COUNT_REAL_INTEGER
#define CONTROLLER_COUNT_INTEGER_REAL
#define CONTROLLER_COUNT_INTEGER_INTEGER +1
#define CONTROLLER_COUNT_ROW(kind, enum_, vr, name, field, k, start, type, unit, min, max, rule, \
                             description)                                                     \
    CONTROLLER_COUNT_##kind##_##k
enum {
    CONTROLLER_N_PARAMETERS_REAL = 0 CONTROLLER_PARAMETERS(CONTROLLER_COUNT_ROW, REAL),
    CONTROLLER_N_PARAMETERS_INTEGER = 0 CONTROLLER_PARAMETERS(CONTROLLER_COUNT_ROW, INTEGER),
    CONTROLLER_N_PARAMETERS = CONTROLLER_N_PARAMETERS_REAL + CONTROLLER_N_PARAMETERS_INTEGER
};

#endif
