/*
 * FMI 3.0 co-simulation glue of the sleigh controller: translation only,
 * over the same host layer (fmu/src/common/sleigh_host.c) and model
 * (controller_instance.c) as the FMI 2.0 glue.  The mask table says, per
 * function, which interface and phases it is allowed in; SLEIGH_ENTER
 * (fmu/src/common/sleigh_fmi3_glue.h, shared with the plant's FMI 3.0 glue)
 * checks it and names the function.
 *
 * Implemented: co-simulation instantiation and state machine (no event
 * mode), Float64 and Int32 (law) get/set, output derivatives of tau
 * (orders 1 and 2), FMU state with serialisation.  Everything the
 * controller has no use for (other types, model exchange, scheduled
 * execution, clocks, configuration mode, dependencies, directional
 * derivatives) is exported and returns fmi3Error with a message saying why.
 * FMI 3.0 has no allocator callbacks: memory comes from calloc/free.
 */
#include "controller_instance.h"
#include "controller_variables.h"

#define TOKEN "{5d1c7f0e-2b8a-4c63-9f47-0a6e3b9d2c18}"

/* ------------------------------------------------------------ mask table */

/* The table's short names, this file's own (no header defines a name this short). */
#define ANY SLEIGH_ANY_INTERFACE
#define ME SLEIGH_ME
#define CS SLEIGH_CS
#define OUTPUT_PHASES (PHASE_INITIALIZATION | PHASE_STEP | PHASE_TERMINATED)
#define MASK_fmi3SetDebugLogging ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3EnterInitializationMode ANY, PHASE_INSTANTIATED
#define MASK_fmi3ExitInitializationMode ANY, PHASE_INITIALIZATION
#define MASK_fmi3Terminate ANY, PHASE_INITIALIZATION | PHASE_STEP
#define MASK_fmi3Reset ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3GetFloat64 ANY, OUTPUT_PHASES
#define MASK_fmi3SetFloat64 ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3GetInt32 ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3SetInt32 ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3GetFMUState ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3SetFMUState ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3FreeFMUState ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3SerializedFMUStateSize ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3SerializeFMUState ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3DeserializeFMUState ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3GetOutputDerivatives CS, OUTPUT_PHASES
#define MASK_fmi3DoStep CS, PHASE_STEP

/* The functions every FMI 3.0 glue has alike (they check the table above). */
#include "sleigh_fmi3_glue.h"

/* --------------------------------------------------------- the version */

static const SleighHostDialect DIALECT = {
    .names = {.real_type = "Float64", .step_phase = "step mode", .step_failed_phase = "step mode",
              .input_refusal = "an input cannot be set after termination",
              .token_name = "instantiationToken", .variable_types = "Float64 and Int32"},
    .token = TOKEN,
    .state_magic = 0x43544C33u, /* "CTL3", also the first word of a serialised state */
    .log_categories = SLEIGH_LOG_BIT(LOG_STATUS_ERROR) | SLEIGH_LOG_BIT(LOG_STATUS_DISCARD) |
                      SLEIGH_LOG_BIT(LOG_CALLS),
    .prefix_instance_name = 1, .has_time_variable = 1, .time_vr = CVR_TIME,
    .emit = emit, .model = &CTRL_MODEL, .model_dialect = NULL};

/* ------------------------------------------------------------ get and set */

/* The element value references (FMI 2.0's) FMI 3.0 value reference vr stands for, into
 * out (room for CONTROLLER_ARRAY_MAX): an array's elements, else vr itself; their
 * number, 0 for an element's own reference (not an FMI 3.0 variable). */
static size_t elements_of(fmi3ValueReference vr, unsigned out[])
{
    size_t k;
#define EXPAND(arg, enum_, vr_, first, size, count, name, field, start, type, unit, rule,  \
               description)                                                             \
    if (vr == (fmi3ValueReference)(vr_)) {                                               \
        for (k = 0; k < (size); ++k) out[k] = (unsigned)(first) + (unsigned)k;          \
        return (size);                                                                    \
    }                                                                                     \
    if (vr >= (fmi3ValueReference)(first) && vr < (fmi3ValueReference)(first) + (size))   \
        return 0;
    CONTROLLER_ARRAYS(EXPAND, ~)
#undef EXPAND
    out[0] = (unsigned)vr;
    return 1;
}

/* Float64 get and set with arrays: every value reference checked and nValues the number of
 * values they hold (an array's size) before anything is read or set; a set
 * that fails part-way leaves the instance as it was. */
