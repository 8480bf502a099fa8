"""Lower: instantiate what the tasks use into the IR, starting from the tasks.

Runs only on a program without errors, so it asserts instead of reporting.
"""

from __future__ import annotations

import hashlib
from collections import Counter
from collections.abc import Generator, Iterable, Iterator
from pathlib import Path
from typing import cast

from bnet import ir
from bnet.compiler.context import Context
from bnet.compiler.expressions import Bindings, fold
from bnet.compiler.fusions import FusionShape, dense_table
from bnet.compiler.networks import NetworkShape, TaskShape
from bnet.compiler.scope import ModuleScope, Symbol
from bnet.compiler.walks import Frame, run_frames
from bnet.dsl import syntax as s


def _format_value(value: ir.Const | ir.Entity) -> str:
    if isinstance(value, ir.Entity):
        return value.name
    if isinstance(value.value, bool):
        return "true" if value.value else "false"
    return f"{value.value:g}"


class Lowering:
    def __init__(
        self,
        ctx: Context,
        fusions: dict[Symbol, FusionShape],
        networks: dict[Symbol, NetworkShape],
    ) -> None:
        self.ctx = ctx
        self.expressions = ctx.expressions
        self.fusion_shapes = fusions
        self.network_shapes = networks
        self.behaviors: dict[str, ir.Behavior] = {}
        self.fusions: dict[str, ir.Fusion] = {}
        self.networks: dict[str, ir.Network] = {}
        self.schemas: dict[str, ir.SchemaSignature] = {}
        self.sensors: dict[str, ir.SensorSignature] = {}
        self.prefixes = _module_prefixes(ctx.program.modules.values(), ctx.program.main)

    # ------------------------------------------------------------------ instances

    def _arguments(
        self, use: s.Use, symbol: Symbol, bindings: Bindings
    ) -> dict[str, ir.Const | ir.Entity]:
        call = use if isinstance(use, s.Call) else s.Call(use, (), use.span)
        lowered = self.expressions.argument_values(call, symbol.decl.params, bindings)
        values: dict[str, ir.Const | ir.Entity] = {}
        for param in symbol.decl.params:
            expr = lowered[param.name.text]
            if isinstance(expr, (ir.Const, ir.Entity)):
                values[param.name.text] = expr
            else:
                value = fold(expr)
                assert not isinstance(value, str)  # an entity lowers to ir.Entity
                values[param.name.text] = ir.Const(type=param.type.text, value=value)
        return values

    def _resolve(self, scope: ModuleScope, ref: s.Ref) -> Symbol:
        symbol = self.ctx.program.resolve(scope, ref)
        assert symbol is not None  # lowering runs on programs without errors
        return symbol

    def _instance_id(self, symbol: Symbol, args: dict[str, ir.Const | ir.Entity]) -> str:
        prefix = symbol.name
        if symbol.module in self.prefixes:
            prefix = f"{self.prefixes[symbol.module]}.{symbol.name}"
        if not symbol.decl.params:
            return prefix
        return f"{prefix}({', '.join(_format_value(value) for value in args.values())})"

    def behavior(self, use: s.Use, bindings: Bindings) -> str:
        callee = use.callee if isinstance(use, s.Call) else use
        symbol = self._resolve(bindings.scope, callee)
        args = self._arguments(use, symbol, bindings)
        identifier = self._instance_id(symbol, args)
        if identifier in self.behaviors:
            return identifier
        decl: s.BehaviorDecl = symbol.decl
        inner = Bindings(symbol.module, args)
        schema = self._resolve(symbol.module, decl.call.callee)
        schema_args = self.expressions.argument_values(decl.call, schema.decl.params, inner)
        params = {name: fold(value) for name, value in schema_args.items()}
        precondition = ir.TRUE if decl.when is None else self.expressions.lower(decl.when, inner)
        self._note_schema(schema)
        self._note_sensors(precondition)
        self.behaviors[identifier] = ir.Behavior(
            id=identifier,
            schema=schema.name,
            params=dict(sorted(params.items())),
            precondition=precondition,
        )
        return identifier

    def fusion(self, symbol: Symbol, args: dict[str, ir.Const | ir.Entity]) -> str:
        identifier = self._instance_id(symbol, args)
        if identifier in self.fusions:
            return identifier
        shape = self.fusion_shapes[symbol]
        bindings = Bindings(symbol.module, args)
        behaviors = tuple(self.behavior(use, bindings) for use in shape.uses.items)
        goal = self.expressions.lower(shape.goal.condition, bindings)
        self._note_sensors(goal)
        self.fusions[identifier] = ir.Fusion(
            id=identifier,
            behaviors=behaviors,
            weights=dense_table(shape.rows, len(behaviors)),
            goal=goal,
        )
        return identifier

    def network(self, identifier: str, shape: NetworkShape, bindings: Bindings) -> str:
        return run_frames(self._network_frame(identifier, shape, bindings))

    def _network_frame(
        self, identifier: str, shape: NetworkShape, bindings: Bindings
    ) -> Generator[Frame, str, str]:
        """Lower one network, its child networks first, depth-first in step order."""
        if identifier in self.networks:
            return identifier
        nodes = []
        for index, step in enumerate(shape.steps):
            args = self._arguments(step.use, step.symbol, bindings)
            if step.symbol.kind == "network":
                child_id = yield self._network_frame(
                    self._instance_id(step.symbol, args),
                    self.network_shapes[step.symbol],
                    Bindings(step.symbol.module, args),
                )
                reference = ir.MetabehaviorRef(kind="network", id=child_id)
            else:
                reference = ir.MetabehaviorRef(kind="fusion", id=self.fusion(step.symbol, args))
            nodes.append(
                ir.Node(
                    index=index,
                    label=step.label if step.named else _step_label(step.use, args),
                    metabehavior=reference,
                )
            )
        goal = None
        if shape.goal is not None:
            goal = self.expressions.lower(shape.goal.condition, bindings)
            self._note_sensors(goal)
        self.networks[identifier] = ir.Network(
            id=identifier,
            nodes=tuple(nodes),
            links=tuple(ir.Link(source=a, target=b, kind=kind) for a, b, kind in shape.links),
            goal=goal,
        )
        return identifier

    def task(self, scope: ModuleScope, decl: s.TaskDecl, shape: TaskShape) -> ir.Task:
        network = self.network(f"task:{decl.name.text}", shape.network, Bindings(scope))
        return ir.Task(
            id=decl.name.text,
            title=decl.title.value if decl.title else decl.name.text,
            priority=shape.priority,
            network=network,
            idle=shape.idle,
        )

    # ------------------------------------------------------------------ signatures

    def _note_schema(self, schema: Symbol) -> None:
        decl: s.SchemaDecl = schema.decl
        if schema.name in self.schemas:
            return
        params = []
        for param in decl.params:
            default = None
            if param.default is not None:
                default = fold(self.expressions.lower(param.default, Bindings(schema.module)))
            params.append(
                ir.ParamSignature(
                    name=param.name.text,
                    type=cast("ir.ValueType", param.type.text),
                    default=default,
                )
            )
        self.schemas[schema.name] = ir.SchemaSignature(name=schema.name, params=tuple(params))

    def _note_sensors(self, expr: ir.Expr) -> None:
        for read in _sensor_reads(expr):
            if read.name not in self.sensors:
                self.sensors[read.name] = ir.SensorSignature(
                    name=read.name,
                    params=tuple(_arg_type(arg) for arg in read.args),
                    type=read.type,
                )


