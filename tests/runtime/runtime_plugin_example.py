"""A third-party motor schema, as a plugin package would ship it (see docs/runtime.md)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import ClassVar

from bnet.runtime import MotorSchema, SensorView


class Sidestep(MotorSchema):
    """Head `angle` radians off the current heading, whatever the world looks like."""

    name = "sidestep"
    parameters: ClassVar[Mapping[str, type]] = {"angle": float}
    defaults: ClassVar[Mapping[str, float]] = {"angle": math.pi / 2}

    def vector(self, view: SensorView) -> tuple[float, float]:
        angle = self.number("angle")
        return math.cos(angle), math.sin(angle)


NOT_A_SCHEMA = object()
