/* Physics of the Chaplygin sleigh; see sleigh_model.h for the equations. */
#include "sleigh_model.h"

#include "sleigh_math.h"

#include <math.h>
#include <stddef.h>

void sleigh_default_parameters(SleighParameters *p)
{
#define SET_DEFAULT(arg, vr, name, field, start, type, unit, min, max, causality, variability, \
                    rule, description)                                                        \
    p->field = start;
    SLEIGH_PARAMETERS(SET_DEFAULT, ~)
#undef SET_DEFAULT
}

enum { RULE_POSITIVE, RULE_NONNEGATIVE, RULE_FINITE, RULE_SWITCH };

static int rule_holds(int rule, double v)
{
    if (!isfinite(v)) return 0;
    if (rule == RULE_POSITIVE) return v > 0.0;
    if (rule == RULE_NONNEGATIVE) return v >= 0.0;
    if (rule == RULE_SWITCH) return v == 0.0 || v == 1.0;
    return 1;
}

const char *sleigh_validate_parameters(const SleighParameters *p)
{
#define CHECK_RULE(arg, vr, name, field, start, type, unit, min, max, causality, variability, \
                   rule, description)                                                        \
    if (!rule_holds(RULE_##rule, p->field)) return name " must be " SLEIGH_RULE_TEXT_##rule;
    SLEIGH_PARAMETERS(CHECK_RULE, ~)
#undef CHECK_RULE
    return NULL;
}

double sleigh_alpha(const SleighParameters *p)
{
    return p->inertia + p->rotor_inertia + p->mass * p->wheel_offset * p->wheel_offset;
}

double sleigh_total_torque(const SleighParameters *p, double time, double tau)
{
    if (p->forcing_amplitude == 0.0) return tau;
    return tau + p->forcing_amplitude * sleigh_sin(p->forcing_frequency * time + p->forcing_phase);
}

double sleigh_forcing_rate(const SleighParameters *p, double time)
{
    if (p->forcing_amplitude == 0.0) return 0.0;
    return p->forcing_amplitude * p->forcing_frequency *
           sleigh_cos(p->forcing_frequency * time + p->forcing_phase);
}

void sleigh_derivatives(const SleighParameters *p, double time,
                        const double s[SLEIGH_N_STATES], double tau,
                        double d[SLEIGH_N_STATES])
{
    const double m = p->mass, b = p->wheel_offset;
    const double u = s[SLEIGH_U], w = s[SLEIGH_OMEGA], th = s[SLEIGH_THETA];
    const double torque = sleigh_total_torque(p, time, tau);
    double ct, st;
    sleigh_sincos(th, &st, &ct);
    d[SLEIGH_U] = b * w * w - (p->damping / m) * u;
    d[SLEIGH_OMEGA] = (-m * b * u * w + torque) / sleigh_alpha(p);
    d[SLEIGH_THETA] = w;
    d[SLEIGH_X] = u * ct - w * b * st;
    d[SLEIGH_Y] = u * st + w * b * ct;
    d[SLEIGH_PHI] = s[SLEIGH_PHI_DOT];
    d[SLEIGH_PHI_DOT] = -torque / p->rotor_inertia;
}

void sleigh_variational_derivatives(const SleighParameters *p,
                                    const double s[SLEIGH_N_STATES],
                                    const double phi[SLEIGH_N_SENSITIVITIES],
                                    double dphi[SLEIGH_N_SENSITIVITIES])
{
    const double m = p->mass, b = p->wheel_offset, alpha = sleigh_alpha(p);
    const double u = s[SLEIGH_U], w = s[SLEIGH_OMEGA];
    const double j00 = -p->damping / m, j01 = 2.0 * b * w;
    const double j10 = -m * b * w / alpha, j11 = -m * b * u / alpha;
    int k;
    for (k = 0; k < 2; ++k) { /* column k: the derivatives with respect to u0 (k = 0), omega0 */
        const double du = phi[k], dw = phi[2 + k];
        dphi[k] = j00 * du + j01 * dw;
        dphi[2 + k] = j10 * du + j11 * dw;
    }
}

double sleigh_kinetic_energy(const SleighParameters *p, const double s[SLEIGH_N_STATES])
{
    const double m = p->mass, b = p->wheel_offset;
    const double u = s[SLEIGH_U], w = s[SLEIGH_OMEGA];
    const double rotor = w + s[SLEIGH_PHI_DOT];
    return 0.5 * m * (u * u + b * b * w * w) + 0.5 * p->inertia * w * w +
           0.5 * p->rotor_inertia * rotor * rotor;
}

double sleigh_constraint_force(const SleighParameters *p, double time,
                               const double s[SLEIGH_N_STATES], double tau)
{
    const double m = p->mass, b = p->wheel_offset;
    const double u = s[SLEIGH_U], w = s[SLEIGH_OMEGA];
    const double w_dot = (-m * b * u * w + sleigh_total_torque(p, time, tau)) / sleigh_alpha(p);
    return m * (u * w + b * w_dot);
}

void sleigh_jacobian(const SleighParameters *p, double time,
                     const double s[SLEIGH_N_STATES], double tau,
                     double jac[SLEIGH_N_STATES][SLEIGH_N_STATES],
                     double dtau[SLEIGH_N_STATES])
{
    const double m = p->mass, b = p->wheel_offset, alpha = sleigh_alpha(p);
    const double u = s[SLEIGH_U], w = s[SLEIGH_OMEGA], th = s[SLEIGH_THETA];
    double ct, st;
    sleigh_sincos(th, &st, &ct);
    int i, j;
    (void)time;
    (void)tau;
    for (i = 0; i < SLEIGH_N_STATES; ++i) {
        dtau[i] = 0.0;
        for (j = 0; j < SLEIGH_N_STATES; ++j) jac[i][j] = 0.0;
    }
    jac[SLEIGH_U][SLEIGH_U] = -p->damping / m;
    jac[SLEIGH_U][SLEIGH_OMEGA] = 2.0 * b * w;
    jac[SLEIGH_OMEGA][SLEIGH_U] = -m * b * w / alpha;
    jac[SLEIGH_OMEGA][SLEIGH_OMEGA] = -m * b * u / alpha;
    jac[SLEIGH_THETA][SLEIGH_OMEGA] = 1.0;
    jac[SLEIGH_X][SLEIGH_U] = ct;
    jac[SLEIGH_X][SLEIGH_OMEGA] = -b * st;
    jac[SLEIGH_X][SLEIGH_THETA] = -u * st - w * b * ct;
    jac[SLEIGH_Y][SLEIGH_U] = st;
    jac[SLEIGH_Y][SLEIGH_OMEGA] = b * ct;
    jac[SLEIGH_Y][SLEIGH_THETA] = u * ct - w * b * st;
    jac[SLEIGH_PHI][SLEIGH_PHI_DOT] = 1.0;
    dtau[SLEIGH_OMEGA] = 1.0 / alpha;
    dtau[SLEIGH_PHI_DOT] = -1.0 / p->rotor_inertia;
}

void sleigh_kinetic_energy_gradient(const SleighParameters *p,
                                    const double s[SLEIGH_N_STATES],
                                    double grad[SLEIGH_N_STATES])
{
    const double m = p->mass, b = p->wheel_offset;
    const double w = s[SLEIGH_OMEGA];
    const double rotor = w + s[SLEIGH_PHI_DOT];
    int i;
    for (i = 0; i < SLEIGH_N_STATES; ++i) grad[i] = 0.0;
    grad[SLEIGH_U] = m * s[SLEIGH_U];
    grad[SLEIGH_OMEGA] = (m * b * b + p->inertia) * w + p->rotor_inertia * rotor;
    grad[SLEIGH_PHI_DOT] = p->rotor_inertia * rotor;
}

void sleigh_constraint_force_gradient(const SleighParameters *p,
                                      const double s[SLEIGH_N_STATES],
                                      double grad[SLEIGH_N_STATES], double *dtau)
{
    const double m = p->mass, b = p->wheel_offset, alpha = sleigh_alpha(p);
    /* lambda = m u w (1 - m b^2/alpha) + m b tau_total / alpha */
    const double k = m * (1.0 - m * b * b / alpha);
    int i;
    for (i = 0; i < SLEIGH_N_STATES; ++i) grad[i] = 0.0;
    grad[SLEIGH_U] = k * s[SLEIGH_OMEGA];
    grad[SLEIGH_OMEGA] = k * s[SLEIGH_U];
    *dtau = m * b / alpha;
}
