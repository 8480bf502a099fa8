"""IR expressions (preconditions and goals) compiled into one vectorised table.

Every condition the program can ask about is a row.  Most are literals over *atoms* of the
form `sensor <op> constant` (or their and/or combinations), which evaluate for all rows at
once as numpy array operations on the sensor vector; anything richer falls back to a small
interpreter, evaluated per condition.
"""

from __future__ import annotations

import operator
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from bnet import ir

from .errors import ProgramError
from .sensors import SensorKey

_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}
_NEGATE = {"<": ">=", "<=": ">", ">": "<=", ">=": "<", "==": "!=", "!=": "=="}
_COMPARE: dict[str, Callable] = {
    "<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge,
    "==": operator.eq, "!=": operator.ne,
}  # fmt: skip
_ARITH: dict[str, Callable] = {
    "+": operator.add, "-": operator.sub, "*": operator.mul, "/": operator.truediv,
}  # fmt: skip


def sensor_keys(expr: ir.Expr) -> Iterator[SensorKey]:
    """Every sensor predicate instance an expression reads."""
    if isinstance(expr, ir.SensorRead):
        yield sensor_key(expr)
        for arg in expr.args:
            yield from sensor_keys(arg)
    elif isinstance(expr, ir.Compare | ir.Arith):
        yield from sensor_keys(expr.left)
        yield from sensor_keys(expr.right)
    elif isinstance(expr, ir.Negate | ir.Not):
        yield from sensor_keys(expr.operand)
    elif isinstance(expr, ir.AllOf | ir.AnyOf):
        for operand in expr.operands:
            yield from sensor_keys(operand)


def sensor_key(read: ir.SensorRead) -> SensorKey:
    args = []
    for arg in read.args:
        if not isinstance(arg, ir.Entity):
            raise ProgramError(
                f"sensor {read.name!r} is given a computed argument; the runtime only "
                "supports named entities (targets) as sensor arguments"
            )
        args.append(arg.name)
    return read.name, tuple(args)


@dataclass(frozen=True, slots=True)
class _Atom:
    column: int
    op: str
    threshold: float


_Literal = tuple[_Atom, bool]  # (atom, negated)


def _constant(expr: ir.Expr) -> float | None:
    """The numeric value of a constant sub-expression, folded; None if it reads a sensor."""
    if isinstance(expr, ir.Const):
        return float(expr.value)
    if isinstance(expr, ir.Negate):
        value = _constant(expr.operand)
        return None if value is None else -value
    if isinstance(expr, ir.Arith):
        left, right = _constant(expr.left), _constant(expr.right)
        if left is None or right is None or (expr.op == "/" and right == 0):
            return None
        return float(_ARITH[expr.op](left, right))
    return None


class _Lowering:
    """Turns an expression into ("and" | "or", literals), or None when it is not that simple."""

    def __init__(self, columns: dict[SensorKey, int]) -> None:
        self.columns = columns

    def literal(self, expr: ir.Expr) -> _Literal | None:
        if isinstance(expr, ir.Const) and isinstance(expr.value, bool):
            return _Atom(0, "!=", 0.0), not expr.value  # column 0 is the constant 1.0
        if isinstance(expr, ir.SensorRead) and expr.type == "bool":
            return _Atom(self.columns[sensor_key(expr)], "!=", 0.0), False
        if isinstance(expr, ir.Compare):
            left, right = expr.left, expr.right
            if isinstance(left, ir.SensorRead) and (value := _constant(right)) is not None:
                return _Atom(self.columns[sensor_key(left)], expr.op, value), False
            if isinstance(right, ir.SensorRead) and (value := _constant(left)) is not None:
                return _Atom(self.columns[sensor_key(right)], _FLIP[expr.op], value), False
            return None
        if isinstance(expr, ir.Not):
            inner = self.literal(expr.operand)
            if inner is None:
                return None
            atom, negated = inner
            return atom, not negated
        return None

    def lower(self, expr: ir.Expr) -> tuple[str, list[_Literal]] | None:
        single = self.literal(expr)
        if single is not None:
            return "and", [single]
        if isinstance(expr, ir.Not) and isinstance(expr.operand, ir.AllOf | ir.AnyOf):
            inner = self.lower(expr.operand)
            if inner is None:
                return None
            inner_mode, inner_literals = inner
            # De Morgan: not (a and b) == (not a) or (not b)
            negated = [(a, not n) for a, n in inner_literals]
            return ("or" if inner_mode == "and" else "and"), negated
        if isinstance(expr, ir.AllOf | ir.AnyOf):
            mode = "and" if isinstance(expr, ir.AllOf) else "or"
            literals: list[_Literal] = []
            for operand in expr.operands:
                inner = self.lower(operand)
                if inner is None:
                    return None
                inner_mode, inner_literals = inner
                if inner_mode != mode and len(inner_literals) > 1:
                    return None
                literals.extend(inner_literals)
            if not literals:  # all() of nothing is true, any() of nothing is false
                return "and", [(_Atom(0, "!=", 0.0), mode == "or")]
            return mode, literals
        return None


