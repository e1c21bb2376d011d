"""Path following on the period means: curvature feedforward plus line-of-sight guidance.

SI units: positions, arc lengths and the lookahead ``Delta`` [m], angles [rad], torques
[N m].  With the trailing period means ``x_bar, y_bar, theta_bar, omega_bar`` of
:class:`~harness.control.PeriodMeans` and the projection of ``(x_bar, y_bar)`` on the path
(arc length ``s``, tangent angle ``psi``, signed curvature ``kappa``, signed cross-track
error ``e``, > 0 left; :mod:`harness.motion.paths`, searched near the last ``s``)::

    T_ff      = T_b(A, kappa)                 the bias whose turning orbit's mean path has
                                              curvature kappa (the averaged model,
                                              :class:`~harness.motion.turning.AveragedModel`)
    omega_ff  = v_bar(A, T_ff) kappa          the mean yaw rate on that orbit
    delta_ff  = delta(A, T_ff)                its crab angle (theta_bar minus the direction
                                              of travel of the period-mean position)
    theta_r   = psi + delta_ff - atan(e / Delta)   line-of-sight guidance, unwrapped near
                                              theta_bar
    T         = clip(T_ff - kp (theta_bar - theta_r) - kd (omega_bar - omega_ff), +-torque_limit)

The feedback is the PD formula :func:`~harness.control.pd.pd_torque` (the Python form of
the C core's PD law; why it stays in Python: its notes; :meth:`PathFollower.command` writes
it and :func:`~harness.control.pd.saturate` out, the same arithmetic), with
``omega_bar - omega_ff`` for ``omega_bar``, on the period means of :class:`~harness.control.PeriodMeans`; with ``curvature_feedforward = False`` both
``T_ff``, ``omega_ff`` and ``delta_ff`` are 0 (the LOS + PD law alone).  ``A`` is the feedforward
amplitude in force: fixed, or scheduled along the path (a speed per segment) by
:class:`ScheduledFeedforward`, which changes it only at ``t = kT`` (``sin = 0``).
"""
from __future__ import annotations

import math
from typing import Mapping, Sequence

from ..control.base import TorqueCommand
from ..control.feedforward import SinusoidalFeedforward
from ..control.pd import check_gains
from ..control.schedule import PeriodMeans
from ..errors import ControllerError
from .paths import ReferencePath
from .turning import AveragedModel

__all__ = ["PathFollower", "ScheduledFeedforward"]

#: The projection is searched within this many lookaheads of the last arc length.
SEARCH_LOOKAHEADS = 4.0
#: ... and at least this far [m].
SEARCH_MINIMUM = 2.0
#: A communication point within this relative distance of kT counts as the boundary.
BOUNDARY_TOLERANCE = 1e-9
_TWO_PI = 2.0 * math.pi


