/* The paper's closed-loop turn (Section 6.2) written in C over the FMU's FMI 2.0 API: the
 * C reference of `sleigh bench` for the cost of one communication step.
 *
 * The same algorithm as the harness (harness/control/, harness/simulation/loop.py): at each
 * communication point read the outputs, feed theta and omega to the sliding-window integral
 * controller (25)-(26) (cubic Hermite interpolant of the samples, exact interval integrals,
 * a running Neumaier sum), add the feedforward A sin(Omega t) with the derivatives of the
 * quadratic through t, t + h/2, t + h, hand value and derivatives to the FMU, step.
 *
 * usage: turn_loop LIBRARY GUID GRID_FILE AMPLITUDE KI OMEGA TURN_TIME HEADING_AFTER REPEATS
 *                  TAU_VR THETA_VR OMEGA_VR   (value references from the model description)
 *   GRID_FILE: the communication points as little-endian doubles (written by the harness).
 * prints one JSON line: steps, median and all wall times per step (us), final theta_mean.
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

#define PROGRAM "turn_loop"
#include "bench_common.h"

#define MAX_REPEATS 64

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env; (void)name; (void)category;
    if (status >= fmi2Discard) fprintf(stderr, "turn_loop: FMU: %s\n", message);
}

/* -- the controller: history of (t, theta, omega) and its trailing window ------------ */

typedef struct {
    double *t, *v, *s, *integral; /* samples and interval integrals */
    size_t n, first;              /* samples stored; first interval in the running sum */
    double sum, compensation;     /* Neumaier sum of integral[first .. n - 2] */
    size_t counted;
} Window;

static void add(Window *w, double x) {
    double total = w->sum + x;
    if (fabs(w->sum) >= fabs(x)) w->compensation += (w->sum - total) + x;
    else w->compensation += (x - total) + w->sum;
    w->sum = total;
}

static void append(Window *w, double t, double v, double s) {
    if (w->n > 0) {
        double h = t - w->t[w->n - 1];
        w->integral[w->n - 1] = h * (0.5 * (w->v[w->n - 1] + v) + h * (w->s[w->n - 1] - s) / 12.0);
        add(w, w->integral[w->n - 1]);
    }
    w->t[w->n] = t; w->v[w->n] = v; w->s[w->n] = s;
    w->n++;
}

static double partial(const Window *w, size_t k, double time) {
    double h = w->t[k + 1] - w->t[k], x = (time - w->t[k]) / h;
    double x2 = x * x, x3 = x2 * x, x4 = x3 * x;
    return h * (w->v[k] * (0.5 * x4 - x3 + x) + h * w->s[k] * (0.25 * x4 - 2.0 * x3 / 3.0 + 0.5 * x2)
                + w->v[k + 1] * (x3 - 0.5 * x4) + h * w->s[k + 1] * (0.25 * x4 - x3 / 3.0));
}

static double value_on(const Window *w, size_t k, double time) {
    double h = w->t[k + 1] - w->t[k], x = (time - w->t[k]) / h, x2 = x * x, x3 = x2 * x;
    return w->v[k] * (2.0 * x3 - 3.0 * x2 + 1.0) + h * w->s[k] * (x3 - 2.0 * x2 + x)
           + w->v[k + 1] * (3.0 * x2 - 2.0 * x3) + h * w->s[k + 1] * (x3 - x2);
}

static double slope_on(const Window *w, size_t k, double time) {
    double h = w->t[k + 1] - w->t[k], x = (time - w->t[k]) / h, x2 = x * x;
    return (w->v[k] - w->v[k + 1]) * (6.0 * x2 - 6.0 * x) / h + w->s[k] * (3.0 * x2 - 4.0 * x + 1.0)
           + w->s[k + 1] * (3.0 * x2 - 2.0 * x);
}

typedef struct { double before, after, switch_time; } Reference;

static double ref_value(const Reference *r, double t) { return t >= r->switch_time ? r->after : r->before; }

static double ref_integral(const Reference *r, double a, double b) {
    double from = a > r->switch_time ? a : r->switch_time;
    double tail = b - from;
    return r->before * (b - a) + (r->after - r->before) * (tail > 0.0 ? tail : 0.0);
}

