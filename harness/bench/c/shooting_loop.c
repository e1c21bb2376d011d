/* The limit-cycle shooting of a sweep (paper Section 7) written in C over the FMU's FMI 2.0
 * API: the C reference of `sleigh bench` for the cost of one (A, Omega) point.
 *
 * The same algorithm as harness/analysis/limit_cycle.py::find_limit_cycle (A != 0):
 *   1. 4 periods from rest, one fmi2DoStep per period;
 *   2. damped Newton on P(x) - x = 0, x = (u, w) at forcing phase 0, each period map P an
 *      fmi2Reset + setup + initialisation with the start values + one fmi2DoStep of T;
 *      with the plant's sensitivities on, so the map's period also gives the monodromy
 *      M = dP/dx (the outputs du_du0 .. domega_domega0); the Jacobian is M - I at every
 *      iterate, and M at the last state gives the multipliers; step capped at 2 max(1, |x|), backtracking line
 *      search down to 1/256, polishing while the residual falls 10x (at most 3 times,
 *      floor 1e-14); the residual max|P(x) - x| / max|x|; below the integrator's abs_tol
 *      the cycle is the rest point; fallbacks of 28, 224, 1792 more settling periods when
 *      Newton stalls or the cycle is unstable (max |multiplier| > 1 + 1e-6);
 *   3. 256 uniform communication points of one period from the cycle's state: u0 (period
 *      mean of u), v_net (12) and the signed v_net along the period-mean heading.
 * (C_u and C_w, trigonometric interpolation of the samples, are not computed here.)
 *
 * usage: shooting_loop LIBRARY GUID POINTS_FILE OUT_FILE REPEATS START_VRS PARAMETERS
 *   POINTS_FILE: (A, Omega) pairs as little-endian doubles (written by the harness);
 *   START_VRS: comma-separated value references of m, I, I_r, b, c, forcing_amplitude,
 *     forcing_frequency, forcing_phase, rel_tol, abs_tol, u, omega, theta, x, y, phi, phi_dot,
 *     sensitivities, then du_du0, du_domega0, domega_du0, domega_domega0;
 *   PARAMETERS: comma-separated m, I, I_r, b, c, rel_tol, abs_tol.
 *   OUT_FILE: per point converged, u0, vnet, vnet_signed, periods (doubles), last repeat.
 * prints one JSON line: points, median and all wall times per point (ms), periods per point.
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

#define PROGRAM "shooting_loop"
#include "bench_common.h"

#define MAX_REPEATS 64
#define N_START 18 /* START_NAMES + STATE_NAMES + sensitivities */
#define N_VRS (N_START + 4)
#define SAMPLES 256

static const double TOL = 1e-10, MIN_FACTOR = 1.0 / 256.0;
static const double MAX_STEP = 2.0, POLISH_FACTOR = 10.0, POLISH_FLOOR = 1e-14, SLACK = 1e-6;
static const int MAX_ITERATIONS = 40, POLISH_ITERATIONS = 3, TRANSIENT = 4;
static const int FALLBACKS[3] = {28, 224, 1792};

typedef struct {
    Api api;
    fmi2Component c;
    fmi2ValueReference start_vr[N_START], state_vr[5], map_vr[6];
    double start[N_START];
    double period, time, abs_tol, forced;
    int initialized, periods;
} Shooter;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env; (void)name; (void)category; (void)status; (void)message;
}

static double max2(double a, double b) { return a > b ? a : b; }
static double maxabs(const double x[2]) { return max2(fabs(x[0]), fabs(x[1])); }

/* Reset and initialise at t = 0 with (u, w), the sensitivities on when `sensitive`; 0 on
 * success. */
