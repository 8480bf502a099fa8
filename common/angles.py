"""Angles in radians, wrapped into one turn about zero.

Two formulas, the same function on paper but not in floating point: the simulator and the
people wrap by modular arithmetic, the runtime and the loop by `atan2`.  Recorded traces
depend on their exact floats (an ulp in a bearing reshapes a run), so each room keeps the one
its traces were made with; merging them means re-running the paper's scenarios.
"""

from __future__ import annotations

import math


def wrap_angle(angle: float) -> float:
    """`angle` wrapped into [-pi, pi) by modular arithmetic."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def wrap_bearing(angle: float) -> float:
    """`angle` wrapped into [-pi, pi] through its sine and cosine."""
    return math.atan2(math.sin(angle), math.cos(angle))
