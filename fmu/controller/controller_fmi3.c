/*
 * FMI 3.0 co-simulation glue of the sleigh controller: translation only,
 * over the same host layer (fmu/src/sleigh_host.c) and model
 * (controller_instance.c) as the FMI 2.0 glue.  The mask table says, per
 * function, which interface and phases it is allowed in; ENTER checks it
 * and names the function.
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

#include "fmi3Functions.h"

#include "controller_instance.h"
#include "controller_variables.h"
#include "sleigh_forward.h"

#define TOKEN "{5d1c7f0e-2b8a-4c63-9f47-0a6e3b9d2c18}"

/* ------------------------------------------------------------ mask table */

#define ANY SLEIGH_ANY_INTERFACE
#define CS SLEIGH_CS
#define OUTPUT_PHASES (PHASE_INITIALIZATION | PHASE_STEP | PHASE_TERMINATED)
#define MASK_fmi3SetDebugLogging ANY, ALL_PHASES
#define MASK_fmi3EnterInitializationMode ANY, PHASE_INSTANTIATED
#define MASK_fmi3ExitInitializationMode ANY, PHASE_INITIALIZATION
#define MASK_fmi3Terminate ANY, PHASE_INITIALIZATION | PHASE_STEP
#define MASK_fmi3Reset ANY, ALL_PHASES
#define MASK_fmi3GetFloat64 ANY, OUTPUT_PHASES
#define MASK_fmi3SetFloat64 ANY, ALL_PHASES
#define MASK_fmi3GetInt32 ANY, ALL_PHASES
#define MASK_fmi3SetInt32 ANY, ALL_PHASES
#define MASK_fmi3GetFMUState ANY, ALL_PHASES
#define MASK_fmi3SetFMUState ANY, ALL_PHASES
#define MASK_fmi3FreeFMUState ANY, ALL_PHASES
#define MASK_fmi3SerializedFMUStateSize ANY, ALL_PHASES
#define MASK_fmi3SerializeFMUState ANY, ALL_PHASES
#define MASK_fmi3DeserializeFMUState ANY, ALL_PHASES
#define MASK_fmi3GetOutputDerivatives CS, OUTPUT_PHASES
#define MASK_fmi3DoStep CS, PHASE_STEP
/* Not supported (any phase; the message says why). */
#define MASK_UNSUPPORTED ANY, ALL_PHASES

/* Declares the function's name and its checked instance h; returns
 * fmi3Error (after the host logged why) when the call is not allowed. */
#define ENTER_MASK(instance, fn, mask)                                  \
    const char *const function = #fn;                                   \
    SleighHost *const h = sleigh_host_enter((instance), function, mask); \
    if (h == NULL) return fmi3Error
#define ENTER(instance, fn) ENTER_MASK(instance, fn, MASK_##fn)

#define FAIL(...) ((fmi3Status)sleigh_host_error(h, function, __VA_ARGS__))

/* --------------------------------------------------------- translation */

typedef char statuses_agree[(fmi3OK == (int)SLEIGH_OK && fmi3Warning == (int)SLEIGH_WARNING &&
                             fmi3Discard == (int)SLEIGH_DISCARD &&
                             fmi3Error == (int)SLEIGH_ERROR) ? 1 : -1];
typedef char types_agree[(sizeof(fmi3ValueReference) == sizeof(unsigned) &&
                          sizeof(fmi3Int32) == sizeof(int32_t)) ? 1 : -1];

static fmi3Status status(SleighStatus s) { return (fmi3Status)s; }
static const unsigned *vrs(const fmi3ValueReference vr[]) { return (const unsigned *)vr; }

static void emit(const SleighHost *h, SleighStatus s, const char *category, const char *message)
{
    ((fmi3LogMessageCallback)h->logger)(h->environment, status(s), category, message);
}

static void *allocate(size_t n, size_t size) { return calloc(n, size); }

static const SleighHostDialect DIALECT = {
    {"Float64", "step mode", "step mode", "an input cannot be set after termination",
     "instantiationToken", "Float64 and Int32"},
    TOKEN,
    0x43544C33u, /* "CTL3", also the first word of a serialised state */
    SLEIGH_LOG_BIT(LOG_STATUS_ERROR) | SLEIGH_LOG_BIT(LOG_CALLS),
    1, 1, CVR_TIME, emit, &CTRL_MODEL, NULL};

/* Every variable is a scalar: nValues must equal nValueReferences. */
#define CHECK_SCALARS(nvr, nv)                                                               \
    do {                                                                                     \
        if ((nv) != (nvr))                                                                   \
            return FAIL("nValues = %zu for %zu value references (all scalars)", (size_t)(nv), \
                        (size_t)(nvr));                                                      \
    } while (0)

