/* The algorithmic floor of a sweep's limit-cycle shooting (paper Section 7): the C reference
 * of `sleigh bench --sweep`.  Not a copy of the harness's algorithm: the best one known for
 * this system, over the FMU's own sources (sleigh_model.c, dopri54.c, sleigh_math.c, unpacked
 * from the FMU's sources/ folder and compiled with this file), at the FMU's tolerances.
 *
 * Per (A, Omega) point, T = 2 pi / Omega, x = (u, w) at forcing phase 0:
 *   1. the start: MODE "rest": 4 periods of the reduced (u, w) system (6)-(7) from rest;
 *      MODE "warm": the converged cycle of the grid neighbour computed before it (the previous
 *      point of the same amplitude row, else the same Omega in the previous row), with no
 *      transient; where Newton fails from it, the "rest" path;
 *   2. Newton on P(x) - x = 0 from the first iterate, each iteration ONE period of the 6-state
 *      system (u, w and the 2x2 variational matrix Phi' = J(t, u, w) Phi, Phi(0) = I), which
 *      gives P(x) and the monodromy M = dP/dx together; step (M - I)^-1 (x - P(x)) capped at
 *      2 max(1, |x|), halved while the residual does not fall (down to 1/256); until the
 *      scaled residual max|P(x) - x| / max|x| <= 1e-10 (the harness's), or the rest point
 *      below the integrator's abs_tol; the cycle must be stable (max |eig M| <= 1 + 1e-6),
 *      else, as the harness does, 28, 224, 1792 more transient periods and Newton again;
 *   3. one sampled period of the full 7-state model (sleigh_derivatives) from the cycle, 256
 *      communication points (as the harness's doSteps): u0 (period mean of u), v_net (12)
 *      and the signed v_net along the period-mean heading.
 * Costs counted per point: period-equivalents (every period integrated, of 2, 6 or 7 states)
 * and right-hand-side evaluations (dopri54's counter, of whichever system).
 *
 * usage: shooting_floor POINTS_FILE OUT_FILE REPEATS MODE ROW_LENGTH PARAMETERS
 *   POINTS_FILE: (A, Omega) pairs, little-endian doubles, amplitude-major rows of ROW_LENGTH;
 *   MODE: rest | warm;  PARAMETERS: comma-separated m, I, I_r, b, c, rel_tol, abs_tol.
 *   OUT_FILE: per point converged, u, w, u0, vnet, vnet_signed, periods, rhs_evaluations,
 *     max_multiplier (doubles), of the last repeat.
 * prints one JSON line: points, median and all wall times per point (ms), median and mean
 * periods and RHS evaluations per point.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dopri54.h"
#include "sleigh_model.h"

#define MAX_REPEATS 64
#define SAMPLES 256
#define N_OUT 9

static const double TOL = 1e-10, MIN_FACTOR = 1.0 / 256.0, MAX_STEP = 2.0, SLACK = 1e-6;
static const int MAX_ITERATIONS = 40, TRANSIENT = 4;
static const int FALLBACKS[3] = {28, 224, 1792};

typedef struct {
    SleighParameters p;
    DopriSettings settings;
    DopriStats stats;
    double period, forced;
    int periods;
} Floor;

static void die(const char *message) {
    fprintf(stderr, "shooting_floor: %s\n", message);
    exit(2);
}

static double max2(double a, double b) { return a > b ? a : b; }
static double maxabs(const double x[2]) { return max2(fabs(x[0]), fabs(x[1])); }
static int finite2(const double x[2]) { return isfinite(x[0]) && isfinite(x[1]); }

/* (6)-(7): u' = b w^2 - (c/m) u, w' = (-m b u w + tau_total) / alpha; the torque from the FMU's
 * sleigh_total_torque (its portable sine). */
static void reduced(void *context, double t, const double *s, double *d) {
    const SleighParameters *p = context;
    const double m = p->mass, b = p->wheel_offset;
    d[0] = b * s[1] * s[1] - (p->damping / m) * s[0];
    d[1] = (-m * b * s[0] * s[1] + sleigh_total_torque(p, t, 0.0)) / sleigh_alpha(p);
}

