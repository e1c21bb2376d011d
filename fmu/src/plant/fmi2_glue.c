/*
 * FMI 2.0 glue for the Chaplygin sleigh: translation only.  The mask table
 * below says, per function, which interface and phases it is allowed in;
 * SLEIGH_ENTER (sleigh_fmi2_glue.h, shared with the controller's FMI 2.0 glue)
 * checks it through the host layer (sleigh_host.c) and names the function;
 * every body then translates FMI 2.0 types and statuses to the plant's
 * functions (sleigh_plant.c), which do the work.
 */
#include <string.h>

#include "sleigh_plant.h"

/* ------------------------------------------------------------ mask table */

/* The table's short names, this file's own (no header defines a name this short). */
#define ANY SLEIGH_ANY_INTERFACE
#define ME SLEIGH_ME
#define CS SLEIGH_CS
#define MASK_fmi2SetDebugLogging ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SetupExperiment ANY, PHASE_INSTANTIATED
#define MASK_fmi2EnterInitializationMode ANY, PHASE_INSTANTIATED
#define MASK_fmi2ExitInitializationMode ANY, PHASE_INITIALIZATION
#define MASK_fmi2Terminate ANY, SLEIGH_INITIALIZED_PHASES & ~PHASE_TERMINATED
#define MASK_fmi2Reset ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetReal ANY, SLEIGH_GET_PHASES
#define MASK_fmi2SetReal ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetInteger ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetBoolean ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetString ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SetInteger ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SetBoolean ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SetString ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetFMUstate ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SetFMUstate ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2FreeFMUstate ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SerializedFMUstateSize ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SerializeFMUstate ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2DeSerializeFMUstate ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetDirectionalDerivative ANY, SLEIGH_GET_PHASES
#define MASK_fmi2SetRealInputDerivatives CS, SLEIGH_BEFORE_INIT_PHASES | PHASE_STEP
#define MASK_fmi2GetRealOutputDerivatives CS, PHASE_STEP | PHASE_STEP_FAILED | PHASE_TERMINATED
#define MASK_fmi2DoStep CS, PHASE_STEP
#define MASK_fmi2CancelStep ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetStatus ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetRealStatus ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetIntegerStatus ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetBooleanStatus ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetStringStatus ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2EnterEventMode ME, PHASE_EVENT | PHASE_CONTINUOUS
#define MASK_fmi2NewDiscreteStates ME, PHASE_EVENT
#define MASK_fmi2EnterContinuousTimeMode ME, PHASE_EVENT
#define MASK_fmi2CompletedIntegratorStep ME, PHASE_CONTINUOUS
#define MASK_fmi2SetTime ME, PHASE_EVENT | PHASE_CONTINUOUS
#define MASK_fmi2SetContinuousStates ME, PHASE_CONTINUOUS
#define MASK_fmi2GetDerivatives ME, SLEIGH_GET_PHASES
#define MASK_fmi2GetEventIndicators ME, SLEIGH_GET_PHASES
#define MASK_fmi2GetContinuousStates ME, SLEIGH_GET_PHASES
#define MASK_fmi2GetNominalsOfContinuousStates ME, SLEIGH_ALL_PHASES

/* The functions every FMI 2.0 glue has alike (they check the table above). */
#include "sleigh_fmi2_glue.h"

/* --------------------------------------------------------- the version */

static const SleighPlantDialect PLANT = {
    .format = {.magic = {'C', 'S', 'L', 'G'}, .input_derivatives = 1,
               .owner_code = {fmi2ModelExchange, fmi2CoSimulation}},
    .state_phases = {[SLEIGH_ME] = SLEIGH_ME_PHASES, [SLEIGH_CS] = SLEIGH_CS_PHASES},
    .discard_restores_step_start = 0};

static const SleighHostDialect DIALECT = {
    .names = {.real_type = "Real", .step_phase = "step complete",
              .step_failed_phase = "step failed",
              .input_refusal = "an input cannot be set after a discarded step or fmi2Terminate",
              .token_name = "GUID", .variable_types = "Real"},
    .token = SLEIGH_GUID,
    .state_magic = 0x534C4731u, /* "SLG1" */
    .log_categories = SLEIGH_LOG_BIT(N_LOG_CATEGORIES) - 1u, /* every category */
    .prefix_instance_name = 0, .has_time_variable = 0, .time_vr = 0,
    .emit = emit, .model = &SLEIGH_PLANT_MODEL, .model_dialect = &PLANT};