/* ------------------------------------------------------- common functions */

const char *fmi3GetVersion(void) { return fmi3Version; }

static SleighInstantiation instantiation(const char *function, fmi3String instanceName,
                                         fmi3String token, fmi3Boolean loggingOn,
                                         fmi3InstanceEnvironment environment,
                                         fmi3LogMessageCallback logger)
{
    SleighInstantiation args;
    args.function = function;
    args.interface = SLEIGH_CS;
    args.instance_name = instanceName;
    args.token = token;
    args.logging_on = loggingOn;
    args.logger = (SleighGenericFunction)logger;
    args.environment = environment;
    args.allocate = allocate;
    args.release = free;
    return args;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible,
                                         fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    const SleighInstantiation args =
        instantiation("fmi3InstantiateCoSimulation", instanceName, instantiationToken, loggingOn,
                      instanceEnvironment, logMessage);
    (void)resourcePath, (void)visible, (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables, (void)intermediateUpdate;
    if (eventModeUsed) {
        sleigh_host_refuse_instantiation(&DIALECT, &args, "eventModeUsed: this FMU has no event "
                                         "mode (hasEventMode=\"false\")");
        return NULL;
    }
    if (nRequiredIntermediateVariables > 0) {
        sleigh_host_refuse_instantiation(&DIALECT, &args, "no intermediate variables are provided");
        return NULL;
    }
    return sleigh_host_instantiate(&DIALECT, &args);
}

/* The other interfaces: refused (co-simulation only). */
#define REFUSE_INTERFACE(fn)                                                                  \
    {                                                                                         \
        const SleighInstantiation args = instantiation(#fn, instanceName, instantiationToken, \
                                                       loggingOn, instanceEnvironment,        \
                                                       logMessage);                           \
        (void)resourcePath, (void)visible;                                                    \
        sleigh_host_refuse_instantiation(&DIALECT, &args, "this FMU is co-simulation only");  \
        return NULL;                                                                          \
    }

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
REFUSE_INTERFACE(fmi3InstantiateModelExchange)

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName,
                                               fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)clockUpdate, (void)lockPreemption, (void)unlockPreemption;
    REFUSE_INTERFACE(fmi3InstantiateScheduledExecution)
}

void fmi3FreeInstance(fmi3Instance instance) { sleigh_host_free((SleighHost *)instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    ENTER(instance, fmi3EnterInitializationMode);
    (void)toleranceDefined;
    (void)tolerance;
    if (ctrl_setup(h, function, startTime, stopTimeDefined, stopTime) != SLEIGH_OK)
        return fmi3Error;
    return status(sleigh_host_enter_phase(h, PHASE_INITIALIZATION));
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    ENTER(instance, fmi3ExitInitializationMode);
    return status(ctrl_exit_initialization(h, function));
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    ENTER(instance, fmi3Terminate);
    return status(ctrl_terminate(h));
}

/* ------------------------------------------------------------ get and set */

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    ENTER(instance, fmi3GetFloat64);
    CHECK_SCALARS(nValueReferences, nValues);
    return status(ctrl_get_real(h, function, vrs(valueReferences), nValueReferences, values));
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    ENTER(instance, fmi3SetFloat64);
    CHECK_SCALARS(nValueReferences, nValues);
    return status(ctrl_set_real(h, function, vrs(valueReferences), nValueReferences, values));
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int32 values[], size_t nValues)
{
    ENTER(instance, fmi3GetInt32);
    CHECK_SCALARS(nValueReferences, nValues);
    return status(ctrl_get_integer(h, function, vrs(valueReferences), nValueReferences, values));
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int32 values[], size_t nValues)
{
    ENTER(instance, fmi3SetInt32);
    CHECK_SCALARS(nValueReferences, nValues);
    return status(ctrl_set_integer(h, function, vrs(valueReferences), nValueReferences, values));
}