static SleighStatus float64_access(SleighHost *h, const char *function, const fmi3ValueReference vr[],
                                   size_t nvr, double out[], const double in[], size_t nValues)
{
    CtrlInstance *const c = (CtrlInstance *)h;
    unsigned elements[CONTROLLER_ARRAY_MAX];
    size_t i, total = 0, n;
    CtrlData before;
    const int set = in != NULL;
    if (nvr > 0 && (vr == NULL || (set ? in == NULL : out == NULL)))
        return sleigh_host_error(h, function, "valueReferences or values is NULL with nValueReferences "
                                 "= %zu", nvr);
    for (i = 0; i < nvr; ++i) {
        n = elements_of(vr[i], elements);
        if (n == 0) return sleigh_host_error(h, function, "no Float64 variable has value reference %u",
                                             (unsigned)vr[i]);
        total += n;
    }
    if (total != nValues)
        return sleigh_host_error(h, function, "nValues = %zu, but the %zu value references hold %zu values",
                                 nValues, nvr, total);
    before = c->d;
    for (i = 0, total = 0; i < nvr; ++i) {
        SleighStatus s;
        n = elements_of(vr[i], elements);
        s = set ? ctrl_set_real(h, function, elements, n, in + total)
                : ctrl_get_real(h, function, elements, n, out + total);
        if (s != SLEIGH_OK) {
            if (set) {
                c->d = before; /* the window is untouched by a set: only values come back */
                c->outputs_valid = 0;
            }
            return s;
        }
        total += n;
    }
    return SLEIGH_OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    SLEIGH_ENTER(instance, fmi3GetFloat64);
    return status(float64_access(h, function, valueReferences, nValueReferences, values, NULL,
                                 nValues));
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    SLEIGH_ENTER(instance, fmi3SetFloat64);
    if (nValueReferences > 0 && values == NULL)
        return SLEIGH_FAIL("values is NULL with nValueReferences = %zu", nValueReferences);
    return status(float64_access(h, function, valueReferences, nValueReferences, NULL, values,
                                 nValues));
}
SLEIGH_SCALAR_ACCESS(fmi3GetInt32, fmi3Int32, , ctrl_get_integer)
SLEIGH_SCALAR_ACCESS(fmi3SetInt32, fmi3Int32, const, ctrl_set_integer)

/* ------------------------------------------------ unsupported features */

/* The functions of the features the plant has and the controller has not
 * (the others: sleigh_fmi3_glue.h). */
#define NO_EVENT_MODE "this FMU is co-simulation without event mode (hasEventMode=\"false\")"
#define NOT_ME "this FMU is co-simulation only"
#define PARTIAL_ARGS                                                                        \
    const fmi3ValueReference unknowns[], size_t nUnknowns, const fmi3ValueReference knowns[], \
        size_t nKnowns, const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],  \
        size_t nSensitivity
#define UNUSED_PARTIAL_ARGS                                                             \
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, \
        (void)sensitivity, (void)nSensitivity

fmi3Status fmi3EnterEventMode(fmi3Instance instance)
SLEIGH_UNSUPPORTED(fmi3EnterEventMode, NO_EVENT_MODE)

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime)
{
    (void)discreteStatesNeedUpdate, (void)terminateSimulation;
    (void)nominalsOfContinuousStatesChanged, (void)valuesOfContinuousStatesChanged;
    (void)nextEventTimeDefined, (void)nextEventTime;
    SLEIGH_UNSUPPORTED(fmi3UpdateDiscreteStates, NO_EVENT_MODE)
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, PARTIAL_ARGS)
{
    UNUSED_PARTIAL_ARGS;
    SLEIGH_UNSUPPORTED(fmi3GetDirectionalDerivative,
                "directional derivatives are not provided (providesDirectionalDerivatives=\"false\")")
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, PARTIAL_ARGS)
{
    UNUSED_PARTIAL_ARGS;
    SLEIGH_UNSUPPORTED(fmi3GetAdjointDerivative,
                "adjoint derivatives are not provided (providesAdjointDerivatives=\"false\")")
}

/* Model exchange. */
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
SLEIGH_UNSUPPORTED(fmi3EnterContinuousTimeMode, NOT_ME)

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint, (void)enterEventMode, (void)terminateSimulation;
    SLEIGH_UNSUPPORTED(fmi3CompletedIntegratorStep, NOT_ME)
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    (void)time;
    SLEIGH_UNSUPPORTED(fmi3SetTime, NOT_ME)
}

#define ME_VECTOR(fn, constness)                                                \
    fmi3Status fn(fmi3Instance instance, constness fmi3Float64 x[], size_t nx) \
    {                                                                           \
        (void)x, (void)nx;                                                      \
        SLEIGH_UNSUPPORTED(fn, NOT_ME)                                          \
    }
ME_VECTOR(fmi3SetContinuousStates, const)
ME_VECTOR(fmi3GetContinuousStateDerivatives, )
ME_VECTOR(fmi3GetEventIndicators, )
ME_VECTOR(fmi3GetContinuousStates, )
ME_VECTOR(fmi3GetNominalsOfContinuousStates, )

#define ME_NUMBER(fn)                                   \
    fmi3Status fn(fmi3Instance instance, size_t *number) \
    {                                                   \
        (void)number;                                   \
        SLEIGH_UNSUPPORTED(fn, NOT_ME)                  \
    }
ME_NUMBER(fmi3GetNumberOfEventIndicators)
ME_NUMBER(fmi3GetNumberOfContinuousStates)
