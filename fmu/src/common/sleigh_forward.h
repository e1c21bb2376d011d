/*
 * The FMI functions the glues forward to the host layer alike, listed
 * once: each glue expands the lists with its own X, which defines the
 * function under its version's name with its version's types, checks its
 * mask (MASK_<name>, in the glue's mask table) on entry and translates the
 * host's status.  A fix to any of them is made here or in the host.
 *
 *   X(FMI 2.0 name, FMI 3.0 name, parameters, host call)
 *
 * SLEIGH_FORWARDED_HOST: the generic host layer's (sleigh_host.h), in all
 * four glues (the plant's and the controller's, FMI 2.0 and 3.0: expanded
 * by sleigh_fmi2_glue.h and sleigh_fmi3_glue.h); SLEIGH_FORWARDED_PLANT:
 * the plant's model exchange (sleigh_plant.h), in the plant's two glues.
 *
 * The parameters use the glue's type names INSTANCE_T, STATE_T, BYTE_T,
 * REAL_T, BOOLEAN_T, STRING_T; the instance parameter is c; the host call
 * sees the checked instance h and the function's name function.
 */
#ifndef SLEIGH_FORWARD_H
#define SLEIGH_FORWARD_H

/* One forwarded function: the glue's SLEIGH_ENTER and status() do the rest. */
#define SLEIGH_FORWARD_FUNCTION(status_type, name, parameters, call)                            \
    status_type name parameters                                                                 \
    {                                                                                           \
        SLEIGH_ENTER(c, name);                                                                  \
        return status(call);                                                                    \
    }

#define SLEIGH_FORWARDED_HOST(X)                                                                \
    X(fmi2SetDebugLogging, fmi3SetDebugLogging,                                                 \
      (INSTANCE_T c, BOOLEAN_T on, size_t n, const STRING_T categories[]),                      \
      sleigh_host_set_debug_logging(h, function, on, n, categories))                            \
    X(fmi2ExitInitializationMode, fmi3ExitInitializationMode, (INSTANCE_T c),                   \
      sleigh_host_exit_initialization(h, function))                                             \
    X(fmi2Terminate, fmi3Terminate, (INSTANCE_T c), sleigh_host_terminate(h))                   \
    X(fmi2Reset, fmi3Reset, (INSTANCE_T c), sleigh_host_reset(h))                               \
    X(fmi2GetFMUstate, fmi3GetFMUState, (INSTANCE_T c, STATE_T *state),                         \
      sleigh_host_get_state(h, function, state))                                                \
    X(fmi2SetFMUstate, fmi3SetFMUState, (INSTANCE_T c, STATE_T state),                          \
      sleigh_host_set_state(h, function, state))                                                \
    X(fmi2FreeFMUstate, fmi3FreeFMUState, (INSTANCE_T c, STATE_T *state),                       \
      sleigh_host_free_state(h, function, state))                                               \
    X(fmi2SerializedFMUstateSize, fmi3SerializedFMUStateSize,                                   \
      (INSTANCE_T c, STATE_T state, size_t *size), sleigh_host_state_size(h, function, state, size)) \
    X(fmi2SerializeFMUstate, fmi3SerializeFMUState,                                             \
      (INSTANCE_T c, STATE_T state, BYTE_T out[], size_t size),                                 \
      sleigh_host_serialize(h, function, state, (unsigned char *)out, size))                    \
    X(fmi2DeSerializeFMUstate, fmi3DeserializeFMUState,                                         \
      (INSTANCE_T c, const BYTE_T in[], size_t size, STATE_T *state),                           \
      sleigh_host_deserialize(h, function, (const unsigned char *)in, size, state))

#define SLEIGH_FORWARDED_PLANT(X)                                                               \
    X(fmi2EnterEventMode, fmi3EnterEventMode, (INSTANCE_T c),                                   \
      sleigh_host_enter_phase(h, PHASE_EVENT))                                                  \
    X(fmi2EnterContinuousTimeMode, fmi3EnterContinuousTimeMode, (INSTANCE_T c),                 \
      sleigh_host_enter_phase(h, PHASE_CONTINUOUS))                                             \
    X(fmi2SetTime, fmi3SetTime, (INSTANCE_T c, REAL_T time),                                    \
      sleigh_plant_set_time(h, function, time))                                                 \
    X(fmi2SetContinuousStates, fmi3SetContinuousStates, (INSTANCE_T c, const REAL_T x[], size_t nx), \
      sleigh_plant_set_states(h, function, x, nx))                                              \
    X(fmi2GetDerivatives, fmi3GetContinuousStateDerivatives, (INSTANCE_T c, REAL_T x[], size_t nx), \
      sleigh_plant_get_vector(h, function, SLEIGH_GET_DERIVATIVES, x, nx))                      \
    X(fmi2GetContinuousStates, fmi3GetContinuousStates, (INSTANCE_T c, REAL_T x[], size_t nx),  \
      sleigh_plant_get_vector(h, function, SLEIGH_GET_STATES, x, nx))                           \
    X(fmi2GetNominalsOfContinuousStates, fmi3GetNominalsOfContinuousStates,                     \
      (INSTANCE_T c, REAL_T x[], size_t nx),                                                    \
      sleigh_plant_get_vector(h, function, SLEIGH_GET_NOMINALS, x, nx))                         \
    X(fmi2GetEventIndicators, fmi3GetEventIndicators, (INSTANCE_T c, REAL_T z[], size_t nz),    \
      ((void)z, sleigh_plant_event_indicators(h, function, nz)))

#endif