/* The getters and setters of the types this FMU has no variable of. */
#define NO_SUCH_ACCESS(access, Type, CType, constness)                                        \
    fmi3Status fmi3##access##Type(fmi3Instance instance,                                     \
                                  const fmi3ValueReference valueReferences[],                \
                                  size_t nValueReferences, constness CType values[],         \
                                  size_t nValues)                                            \
    {                                                                                        \
        ENTER_MASK(instance, fmi3##access##Type, MASK_UNSUPPORTED);                          \
        return status(sleigh_host_no_such_variables(h, function, #Type, vrs(valueReferences), \
                                                    nValueReferences, values, nValues));     \
    }
#define NO_SUCH_TYPE(Type, CType) NO_SUCH_ACCESS(Get, Type, CType, ) NO_SUCH_ACCESS(Set, Type, CType, const)

NO_SUCH_TYPE(Float32, fmi3Float32)
NO_SUCH_TYPE(Int8, fmi3Int8)
NO_SUCH_TYPE(UInt8, fmi3UInt8)
NO_SUCH_TYPE(Int16, fmi3Int16)
NO_SUCH_TYPE(UInt16, fmi3UInt16)
NO_SUCH_TYPE(UInt32, fmi3UInt32)
NO_SUCH_TYPE(Int64, fmi3Int64)
NO_SUCH_TYPE(UInt64, fmi3UInt64)
NO_SUCH_TYPE(Boolean, fmi3Boolean)
NO_SUCH_TYPE(String, fmi3String)

/* --------------------------------------------------------- co-simulation */

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues)
{
    ENTER(instance, fmi3GetOutputDerivatives);
    CHECK_SCALARS(nValueReferences, nValues);
    return status(ctrl_output_derivatives(h, function, vrs(valueReferences), nValueReferences,
                                          orders, values));
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    ENTER(instance, fmi3DoStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (sleigh_host_check_outputs(h, function, eventHandlingNeeded && terminateSimulation &&
                                                   earlyReturn && lastSuccessfulTime))
        return fmi3Error;
    *eventHandlingNeeded = *terminateSimulation = *earlyReturn = fmi3False;
    return status(ctrl_do_step(h, function, currentCommunicationPoint, communicationStepSize,
                               lastSuccessfulTime));
}

/* ------------------------------------------------ unsupported features */

#define UNSUPPORTED(fn, why)                                     \
    {                                                            \
        ENTER_MASK(instance, fn, MASK_UNSUPPORTED);              \
        return status(sleigh_host_unsupported(h, function, why)); \
    }
#define NO_CLOCKS "this FMU has no clocks"
#define NO_STRUCTURAL "this FMU has no structural parameters"
#define NO_EVENT_MODE "this FMU is co-simulation without event mode (hasEventMode=\"false\")"
#define NOT_ME "this FMU is co-simulation only"
#define NO_DEPENDENCIES \
    "per-element dependencies are not provided (providesPerElementDependencies=\"false\")"
/* The arguments of these functions are not used: the instance is enough. */
#define VR_ARGS const fmi3ValueReference valueReferences[], size_t nValueReferences
#define UNUSED_VR_ARGS (void)valueReferences, (void)nValueReferences
#define PARTIAL_ARGS                                                                        \
    const fmi3ValueReference unknowns[], size_t nUnknowns, const fmi3ValueReference knowns[], \
        size_t nKnowns, const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],  \
        size_t nSensitivity
#define UNUSED_PARTIAL_ARGS                                                             \
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, \
        (void)sensitivity, (void)nSensitivity

fmi3Status fmi3GetBinary(fmi3Instance instance, VR_ARGS, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues)
{
    UNUSED_VR_ARGS, (void)valueSizes, (void)values, (void)nValues;
    UNSUPPORTED(fmi3GetBinary, "this FMU has no Binary variables")
}

fmi3Status fmi3SetBinary(fmi3Instance instance, VR_ARGS, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues)
{
    UNUSED_VR_ARGS, (void)valueSizes, (void)values, (void)nValues;
    UNSUPPORTED(fmi3SetBinary, "this FMU has no Binary variables")
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance)
UNSUPPORTED(fmi3EnterEventMode, NO_EVENT_MODE)
fmi3Status fmi3EnterStepMode(fmi3Instance instance)
UNSUPPORTED(fmi3EnterStepMode, NO_EVENT_MODE ": fmi3ExitInitializationMode enters step mode")
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
UNSUPPORTED(fmi3EnterConfigurationMode, NO_STRUCTURAL)
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
UNSUPPORTED(fmi3ExitConfigurationMode, NO_STRUCTURAL)
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
UNSUPPORTED(fmi3EvaluateDiscreteStates, NO_EVENT_MODE)

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime)
{
    (void)discreteStatesNeedUpdate, (void)terminateSimulation;
    (void)nominalsOfContinuousStatesChanged, (void)valuesOfContinuousStatesChanged;
    (void)nextEventTimeDefined, (void)nextEventTime;
    UNSUPPORTED(fmi3UpdateDiscreteStates, NO_EVENT_MODE)
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    (void)valueReference, (void)nDependencies;
    UNSUPPORTED(fmi3GetNumberOfVariableDependencies, NO_DEPENDENCIES)
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies)
{
    (void)dependent, (void)elementIndicesOfDependent, (void)independents;
    (void)elementIndicesOfIndependents, (void)dependencyKinds, (void)nDependencies;
    UNSUPPORTED(fmi3GetVariableDependencies, NO_DEPENDENCIES)
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, PARTIAL_ARGS)
{
    UNUSED_PARTIAL_ARGS;
    UNSUPPORTED(fmi3GetDirectionalDerivative,
                "directional derivatives are not provided (providesDirectionalDerivatives=\"false\")")
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, PARTIAL_ARGS)
{
    UNUSED_PARTIAL_ARGS;
    UNSUPPORTED(fmi3GetAdjointDerivative,
                "adjoint derivatives are not provided (providesAdjointDerivatives=\"false\")")
}