Value = float | bool | str
"""What an expression evaluates to: a number, a truth value, or an entity's name."""


def interpret(expr: ir.Expr, vector: np.ndarray, columns: dict[SensorKey, int]) -> Value:
    """The value of any expression on a sensor vector (the slow path)."""
    if isinstance(expr, ir.Const):
        return expr.value
    if isinstance(expr, ir.Entity):
        return expr.name
    if isinstance(expr, ir.SensorRead):
        value = float(vector[columns[sensor_key(expr)]])
        return value != 0.0 if expr.type == "bool" else value
    if isinstance(expr, ir.Compare):
        left = interpret(expr.left, vector, columns)
        right = interpret(expr.right, vector, columns)
        return bool(_COMPARE[expr.op](left, right))
    if isinstance(expr, ir.Arith):
        left = _number(interpret(expr.left, vector, columns), expr)
        right = _number(interpret(expr.right, vector, columns), expr)
        if expr.op == "/" and right == 0:
            return float("inf") if left > 0 else float("-inf") if left < 0 else float("nan")
        return _ARITH[expr.op](left, right)
    if isinstance(expr, ir.Negate):
        return -_number(interpret(expr.operand, vector, columns), expr)
    if isinstance(expr, ir.Not):
        return not interpret(expr.operand, vector, columns)
    if isinstance(expr, ir.AllOf):
        return all(interpret(o, vector, columns) for o in expr.operands)
    if isinstance(expr, ir.AnyOf):
        return any(interpret(o, vector, columns) for o in expr.operands)
    raise ProgramError(f"the runtime cannot evaluate expression kind {expr.kind!r}")


def _number(value: Value, expr: ir.Expr) -> float:
    """`value` as an operand of arithmetic (the compiler's type check makes it one)."""
    if isinstance(value, str):
        raise ProgramError(f"{expr.kind!r} needs numbers, got the entity {value!r}")
    return value


