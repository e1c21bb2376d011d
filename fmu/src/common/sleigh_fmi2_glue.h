/*
 * What every FMI 2.0 glue has alike (the plant's fmi2_glue.c and the
 * controller's controller_fmi2.c), written once: the entry macro over the
 * glue's mask table, the translation of statuses and value references, the
 * logger, instantiation (of the glue's DIALECT), the functions forwarded
 * alike (sleigh_forward.h's host list, the experiment setup, the step and
 * output derivatives) under FMI 2.0 names and types, and the functions that
 * only name the version or free the instance.  It defines functions that
 * check the glue's mask table (MASK_<name>): one glue of a binary includes
 * it, after that table.
 */
#ifndef SLEIGH_FMI2_GLUE_H
#define SLEIGH_FMI2_GLUE_H

#include <stdint.h>

#include "fmi2Functions.h"

#include "sleigh_forward.h"
#include "sleigh_host.h"


/* Declares the function's name and its checked instance h; returns
 * fmi2Error (after the host logged why) when the call is not allowed by
 * the glue's MASK_<fn>. */
#define SLEIGH_ENTER(c, fn)                                                 \
    const char *const function = #fn;                                       \
    SleighHost *const h = sleigh_host_enter((c), function, MASK_##fn);      \
    if (h == NULL) return fmi2Error

#define SLEIGH_FAIL(...) ((fmi2Status)sleigh_host_error(h, function, __VA_ARGS__))

typedef char statuses_agree[(fmi2OK == (int)SLEIGH_OK && fmi2Warning == (int)SLEIGH_WARNING &&
                             fmi2Discard == (int)SLEIGH_DISCARD &&
                             fmi2Error == (int)SLEIGH_ERROR) ? 1 : -1];
typedef char types_agree[(sizeof(fmi2ValueReference) == sizeof(unsigned) &&
                          sizeof(fmi2Integer) == sizeof(int32_t)) ? 1 : -1];

static fmi2Status status(SleighStatus s) { return (fmi2Status)s; }
static const unsigned *vrs(const fmi2ValueReference vr[]) { return (const unsigned *)vr; }

/* The FMI 2.0 logger takes a printf format: escape any '%'. */
static void emit(const SleighHost *h, SleighStatus s, const char *category, const char *message)
{
    char escaped[2 * SLEIGH_LOG_SIZE];
    size_t i, j = 0;
    for (i = 0; message[i] != '\0' && j + 2 < sizeof escaped; ++i) {
        if (message[i] == '%') escaped[j++] = '%';
        escaped[j++] = message[i];
    }
    escaped[j] = '\0';
    ((fmi2CallbackLogger)h->logger)(h->environment, h->instance_name, status(s), category, escaped);
}

/* The arguments of fmi2Instantiate that every glue passes on alike (NULL
 * callbacks or allocators: there is no logger to say why). */
static int instantiation(SleighInstantiation *args, fmi2String instanceName, fmi2Type fmuType,
                         fmi2String fmuGUID, const fmi2CallbackFunctions *functions,
                         fmi2Boolean loggingOn)
{
    if (functions == NULL || functions->allocateMemory == NULL || functions->freeMemory == NULL)
        return 0;
    args->function = "fmi2Instantiate";
    args->interface = fmuType == fmi2CoSimulation ? SLEIGH_CS : SLEIGH_ME;
    args->instance_name = instanceName;
    args->token = fmuGUID;
    args->logging_on = loggingOn;
    args->logger = (SleighGenericFunction)functions->logger;
    args->environment = functions->componentEnvironment;
    args->allocate = functions->allocateMemory;
    args->release = functions->freeMemory;
    return 1;
}

/* A getter or setter of one type: the glue's mask, then call(h, function,
 * value references, n, values). */
#define SLEIGH_VALUE_ACCESS(fn, CType, constness, call)                                     \
    fmi2Status fn(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,              \
                  constness CType value[])                                                 \
    {                                                                                      \
        SLEIGH_ENTER(c, fn);                                                               \
        return status(call(h, function, vrs(vr), nvr, value));                             \
    }

/* The getters and setters of a type the FMU has no variable of. */
#define SLEIGH_NO_SUCH_TYPE(access, Type, CType, constness)                                  \
    fmi2Status fmi2##access##Type(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, \
                                  constness CType value[])                                   \
    {                                                                                        \
        SLEIGH_ENTER(c, fmi2##access##Type);                                                 \
        return status(sleigh_host_no_such_variables(h, function, #Type, vrs(vr), nvr, value, \
                                                    nvr));                                   \
    }

/* sleigh_forward.h's lists under FMI 2.0 names and types. */
typedef fmi2Component INSTANCE_T; typedef fmi2FMUstate STATE_T; typedef fmi2Byte BYTE_T;
typedef fmi2Real REAL_T; typedef fmi2Boolean BOOLEAN_T; typedef fmi2String STRING_T;
#define AS_FMI2_FUNCTION(fmi2_name, fmi3_name, parameters, call) \
    SLEIGH_FORWARD_FUNCTION(fmi2Status, fmi2_name, parameters, call)

/* Each glue defines its version's dialect under this name. */
static const SleighHostDialect DIALECT;

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    SleighInstantiation args;
    (void)fmuResourceLocation;
    (void)visible;
    if (!instantiation(&args, instanceName, fmuType, fmuGUID, functions, loggingOn)) return NULL;
    if (fmuType != fmi2ModelExchange && fmuType != fmi2CoSimulation) {
        sleigh_host_refuse_instantiation(&DIALECT, &args, "unknown fmuType %d", (int)fmuType);
        return NULL;
    }
    return sleigh_host_instantiate(&DIALECT, &args);
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
void fmi2FreeInstance(fmi2Component c) { sleigh_host_free((SleighHost *)c); }

/* ---------------------------------------------- forwarded to the model */

SLEIGH_FORWARDED_HOST(AS_FMI2_FUNCTION)

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    SLEIGH_ENTER(c, fmi2SetupExperiment);
    return status(sleigh_host_start(h, function, toleranceDefined, tolerance, startTime,
                                    stopTimeDefined, stopTime));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    SLEIGH_ENTER(c, fmi2EnterInitializationMode);
    return status(sleigh_host_enter_phase(h, PHASE_INITIALIZATION));
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    SLEIGH_ENTER(c, fmi2GetRealOutputDerivatives);
    return status(sleigh_host_output_derivatives(h, function, vrs(vr), nvr,
                                                 (const int32_t *)order, value));
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    SLEIGH_ENTER(c, fmi2DoStep);
    (void)noSetFMUStatePriorToCurrentPoint;
    return status(sleigh_host_do_step(h, function, currentCommunicationPoint,
                                      communicationStepSize, NULL));
}

#endif
