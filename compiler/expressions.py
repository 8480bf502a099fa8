"""Expressions: type and unit checking, constant folding, and lowering to IR.

Types are checked once per declaration with its parameters typed; lowering happens per
instance, with each parameter bound to a concrete IR value, and inlines predicates.
"""

from __future__ import annotations

import math
import operator
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal, cast

from bnet import ir
from bnet.compiler import codes
from bnet.compiler.diagnostics import Fix, Related, did_you_mean
from bnet.compiler.scope import ModuleScope, Program, Symbol
from bnet.compiler.types import NUMERIC_TYPES, PHYSICAL_TYPES, UNITS, VALUE_TYPES, describe
from bnet.dsl import syntax as s

ARITHMETIC = ("+", "-", "*", "/")
COMPARISONS = ("<", "<=", ">", ">=", "==", "!=")
ORDERED = ("<", "<=", ">", ">=")
EXPRESSION_KINDS = ("sensor", "predicate", "target", "posture", "user", "task")


@dataclass
class Env:
    """Where an expression is checked: its module, and the parameters in scope by type."""

    scope: ModuleScope
    params: dict[str, str | None] = field(default_factory=dict)


@dataclass
class Bindings:
    """Where an expression is lowered: its module, and each parameter's IR value."""

    scope: ModuleScope
    values: Mapping[str, ir.Expr] = field(default_factory=dict)


# A folded constant: a number or quantity in SI units, a bool, or an entity's name.
Value = float | bool | str

COMPARE: dict[str, Callable[[Any, Any], bool]] = {
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
    "==": operator.eq,
    "!=": operator.ne,
}


def ir_type(expr: ir.Expr) -> ir.ValueType:
    if isinstance(expr, (ir.Compare, ir.AllOf, ir.AnyOf, ir.Not)):
        return "bool"
    return expr.type


def value_type(name: str) -> ir.ValueType:
    """A type name the checks have accepted, as the IR's type."""
    assert name in VALUE_TYPES, name
    return cast("ir.ValueType", name)