def _arg_type(expr: ir.Expr) -> ir.ValueType:
    return "bool" if isinstance(expr, (ir.Compare, ir.AllOf, ir.AnyOf, ir.Not)) else expr.type


def _sensor_reads(expr: ir.Expr) -> Iterator[ir.SensorRead]:
    if isinstance(expr, ir.SensorRead):
        yield expr
        for arg in expr.args:
            yield from _sensor_reads(arg)
    elif isinstance(expr, (ir.Compare, ir.Arith)):
        yield from _sensor_reads(expr.left)
        yield from _sensor_reads(expr.right)
    elif isinstance(expr, (ir.AllOf, ir.AnyOf)):
        for operand in expr.operands:
            yield from _sensor_reads(operand)
    elif isinstance(expr, (ir.Not, ir.Negate)):
        yield from _sensor_reads(expr.operand)


def _step_label(use: s.Use, args: dict[str, ir.Const | ir.Entity]) -> str:
    name = (use.callee if isinstance(use, s.Call) else use).text
    if not args:
        return name
    return f"{name}({', '.join(_format_value(value) for value in args.values())})"


def _module_prefixes(modules: Iterable[ModuleScope], main: ModuleScope) -> dict[ModuleScope, str]:
    """The prefix of each imported file's instance ids: its stem (`lib.go_to(dock)`), or,
    when two imported files share a stem, its path from the main file's folder (`a/lib`)."""
    imported = [scope for scope in modules if scope is not main and not scope.path.startswith("<")]
    stems = [Path(scope.path).stem for scope in imported]
    stem_count = Counter(stems)
    base = Path(main.path).parent
    prefixes = {}
    for scope, stem in zip(imported, stems, strict=True):
        if stem_count[stem] == 1:
            prefixes[scope] = stem
            continue
        path = Path(scope.path).with_suffix("")
        if path.is_relative_to(base):
            path = path.relative_to(base)
        prefixes[scope] = path.as_posix()
    return prefixes


def declared_names(scopes: Iterable[ModuleScope], kind: str) -> tuple[str, ...]:
    """Every name of `kind` the modules declare, once, in load and then declaration order."""
    return tuple(
        dict.fromkeys(
            symbol.name
            for scope in scopes
            for symbol in scope.declared.values()
            if symbol.kind == kind
        )
    )


def source_digest(sources: list[str]) -> str:
    """A digest of the program's text (main module first, then imports in load order), so
    that caches keyed on it do not depend on where the files live."""
    digest = hashlib.sha256()
    for text in sources:
        digest.update(hashlib.sha256(text.encode()).digest())
    return digest.hexdigest()
