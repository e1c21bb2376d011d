"""An independent sampled-data closed loop for the scenario laws of issue 10, written from
the issue's definitions with scipy only (no harness code, no FMU).

The plant is the paper's (4)-(8) augmented with the running integrals
Theta = int theta, X = int x, Y = int y (exact period means from differences of them, no
quadrature rule).  Each communication step [t_k, t_k + h] is one solve_ivp (DOP853, rtol
1e-11, dense output kept); the feedforward A sin(Omega t) is exact inside the step, the
heading torque T_I(t_k) is held over it (zero-order hold).  Means at t_k:

    theta_bar = (Theta(t_k) - Theta(t_k - T)) / T,  omega_bar = (theta(t_k) - theta(t_k - T)) / T

with the state at t_k - T from the dense output (the sleigh at rest at the origin, heading 0,
before t = 0).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

M, I_BODY, I_ROTOR, B, C = 1.0, 1.0, 0.5, 1.0, 0.5
ALPHA = I_BODY + I_ROTOR + M * B**2


def _rhs(t, s, amplitude, omega, hold):
    u, w, th, x, y = s[0], s[1], s[2], s[3], s[4]
    tau = amplitude * math.sin(omega * t) + hold
    return [B * w * w - (C / M) * u, (-M * B * u * w + tau) / ALPHA, w,
            u * math.cos(th) - w * B * math.sin(th), u * math.sin(th) + w * B * math.cos(th),
            th, x, y]


class _History:
    def __init__(self):
        self.starts, self.pieces = [], []

    def add(self, start, sol):
        self.starts.append(start)
        self.pieces.append(sol)

    def at(self, t):
        """Augmented state at time t (zeros before 0: rest at the origin)."""
        if t <= 0.0:
            return np.zeros(8)
        k = int(np.searchsorted(self.starts, t, side="right")) - 1
        return self.pieces[k](t)


def run(amplitude, law, duration=300.0, step=0.05, omega=1.0):
    """law(t, means) -> T_I (None stops it at 0); means = dict(theta, omega, x, y, t).
    Returns time, theta_bar samples, x_bar, y_bar and T_I samples (arrays)."""
    period = 2 * math.pi / omega
    count = int(round(duration / step))
    times = np.arange(count + 1) * step
    state = np.zeros(8)
    history = _History()
    theta_bar, x_bar, y_bar, torques = [], [], [], []
    for k, t in enumerate(times):
        then = history.at(t - period) if k else np.zeros(8)
        means = {"t": t, "theta": (state[5] - then[5]) / period,
                 "omega": (state[2] - then[2]) / period,
                 "x": (state[6] - then[6]) / period, "y": (state[7] - then[7]) / period}
        hold = law(t, means)
        theta_bar.append(means["theta"])
        x_bar.append(means["x"])
        y_bar.append(means["y"])
        torques.append(hold)
        if k == count:
            break
        sol = solve_ivp(_rhs, (t, times[k + 1]), state, method="DOP853", rtol=1e-11,
                        atol=1e-13, args=(amplitude, omega, hold), dense_output=True)
        assert sol.success, sol.message
        history.add(t, sol.sol)
        state = sol.y[:, -1]
    return times, np.array(theta_bar), np.array(x_bar), np.array(y_bar), np.array(torques)


def pd_law(kp, kd, limit, reference):
    """T_I = clip(-kp (theta_bar - theta_r) - kd omega_bar, +-limit); reference(t) -> theta_r."""
    def law(t, means):
        value = -kp * (means["theta"] - reference(t)) - kd * means["omega"]
        return min(max(value, -limit), limit)
    return law


class WaypointLaw:
    """The PD law aimed at each waypoint (bearing unwrapped to the branch nearest theta_bar);
    ``times`` records when each was reached."""

    def __init__(self, kp, kd, limit, waypoints, radius):
        self.kp, self.kd, self.limit = kp, kd, limit
        self.waypoints, self.radius = list(waypoints), radius
        self.times = []

    def __call__(self, t, means):
        while (len(self.times) < len(self.waypoints)
               and math.dist((means["x"], means["y"]), self.waypoints[len(self.times)]) < self.radius):
            self.times.append(t)
        if len(self.times) == len(self.waypoints):
            return 0.0
        wx, wy = self.waypoints[len(self.times)]
        bearing = math.atan2(wy - means["y"], wx - means["x"])
        bearing += 2 * math.pi * round((means["theta"] - bearing) / (2 * math.pi))
        value = -self.kp * (means["theta"] - bearing) - self.kd * means["omega"]
        return min(max(value, -self.limit), self.limit)


def settling(times, signal, start, target, band):
    """First time after ``start`` from which |signal - target| <= band, minus start (samples
    only, linear interpolation of the last crossing); NaN if never."""
    mask = times >= start
    t, e = times[mask], np.abs(signal[mask] - target)
    outside = np.nonzero(e > band)[0]
    if outside.size == 0:
        return 0.0
    i = outside[-1]
    if i == t.size - 1:
        return math.nan
    return t[i] + (e[i] - band) / (e[i] - e[i + 1]) * (t[i + 1] - t[i]) - start
