/*
 * FMI 3.0 co-simulation glue of the sleigh controller: translation only,
 * over the same host layer (controller_instance.c) as the FMI 2.0 glue.
 *
 * Implemented: co-simulation instantiation and state machine (no event
 * mode), Float64 and Int32 (law) get/set, output derivatives of tau
 * (orders 1 and 2), FMU state with serialisation.  Everything the
 * controller has no use for (other types, model exchange, scheduled
 * execution, clocks, configuration mode, dependencies, directional
 * derivatives) is exported and returns fmi3Error with a message saying why.
 * FMI 3.0 has no allocator callbacks: memory comes from calloc/free.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#include "controller_instance.h"
#include "controller_variables.h"

#define TOKEN "{5d1c7f0e-2b8a-4c63-9f47-0a6e3b9d2c18}"

#define ALL CPHASE_ANY
#define MASK_fmi3SetDebugLogging ALL
#define MASK_fmi3EnterInitializationMode CPHASE_INSTANTIATED
#define MASK_fmi3ExitInitializationMode CPHASE_INITIALIZATION
#define MASK_fmi3Terminate (CPHASE_INITIALIZATION | CPHASE_STEP)
#define MASK_fmi3Reset ALL
#define MASK_fmi3GetFloat64 (CPHASE_INITIALIZATION | CPHASE_STEP | CPHASE_TERMINATED)
#define MASK_fmi3SetFloat64 ALL
#define MASK_fmi3GetInt32 ALL
#define MASK_fmi3SetInt32 ALL
#define MASK_fmi3GetFMUState ALL
#define MASK_fmi3SetFMUState ALL
#define MASK_fmi3FreeFMUState ALL
#define MASK_fmi3SerializedFMUStateSize ALL
#define MASK_fmi3SerializeFMUState ALL
#define MASK_fmi3DeserializeFMUState ALL
#define MASK_fmi3GetOutputDerivatives (CPHASE_INITIALIZATION | CPHASE_STEP | CPHASE_TERMINATED)
#define MASK_fmi3DoStep CPHASE_STEP

#define ENTER(instance, fn)                                                 \
    const char *const function = #fn;                                       \
    CtrlInstance *const c = ctrl_enter((instance), function, MASK_##fn);    \
    if (c == NULL) return fmi3Error

typedef char statuses_agree[(fmi3OK == (int)CTRL_OK && fmi3Warning == (int)CTRL_WARNING &&
                             fmi3Discard == (int)CTRL_DISCARD && fmi3Error == (int)CTRL_ERROR)
                                ? 1 : -1];
typedef char types_agree[(sizeof(fmi3ValueReference) == sizeof(unsigned) &&
                          sizeof(fmi3Int32) == sizeof(int32_t)) ? 1 : -1];

static fmi3Status status(CtrlStatus s) { return (fmi3Status)s; }
static const unsigned *vrs(const fmi3ValueReference vr[]) { return (const unsigned *)vr; }

static void emit(const CtrlInstance *c, CtrlStatus s, const char *category, const char *message)
{
    ((fmi3LogMessageCallback)c->logger)(c->environment, status(s), category, message);
}

static void *allocate(size_t n, size_t size) { return calloc(n, size); }

static const CtrlDialect DIALECT = {TOKEN, "instantiationToken", 0x43544C33u /* "CTL3" */, 1, 1,
                                    emit};

/* Every variable is a scalar: nValues must equal nValueReferences. */
#define CHECK_SCALARS(nvr, nv)                                                               \
    do {                                                                                     \
        if ((nv) != (nvr))                                                                   \
            return status(ctrl_error(c, function, "nValues = %zu for %zu value references "  \
                                     "(all scalars)", (size_t)(nv), (size_t)(nvr)));          \
    } while (0)

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t n,
                               const fmi3String categories[])
{
    ENTER(instance, fmi3SetDebugLogging);
    return status(ctrl_set_debug_logging(c, function, loggingOn, n, categories));
}

