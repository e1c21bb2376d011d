/* The shooting kernel's interface (harness/native/shooting.c): the FMI 2.0 entry points it
 * calls and its entry point.  Included by shooting.c and by the valgrind host
 * tests/c/shooting_driver.c; harness/native/shooting.py mirrors it with ctypes (and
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
#define SLEIGH_SHOOTING_ABI 4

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
/* Each entry point is declared through its function type (the type the drivers load it as),
 * so the prototype is written once. */
typedef int SleighShootingRunTYPE(
    const SleighShootingApi *api, fmi2Component component, int initialized,
    const fmi2ValueReference *start_vr, size_t start_count, const double *start_values,
    size_t runs, const double *times, double step, size_t count,
    const fmi2ValueReference *read_vr, size_t read_count, int record_all, double *rows,
    SleighShootingFailure *failure);
SLEIGH_SHOOTING_EXPORT SleighShootingRunTYPE sleigh_shooting_run;

/* The constants of the warm Newton (harness/analysis/limit_cycle.py's WARM_* and others) and
 * the resolution test of _below_resolution (check_resolution 0: the plant has no tolerances). */
typedef struct {
    double tol;
    double polish_floor;
    double polish_factor;
    double divergence_factor;
    double max_step_relative;
    double residual_scale_floor;
    double resolution_limit;
    double forced_scale;
    int max_iterations;
    int polish_iterations;
    int check_resolution;
} SleighWarmSettings;

/* Where the warm Newton ended: the state, its image P(state), the scaled residual, the Newton
 * iterations, whether it reached tol; the monodromy dP/dx at the state (row-major, the FMU's
 * sensitivities over its period map) and whether it is finite; the periods integrated. */
typedef struct {
    double state[2];
    double image[2];
    double residual;
    double monodromy[4];
    int has_monodromy;
    int reached_tol;
    int iterations;
    size_t periods;
} SleighWarmResult;

/* The warm Newton of one point from a neighbour's fixed point guess_state, each period map a
 * run as sleigh_shooting_run makes it from start_values (the template, with the plant's
 * `sensitivities` switch on; its u and w at u_index, u_index + 1 are overwritten), reading
 * map_vr: u, omega and the four sensitivities du_du0, du_domega0, domega_du0,
 * domega_domega0 (the monodromy at the period's start, for Newton's step); fmi2OK, the first failing
 * FMI status (that period map NaN; *failure counts them, `run` is the period map's index) or
 * SLEIGH_SHOOTING_BAD_ARGUMENT. */
typedef int SleighShootingWarmNewtonTYPE(
    const SleighShootingApi *api, fmi2Component component, int initialized,
    const fmi2ValueReference *start_vr, size_t start_count, double *start_values, size_t u_index,
    const fmi2ValueReference *map_vr, double period, const double guess_state[2],
    const SleighWarmSettings *settings, SleighWarmResult *result, SleighShootingFailure *failure);
SLEIGH_SHOOTING_EXPORT SleighShootingWarmNewtonTYPE sleigh_shooting_warm_newton;

/* The measures of one sampled period (harness/analysis/limit_cycle.py, _measure), from
 * `count` = n + 1 uniform samples (rows of `width` values: u, omega, theta, x, y first), n a
 * power of two >= 8: out = u_0 (the mean of u over the first n), C_u, C_w (half peak to peak
 * on the trigonometric interpolant `factor` times denser, a power of two, where the spectrum
 * is resolved to `resolved_fraction`; else on the samples), the period-mean heading
 * (trapezoid), the displacements x(T) - x(0), y(T) - y(0) and theta(T) - theta(0).
 * `workspace`: at least sleigh_cycle_measures_workspace(count, factor) doubles, kept between
 * calls by the caller (it caches the FFT's twiddle factors).  0 (out NaN where a sample is
 * not finite), or SLEIGH_SHOOTING_BAD_ARGUMENT (nothing written). */
#define SLEIGH_CYCLE_MEASURES 7
typedef size_t SleighCycleMeasuresWorkspaceTYPE(size_t count, size_t factor);
SLEIGH_SHOOTING_EXPORT SleighCycleMeasuresWorkspaceTYPE sleigh_cycle_measures_workspace;
typedef int SleighCycleMeasuresTYPE(const double *rows, size_t count, size_t width, size_t factor,
                                    double resolved_fraction, double *workspace,
                                    size_t workspace_size, double *out);
SLEIGH_SHOOTING_EXPORT SleighCycleMeasuresTYPE sleigh_cycle_measures;

/* One sampled period as sleigh_shooting_run makes it (one run at `times`, reading read_vr:
 * u, omega, theta, x, y first), then its measures as sleigh_cycle_measures makes them, in one
 * call; the samples are kept in the workspace (after the measures' own part, `count` rows of
 * read_count).  fmi2OK, the failing FMI status (*failure as sleigh_shooting_run's; out NaN)
 * or SLEIGH_SHOOTING_BAD_ARGUMENT. */
typedef int SleighShootingMeasuredPeriodTYPE(
    const SleighShootingApi *api, fmi2Component component, int initialized,
    const fmi2ValueReference *start_vr, size_t start_count, const double *start_values,
    const double *times, size_t count, const fmi2ValueReference *read_vr, size_t read_count,
    size_t factor, double resolved_fraction, double *workspace, size_t workspace_size,
    double *out, SleighShootingFailure *failure);
SLEIGH_SHOOTING_EXPORT SleighShootingMeasuredPeriodTYPE sleigh_shooting_measured_period;

#endif
