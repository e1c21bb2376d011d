/* Prints the C side's variable table with default start values, one
 * "vr|name|kind|start" line per variable, for test_model_description.py. */
#include <stdio.h>

#include "sleigh_model.h"
#include "sleigh_variables.h"

static const char *kind_name(VariableKind k)
{
    switch (k) {
    case VAR_INPUT: return "input";
    case VAR_STATE: return "state";
    case VAR_DERIVATIVE: return "derivative";
    case VAR_OUTPUT: return "output";
    case VAR_PARAMETER: return "parameter";
    }
    return "?";
}

int main(void)
{
    SleighParameters p;
    sleigh_default_parameters(&p);
#define PRINT_VARIABLE(vr, name, kind, slot)                                         \
    if ((kind) == VAR_PARAMETER)                                                     \
        printf("%d|%s|%s|%.17g|%d\n", vr, name, kind_name(kind),                     \
               *(const double *)((const char *)&p + (slot)), (int)(slot));           \
    else if ((kind) == VAR_INPUT || (kind) == VAR_STATE)                             \
        printf("%d|%s|%s|0|%d\n", vr, name, kind_name(kind), (int)(slot));          \
    else                                                                             \
        printf("%d|%s|%s||%d\n", vr, name, kind_name(kind), (int)(slot));
    SLEIGH_VARIABLES(PRINT_VARIABLE)
#undef PRINT_VARIABLE
    printf("guid|%s\n", SLEIGH_GUID);
    return 0;
}
