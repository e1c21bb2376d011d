"""The one table of what ``sleigh reproduce`` reports: every key of ``summary.json`` with the
label and the SI unit that ``index.html`` shows beside it.

A key that is not here is a programming error (:func:`quantity` raises ``KeyError``), so a
number can never reach the page as a bare key with a blank unit.  Units: ``1`` for a
dimensionless ratio, ``count`` for a number of things, ``yes/no`` for a flag.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["Quantity", "QUANTITIES", "quantity"]


@dataclass(frozen=True)
class Quantity:
    """A reported number's label (the paper's symbol and what it is) and SI unit."""
    label: str
    unit: str


_Q = Quantity

#: Every fixed key of summary.json (Sections 3-7 of the paper; equation numbers in brackets).
QUANTITIES: dict[str, Quantity] = {
    # Sections 3-4: harmonic balance at A = 2 N m, Omega = 1 rad/s; u = u_c + A_u sin 2Ωt +
    # B_u cos 2Ωt, ω = A_w sin Ωt + B_w cos Ωt (14)-(15).
    "hb.u_c": _Q("u_c: mean forward speed of the harmonic-balance cycle (14)", "m/s"),
    "hb.A_u": _Q("A_u: sin 2Ωt coefficient of u (14)", "m/s"),
    "hb.B_u": _Q("B_u: cos 2Ωt coefficient of u (14)", "m/s"),
    "hb.A_w": _Q("A_ω: sin Ωt coefficient of ω (15)", "rad/s"),
    "hb.B_w": _Q("B_ω: cos Ωt coefficient of ω (15)", "rad/s"),
    "hb.iterations": _Q("Newton iterations of the harmonic balance (16)", "count"),
    "hb.energy_balance": _Q("energy balance (18) of the harmonic-balance cycle: 2⟨τω − c u²⟩",
                            "W"),
    "hb.error_e": _Q("e (17): distance of the harmonic balance from the exact limit cycle "
                     "(u_c, C_u in m/s and C_ω in rad/s, combined)", "m/s, rad/s"),
    "fig2.strobe_energy_spread": _Q("spread of the kinetic energy 𝓛(t₀ + kT) at the "
                                    "stroboscopic points, Fig. 2(b)", "J"),
    "limit_cycle.u0": _Q("u₀: period mean of u on the exact limit cycle", "m/s"),
    "limit_cycle.vnet": _Q("v_net (12) of the exact limit cycle", "m/s"),
    "limit_cycle.max_multiplier": _Q("largest Floquet multiplier |μ| of the exact limit cycle",
                                     "1"),
    # Section 5: the feedforward for v_net = 0.2 m/s at Omega = 1 rad/s.
    "feedforward.A": _Q("A: feedforward amplitude of τ = A sin Ωt for v_net = 0.2 m/s (16), (23)",
                        "N m"),
    "feedforward.u_c": _Q("u_c of the feedforward's harmonic-balance cycle", "m/s"),
    "feedforward.A_u": _Q("A_u of the feedforward's harmonic-balance cycle", "m/s"),
    "feedforward.B_u": _Q("B_u of the feedforward's harmonic-balance cycle", "m/s"),
    "feedforward.A_w": _Q("A_ω of the feedforward's harmonic-balance cycle", "rad/s"),
    "feedforward.B_w": _Q("B_ω of the feedforward's harmonic-balance cycle", "rad/s"),
    "feedforward.iterations": _Q("Newton iterations of the feedforward", "count"),
    "feedforward.vnet_simulated": _Q("v_net (12) of the exact limit cycle under the feedforward",
                                     "m/s"),
    "feedforward.error": _Q("e_v (24): |v_net predicted − v_net of the exact limit cycle|", "m/s"),
    "feedforward.vnet_window_at_200s": _Q("v_net* (12) over the period ending at t₂ = 200 s, "
                                          "Fig. 6", "m/s"),
    # Section 6: the turn to θ_r = π/2 at t = 100 s (integral law (25)-(26)).
    "turn.heading_before_turn": _Q("θ̄: period-mean heading just before the turn", "rad"),
    "turn.heading_final": _Q("θ̄: period-mean heading at the end of the turn run", "rad"),
    "turn.settling_time": _Q("settling time of θ̄ to 2 % of the step, from the turn", "s"),
    "turn.peak_integral_torque": _Q("max |T_I|: peak of the integral heading torque (26)", "N m"),
    "turn.vnet": _Q("v_net (12) over the last period of the turn run", "m/s"),
    # Section 7: the sweeps (Figs. 9-10), the steady paths (Fig. 11), the closed paths (Fig. 12).
    "fig9.points": _Q("grid points of Fig. 9 (A × Ω)", "count"),
    "fig9.failed": _Q("grid points of Fig. 9 whose shooting did not converge", "count"),
    "fig9.u0_max": _Q("largest u₀ over the Fig. 9 grid", "m/s"),
    "fig9.vnet_max": _Q("largest signed v_net over the Fig. 9 grid", "m/s"),
    "fig9.vnet_min": _Q("smallest signed v_net over the Fig. 9 grid", "m/s"),
    "fig9.wall_time_s": _Q("wall time of the Fig. 9 sweep", "s"),
    "fig9.max_multiplier": _Q("largest Floquet multiplier |μ| over the Fig. 9 grid", "1"),
    "fig10.points": _Q("branch points of Fig. 10's continuation (Ω = 15.5 rad/s)", "count"),
    "fig10.failed": _Q("1 if Fig. 10's continued branch stopped before A = 1000 N m, else 0",
                       "count"),
    "fig10.u0_monotonic": _Q("u₀ increases with A along Fig. 10 (the paper says it does)",
                             "yes/no"),
    "fig10.u0_at_max_amplitude": _Q("u₀ at A = 1000 N m, Ω = 15.5 rad/s", "m/s"),
    "fig10.vnet_at_max_amplitude": _Q("signed v_net at A = 1000 N m, Ω = 15.5 rad/s", "m/s"),
    "fig10.vnet_sign_changes_near": _Q("amplitudes where the signed v_net of Fig. 10 changes "
                                       "sign (zeros on the continued branch, to 1e-11 N m)", "N m"),
    "fig10.vnet_extrema": _Q("[A, v_net] at the extrema of v_net (12) along the continued "
                             "branch of Fig. 10 (dv_net/ds = 0)", "N m, m/s"),
    "fig10.wall_time_s": _Q("wall time of the Fig. 10 continuation", "s"),
    "fig12.amplitudes": _Q("amplitudes of the closed paths at Ω = 1 rad/s", "N m"),
    "wall_time_s": _Q("wall time of the whole reproduction", "s"),
}

#: Keys with a parameter in them (one per amplitude of Fig. 11, one per closed path of Fig. 12).
_PATTERNS: tuple[tuple[re.Pattern[str], str, str], ...] = (
    (re.compile(r"fig11\.vnet_signed_A=(?P<p>[^ ]+)"),
     "signed v_net of the exact limit cycle at A = {p} N m, Ω = 1 rad/s, Fig. 11", "m/s"),
    (re.compile(r"fig12\.closed_path_(?P<p>[0-9]+)"),
     "A of closed path {p}: a zero of the signed v_net at Ω = 1 rad/s, Fig. 12", "N m"),
    (re.compile(r"fig12\.vnet_at_closed_path_(?P<p>[0-9]+)"),
     "v_net (12) of the exact limit cycle at closed path {p} (its closure gap)", "m/s"),
)


def quantity(key: str) -> Quantity:
    """The label and unit of the summary key ``key`` (``KeyError`` if it has none)."""
    if key in QUANTITIES:
        return QUANTITIES[key]
    for pattern, label, unit in _PATTERNS:
        match = pattern.fullmatch(key)
        if match:
            return Quantity(label.format(p=match["p"]), unit)
    raise KeyError(f"summary key {key!r} has no label and unit in harness.paper.quantities")