class ConditionTable:
    """All conditions of a program; `evaluate(vector)` gives one bool per row."""

    def __init__(self, columns: dict[SensorKey, int]) -> None:
        self._columns = columns
        self._rows: dict[ir.Expr, int] = {}  # equal conditions share one row
        self._atoms: dict[_Atom, int] = {}
        self._lowered: list[tuple[str, list[tuple[int, bool]]] | None] = []
        self._fallback: list[tuple[int, ir.Expr]] = []
        self._frozen = False

    def add(self, expr: ir.Expr) -> int:
        """The row of `expr` (added if new).  All rows must be added before `freeze`."""
        if self._frozen:
            raise RuntimeError("ConditionTable.add after freeze")
        if expr in self._rows:
            return self._rows[expr]
        row = len(self._lowered)
        self._rows[expr] = row
        lowered = _Lowering(self._columns).lower(expr)
        if lowered is None:
            self._lowered.append(None)
            self._fallback.append((row, expr))
        else:
            mode, literals = lowered
            atoms = self._atoms
            indexed = [(atoms.setdefault(atom, len(atoms)), neg) for atom, neg in literals]
            self._lowered.append((mode, indexed))
        return row

    def extend(self, exprs: Iterable[ir.Expr]) -> list[int]:
        return [self.add(expr) for expr in exprs]

    def __len__(self) -> int:
        return len(self._lowered)

    def freeze(self) -> None:
        """Build the arrays the vectorised evaluation runs on."""
        self._frozen = True
        atoms = sorted(self._atoms, key=self._atoms.__getitem__)
        self._atom_column = np.array([a.column for a in atoms], dtype=np.intp)
        self._atom_threshold = np.array([a.threshold for a in atoms], dtype=float)
        ops = np.array([a.op for a in atoms], dtype=object)
        self._op_groups = [
            (_COMPARE[op], np.flatnonzero(ops == op)) for op in _COMPARE if np.any(ops == op)
        ]
        self._single_op = len(self._op_groups) == 1
        groups: dict[str, tuple[list[int], list[int], list[bool], list[int]]] = {
            "and": ([], [], [], []), "or": ([], [], [], []),
        }  # fmt: skip
        for row, lowered in enumerate(self._lowered):
            if lowered is None:
                continue
            mode, literals = lowered
            rows, starts, negations, atom_indices = groups[mode]
            rows.append(row)
            starts.append(len(atom_indices))
            atom_indices.extend(index for index, _ in literals)
            negations.extend(negated for _, negated in literals)
        self._groups = []
        # The common case — every row a single literal, in row order, nothing interpreted —
        # is one gather and one xor.
        self._direct: tuple[np.ndarray, np.ndarray] | None = None
        rows, starts, negations, atom_indices = groups["and"]
        if (
            not self._fallback
            and not groups["or"][0]
            and len(atom_indices) == len(rows)
            and (rows == list(range(len(self._lowered))))
        ):
            self._direct = (np.array(atom_indices, dtype=np.intp), np.array(negations, dtype=bool))
        for mode, (rows, starts, negations, atom_indices) in groups.items():
            if not rows:
                continue
            reduce = np.logical_and if mode == "and" else np.logical_or
            self._groups.append(
                (
                    reduce,
                    np.array(rows, dtype=np.intp),
                    np.array(starts, dtype=np.intp),
                    np.array(atom_indices, dtype=np.intp),
                    np.array(negations, dtype=bool),
                    len(atom_indices) == len(rows),  # every row a single literal
                )
            )

    def evaluate(self, vector: np.ndarray) -> np.ndarray:
        atoms = self._atom_values(vector) if self._atoms else None
        if self._direct is not None and atoms is not None:
            atom_index, negations = self._direct
            return atoms[atom_index] ^ negations
        out = np.empty(len(self._lowered), dtype=bool)
        if atoms is not None:
            for reduce, rows, starts, atom_index, negations, singles in self._groups:
                literals = atoms[atom_index] ^ negations
                out[rows] = literals if singles else reduce.reduceat(literals, starts)
        for row, expr in self._fallback:
            out[row] = bool(interpret(expr, vector, self._columns))
        return out

    def _atom_values(self, vector: np.ndarray) -> np.ndarray:
        values = vector[self._atom_column]
        if self._single_op:
            compare, _ = self._op_groups[0]
            return compare(values, self._atom_threshold)
        atoms = np.empty(values.shape, dtype=bool)
        for compare, index in self._op_groups:
            atoms[index] = compare(values[index], self._atom_threshold[index])
        return atoms


def collect_keys(exprs: Sequence[ir.Expr]) -> list[SensorKey]:
    keys: dict[SensorKey, None] = {}  # a dict keeps first-seen order and dedups in O(1)
    for expr in exprs:
        for key in sensor_keys(expr):
            keys.setdefault(key)
    return list(keys)
