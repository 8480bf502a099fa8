"""IR expressions written back as .bnet source text (`nearest_obstacle < 0.9 m`), for views
of a compiled program."""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import singledispatch

from bnet import ir

# How a constant of each unit-carrying type is written (the IR holds SI values).
_UNITS: dict[str, Callable[[float], str]] = {
    "length": lambda v: f"{v:g} m",
    "time": lambda v: f"{v:g} s",
    "angle": lambda v: f"{math.degrees(v):g} deg",
    "speed": lambda v: f"{v:g} m/s",
}


@singledispatch
def expression_text(expr: object) -> str:
    raise TypeError(f"not an IR expression: {type(expr).__name__}")


def _grouped(expr: ir.Expr) -> str:
    text = expression_text(expr)
    return f"({text})" if isinstance(expr, ir.AllOf | ir.AnyOf | ir.Arith) else text


@expression_text.register
def _const(expr: ir.Const) -> str:
    if isinstance(expr.value, bool):
        return "true" if expr.value else "false"
    write = _UNITS.get(expr.type)
    return write(expr.value) if write else f"{expr.value:g}"


@expression_text.register
def _entity(expr: ir.Entity) -> str:
    return expr.name


@expression_text.register
def _sensor(expr: ir.SensorRead) -> str:
    if not expr.args:
        return expr.name
    return f"{expr.name}({', '.join(expression_text(arg) for arg in expr.args)})"


@expression_text.register
def _compare(expr: ir.Compare) -> str:
    return f"{_grouped(expr.left)} {expr.op} {_grouped(expr.right)}"


@expression_text.register
def _arith(expr: ir.Arith) -> str:
    return f"{_grouped(expr.left)} {expr.op} {_grouped(expr.right)}"


@expression_text.register
def _negate(expr: ir.Negate) -> str:
    return f"-{_grouped(expr.operand)}"


@expression_text.register
def _all(expr: ir.AllOf) -> str:
    return " and ".join(_grouped(operand) for operand in expr.operands)


@expression_text.register
def _any(expr: ir.AnyOf) -> str:
    return " or ".join(_grouped(operand) for operand in expr.operands)


@expression_text.register
def _not(expr: ir.Not) -> str:
    return f"not {_grouped(expr.operand)}"
