/* Dormand-Prince 5(4); coefficients from Dormand & Prince (1980) and
 * Hairer, Norsett & Wanner, Solving ODEs I, Table 5.2. */
#include "dopri54.h"
#include "sleigh_math.h" /* pow with the same bits everywhere */

#include <float.h>
#include <math.h>
#include <stddef.h>

/* The Butcher tableau: stage s (0..6) is evaluated at t + C[s] h from
 * y + h sum_j A[s][j] k[j]; the fifth-order solution is y + h sum_j B[j] k[j]
 * (the seventh stage's point: first same as last); the error estimate is
 * h sum_j E[j] k[j], E the fifth-order weights minus the embedded
 * fourth-order ones.  Zero entries are skipped, as written out by hand. */
#define N_STAGES 7
static const double C[N_STAGES] = {0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0};
static const double A[N_STAGES - 1][N_STAGES - 1] = {
    {0.0},
    {1.0 / 5.0},
    {3.0 / 40.0, 9.0 / 40.0},
    {44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0},
    {19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0},
    {9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0}};
static const double B[N_STAGES] = {35.0 / 384.0,       0.0,          500.0 / 1113.0, 125.0 / 192.0,
                                   -2187.0 / 6784.0,   11.0 / 84.0,  0.0};
static const double E[N_STAGES] = {71.0 / 57600.0,     0.0,          -71.0 / 16695.0,
                                   71.0 / 1920.0,      -17253.0 / 339200.0, 22.0 / 525.0,
                                   -1.0 / 40.0};

/* Step-size control (Hairer's dopri5). */
static const double SAFETY = 0.9, MIN_FACTOR = 0.2, MAX_FACTOR = 10.0;
static const double PI_BETA = 0.04;          /* PI stabilisation */
static const double ERROR_EXPONENT = -0.2;   /* -1 / (order + 1), order 4 of the estimate */
static const double PI_ALPHA_SHIFT = 0.75;   /* alpha = 1/5 - 0.75 beta */
static const double MIN_ERROR = 1e-10;       /* floor of an accepted step's error norm */
static const double FIRST_ERROR_OLD = 1e-4;  /* the previous error before the first step */
static const double LANDING_STRETCH = 1.01;  /* take t_end at once within 1 % of it */
static const double MIN_STEP_ULPS = 16.0;    /* smallest step, in units of t's epsilon */
static const double TINY_TIME = 1e-300;      /* |t| floor in that bound */
/* Starting step (Hairer, Norsett & Wanner, II.4). */
static const double START_SMALL_NORM = 1e-5, START_FALLBACK = 1e-6, START_FRACTION = 0.01;
static const double START_FLAT_NORM = 1e-15, START_FLAT_SHRINK = 1e-3, START_MAX_GROWTH = 100.0;
static const double START_ORDER_ROOT = 1.0 / 5.0;

const char *dopri54_status_message(DopriStatus status)
{
    switch (status) {
    case DOPRI_SUCCESS: return "success";
    case DOPRI_NONFINITE: return "the derivatives became non-finite";
    case DOPRI_STEP_UNDERFLOW: return "step size underflow";
    case DOPRI_TOO_MANY_STEPS: return "too many integrator steps in one call";
    case DOPRI_BAD_ARGUMENT: return "bad integrator argument";
    }
    return "unknown integrator status";
}

static int all_finite(int n, const double *v)
{
    int i;
    for (i = 0; i < n; ++i)
        if (!isfinite(v[i])) return 0;
    return 1;
}

/* The number of components that control the step: settings' error_dim, or all n. */
static int controlled(int n, const DopriSettings *s)
{
    return (s->error_dim > 0 && s->error_dim < n) ? s->error_dim : n;
}

static double error_norm(int n, const double *y0, const double *y1,
                         const double *err, const DopriSettings *s)
{
    double sum = 0.0;
    int i;
    n = controlled(n, s);
    for (i = 0; i < n; ++i) {
        const double scale = s->abs_tol + s->rel_tol * fmax(fabs(y0[i]), fabs(y1[i]));
        double r;
        /* An exact component meets any tolerance; skipping it also avoids
         * 0/0 where abs_tol = 0 and the component stays 0.  A non-zero error
         * against a zero scale gives an infinite norm: the step is rejected. */
        if (err[i] == 0.0) continue;
        r = err[i] / scale;
        sum += r * r;
    }
    return sqrt(sum / n);
}

/* Hairer's starting step: from the sizes of y, f(y) and a second derivative
 * estimate. */
