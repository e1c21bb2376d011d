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
 *
 * sleigh_shooting_warm_newton (issue 20, items 1 and 2): a grid point's whole warm Newton
 * (Newton's steps with the monodromy of the FMU's variational equations, integrated in the
 * same period as the map, the stopping and divergence tests) in one call, each period map
 * one run as above; see the section at the end of this file.
 */
#include "shooting.h"

#include <math.h>

#include "../../fmu/src/common/sleigh_glibc.h" /* after <math.h>: hypot of every glibc */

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

/* One run (see the top of this file): fmi2Reset when `reset`, the start, then count - 1 steps;
 * `out` (run_width values, or NULL when read_count is 0) is NaN when an FMI call fails. */
static fmi2Status one_run(const SleighShootingApi *api, fmi2Component component, int reset,
                          const fmi2ValueReference *start_vr, size_t start_count,
                          const double *start_values, const double *times, double step,
                          size_t count, const fmi2ValueReference *read_vr, size_t read_count,
                          int record_all, double *out, int *call_out, size_t *done_out, double *t_out) {
    const double start = times != NULL ? times[0] : 0.0;
    fmi2Status status = fmi2OK;
    int call = -1;
    size_t k, done = 0;
    double t = start;

    if (reset) {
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
        status = api->set_real(component, start_vr, start_count, start_values);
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
    if (status >= fmi2Discard && out != NULL) fill_nan(out, record_all ? count * read_count : read_count);
    *call_out = call;
    *done_out = done;
    *t_out = t;
    return status;
}

/* Records a failed run r in *failure (the first one's details; all of them counted). */
static void note_failure(SleighShootingFailure *failure, fmi2Status status, int call, size_t r,
                         size_t done, int *result) {
    if (failure != NULL) {
        if (failure->failed_runs == 0) {
            failure->status = (int)status;
            failure->call = call;
            failure->run = r;
            failure->completed_steps = done;
        }
        failure->failed_runs += 1;
    }
    if (*result == (int)fmi2OK) *result = (int)status;
}

static void clear_failure(SleighShootingFailure *failure) {
    if (failure != NULL) {
        failure->status = (int)fmi2OK;
        failure->call = -1;
        failure->run = 0;
        failure->completed_steps = 0;
        failure->failed_runs = 0;
        failure->time = 0.0;
    }
}

SLEIGH_SHOOTING_EXPORT int sleigh_shooting_run(
    const SleighShootingApi *api, fmi2Component component, int initialized,
    const fmi2ValueReference *start_vr, size_t start_count, const double *start_values,
    size_t runs, const double *times, double step, size_t count,
    const fmi2ValueReference *read_vr, size_t read_count, int record_all, double *rows,
    SleighShootingFailure *failure) {
    size_t r;
    int result = (int)fmi2OK;
    const size_t run_width = record_all ? count * read_count : read_count;
    double t = 0.0;

    clear_failure(failure);
    if (bad_arguments(api, component, start_vr, start_count, start_values, runs, times, step, count,
                      read_vr, read_count, rows)) {
        if (failure != NULL) failure->status = SLEIGH_SHOOTING_BAD_ARGUMENT;
        return SLEIGH_SHOOTING_BAD_ARGUMENT;
    }
    for (r = 0; r < runs; ++r) {
        double *out = rows != NULL ? rows + r * run_width : NULL;
        int call = -1;
        size_t done = 0;
        const fmi2Status status = one_run(api, component, initialized || r > 0, start_vr, start_count,
                                          start_values + r * start_count, times, step, count, read_vr,
                                          read_count, record_all, out, &call, &done, &t);
        if (status >= fmi2Discard) note_failure(failure, status, call, r, done, &result);
    }
    if (failure != NULL) failure->time = t;
    return result;
}

/* ---------------------------------------------------------------------------------------
 * The warm Newton of one grid point (harness/analysis/limit_cycle.py, _warm_newton): every
 * operation of the pure-Python loop in the same order (scalar IEEE arithmetic, no fused
 * multiply-add: build.sh compiles with -ffp-contract=off), so both give the same bits.
 * ------------------------------------------------------------------------------------- */

/* Python's max(a, b): a unless b > a (so max(1.0, NaN) is 1.0). */
static double py_max(double a, double b) { return b > a ? b : a; }

/* numpy's max(abs(x)) of two values (NaN when either is). */
static double max_abs(double a, double b) {
    const double x = fabs(a), y = fabs(b);
    if (isnan(x) || isnan(y)) return NAN;
    return x >= y ? x : y;
}

typedef struct {
    const SleighShootingApi *api;
    fmi2Component component;
    int reset;
    const fmi2ValueReference *start_vr;
    size_t start_count;
    double *starts; /* the template, u and w at u_index */
    size_t u_index;
    const fmi2ValueReference *map_vr; /* u, w and the four sensitivities */
    double period;
    size_t periods;
    int result;
    double t;
    SleighShootingFailure *failure;
} PeriodMap;

/* P(u, w) and the monodromy dP/dx at (u, w) (row-major, the FMU's sensitivities after the
 * period): one period from (u, w) at forcing phase 0 (NaN when an FMI call fails). */
static void period_map(PeriodMap *m, double u, double w, double image[2], double monodromy[4]) {
    int call = -1, k;
    size_t done = 0;
    double read[6];
    fmi2Status status;
    m->starts[m->u_index] = u;
    m->starts[m->u_index + 1] = w;
    status = one_run(m->api, m->component, m->reset, m->start_vr, m->start_count, m->starts, NULL,
                     m->period, 2, m->map_vr, 6, 0, read, &call, &done, &m->t);
    if (status >= fmi2Discard) note_failure(m->failure, status, call, m->periods, done, &m->result);
    image[0] = read[0];
    image[1] = read[1];
    for (k = 0; k < 4; ++k) monodromy[k] = read[2 + k];
    m->reset = 1;
    m->periods += 1;
}

static double scaled_residual(const double s[2], const double i[2], double scale_floor) {
    if (!(isfinite(i[0]) && isfinite(i[1]) && isfinite(s[0]) && isfinite(s[1]))) return INFINITY;
    return py_max(fabs(i[0] - s[0]), fabs(i[1] - s[1]))
           / py_max(scale_floor, py_max(fabs(s[0]), fabs(s[1])));
}

static int below_resolution(const SleighWarmSettings *c, const double s[2], const double i[2]) {
    if (!c->check_resolution) return 0;
    if (!(isfinite(i[0]) && isfinite(i[1]) && isfinite(s[0]) && isfinite(s[1]))) return 0;
    return c->forced_scale <= c->resolution_limit
           && py_max(fabs(s[0]), fabs(s[1])) <= c->resolution_limit
           && py_max(fabs(i[0]), fabs(i[1])) <= c->resolution_limit;
}

static int all_finite4(const double m[4]) {
    return isfinite(m[0]) && isfinite(m[1]) && isfinite(m[2]) && isfinite(m[3]);
}

/* j x = b for the 2x2 row-major j: Gaussian elimination with partial pivoting; 0 when a pivot
 * is exactly zero (singular). */
static int solve2(const double j[4], const double b[2], double x[2]) {
    double a00 = j[0], a01 = j[1], a10 = j[2], a11 = j[3], b0 = b[0], b1 = b[1], l, u11;
    if (fabs(a10) > fabs(a00)) {
        double swap;
        swap = a00; a00 = a10; a10 = swap;
        swap = a01; a01 = a11; a11 = swap;
        swap = b0; b0 = b1; b1 = swap;
    }
    if (a00 == 0.0) return 0;
    l = a10 / a00;
    u11 = a11 - l * a01;
    if (u11 == 0.0) return 0;
    x[1] = (b1 - l * b0) / u11;
    x[0] = (b0 - a01 * x[1]) / a00;
    return 1;
}

SLEIGH_SHOOTING_EXPORT int sleigh_shooting_warm_newton(
    const SleighShootingApi *api, fmi2Component component, int initialized,
    const fmi2ValueReference *start_vr, size_t start_count, double *start_values, size_t u_index,
    const fmi2ValueReference *map_vr, double period, const double guess_state[2],
    const SleighWarmSettings *c, SleighWarmResult *out, SleighShootingFailure *failure) {
    PeriodMap map;
    double s[2], im[2], m[4], j[4], residual, start_residual;
    int iterations = 0, polish = 0, k;

    clear_failure(failure);
    if (api == NULL || component == NULL || api->reset == NULL || api->setup_experiment == NULL
        || api->enter_initialization_mode == NULL || api->exit_initialization_mode == NULL
        || api->set_real == NULL || api->get_real == NULL || api->do_step == NULL
        || start_vr == NULL || start_values == NULL || start_count > MAX_WIDTH
        || u_index + 1 >= start_count || map_vr == NULL || guess_state == NULL
        || c == NULL || out == NULL || !isfinite(period)
        || c->max_iterations < 0 || c->max_iterations > 1000000) {
        if (failure != NULL) failure->status = SLEIGH_SHOOTING_BAD_ARGUMENT;
        return SLEIGH_SHOOTING_BAD_ARGUMENT;
    }
    map.api = api;
    map.component = component;
    map.reset = initialized;
    map.start_vr = start_vr;
    map.start_count = start_count;
    map.starts = start_values;
    map.u_index = u_index;
    map.map_vr = map_vr;
    map.period = period;
    map.periods = 0;
    map.result = (int)fmi2OK;
    map.t = 0.0;
    map.failure = failure;

    s[0] = guess_state[0];
    s[1] = guess_state[1];
    period_map(&map, s[0], s[1], im, m);
    residual = scaled_residual(s, im, c->residual_scale_floor);
    start_residual = residual;
    while (iterations < c->max_iterations && isfinite(residual)) {
        double d[2], minus_d[2], step[2], t[2], ti[2], tm[4], trial_residual, scale, length;
        int settled = 0;
        if (below_resolution(c, s, im)) break;
        if (!all_finite4(m)) break;
        /* Newton's Jacobian: the monodromy at s from the same period as P(s), minus I */
        j[0] = m[0] - 1.0;
        j[1] = m[1] - 0.0;
        j[2] = m[2] - 0.0;
        j[3] = m[3] - 1.0;
        if (residual <= c->tol && (polish >= c->polish_iterations || residual <= c->polish_floor)) break;
        d[0] = im[0] - s[0];
        d[1] = im[1] - s[1];
        minus_d[0] = -d[0];
        minus_d[1] = -d[1];
        if (!solve2(j, minus_d, step)) break;
        scale = py_max(1.0, max_abs(s[0], s[1]));
        length = max_abs(step[0], step[1]);
        if (residual <= c->tol
            && length <= c->tol * py_max(c->residual_scale_floor, max_abs(s[0], s[1]))) break;
        if (!isfinite(length) || length > c->max_step_relative * scale) break;
        iterations += 1;
        t[0] = s[0] + step[0];
        t[1] = s[1] + step[1];
        period_map(&map, t[0], t[1], ti, tm);
        trial_residual = scaled_residual(t, ti, c->residual_scale_floor);
        if (!(trial_residual < c->divergence_factor * start_residual)) break;
        if (residual <= c->tol && !(trial_residual < residual)) break;
        if (residual <= c->tol) {
            const double improvement = trial_residual > 0.0 ? residual / trial_residual : INFINITY;
            polish += 1;
            settled = improvement < c->polish_factor;
        }
        s[0] = t[0];
        s[1] = t[1];
        im[0] = ti[0];
        im[1] = ti[1];
        for (k = 0; k < 4; ++k) m[k] = tm[k];
        residual = trial_residual;
        if (settled) break;
    }
    out->state[0] = s[0];
    out->state[1] = s[1];
    out->image[0] = im[0];
    out->image[1] = im[1];
    for (k = 0; k < 4; ++k) out->monodromy[k] = m[k];
    out->has_monodromy = all_finite4(m);
    out->residual = residual;
    out->iterations = iterations;
    out->reached_tol = residual <= c->tol || below_resolution(c, s, im);
    out->periods = map.periods;
    if (failure != NULL) failure->time = map.t;
    return map.result;
}

/* ---------------------------------------------------------------------------------------
 * The measures of one sampled period (harness/analysis/limit_cycle.py, _measure and
 * _half_peaks_to_peaks): the same steps, with a radix-2 FFT in place of numpy's pocketfft
 * (so C_u and C_w agree with the Python path to rounding, not bit for bit) and numpy's
 * pairwise summation for the means (so u_0 and the heading are the Python path's bits).
 * ------------------------------------------------------------------------------------- */

static int power_of_two(size_t n) { return n != 0 && (n & (n - 1)) == 0; }

SLEIGH_SHOOTING_EXPORT size_t sleigh_cycle_measures_workspace(size_t count, size_t factor) {
    const size_t n = count > 0 ? count - 1 : 0;
    if (n < 8 || n > MAX_COUNT || factor == 0 || factor > 64) return 0;
    return 1 + 3 * factor * n + 2 * n;
}

/* numpy's pairwise sum of a[0 .. n) (float64 add.reduce: 8 accumulators in blocks of at most
 * 128, halves above that; checked bit for bit against numpy in tests/test_sweep_kernel.py). */
static double pairwise_rest(const double *a, size_t n) {
    size_t i, j;
    if (n < 8) {
        double res = 0.;
        for (i = 0; i < n; ++i) res += a[i];
        return res;
    }
    if (n <= 128) {
        double r[8], res;
        for (j = 0; j < 8; ++j) r[j] = a[j];
        for (i = 8; i < n - (n % 8); i += 8) {
            for (j = 0; j < 8; ++j) r[j] += a[i + j];
        }
        res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for (; i < n; ++i) res += a[i];
        return res;
    } else {
        size_t n2 = n / 2;
        n2 -= n2 % 8;
        return pairwise_rest(a, n2) + pairwise_rest(a + n2, n - n2);
    }
}

static double numpy_sum(const double *a, size_t n) { return pairwise_rest(a, n); }

/* In-place forward DFT (sum x_k e^{-2 pi i j k / n}) of the interleaved complex x[0 .. 2n),
 * n a power of two dividing the table's size (tw: e^{-2 pi i k / size}, k < size / 2). */
static void fft(double *x, size_t n, const double *tw, size_t size) {
    size_t i, j, k, len;
    for (i = 1, j = 0; i < n; ++i) {  /* bit reversal */
        size_t bit = n >> 1;
        for (; j & bit; bit >>= 1) j ^= bit;
        j ^= bit;
        if (i < j) {
            double t;
            t = x[2 * i]; x[2 * i] = x[2 * j]; x[2 * j] = t;
            t = x[2 * i + 1]; x[2 * i + 1] = x[2 * j + 1]; x[2 * j + 1] = t;
        }
    }
    for (len = 2; len <= n; len <<= 1) {
        const size_t half = len / 2, stride = size / len;
        for (i = 0; i < n; i += len) {
            for (k = 0; k < half; ++k) {
                double *a = x + 2 * (i + k), *b = x + 2 * (i + k + half);
                const double wr = tw[2 * k * stride], wi = tw[2 * k * stride + 1];
                const double vr = b[0] * wr - b[1] * wi, vi = b[0] * wi + b[1] * wr;
                const double ur = a[0], ui = a[1];
                a[0] = ur + vr; a[1] = ui + vi;
                b[0] = ur - vr; b[1] = ui - vi;
            }
        }
    }
}

/* The vertex of the parabola through the periodic values[index - 1 .. index + 1] (as
 * _parabolic_extremum). */
static double parabolic_extremum(const double *values, size_t stride, size_t n, size_t index) {
    const double left = values[((index + n - 1) % n) * stride], centre = values[index * stride];
    const double right = values[((index + 1) % n) * stride];
    const double curvature = left - 2.0 * centre + right;
    double offset;
    if (curvature == 0.0) return centre;
    offset = 0.5 * (left - right) / curvature;
    if (fabs(offset) > 1.0) return centre;
    return centre - 0.25 * (left - right) * offset;
}

/* (max - min) / 2 of `grid` (n values at `stride`; the extrema by their first index and a
 * parabolic vertex), each extremum no smaller than the samples' own (as
 * _half_peaks_to_peaks: max(vertex, max(values)), min(vertex, min(values))). */
static double half_peak(const double *grid, size_t stride, size_t n, double raw_max, double raw_min) {
    size_t k, high_at = 0, low_at = 0;
    double high, low;
    for (k = 1; k < n; ++k) {
        if (grid[k * stride] > grid[high_at * stride]) high_at = k;
        if (grid[k * stride] < grid[low_at * stride]) low_at = k;
    }
    high = parabolic_extremum(grid, stride, n, high_at);
    low = parabolic_extremum(grid, stride, n, low_at);
    if (raw_max > high) high = raw_max;
    if (raw_min < low) low = raw_min;
    return 0.5 * (high - low);
}

SLEIGH_SHOOTING_EXPORT int sleigh_cycle_measures(const double *rows, size_t count, size_t width,
                                                 size_t factor, double resolved_fraction,
                                                 double *workspace, size_t workspace_size,
                                                 double *out) {
    const size_t n = count > 0 ? count - 1 : 0, size = factor * n, half = n / 2;
    double *tw, *z, *dense, spectrum[2][2], raw_max[2], raw_min[2];
    int resolved[2], constant[2];
    size_t j, k, s;
    const double pi = 3.14159265358979323846;
    if (rows == NULL || workspace == NULL || out == NULL || width < 5 || width > MAX_WIDTH
        || !power_of_two(n) || !power_of_two(factor)
        || sleigh_cycle_measures_workspace(count, factor) == 0
        || workspace_size < sleigh_cycle_measures_workspace(count, factor))
        return SLEIGH_SHOOTING_BAD_ARGUMENT;
    for (k = 0; k < count * width; ++k) {
        if (!isfinite(rows[k])) {  /* measures of samples that are not numbers: NaN */
            fill_nan(out, SLEIGH_CYCLE_MEASURES);
            return 0;
        }
    }
    tw = workspace + 1;
    z = tw + size;
    dense = z + 2 * n;
    if (workspace[0] != (double)size) {  /* the twiddles e^{-2 pi i k / size}, made once */
        for (k = 0; k < size / 2; ++k) {
            const double angle = 2.0 * pi * (double)k / (double)size;
            tw[2 * k] = cos(angle);
            tw[2 * k + 1] = -sin(angle);
        }
        workspace[0] = (double)size;
    }
    /* u and w (columns 0 and 1 of the first n rows) as one complex signal u + i w */
    for (k = 0; k < n; ++k) {
        z[2 * k] = rows[k * width];
        z[2 * k + 1] = rows[k * width + 1];
    }
    fft(z, n, tw, size);
    for (s = 0; s < 2; ++s) {
        double peak = 0.0, top = 0.0;
        raw_max[s] = raw_min[s] = rows[s];
        for (k = 1; k < n; ++k) {
            const double v = rows[k * width + s];
            if (v > raw_max[s]) raw_max[s] = v;
            if (v < raw_min[s]) raw_min[s] = v;
        }
        for (k = 1; k <= half; ++k) {
            const size_t m = n - k;
            const double zr = z[2 * k], zi = z[2 * k + 1], mr = z[2 * m], mi = z[2 * m + 1];
            const double re = s == 0 ? 0.5 * (zr + mr) : 0.5 * (zi + mi);
            const double im = s == 0 ? 0.5 * (zi - mi) : 0.5 * (mr - zr);
            const double magnitude = hypot(re, im);
            if (magnitude > peak) peak = magnitude;
            if (k - 1 >= half / 2 && magnitude > top) top = magnitude;
        }
        constant[s] = peak == 0.0;
        resolved[s] = !constant[s] && !(top > resolved_fraction * peak);
    }
    spectrum[0][0] = z[0]; spectrum[0][1] = 0.0; /* the means (the imaginary parts dropped) */
    spectrum[1][0] = z[1]; spectrum[1][1] = 0.0;
    if (resolved[0] || resolved[1]) {
        /* the dense spectrum Y = A + i B of the two hermitian spectra (A of u, B of w, each
         * with its Nyquist term split between +- frequencies; zero for a signal not
         * interpolated), conjugated: its forward FFT, conjugated back, is the dense sum */
        for (k = 0; k < 2 * size; ++k) dense[k] = 0.0;
        for (k = 0; k <= half; ++k) {
            double ar = 0.0, ai = 0.0, br = 0.0, bi = 0.0;
            if (k == 0) {
                if (resolved[0]) ar = spectrum[0][0];
                if (resolved[1]) br = spectrum[1][0];
            } else {
                const size_t m = n - k;
                const double zr = z[2 * k], zi = z[2 * k + 1], mr = z[2 * m], mi = z[2 * m + 1];
                const double scale = k == half ? 0.5 : 1.0;
                if (resolved[0]) { ar = 0.5 * (zr + mr) * scale; ai = 0.5 * (zi - mi) * scale; }
                if (resolved[1]) { br = 0.5 * (zi + mi) * scale; bi = 0.5 * (mr - zr) * scale; }
            }
            /* Y_k = A_k + i B_k, Y_{size-k} = conj(A_k) + i conj(B_k); stored conjugated */
            dense[2 * k] = ar - bi;
            dense[2 * k + 1] = -(ai + br);
            if (k > 0) {
                dense[2 * (size - k)] = ar + bi;
                dense[2 * (size - k) + 1] = -(br - ai);
            }
        }
        fft(dense, size, tw, size);
        for (j = 0; j < size; ++j) {
            dense[2 * j] = dense[2 * j] / (double)n;
            dense[2 * j + 1] = -dense[2 * j + 1] / (double)n;
        }
    }
    for (s = 0; s < 2; ++s) {
        double value;
        if (constant[s]) value = half_peak(rows + s, width, 1, raw_max[s], raw_min[s]);
        else if (resolved[s]) value = half_peak(dense + s, 2, size, raw_max[s], raw_min[s]);
        else value = half_peak(rows + s, width, n, raw_max[s], raw_min[s]);
        out[1 + s] = value;
    }
    {
        const double *first = rows, *last = rows + n * width;
        double theta_sum;
        /* u_0: numpy's mean of u over the first n samples (a strided copy summed pairwise) */
        double *u = dense; /* free again: the dense values are used */
        for (k = 0; k < n; ++k) u[k] = rows[k * width];
        out[0] = numpy_sum(u, n) / (double)n;
        for (k = 1; k < n; ++k) u[k - 1] = rows[k * width + 2];
        theta_sum = numpy_sum(u, n - 1);
        out[3] = (theta_sum + 0.5 * (first[2] + last[2])) / (double)n;
        out[4] = last[3] - first[3];
        out[5] = last[4] - first[4];
        out[6] = last[2] - first[2];
    }
    return 0;
}

SLEIGH_SHOOTING_EXPORT int sleigh_shooting_measured_period(
    const SleighShootingApi *api, fmi2Component component, int initialized,
    const fmi2ValueReference *start_vr, size_t start_count, const double *start_values,
    const double *times, size_t count, const fmi2ValueReference *read_vr, size_t read_count,
    size_t factor, double resolved_fraction, double *workspace, size_t workspace_size,
    double *out, SleighShootingFailure *failure) {
    const size_t own = sleigh_cycle_measures_workspace(count, factor);
    double *rows;
    int status;
    clear_failure(failure);
    if (times == NULL || workspace == NULL || out == NULL || own == 0 || read_count < 5
        || read_count > MAX_WIDTH || workspace_size < own + count * read_count) {
        if (failure != NULL) failure->status = SLEIGH_SHOOTING_BAD_ARGUMENT;
        return SLEIGH_SHOOTING_BAD_ARGUMENT;
    }
    rows = workspace + own;
    status = sleigh_shooting_run(api, component, initialized, start_vr, start_count, start_values, 1,
                                 times, NAN, count, read_vr, read_count, 1, rows, failure);
    if (status != (int)fmi2OK && status != (int)fmi2Warning) {
        fill_nan(out, SLEIGH_CYCLE_MEASURES);
        return status;
    }
    status = sleigh_cycle_measures(rows, count, read_count, factor, resolved_fraction, workspace,
                                   own, out);
    if (status != 0) {
        fill_nan(out, SLEIGH_CYCLE_MEASURES);
        if (failure != NULL) failure->status = status;
    }
    return status;
}
