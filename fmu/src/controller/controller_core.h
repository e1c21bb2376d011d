/*
 * The sleigh controller's law, physics-free and without FMI types: the
 * paper's feedforward A sin(Omega t + phase) plus a heading law on the
 * trailing window of one forcing period T = 2 pi / Omega (Fedonyuk and
 * Tallapragada, Section 6, (25)-(26)), the same algorithm as the harness's
 * harness/control/integral.py and feedforward.py:
 *
 *   law 0: T_I = 0;
 *   law 1: T_I = -K_I e_theta,  e_theta = int_{t-T}^{t} (theta - theta_r) ds  (25)-(26);
 *   law 2: T_I = -kp (theta_bar - theta_r) - kd omega_bar,
 *          theta_bar = e/T of theta, omega_bar = (theta(t) - theta(t-T))/T; with
 *          waypoint_count > 0 theta_r is the next waypoint's bearing (WaypointState below);
 *   every law clipped to +-torque_limit (rate and acceleration 0 while clipped);
 *   tau = A sin(Omega t + phase) + T_I + torque_noise z_k, z_k the k-th standard normal
 *   draw of seed at communication point k, held over the step (derivatives 0).
 *
 * The window integral is exact for the sampled signal: between samples
 * theta is the cubic Hermite interpolant of (theta, omega = dtheta/dt);
 * whole intervals are kept as a running Neumaier-compensated sum,
 * re-anchored from the stored interval integrals every
 * CONTROLLER_REANCHOR_INTERVAL samples; the interval holding t - T adds its
 * exact partial integral.  O(1) per sample; samples older than the window
 * are dropped (a ring buffer that grows by doubling through the host's
 * allocator).
 *
 * Output derivatives (for a plant that takes input derivatives): those of
 * the quadratic through the feedforward at t, t + h/2, t + h and the exact
 * ones of T_I from the samples, h being the coming communication step.  The
 * FMU cannot know h before the step, so it assumes the grid of the
 * harness (harness/simulation/grid.py, harness/control/core.py core_breakpoints):
 * multiples of communication_step with inserted (one within 1e-3 h of a multiple
 * replaces it) the reference's steps after the first (turn_time with schedule_count 0)
 * and, for law 1, each one period T later (law 0 and waypoints: none), and the speed
 * loop's k T (speed_gain > 0); the last step ending at the stop time.
 * communication_step = 0: the exact Taylor derivatives of the feedforward.
 */
#ifndef CONTROLLER_CORE_H
#define CONTROLLER_CORE_H

#include <stddef.h>
#include <stdint.h>

#include "controller_parameters.h"

#define CONTROLLER_REANCHOR_INTERVAL 256u
/* The smallest forcing frequency accepted, rad/s (a window 2 pi / Omega of 73 days): the
 * declared min of forcing_frequency in both XMLs.  Smaller values would let the window, and
 * the heading times the window, overflow for headings of ordinary size. */
#define CONTROLLER_MIN_FORCING_FREQUENCY 1e-6

typedef enum { LAW_NONE = 0, LAW_INTEGRAL = 1, LAW_PD = 2 } ControllerLaw;

/* The fields of the parameter table (controller_parameters.h), in its order. */
#define CONTROLLER_PARAMETER_FIELD(arg, enum_, vr, name, field, kind, start, type, unit, min, \
                                   max, rule, description)                                  \
    CONTROLLER_CTYPE_##kind field;
#define CONTROLLER_ARRAY_FIELD(arg, enum_, vr, first, size, count, name, field, start, type, \
                               unit, rule, description)                                   \
    double field[size];
typedef struct {
    CONTROLLER_PARAMETERS(CONTROLLER_PARAMETER_FIELD, ~)
    CONTROLLER_ARRAYS(CONTROLLER_ARRAY_FIELD, ~)
} ControllerParameters;
#undef CONTROLLER_PARAMETER_FIELD
#undef CONTROLLER_ARRAY_FIELD

/* The running sum's position in the sample stream. */
typedef struct {
    uint64_t first;         /* first interval in the running sum */
    double sum, compensation;
    uint64_t since_anchor;  /* intervals added since the last re-anchoring */
} WindowCursor;

typedef struct {
    double *t, *v, *s, *w;  /* ring buffers: time, value, slope, integral of interval [i, i+1] */
    uint64_t capacity;      /* a power of two (0: nothing allocated) */
    uint64_t base;          /* absolute index of the oldest stored sample */
    uint64_t n;             /* samples committed */
    double t0, v0;          /* the first sample (held before it: a sleigh at rest) */
    WindowCursor cursor;
} Window;

/* The speed loop (docs/scenarios.md [forcing] speed_gain; harness/control/speed.py):
 * A_{k+1} = sign(A_0) max(0, |A_k| + speed_gain (target_vnet - v_k)) at the communication
 * point at t = (k + 1) T (within a relative 1e-9), v_k = |(x, y)(t) - (x, y)(t_k)| / (t - t_k)
 * the net speed since the last boundary t_k ((0, 0) at t = 0: rest at the origin); a
 * boundary before speed_start only measures.  speed_gain = 0: A = forcing_amplitude. */
