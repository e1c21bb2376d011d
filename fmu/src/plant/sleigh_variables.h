/*
 * The one table of the FMU's variables on the C side: value reference,
 * name, kind and the slot it maps to.  fmu/modelDescription.xml must agree
 * with it; tests/test_model_description.py compiles tests/print_variables.c
 * against this header and compares the two, start values included.
 */
#ifndef SLEIGH_VARIABLES_H
#define SLEIGH_VARIABLES_H

#include <stddef.h>

#include "sleigh_model.h"

typedef enum {
    VAR_INPUT,       /* slot: unused */
    VAR_STATE,       /* slot: state index; an output with initial="exact" */
    VAR_DERIVATIVE,  /* slot: state index */
    VAR_OUTPUT,      /* slot: SleighOutput */
    VAR_PARAMETER    /* slot: byte offset in SleighParameters */
} VariableKind;

/* OUTPUT_SENSITIVITY + k: the entry k of the sensitivity matrix Phi (sleigh_model.h,
 * row-major), integrated when the parameter `sensitivities` is 1, else the identity. */
typedef enum { OUTPUT_KINETIC_ENERGY, OUTPUT_CONSTRAINT_FORCE, OUTPUT_SENSITIVITY } SleighOutput;

#define SLEIGH_PARAMETER_SLOT(field) offsetof(SleighParameters, field)

/* X(value_reference, name, kind, slot); the parameters' rows come from the
 * parameter table (sleigh_parameters.h).  The last four: d(u, omega)(t) / d(u, omega)(t_0),
 * t_0 the end of initialisation (sleigh_model.h's Phi). */
#define SLEIGH_VARIABLES(X)                                              \
    X(0, "tau", VAR_INPUT, 0)                                            \
    X(1, "u", VAR_STATE, SLEIGH_U)                                       \
    X(2, "omega", VAR_STATE, SLEIGH_OMEGA)                               \
    X(3, "theta", VAR_STATE, SLEIGH_THETA)                               \
    X(4, "x", VAR_STATE, SLEIGH_X)                                       \
    X(5, "y", VAR_STATE, SLEIGH_Y)                                       \
    X(6, "phi", VAR_STATE, SLEIGH_PHI)                                   \
    X(7, "phi_dot", VAR_STATE, SLEIGH_PHI_DOT)                           \
    X(8, "der(u)", VAR_DERIVATIVE, SLEIGH_U)                             \
    X(9, "der(omega)", VAR_DERIVATIVE, SLEIGH_OMEGA)                     \
    X(10, "der(theta)", VAR_DERIVATIVE, SLEIGH_THETA)                    \
    X(11, "der(x)", VAR_DERIVATIVE, SLEIGH_X)                            \
    X(12, "der(y)", VAR_DERIVATIVE, SLEIGH_Y)                            \
    X(13, "der(phi)", VAR_DERIVATIVE, SLEIGH_PHI)                        \
    X(14, "der(phi_dot)", VAR_DERIVATIVE, SLEIGH_PHI_DOT)                \
    X(15, "kinetic_energy", VAR_OUTPUT, OUTPUT_KINETIC_ENERGY)           \
    X(16, "constraint_force", VAR_OUTPUT, OUTPUT_CONSTRAINT_FORCE)       \
    SLEIGH_PARAMETERS(SLEIGH_PARAMETER_VARIABLE, X)                      \
    X(31, "du_du0", VAR_OUTPUT, OUTPUT_SENSITIVITY + 0)                  \
    X(32, "du_domega0", VAR_OUTPUT, OUTPUT_SENSITIVITY + 1)              \
    X(33, "domega_du0", VAR_OUTPUT, OUTPUT_SENSITIVITY + 2)              \
    X(34, "domega_domega0", VAR_OUTPUT, OUTPUT_SENSITIVITY + 3)

/* A row of the parameter table as a row of this one. */
#define SLEIGH_PARAMETER_VARIABLE(X, vr, name, field, start, type, unit, min, max, causality, \
                                  variability, rule, description)                           \
    X(vr, name, VAR_PARAMETER, SLEIGH_PARAMETER_SLOT(field))

#define SLEIGH_GUID "{0ec39fe8-26c5-4675-a9f0-72b7e14e3145}"
#define SLEIGH_MODEL_IDENTIFIER "ChaplyginSleigh"

#endif