/* (u, w, Phi) with Phi column-major (dP/du0, dP/dw0): Phi' = J Phi, J the Jacobian of (6)-(7). */
static void variational(void *context, double t, const double *s, double *d) {
    const SleighParameters *p = context;
    const double m = p->mass, b = p->wheel_offset, alpha = sleigh_alpha(p);
    const double j00 = -p->damping / m, j01 = 2.0 * b * s[1];
    const double j10 = -m * b * s[1] / alpha, j11 = -m * b * s[0] / alpha;
    reduced(context, t, s, d);
    for (int k = 0; k < 2; k++) {
        const double a = s[2 + 2 * k], c = s[3 + 2 * k];
        d[2 + 2 * k] = j00 * a + j01 * c;
        d[3 + 2 * k] = j10 * a + j11 * c;
    }
}

static void full(void *context, double t, const double *s, double *d) {
    sleigh_derivatives(context, t, s, 0.0, d);
}

/* One integration from t = 0 to t_end, as a reset FMU's doStep does (fresh step estimate). */
static int integrate(Floor *f, DopriRhs rhs, int n, double *state, double t_end) {
    double t = 0.0, hint = 0.0;
    return dopri54_integrate(rhs, &f->p, n, &t, t_end, state, &hint, &f->settings, &f->stats)
           == DOPRI_SUCCESS ? 0 : -1;
}

/* n periods of the reduced system from x (in place); -1 if the integrator fails. */
static int settle(Floor *f, double x[2], int n) {
    f->periods += n;
    return integrate(f, reduced, 2, x, n * f->period);
}

/* P(x) and M = dP/dx in one 6-state period; -1 on failure. */
static int period_map(Floor *f, const double x[2], double p[2], double m[2][2]) {
    double s[6] = {x[0], x[1], 1.0, 0.0, 0.0, 1.0};
    f->periods++;
    if (integrate(f, variational, 6, s, f->period)) return -1;
    p[0] = s[0]; p[1] = s[1];
    m[0][0] = s[2]; m[1][0] = s[3]; m[0][1] = s[4]; m[1][1] = s[5];  /* m[i][j] = dP_i/dx_j */
    return finite2(p) ? 0 : -1;
}

static double residual_of(const double x[2], const double p[2]) {
    return max2(fabs(p[0] - x[0]), fabs(p[1] - x[1])) / max2(1e-300, maxabs(x));
}

static int below_resolution(const Floor *f, const double x[2], const double p[2]) {
    const double a = f->settings.abs_tol;
    return f->forced <= a && maxabs(x) <= a && maxabs(p) <= a;
}

static double largest_multiplier(double m[2][2]) {
    double tr = m[0][0] + m[1][1], det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    double disc = 0.25 * tr * tr - det;
    if (disc >= 0) return max2(fabs(0.5 * tr + sqrt(disc)), fabs(0.5 * tr - sqrt(disc)));
    return sqrt(fabs(det));
}

/* Newton from x (in place); 1 when it reached a stable cycle, with its largest multiplier. */
static int newton(Floor *f, double x[2], double *multiplier) {
    double p[2], m[2][2];
    if (period_map(f, x, p, m)) return 0;
    double r = residual_of(x, p);
    for (int iteration = 0;; iteration++) {
        if (r <= TOL || below_resolution(f, x, p)) {
            *multiplier = largest_multiplier(m);
            return *multiplier <= 1.0 + SLACK;
        }
        if (iteration >= MAX_ITERATIONS) return 0;
        double a = m[0][0] - 1.0, b = m[0][1], c = m[1][0], d = m[1][1] - 1.0;
        double f0 = x[0] - p[0], f1 = x[1] - p[1], det = a * d - b * c;
        double step[2] = {(d * f0 - b * f1) / det, (a * f1 - c * f0) / det};
        double scale = max2(1.0, maxabs(x)), length = maxabs(step);
        if (!isfinite(length)) return 0;
        if (length > MAX_STEP * scale) {
            step[0] *= MAX_STEP * scale / length; step[1] *= MAX_STEP * scale / length;
        }
        int accepted = 0;
        for (double factor = 1.0; factor >= MIN_FACTOR; factor *= 0.5) {
            double trial[2] = {x[0] + factor * step[0], x[1] + factor * step[1]}, tp[2], tm[2][2];
            if (period_map(f, trial, tp, tm)) continue;
            double tr = residual_of(trial, tp);
            if (tr < r || below_resolution(f, trial, tp)) {
                x[0] = trial[0]; x[1] = trial[1]; p[0] = tp[0]; p[1] = tp[1];
                memcpy(m, tm, sizeof m);
                r = tr;
                accepted = 1;
                break;
            }
        }
        if (!accepted) return 0;
    }
}