#define CONTROLLER_SPEED_BOUNDARY_TOLERANCE 1e-9
typedef struct {
    int started;            /* 0 until the first sample is committed */
    double amplitude;       /* A in force */
    double next_boundary;   /* the next kT [s] */
    double t0, x0, y0;      /* the sample at the last boundary */
} SpeedLoop;

/* Waypoint following (docs/scenarios.md [heading] waypoints; law 2 with waypoint_count > 0):
 * with the period means x_bar, y_bar, theta_bar (windows of x and y like theta's, their slopes
 * (4)-(5): x' = u cos theta - omega b sin theta, y' = u sin theta + omega b cos theta), at each
 * communication point every waypoint with |(x_bar, y_bar) - waypoint| < acceptance_radius is
 * reached in turn; the next one's bearing atan2(y_w - y_bar, x_w - x_bar), unwrapped to the
 * branch nearest theta_bar (the nearest multiple of 2 pi rounded half to even), is theta_r of
 * the PD law, with its rate d theta_r/dt from x_bar' = (x(t) - x(t - T))/T, y_bar' likewise.
 * After the last, T_I = 0 and theta_r keeps its last value (theta_bar if there never was one). */
typedef struct {
    Window x, y;            /* the windows of x and y (every law: x_mean, y_mean) */
    int reached;            /* waypoints reached so far, 0 .. waypoint_count */
    int has_reference;      /* 1 once a bearing was computed */
    double reference;       /* the last bearing theta_r [rad] */
} WaypointState;

typedef struct {
    double tau, tau_rate, tau_accel;
    double heading_torque, theta_mean, theta_reference;
    double feedforward_torque;
    double noise_torque;
    double amplitude;       /* the feedforward amplitude A in force */
    double x_mean, y_mean;  /* the period means of x and y (every law) */
    int waypoints_reached;
} ControllerOutputs;

typedef void *(*ControllerAllocate)(size_t n, size_t size);
typedef void (*ControllerRelease)(void *p);

/* The default parameters (the paper's turn, amplitude 0: set it). */
void controller_default_parameters(ControllerParameters *p);
/* NULL if p is valid, else a message naming the first bad parameter. */
const char *controller_check_parameters(const ControllerParameters *p);
/* The same without the reference schedule's checks (each of its first schedule_count
 * elements, the times increasing): what a setter checks, the schedule being set piece by
 * piece; fmi*ExitInitializationMode and deserialisation check everything. */
const char *controller_check_scalars(const ControllerParameters *p);

/* The window T = 2 pi / Omega [s]. */
double controller_period(const ControllerParameters *p);

void window_init(Window *w);
void window_free(Window *w, ControllerRelease release);
/* Room for the samples up to absolute index n (the provisional one): 0, or
 * -1 if the allocation failed (nothing changed).  Stored samples move to
 * the new arrays; a window without arrays (capacity 0) gets empty ones. */
int window_reserve(Window *w, ControllerAllocate allocate, ControllerRelease release);

/* The outputs at time t for the samples committed so far plus (t, theta,
 * omega) as the latest (t after the last committed time); stop_time < 0:
 * none.  Changes nothing but the scratch slot of the sample (reserve
 * first). */
void controller_evaluate(Window *w, const SpeedLoop *speed, WaypointState *waypoints,
                         const ControllerParameters *p, double t, double theta, double omega,
                         double x, double y, double u, double stop_time, ControllerOutputs *out);
/* Commits (t, theta, omega, x, y, u) as the latest sample (reserve first); out: what
 * controller_evaluate gave for it (the waypoints reached and theta_r are kept). */
void controller_commit(Window *w, SpeedLoop *speed, WaypointState *waypoints,
                       const ControllerParameters *p, double t, double theta, double omega,
                       double x, double y, double u, const ControllerOutputs *out);

/* The waypoint state before the first sample, and its windows' release. */
void waypoint_state_init(WaypointState *s);
void waypoint_state_free(WaypointState *s, ControllerRelease release);
/* Room for the coming sample in the windows of x and y (nothing without waypoints): 0 or -1. */
int waypoint_state_reserve(WaypointState *s, const ControllerParameters *p,
                           ControllerAllocate allocate, ControllerRelease release);

/* The speed loop before the first sample. */
void speed_loop_init(SpeedLoop *s);
/* The speed loop after the sample (t, x, y). */
SpeedLoop speed_loop_after(const SpeedLoop *s, const ControllerParameters *p, double t, double x,
                           double y);

/* The coming communication step at t as the output derivatives assume it
 * (see above); 0 when communication_step is 0 or t is at the stop time. */
double controller_coming_step(const ControllerParameters *p, double t, double stop_time);

/* The torque noise (docs/scenarios.md, [disturbance]): output k of the splitmix64 stream
 * of seed (Steele, Lea and Flood 2014: state seed + (k + 1) 0x9E3779B97F4A7C15, then its
 * mixing function), and draw k of the standard normal, Box-Muller on outputs 2k and 2k + 1:
 * u1 = ((s_2k >> 11) + 1) 2^-53, u2 = (s_2k+1 >> 11) 2^-53, z = sqrt(-2 ln u1) cos(2 pi u2).
 * Draw k is held over the step from communication point k (0: the start time). */
uint64_t controller_splitmix64(uint64_t seed, uint64_t k);
double controller_normal(uint64_t seed, uint64_t k);

/* Samples stored (base .. n - 1). */
uint64_t window_stored(const Window *w);

#endif