static double initial_step(DopriRhs rhs, void *ctx, int n, double t, double span,
                           const double *y, const double *f0,
                           const DopriSettings *s, DopriStats *stats)
{
    double y1[DOPRI_MAX_DIM], f1[DOPRI_MAX_DIM];
    double d0 = 0.0, d1 = 0.0, d2 = 0.0, h0, h1;
    const int m = controlled(n, s);
    int i;
    /* Components with a zero scale (abs_tol = 0 and y = 0) have no size to
     * measure: leave them out of this estimate. */
    for (i = 0; i < m; ++i) {
        const double scale = s->abs_tol + s->rel_tol * fabs(y[i]);
        if (!(scale > 0.0)) continue;
        d0 += (y[i] / scale) * (y[i] / scale);
        d1 += (f0[i] / scale) * (f0[i] / scale);
    }
    d0 = sqrt(d0 / m);
    d1 = sqrt(d1 / m);
    h0 = (d0 < START_SMALL_NORM || d1 < START_SMALL_NORM) ? START_FALLBACK
                                                          : START_FRACTION * d0 / d1;
    h0 = fmin(h0, span);
    for (i = 0; i < n; ++i) y1[i] = y[i] + h0 * f0[i];
    rhs(ctx, t + h0, y1, f1);
    stats->rhs_evaluations++;
    for (i = 0; i < m; ++i) {
        const double scale = s->abs_tol + s->rel_tol * fabs(y[i]);
        double r;
        if (!(scale > 0.0)) continue;
        r = (f1[i] - f0[i]) / scale;
        d2 += r * r;
    }
    d2 = sqrt(d2 / m) / h0;
    if (!isfinite(d2)) return h0;
    h1 = (fmax(d1, d2) <= START_FLAT_NORM) ? fmax(START_FALLBACK, h0 * START_FLAT_SHRINK)
                                            : sleigh_pow(START_FRACTION / fmax(d1, d2), START_ORDER_ROOT);
    return fmin(fmin(START_MAX_GROWTH * h0, h1), span);
}

/* y + h sum_j w[j] k[j] over the first n_weights stages (zero weights
 * skipped, sums in stage order), into out. */
static void combine(int n, const double *y, double h, const double *w, int n_weights,
                    const double k[][DOPRI_MAX_DIM], double *out)
{
    int i, j;
    for (i = 0; i < n; ++i) {
        double sum = w[0] * k[0][i];
        if (n_weights == 1) { /* the second stage: (h a21) k1, as Hairer's dopri5 */
            out[i] = y[i] + h * w[0] * k[0][i];
            continue;
        }
        for (j = 1; j < n_weights; ++j)
            if (w[j] != 0.0) sum += w[j] * k[j][i];
        out[i] = (y != NULL ? y[i] : 0.0) + h * sum;
    }
}

/* One Dormand-Prince step of size h from (t, y), k[0] = f(t, y): the
 * stages k[1..6], the fifth-order solution ynew (k[6] = f there, at t_new)
 * and the error estimate err. */
static void dopri_step(DopriRhs rhs, void *ctx, int n, double t, double t_new, const double *y,
                       double h, double k[N_STAGES][DOPRI_MAX_DIM], double *ynew, double *err)
{
    double ytmp[DOPRI_MAX_DIM];
    int s;
    for (s = 1; s < N_STAGES - 1; ++s) {
        combine(n, y, h, A[s], s, (const double(*)[DOPRI_MAX_DIM])k, ytmp);
        rhs(ctx, t + C[s] * h, ytmp, k[s]);
    }
    combine(n, y, h, B, N_STAGES - 1, (const double(*)[DOPRI_MAX_DIM])k, ynew);
    rhs(ctx, t_new, ynew, k[N_STAGES - 1]);
    combine(n, NULL, h, E, N_STAGES, (const double(*)[DOPRI_MAX_DIM])k, err);
}

DopriStatus dopri54_integrate(DopriRhs rhs, void *ctx, int n, double *time,
                              double t_end, double *y, double *step_hint,
                              const DopriSettings *s, DopriStats *stats_out)
{
    return dopri54_integrate_fsal(rhs, ctx, n, time, t_end, y, step_hint, s, stats_out, NULL);
}

