"""An independent reference of the torque noise's generator (docs/scenarios.md,
[disturbance]): splitmix64 as published by Steele, Lea and Flood ("Fast splittable
pseudorandom number generators", OOPSLA 2014; the constants of Vigna's public-domain
splitmix64.c) and the Box-Muller transform, written from their definitions in Python's
arbitrary-precision integers (masked to 64 bits), not from the C code."""
from __future__ import annotations

import math

MASK = (1 << 64) - 1
GOLDEN_GAMMA = 0x9E3779B97F4A7C15


def splitmix64_stream(seed: int, count: int) -> list[int]:
    """The first ``count`` outputs of splitmix64 started from state ``seed``: each output
    adds the gamma to the state, then mixes it (two xor-shift-multiplies and a xor-shift)."""
    state, out = seed & MASK, []
    for _ in range(count):
        state = (state + GOLDEN_GAMMA) & MASK
        z = state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        out.append(z ^ (z >> 31))
    return out


def normal_draws(seed: int, count: int) -> list[float]:
    """Draws 0 .. count - 1 of the standard normal: draw k is Box-Muller on outputs 2k and
    2k + 1, u1 = (top 53 bits + 1) / 2^53 in (0, 1], u2 = top 53 bits / 2^53 in [0, 1),
    z = sqrt(-2 ln u1) cos(2 pi u2)."""
    stream = splitmix64_stream(seed, 2 * count)
    draws = []
    for k in range(count):
        u1 = ((stream[2 * k] >> 11) + 1) / 2.0**53
        u2 = (stream[2 * k + 1] >> 11) / 2.0**53
        draws.append(math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2))
    return draws
