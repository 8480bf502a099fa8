"""Fusion primitives (section IV.A, eq. 1): applicability bits -> BAC row -> V = sum w_i v_i.

The BAC index follows the IR: the first behavior is the most significant bit.  A behavior
whose precondition is false contributes nothing, whatever its row weight.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bnet import ir

from .errors import ProgramError
from .schemas import MotorSchema
from .sensors import SensorView
from .status import GripperCommand


@dataclass(frozen=True, slots=True)
class FusionOutput:
    """One fusion step: the BAC index used, the raw and unit headings, the gripper."""

    bac: int
    vector: tuple[float, float]
    heading: tuple[float, float]
    gripper: GripperCommand


class FusionPrimitive:
    def __init__(
        self, fusion: ir.Fusion, schemas: Sequence[MotorSchema], preconditions: Sequence[int]
    ) -> None:
        n = len(fusion.behaviors)
        if len(fusion.weights) != 2**n or any(len(row) != n for row in fusion.weights):
            raise ProgramError(
                f"fusion {fusion.id!r}: a BAC table for {n} behaviors needs {2**n} rows of "
                f"{n} weights, got {len(fusion.weights)} rows"
            )
        self.id = fusion.id
        self.schemas = tuple(schemas)
        self.preconditions = np.array(preconditions, dtype=np.intp)
        self.weights = np.array(fusion.weights, dtype=float).reshape(2**n, n)
        self._bit_values = (1 << np.arange(n - 1, -1, -1)).astype(np.intp)
        self._rows: list[list[float]] = self.weights.tolist()

    def initialise(self) -> None:
        """This fusion starts driving the robot: its schemas' `initialise` hooks run."""
        for schema in self.schemas:
            schema.initialise()

    def terminate(self) -> None:
        """This fusion stops driving the robot."""
        for schema in self.schemas:
            schema.terminate()

    def bac(self, conditions: np.ndarray) -> int:
        """The decimal value of the applicability vector (first behavior = MSB)."""
        return int(self._bit_values @ conditions[self.preconditions])

    def step(self, conditions: np.ndarray, view: SensorView) -> FusionOutput:
        # A handful of behaviors: plain Python on lists beats numpy calls here.
        applicable = conditions[self.preconditions].tolist()
        index = 0
        for bit in applicable:
            index = (index << 1) | bit
        row = self._rows[index]
        x = y = 0.0
        gripper = GripperCommand.HOLD
        for weight, is_applicable, schema in zip(row, applicable, self.schemas, strict=True):
            if weight == 0.0 or not is_applicable:
                continue
            if schema.action is not None:
                # An action acts when weighted positively; the first listed wins a conflict.
                if weight > 0.0 and gripper is GripperCommand.HOLD:
                    gripper = schema.action
                continue
            vx, vy = schema.vector(view)
            x += weight * vx
            y += weight * vy
        length = math.hypot(x, y)
        heading = (float(x / length), float(y / length)) if length > 1e-9 else (0.0, 0.0)
        return FusionOutput(index, (float(x), float(y)), heading, gripper)
