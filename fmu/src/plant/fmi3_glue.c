/*
 * FMI 3.0 glue for the Chaplygin sleigh: translation only, over the same
 * host layer (sleigh_host.c) and plant (sleigh_plant.c) as the FMI 2.0
 * glue.  The mask table below says, per function, which interface and
 * phases it is allowed in; SLEIGH_ENTER (sleigh_fmi3_glue.h, shared with the
 * controller's FMI 3.0 glue) checks it and names the function; every body
 * translates FMI 3.0 types and statuses to the plant's functions, which do
 * the work.
 *
 * Implemented: instantiation (ME, CS), the ME and CS state machines,
 * Float64 get/set, FMU state with serialisation, directional and adjoint
 * derivatives, output derivatives (order 1), continuous states.  Everything
 * the model has no use for (other variable types, clocks, configuration
 * mode, scheduled execution, event mode in CS, intermediate update) is
 * exported too and returns fmi3Error with a message saying why.
 *
 * Differences from the FMI 2.0 FMU, all forced by FMI 3.0: the independent
 * variable "time" (value reference TIME_VR) exists and can be read; inputs
 * are held constant over a communication step (FMI 3.0 has no
 * fmi3SetInputDerivatives); memory comes from malloc, not from the host;
 * an integrator failure returns fmi3Discard with the FMU "in the same state
 * as before the call" (so step mode goes on; FMI 2.0 keeps the last good
 * time and enters "step failed").
 */
#include "sleigh_plant.h"

/* The independent variable; not in the shared table (FMI 2.0 has none). */
#define TIME_VR 1000u

/* ------------------------------------------------------------ mask table */

/* The table's short names, this file's own (no header defines a name this short). */
#define ANY SLEIGH_ANY_INTERFACE
#define ME SLEIGH_ME
#define CS SLEIGH_CS
#define CS_STEP (PHASE_STEP | PHASE_TERMINATED) /* no "step failed" in FMI 3.0 */
#define MASK_fmi3SetDebugLogging ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3EnterInitializationMode ANY, PHASE_INSTANTIATED
#define MASK_fmi3ExitInitializationMode ANY, PHASE_INITIALIZATION
#define MASK_fmi3EnterEventMode ME, PHASE_EVENT | PHASE_CONTINUOUS
#define MASK_fmi3Terminate ANY, SLEIGH_INITIALIZED_PHASES & ~PHASE_TERMINATED
#define MASK_fmi3Reset ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3GetFloat64 ANY, SLEIGH_GET_PHASES
#define MASK_fmi3SetFloat64 ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3GetFMUState ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3SetFMUState ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3FreeFMUState ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3SerializedFMUStateSize ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3SerializeFMUState ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3DeserializeFMUState ANY, SLEIGH_ALL_PHASES
#define MASK_fmi3GetDirectionalDerivative ANY, SLEIGH_GET_PHASES
#define MASK_fmi3GetAdjointDerivative ANY, SLEIGH_GET_PHASES
#define MASK_fmi3UpdateDiscreteStates ME, PHASE_EVENT
#define MASK_fmi3EnterContinuousTimeMode ME, PHASE_EVENT
#define MASK_fmi3CompletedIntegratorStep ME, PHASE_CONTINUOUS
#define MASK_fmi3SetTime ME, PHASE_EVENT | PHASE_CONTINUOUS
#define MASK_fmi3SetContinuousStates ME, PHASE_CONTINUOUS
#define MASK_fmi3GetContinuousStateDerivatives ME, SLEIGH_GET_PHASES
#define MASK_fmi3GetEventIndicators ME, SLEIGH_GET_PHASES
#define MASK_fmi3GetContinuousStates ME, SLEIGH_GET_PHASES
#define MASK_fmi3GetNominalsOfContinuousStates ME, SLEIGH_ALL_PHASES
#define MASK_fmi3GetNumberOfEventIndicators ME, SLEIGH_ALL_PHASES
#define MASK_fmi3GetNumberOfContinuousStates ME, SLEIGH_ALL_PHASES
#define MASK_fmi3GetOutputDerivatives CS, CS_STEP
#define MASK_fmi3DoStep CS, PHASE_STEP

/* The functions every FMI 3.0 glue has alike (they check the table above). */
#include "sleigh_fmi3_glue.h"

/* --------------------------------------------------------- the version */

/* Owner codes 1 (model exchange) and 2 (co-simulation); the layout of the
 * FMI 2.0 glue's with its own magic and the input alone (no input
 * derivatives in FMI 3.0).  No logStatistics in FMI 3.0. */
static const SleighPlantDialect PLANT = {
    .format = {.magic = {'C', 'S', 'L', '3'}, .input_derivatives = 0, .owner_code = {1, 2}},
    .state_phases = {[SLEIGH_ME] = SLEIGH_ME_PHASES,
                     [SLEIGH_CS] = SLEIGH_CS_PHASES & ~PHASE_STEP_FAILED},
    .discard_restores_step_start = 1};

