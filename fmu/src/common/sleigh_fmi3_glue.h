/*
 * What every FMI 3.0 glue has alike (the plant's fmi3_glue.c and the
 * controller's controller_fmi3.c), written once: the entry macros over the
 * glue's mask table, the translation of statuses and value references, the
 * logger and allocator, instantiation (of the glue's DIALECT), the scalar
 * check, the functions forwarded alike (sleigh_forward.h's host list, the
 * start of initialisation, the step and output derivatives) under FMI 3.0
 * names and types, the getters and setters of the types neither FMU has
 * variables of, and the functions of the features neither has (clocks,
 * configuration mode, scheduled execution, discrete states, per-element
 * dependencies), each returning fmi3Error with a message saying why.  It
 * defines functions that check the glue's mask table (MASK_<name>): one
 * glue of a binary includes it, after that table.
 */
#ifndef SLEIGH_FMI3_GLUE_H
#define SLEIGH_FMI3_GLUE_H

#include <stdint.h>
#include <stdlib.h>

#include "fmi3Functions.h"

#include "sleigh_forward.h"
#include "sleigh_host.h"

/* Not supported (any phase; the message says why). */
#define SLEIGH_MASK_UNSUPPORTED SLEIGH_ANY_INTERFACE, SLEIGH_ALL_PHASES

/* Declares the function's name and its checked instance h; returns
 * fmi3Error (after the host logged why) when the call is not allowed by
 * mask (SLEIGH_ENTER: the glue's MASK_<fn>). */
#define SLEIGH_ENTER_MASK(instance, fn, mask)                           \
    const char *const function = #fn;                                   \
    SleighHost *const h = sleigh_host_enter((instance), function, mask); \
    if (h == NULL) return fmi3Error
#define SLEIGH_ENTER(instance, fn) SLEIGH_ENTER_MASK(instance, fn, MASK_##fn)

#define SLEIGH_FAIL(...) ((fmi3Status)sleigh_host_error(h, function, __VA_ARGS__))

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

/* FMI 3.0 has no allocator callbacks. */
static void *allocate(size_t n, size_t size) { return calloc(n, size); }

static SleighInstantiation instantiation(const char *function, SleighInterface interface,
                                         fmi3String instanceName, fmi3String token,
                                         fmi3Boolean loggingOn,
                                         fmi3InstanceEnvironment environment,
                                         fmi3LogMessageCallback logger)
{
    SleighInstantiation args;
    args.function = function;
    args.interface = interface;
    args.instance_name = instanceName;
    args.token = token;
    args.logging_on = loggingOn;
    args.logger = (SleighGenericFunction)logger;
    args.environment = environment;
    args.allocate = allocate;
    args.release = free;
    return args;
}

/* Every variable is a scalar: nValues must equal nValueReferences. */
#define SLEIGH_CHECK_SCALARS(nvr, nv)                                                        \
    do {                                                                                     \
        if ((nv) != (nvr))                                                                   \
            return SLEIGH_FAIL("nValues = %zu for %zu value references (all scalars)",        \
                               (size_t)(nv), (size_t)(nvr));                                 \
    } while (0)

/* A getter or setter of scalars of one type: the glue's mask, the scalar
 * check, then call(h, function, value references, n, values). */
#define SLEIGH_SCALAR_ACCESS(fn, CType, constness, call)                                   \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference valueReferences[],     \
                  size_t nValueReferences, constness CType values[], size_t nValues)      \
    {                                                                                     \
        SLEIGH_ENTER(instance, fn);                                                       \
        SLEIGH_CHECK_SCALARS(nValueReferences, nValues);                                  \
        return status(call(h, function, vrs(valueReferences), nValueReferences, values)); \
    }

/* sleigh_forward.h's lists under FMI 3.0 names and types. */
typedef fmi3Instance INSTANCE_T; typedef fmi3FMUState STATE_T; typedef fmi3Byte BYTE_T;
typedef fmi3Float64 REAL_T; typedef fmi3Boolean BOOLEAN_T; typedef fmi3String STRING_T;
#define AS_FMI3_FUNCTION(fmi2_name, fmi3_name, parameters, call) \
    SLEIGH_FORWARD_FUNCTION(fmi3Status, fmi3_name, parameters, call)

/* ----------------------------------------------------- instantiation */

