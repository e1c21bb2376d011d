/* Prints the parameter table (fmu/src/plant/sleigh_parameters.h), one line per
 * parameter, fields separated by '|': value reference, name, start, declared
 * type, unit, min, max, causality, variability, rule, description, and the
 * default the C code actually sets, for tests/test_parameter_table.py. */
#include <stdio.h>

#include "sleigh_model.h"

int main(void)
{
    SleighParameters p;
    sleigh_default_parameters(&p);
#define PRINT_PARAMETER(arg, vr, name, field, start, type, unit, min, max, causality,       \
                        variability, rule, description)                                    \
    printf("%d|%s|%.17g|%s|%s|%s|%s|%s|%s|%s|%s|%.17g\n", vr, name, (double)(start), type, \
           unit, min, max, causality, variability, #rule, description, p.field);
    SLEIGH_PARAMETERS(PRINT_PARAMETER, ~)
#undef PRINT_PARAMETER
    printf("count|%d|%d\n", (int)SLEIGH_N_PARAMETERS,
           (int)(sizeof(SleighParameters) / sizeof(double)));
    return 0;
}
