/* The shooting kernel (issue 20, item 2): the FMU's period maps and sampled periods of the
 * limit-cycle shooting (harness/analysis/limit_cycle.py) in one C call each, instead of one
 * Python/ctypes call per FMI function.  Built by ./build.sh into harness/data/ (package
 * data); called from harness/native/shooting.py with the FMI function pointers of the
 * library fmpy loaded and the plant's component pointer, so nothing is loaded twice.
 *
 * A run r (r = 0 .. runs - 1) does, call for call, what harness/fmu/plant.py's
 * Plant.reset + Plant.advance / Plant.sample + fmi2GetReal do:
 *   fmi2Reset (unless it is the instance's first start: `initialized` == 0 and r == 0),
 *   fmi2SetupExperiment(no tolerance, start time t_0, no stop time), enter initialisation,
 *   fmi2SetReal(start_vr, start_values + r * start_count), exit initialisation;
 *   then count - 1 steps: to times[k] (h = times[k] - t, t = t + h) when `times` is given,
 *   else by `step` (t = t + step), t_0 = times[0] or 0;
 *   fmi2GetReal(read_vr) at every point (record_all: rows (runs, count, read_count)) or at
 *   the end only (rows (runs, read_count)).
 * A failing FMI call (fmi2Discard or worse) ends that run: its rows are NaN, the first
 * failure goes into *failure, and the next run starts with fmi2Reset (as the Python path's
 * next Plant.reset does).  Bad arguments (NULL pointers, no points, a non-finite time or
 * step, absurd sizes) return SLEIGH_SHOOTING_BAD_ARGUMENT before any FMI call.
 */
#include "shooting.h"

#include <math.h>

/* Far above any use (the harness caps samples and periods well below); guards overflow. */
#define MAX_COUNT ((size_t)1 << 28)
#define MAX_WIDTH ((size_t)1 << 10)

SLEIGH_SHOOTING_EXPORT int sleigh_shooting_abi(void) { return SLEIGH_SHOOTING_ABI; }

static void fill_nan(double *row, size_t n) {
    size_t i;
    for (i = 0; i < n; ++i) row[i] = NAN;
}

static int bad_arguments(const SleighShootingApi *api, fmi2Component component,
                         const fmi2ValueReference *start_vr, size_t start_count,
                         const double *start_values, size_t runs, const double *times, double step,
                         size_t count, const fmi2ValueReference *read_vr, size_t read_count,
                         double *rows) {
    size_t k;
    if (api == NULL || component == NULL) return 1;
    if (api->reset == NULL || api->setup_experiment == NULL || api->enter_initialization_mode == NULL
        || api->exit_initialization_mode == NULL || api->set_real == NULL || api->get_real == NULL
        || api->do_step == NULL) return 1;
    if (runs == 0 || runs > MAX_COUNT || count == 0 || count > MAX_COUNT) return 1;
    if (start_count > MAX_WIDTH || read_count > MAX_WIDTH) return 1;
    if (start_count > 0 && (start_vr == NULL || start_values == NULL)) return 1;
    if (read_count > 0 && (read_vr == NULL || rows == NULL)) return 1;
    if (times != NULL) {
        for (k = 0; k < count; ++k) {
            if (!isfinite(times[k])) return 1;
        }
    } else if (!isfinite(step)) {
        return 1;
    }
    return 0;
}

SLEIGH_SHOOTING_EXPORT int sleigh_shooting_run(
    const SleighShootingApi *api, fmi2Component component, int initialized,
    const fmi2ValueReference *start_vr, size_t start_count, const double *start_values,
    size_t runs, const double *times, double step, size_t count,
    const fmi2ValueReference *read_vr, size_t read_count, int record_all, double *rows,
    SleighShootingFailure *failure) {
    size_t r, k;
    int result = (int)fmi2OK;
    const size_t run_width = record_all ? count * read_count : read_count;
    double t = 0.0;

    if (failure != NULL) {
        failure->status = (int)fmi2OK;
        failure->call = -1;
        failure->run = 0;
        failure->completed_steps = 0;
        failure->failed_runs = 0;
        failure->time = 0.0;
    }
    if (bad_arguments(api, component, start_vr, start_count, start_values, runs, times, step, count,
                      read_vr, read_count, rows)) {
        if (failure != NULL) failure->status = SLEIGH_SHOOTING_BAD_ARGUMENT;
        return SLEIGH_SHOOTING_BAD_ARGUMENT;
    }
    for (r = 0; r < runs; ++r) {
        double *out = rows != NULL ? rows + r * run_width : NULL;
        const double start = times != NULL ? times[0] : 0.0;
        fmi2Status status = fmi2OK;
        int call = -1;
        size_t done = 0;

        t = start;
        if (initialized || r > 0) {
            status = api->reset(component);
            call = SHOOTING_CALL_RESET;
        }
        if (status < fmi2Discard) {
            status = api->setup_experiment(component, fmi2False, 0.0, start, fmi2False, 0.0);
            call = SHOOTING_CALL_SETUP_EXPERIMENT;
        }
        if (status < fmi2Discard) {
            status = api->enter_initialization_mode(component);
            call = SHOOTING_CALL_ENTER_INITIALIZATION;
        }
        if (status < fmi2Discard && start_count > 0) {
            status = api->set_real(component, start_vr, start_count, start_values + r * start_count);
            call = SHOOTING_CALL_SET_REAL;
        }
        if (status < fmi2Discard) {
            status = api->exit_initialization_mode(component);
            call = SHOOTING_CALL_EXIT_INITIALIZATION;
        }
        if (status < fmi2Discard && record_all && read_count > 0) {
            status = api->get_real(component, read_vr, read_count, out);
            call = SHOOTING_CALL_GET_REAL;
        }
        for (k = 1; k < count && status < fmi2Discard; ++k) {
            const double h = times != NULL ? times[k] - t : step;
            status = api->do_step(component, t, h, fmi2True);
            call = SHOOTING_CALL_DO_STEP;
            if (status >= fmi2Discard) break;
            t = t + h;
            done = k;
            if (record_all && read_count > 0) {
                status = api->get_real(component, read_vr, read_count, out + k * read_count);
                call = SHOOTING_CALL_GET_REAL;
            }
        }
        if (status < fmi2Discard && !record_all && read_count > 0) {
            status = api->get_real(component, read_vr, read_count, out);
            call = SHOOTING_CALL_GET_REAL;
        }
        if (status >= fmi2Discard) {
            if (out != NULL) fill_nan(out, run_width);
            if (failure != NULL) {
                if (failure->failed_runs == 0) {
                    failure->status = (int)status;
                    failure->call = call;
                    failure->run = r;
                    failure->completed_steps = done;
                }
                failure->failed_runs += 1;
            }
            if (result == (int)fmi2OK) result = (int)status;
        }
    }
    if (failure != NULL) failure->time = t;
    return result;
}