/* Each glue defines its version's dialect under this name. */
static const SleighHostDialect DIALECT;

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    const SleighInstantiation args =
        instantiation("fmi3InstantiateModelExchange", SLEIGH_ME, instanceName, instantiationToken,
                      loggingOn, instanceEnvironment, logMessage);
    (void)resourcePath;
    (void)visible;
    return sleigh_host_instantiate(&DIALECT, &args);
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
        instantiation("fmi3InstantiateCoSimulation", SLEIGH_CS, instanceName, instantiationToken,
                      loggingOn, instanceEnvironment, logMessage);
    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed; /* allowed, never used: the FMU does not return early */
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    if (eventModeUsed) {
        sleigh_host_refuse_instantiation(&DIALECT, &args, "eventModeUsed, but this FMU has no "
                                         "event mode (hasEventMode=\"false\")");
        return NULL;
    }
    if (nRequiredIntermediateVariables > 0) {
        sleigh_host_refuse_instantiation(&DIALECT, &args, "%zu required intermediate variables, "
                                         "but this FMU provides no intermediate update",
                                         nRequiredIntermediateVariables);
        return NULL;
    }
    return sleigh_host_instantiate(&DIALECT, &args);
}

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
    const SleighInstantiation args =
        instantiation("fmi3InstantiateScheduledExecution", SLEIGH_CS, instanceName,
                      instantiationToken, loggingOn, instanceEnvironment, logMessage);
    (void)resourcePath;
    (void)visible;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    sleigh_host_refuse_instantiation(&DIALECT, &args, "not supported: this FMU implements %s only",
                                     sleigh_interfaces_name(DIALECT.model->interfaces));
    return NULL;
}

const char *fmi3GetVersion(void) { return fmi3Version; }
void fmi3FreeInstance(fmi3Instance instance) { sleigh_host_free((SleighHost *)instance); }

/* ---------------------------------------------- forwarded to the model */

SLEIGH_FORWARDED_HOST(AS_FMI3_FUNCTION)

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    SLEIGH_ENTER(instance, fmi3EnterInitializationMode);
    if (sleigh_host_start(h, function, toleranceDefined, tolerance, startTime, stopTimeDefined,
                          stopTime) != SLEIGH_OK)
        return fmi3Error;
    return status(sleigh_host_enter_phase(h, PHASE_INITIALIZATION));
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues)
{
    SLEIGH_ENTER(instance, fmi3GetOutputDerivatives);
    SLEIGH_CHECK_SCALARS(nValueReferences, nValues);
    return status(sleigh_host_output_derivatives(h, function, vrs(valueReferences),
                                                 nValueReferences, orders, values));
}

/*
 * FMI 3.0, fmi3DoStep, earlyReturn: "earlyReturn = fmi3True must not be
 * used to signal that the requested step was not completed due to an
 * error. [...] Alternatively, the function can return with fmi3Discard, if
 * the FMU is in the same state as before the call, i.e. the output argument
 * values are undefined, but the computation may continue."  So a failed
 * step restores the state at currentCommunicationPoint and stays in step
 * mode; lastSuccessfulTime is set to that time all the same.
 */
fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    SLEIGH_ENTER(instance, fmi3DoStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (sleigh_host_check_outputs(h, function, eventHandlingNeeded && terminateSimulation &&
                                                   earlyReturn && lastSuccessfulTime))
        return fmi3Error;
    *eventHandlingNeeded = *terminateSimulation = *earlyReturn = fmi3False;
    return status(sleigh_host_do_step(h, function, currentCommunicationPoint,
                                      communicationStepSize, lastSuccessfulTime));
}

/* ------------------------------------------- types without variables */

