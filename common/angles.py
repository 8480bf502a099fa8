"""Angles in radians, wrapped into one turn about zero: one formula for every room, so that
the simulator, the people, the runtime and the loop agree to the last bit."""

from __future__ import annotations

import math


def wrap_angle(angle: float) -> float:
    """`angle` wrapped into [-pi, pi) by modular arithmetic."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi
