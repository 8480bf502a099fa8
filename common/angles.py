"""Angles in radians, wrapped the one way every room agrees on."""

from __future__ import annotations

import math


def wrap_angle(angle: float) -> float:
    """`angle` wrapped into [-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))
