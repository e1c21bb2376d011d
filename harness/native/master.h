/* The native master's interface (harness/native/master.c): the structures its callers fill
 * and its entry points.  Included by master.c and by the valgrind host
 * tests/c/master_driver.c; harness/native/master.py mirrors it with ctypes (and checks
 * SLEIGH_MASTER_ABI). */
#ifndef SLEIGH_MASTER_H
#define SLEIGH_MASTER_H

#include <stddef.h>
#include <stdint.h>

#include "fmi2Functions.h"
#include "fmi3FunctionTypes.h"

#if defined(_WIN32)
#define SLEIGH_MASTER_EXPORT __declspec(dllexport)
#else
#define SLEIGH_MASTER_EXPORT __attribute__((visibility("default")))
#endif

/* Bumped whenever a structure or signature below changes (checked by the binding). */
#define SLEIGH_MASTER_ABI 3

/* Caps on the caller's counts (a larger one is a bad argument). */
#define SLEIGH_MASTER_MAX_INSTANCES 64
#define SLEIGH_MASTER_MAX_CONNECTIONS 4096
#define SLEIGH_MASTER_MAX_RECORDED 4096

/* The entry points the loop calls, per instance: fmi_version 2 (the fmi2 ones; the
 * derivative ones may be NULL when no connection with derivatives touches the instance) or
 * 3 (the fmi3 ones: Float64 values; output derivatives may be NULL; FMI 3.0 has no input
 * derivatives, so a connection with derivatives into an FMI 3.0 instance is refused).
 * get_integer / get_int32 (last, so older positional initialisers leave them NULL) are
 * needed only by an instance that records Integer / Int32 outputs. */
typedef struct {
    int fmi_version;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealInputDerivativesTYPE *set_input_derivatives;
    fmi2GetRealOutputDerivativesTYPE *get_output_derivatives;
    fmi2DoStepTYPE *do_step;
    fmi3SetFloat64TYPE *set_float64;
    fmi3GetFloat64TYPE *get_float64;
    fmi3GetOutputDerivativesTYPE *get_output_derivatives3;
    fmi3DoStepTYPE *do_step3;
    fmi2GetIntegerTYPE *get_integer;
    fmi3GetInt32TYPE *get_int32;
} SleighMasterApi;

/* One co-simulation instance (fmi2Component or fmi3Instance), initialised by the caller, and
 * what to record of it: the Real / Float64 outputs recorded[0 .. recorded_count - 1] into
 * record, and the Integer / Int32 outputs recorded_integers[0 .. recorded_integer_count - 1]
 * into integer_record, each row-major (points x count), at the same moment. */
typedef struct {
    const SleighMasterApi *api;
    fmi2Component component;
    const fmi2ValueReference *recorded;
    size_t recorded_count;
    double *record;
    const fmi2ValueReference *recorded_integers;
    size_t recorded_integer_count;
    int32_t *integer_record;
} SleighMasterInstance;

/* One connection: output source_vr of instance `source` -> input target_vr of `target`.
 * feedthrough: the source output depends on the source's inputs (ModelStructure), which
 * orders the Gauss-Seidel exchange; derivatives: hand the source's output derivatives of
 * orders 1 and 2 (fmi2GetRealOutputDerivatives) to the target (fmi2SetRealInputDerivatives). */
typedef struct {
    size_t source, target;
    fmi2ValueReference source_vr, target_vr;
    int feedthrough;
    int derivatives;
} SleighMasterConnection;

enum SleighMasterExchange { SLEIGH_GAUSS_SEIDEL = 0, SLEIGH_JACOBI = 1 };

/* What failed: the status (SLEIGH_MASTER_BAD_ARGUMENT for the caller's arguments), the
 * instance index (-1: none), the call (SleighMasterCall), the point index and its time, and
 * a one-line message (always NUL-terminated). */
#define SLEIGH_MASTER_BAD_ARGUMENT (-1)
#define SLEIGH_MASTER_MESSAGE_SIZE 160
typedef struct {
    int status;
    int instance;
    int call;
    size_t point;
    double time;
    char message[SLEIGH_MASTER_MESSAGE_SIZE];
} SleighMasterFailure;

enum SleighMasterCall {
    CALL_GET_REAL = 0,
    CALL_SET_REAL = 1,
    CALL_GET_OUTPUT_DERIVATIVES = 2,
    CALL_SET_INPUT_DERIVATIVES = 3,
    CALL_DO_STEP = 4,
    CALL_ARGUMENTS = 5,
    CALL_GET_INTEGER = 6
};

SLEIGH_MASTER_EXPORT int sleigh_master_abi(void);

/* The co-simulation of instances[0 .. instance_count - 1] over connections[0 ..
 * connection_count - 1] on grid[0 .. count - 1] (see master.c).  derivative_record (NULL
 * allowed): count x connection_count x 2, the rates handed over per connection (0 where
 * none).  Returns fmi2OK (0), the failing FMI status, or SLEIGH_MASTER_BAD_ARGUMENT; failure
 * must not be NULL. */
typedef int SleighMasterRunTYPE(
    const SleighMasterInstance *instances, size_t instance_count,
    const SleighMasterConnection *connections, size_t connection_count, int exchange,
    const double *grid, size_t count, double *derivative_record, SleighMasterFailure *failure);
SLEIGH_MASTER_EXPORT SleighMasterRunTYPE sleigh_master_run;

#endif