/* The getters and setters of a type the FMU has no variable of. */
#define SLEIGH_NO_SUCH_ACCESS(access, Type, CType, constness)                                 \
    fmi3Status fmi3##access##Type(fmi3Instance instance,                                     \
                                  const fmi3ValueReference valueReferences[],                \
                                  size_t nValueReferences, constness CType values[],         \
                                  size_t nValues)                                            \
    {                                                                                        \
        SLEIGH_ENTER_MASK(instance, fmi3##access##Type, SLEIGH_MASK_UNSUPPORTED);            \
        return status(sleigh_host_no_such_variables(h, function, #Type, vrs(valueReferences), \
                                                    nValueReferences, values, nValues));     \
    }
#define SLEIGH_NO_SUCH_TYPE(Type, CType) \
    SLEIGH_NO_SUCH_ACCESS(Get, Type, CType, ) SLEIGH_NO_SUCH_ACCESS(Set, Type, CType, const)

SLEIGH_NO_SUCH_TYPE(Float32, fmi3Float32)
SLEIGH_NO_SUCH_TYPE(Int8, fmi3Int8)
SLEIGH_NO_SUCH_TYPE(UInt8, fmi3UInt8)
SLEIGH_NO_SUCH_TYPE(Int16, fmi3Int16)
SLEIGH_NO_SUCH_TYPE(UInt16, fmi3UInt16)
SLEIGH_NO_SUCH_TYPE(UInt32, fmi3UInt32)
SLEIGH_NO_SUCH_TYPE(Int64, fmi3Int64)
SLEIGH_NO_SUCH_TYPE(UInt64, fmi3UInt64)
SLEIGH_NO_SUCH_TYPE(Boolean, fmi3Boolean)
SLEIGH_NO_SUCH_TYPE(String, fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues)
{
    SLEIGH_ENTER_MASK(instance, fmi3GetBinary, SLEIGH_MASK_UNSUPPORTED);
    if (nValueReferences > 0 && valueSizes == NULL)
        return SLEIGH_FAIL("not supported: valueSizes is NULL and there is no Binary variable");
    return status(sleigh_host_no_such_variables(h, function, "Binary", vrs(valueReferences),
                                                nValueReferences, values, nValues));
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues)
{
    SLEIGH_ENTER_MASK(instance, fmi3SetBinary, SLEIGH_MASK_UNSUPPORTED);
    if (nValueReferences > 0 && valueSizes == NULL)
        return SLEIGH_FAIL("not supported: valueSizes is NULL and there is no Binary variable");
    return status(sleigh_host_no_such_variables(h, function, "Binary", vrs(valueReferences),
                                                nValueReferences, values, nValues));
}

/* ------------------------------------------------ unsupported features */

#define SLEIGH_UNSUPPORTED(fn, why)                              \
    {                                                            \
        SLEIGH_ENTER_MASK(instance, fn, SLEIGH_MASK_UNSUPPORTED);              \
        return status(sleigh_host_unsupported(h, function, why)); \
    }
#define NO_CLOCKS "this FMU has no clocks"
#define NO_STRUCTURAL "this FMU has no structural parameters"
#define IN_XML "the dependencies are in <ModelStructure> of modelDescription.xml"
/* The arguments of these functions are not used: the instance is enough. */
#define VR_ARGS const fmi3ValueReference valueReferences[], size_t nValueReferences
#define UNUSED_VR_ARGS (void)valueReferences, (void)nValueReferences

fmi3Status fmi3EnterStepMode(fmi3Instance instance)
SLEIGH_UNSUPPORTED(fmi3EnterStepMode, "without event mode (hasEventMode=\"false\") "
            "fmi3ExitInitializationMode enters step mode")
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
SLEIGH_UNSUPPORTED(fmi3EnterConfigurationMode, NO_STRUCTURAL)
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
SLEIGH_UNSUPPORTED(fmi3ExitConfigurationMode, NO_STRUCTURAL)
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
SLEIGH_UNSUPPORTED(fmi3EvaluateDiscreteStates,
            "this FMU has no discrete states (providesEvaluateDiscreteStates=\"false\")")

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    (void)valueReference, (void)nDependencies;
    SLEIGH_UNSUPPORTED(fmi3GetNumberOfVariableDependencies, IN_XML)
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies)
{
    (void)dependent, (void)elementIndicesOfDependent, (void)independents;
    (void)elementIndicesOfIndependents, (void)dependencyKinds, (void)nDependencies;
    SLEIGH_UNSUPPORTED(fmi3GetVariableDependencies, IN_XML)
}

/* A clock function of this FMU, which has no clocks: its name, the (void) casts of its own
 * parameters, then those parameters (after the value references). */
#define NO_CLOCK(fn, unused, ...)                                  \
    fmi3Status fn(fmi3Instance instance, VR_ARGS, __VA_ARGS__) \
    {                                                          \
        UNUSED_VR_ARGS, unused;                                \
        SLEIGH_UNSUPPORTED(fn, NO_CLOCKS)                      \
    }

NO_CLOCK(fmi3GetClock, (void)values, fmi3Clock values[])
NO_CLOCK(fmi3SetClock, (void)values, const fmi3Clock values[])
NO_CLOCK(fmi3GetIntervalDecimal, ((void)intervals, (void)qualifiers),
         fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
NO_CLOCK(fmi3GetIntervalFraction, ((void)counters, (void)resolutions, (void)qualifiers),
         fmi3UInt64 counters[], fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
NO_CLOCK(fmi3GetShiftDecimal, (void)shifts, fmi3Float64 shifts[])
NO_CLOCK(fmi3GetShiftFraction, ((void)counters, (void)resolutions),
         fmi3UInt64 counters[], fmi3UInt64 resolutions[])
NO_CLOCK(fmi3SetIntervalDecimal, (void)intervals, const fmi3Float64 intervals[])
NO_CLOCK(fmi3SetIntervalFraction, ((void)counters, (void)resolutions),
         const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
NO_CLOCK(fmi3SetShiftDecimal, (void)shifts, const fmi3Float64 shifts[])
NO_CLOCK(fmi3SetShiftFraction, ((void)counters, (void)resolutions),
         const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    (void)clockReference, (void)activationTime;
    SLEIGH_UNSUPPORTED(fmi3ActivateModelPartition, "this FMU implements no scheduled execution")
}

/* The helpers of this header alone; what the glue uses after it stays (SLEIGH_ENTER, SLEIGH_FAIL,
 * SLEIGH_SCALAR_ACCESS, SLEIGH_NO_SUCH_TYPE, SLEIGH_UNSUPPORTED and what they expand to). */
#undef NO_CLOCK
#undef NO_CLOCKS
#undef NO_STRUCTURAL
#undef IN_XML
#undef VR_ARGS
#undef UNUSED_VR_ARGS

#endif