class Expressions:
    def __init__(self, program: Program) -> None:
        self.program = program
        self.diagnostics = program.diagnostics

    # ------------------------------------------------------------------ helpers

    def _error(self, env: Env, code: codes.Code, message: str, span: s.Span, **extra: Any) -> None:
        self.diagnostics.report(code, message, env.scope.path, span, **extra)

    def check_params(self, env: Env, params: tuple[s.Param, ...]) -> dict[str, str | None]:
        """Validate parameter types and defaults; returns name -> type (None if the type is
        unknown, which was reported; uses of such a parameter are not reported again)."""
        typed: dict[str, str | None] = {}
        for param in params:
            type_name = param.type.text
            if type_name not in VALUE_TYPES:
                self._error(
                    env,
                    codes.UNKNOWN_TYPE,
                    f"'{type_name}' is not a type",
                    param.type.span,
                    hint=did_you_mean(type_name, VALUE_TYPES)
                    or f"types are {', '.join(VALUE_TYPES)}",
                )
                typed[param.name.text] = None  # known, so its uses are not reported again
                continue
            if param.name.text in typed:
                self._error(
                    env,
                    codes.DUPLICATE_NAME,
                    f"parameter '{param.name.text}' is declared twice",
                    param.name.span,
                )
            typed[param.name.text] = type_name
            if param.default is not None and self.expect(
                param.default, Env(env.scope), type_name, "the default value"
            ):
                self.require_constant(param.default, Env(env.scope), "a default value")
        return typed

    # ------------------------------------------------------------------ checking

    def expect(self, expr: s.Expr, env: Env, expected: str, what: str) -> bool:
        """Check that `expr` has type `expected`; report a mismatch with `what` in words."""
        found = self.type_of(expr, env)
        if found is None:
            return False
        if found == expected:
            return True
        if found == "number" and expected in PHYSICAL_TYPES and isinstance(expr, s.Number):
            self._error(
                env,
                codes.MISSING_UNIT,
                f"{what} must be {describe(expected)}, but this number has no unit",
                expr.span,
                hint=f"write the unit: {_format_number(expr.value)} {_unit_for(expected)}",
                fix=_unit_fix(expr, expected),
            )
            return False
        self._error(
            env,
            codes.TYPE_MISMATCH,
            f"{what} must be {describe(expected)}, not {describe(found)}",
            _span_of(expr),
        )
        return False

    def type_of(self, expr: s.Expr, env: Env) -> str | None:
        """The type of `expr`, or None after reporting why it has none."""
        if isinstance(expr, (s.Number, s.Quantity)) and not math.isfinite(expr.value):
            self._error(
                env,
                codes.NOT_FINITE,
                "this number is too large for bnet to compute with",
                expr.span,
                notes=[f"numbers must stay below {sys.float_info.max:.3g}"],
            )
            return None
        if isinstance(expr, s.Number):
            return "number"
        if isinstance(expr, s.Quantity):
            return UNITS[expr.unit][0]
        if isinstance(expr, s.Bool):
            return "bool"
        if isinstance(expr, s.String):
            self._error(env, codes.TYPE_MISMATCH, "a string cannot be used here", expr.span)
            return None
        if isinstance(expr, s.Ref):
            return self._type_of_ref(expr, env)
        if isinstance(expr, s.Call):
            return self._type_of_call(expr, env)
        if isinstance(expr, s.Unary):
            return self._type_of_unary(expr, env)
        if isinstance(expr, s.Binary):
            return self._type_of_binary(expr, env)
        self._error(env, codes.TYPE_MISMATCH, "a value was expected here", _span_of(expr))
        return None

    def _type_of_ref(self, ref: s.Ref, env: Env) -> str | None:
        if len(ref.parts) == 1 and ref.parts[0].text in env.params:
            return env.params[ref.parts[0].text]
        symbol = self.resolve(ref, env)
        if symbol is None:
            return None
        if symbol.kind == "sensor":
            decl = symbol.decl
            assert isinstance(decl, s.SensorDecl)
            if decl.params:
                self._error(
                    env,
                    codes.BAD_ARGUMENTS,
                    f"sensor '{ref.text}' needs {len(decl.params)} argument(s)",
                    ref.span,
                    related=[Related(symbol.location, "declared here")],
                    hint=f"write {ref.text}({', '.join(p.name.text for p in decl.params)})",
                )
                return None
            return decl.result_type.text
        if symbol.kind == "predicate":
            decl_p = symbol.decl
            assert isinstance(decl_p, s.PredicateDecl)
            if decl_p.params:
                self._error(
                    env,
                    codes.BAD_ARGUMENTS,
                    f"predicate '{ref.text}' needs {len(decl_p.params)} argument(s)",
                    ref.span,
                    related=[Related(symbol.location, "declared here")],
                )
                return None
            return "bool"
        if symbol.kind in ("target", "posture", "user", "task"):
            return symbol.kind
        self._wrong_kind(symbol, ref, env, "a value")
        return None

    def resolve(self, ref: s.Ref, env: Env) -> Symbol | None:
        if len(ref.parts) == 1 and ref.parts[0].text not in env.params:
            symbol = env.scope.lookup(ref.parts[0].text)
            if symbol is None:
                self.program.report_undefined(env.scope, ref.parts[0], tuple(env.params))
                return None
        return self.program.resolve(env.scope, ref)

    def _wrong_kind(self, symbol: Symbol, ref: s.Ref, env: Env, wanted: str) -> None:
        self._error(
            env,
            codes.WRONG_KIND,
            f"'{ref.text}' is a {symbol.kind}, but {wanted} is needed here",
            ref.span,
            related=[Related(symbol.location, f"the {symbol.kind} is declared here")],
        )
        return None

    def _type_of_call(self, call: s.Call, env: Env) -> str | None:
        symbol = self.resolve(call.callee, env)
        if symbol is None:
            return None
        decl = symbol.decl
        if not isinstance(decl, (s.SensorDecl, s.PredicateDecl)):
            self._wrong_kind(symbol, call.callee, env, "a sensor or predicate")
            return None
        if (
            self.bind_arguments(
                call, decl.params, env, f"{symbol.kind} '{call.callee.text}'", symbol
            )
            is None
        ):
            return None
        return decl.result_type.text if isinstance(decl, s.SensorDecl) else "bool"

    def bind_arguments(
        self,
        call: s.Call,
        params: tuple[s.Param, ...],
        env: Env,
        callee: str,
        symbol: Symbol | None = None,
        *,
        check_types: bool = True,
    ) -> dict[str, s.Expr] | None:
        """Match a call's positional and named arguments to parameters, then check types.

        Returns parameter name -> argument expression (defaults are not filled in)."""
        by_name = {param.name.text: param for param in params}
        bound: dict[str, s.Expr] = {}
        ok = True
        related = [Related(symbol.location, "declared here")] if symbol else []
        positional_allowed = True
        for index, arg in enumerate(call.args):
            if arg.name is None:
                if not positional_allowed:
                    self._error(
                        env,
                        codes.BAD_ARGUMENTS,
                        "a positional argument cannot follow a named one",
                        arg.span,
                    )
                    ok = False
                    continue
                if index >= len(params):
                    self._error(
                        env,
                        codes.BAD_ARGUMENTS,
                        f"{callee} takes {len(params)} argument(s), but {len(call.args)} "
                        "were given",
                        arg.span,
                        related=related,
                    )
                    ok = False
                    break
                bound[params[index].name.text] = arg.value
                continue
            positional_allowed = False
            name = arg.name.text
            if name not in by_name:
                self._error(
                    env,
                    codes.BAD_ARGUMENTS,
                    f"{callee} has no parameter '{name}'",
                    arg.name.span,
                    related=related,
                    hint=did_you_mean(name, by_name)
                    or f"its parameters are: {', '.join(by_name) or 'none'}",
                )
                ok = False
                continue
            if name in bound:
                self._error(
                    env, codes.BAD_ARGUMENTS, f"argument '{name}' is given twice", arg.name.span
                )
                ok = False
                continue
            bound[name] = arg.value
        for param in params:
            if param.name.text not in bound and param.default is None and ok:
                self._error(
                    env,
                    codes.BAD_ARGUMENTS,
                    f"{callee} needs a value for '{param.name.text}'",
                    call.span,
                    related=related,
                )
                ok = False
        if check_types:
            for param in params:
                if param.name.text in bound and param.type.text in VALUE_TYPES:
                    ok &= self.expect(
                        bound[param.name.text],
                        env,
                        param.type.text,
                        f"argument '{param.name.text}'",
                    )
        return bound if ok else None

    def _type_of_unary(self, expr: s.Unary, env: Env) -> str | None:
        operand = self.type_of(expr.operand, env)
        if operand is None:
            return None
        if expr.op == "not":
            if operand != "bool":
                self._error(
                    env,
                    codes.TYPE_MISMATCH,
                    f"'not' needs a condition, not {describe(operand)}",
                    _span_of(expr.operand),
                )
                return None
            return "bool"
        if operand not in NUMERIC_TYPES:
            self._error(env, codes.TYPE_MISMATCH, f"cannot negate {describe(operand)}", expr.span)
            return None
        return operand

    def _type_of_binary(self, expr: s.Binary, env: Env) -> str | None:
        left = self.type_of(expr.left, env)
        right = self.type_of(expr.right, env)
        if left is None or right is None:
            return None
        op = expr.op
        if op in ("and", "or"):
            for side, side_type in ((expr.left, left), (expr.right, right)):
                if side_type != "bool":
                    self._error(
                        env,
                        codes.TYPE_MISMATCH,
                        f"'{op}' joins conditions, but this is {describe(side_type)}",
                        _span_of(side),
                    )
                    return None
            return "bool"
        if op in COMPARISONS:
            if left != right:
                self._mismatch(expr, env, left, right)
                return None
            if op in ORDERED and left not in NUMERIC_TYPES:
                self._error(
                    env,
                    codes.TYPE_MISMATCH,
                    f"'{op}' compares numbers and quantities, not {describe(left)}",
                    expr.span,
                )
                return None
            return "bool"
        if left not in NUMERIC_TYPES or right not in NUMERIC_TYPES:
            bad = left if left not in NUMERIC_TYPES else right
            self._error(
                env, codes.TYPE_MISMATCH, f"cannot do arithmetic on {describe(bad)}", expr.span
            )
            return None
        if op in ("+", "-"):
            if left == right:
                return left
            self._mismatch(expr, env, left, right)
            return None
        if op == "*":
            if left == "number" or right == "number":
                return right if left == "number" else left
            self._error(
                env,
                codes.TYPE_MISMATCH,
                f"cannot multiply {describe(left)} by {describe(right)}: "
                "bnet has no compound units",
                expr.span,
            )
            return None
        if right == "number":
            return left
        if left == right:
            return "number"
        self._error(
            env,
            codes.TYPE_MISMATCH,
            f"cannot divide {describe(left)} by {describe(right)}",
            expr.span,
        )
        return None

    def _mismatch(self, expr: s.Binary, env: Env, left: str, right: str) -> None:
        number_side = None
        if left == "number" and right in PHYSICAL_TYPES and isinstance(expr.left, s.Number):
            number_side, unit_type = expr.left, right
        elif right == "number" and left in PHYSICAL_TYPES and isinstance(expr.right, s.Number):
            number_side, unit_type = expr.right, left
        if number_side is not None:
            self._error(
                env,
                codes.MISSING_UNIT,
                f"this number is compared with {describe(unit_type)} but has no unit",
                number_side.span,
                hint=f"write {_format_number(number_side.value)} {_unit_for(unit_type)}",
                fix=_unit_fix(number_side, unit_type),
            )
            return None
        self._error(
            env,
            codes.TYPE_MISMATCH,
            f"'{expr.op}' needs both sides of one type, but they are "
            f"{describe(left)} and {describe(right)}",
            expr.span,
        )
        return None

    # ------------------------------------------------------------------ constants

    def constant(self, expr: s.Expr, bindings: Bindings) -> float | bool | str:
        """Fold an expression that names no sensor to its SI value (or entity name).

        Assumes the expression type-checked.  Raises NotConstant for sensor readings;
        `require_constant` reports those first."""
        # A literal, as most constants are, folds without building its IR value first.
        if isinstance(expr, (s.Number, s.Bool)):
            return expr.value
        if isinstance(expr, s.Quantity):
            return expr.value * UNITS[expr.unit][1]
        return fold(self.lower(expr, bindings))

    def sensor_reading(self, expr: s.Value, env: Env) -> s.Ref | s.Call | None:
        """The first use of a sensor or predicate in `expr`: values known only while the
        robot runs.  Parameters do not count; the compiler binds them to constants."""
        if isinstance(expr, s.Ref):
            if len(expr.parts) == 1 and expr.parts[0].text in env.params:
                return None
            symbol = self.program.resolve(env.scope, expr, report=False)
            return expr if symbol is not None and symbol.kind in ("sensor", "predicate") else None
        if isinstance(expr, s.Call):
            symbol = self.program.resolve(env.scope, expr.callee, report=False)
            if symbol is not None and symbol.kind in ("sensor", "predicate"):
                return expr
            return next(
                (found for arg in expr.args if (found := self.sensor_reading(arg.value, env))),
                None,
            )
        if isinstance(expr, s.Unary):
            return self.sensor_reading(expr.operand, env)
        if isinstance(expr, s.Binary):
            return self.sensor_reading(expr.left, env) or self.sensor_reading(expr.right, env)
        if isinstance(expr, s.Point):
            return self.sensor_reading(expr.x, env) or self.sensor_reading(expr.y, env)
        return None

    def require_constant(self, expr: s.Value, env: Env, what: str) -> bool:
        """Report `expr` if it reads a sensor: `what` must be fixed when the program compiles.

        An expression of constants alone is also folded here, so that an overflow or a
        division by zero is reported rather than written into the IR."""
        reading = self.sensor_reading(expr, env)
        if reading is None:
            if isinstance(expr, s.Point | s.Props | s.ListValue) or _names_a_parameter(expr, env):
                return True
            value = self.constant(expr, Bindings(env.scope))
            if isinstance(value, float) and not math.isfinite(value):
                self._error(
                    env,
                    codes.NOT_FINITE,
                    f"{what} is {'infinite' if math.isinf(value) else 'not a number'} "
                    "when it is computed",
                    _span_of(expr),
                    hint="check for a division by zero or a huge number",
                )
                return False
            return True
        name = (reading.callee if isinstance(reading, s.Call) else reading).text
        self._error(
            env,
            codes.NOT_CONSTANT,
            f"{what} must be a constant, but '{name}' changes while the robot runs",
            _span_of(reading),
            hint="write a fixed value, like 0.5 m or 2 s; sensors belong in preconditions "
            "and goals",
        )
        return False

    # ------------------------------------------------------------------ lowering

    def lower(self, expr: s.Expr, bindings: Bindings) -> ir.Expr:
        """`expr` as IR, parameters replaced by their bound values and predicates inlined."""
        if isinstance(expr, s.Number):
            return ir.Const(type="number", value=expr.value)
        if isinstance(expr, s.Quantity):
            type_name, factor = UNITS[expr.unit]
            return ir.Const(type=value_type(type_name), value=expr.value * factor)
        if isinstance(expr, s.Bool):
            return ir.Const(type="bool", value=expr.value)
        if isinstance(expr, s.Ref):
            if len(expr.parts) == 1 and expr.parts[0].text in bindings.values:
                return bindings.values[expr.parts[0].text]
            symbol = self.program.resolve(bindings.scope, expr)
            assert symbol is not None
            decl = symbol.decl
            if isinstance(decl, s.SensorDecl):
                return ir.SensorRead(type=value_type(decl.result_type.text), name=symbol.name)
            if isinstance(decl, s.PredicateDecl):
                return self.lower(decl.body, Bindings(symbol.module))
            return ir.Entity(type=value_type(symbol.kind), name=symbol.name)
        if isinstance(expr, s.Call):
            symbol = self.program.resolve(bindings.scope, expr.callee)
            assert symbol is not None
            callee = symbol.decl
            assert isinstance(callee, (s.SensorDecl, s.PredicateDecl))
            args = self.argument_values(expr, callee.params, bindings)
            if isinstance(callee, s.SensorDecl):
                return ir.SensorRead(
                    type=value_type(callee.result_type.text),
                    name=symbol.name,
                    args=tuple(args.values()),
                )
            return self.lower(callee.body, Bindings(symbol.module, args))
        if isinstance(expr, s.Unary):
            operand = self.lower(expr.operand, bindings)
            if expr.op == "not":
                return ir.Not(operand=operand)
            return ir.Negate(type=ir_type(operand), operand=operand)
        assert isinstance(expr, s.Binary)
        left = self.lower(expr.left, bindings)
        right = self.lower(expr.right, bindings)
        if expr.op in ("and", "or"):
            flat: list[ir.Expr] = []
            group: type[ir.AllOf | ir.AnyOf] = ir.AllOf if expr.op == "and" else ir.AnyOf
            for side in (left, right):
                flat.extend(side.operands if isinstance(side, group) else (side,))
            return group(operands=tuple(flat))
        if expr.op in COMPARISONS:
            op = cast("Literal['<', '<=', '>', '>=', '==', '!=']", expr.op)
            return ir.Compare(op=op, left=left, right=right)
        assert expr.op in ARITHMETIC
        arith = cast("Literal['+', '-', '*', '/']", expr.op)
        return ir.Arith(type=_arith_type(arith, left, right), op=arith, left=left, right=right)

    def argument_values(
        self,
        call: s.Call,
        params: tuple[s.Param, ...],
        bindings: Bindings,
    ) -> dict[str, ir.Expr]:
        """Each parameter's lowered argument, defaults filled in, in declaration order."""
        given: dict[str, s.Expr] = {}
        for index, arg in enumerate(call.args):
            name = arg.name.text if arg.name is not None else params[index].name.text
            given[name] = arg.value
        values: dict[str, ir.Expr] = {}
        for param in params:
            if param.name.text in given:
                values[param.name.text] = self.lower(given[param.name.text], bindings)
            else:
                assert param.default is not None
                values[param.name.text] = self.lower(param.default, Bindings(bindings.scope))
        return values


