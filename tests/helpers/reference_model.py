"""An independent reference: the sleigh's equations (paper (4)-(8)) written
out again here and integrated by scipy's DOP853 at tight tolerances.  It
shares no code with the FMU or the harness."""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

M, I_BODY, I_ROTOR, B, C = 1.0, 1.0, 0.5, 1.0, 0.5
ALPHA = I_BODY + I_ROTOR + M * B**2


def rhs(t: float, s: np.ndarray, torque) -> list[float]:
    u, w, th, _x, _y, _phi, phi_dot = s
    tau = torque(t)
    return [B * w * w - (C / M) * u,
            (-M * B * u * w + tau) / ALPHA,
            w,
            u * np.cos(th) - w * B * np.sin(th),
            u * np.sin(th) + w * B * np.cos(th),
            phi_dot,
            -tau / I_ROTOR]


def reference(times: np.ndarray, torque, state0=None, rtol: float = 1e-12,
              atol: float = 1e-14) -> np.ndarray:
    """States (len(times), 7) from scipy DOP853."""
    s0 = np.zeros(7) if state0 is None else np.asarray(state0, float)
    sol = solve_ivp(rhs, (times[0], times[-1]), s0, method="DOP853", rtol=rtol, atol=atol,
                    t_eval=times, args=(torque,))
    assert sol.success, sol.message
    return sol.y.T


def sine(amplitude: float = 2.0, frequency: float = 1.0):
    return lambda t: amplitude * np.sin(frequency * t)