DopriStatus dopri54_integrate_fsal(DopriRhs rhs, void *ctx, int n, double *time,
                                   double t_end, double *y, double *step_hint,
                                   const DopriSettings *s, DopriStats *stats_out, DopriFsal *fsal)
{
    double k[N_STAGES][DOPRI_MAX_DIM], ynew[DOPRI_MAX_DIM], err[DOPRI_MAX_DIM];
    DopriStats stats = {0, 0, 0};
    DopriStatus status = DOPRI_SUCCESS;
    double t = *time, h, err_old = FIRST_ERROR_OLD;
    int i, rejected_last = 0, last_reason_nonfinite = 0;
    long attempts = 0;

    if (rhs == NULL || y == NULL || step_hint == NULL || s == NULL || n <= 0 ||
        n > DOPRI_MAX_DIM || !(t_end > t) || !isfinite(t) || !isfinite(t_end) ||
        !(s->rel_tol > 0.0) || !(s->abs_tol >= 0.0) || s->max_steps <= 0 || s->error_dim < 0) {
        if (fsal != NULL) fsal->valid = 0;
        return DOPRI_BAD_ARGUMENT;
    }

    if (fsal != NULL && fsal->valid) {
        for (i = 0; i < n; ++i) k[0][i] = fsal->f[i];
    } else {
        rhs(ctx, t, y, k[0]);
        stats.rhs_evaluations++;
    }
    if (!all_finite(n, k[0])) {
        status = DOPRI_NONFINITE;
        goto done;
    }
    h = *step_hint;
    if (!(h > 0.0) || !isfinite(h)) h = initial_step(rhs, ctx, n, t, t_end - t, y, k[0], s, &stats);

    for (;;) {
        const double remaining = t_end - t;
        const double *k_last = k[N_STAGES - 1];
        double h_step = h, norm, factor;
        int last = 0;
        if (remaining <= 0.0) break;
        if (++attempts > s->max_steps) {
            status = DOPRI_TOO_MANY_STEPS;
            break;
        }
        /* Land exactly on t_end; stretch slightly rather than leave a sliver. */
        if (LANDING_STRETCH * h_step >= remaining) {
            h_step = remaining;
            last = 1;
        }
        if (h_step < MIN_STEP_ULPS * DBL_EPSILON * fmax(fabs(t), TINY_TIME) || h_step <= DBL_MIN) {
            status = last_reason_nonfinite ? DOPRI_NONFINITE : DOPRI_STEP_UNDERFLOW;
            break;
        }

        dopri_step(rhs, ctx, n, t, last ? t_end : t + h_step, y, h_step, k, ynew, err);
        stats.rhs_evaluations += N_STAGES - 1;

        norm = error_norm(n, y, ynew, err, s);
        if (!isfinite(norm) || !all_finite(n, ynew) || !all_finite(n, k_last)) {
            /* Treat as a badly failed step: shrink hard and retry.  Only
             * non-finite values (not a finite error too large for the
             * tolerance) make a final underflow a non-finite failure. */
            stats.rejected_steps++;
            last_reason_nonfinite =
                !all_finite(n, ynew) || !all_finite(n, k_last) || !all_finite(n, err);
            rejected_last = 1;
            h = h_step * MIN_FACTOR;
            continue;
        }
        last_reason_nonfinite = 0;
        if (norm <= 1.0) {
            const double e = fmax(norm, MIN_ERROR);
            factor = SAFETY * sleigh_pow(e, ERROR_EXPONENT + PI_ALPHA_SHIFT * PI_BETA) *
                     sleigh_pow(err_old, PI_BETA);
            factor = fmin(fmax(factor, MIN_FACTOR), rejected_last ? 1.0 : MAX_FACTOR);
            err_old = e;
            /* A step cut short to land on t_end says little about the step
             * the solution allows: keep the earlier proposal if larger. */
            h = last ? fmax(h, h_step * factor) : h_step * factor;
            t = last ? t_end : t + h_step;
            for (i = 0; i < n; ++i) {
                y[i] = ynew[i];
                k[0][i] = k_last[i]; /* first same as last */
            }
            stats.accepted_steps++;
            rejected_last = 0;
            if (last) break;
        } else {
            factor = fmax(SAFETY * sleigh_pow(norm, ERROR_EXPONENT), MIN_FACTOR);
            h = h_step * factor;
            stats.rejected_steps++;
            rejected_last = 1;
        }
    }
    if (status == DOPRI_SUCCESS) *step_hint = h;
    if (fsal != NULL) {
        /* k[0] is f(t_end, y): the last accepted step's last stage */
        fsal->valid = status == DOPRI_SUCCESS;
        for (i = 0; i < n; ++i) fsal->f[i] = k[0][i];
    }
done:
    if (fsal != NULL && status != DOPRI_SUCCESS) fsal->valid = 0;
    *time = t;
    if (stats_out != NULL) {
        stats_out->rhs_evaluations += stats.rhs_evaluations;
        stats_out->accepted_steps += stats.accepted_steps;
        stats_out->rejected_steps += stats.rejected_steps;
    }
    return status;
}