int main(int argc, char **argv) {
    if (argc != 13) die("usage: turn_loop LIBRARY GUID GRID AMPLITUDE KI OMEGA TURN_TIME "
                        "HEADING_AFTER REPEATS TAU_VR THETA_VR OMEGA_VR");
    const char *guid = argv[2];
    const double amplitude = atof(argv[4]), ki = atof(argv[5]), omega = atof(argv[6]);
    const Reference reference = {0.0, atof(argv[8]), atof(argv[7])};
    int repeats = atoi(argv[9]);
    const fmi2ValueReference tau = (fmi2ValueReference)atol(argv[10]);
    const fmi2ValueReference tau_vr[2] = {tau, tau};
    const fmi2ValueReference read_vr[2] = {(fmi2ValueReference)atol(argv[11]),
                                           (fmi2ValueReference)atol(argv[12])};
    if (repeats < 1 || repeats > MAX_REPEATS) die("REPEATS must be 1..64");
    const double period = 2.0 * 3.14159265358979323846 / omega;

    FILE *file = fopen(argv[3], "rb");
    if (file == NULL) die("cannot open GRID");
    fseek(file, 0, SEEK_END);
    long bytes = ftell(file);
    fseek(file, 0, SEEK_SET);
    size_t count = (size_t)bytes / sizeof(double);
    double *grid = malloc(count * sizeof(double));
    if (grid == NULL || count < 2 || fread(grid, sizeof(double), count, file) != count) die("bad GRID");
    fclose(file);

    void *library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) die(dlerror());
    Api api = load_api(library);
    const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c = api.instantiate("turn_loop", fmi2CoSimulation, guid, "", &callbacks,
                                      fmi2False, fmi2False);
    if (c == NULL) die("fmi2Instantiate failed");

    const fmi2Integer orders[2] = {1, 2};
    Window w;
    w.t = malloc(count * sizeof(double)); w.v = malloc(count * sizeof(double));
    w.s = malloc(count * sizeof(double)); w.integral = malloc(count * sizeof(double));
    if (!w.t || !w.v || !w.s || !w.integral) die("out of memory");

    double seconds[MAX_REPEATS], theta_mean = 0.0;
    for (int r = 0; r <= repeats; r++) {  /* r = 0: untimed warm-up */
        if (r > 0 && api.reset(c) > fmi2Warning) die("fmi2Reset failed");
        api.setup_experiment(c, fmi2False, 0.0, grid[0], fmi2False, 0.0);
        api.enter_init(c);
        api.exit_init(c);
        w.n = 0; w.first = 0; w.sum = 0.0; w.compensation = 0.0; w.counted = 0;
        double start_clock = now(), time = grid[0];
        for (size_t k = 0; k < count; k++) {
            double t = grid[k], read[2];
            if (api.get_real(c, read_vr, 2, read) > fmi2Warning) die("fmi2GetReal failed");
            double h = k + 1 < count ? grid[k + 1] - t : 0.0;
            append(&w, t, read[0], read[1]);
            double start = t - period, integral, v_start, s_start;
            if (start < w.t[0]) {
                integral = w.v[0] * (w.t[0] - start) + (w.sum + w.compensation);
                v_start = w.v[0]; s_start = 0.0;
            } else {
                while (w.first + 2 <= w.n && w.t[w.first] <= start) { add(&w, -w.integral[w.first]); w.first++; }
                size_t ka = w.first - 1;
                integral = (w.integral[ka] - partial(&w, ka, start)) + (w.sum + w.compensation);
                v_start = value_on(&w, ka, start); s_start = slope_on(&w, ka, start);
            }
            double error = integral - ref_integral(&reference, start, t);
            double middle = 0.5 * h;
            double ti = -ki * error;
            double ti_rate = -ki * ((read[0] - ref_value(&reference, t + middle))
                                    - (v_start - ref_value(&reference, start + middle)));
            double ti_accel = -ki * (read[1] - s_start);
            theta_mean = integral / period;
            if (h > 0.0) {
                double f0 = amplitude * sin(omega * t), f1 = amplitude * sin(omega * (t + 0.5 * h));
                double f2 = amplitude * sin(omega * (t + h));
                double value = f0 + ti;
                double d[2] = {(-3.0 * f0 + 4.0 * f1 - f2) / h + ti_rate,
                               4.0 * (f0 - 2.0 * f1 + f2) / (h * h) + ti_accel};
                double step = grid[k + 1] - time;
                if (api.set_real(c, tau_vr, 1, &value) > fmi2Warning) die("fmi2SetReal failed");
                if (api.set_derivatives(c, tau_vr, 2, orders, d) > fmi2Warning) die("derivatives failed");
                if (api.do_step(c, time, step, fmi2True) > fmi2Warning) die("fmi2DoStep failed");
                time = time + step;
            }
        }
        if (r > 0) seconds[r - 1] = now() - start_clock;
    }
    double sorted[MAX_REPEATS];
    memcpy(sorted, seconds, sizeof(double) * (size_t)repeats);
    qsort(sorted, (size_t)repeats, sizeof(double), compare);
    double median = repeats % 2 ? sorted[repeats / 2] : 0.5 * (sorted[repeats / 2 - 1] + sorted[repeats / 2]);
    printf("{\"steps\": %zu, \"median_us\": %.6g, \"samples_us\": [", count - 1, median / (double)(count - 1) * 1e6);
    for (int r = 0; r < repeats; r++) printf("%s%.6g", r ? ", " : "", seconds[r] / (double)(count - 1) * 1e6);
    printf("], \"theta_mean_final\": %.17g}\n", theta_mean);
    api.free_instance(c);
    free(w.t); free(w.v); free(w.s); free(w.integral); free(grid);
    dlclose(library);
    return 0;
}