static int reset_to(Shooter *s, const double x[2], int sensitive) {
    if (s->initialized && s->api.reset(s->c) > fmi2Warning) return -1;
    s->initialized = 1;
    s->start[10] = x[0]; s->start[11] = x[1];
    for (int k = 12; k < N_START - 1; k++) s->start[k] = 0.0;
    s->start[N_START - 1] = sensitive ? 1.0 : 0.0;
    if (s->api.setup_experiment(s->c, fmi2False, 0.0, 0.0, fmi2False, 0.0) > fmi2Warning) return -1;
    if (s->api.enter_init(s->c) > fmi2Warning) return -1;
    if (s->api.set_real(s->c, s->start_vr, N_START, s->start) > fmi2Warning) return -1;
    if (s->api.exit_init(s->c) > fmi2Warning) return -1;
    s->time = 0.0;
    return 0;
}

static int advance(Shooter *s, double h) {
    if (s->api.do_step(s->c, s->time, h, fmi2True) > fmi2Warning) return -1;
    s->time = s->time + h;
    return 0;
}

static void read_uw(Shooter *s, double out[2]) {
    if (s->api.get_real(s->c, s->state_vr, 2, out) > fmi2Warning) out[0] = out[1] = NAN;
}

/* P(x) and M = dP/dx at x (column-major, m[j][i] = dP_i/dx_j): one period from (u, w) = x
 * with the sensitivities on; NaN if the FMU fails. */
static void period_map(Shooter *s, const double x[2], double out[2], double m[2][2]) {
    double read[6];
    s->periods++;
    if (reset_to(s, x, 1) || advance(s, s->period)
        || s->api.get_real(s->c, s->map_vr, 6, read) > fmi2Warning) {
        for (int k = 0; k < 6; k++) read[k] = NAN;
    }
    out[0] = read[0]; out[1] = read[1];
    m[0][0] = read[2]; m[1][0] = read[3]; m[0][1] = read[4]; m[1][1] = read[5];
}

static int run_periods(Shooter *s, int n, double out[2]) {
    for (int k = 0; k < n; k++) {
        if (advance(s, s->period)) { out[0] = out[1] = NAN; return -1; }
        s->periods++;
    }
    read_uw(s, out);
    return 0;
}

static double residual_of(const double x[2], const double p[2]) {
    if (!(isfinite(x[0]) && isfinite(x[1]) && isfinite(p[0]) && isfinite(p[1]))) return INFINITY;
    return max2(fabs(p[0] - x[0]), fabs(p[1] - x[1])) / max2(1e-300, maxabs(x));
}

static int below_resolution(const Shooter *s, const double x[2], const double p[2]) {
    if (!(isfinite(x[0]) && isfinite(x[1]) && isfinite(p[0]) && isfinite(p[1]))) return 0;
    return s->forced <= s->abs_tol && maxabs(x) <= s->abs_tol && maxabs(p) <= s->abs_tol;
}

typedef struct { double x[2], residual, m[2][2]; int reached; } Outcome;

static Outcome newton(Shooter *s, const double start[2]) {
    Outcome o;
    double x[2] = {start[0], start[1]}, p[2], m[2][2], tm[2][2];
    period_map(s, x, p, m);
    double r = residual_of(x, p);
    int iterations = 0, polish = 0;
    while (iterations < MAX_ITERATIONS && isfinite(r)) {
        if (below_resolution(s, x, p)) break;
        if (r <= TOL && (polish >= POLISH_ITERATIONS || r <= POLISH_FLOOR)) break;
        if (!(isfinite(m[0][0]) && isfinite(m[0][1]) && isfinite(m[1][0]) && isfinite(m[1][1]))) break;
        /* (M - I) step = x - P(x) */
        double a = m[0][0] - 1.0, b = m[1][0], c = m[0][1], d = m[1][1] - 1.0;
        double f0 = x[0] - p[0], f1 = x[1] - p[1], det = a * d - b * c;
        double step[2] = {(d * f0 - b * f1) / det, (a * f1 - c * f0) / det};
        double scale = max2(1.0, maxabs(x)), length = maxabs(step);
        if (!isfinite(length)) break;
        if (length > MAX_STEP * scale) { step[0] *= MAX_STEP * scale / length; step[1] *= MAX_STEP * scale / length; }
        iterations++;
        double factor = 1.0, trial[2], tp[2], tr = INFINITY;
        int accepted = 0;
        while (factor >= MIN_FACTOR) {
            trial[0] = x[0] + factor * step[0]; trial[1] = x[1] + factor * step[1];
            period_map(s, trial, tp, tm);
            tr = residual_of(trial, tp);
            if (tr < (1.0 - 1e-4 * factor) * r) { accepted = 1; break; }
            factor *= 0.5;
        }
        if (!accepted) break;
        double improvement = tr > 0 ? r / tr : INFINITY;
        int was_converged = r <= TOL;
        x[0] = trial[0]; x[1] = trial[1]; p[0] = tp[0]; p[1] = tp[1]; r = tr;
        memcpy(m, tm, sizeof m);
        if (was_converged) { polish++; if (improvement < POLISH_FACTOR) break; }
    }
    o.x[0] = x[0]; o.x[1] = x[1]; o.residual = r;
    memcpy(o.m, m, sizeof m);
    o.reached = r <= TOL || below_resolution(s, x, p);
    return o;
}

