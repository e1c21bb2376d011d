/* The native master's interface (harness/native/master.c): the structures its callers fill
 * and its two entry points.  Included by master.c and by the valgrind host
 * fmu/tests_c/master_driver.c; harness/native/master.py mirrors it with ctypes (and checks
 * SLEIGH_MASTER_ABI). */
#ifndef SLEIGH_MASTER_H
#define SLEIGH_MASTER_H

#include <stddef.h>

#include "fmi2Functions.h"

#if defined(_WIN32)
#define SLEIGH_MASTER_EXPORT __declspec(dllexport)
#else
#define SLEIGH_MASTER_EXPORT __attribute__((visibility("default")))
#endif

/* Bumped whenever a structure or signature below changes (checked by the binding). */
#define SLEIGH_MASTER_ABI 1

/* The FMI 2.0 entry points the loop calls, per instance. */
typedef struct {
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealInputDerivativesTYPE *set_input_derivatives;
    fmi2GetRealOutputDerivativesTYPE *get_output_derivatives;
    fmi2DoStepTYPE *do_step;
} SleighMasterApi;

/* What failed: instance 0 the plant, 1 the controller; call one of SleighMasterCall. */
typedef struct {
    int status;
    int instance;
    int call;
    size_t point;
    double time;
} SleighMasterFailure;

enum SleighMasterCall {
    CALL_GET_REAL = 0,
    CALL_SET_REAL = 1,
    CALL_GET_OUTPUT_DERIVATIVES = 2,
    CALL_SET_INPUT_DERIVATIVES = 3,
    CALL_DO_STEP = 4
};

/* The value references of the three connections. */
typedef struct {
    fmi2ValueReference plant_theta, plant_omega, plant_tau;
    fmi2ValueReference controller_theta, controller_omega, controller_tau;
} SleighMasterLinks;

SLEIGH_MASTER_EXPORT int sleigh_master_abi(void);

/* The closed loop over grid[0 .. count - 1] (see master.c); fmi2OK (0) or the failing status. */
typedef int SleighMasterRunTYPE(
    const SleighMasterApi *plant_api, fmi2Component plant,
    const SleighMasterApi *controller_api, fmi2Component controller,
    const SleighMasterLinks *links, int derivatives, const double *grid, size_t count,
    const fmi2ValueReference *plant_recorded, size_t plant_width, double *plant_record,
    const fmi2ValueReference *controller_recorded, size_t controller_width,
    double *controller_record, SleighMasterFailure *failure);
SLEIGH_MASTER_EXPORT SleighMasterRunTYPE sleigh_master_run;

#endif
