/*
 * FMI 2.0 co-simulation glue of the sleigh controller: translation only.
 * The mask table says, per function, which phases it is allowed in; ENTER
 * checks it (controller_instance.c, shared with the FMI 3.0 glue) and names
 * the function; every body then maps FMI 2.0 types and statuses.
 */
#include <stdint.h>
#include <string.h>

#include "fmi2Functions.h"

#include "controller_instance.h"

#define GUID "{5d1c7f0e-2b8a-4c63-9f47-0a6e3b9d2c18}"

#define ALL CPHASE_ANY
#define BEFORE_STEP (CPHASE_INSTANTIATED | CPHASE_INITIALIZATION)
#define MASK_fmi2SetDebugLogging ALL
#define MASK_fmi2SetupExperiment CPHASE_INSTANTIATED
#define MASK_fmi2EnterInitializationMode CPHASE_INSTANTIATED
#define MASK_fmi2ExitInitializationMode CPHASE_INITIALIZATION
#define MASK_fmi2Terminate (CPHASE_INITIALIZATION | CPHASE_STEP)
#define MASK_fmi2Reset ALL
#define MASK_fmi2GetReal (CPHASE_INITIALIZATION | CPHASE_STEP | CPHASE_TERMINATED)
#define MASK_fmi2GetInteger ALL
#define MASK_fmi2SetReal ALL
#define MASK_fmi2SetInteger ALL
#define MASK_fmi2GetBoolean ALL
#define MASK_fmi2SetBoolean ALL
#define MASK_fmi2GetString ALL
#define MASK_fmi2SetString ALL
#define MASK_fmi2GetFMUstate ALL
#define MASK_fmi2SetFMUstate ALL
#define MASK_fmi2FreeFMUstate ALL
#define MASK_fmi2SerializedFMUstateSize ALL
#define MASK_fmi2SerializeFMUstate ALL
#define MASK_fmi2DeSerializeFMUstate ALL
#define MASK_fmi2GetDirectionalDerivative ALL
#define MASK_fmi2SetRealInputDerivatives ALL
#define MASK_fmi2GetRealOutputDerivatives (CPHASE_INITIALIZATION | CPHASE_STEP | CPHASE_TERMINATED)
#define MASK_fmi2DoStep CPHASE_STEP
#define MASK_fmi2CancelStep ALL
#define MASK_fmi2GetStatus ALL

#define ENTER(instance, fn)                                                 \
    const char *const function = #fn;                                       \
    CtrlInstance *const c = ctrl_enter((instance), function, MASK_##fn);    \
    if (c == NULL) return fmi2Error

typedef char statuses_agree[(fmi2OK == (int)CTRL_OK && fmi2Warning == (int)CTRL_WARNING &&
                             fmi2Discard == (int)CTRL_DISCARD && fmi2Error == (int)CTRL_ERROR)
                                ? 1 : -1];
typedef char types_agree[(sizeof(fmi2ValueReference) == sizeof(unsigned) &&
                          sizeof(fmi2Integer) == sizeof(int32_t)) ? 1 : -1];

static fmi2Status status(CtrlStatus s) { return (fmi2Status)s; }
static const unsigned *vrs(const fmi2ValueReference vr[]) { return (const unsigned *)vr; }

/* The FMI 2.0 logger takes a printf format: escape any '%'. */
static void emit(const CtrlInstance *c, CtrlStatus s, const char *category, const char *message)
{
    char escaped[2048];
    size_t i, j = 0;
    for (i = 0; message[i] != '\0' && j + 2 < sizeof escaped; ++i) {
        if (message[i] == '%') escaped[j++] = '%';
        escaped[j++] = message[i];
    }
    escaped[j] = '\0';
    ((fmi2CallbackLogger)c->logger)(c->environment, c->instance_name, status(s), category, escaped);
}

static const CtrlDialect DIALECT = {GUID, "GUID", 0x43544C32u /* "CTL2" */, 0, 0, emit};

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component instance, fmi2Boolean loggingOn, size_t n,
                               const fmi2String categories[])
{
    ENTER(instance, fmi2SetDebugLogging);
    return status(ctrl_set_debug_logging(c, function, loggingOn, n, categories));
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    CtrlInstantiation args;
    (void)fmuResourceLocation;
    (void)visible;
    if (functions == NULL || functions->allocateMemory == NULL || functions->freeMemory == NULL)
        return NULL;
    args.function = "fmi2Instantiate";
    args.instance_name = instanceName;
    args.token = fmuGUID;
    args.logging_on = loggingOn;
    args.logger = (CtrlGenericFunction)functions->logger;
    args.environment = functions->componentEnvironment;
    args.allocate = functions->allocateMemory;
    args.release = functions->freeMemory;
    if (fmuType != fmi2CoSimulation) {
        CtrlInstance refuse;
        memset(&refuse, 0, sizeof refuse);
        refuse.dialect = &DIALECT;
        refuse.logger = args.logger;
        refuse.environment = args.environment;
        refuse.instance_name = (char *)(instanceName ? instanceName : "?");
        ctrl_error(&refuse, args.function, "fmuType %d: this FMU is co-simulation only",
                   (int)fmuType);
        return NULL;
    }
    return ctrl_instantiate(&DIALECT, &args);
}