static double largest_multiplier(double m[2][2]) {
    double a = m[0][0], b = m[1][0], c = m[0][1], d = m[1][1];
    double tr = a + d, det = a * d - b * c, disc = 0.25 * tr * tr - det;
    if (disc >= 0) return max2(fabs(0.5 * tr + sqrt(disc)), fabs(0.5 * tr - sqrt(disc)));
    return sqrt(fabs(det));
}

/* One point: out = converged, u0, vnet, vnet_signed, periods. */
static void shoot(Shooter *s, double amplitude, double omega, double out[5]) {
    s->periods = 0;
    s->period = 2.0 * 3.141592653589793 / omega;
    s->start[5] = amplitude; s->start[6] = omega; s->start[7] = 0.0;
    double alpha = s->start[1] + s->start[2] + s->start[0] * s->start[3] * s->start[3];
    s->forced = fabs(amplitude) / (alpha * omega);
    out[0] = 0.0; out[1] = out[2] = out[3] = NAN;
    if (amplitude == 0.0) { out[0] = 1.0; out[1] = out[2] = out[3] = 0.0; out[4] = 0; return; }
    double zero[2] = {0.0, 0.0}, settled[2];
    reset_to(s, zero, 0);
    run_periods(s, TRANSIENT, settled);
    for (int attempt = 0; attempt < 4; attempt++) {
        if (attempt) { reset_to(s, settled, 0); run_periods(s, FALLBACKS[attempt - 1], settled); }
        if (!(isfinite(settled[0]) && isfinite(settled[1]))) break;
        Outcome o = newton(s, settled);
        if (!o.reached) continue;
        if (!(largest_multiplier(o.m) <= 1.0 + SLACK)) continue;
        /* the sampled period */
        double values[5], u_sum = 0.0, theta_sum = 0.0, theta0 = 0.0, x0 = 0.0, y0 = 0.0;
        reset_to(s, o.x, 0);
        s->periods++;
        double dt = s->period / SAMPLES;
        for (int k = 0; k <= SAMPLES; k++) {
            if (k > 0 && advance(s, (double)k * dt - s->time)) return;
            if (s->api.get_real(s->c, s->state_vr, 5, values) > fmi2Warning) return;
            if (k < SAMPLES) u_sum += values[0];
            if (k == 0) { theta0 = values[2]; x0 = values[3]; y0 = values[4]; }
            else if (k < SAMPLES) theta_sum += values[2];
        }
        double heading = (theta_sum + 0.5 * (theta0 + values[2])) / SAMPLES;
        double dx = values[3] - x0, dy = values[4] - y0;
        out[0] = 1.0;
        out[1] = u_sum / SAMPLES;
        out[2] = hypot(dx, dy) / s->period;
        out[3] = (dx * cos(heading) + dy * sin(heading)) / s->period;
        out[4] = s->periods;
        return;
    }
    out[4] = s->periods;
}

