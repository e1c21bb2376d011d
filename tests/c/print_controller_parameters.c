/* Prints the controller's parameter table (fmu/src/controller/controller_parameters.h), one line
 * per parameter, fields separated by tabs: value reference, name, kind, start, declared type,
 * unit, min, max, rule, description, the default the C code actually sets, and what
 * controller_check_parameters says of the defaults with this one parameter set to each
 * probe value (ok or the message); then one line per array parameter; for tests/test_controller_parameter_table.py. */
#include <math.h>
#include <stdio.h>

#include "controller_core.h"
#include "controller_variables.h"

/* Values each rule is probed with (the boundary on each side, zero, the infinities, NaN). */
static const double PROBES[] = {-1.0, -1e-300, 0.0, 5e-324, 9.99e-7, 1e-6, 1.0, 2.0, 3.0,
                                HUGE_VAL, -HUGE_VAL, NAN};
#define N_PROBES (sizeof PROBES / sizeof PROBES[0])

int main(void)
{
    ControllerParameters p, probe;
    size_t i;
    controller_default_parameters(&p);
#define PRINT_PARAMETER(arg, enum_, vr, name, field, kind, start, type, unit, min, max, rule,  \
                        description)                                                           \
    printf("%d\t%s\t%s\t%.17g\t%s\t%s\t%s\t%s\t%s\t%s\t%.17g", (int)(enum_), name, #kind,                \
           (double)(start), type, unit, min, max, #rule, description, (double)p.field);        \
    for (i = 0; i < N_PROBES; ++i) {                                                           \
        const char *problem;                                                                   \
        if (#kind[0] == 'I' && !(PROBES[i] == floor(PROBES[i]) && fabs(PROBES[i]) < 1e9)) {    \
            printf("\tskip");                                                                   \
            continue;                                                                          \
        }                                                                                      \
        probe = p;                                                                             \
        probe.field = (CONTROLLER_CTYPE_##kind)PROBES[i];                                      \
        problem = controller_check_parameters(&probe);                                         \
        printf("\t%s", problem == NULL ? "ok" : problem);                                       \
    }                                                                                          \
    printf("\n");
    CONTROLLER_PARAMETERS(PRINT_PARAMETER, ~)
#undef PRINT_PARAMETER
#define PRINT_ARRAY(arg, enum_, vr, first, size, count, name, field, start, type, unit, rule, \
                    description)                                                            \
    {                                                                                         \
        printf("array\t%d\t%d\t%d\t%s\t%s\t%s\t%s\t%s", (int)(enum_), (int)(first),         \
               (int)(size), name, type, unit, #rule, description);                           \
        for (i = 0; i < (size_t)(size); ++i)                                                  \
            printf("\t%.17g\t%.17g", (double)(start), p.field[i]);                           \
        printf("\n");                                                                         \
    }
    CONTROLLER_ARRAYS(PRINT_ARRAY, ~)
#undef PRINT_ARRAY
    printf("probes");
    for (i = 0; i < N_PROBES; ++i) printf("\t%.17g", PROBES[i]);
    printf("\n");
    printf("count\t%d\t%d\t%d\n", (int)CONTROLLER_N_PARAMETERS, (int)CONTROLLER_N_PARAMETERS_REAL,
           (int)CONTROLLER_N_PARAMETERS_INTEGER);
    return 0;
}