def _names_a_parameter(expr: s.Value, env: Env) -> bool:
    """Whether `expr` refers to a parameter (bound, and so foldable, only per instance)."""
    if isinstance(expr, s.Ref):
        return len(expr.parts) == 1 and expr.parts[0].text in env.params
    if isinstance(expr, s.Call):
        return any(_names_a_parameter(arg.value, env) for arg in expr.args)
    if isinstance(expr, s.Unary):
        return _names_a_parameter(expr.operand, env)
    if isinstance(expr, s.Binary):
        return _names_a_parameter(expr.left, env) or _names_a_parameter(expr.right, env)
    return False


class NotConstant(Exception):
    """The expression reads a sensor, so it has no value at compile time."""


def fold(expr: ir.Expr) -> Value:
    """The value of an expression that reads no sensor; raises NotConstant for one that does."""
    match expr:
        case ir.Const():
            return expr.value
        case ir.Entity():
            return expr.name
        case ir.Negate():
            return -_number(fold(expr.operand))
        case ir.Not():
            return not fold(expr.operand)
        case ir.Arith():
            left, right = _number(fold(expr.left)), _number(fold(expr.right))
            if expr.op == "+":
                return left + right
            if expr.op == "-":
                return left - right
            if expr.op == "*":
                return left * right
            return math.inf if right == 0 else left / right
        case ir.Compare():
            return COMPARE[expr.op](fold(expr.left), fold(expr.right))
        case ir.AllOf():
            return all(fold(operand) for operand in expr.operands)
        case ir.AnyOf():
            return any(fold(operand) for operand in expr.operands)
    raise NotConstant


def _number(value: Value) -> float:
    assert not isinstance(value, str), value  # the checks allow arithmetic on numbers only
    return value


def constant_truth(expr: ir.Expr) -> bool | None:
    """True or False if the condition is the same whatever the sensors say, else None."""
    try:
        return bool(fold(expr))
    except NotConstant:
        return None


def _arith_type(op: str, left: ir.Expr, right: ir.Expr) -> ir.ValueType:
    left_type, right_type = ir_type(left), ir_type(right)
    if op in ("+", "-"):
        return left_type
    if op == "*":
        return right_type if left_type == "number" else left_type
    return "number" if left_type == right_type else left_type


def _span_of(node: s.Expr | s.Value) -> s.Span:
    span: s.Span = node.span
    return span


def _format_number(value: float) -> str:
    return f"{value:g}"


def _unit_fix(number: s.Number, type_name: str) -> Fix:
    line, column = number.span.end_line, number.span.end_column
    end = s.Span(line, column, line, column)
    unit = _unit_for(type_name)
    return Fix(end, f" {unit}", f"write the unit: {unit}")


def _unit_for(type_name: str) -> str:
    return {"length": "m", "time": "s", "angle": "deg", "speed": "m/s"}[type_name]
