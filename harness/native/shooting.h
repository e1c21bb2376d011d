/* The shooting kernel's interface (harness/native/shooting.c): the FMI 2.0 entry points it
 * calls and its entry point.  Included by shooting.c and by the valgrind host
 * fmu/tests_c/shooting_driver.c; harness/native/shooting.py mirrors it with ctypes (and
 * checks SLEIGH_SHOOTING_ABI). */
#ifndef SLEIGH_SHOOTING_H
#define SLEIGH_SHOOTING_H

#include <stddef.h>

#include "fmi2Functions.h"

#if defined(_WIN32)
#define SLEIGH_SHOOTING_EXPORT __declspec(dllexport)
#else
#define SLEIGH_SHOOTING_EXPORT __attribute__((visibility("default")))
#endif

/* Bumped whenever a structure or signature below changes (checked by the binding). */
#define SLEIGH_SHOOTING_ABI 1

/* Returned (and put in failure->status) for arguments the kernel refuses (no FMI call made). */
#define SLEIGH_SHOOTING_BAD_ARGUMENT (-1)

/* The FMI 2.0 entry points of the plant instance. */
typedef struct {
    fmi2ResetTYPE *reset;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization_mode;
    fmi2ExitInitializationModeTYPE *exit_initialization_mode;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step;
} SleighShootingApi;

enum SleighShootingCall {
    SHOOTING_CALL_RESET = 0,
    SHOOTING_CALL_SETUP_EXPERIMENT = 1,
    SHOOTING_CALL_ENTER_INITIALIZATION = 2,
    SHOOTING_CALL_SET_REAL = 3,
    SHOOTING_CALL_EXIT_INITIALIZATION = 4,
    SHOOTING_CALL_DO_STEP = 5,
    SHOOTING_CALL_GET_REAL = 6
};

/* The first failing run: its status, index, call and completed steps; `failed_runs` counts
 * them all; `time` is the communication time the last run reached (or failed at). */
typedef struct {
    int status;
    int call;
    size_t run;
    size_t completed_steps;
    size_t failed_runs;
    double time;
} SleighShootingFailure;

SLEIGH_SHOOTING_EXPORT int sleigh_shooting_abi(void);

/* `runs` runs of the plant (see shooting.c); fmi2OK (0), the first failing FMI status, or
 * SLEIGH_SHOOTING_BAD_ARGUMENT. */
typedef int SleighShootingRunTYPE(
    const SleighShootingApi *api, fmi2Component component, int initialized,
    const fmi2ValueReference *start_vr, size_t start_count, const double *start_values,
    size_t runs, const double *times, double step, size_t count,
    const fmi2ValueReference *read_vr, size_t read_count, int record_all, double *rows,
    SleighShootingFailure *failure);
SLEIGH_SHOOTING_EXPORT int sleigh_shooting_run(
    const SleighShootingApi *api, fmi2Component component, int initialized,
    const fmi2ValueReference *start_vr, size_t start_count, const double *start_values,
    size_t runs, const double *times, double step, size_t count,
    const fmi2ValueReference *read_vr, size_t read_count, int record_all, double *rows,
    SleighShootingFailure *failure);

#endif