/* The harness's path from rest: transient, Newton, fallbacks; 1 with x the stable cycle. */
static int from_rest(Floor *f, double x[2], double *multiplier) {
    double settled[2] = {0.0, 0.0};
    if (settle(f, settled, TRANSIENT)) return 0;
    for (int attempt = 0; attempt < 4; attempt++) {
        if (attempt && settle(f, settled, FALLBACKS[attempt - 1])) return 0;
        if (!finite2(settled)) return 0;
        x[0] = settled[0]; x[1] = settled[1];
        if (newton(f, x, multiplier)) return 1;
    }
    return 0;
}

/* The measures of one sampled period of the 7-state model from the cycle x. */
static int measure(Floor *f, const double x[2], double out[3]) {
    double s[SLEIGH_N_STATES] = {x[0], x[1], 0.0, 0.0, 0.0, 0.0, 0.0};
    double t = 0.0, hint = 0.0, dt = f->period / SAMPLES, u_sum = 0.0, theta_sum = 0.0;
    f->periods++;
    for (int k = 1; k <= SAMPLES; k++) {
        u_sum += s[SLEIGH_U];
        if (k > 1) theta_sum += s[SLEIGH_THETA];
        if (dopri54_integrate(full, &f->p, SLEIGH_N_STATES, &t, (double)k * dt, s, &hint,
                              &f->settings, &f->stats) != DOPRI_SUCCESS) return -1;
    }
    double heading = (theta_sum + 0.5 * s[SLEIGH_THETA]) / SAMPLES;
    double dx = s[SLEIGH_X], dy = s[SLEIGH_Y];
    out[0] = u_sum / SAMPLES;
    out[1] = hypot(dx, dy) / f->period;
    out[2] = (dx * cos(heading) + dy * sin(heading)) / f->period;
    return 0;
}

/* One point; out as OUT_FILE's row.  warm: a converged neighbour's (u, w), or NULL. */
static void shoot(Floor *f, double amplitude, double omega, const double *warm, double out[N_OUT]) {
    long rhs_before = f->stats.rhs_evaluations;
    double x[2] = {0.0, 0.0}, multiplier = NAN;
    int ok = 0;
    f->periods = 0;
    f->period = 2.0 * 3.141592653589793 / omega;
    f->p.forcing_amplitude = amplitude; f->p.forcing_frequency = omega; f->p.forcing_phase = 0.0;
    f->forced = fabs(amplitude) / (sleigh_alpha(&f->p) * omega);
    for (int k = 0; k < N_OUT; k++) out[k] = NAN;
    out[0] = 0.0;
    if (amplitude == 0.0) {  /* the rest point, as the harness */
        out[0] = 1.0; out[1] = out[2] = out[3] = out[4] = out[5] = 0.0;
        out[6] = 0.0; out[7] = 0.0;
        return;
    }
    if (warm != NULL) {
        x[0] = warm[0]; x[1] = warm[1];
        ok = newton(f, x, &multiplier);
    }
    if (!ok) ok = from_rest(f, x, &multiplier);
    double measures[3];
    if (ok && measure(f, x, measures) == 0) {
        out[0] = 1.0; out[1] = x[0]; out[2] = x[1];
        out[3] = measures[0]; out[4] = measures[1]; out[5] = measures[2];
        out[8] = multiplier;
    }
    out[6] = f->periods;
    out[7] = (double)(f->stats.rhs_evaluations - rhs_before);
}