class PathFollower:
    """The path-following law of the module notes (a Controller)."""

    def __init__(self, path: ReferencePath, model: AveragedModel | None, amplitude: float,
                 window: float, wheel_offset: float, kp: float, kd: float, lookahead: float,
                 torque_limit: float = math.inf, curvature_feedforward: bool = True,
                 segment_amplitudes: Sequence[float] | None = None) -> None:
        if not (math.isfinite(lookahead) and lookahead > 0.0):
            raise ControllerError(f"lookahead must be a finite number > 0 m, got {lookahead!r}")
        if curvature_feedforward and model is None:
            raise ControllerError("the curvature feedforward needs the averaged model")
        self.path = path
        self.model = model
        self.lookahead = float(lookahead)
        self.torque_limit = float(torque_limit)
        self.curvature_feedforward = bool(curvature_feedforward)
        self.initial_amplitude = float(amplitude)
        starts = list(getattr(path, "segment_starts", (0.0,)))
        if segment_amplitudes is not None and len(segment_amplitudes) != len(starts):
            raise ControllerError(f"{len(segment_amplitudes)} segment amplitudes for "
                                  f"{len(starts)} segments")
        self.segment_starts = tuple(starts)
        self.segment_amplitudes = (None if segment_amplitudes is None
                                   else tuple(float(a) for a in segment_amplitudes))
        self.kp, self.kd = float(kp), float(kd)
        check_gains(math.inf, kp=self.kp, kd=self.kd)
        self.means = PeriodMeans(window, wheel_offset)
        self.window = max(SEARCH_MINIMUM, SEARCH_LOOKAHEADS * self.lookahead)
        self.reset()

    def reset(self) -> None:
        self.means.reset()
        self.s: float | None = None
        self.amplitude = self.initial_amplitude
        self._last: dict[str, float] = {}
        #: (amplitude, AveragedModel.feedforward_lookups(amplitude)) of the last step
        self._lookups: tuple | None = None

    def amplitude_for(self, s: float | None) -> float:
        """The scheduled amplitude [N m] of the segment holding arc length ``s``."""
        if self.segment_amplitudes is None or s is None:
            return self.initial_amplitude
        k = 0
        for k_next, start in enumerate(self.segment_starts):
            if s >= start:
                k = k_next
        return self.segment_amplitudes[k]

    def command(self, t: float, outputs: Mapping[str, float], step: float) -> TorqueCommand:
        theta_bar, omega_bar, omega_rate, x_bar, y_bar, _, _ = self.means.update_values(t, outputs)
        near = self.s
        s, px, py, heading, kappa, cross, _ = self.path.project_values(
            x_bar, y_bar, near, None if near is None else self.window)
        self.s = s
        amplitude = self.amplitude
        if self.curvature_feedforward:
            lookups = self._lookups
            if lookups is None or lookups[0] != amplitude:
                assert self.model is not None
                lookups = self._lookups = (amplitude, *self.model.feedforward_lookups(amplitude))
            _, bias_of, speed_of, crab_of = lookups
            bias = bias_of(kappa)
            omega_ff = speed_of(amplitude, bias) * kappa
            crab = crab_of(amplitude, bias)
        else:
            bias = omega_ff = crab = 0.0
        los = heading + crab - math.atan(cross / self.lookahead)
        # the branch of theta_r nearest theta_bar (the path's heading is known mod 2 pi)
        theta_r = los + _TWO_PI * round((theta_bar - los) / _TWO_PI)
        # pd_torque of the means with omega_bar - omega_ff, then saturate (written out)
        kp, kd = self.kp, self.kd
        omega = omega_bar - omega_ff
        value = bias + (-kp * (theta_bar - theta_r) - kd * omega)
        limit = self.torque_limit
        if value > limit:
            command = TorqueCommand(limit)
        elif value < -limit:
            command = TorqueCommand(-limit)
        else:
            command = TorqueCommand(value, -kp * omega - kd * omega_rate, -kp * omega_rate)
        self._last = {"theta_mean": theta_bar, "theta_reference": theta_r,
                      "heading_torque": command.value, "x_mean": x_bar, "y_mean": y_bar,
                      "bias_torque": bias, "path_s": s, "cross_track": cross, "path_x": px,
                      "path_y": py}
        return command

    def observations(self) -> dict[str, float]:
        """``theta_mean``, ``theta_reference`` [rad], ``heading_torque`` (T) and
        ``bias_torque`` (T_ff) [N m], ``x_mean``, ``y_mean``, ``path_s``, ``cross_track`` and
        the closest point ``path_x``, ``path_y`` [m] (the scenario's signals take them from here:
        :meth:`ReferencePath.track` of the period means would repeat every projection)."""
        return dict(self._last)


class ScheduledFeedforward:
    """``A_k sin(Omega t)`` with ``A_k`` the follower's scheduled amplitude of the segment it
    is on, updated at each ``t = kT`` (a Controller; the follower's bias lookup uses the same
    ``A_k``)."""

    def __init__(self, follower: PathFollower, forcing_frequency: float) -> None:
        self.follower = follower
        self.forcing_frequency = float(forcing_frequency)
        self.period = 2.0 * math.pi / self.forcing_frequency
        self.reset()

    def reset(self) -> None:
        self.sinusoid = SinusoidalFeedforward(self.follower.initial_amplitude, self.forcing_frequency)
        self._next_boundary = self.period

    def command(self, t: float, outputs: Mapping[str, float], step: float) -> TorqueCommand:
        if t >= self._next_boundary * (1.0 - BOUNDARY_TOLERANCE):
            amplitude = self.follower.amplitude_for(self.follower.s)
            self.follower.amplitude = amplitude
            self.sinusoid.amplitude = amplitude
            while self._next_boundary <= t * (1.0 + BOUNDARY_TOLERANCE):
                self._next_boundary += self.period
        return self.sinusoid.command(t, outputs, step)

    def observations(self) -> dict[str, float]:
        """``feedforward_torque`` and ``amplitude`` (the current A_k) [N m]."""
        return {"feedforward_torque": self.sinusoid.observations()["feedforward_torque"],
                "amplitude": self.sinusoid.amplitude}