static const SleighHostDialect DIALECT = {
    .names = {.real_type = "Float64", .step_phase = "step mode",
              .step_failed_phase = "step mode after a discarded step",
              .input_refusal = "an input can only be set before the simulation ends",
              .token_name = "instantiationToken", .variable_types = "Float64"},
    .token = SLEIGH_GUID,
    .state_magic = 0x534C4733u, /* "SLG3" */
    .log_categories = SLEIGH_LOG_BIT(LOG_STATISTICS) - 1u, /* the categories before logStatistics */
    .prefix_instance_name = 1, .has_time_variable = 1, .time_vr = TIME_VR,
    .emit = emit, .model = &SLEIGH_PLANT_MODEL, .model_dialect = &PLANT};

/* Never called: a compile error (duplicate case) if TIME_VR collides with a
 * value reference of the table. */
int sleigh_fmi3_time_vr_is_unique(unsigned vr);
int sleigh_fmi3_time_vr_is_unique(unsigned vr)
{
    switch (vr) {
#define AS_CASE(vr, name, kind, slot) case vr:
        SLEIGH_VARIABLES(AS_CASE)
#undef AS_CASE
        return 0;
    case TIME_VR: return 1;
    default: return 0;
    }
}

/* ------------------------------------------------------------ get and set */

SLEIGH_SCALAR_ACCESS(fmi3GetFloat64, fmi3Float64, , sleigh_plant_get_real)
SLEIGH_SCALAR_ACCESS(fmi3SetFloat64, fmi3Float64, const, sleigh_plant_set_real)

/* The getters and setters of the types this FMU has no variable of (the
 * others: sleigh_fmi3_glue.h). */
SLEIGH_NO_SUCH_TYPE(Int32, fmi3Int32)

/* ------------------------------------------------- partial derivatives */

static fmi3Status partial_derivatives(SleighHost *h, const char *function, int adjoint,
                                      const fmi3ValueReference unknowns[], size_t nUnknowns,
                                      const fmi3ValueReference knowns[], size_t nKnowns,
                                      const fmi3Float64 seed[], size_t nSeed,
                                      fmi3Float64 sensitivity[], size_t nSensitivity)
{
    const size_t seeds = adjoint ? nUnknowns : nKnowns, results = adjoint ? nKnowns : nUnknowns;
    if (nSeed != seeds || nSensitivity != results)
        return SLEIGH_FAIL("nSeed = %zu and nSensitivity = %zu, expected %zu and %zu (all scalars)",
                    nSeed, nSensitivity, seeds, results);
    return status(sleigh_plant_derivatives(h, function, adjoint, vrs(unknowns), nUnknowns,
                                           vrs(knowns), nKnowns, seed, sensitivity));
}

#define PARTIAL_DERIVATIVES(fn, adjoint)                                                        \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns, \
                  const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], \
                  size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)                \
    {                                                                                           \
        SLEIGH_ENTER(instance, fn);                                                             \
        return partial_derivatives(h, function, adjoint, unknowns, nUnknowns, knowns, nKnowns,  \
                                   seed, nSeed, sensitivity, nSensitivity);                     \
    }
PARTIAL_DERIVATIVES(fmi3GetDirectionalDerivative, 0)
PARTIAL_DERIVATIVES(fmi3GetAdjointDerivative, 1)

/* -------------------------------------------------------- model exchange */

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime)
{
    SLEIGH_ENTER(instance, fmi3UpdateDiscreteStates);
    if (sleigh_host_check_outputs(h, function, discreteStatesNeedUpdate && terminateSimulation &&
                                                   nominalsOfContinuousStatesChanged &&
                                                   valuesOfContinuousStatesChanged &&
                                                   nextEventTimeDefined && nextEventTime))
        return fmi3Error;
    *discreteStatesNeedUpdate = *terminateSimulation = fmi3False;
    *nominalsOfContinuousStatesChanged = *valuesOfContinuousStatesChanged = fmi3False;
    *nextEventTimeDefined = fmi3False;
    *nextEventTime = 0.0;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    SLEIGH_ENTER(instance, fmi3CompletedIntegratorStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (sleigh_plant_completed_integrator_step(h, function, enterEventMode && terminateSimulation))
        return fmi3Error;
    *enterEventMode = *terminateSimulation = fmi3False;
    return fmi3OK;
}

#define GET_NUMBER(fn, what, number)                                           \
    fmi3Status fn(fmi3Instance instance, size_t *what)                         \
    {                                                                          \
        SLEIGH_ENTER(instance, fn);                                            \
        if (sleigh_host_check_outputs(h, function, what != NULL) != SLEIGH_OK) \
            return fmi3Error;                                                  \
        *what = number;                                                        \
        return fmi3OK;                                                         \
    }
GET_NUMBER(fmi3GetNumberOfEventIndicators, nEventIndicators, 0)
GET_NUMBER(fmi3GetNumberOfContinuousStates, nContinuousStates, SLEIGH_N_STATES)

/* ------------------------------------------- forwarded as in FMI 2.0 */

/* sleigh_forward.h's plant functions under their FMI 3.0 names and types. */
SLEIGH_FORWARDED_PLANT(AS_FMI3_FUNCTION)