static int compare(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *values, size_t n) {
    qsort(values, n, sizeof(double), compare);
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv) {
    if (argc != 7) die("usage: shooting_floor POINTS_FILE OUT_FILE REPEATS MODE ROW_LENGTH PARAMETERS");
    int repeats = atoi(argv[3]), warm = strcmp(argv[4], "warm") == 0;
    long row = atol(argv[5]);
    if (repeats < 1 || repeats > MAX_REPEATS) die("REPEATS must be 1..64");
    if (!warm && strcmp(argv[4], "rest") != 0) die("MODE must be rest or warm");
    if (row < 1) die("ROW_LENGTH must be >= 1");
    FILE *file = fopen(argv[1], "rb");
    if (file == NULL) die("cannot open POINTS_FILE");
    fseek(file, 0, SEEK_END);
    long bytes = ftell(file);
    fseek(file, 0, SEEK_SET);
    size_t count = (size_t)bytes / (2 * sizeof(double));
    double *points = malloc((size_t)bytes + 1), *results = malloc(count * N_OUT * sizeof(double) + 1);
    double *scratch = malloc(count * sizeof(double) + 1);
    if (points == NULL || results == NULL || scratch == NULL) die("out of memory");
    if (count == 0 || fread(points, sizeof(double), 2 * count, file) != 2 * count) die("short POINTS_FILE");
    fclose(file);

    Floor f;
    memset(&f, 0, sizeof f);
    sleigh_default_parameters(&f.p);
    double v[7];
    char *copy = strdup(argv[6]), *cursor = copy, *token;
    int k = 0;
    while ((token = strtok(cursor, ",")) != NULL && k < 7) { v[k++] = strtod(token, NULL); cursor = NULL; }
    free(copy);
    if (k != 7) die("PARAMETERS needs m, I, I_r, b, c, rel_tol, abs_tol");
    f.p.mass = v[0]; f.p.inertia = v[1]; f.p.rotor_inertia = v[2]; f.p.wheel_offset = v[3];
    f.p.damping = v[4]; f.p.rel_tol = v[5]; f.p.abs_tol = v[6];
    f.settings.rel_tol = v[5]; f.settings.abs_tol = v[6]; f.settings.max_steps = 1000000L;
    f.settings.error_dim = 0;

    double seconds[MAX_REPEATS];
    for (int r = 0; r < repeats; r++) {
        double start_clock = now();
        for (size_t i = 0; i < count; i++) {
            const double *start = NULL;
            if (warm) {
                const double *left = i % (size_t)row ? results + N_OUT * (i - 1) : NULL;
                const double *up = i >= (size_t)row ? results + N_OUT * (i - (size_t)row) : NULL;
                if (left != NULL && left[0] == 1.0 && points[2 * i - 2] != 0.0) start = left + 1;
                else if (up != NULL && up[0] == 1.0 && points[2 * (i - (size_t)row)] != 0.0) start = up + 1;
            }
            shoot(&f, points[2 * i], points[2 * i + 1], start, results + N_OUT * i);
        }
        seconds[r] = now() - start_clock;
    }
    FILE *out = fopen(argv[2], "wb");
    if (out == NULL || fwrite(results, sizeof(double), N_OUT * count, out) != N_OUT * count)
        die("cannot write OUT_FILE");
    fclose(out);
    double periods_sum = 0.0, rhs_sum = 0.0;
    for (size_t i = 0; i < count; i++) { periods_sum += results[N_OUT * i + 6]; rhs_sum += results[N_OUT * i + 7]; }
    printf("{\"points\": %zu, \"samples_ms\": [", count);
    for (int r = 0; r < repeats; r++) printf("%s%.6g", r ? ", " : "", seconds[r] / (double)count * 1e3);
    double sorted[MAX_REPEATS];
    memcpy(sorted, seconds, sizeof(double) * (size_t)repeats);
    printf("], \"median_ms\": %.6g", median(sorted, (size_t)repeats) / (double)count * 1e3);
    for (size_t i = 0; i < count; i++) scratch[i] = results[N_OUT * i + 6];
    printf(", \"median_periods\": %.6g, \"mean_periods\": %.6g", median(scratch, count),
           periods_sum / (double)count);
    for (size_t i = 0; i < count; i++) scratch[i] = results[N_OUT * i + 7];
    printf(", \"median_rhs_evaluations\": %.6g, \"mean_rhs_evaluations\": %.6g}\n",
           median(scratch, count), rhs_sum / (double)count);
    free(points); free(results); free(scratch);
    return 0;
}