static void refuse(const char *function, fmi3String name, fmi3InstanceEnvironment environment,
                   fmi3LogMessageCallback logger, const char *why)
{
    CtrlInstance refused;
    memset(&refused, 0, sizeof refused);
    refused.dialect = &DIALECT;
    refused.logger = (CtrlGenericFunction)logger;
    refused.environment = environment;
    refused.instance_name = (char *)(name ? name : "?");
    ctrl_error(&refused, function, "%s", why);
}

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate)
{
    CtrlInstantiation args;
    (void)resourcePath; (void)visible; (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables; (void)intermediateUpdate;
    if (eventModeUsed) {
        refuse("fmi3InstantiateCoSimulation", instanceName, instanceEnvironment, logMessage,
               "eventModeUsed: this FMU has no event mode (hasEventMode=\"false\")");
        return NULL;
    }
    if (nRequiredIntermediateVariables > 0) {
        refuse("fmi3InstantiateCoSimulation", instanceName, instanceEnvironment, logMessage,
               "no intermediate variables are provided");
        return NULL;
    }
    args.function = "fmi3InstantiateCoSimulation";
    args.instance_name = instanceName;
    args.token = instantiationToken;
    args.logging_on = loggingOn;
    args.logger = (CtrlGenericFunction)logMessage;
    args.environment = instanceEnvironment;
    args.allocate = allocate;
    args.release = free;
    return ctrl_instantiate(&DIALECT, &args);
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    refuse("fmi3InstantiateModelExchange", instanceName, instanceEnvironment, logMessage,
           "this FMU is co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    refuse("fmi3InstantiateScheduledExecution", instanceName, instanceEnvironment, logMessage,
           "this FMU is co-simulation only");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) { ctrl_free((CtrlInstance *)instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    CtrlStatus s;
    ENTER(instance, fmi3EnterInitializationMode);
    (void)toleranceDefined;
    (void)tolerance;
    s = ctrl_setup(c, function, startTime, stopTimeDefined, stopTime);
    if (s == CTRL_OK) c->phase = CPHASE_INITIALIZATION;
    return status(s);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    ENTER(instance, fmi3ExitInitializationMode);
    return status(ctrl_exit_initialization(c, function));
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    ENTER(instance, fmi3Terminate);
    (void)function;
    return status(ctrl_terminate(c));
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    ENTER(instance, fmi3Reset);
    (void)function;
    return status(ctrl_reset(c));
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    ENTER(instance, fmi3GetFloat64);
    CHECK_SCALARS(nValueReferences, nValues);
    return status(ctrl_get_real(c, function, vrs(valueReferences), nValueReferences, values));
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    ENTER(instance, fmi3SetFloat64);
    CHECK_SCALARS(nValueReferences, nValues);
    return status(ctrl_set_real(c, function, vrs(valueReferences), nValueReferences, values));
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int32 values[], size_t nValues)
{
    ENTER(instance, fmi3GetInt32);
    CHECK_SCALARS(nValueReferences, nValues);
    return status(ctrl_get_integer(c, function, vrs(valueReferences), nValueReferences, values));
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int32 values[], size_t nValues)
{
    ENTER(instance, fmi3SetInt32);
    CHECK_SCALARS(nValueReferences, nValues);
    return status(ctrl_set_integer(c, function, vrs(valueReferences), nValueReferences, values));
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *state)
{
    ENTER(instance, fmi3GetFMUState);
    return status(ctrl_get_state(c, function, state));
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState state)
{
    ENTER(instance, fmi3SetFMUState);
    return status(ctrl_set_state(c, function, state));
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *state)
{
    ENTER(instance, fmi3FreeFMUState);
    return status(ctrl_free_state(c, function, state));
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState state, size_t *size)
{
    ENTER(instance, fmi3SerializedFMUStateSize);
    return status(ctrl_state_size(c, function, state, size));
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState state,
                                 fmi3Byte serializedState[], size_t size)
{
    ENTER(instance, fmi3SerializeFMUState);
    return status(ctrl_serialize(c, function, state, (unsigned char *)serializedState, size));
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *state)
{
    ENTER(instance, fmi3DeserializeFMUState);
    return status(ctrl_deserialize(c, function, (const unsigned char *)serializedState, size, state));
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues)
{
    ENTER(instance, fmi3GetOutputDerivatives);
    CHECK_SCALARS(nValueReferences, nValues);
    return status(ctrl_output_derivatives(c, function, vrs(valueReferences), nValueReferences,
                                          orders, values));
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    CtrlStatus s;
    ENTER(instance, fmi3DoStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (eventHandlingNeeded == NULL || terminateSimulation == NULL || earlyReturn == NULL ||
        lastSuccessfulTime == NULL)
        return status(ctrl_error(c, function, "an output argument (eventHandlingNeeded, "
                                 "terminateSimulation, earlyReturn, lastSuccessfulTime) is NULL"));
    s = ctrl_do_step(c, function, currentCommunicationPoint, communicationStepSize);
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = c->time;
    return status(s);
}

/* ------------------------------------------------- what the controller has no use for */

static fmi3Status unsupported(fmi3Instance instance, const char *function, const char *why)
{
    CtrlInstance *c = ctrl_enter(instance, function, ALL);
    if (c == NULL) return fmi3Error;
    return status(ctrl_error(c, function, "%s", why));
}

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif

#define NO_TYPE(name, type, ctype)                                                              \
    fmi3Status fmi3Get##name(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,   \
                             ctype values[], size_t nValues)                                    \
    {                                                                                           \
        CtrlInstance *const c = ctrl_enter(instance, "fmi3Get" #name, ALL);                     \
        if (c == NULL) return fmi3Error;                                                        \
        return status(ctrl_no_such_variables(c, "fmi3Get" #name, type, vrs(vr), nvr, values));  \
    }                                                                                           \
    fmi3Status fmi3Set##name(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,   \
                             const ctype values[], size_t nValues)                              \
    {                                                                                           \
        CtrlInstance *const c = ctrl_enter(instance, "fmi3Set" #name, ALL);                     \
        if (c == NULL) return fmi3Error;                                                        \
        return status(ctrl_no_such_variables(c, "fmi3Set" #name, type, vrs(vr), nvr, values));  \
    }
NO_TYPE(Float32, "Float32", fmi3Float32)
NO_TYPE(Int8, "Int8", fmi3Int8)
NO_TYPE(UInt8, "UInt8", fmi3UInt8)
NO_TYPE(Int16, "Int16", fmi3Int16)
NO_TYPE(UInt16, "UInt16", fmi3UInt16)
NO_TYPE(UInt32, "UInt32", fmi3UInt32)
NO_TYPE(Int64, "Int64", fmi3Int64)
NO_TYPE(UInt64, "UInt64", fmi3UInt64)
NO_TYPE(Boolean, "Boolean", fmi3Boolean)
NO_TYPE(String, "String", fmi3String)
fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Clock values[])
{
    return unsupported(instance, "fmi3GetClock", "no clocks");
}
fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Clock values[])
{
    return unsupported(instance, "fmi3SetClock", "no clocks");
}
#undef NO_TYPE

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues)
{
    return unsupported(instance, "fmi3GetBinary", "no Binary variables");
}
fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues)
{
    return unsupported(instance, "fmi3SetBinary", "no Binary variables");
}

#define NOT_CS "not available: this FMU is co-simulation without event mode"
fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterEventMode", NOT_CS);
}
fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterStepMode", NOT_CS " (initialization ends in step mode)");
}
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterConfigurationMode", "no structural parameters");
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3ExitConfigurationMode", "no structural parameters");
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EvaluateDiscreteStates", NOT_CS);
}
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime)
{
    return unsupported(instance, "fmi3UpdateDiscreteStates", NOT_CS);
}
fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference vr,
                                               size_t *n)
{
    return unsupported(instance, "fmi3GetNumberOfVariableDependencies",
                       "not provided (providesPerElementDependencies=\"false\")");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t n)
{
    return unsupported(instance, "fmi3GetVariableDependencies",
                       "not provided (providesPerElementDependencies=\"false\")");
}
fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                        size_t nUnknowns, const fmi3ValueReference knowns[],
                                        size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity)
{
    return unsupported(instance, "fmi3GetDirectionalDerivative",
                       "not provided (providesDirectionalDerivatives=\"false\")");
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity)
{
    return unsupported(instance, "fmi3GetAdjointDerivative",
                       "not provided (providesAdjointDerivatives=\"false\")");
}
#define NO_CLOCKS "no clocks"
fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
{
    return unsupported(instance, "fmi3GetIntervalDecimal", NO_CLOCKS);
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[])
{
    return unsupported(instance, "fmi3GetIntervalFraction", NO_CLOCKS);
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               fmi3Float64 shifts[])
{
    return unsupported(instance, "fmi3GetShiftDecimal", NO_CLOCKS);
}
fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                fmi3UInt64 counters[], fmi3UInt64 resolutions[])
{
    return unsupported(instance, "fmi3GetShiftFraction", NO_CLOCKS);
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[])
{
    return unsupported(instance, "fmi3SetIntervalDecimal", NO_CLOCKS);
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    return unsupported(instance, "fmi3SetIntervalFraction", NO_CLOCKS);
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Float64 shifts[])
{
    return unsupported(instance, "fmi3SetShiftDecimal", NO_CLOCKS);
}
fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    return unsupported(instance, "fmi3SetShiftFraction", NO_CLOCKS);
}
fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    return unsupported(instance, "fmi3ActivateModelPartition", "not scheduled execution");
}
#define NOT_ME "not available: this FMU is co-simulation only"
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterContinuousTimeMode", NOT_ME);
}
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    return unsupported(instance, "fmi3CompletedIntegratorStep", NOT_ME);
}
fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    return unsupported(instance, "fmi3SetTime", NOT_ME);
}
fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 x[], size_t nx)
{
    return unsupported(instance, "fmi3SetContinuousStates", NOT_ME);
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 x[], size_t nx)
{
    return unsupported(instance, "fmi3GetContinuousStateDerivatives", NOT_ME);
}
fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 z[], size_t nz)
{
    return unsupported(instance, "fmi3GetEventIndicators", NOT_ME);
}
fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t nx)
{
    return unsupported(instance, "fmi3GetContinuousStates", NOT_ME);
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t nx)
{
    return unsupported(instance, "fmi3GetNominalsOfContinuousStates", NOT_ME);
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *n)
{
    return unsupported(instance, "fmi3GetNumberOfEventIndicators", NOT_ME);
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *n)
{
    return unsupported(instance, "fmi3GetNumberOfContinuousStates", NOT_ME);
}

#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
