"""Open-loop runs of the sleigh FMU under its built-in forcing (paper Section 3, Figs. 2-6).

SI units: time [s], torque amplitude ``A`` [N m], forcing frequency ``Omega`` [rad/s],
``u`` [m/s], ``omega`` [rad/s], ``theta``/``phi`` [rad], ``x``/``y`` [m],
``kinetic_energy`` [J], ``constraint_force`` [N].

``-I_r phi'' = A sin(Omega t)`` is the FMU's own built-in forcing
(``forcing_amplitude``/``forcing_frequency``), which the FMU evaluates exactly inside its
integrator, so the communication step only sets the output sampling.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import numpy as np
from numpy.typing import NDArray

from .. import validation
from ..errors import ScenarioError
from ..fmu.plant import OUTPUT_NAMES, ForcingSpec, open_plant
from .grid import communication_grid
from .loop import run_closed_loop

__all__ = ["Trajectory", "simulate_open_loop"]


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Sampled outputs of one FMU run, all arrays of the same length as ``time``.

    Attributes:
        time: communication points [s].
        u: longitudinal velocity of the knife edge [m/s] (paper (6)).
        omega: angular velocity [rad/s] (paper (7)).
        theta: heading [rad] (paper (8)).
        x, y: centre-of-mass position [m] (paper (4)-(5)).
        phi, phi_dot: rotor angle [rad] and rate [rad/s] relative to the body.
        kinetic_energy: the Lagrangian (1) [J] (paper Fig. 2).
        constraint_force: the knife edge's lateral force (Lagrange multiplier) [N].
        amplitude: forcing amplitude ``A`` [N m]; frequency: ``Omega`` [rad/s].
    """

    time: NDArray[np.float64]
    u: NDArray[np.float64]
    omega: NDArray[np.float64]
    theta: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    phi: NDArray[np.float64]
    phi_dot: NDArray[np.float64]
    kinetic_energy: NDArray[np.float64]
    constraint_force: NDArray[np.float64]
    amplitude: float
    frequency: float

    def signals(self) -> dict[str, NDArray[np.float64]]:
        """The output arrays by name (the FMU's output names)."""
        return {name: getattr(self, name) for name in OUTPUT_NAMES}


def simulate_open_loop(amplitude: float, omega: float, duration: float, step: float,
                       fmu_path: str | Path | None = None,
                       initial_state: Iterable[float] | None = None) -> Trajectory:
    """Run the FMU from rest under ``-I_r phi'' = A sin(Omega t)`` (paper Section 3, Figs. 2-6).

    Args:
        amplitude: ``A`` [N m] (any finite value; the paper's Fig. 3 uses 2, Fig. 5 -1.1403).
        omega: ``Omega`` [rad/s], > 0.
        duration: end time [s], > 0.
        step: communication step [s], 0 < step <= duration; only the output sampling,
            since the forcing is evaluated inside the FMU.
        fmu_path: the FMU (default :func:`harness.fmu.default_fmu_path`), FMI 2.0 or 3.0.
        initial_state: (u, omega, theta, x, y, phi, phi_dot) or a prefix; default rest.

    Raises:
        ScenarioError: bad numbers.  PlantError: FMU missing or failing.
    """
    amp = validation.finite(amplitude, "amplitude", ScenarioError)
    frequency = validation.positive(omega, "omega", ScenarioError)
    end = validation.positive(duration, "duration", ScenarioError)
    h = validation.positive(step, "step", ScenarioError)
    if h > end:
        raise ScenarioError(f"step ({h:g} s) must not exceed duration ({end:g} s)")
    grid = communication_grid(end, h)
    with open_plant(fmu_path) as plant:
        run = run_closed_loop(plant, None, grid,
                              initial_state=None if initial_state is None else list(initial_state),
                              forcing=ForcingSpec(amplitude=amp, frequency=frequency))
    return Trajectory(time=run.time, amplitude=amp, frequency=frequency,
                      **{name: run.outputs[name] for name in OUTPUT_NAMES})