static void parse_list(const char *text, double *values, int count, const char *what) {
    char *copy = strdup(text), *cursor = copy, *token;
    int k = 0;
    while ((token = strtok(cursor, ",")) != NULL && k < count) { values[k++] = strtod(token, NULL); cursor = NULL; }
    free(copy);
    if (k != count) die(what);
}

int main(int argc, char **argv) {
    if (argc != 8) die("usage: shooting_loop LIBRARY GUID POINTS_FILE OUT_FILE REPEATS START_VRS PARAMETERS");
    int repeats = atoi(argv[5]);
    if (repeats < 1 || repeats > MAX_REPEATS) die("REPEATS must be 1..64");
    FILE *file = fopen(argv[3], "rb");
    if (file == NULL) die("cannot open POINTS_FILE");
    fseek(file, 0, SEEK_END);
    long bytes = ftell(file);
    fseek(file, 0, SEEK_SET);
    size_t count = (size_t)bytes / (2 * sizeof(double));
    double *points = malloc((size_t)bytes + 1), *results = malloc(count * 5 * sizeof(double) + 1);
    if (points == NULL || results == NULL) die("out of memory");
    if (fread(points, sizeof(double), 2 * count, file) != 2 * count) die("short POINTS_FILE");
    fclose(file);

    Shooter s;
    memset(&s, 0, sizeof s);
    double vrs[N_VRS], parameters[7];
    parse_list(argv[6], vrs, N_VRS, "START_VRS needs 22 value references");
    parse_list(argv[7], parameters, 7, "PARAMETERS needs m, I, I_r, b, c, rel_tol, abs_tol");
    for (int k = 0; k < N_START; k++) s.start_vr[k] = (fmi2ValueReference)vrs[k];
    for (int k = 0; k < 5; k++) s.state_vr[k] = s.start_vr[10 + k];  /* u, omega, theta, x, y */
    s.map_vr[0] = s.start_vr[10]; s.map_vr[1] = s.start_vr[11];
    for (int k = 0; k < 4; k++) s.map_vr[2 + k] = (fmi2ValueReference)vrs[N_START + k];
    for (int k = 0; k < 5; k++) s.start[k] = parameters[k];
    s.start[8] = parameters[5]; s.start[9] = parameters[6];
    s.abs_tol = parameters[6];

    void *library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) die(dlerror());
    s.api = load_api(library);
    const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    s.c = s.api.instantiate("shooting_loop", fmi2CoSimulation, argv[2], "", &callbacks,
                            fmi2False, fmi2False);
    if (s.c == NULL) die("fmi2Instantiate failed");

    double seconds[MAX_REPEATS], periods = 0.0;
    for (int r = 0; r < repeats; r++) {
        double start_clock = now();
        periods = 0.0;
        for (size_t k = 0; k < count; k++) {
            shoot(&s, points[2 * k], points[2 * k + 1], results + 5 * k);
            periods += results[5 * k + 4];
        }
        seconds[r] = now() - start_clock;
    }
    FILE *out = fopen(argv[4], "wb");
    if (out == NULL || fwrite(results, sizeof(double), 5 * count, out) != 5 * count) die("cannot write OUT_FILE");
    fclose(out);
    double sorted[MAX_REPEATS];
    memcpy(sorted, seconds, sizeof(double) * (size_t)repeats);
    qsort(sorted, (size_t)repeats, sizeof(double), compare);
    double median = repeats % 2 ? sorted[repeats / 2] : 0.5 * (sorted[repeats / 2 - 1] + sorted[repeats / 2]);
    printf("{\"points\": %zu, \"median_ms\": %.6g, \"samples_ms\": [", count, median / (double)count * 1e3);
    for (int r = 0; r < repeats; r++) printf("%s%.6g", r ? ", " : "", seconds[r] / (double)count * 1e3);
    printf("], \"periods_per_point\": %.6g}\n", periods / (double)count);
    s.api.free_instance(s.c);
    free(points); free(results);
    dlclose(library);
    return 0;
}