fmi3Status fmi3GetClock(fmi3Instance instance, VR_ARGS, fmi3Clock values[])
{
    UNUSED_VR_ARGS, (void)values;
    UNSUPPORTED(fmi3GetClock, NO_CLOCKS)
}

fmi3Status fmi3SetClock(fmi3Instance instance, VR_ARGS, const fmi3Clock values[])
{
    UNUSED_VR_ARGS, (void)values;
    UNSUPPORTED(fmi3SetClock, NO_CLOCKS)
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, VR_ARGS, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[])
{
    UNUSED_VR_ARGS, (void)intervals, (void)qualifiers;
    UNSUPPORTED(fmi3GetIntervalDecimal, NO_CLOCKS)
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, VR_ARGS, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
{
    UNUSED_VR_ARGS, (void)counters, (void)resolutions, (void)qualifiers;
    UNSUPPORTED(fmi3GetIntervalFraction, NO_CLOCKS)
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, VR_ARGS, fmi3Float64 shifts[])
{
    UNUSED_VR_ARGS, (void)shifts;
    UNSUPPORTED(fmi3GetShiftDecimal, NO_CLOCKS)
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, VR_ARGS, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[])
{
    UNUSED_VR_ARGS, (void)counters, (void)resolutions;
    UNSUPPORTED(fmi3GetShiftFraction, NO_CLOCKS)
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, VR_ARGS, const fmi3Float64 intervals[])
{
    UNUSED_VR_ARGS, (void)intervals;
    UNSUPPORTED(fmi3SetIntervalDecimal, NO_CLOCKS)
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, VR_ARGS, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[])
{
    UNUSED_VR_ARGS, (void)counters, (void)resolutions;
    UNSUPPORTED(fmi3SetIntervalFraction, NO_CLOCKS)
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, VR_ARGS, const fmi3Float64 shifts[])
{
    UNUSED_VR_ARGS, (void)shifts;
    UNSUPPORTED(fmi3SetShiftDecimal, NO_CLOCKS)
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, VR_ARGS, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[])
{
    UNUSED_VR_ARGS, (void)counters, (void)resolutions;
    UNSUPPORTED(fmi3SetShiftFraction, NO_CLOCKS)
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    (void)clockReference, (void)activationTime;
    UNSUPPORTED(fmi3ActivateModelPartition, "this FMU implements no scheduled execution")
}

/* Model exchange. */
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
UNSUPPORTED(fmi3EnterContinuousTimeMode, NOT_ME)

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint, (void)enterEventMode, (void)terminateSimulation;
    UNSUPPORTED(fmi3CompletedIntegratorStep, NOT_ME)
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    (void)time;
    UNSUPPORTED(fmi3SetTime, NOT_ME)
}

#define ME_VECTOR(fn, constness)                                        \
    fmi3Status fn(fmi3Instance instance, constness fmi3Float64 x[], size_t nx) \
    {                                                                   \
        (void)x, (void)nx;                                              \
        UNSUPPORTED(fn, NOT_ME)                                         \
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
        UNSUPPORTED(fn, NOT_ME)                         \
    }
ME_NUMBER(fmi3GetNumberOfEventIndicators)
ME_NUMBER(fmi3GetNumberOfContinuousStates)

/* ------------------------------------------- forwarded as in FMI 2.0 */

/* sleigh_forward.h's host functions under their FMI 3.0 names and types. */
typedef fmi3Instance INSTANCE_T; typedef fmi3FMUState STATE_T; typedef fmi3Byte BYTE_T;
typedef fmi3Float64 REAL_T; typedef fmi3Boolean BOOLEAN_T; typedef fmi3String STRING_T;
#define AS_FMI3_FUNCTION(fmi2_name, fmi3_name, parameters, call) \
    SLEIGH_FORWARD_FUNCTION(fmi3Status, fmi3_name, parameters, call)
SLEIGH_FORWARDED_HOST(AS_FMI3_FUNCTION)
