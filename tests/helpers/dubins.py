"""Closed-form Dubins curves of the four CSC words (LSL, RSR, LSR, RSL), from the geometry
of the tangents between the turning circles, independent of OMPL: the truth for the
planner's tests.

A pose (x, y, heading) has its left circle centred at ``p + R (-sin h, cos h)`` and its
right circle at ``p + R (sin h, -cos h)``.  Leaving circle 1 and entering circle 2 along a
straight line of direction ``phi``, with ``v = c2 - c1 = D (cos a, sin a)``:

* LSL, RSR (outer tangent): ``phi = a``, straight length ``D``;
* LSR (inner): ``phi = a + asin(2R/D)``, RSL: ``phi = a - asin(2R/D)``, straight length
  ``sqrt(D^2 - 4R^2)`` (needs ``D >= 2R``).

Arcs: a left turn from heading ``h0`` to ``h1`` sweeps ``(h1 - h0) mod 2pi``, a right turn
``(h0 - h1) mod 2pi``; the length is ``R`` times both arcs plus the straight.  When the
start and goal positions are more than ``4R`` apart the shortest Dubins curve is a CSC word
(a CCC word needs them within 4R), so :func:`shortest_csc` is then the Dubins distance.
"""
from __future__ import annotations

import math

TWO_PI = 2.0 * math.pi


def _centre(pose, radius: float, side: str) -> tuple[float, float]:
    x, y, h = pose
    sign = 1.0 if side == "L" else -1.0
    return x - sign * radius * math.sin(h), y + sign * radius * math.cos(h)


def _arc(h0: float, h1: float, side: str) -> float:
    return (h1 - h0) % TWO_PI if side == "L" else (h0 - h1) % TWO_PI


def csc_length(start, goal, radius: float, word: str) -> float:
    """The length [m] of the CSC ``word`` ("LSL", "RSR", "LSR" or "RSL") from ``start`` to
    ``goal`` (poses (x, y, heading)), or inf when it does not exist."""
    first, last = word[0], word[2]
    c1, c2 = _centre(start, radius, first), _centre(goal, radius, last)
    vx, vy = c2[0] - c1[0], c2[1] - c1[1]
    distance = math.hypot(vx, vy)
    direction = math.atan2(vy, vx)
    if first == last:
        phi, straight = direction, distance
    else:
        if distance < 2.0 * radius:
            return math.inf
        offset = math.asin(2.0 * radius / distance)
        phi = direction + offset if first == "L" else direction - offset
        straight = math.sqrt(distance * distance - 4.0 * radius * radius)
    return radius * (_arc(start[2], phi, first) + _arc(phi, goal[2], last)) + straight


def shortest_csc(start, goal, radius: float) -> tuple[float, str]:
    """(length, word) of the shortest CSC word; the Dubins distance when the positions are
    more than 4R apart (checked)."""
    if math.hypot(goal[0] - start[0], goal[1] - start[1]) <= 4.0 * radius:
        raise ValueError("start and goal within 4R: a CCC word may be shorter")
    return min((csc_length(start, goal, radius, w), w) for w in ("LSL", "RSR", "LSR", "RSL"))