void fmi2FreeInstance(fmi2Component instance) { ctrl_free((CtrlInstance *)instance); }

fmi2Status fmi2SetupExperiment(fmi2Component instance, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime, fmi2Boolean stopTimeDefined,
                               fmi2Real stopTime)
{
    ENTER(instance, fmi2SetupExperiment);
    (void)toleranceDefined;
    (void)tolerance;
    return status(ctrl_setup(c, function, startTime, stopTimeDefined, stopTime));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component instance)
{
    ENTER(instance, fmi2EnterInitializationMode);
    (void)function;
    c->phase = CPHASE_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component instance)
{
    ENTER(instance, fmi2ExitInitializationMode);
    return status(ctrl_exit_initialization(c, function));
}

fmi2Status fmi2Terminate(fmi2Component instance)
{
    ENTER(instance, fmi2Terminate);
    (void)function;
    return status(ctrl_terminate(c));
}

fmi2Status fmi2Reset(fmi2Component instance)
{
    ENTER(instance, fmi2Reset);
    (void)function;
    return status(ctrl_reset(c));
}

fmi2Status fmi2GetReal(fmi2Component instance, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[])
{
    ENTER(instance, fmi2GetReal);
    return status(ctrl_get_real(c, function, vrs(vr), nvr, value));
}

fmi2Status fmi2SetReal(fmi2Component instance, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    ENTER(instance, fmi2SetReal);
    return status(ctrl_set_real(c, function, vrs(vr), nvr, value));
}

fmi2Status fmi2GetInteger(fmi2Component instance, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[])
{
    ENTER(instance, fmi2GetInteger);
    return status(ctrl_get_integer(c, function, vrs(vr), nvr, (int32_t *)value));
}

