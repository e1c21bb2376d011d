/*
 * The one table of the model's parameters.  It generates the fields of
 * SleighParameters and their defaults (sleigh_model.[ch]), the validation
 * (sleigh_validate_parameters), the order and number of the parameters in
 * the serialised FMU state (sleigh_instance.c) and the parameter rows of
 * the variable table (sleigh_variables.h).  tests/test_parameter_table.py
 * holds both model descriptions against it attribute by attribute.
 *
 * P(arg, value reference, name, field, start, declared type, unit, min, max,
 *   causality, variability, rule, description)
 * min and max are the XML's attributes ("" where absent); rule is what
 * fmi*ExitInitializationMode and deserialisation check: POSITIVE (finite
 * and > 0), NONNEGATIVE (finite and >= 0), FINITE or SWITCH (0 or 1, min "0" max "1").  A declared min is
 * exact (FMI's min is inclusive): NONNEGATIVE's is "0", POSITIVE's "5e-324",
 * the smallest positive double (x > 0 is x >= 5e-324).  arg is passed through
 * to P unchanged.  The order is the serialised order (format version 2):
 * do not change it without a new format version.
 */
#ifndef SLEIGH_PARAMETERS_H
#define SLEIGH_PARAMETERS_H

#define SLEIGH_PARAMETERS(P, arg)                                                               \
    P(arg, 20, "m", mass, 1.0, "Mass", "kg", "5e-324", "", "parameter", "fixed", POSITIVE,      \
      "Sleigh mass")                                                                            \
    P(arg, 21, "I", inertia, 1.0, "MomentOfInertia", "kg.m2", "0", "", "parameter", "fixed",    \
      NONNEGATIVE, "Sleigh moment of inertia about the centre of mass")                         \
    P(arg, 22, "I_r", rotor_inertia, 0.5, "MomentOfInertia", "kg.m2", "5e-324", "", "parameter", \
      "fixed", POSITIVE, "Rotor moment of inertia")                                             \
    P(arg, 23, "b", wheel_offset, 1.0, "Length", "m", "0", "", "parameter", "fixed",            \
      NONNEGATIVE, "Distance from the contact point to the centre of mass")                     \
    P(arg, 24, "c", damping, 0.5, "DampingCoefficient", "N.s/m", "0", "", "parameter",          \
      "fixed", NONNEGATIVE, "Viscous damping along the body axis")                              \
    P(arg, 25, "forcing_amplitude", forcing_amplitude, 0.0, "Torque", "N.m", "", "",            \
      "parameter", "fixed", FINITE, "Built-in torque A sin(Omega t + phase) added to tau")      \
    P(arg, 26, "forcing_frequency", forcing_frequency, 1.0, "AngularVelocity", "rad/s", "", "", \
      "parameter", "fixed", FINITE,                                                             \
      "Omega of the built-in torque (0: the constant torque A sin(phase))")                     \
    P(arg, 27, "forcing_phase", forcing_phase, 0.0, "Angle", "rad", "", "", "parameter",        \
      "fixed", FINITE, "Phase of the built-in torque")                                          \
    P(arg, 28, "rel_tol", rel_tol, 1e-10, "Tolerance", "1", "5e-324", "", "parameter", "fixed", \
      POSITIVE, "Relative tolerance of the co-simulation integrator (Dormand-Prince 5(4))")     \
    P(arg, 29, "abs_tol", abs_tol, 1e-12, "Tolerance", "1", "0", "", "parameter", "fixed",      \
      NONNEGATIVE, "Absolute tolerance of the co-simulation integrator")                      \
    P(arg, 30, "sensitivities", sensitivities, 0.0, "Switch", "1", "0", "1", "parameter",      \
      "fixed", SWITCH,                                                                          \
      "1: integrate the variational equations of (u, omega) with the state (the outputs "     \
      "du_du0 .. domega_domega0); 0: do not (they stay the identity)")

/* What each rule says in a refusal ("m must be finite and > 0"); SWITCH: 0 or 1 (a Real,
 * as every variable of this FMU: its glue has Real variables only). */
#define SLEIGH_RULE_TEXT_POSITIVE "finite and > 0"
#define SLEIGH_RULE_TEXT_NONNEGATIVE "finite and >= 0"
#define SLEIGH_RULE_TEXT_FINITE "finite"
#define SLEIGH_RULE_TEXT_SWITCH "0 or 1"

#define SLEIGH_PARAMETER_COUNT_ONE(arg, vr, name, field, start, type, unit, min, max, causality, \
                                   variability, rule, description)                             \
    +1
enum { SLEIGH_N_PARAMETERS = 0 SLEIGH_PARAMETERS(SLEIGH_PARAMETER_COUNT_ONE, ~) };

#endif