/* ------------------------------------- the functions forwarded alike */

SLEIGH_FORWARDED_PLANT(AS_FMI2_FUNCTION)

/* ------------------------------------------------------------ get and set */

SLEIGH_VALUE_ACCESS(fmi2GetReal, fmi2Real, , sleigh_plant_get_real)
SLEIGH_VALUE_ACCESS(fmi2SetReal, fmi2Real, const, sleigh_plant_set_real)

/* The getters and setters of the types this FMU has no variable of. */
SLEIGH_NO_SUCH_TYPE(Get, Integer, fmi2Integer, )
SLEIGH_NO_SUCH_TYPE(Get, Boolean, fmi2Boolean, )
SLEIGH_NO_SUCH_TYPE(Get, String, fmi2String, )
SLEIGH_NO_SUCH_TYPE(Set, Integer, fmi2Integer, const)
SLEIGH_NO_SUCH_TYPE(Set, Boolean, fmi2Boolean, const)
SLEIGH_NO_SUCH_TYPE(Set, String, fmi2String, const)

/* ------------------------------------------------- directional derivatives */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    SLEIGH_ENTER(c, fmi2GetDirectionalDerivative);
    return status(sleigh_plant_derivatives(h, function, 0, vrs(vUnknown_ref), nUnknown,
                                           vrs(vKnown_ref), nKnown, dvKnown, dvUnknown));
}

/* --------------------------------------------------------- co-simulation */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    SLEIGH_ENTER(c, fmi2SetRealInputDerivatives);
    return status(sleigh_plant_set_input_derivatives(h, function, vrs(vr), nvr,
                                                     (const int32_t *)order, value));
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    SLEIGH_ENTER(c, fmi2CancelStep);
    return SLEIGH_FAIL("fmi2DoStep always completes synchronously; nothing to cancel");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    SLEIGH_ENTER(c, fmi2GetStatus);
    if (value == NULL) return SLEIGH_FAIL("value is NULL");
    if (s != fmi2DoStepStatus) return SLEIGH_FAIL("status kind %d is not an fmi2Status", (int)s);
    *value = sleigh_plant(h)->data.phase == PHASE_STEP_FAILED ? fmi2Discard : fmi2OK;
    return fmi2OK;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    SLEIGH_ENTER(c, fmi2GetRealStatus);
    if (value == NULL) return SLEIGH_FAIL("value is NULL");
    if (s != fmi2LastSuccessfulTime)
        return SLEIGH_FAIL("status kind %d is not a Real status", (int)s);
    *value = sleigh_plant(h)->data.last_successful_time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    SLEIGH_ENTER(c, fmi2GetIntegerStatus);
    (void)value;
    return SLEIGH_FAIL("status kind %d is not an Integer status", (int)s);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    SLEIGH_ENTER(c, fmi2GetBooleanStatus);
    if (value == NULL) return SLEIGH_FAIL("value is NULL");
    if (s != fmi2Terminated) return SLEIGH_FAIL("status kind %d is not a Boolean status", (int)s);
    *value = fmi2False; /* the model never asks to stop */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    SLEIGH_ENTER(c, fmi2GetStringStatus);
    if (value == NULL) return SLEIGH_FAIL("value is NULL");
    if (s != fmi2PendingStatus) return SLEIGH_FAIL("status kind %d is not a String status", (int)s);
    *value = "no asynchronous step in progress";
    return fmi2OK;
}

/* -------------------------------------------------------- model exchange */

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo)
{
    SLEIGH_ENTER(c, fmi2NewDiscreteStates);
    if (sleigh_host_check_outputs(h, function, eventInfo != NULL) != SLEIGH_OK) return fmi2Error;
    memset(eventInfo, 0, sizeof *eventInfo); /* all fmi2False, nextEventTime 0 */
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation)
{
    SLEIGH_ENTER(c, fmi2CompletedIntegratorStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (sleigh_plant_completed_integrator_step(h, function, enterEventMode != NULL &&
                                                                terminateSimulation != NULL))
        return fmi2Error;
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}