fmi2Status fmi2SetInteger(fmi2Component instance, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{
    ENTER(instance, fmi2SetInteger);
    return status(ctrl_set_integer(c, function, vrs(vr), nvr, (const int32_t *)value));
}

fmi2Status fmi2GetBoolean(fmi2Component instance, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[])
{
    ENTER(instance, fmi2GetBoolean);
    return status(ctrl_no_such_variables(c, function, "Boolean", vrs(vr), nvr, value));
}

fmi2Status fmi2SetBoolean(fmi2Component instance, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{
    ENTER(instance, fmi2SetBoolean);
    return status(ctrl_no_such_variables(c, function, "Boolean", vrs(vr), nvr, value));
}

fmi2Status fmi2GetString(fmi2Component instance, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[])
{
    ENTER(instance, fmi2GetString);
    return status(ctrl_no_such_variables(c, function, "String", vrs(vr), nvr, value));
}

fmi2Status fmi2SetString(fmi2Component instance, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[])
{
    ENTER(instance, fmi2SetString);
    return status(ctrl_no_such_variables(c, function, "String", vrs(vr), nvr, value));
}

fmi2Status fmi2GetFMUstate(fmi2Component instance, fmi2FMUstate *state)
{
    ENTER(instance, fmi2GetFMUstate);
    return status(ctrl_get_state(c, function, state));
}

fmi2Status fmi2SetFMUstate(fmi2Component instance, fmi2FMUstate state)
{
    ENTER(instance, fmi2SetFMUstate);
    return status(ctrl_set_state(c, function, state));
}

fmi2Status fmi2FreeFMUstate(fmi2Component instance, fmi2FMUstate *state)
{
    ENTER(instance, fmi2FreeFMUstate);
    return status(ctrl_free_state(c, function, state));
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component instance, fmi2FMUstate state, size_t *size)
{
    ENTER(instance, fmi2SerializedFMUstateSize);
    return status(ctrl_state_size(c, function, state, size));
}

fmi2Status fmi2SerializeFMUstate(fmi2Component instance, fmi2FMUstate state,
                                 fmi2Byte serializedState[], size_t size)
{
    ENTER(instance, fmi2SerializeFMUstate);
    return status(ctrl_serialize(c, function, state, (unsigned char *)serializedState, size));
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component instance, const fmi2Byte serializedState[],
                                   size_t size, fmi2FMUstate *state)
{
    ENTER(instance, fmi2DeSerializeFMUstate);
    return status(ctrl_deserialize(c, function, (const unsigned char *)serializedState, size, state));
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component instance,
                                        const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    ENTER(instance, fmi2GetDirectionalDerivative);
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown;
    (void)dvUnknown;
    return status(ctrl_error(c, function, "not provided (providesDirectionalDerivative=\"false\")"));
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component instance, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[])
{
    ENTER(instance, fmi2SetRealInputDerivatives);
    (void)vr; (void)nvr; (void)order; (void)value;
    return status(ctrl_error(c, function, "not supported (canInterpolateInputs=\"false\": the "
                             "controller samples its inputs)"));
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component instance, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[], fmi2Real value[])
{
    ENTER(instance, fmi2GetRealOutputDerivatives);
    return status(ctrl_output_derivatives(c, function, vrs(vr), nvr, (const int32_t *)order, value));
}

fmi2Status fmi2DoStep(fmi2Component instance, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    ENTER(instance, fmi2DoStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    return status(ctrl_do_step(c, function, currentCommunicationPoint, communicationStepSize));
}

fmi2Status fmi2CancelStep(fmi2Component instance)
{
    ENTER(instance, fmi2CancelStep);
    return status(ctrl_error(c, function, "no asynchronous step to cancel (fmi2DoStep always "
                             "completes)"));
}

static fmi2Status no_status(fmi2Component instance, const char *function, const void *value)
{
    CtrlInstance *c = ctrl_enter(instance, function, ALL);
    if (c == NULL) return fmi2Error;
    if (value == NULL) return status(ctrl_error(c, function, "value is NULL"));
    return status(ctrl_error(c, function, "no status to report: fmi2DoStep never returns "
                             "fmi2Pending"));
}

fmi2Status fmi2GetStatus(fmi2Component instance, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s;
    return no_status(instance, "fmi2GetStatus", value);
}
fmi2Status fmi2GetRealStatus(fmi2Component instance, const fmi2StatusKind s, fmi2Real *value)
{
    (void)s;
    return no_status(instance, "fmi2GetRealStatus", value);
}
fmi2Status fmi2GetIntegerStatus(fmi2Component instance, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s;
    return no_status(instance, "fmi2GetIntegerStatus", value);
}
fmi2Status fmi2GetBooleanStatus(fmi2Component instance, const fmi2StatusKind s, fmi2Boolean *value)
{
    (void)s;
    return no_status(instance, "fmi2GetBooleanStatus", value);
}
fmi2Status fmi2GetStringStatus(fmi2Component instance, const fmi2StatusKind s, fmi2String *value)
{
    (void)s;
    return no_status(instance, "fmi2GetStringStatus", value);
}
