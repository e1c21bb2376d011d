/*
 * FMI 2.0 co-simulation glue of the sleigh controller: translation only,
 * over the plant's generic host layer (fmu/src/common/sleigh_host.c) with the
 * controller as its model (controller_instance.c).  The mask table says,
 * per function, which interface and phases it is allowed in; SLEIGH_ENTER
 * (fmu/src/common/sleigh_fmi2_glue.h, shared with the plant's FMI 2.0 glue)
 * checks it and names the function; every body then maps FMI 2.0 types
 * and statuses.
 */
#include "controller_instance.h"

#define GUID "{5d1c7f0e-2b8a-4c63-9f47-0a6e3b9d2c18}"

/* ------------------------------------------------------------ mask table */

/* The table's short names, this file's own (no header defines a name this short). */
#define ANY SLEIGH_ANY_INTERFACE
#define ME SLEIGH_ME
#define CS SLEIGH_CS
#define OUTPUT_PHASES (PHASE_INITIALIZATION | PHASE_STEP | PHASE_TERMINATED)
#define MASK_fmi2SetDebugLogging ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SetupExperiment ANY, PHASE_INSTANTIATED
#define MASK_fmi2EnterInitializationMode ANY, PHASE_INSTANTIATED
#define MASK_fmi2ExitInitializationMode ANY, PHASE_INITIALIZATION
#define MASK_fmi2Terminate ANY, PHASE_INITIALIZATION | PHASE_STEP
#define MASK_fmi2Reset ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetReal ANY, OUTPUT_PHASES
#define MASK_fmi2GetInteger ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SetReal ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SetInteger ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetBoolean ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SetBoolean ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetString ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SetString ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetFMUstate ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SetFMUstate ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2FreeFMUstate ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SerializedFMUstateSize ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SerializeFMUstate ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2DeSerializeFMUstate ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2GetDirectionalDerivative ANY, SLEIGH_ALL_PHASES
#define MASK_fmi2SetRealInputDerivatives CS, SLEIGH_ALL_PHASES
#define MASK_fmi2GetRealOutputDerivatives CS, OUTPUT_PHASES
#define MASK_fmi2DoStep CS, PHASE_STEP
#define MASK_fmi2CancelStep CS, SLEIGH_ALL_PHASES
#define MASK_fmi2GetStatus CS, SLEIGH_ALL_PHASES
#define MASK_fmi2GetRealStatus CS, SLEIGH_ALL_PHASES
#define MASK_fmi2GetIntegerStatus CS, SLEIGH_ALL_PHASES
#define MASK_fmi2GetBooleanStatus CS, SLEIGH_ALL_PHASES
#define MASK_fmi2GetStringStatus CS, SLEIGH_ALL_PHASES

/* The functions every FMI 2.0 glue has alike (they check the table above). */
#include "sleigh_fmi2_glue.h"

/* --------------------------------------------------------- the version */

static const SleighHostDialect DIALECT = {
    .names = {.real_type = "Real", .step_phase = "step mode", .step_failed_phase = "step mode",
              .input_refusal = "an input cannot be set after termination", .token_name = "GUID",
              .variable_types = "Real and Integer"},
    .token = GUID,
    .state_magic = 0x43544C32u, /* "CTL2", also the first word of a serialised state */
    .log_categories = SLEIGH_LOG_BIT(LOG_STATUS_ERROR) | SLEIGH_LOG_BIT(LOG_STATUS_DISCARD) |
                      SLEIGH_LOG_BIT(LOG_CALLS),
    .prefix_instance_name = 0, .has_time_variable = 0, .time_vr = 0,
    .emit = emit, .model = &CTRL_MODEL, .model_dialect = NULL};

/* ------------------------------------------------------------ get and set */

SLEIGH_VALUE_ACCESS(fmi2GetReal, fmi2Real, , ctrl_get_real)
SLEIGH_VALUE_ACCESS(fmi2SetReal, fmi2Real, const, ctrl_set_real)
SLEIGH_VALUE_ACCESS(fmi2GetInteger, fmi2Integer, , ctrl_get_integer)
SLEIGH_VALUE_ACCESS(fmi2SetInteger, fmi2Integer, const, ctrl_set_integer)

/* The getters and setters of the types this FMU has no variable of. */
SLEIGH_NO_SUCH_TYPE(Get, Boolean, fmi2Boolean, )
SLEIGH_NO_SUCH_TYPE(Get, String, fmi2String, )
SLEIGH_NO_SUCH_TYPE(Set, Boolean, fmi2Boolean, const)
SLEIGH_NO_SUCH_TYPE(Set, String, fmi2String, const)

/* ------------------------------------------------- directional derivatives */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    SLEIGH_ENTER(c, fmi2GetDirectionalDerivative);
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown;
    (void)dvUnknown;
    return SLEIGH_FAIL("not provided (providesDirectionalDerivative=\"false\")");
}

/* --------------------------------------------------------- co-simulation */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    SLEIGH_ENTER(c, fmi2SetRealInputDerivatives);
    (void)vr, (void)nvr, (void)order, (void)value;
    return status(sleigh_host_unsupported(h, function, "canInterpolateInputs=\"false\": the "
                                          "controller samples its inputs"));
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    SLEIGH_ENTER(c, fmi2CancelStep);
    return SLEIGH_FAIL("no asynchronous step to cancel (fmi2DoStep always completes)");
}

/* fmi2DoStep never returns fmi2Pending: no status to report. */
#define NO_STATUS(fn, Type)                                                                   \
    fmi2Status fn(fmi2Component c, const fmi2StatusKind s, Type *value)                      \
    {                                                                                         \
        SLEIGH_ENTER(c, fn);                                                                  \
        (void)s;                                                                              \
        if (value == NULL) return SLEIGH_FAIL("value is NULL");                               \
        return SLEIGH_FAIL("no status to report: fmi2DoStep never returns fmi2Pending");      \
    }
NO_STATUS(fmi2GetStatus, fmi2Status)
NO_STATUS(fmi2GetRealStatus, fmi2Real)
NO_STATUS(fmi2GetIntegerStatus, fmi2Integer)
NO_STATUS(fmi2GetBooleanStatus, fmi2Boolean)
NO_STATUS(fmi2GetStringStatus, fmi2String)
