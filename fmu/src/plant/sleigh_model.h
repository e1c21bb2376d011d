/*
 * Physics of the dissipative Chaplygin sleigh with a balanced rotor
 * (Fedonyuk & Tallapragada, equations (1)-(8)).  Plain C99, no FMI types,
 * no global state: everything is passed in.
 *
 * Reduced dynamics and reconstruction, with alpha = I + I_r + m*b^2 and
 * tau_total = tau + forcing_amplitude*sin(forcing_frequency*t + forcing_phase):
 *   du/dt       = b*omega^2 - (c/m)*u
 *   domega/dt   = (-m*b*u*omega + tau_total) / alpha
 *   dtheta/dt   = omega
 *   dx/dt       = u*cos(theta) - omega*b*sin(theta)
 *   dy/dt       = u*sin(theta) + omega*b*cos(theta)
 *   dphi/dt     = phi_dot
 *   dphi_dot/dt = -tau_total / I_r
 * (phi, phi_dot: rotor angle and rate relative to the body; -I_r*phi_ddot is
 *  the torque the rotor puts on the sleigh.)
 */
#ifndef SLEIGH_MODEL_H
#define SLEIGH_MODEL_H

#include "sleigh_parameters.h"

enum {
    SLEIGH_U = 0,       /* contact-point speed along the body axis, m/s */
    SLEIGH_OMEGA,       /* yaw rate, rad/s */
    SLEIGH_THETA,       /* heading, rad */
    SLEIGH_X,           /* centre-of-mass position, m */
    SLEIGH_Y,           /* centre-of-mass position, m */
    SLEIGH_PHI,         /* rotor angle relative to the body, rad */
    SLEIGH_PHI_DOT,     /* rotor rate relative to the body, rad/s */
    SLEIGH_N_STATES
};

/* The parameters, SI units; the fields, their order and their defaults come
 * from the parameter table (sleigh_parameters.h). */
#define SLEIGH_PARAMETER_FIELD(arg, vr, name, field, start, type, unit, min, max, causality, \
                               variability, rule, description)                             \
    double field;
typedef struct {
    SLEIGH_PARAMETERS(SLEIGH_PARAMETER_FIELD, ~)
} SleighParameters;

/* The table's starts: the paper's values (m = 1, b = 1, c = 0.5, I + I_r = 1.5),
 * no forcing. */
void sleigh_default_parameters(SleighParameters *p);

/* NULL when valid, else a static message naming the first bad parameter
 * (in table order) and its rule. */
const char *sleigh_validate_parameters(const SleighParameters *p);

/* alpha = I + I_r + m b^2, kg m^2 */
double sleigh_alpha(const SleighParameters *p);

/* tau + built-in forcing at time t, N m */
double sleigh_total_torque(const SleighParameters *p, double time, double tau);

/* d(tau_total)/dt of the built-in forcing part only, N m/s */
double sleigh_forcing_rate(const SleighParameters *p, double time);

void sleigh_derivatives(const SleighParameters *p, double time,
                        const double state[SLEIGH_N_STATES], double tau,
                        double deriv[SLEIGH_N_STATES]);

/* The variational equations of the reduced system (u, omega), (6)-(7):
 *   d/dt Phi = J(u, omega) Phi,  J = [[-c/m, 2 b omega], [-m b omega / alpha, -m b u / alpha]],
 * Phi = d(u, omega)(t) / d(u, omega)(t_0) row-major (Phi[0] = du/du0, Phi[1] = du/domega0,
 * Phi[2] = domega/du0, Phi[3] = domega/domega0), Phi(t_0) the identity.  (u, omega) do not
 * depend on the other states, and the torque not on the state, so Phi over a forcing period
 * is the monodromy matrix of the period map of (u, omega). */
enum { SLEIGH_N_SENSITIVITIES = 4 };

void sleigh_variational_derivatives(const SleighParameters *p,
                                    const double state[SLEIGH_N_STATES],
                                    const double phi[SLEIGH_N_SENSITIVITIES],
                                    double dphi[SLEIGH_N_SENSITIVITIES]);

/* Paper (1): 0.5 m (u^2 + b^2 w^2) + 0.5 I w^2 + 0.5 I_r (w + phi_dot)^2, J */
double sleigh_kinetic_energy(const SleighParameters *p,
                             const double state[SLEIGH_N_STATES]);

/* Lateral knife-edge force, the multiplier of (3): m (u w + b dw/dt), N */
double sleigh_constraint_force(const SleighParameters *p, double time,
                               const double state[SLEIGH_N_STATES], double tau);

/* Analytic Jacobian of the derivatives: jac[i][j] = d deriv_i / d state_j,
 * dtau[i] = d deriv_i / d tau. */
void sleigh_jacobian(const SleighParameters *p, double time,
                     const double state[SLEIGH_N_STATES], double tau,
                     double jac[SLEIGH_N_STATES][SLEIGH_N_STATES],
                     double dtau[SLEIGH_N_STATES]);

/* Gradients of the two derived outputs with respect to the states and tau. */
void sleigh_kinetic_energy_gradient(const SleighParameters *p,
                                    const double state[SLEIGH_N_STATES],
                                    double grad[SLEIGH_N_STATES]);
void sleigh_constraint_force_gradient(const SleighParameters *p,
                                      const double state[SLEIGH_N_STATES],
                                      double grad[SLEIGH_N_STATES],
                                      double *dtau);

#endif
