/* The controller's law and window (see controller_core.h). */
#include "controller_core.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include "sleigh_glibc.h" /* after <math.h>: log and hypot of every glibc */

#define PI 3.14159265358979323846
/* The harness's grid (harness/simulation/grid.py): a breakpoint closer than
 * this fraction of the step to a multiple replaces it; the end replaces a
 * multiple within this relative distance. */
#define GRID_MERGE_FRACTION 1e-3
#define GRID_MERGE_TOLERANCE 1e-9

void controller_default_parameters(ControllerParameters *p)
{
    int i;
#define DEFAULT(arg, enum_, vr, name, field, kind, start, type, unit, min, max, rule, description) \
    p->field = (CONTROLLER_CTYPE_##kind)(start);
    CONTROLLER_PARAMETERS(DEFAULT, ~)
#undef DEFAULT
#define DEFAULT_ARRAY(arg, enum_, vr, first, size, count, name, field, start, type, unit, rule, \
                      description)                                                            \
    for (i = 0; i < (size); ++i) p->field[i] = (start);
    CONTROLLER_ARRAYS(DEFAULT_ARRAY, ~)
#undef DEFAULT_ARRAY
}

/* Each rule of the table (controller_parameters.h) on a value. */
#define RULE_FINITE(x) isfinite((double)(x))
#define RULE_NONNEGATIVE(x) (isfinite((double)(x)) && (double)(x) >= 0.0)
#define RULE_FREQUENCY(x) (isfinite((double)(x)) && (double)(x) >= CONTROLLER_MIN_FORCING_FREQUENCY)
#define RULE_LIMIT(x) (!isnan((double)(x)) && (double)(x) > 0.0)
#define RULE_LAW(x) ((x) >= LAW_NONE && (x) <= LAW_PD)
#define RULE_SEED(x) ((x) >= 0)
#define RULE_POSITIVE(x) (isfinite((double)(x)) && (double)(x) > 0.0)
#define RULE_SCHEDULE_COUNT(x) ((x) >= 0 && (x) <= CONTROLLER_SCHEDULE_MAX)
#define RULE_WAYPOINT_COUNT(x) ((x) >= 0 && (x) <= CONTROLLER_WAYPOINT_MAX)

const char *controller_check_parameters(const ControllerParameters *p)
{
    const char *problem = controller_check_scalars(p);
    int i;
    if (problem != NULL) return problem;
#define CHECK_ARRAY(arg, enum_, vr, first, size, count, name, field, start, type, unit, rule, \
                    description)                                                            \
    for (i = 0; i < p->count && i < (size); ++i)                                            \
        if (!RULE_##rule(p->field[i]))                                                      \
            return name " must be " CONTROLLER_RULE_TEXT_##rule " (each of the first " #count ")";
    CONTROLLER_ARRAYS(CHECK_ARRAY, ~)
#undef CHECK_ARRAY
    for (i = 1; i < p->schedule_count; ++i)
        if (!(p->schedule_time[i] > p->schedule_time[i - 1]))
            return "schedule_time must increase strictly (over the first schedule_count)";
    for (i = 0; i < p->schedule_count; ++i)
        if (!isfinite(p->schedule_heading[i] * controller_period(p)) ||
            !isfinite(p->schedule_time[i] + controller_period(p)) ||
            !isfinite((p->schedule_heading[i] - p->schedule_heading[0]) * controller_period(p)))
            return "a schedule_heading times, or a schedule_time plus, the period 2 pi / "
                   "forcing_frequency overflows";
    if (p->waypoint_count > 0 && p->law != LAW_PD)
        return "waypoint_count > 0 needs law 2 (PD): the waypoints are followed by the PD law";
    if (p->waypoint_count > 0 && p->schedule_count > 0)
        return "waypoint_count and schedule_count cannot both be > 0 (waypoints or a schedule)";
    return NULL;
}

