"""Integral control of the sleigh's average heading, driving the FMU (paper Section 6).

Reference: V. Fedonyuk and P. Tallapragada, "Sinusoidal control and limit cycle
analysis of the dissipative Chaplygin sleigh", Section 6, equations (25)-(26), Figs. 7-8.
SI units: time [s], angles [rad], torques [N m], ``K_I`` [N m/(rad s)].

Control law (26) with the sliding-window error (25)::

    e_theta(t) = int_{t-T}^{t} (theta(s) - theta_r(s)) ds,      T = 2 pi / Omega
    T_I(t)     = -K_I e_theta(t)
    tau(t)     = A sin(Omega t) + T_I(t)          (tau = -I_r phi'')

``A`` is the feedforward amplitude of Section 5 (:func:`harness.analysis.feedforward.solve_feedforward`,
negative branch, ``A = -1.1403`` for ``v_net = 0.2``, ``Omega = 1``).

The law exists once, in the controller FMU's C core (``fmu/src/controller``):
:func:`IntegralHeadingController` returns a :class:`~harness.control.ControllerCore` with
law ``integral``.  The core keeps the window as the exact integral of the samples' cubic
Hermite interpolant (values ``theta``, slopes ``omega``: O(h^4) locally), integrates
``theta_r``'s steps analytically, and holds ``theta`` at its first value before the first
sample (the sleigh at rest); the grid has a point at each jump of ``theta_r`` and one window
later, so that no step straddles a kink of ``T_I``.  tests/helpers/integral_reference.py
writes the same law out in Python, independently, as the tests' reference.

The torque handed to the FMU at each communication point is the total ``tau`` with its
first two derivatives (``fmi2SetRealInputDerivatives``): for the sinusoid the derivatives
of the quadratic through ``t, t + h/2, t + h`` (O(h^5) per step), for ``T_I`` the exact
ones obtained from the samples::

    dT_I/dt   = -K_I [(theta(t) - theta_r(t)) - (theta(t-T) - theta_r(t-T))]
    d2T_I/dt2 = -K_I [omega(t) - omega(t-T)]

The FMU therefore integrates ``T_I``'s Taylor polynomial over the step (a local O(h^3)
torque error; the controller itself is recomputed from the true samples at every point).
Choice of the default communication step, 0.05 s (126 samples per window): against the
continuous-time loop (a DOP853 method-of-steps solution, rel 1e-13) the period-mean
heading is off by at most 1.4e-8 rad at h = 0.05 s and 1.3e-10 rad at 0.01 s (O(h^3),
the extrapolation of T_I; the FMU's integrator tolerance does not matter at this level);
between h = 0.1 s and 0.01 s the final heading changes by 5e-9 rad, v_net by 5e-8 m/s
and the settling time by 6e-5 s.  0.05 s keeps the 300 s run at ~0.1 s of wall time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .. import defaults

__all__ = ["HeadingReference", "IntegralHeadingController"]


@dataclass(frozen=True)
class HeadingReference:
    """The step reference of Section 6.2: ``theta_r = before`` for t < switch_time, else ``after`` [rad]."""

    before: float = defaults.HEADING_BEFORE
    after: float = defaults.HEADING_AFTER
    switch_time: float = defaults.TURN_TIME

    def value(self, time: float) -> float:
        """theta_r(time) [rad] (right-continuous at the switch)."""
        return self.after if time >= self.switch_time else self.before

    def integral(self, start: float, end: float) -> float:
        """int_start^end theta_r dt [rad s], exactly."""
        return self.before * (end - start) + (self.after - self.before) * max(
            0.0, end - max(start, self.switch_time))


def IntegralHeadingController(gain: float, window: float, reference: HeadingReference, *,
                              wheel_offset: float = defaults.WHEEL_OFFSET,
                              communication_step: float = defaults.COMMUNICATION_STEP,
                              stop_time: float = 1.0e9):
    """``T_I = -K_I e_theta`` (26) over the trailing window ``window`` T [s] (25), with
    ``gain`` K_I [N m/(rad s)] and ``theta_r`` the step ``reference``: a
    :class:`~harness.control.ControllerCore` with law ``integral`` (no feedforward), the C
    core's law.  ``wheel_offset`` b [m] gives the slopes of x, y (its ``x_mean``,
    ``y_mean``); ``communication_step`` [s] and ``stop_time`` [s]: the grid its output
    derivatives assume."""
    from ..errors import ControllerError
    from .core import ControllerCore

    if not (math.isfinite(gain) and gain >= 0.0):
        raise ControllerError(f"ki must be a finite number >= 0, got {gain!r}")
    return ControllerCore(law="integral", forcing_amplitude=0.0,
                          forcing_frequency=2.0 * math.pi / window,
                          communication_step=communication_step, stop_time=stop_time, ki=gain,
                          schedule=[(0.0, reference.before),
                                    (reference.switch_time, reference.after)],
                          wheel_offset=wheel_offset)