const char *controller_check_scalars(const ControllerParameters *p)
{
#define CHECK(arg, enum_, vr, name, field, kind, start, type, unit, min, max, rule, description) \
    if (!RULE_##rule(p->field)) return name " must be " CONTROLLER_RULE_TEXT_##rule;
    CONTROLLER_PARAMETERS(CHECK, ~)
#undef CHECK
    /* Each valid alone, together they would overflow the law's arithmetic. */
    if (p->communication_step > 0.0 && !(p->communication_step * p->communication_step >= DBL_MIN))
        return "communication_step must be 0 or at least 1.5e-154 s (the output derivatives divide "
               "by the square of the coming step)";
    if (!isfinite((p->heading_after - p->heading_before) * controller_period(p)))
        return "heading_after - heading_before times the period 2 pi / forcing_frequency overflows";
    if (!isfinite(p->heading_before * controller_period(p)) ||
        !isfinite(p->heading_after * controller_period(p)))
        return "heading_before or heading_after times the period 2 pi / forcing_frequency overflows";
    if (!isfinite(p->turn_time + controller_period(p)))
        return "turn_time + the period 2 pi / forcing_frequency overflows";
    return NULL;
}

double controller_period(const ControllerParameters *p) { return 2.0 * PI / p->forcing_frequency; }

/* ------------------------------------------------------------- the window */

void window_init(Window *w) { memset(w, 0, sizeof *w); }

void window_free(Window *w, ControllerRelease release)
{
    if (w->capacity > 0) {
        release(w->t);
        release(w->v);
        release(w->s);
        release(w->w);
    }
    window_init(w);
}

uint64_t window_stored(const Window *w) { return w->n - w->base; }

#define AT(win, field, k) ((win)->field[(k) & ((win)->capacity - 1u)])

int window_reserve(Window *w, ControllerAllocate allocate, ControllerRelease release)
{
    uint64_t needed = w->n + 1u - w->base, capacity = w->capacity ? w->capacity : 64u, k;
    double *arrays[4];
    int i;
    if (needed <= w->capacity) return 0;
    while (capacity < needed) {
        if (capacity > ((uint64_t)1 << 40)) return -1;
        capacity *= 2u;
    }
    for (i = 0; i < 4; ++i) {
        arrays[i] = (double *)allocate((size_t)capacity, sizeof(double));
        if (arrays[i] == NULL) {
            while (i-- > 0) release(arrays[i]);
            return -1;
        }
    }
    /* Without arrays (capacity 0) there is nothing to move: the caller fills them. */
    for (k = w->base; w->capacity > 0 && k < w->n; ++k) {
        arrays[0][k & (capacity - 1u)] = AT(w, t, k);
        arrays[1][k & (capacity - 1u)] = AT(w, v, k);
        arrays[2][k & (capacity - 1u)] = AT(w, s, k);
        arrays[3][k & (capacity - 1u)] = AT(w, w, k);
    }
    if (w->capacity > 0) {
        release(w->t);
        release(w->v);
        release(w->s);
        release(w->w);
    }
    w->t = arrays[0];
    w->v = arrays[1];
    w->s = arrays[2];
    w->w = arrays[3];
    w->capacity = capacity;
    return 0;
}

static void add(WindowCursor *c, double x)
{
    double total = c->sum + x;
    if (fabs(c->sum) >= fabs(x))
        c->compensation += (c->sum - total) + x;
    else
        c->compensation += (x - total) + c->sum;
    c->sum = total;
}

/* The Hermite cubic of interval k: its integral from t_k to time, value
 * and slope at time (the harness's HermiteHistory, term for term). */
static double partial(const Window *w, uint64_t k, double time)
{
    double t0 = AT(w, t, k), h = AT(w, t, k + 1) - t0, x = (time - t0) / h;
    double x2 = x * x, x3 = x2 * x, x4 = x3 * x;
    return h * (AT(w, v, k) * (0.5 * x4 - x3 + x)
                + h * AT(w, s, k) * (0.25 * x4 - 2.0 * x3 / 3.0 + 0.5 * x2)
                + AT(w, v, k + 1) * (x3 - 0.5 * x4) + h * AT(w, s, k + 1) * (0.25 * x4 - x3 / 3.0));
}

static double value_on(const Window *w, uint64_t k, double time)
{
    double t0 = AT(w, t, k), h = AT(w, t, k + 1) - t0, x = (time - t0) / h, x2 = x * x,
           x3 = x2 * x;
    return AT(w, v, k) * (2.0 * x3 - 3.0 * x2 + 1.0) + h * AT(w, s, k) * (x3 - 2.0 * x2 + x)
           + AT(w, v, k + 1) * (3.0 * x2 - 2.0 * x3) + h * AT(w, s, k + 1) * (x3 - x2);
}

static double slope_on(const Window *w, uint64_t k, double time)
{
    double t0 = AT(w, t, k), h = AT(w, t, k + 1) - t0, x = (time - t0) / h, x2 = x * x;
    return (AT(w, v, k) - AT(w, v, k + 1)) * (6.0 * x2 - 6.0 * x) / h
           + AT(w, s, k) * (3.0 * x2 - 4.0 * x + 1.0) + AT(w, s, k + 1) * (3.0 * x2 - 2.0 * x);
}

/* A Neumaier sum of the interval integrals [first, last]. */
static void reanchor(const Window *w, WindowCursor *c, uint64_t last)
{
    WindowCursor fresh;
    uint64_t k;
    fresh.first = c->first;
    fresh.sum = 0.0;
    fresh.compensation = 0.0;
    fresh.since_anchor = 0;
    for (k = c->first; k <= last && k + 1 > k; ++k) add(&fresh, AT(w, w, k));
    *c = fresh;
}

typedef struct {
    double integral;   /* int_{t-T}^{t} theta ds */
    double v_start;    /* theta(t - T) */
    double s_start;    /* omega(t - T) */
} WindowValue;

/* Writes (t, theta, omega) as sample n, brings cursor c to the window
 * ending at t and returns the window's integral and its start values. */
static WindowValue advance(Window *w, WindowCursor *c, double period, double t, double theta,
                           double omega)
{
    WindowValue out;
    uint64_t n = w->n, ka;
    double t0 = n == 0 ? t : w->t0, v0 = n == 0 ? theta : w->v0, start = t - period;
    AT(w, t, n) = t;
    AT(w, v, n) = theta;
    AT(w, s, n) = omega;
    if (n > 0) {
        double h = t - AT(w, t, n - 1);
        AT(w, w, n - 1) = h * (0.5 * (AT(w, v, n - 1) + theta) + h * (AT(w, s, n - 1) - omega) / 12.0);
        add(c, AT(w, w, n - 1));
        c->since_anchor++;
    }
    if (start < t0) {
        out.integral = v0 * (t0 - start) + (c->sum + c->compensation);
        out.v_start = v0;
        out.s_start = 0.0;
        return out;
    }
    /* n >= 1 here (start < t = t0 when n = 0).  Interval first - 1 holds start. */
    while (c->first + 1 <= n && AT(w, t, c->first) <= start) {
        add(c, -AT(w, w, c->first));
        c->first++;
    }
    if (c->since_anchor >= CONTROLLER_REANCHOR_INTERVAL) reanchor(w, c, n - 1);
    ka = c->first - 1;
    out.integral = (AT(w, w, ka) - partial(w, ka, start)) + (c->sum + c->compensation);
    out.v_start = value_on(w, ka, start);
    out.s_start = slope_on(w, ka, start);
    return out;
}

/* Commits (t, v, s) as the latest sample of w. */
static void window_push(Window *w, double period, double t, double v, double s)
{
    (void)advance(w, &w->cursor, period, t, v, s);
    if (w->n == 0) {
        w->t0 = t;
        w->v0 = v;
    }
    w->n++;
    /* Keep sample first - 1 (the interval holding the window's start). */
    if (w->cursor.first >= 1 && w->cursor.first - 1 > w->base) w->base = w->cursor.first - 1;
}

/* The slopes (4)-(5) of x and y: the centre of mass's velocity. */
static double x_slope(const ControllerParameters *p, double theta, double omega, double u)
{
    return u * cos(theta) - omega * p->wheel_offset * sin(theta);
}

static double y_slope(const ControllerParameters *p, double theta, double omega, double u)
{
    return u * sin(theta) + omega * p->wheel_offset * cos(theta);
}

void controller_commit(Window *w, SpeedLoop *speed, WaypointState *waypoints,
                       const ControllerParameters *p, double t, double theta, double omega,
                       double x, double y, double u, const ControllerOutputs *out)
{
    const double period = controller_period(p);
    *speed = speed_loop_after(speed, p, t, x, y);
    window_push(w, period, t, theta, omega);
    /* x and y have windows for every law: x_mean and y_mean are always outputs */
    window_push(&waypoints->x, period, t, x, x_slope(p, theta, omega, u));
    window_push(&waypoints->y, period, t, y, y_slope(p, theta, omega, u));
    if (p->waypoint_count > 0) {
        waypoints->reached = out->waypoints_reached;
        if (out->waypoints_reached < p->waypoint_count) {
            waypoints->reference = out->theta_reference;
            waypoints->has_reference = 1;
        }
    }
}

void waypoint_state_init(WaypointState *s)
{
    memset(s, 0, sizeof *s);
    window_init(&s->x);
    window_init(&s->y);
}

void waypoint_state_free(WaypointState *s, ControllerRelease release)
{
    window_free(&s->x, release);
    window_free(&s->y, release);
    waypoint_state_init(s);
}

int waypoint_state_reserve(WaypointState *s, const ControllerParameters *p,
                           ControllerAllocate allocate, ControllerRelease release)
{
    (void)p; /* every law keeps the windows of x and y (x_mean, y_mean) */
    if (window_reserve(&s->x, allocate, release) != 0) return -1;
    return window_reserve(&s->y, allocate, release);
}

/* ------------------------------------------------------------- the grid */

static void consider(double *next, double candidate, double after)
{
    if (candidate > after && candidate < *next) *next = candidate;
}

double controller_coming_step(const ControllerParameters *p, double t, double stop_time)
{
    double h = p->communication_step, period = controller_period(p), next, merge, k;
    double breakpoints[2 * CONTROLLER_SCHEDULE_MAX + 3];
    int i, j, n_breakpoints = 0;
    if (!(h > 0.0)) return 0.0;
    merge = GRID_MERGE_FRACTION * h;
    /* The reference's kinks, as the harness inserts them (harness/scenarios/run.py): law 1
     * each step after the first and one window later (the turn's turn_time with
     * schedule_count 0), law 2 each step alone, law 0 and waypoints none. */
    if (p->waypoint_count > 0 || p->law == LAW_NONE) {
        /* the bearing has no kinks known in advance */
    } else if (p->schedule_count == 0) {
        breakpoints[n_breakpoints++] = p->turn_time;
        if (p->law == LAW_INTEGRAL) breakpoints[n_breakpoints++] = p->turn_time + period;
    } else {
        for (i = 1; i < p->schedule_count; ++i) {
            breakpoints[n_breakpoints++] = p->schedule_time[i];
            if (p->law == LAW_INTEGRAL)
                breakpoints[n_breakpoints++] = p->schedule_time[i] + period;
        }
    }
    /* The speed loop's boundaries k T (k >= 1) near t. */
    if (p->speed_gain > 0.0) {
        double k0 = floor(t / period);
        for (i = 0; i < 3 && isfinite(k0) && k0 < 9007199254740992.0; ++i)
            if (k0 + i >= 1.0) breakpoints[n_breakpoints++] = (k0 + i) * period;
    }
    for (i = 1; i < n_breakpoints; ++i) /* insertion sort, at most 35 */
        for (j = i; j > 0 && breakpoints[j] < breakpoints[j - 1]; --j) {
            double swap = breakpoints[j];
            breakpoints[j] = breakpoints[j - 1];
            breakpoints[j - 1] = swap;
        }
    /* The first multiple beyond t (a multiple within merge of t is t's own);
     * none representable (t / h beyond 2^53, or not finite): no step known. */
    k = floor(t / h);
    if (!isfinite(k) || fabs(k) > 9007199254740992.0) return 0.0;
    next = k * h;
    for (i = 0; i < 3 && !(next > t + merge); ++i) {
        k += 1.0;
        next = k * h;
    }
    if (!(next > t + merge) || !isfinite(next)) return 0.0;
    for (i = 0; i < n_breakpoints; ++i) {
        double b = breakpoints[i];
        if (!(b > 0.0) || (stop_time >= 0.0 && !(b < stop_time))) continue;
        if (fabs(b - next) <= merge)
            next = b;
        else
            consider(&next, b, t + merge);
    }
    if (stop_time >= 0.0) {
        if (!(t < stop_time)) return 0.0;
        if (next > stop_time || stop_time - next <= GRID_MERGE_TOLERANCE * (stop_time > 1.0 ? stop_time : 1.0))
            next = stop_time;
    }
    return next - t;
}

/* ------------------------------------------------------------- the noise */

uint64_t controller_splitmix64(uint64_t seed, uint64_t k)
{
    uint64_t z = seed + (k + 1u) * UINT64_C(0x9E3779B97F4A7C15);
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

double controller_normal(uint64_t seed, uint64_t k)
{
    /* u1 in (0, 1] (its logarithm is finite), u2 in [0, 1), 53 bits each. */
    const double unit = 1.0 / 9007199254740992.0; /* 2^-53 */
    double u1 = (double)((controller_splitmix64(seed, 2u * k) >> 11) + 1u) * unit;
    double u2 = (double)(controller_splitmix64(seed, 2u * k + 1u) >> 11) * unit;
    return sqrt(-2.0 * log(u1)) * cos(2.0 * PI * u2);
}

/* ------------------------------------------------------------- the speed loop */

void speed_loop_init(SpeedLoop *s) { memset(s, 0, sizeof *s); }

SpeedLoop speed_loop_after(const SpeedLoop *s, const ControllerParameters *p, double t, double x,
                           double y)
{
    const double tolerance = CONTROLLER_SPEED_BOUNDARY_TOLERANCE, period = controller_period(p);
    SpeedLoop next = *s;
    int i;
    if (!next.started) {
        next.started = 1;
        next.amplitude = p->forcing_amplitude;
        next.next_boundary = period;
        next.t0 = next.x0 = next.y0 = 0.0;
    }
    if (!(p->speed_gain > 0.0) || !(t >= next.next_boundary * (1.0 - tolerance))) return next;
    {
        double measured = hypot(x - next.x0, y - next.y0) / (t - next.t0);
        if (t >= p->speed_start * (1.0 - tolerance)) {
            double sign = p->forcing_amplitude < 0.0 ? -1.0 : 1.0;
            double magnitude = fabs(next.amplitude) + p->speed_gain * (p->target_vnet - measured);
            next.amplitude = sign * (magnitude > 0.0 ? magnitude : 0.0);
        }
    }
    next.t0 = t;
    next.x0 = x;
    next.y0 = y;
    /* The harness's sum of periods; far beyond it (a jump of many periods, or a period below
     * the spacing of doubles at t) the first multiple after t. */
    for (i = 0; i < 64 && next.next_boundary <= t * (1.0 + tolerance); ++i)
        next.next_boundary += period;
    if (next.next_boundary <= t * (1.0 + tolerance))
        next.next_boundary = (floor(t * (1.0 + tolerance) / period) + 1.0) * period;
    if (!(next.next_boundary > t)) next.next_boundary = HUGE_VAL; /* no later multiple: none */
    return next;
}

/* ------------------------------------------------------------- the law */

/* The number of the first n schedule times <= t (right: bisect_right) or < t (left). */
static int times_before(const ControllerParameters *p, double t, int right)
{
    int i = 0;
    while (i < p->schedule_count && (right ? p->schedule_time[i] <= t : p->schedule_time[i] < t)) ++i;
    return i;
}

/* theta_r(t): the turn (schedule_count 0), else the schedule's step in force (theta_0 before
 * t_0; right-continuous), harness/control/schedule.py's ReferenceSchedule.value. */
static double reference(const ControllerParameters *p, double t)
{
    int i;
    if (p->schedule_count == 0) return t >= p->turn_time ? p->heading_after : p->heading_before;
    i = times_before(p, t, 1) - 1;
    return p->schedule_heading[i > 0 ? i : 0];
}

/* int_{t_0}^{t_j} theta_r, the Neumaier-compensated sum of the whole steps before t_j. */
static double schedule_cumulative(const ControllerParameters *p, int j)
{
    double running = 0.0, compensation = 0.0;
    int i;
    for (i = 1; i <= j; ++i) {
        double piece = p->schedule_heading[i - 1] * (p->schedule_time[i] - p->schedule_time[i - 1]);
        double total = running + piece;
        if (fabs(running) >= fabs(piece))
            compensation += (running - total) + piece;
        else
            compensation += (piece - total) + running;
        running = total;
    }
    return running + compensation;
}

/* int_a^b theta_r dt, ReferenceSchedule.integral's arithmetic term for term. */
static double reference_integral(const ControllerParameters *p, double a, double b)
{
    const double *times = p->schedule_time, *values = p->schedule_heading;
    double length = b - a, total;
    int ia, ib;
    if (p->schedule_count == 0) {
        double from = a > p->turn_time ? a : p->turn_time, tail = b - from;
        return p->heading_before * (b - a) +
               (p->heading_after - p->heading_before) * (tail > 0.0 ? tail : 0.0);
    }
    ia = times_before(p, a, 1) - 1;
    if (ia < 0) ia = 0;
    ib = times_before(p, b, 0) - 1;
    if (ib < ia) ib = ia;
    total = values[0] * length;
    if (ia >= 1) total += (values[ia] - values[0]) * length;
    if (ib == ia + 1)
        total += (values[ib] - values[ia]) * (b - times[ib]);
    else if (ib > ia + 1)
        total += (schedule_cumulative(p, ib) - schedule_cumulative(p, ia + 1)) -
                 values[ia] * (times[ib] - times[ia + 1]) + (values[ib] - values[ia]) * (b - times[ib]);
    return total;
}

/* theta_r, its rate and the waypoints reached at a sample whose period means are theta_bar
 * (theta_mean), x_bar, y_bar and the rates x_rate, y_rate (see controller_core.h). */
static void waypoint_law(const WaypointState *s, const ControllerParameters *p, double theta_mean,
                         double x_bar, double y_bar, double x_rate, double y_rate,
                         int *reached, double *theta_r, double *theta_r_rate)
{
    const double two_pi = 2.0 * PI;
    int k = s->reached;
    while (k < p->waypoint_count && k >= 0 &&
           hypot(x_bar - p->waypoint_x[k], y_bar - p->waypoint_y[k]) < p->acceptance_radius)
        ++k;
    *reached = k;
    *theta_r_rate = 0.0;
    if (k >= p->waypoint_count || k < 0) {
        *theta_r = s->has_reference ? s->reference : theta_mean;
        return;
    }
    {
        const double dx = p->waypoint_x[k] - x_bar, dy = p->waypoint_y[k] - y_bar;
        const double angle = atan2(dy, dx);
        /* the branch nearest theta_bar: round half to even, as Python's round */
        *theta_r = angle + two_pi * nearbyint((theta_mean - angle) / two_pi);
        /* d/dt atan2(dy, dx) with d(dx)/dt = -x_bar', d(dy)/dt = -y_bar' */
        *theta_r_rate = (dx * -y_rate - dy * -x_rate) / (dx * dx + dy * dy);
    }
}

void controller_evaluate(Window *w, const SpeedLoop *speed, WaypointState *waypoints,
                         const ControllerParameters *p, double t, double theta, double omega,
                         double x, double y, double u, double stop_time, ControllerOutputs *out)
{
    const SpeedLoop loop = speed_loop_after(speed, p, t, x, y);
    WindowCursor scratch = w->cursor;
    double period = controller_period(p), start = t - period;
    WindowValue window = advance(w, &scratch, period, t, theta, omega);
    double h = controller_coming_step(p, t, stop_time), middle = 0.5 * h;
    double ti = 0.0, ti_rate = 0.0, ti_accel = 0.0, f0, ff_rate, ff_accel;
    double a = loop.amplitude, omega_f = p->forcing_frequency, phase = p->forcing_phase;

    WindowCursor sx = waypoints->x.cursor, sy = waypoints->y.cursor;
    WindowValue wx = advance(&waypoints->x, &sx, period, t, x, x_slope(p, theta, omega, u));
    WindowValue wy = advance(&waypoints->y, &sy, period, t, y, y_slope(p, theta, omega, u));

    out->theta_mean = window.integral / period;
    out->theta_reference = reference(p, t + middle);
    out->x_mean = wx.integral / period;
    out->y_mean = wy.integral / period;
    out->waypoints_reached = 0;
    if (p->law == LAW_INTEGRAL) {
        double error = window.integral - reference_integral(p, start, t);
        ti = -p->ki * error;
        ti_rate = -p->ki * ((theta - reference(p, t + middle))
                            - (window.v_start - reference(p, start + middle)));
        ti_accel = -p->ki * (omega - window.s_start);
    } else if (p->law == LAW_PD && p->waypoint_count > 0) {
        double omega_bar = (theta - window.v_start) / period;
        double omega_bar_rate = (omega - window.s_start) / period, theta_r_rate;
        waypoint_law(waypoints, p, out->theta_mean, out->x_mean, out->y_mean,
                     (x - wx.v_start) / period, (y - wy.v_start) / period,
                     &out->waypoints_reached, &out->theta_reference, &theta_r_rate);
        if (out->waypoints_reached < p->waypoint_count) {
            ti = -p->kp * (out->theta_mean - out->theta_reference) - p->kd * omega_bar;
            ti_rate = -p->kp * (omega_bar - theta_r_rate) - p->kd * omega_bar_rate;
            ti_accel = -p->kp * omega_bar_rate;
        }
    } else if (p->law == LAW_PD) {
        double omega_bar = (theta - window.v_start) / period;
        double omega_bar_rate = (omega - window.s_start) / period;
        ti = -p->kp * (out->theta_mean - out->theta_reference) - p->kd * omega_bar;
        ti_rate = -p->kp * omega_bar - p->kd * omega_bar_rate;
        ti_accel = -p->kp * omega_bar_rate;
    }
    if (ti > p->torque_limit || ti < -p->torque_limit) {
        ti = ti > 0.0 ? p->torque_limit : -p->torque_limit;
        ti_rate = 0.0;
        ti_accel = 0.0;
    }
    f0 = a * sin(omega_f * t + phase);
    if (h > 0.0) {
        double f1 = a * sin(omega_f * (t + 0.5 * h) + phase), f2 = a * sin(omega_f * (t + h) + phase);
        ff_rate = (-3.0 * f0 + 4.0 * f1 - f2) / h;
        ff_accel = 4.0 * (f0 - 2.0 * f1 + f2) / (h * h);
    } else {
        ff_rate = a * omega_f * cos(omega_f * t + phase);
        ff_accel = -omega_f * omega_f * f0;
    }
    out->heading_torque = ti;
    out->feedforward_torque = f0;
    out->amplitude = a;
    /* Draw w->n: the sample this evaluation is of (0 at the start time), held over its step. */
    out->noise_torque = p->torque_noise * controller_normal((uint64_t)p->seed, w->n);
    out->tau = f0 + ti + out->noise_torque;
    out->tau_rate = ff_rate + ti_rate;
    out->tau_accel = ff_accel + ti_accel;
}
