"""The whole compile in one place: parse and resolve, check, lint, lower, emit.

    compile_source(text, path) -> CompileResult(program | None, diagnostics)

Every error in every loaded module is reported in one run; lowering happens only when there
are none, and only when the IR is wanted (`bnet lint` reports diagnostics alone).  Warnings
are computed only when asked for.
"""

from __future__ import annotations

import gc
import re
from collections import Counter
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

from bnet import ir
from bnet.compiler import codes
from bnet.compiler.context import Context
from bnet.compiler.diagnostics import Diagnostic, Diagnostics, Location, Related
from bnet.compiler.expressions import Expressions
from bnet.compiler.fusions import FusionShape, check_behavior, check_fusion, lint_fusion
from bnet.compiler.networks import (
    NetworkShape,
    TaskShape,
    check_network,
    check_recursion,
    check_task,
    lint_chains,
)
from bnet.compiler.people import UserShape, check_interaction, check_queue, check_user
from bnet.compiler.predicates import check_predicate_nesting
from bnet.compiler.scenarios import ProgramFacts, check_scenario
from bnet.compiler.scope import ModuleScope, Program, Symbol
from bnet.compiler.worlds import WorldShape, check_targets_placed, check_world
from bnet.dsl import syntax as s

if TYPE_CHECKING:
    from bnet.compiler.symbols import SymbolIndex

Item = TypeVar("Item")


@dataclass
class CompileResult:
    program: ir.Program | None
    diagnostics: list[Diagnostic]
    sources: dict[str, str] = field(default_factory=dict)
    symbols: SymbolIndex | None = None  # only when asked for

    @property
    def ok(self) -> bool:
        return self.program is not None

    def source_of(self, path: str) -> str | None:
        return self.sources.get(path)


@dataclass
class _Checked:
    """What the checks learned, for lint and lowering."""

    interaction: ir.Interaction
    queue: ir.QueuePolicy
    fusions: dict[Symbol, FusionShape] = field(default_factory=dict)
    networks: dict[Symbol, NetworkShape] = field(default_factory=dict)
    tasks: dict[Symbol, TaskShape] = field(default_factory=dict)
    users: dict[Symbol, UserShape] = field(default_factory=dict)
    worlds: dict[str, WorldShape] = field(default_factory=dict)
    scenarios: list[ir.Scenario] = field(default_factory=list)


def compile_source(
    text: str,
    path: str = "<input>",
    *,
    lint: bool = False,
    lower: bool = True,
    read: Callable[[str], str] | None = None,
    parse: Callable[[str, str], s.Module] | None = None,
    symbols: bool = False,
) -> CompileResult:
    """`lower=False` skips building the IR (the result's program is then always None): the
    checks alone decide every diagnostic, and an editor's on-save lint need not wait for
    lowering.  For an editor: `read` gives imported modules' texts (by default their
    files'), `parse` may reuse earlier trees (see Program), and `symbols` adds the index of
    every declared name and its uses (see symbols.py)."""
    with _collector_paused():
        return _compile(text, path, lint=lint, lower=lower, read=read, parse=parse, symbols=symbols)


@contextmanager
def _collector_paused() -> Iterator[None]:
    """A compile allocates many objects that all live until it ends; the cycle collector's
    full passes over them cost a tenth of the compile and free nothing."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def _compile(
    text: str,
    path: str,
    *,
    lint: bool,
    lower: bool,
    read: Callable[[str], str] | None,
    parse: Callable[[str, str], s.Module] | None,
    symbols: bool,
) -> CompileResult:
    diagnostics = Diagnostics()
    program = Program(diagnostics, read, parse)
    try:
        result = _run(program, diagnostics, text, path, lint=lint, lower=lower)
        if symbols:
            from bnet.compiler.symbols import index_program

            result.symbols = index_program(program)
        return result
    finally:
        program.release()


def _run(
    program: Program, diagnostics: Diagnostics, text: str, path: str, *, lint: bool, lower: bool
) -> CompileResult:
    main = program.load_main(text, path)
    if main is None:
        return CompileResult(None, diagnostics.sorted(), dict(program.sources))
    ctx = Context(program, Expressions(program))
    checked = _check(ctx, main)
    if lint:
        _lint(ctx, main, checked)
    result_program = None
    if lower and not diagnostics.has_errors:
        result_program = _lower(ctx, main, checked)
    return CompileResult(
        result_program, diagnostics.sorted(include_warnings=lint), dict(program.sources)
    )


def compile_file(path: str | Path, *, lint: bool = False, lower: bool = True) -> CompileResult:
    """Compile a file; an unreadable file is a diagnostic like any other."""
    name = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        reason = error.strerror if isinstance(error, OSError) else "it is not UTF-8 text"
        diagnostics = Diagnostics()
        diagnostics.report(codes.UNREADABLE_FILE, f"cannot read {name}: {reason}", name, s.NO_SPAN)
        return CompileResult(None, diagnostics.sorted())
    return compile_source(text, name, lint=lint, lower=lower)


# ---------------------------------------------------------------------------- checks


def _check(ctx: Context, main: ModuleScope) -> _Checked:
    checked = _Checked(interaction=ir.Interaction(), queue=ir.QueuePolicy())
    for scope in ctx.program.modules.values():
        _check_module(ctx, scope, checked, is_main=scope is main)
    _check_runtime_names(ctx)
    check_recursion(ctx, checked.networks)
    check_predicate_nesting(ctx)
    _check_idle(ctx, main, checked)
    _check_program_rules(ctx, main, checked)
    _check_worlds_and_scenarios(ctx, main, checked)
    return checked


def _check_module(ctx: Context, scope: ModuleScope, checked: _Checked, *, is_main: bool) -> None:
    expressions = ctx.expressions
    for item in scope.module.items:
        if isinstance(item, (s.SchemaDecl, s.SensorDecl)):
            expressions.check_params(ctx.env(scope), item.params)
            if isinstance(item, s.SensorDecl) and item.result_type.text not in (
                "bool", "number", "length", "time", "angle", "speed"
            ):  # fmt: skip
                ctx.error(
                    scope,
                    codes.UNKNOWN_TYPE,
                    f"a sensor reads a bool, number or quantity, not '{item.result_type.text}'",
                    item.result_type.span,
                )
        elif isinstance(item, s.PredicateDecl):
            params = expressions.check_params(ctx.env(scope), item.params)
            expressions.expect(item.body, ctx.env(scope, params), "bool", "a predicate's body")
        elif isinstance(item, s.BehaviorDecl):
            check_behavior(ctx, scope, item)
        elif isinstance(item, s.FusionDecl):
            fusion = check_fusion(ctx, scope, item)
            if fusion is not None:
                checked.fusions[scope.declared[item.name.text]] = fusion
        elif isinstance(item, s.NetworkDecl):
            network = check_network(ctx, scope, item)
            if network is not None:
                checked.networks[scope.declared[item.name.text]] = network
        elif isinstance(item, s.TaskDecl) and is_main:
            task = check_task(ctx, scope, item)
            if task is not None:
                checked.tasks[scope.declared[item.name.text]] = task


def _signature(symbol: Symbol) -> tuple[object, ...]:
    decl = symbol.decl
    assert isinstance(decl, (s.SchemaDecl, s.SensorDecl))
    params = tuple((param.name.text, param.type.text) for param in decl.params)
    return (params, decl.result_type.text) if isinstance(decl, s.SensorDecl) else params


def _check_runtime_names(ctx: Context) -> None:
    """Schemas and sensors are the runtime's, known to it by name alone: two modules may
    declare one only if they declare it alike."""
    first: dict[tuple[str, str], Symbol] = {}
    for symbol in ctx.program.all_symbols():
        if symbol.kind not in ("schema", "sensor"):
            continue
        earlier = first.setdefault((symbol.kind, symbol.name), symbol)
        if earlier is not symbol and _signature(earlier) != _signature(symbol):
            # Reported where it can be fixed: not in std.
            here, there = (earlier, symbol) if symbol.is_std else (symbol, earlier)
            ctx.error(
                here.module,
                codes.NAME_CLASH,
                f"{here.kind} '{here.name}' is declared differently in another module",
                here.span,
                related=[Related(there.location, f"the other {here.kind} '{here.name}'")],
                notes=[f"the runtime knows a {symbol.kind} by its name alone"],
                hint="give this one another name",
            )


def _first(scope: ModuleScope, kind: type[Item]) -> list[Item]:
    return [item for item in scope.module.items if isinstance(item, kind)]


def _check_idle(ctx: Context, main: ModuleScope, checked: _Checked) -> None:
    tasks = _first(main, s.TaskDecl)
    idle = [task for task in tasks if any(isinstance(item, s.IdleItem) for item in task.items)]
    if tasks and not idle:
        ctx.error(
            main,
            codes.IDLE_TASK,
            "no task is marked `idle`: the robot would have nothing to do between requests",
            tasks[0].name.span,
            hint="mark the wandering task (T0 in the paper) with `idle`",
        )
    for extra in idle[1:]:
        ctx.error(
            main,
            codes.IDLE_TASK,
            f"task '{extra.name.text}' is a second idle task",
            extra.name.span,
            related=[Related(Location(main.path, idle[0].name.span), "the first idle task")],
        )


def _check_program_rules(ctx: Context, main: ModuleScope, checked: _Checked) -> None:
    interactions = _first(main, s.InteractionDecl)
    if interactions:
        interaction = check_interaction(ctx, main, interactions[0])
        if interaction is not None:
            checked.interaction = interaction
    for extra in interactions[1:]:
        ctx.error(
            main,
            codes.UNKNOWN_SETTING,
            "a second interaction block",
            extra.span,
            related=[Related(Location(main.path, interactions[0].span), "the first one")],
            hint="put every interaction setting in one block",
        )
    queues = _first(main, s.QueueDecl)
    if queues:
        queue = check_queue(ctx, main, queues[0].keys)
        if queue is not None:
            checked.queue = queue
    for repeated in queues[1:]:
        ctx.error(
            main,
            codes.BAD_QUEUE_POLICY,
            "a second queue policy",
            repeated.span,
            related=[Related(Location(main.path, queues[0].span), "the first one")],
            hint="a program has one queue policy; a scenario can override it with its own `queue`",
        )
    for decl in _first(main, s.UserDecl):
        shape = check_user(ctx, main, decl, checked.interaction.attention_posture)
        if shape is not None:
            checked.users[main.declared[decl.name.text]] = shape


def _visited_targets(checked: _Checked) -> list[str]:
    """Targets the tasks' behaviors take as arguments, as written (std's are the runtime's)."""
    names: set[str] = set()
    for symbol in checked.fusions:
        for use in checked.fusions[symbol].uses.items:
            if isinstance(use, s.Call):
                names.update(arg.value.text for arg in use.args if isinstance(arg.value, s.Ref))
    for shapes in (checked.networks.values(), (task.network for task in checked.tasks.values())):
        for shape in shapes:
            for step in shape.steps:
                if isinstance(step.use, s.Call):
                    names.update(
                        arg.value.text for arg in step.use.args if isinstance(arg.value, s.Ref)
                    )
    return sorted(names)


def _check_worlds_and_scenarios(ctx: Context, main: ModuleScope, checked: _Checked) -> None:
    # Users whose declaration has errors are still users: their world placements are not
    # reported again for want of clothing.
    users: dict[str, ir.Clothing | None] = {
        decl.name.text: None for decl in _first(main, s.UserDecl)
    }
    users.update({symbol.name: shape.clothing for symbol, shape in checked.users.items()})
    placed_targets = [
        name
        for name in _visited_targets(checked)
        if (symbol := main.lookup(name)) is not None
        and symbol.kind == "target"
        and not symbol.is_std
    ]
    for scope in ctx.program.modules.values():
        for world in _first(scope, s.WorldDecl):
            shape = check_world(ctx, scope, world, users)
            if shape is not None:
                checked.worlds[world.name.text] = shape
                check_targets_placed(ctx, scope, world, shape, placed_targets)
    steps: dict[str, int | None] = {}
    for symbol, task in checked.tasks.items():
        linear = len(task.network.links) == len(task.network.steps) - 1
        steps[symbol.name] = len(task.network.steps) if linear else None
    bindings = {
        symbol.name: {posture.name: task.name for posture, task in shape.bindings}
        for symbol, shape in checked.users.items()
    }
    facts = ProgramFacts(checked.worlds, steps, bindings, checked.interaction, checked.queue)
    for scenario_decl in _first(main, s.ScenarioDecl):
        scenario = check_scenario(ctx, main, scenario_decl, facts)
        if scenario is not None:
            checked.scenarios.append(scenario)


# ---------------------------------------------------------------------------- lint


def _lint(ctx: Context, main: ModuleScope, checked: _Checked) -> None:
    for symbol, shape in checked.fusions.items():
        if symbol.module is main:
            lint_fusion(ctx, main, shape)
    for item in main.module.items:
        if isinstance(item, (s.NetworkDecl, s.TaskDecl)):
            lint_chains(ctx, main, item.items)
    # As written, so that a user with an error elsewhere does not make its tasks unrequested.
    requested = {
        item.task.text
        for decl in _first(main, s.UserDecl)
        for item in decl.items
        if isinstance(item, s.Binding)
    }
    for symbol, task in checked.tasks.items():
        if not task.idle and symbol.name not in requested:
            ctx.error(
                main,
                codes.UNREQUESTED_TASK,
                f"no user's posture requests task '{symbol.name}', so it can never run",
                symbol.span,
                hint=f"bind it in a user: kneeling -> {symbol.name}",
            )
        if not task.idle:
            _lint_never_achieved(ctx, main, symbol, task, checked)
    knock_on = _maybe_used(ctx, main)
    for symbol in main.declared.values():
        # Tasks, users, scenarios and worlds are roots: `bnet run --world` may pick any world.
        if symbol.kind in ("task", "user", "scenario", "posture", "world"):
            continue
        if not symbol.used and symbol.name not in knock_on:
            ctx.error(
                main,
                codes.UNUSED,
                f"{symbol.kind} '{symbol.name}' is declared but never used",
                symbol.span,
                hint=f"remove it, or silence this with `# bnet: allow {codes.UNUSED.code}`",
            )
    for name, (_, name_node) in main.imported.items():
        if name not in main.used_names and name not in knock_on:
            ctx.error(main, codes.UNUSED, f"'{name}' is imported but never used", name_node.span)
    for alias, (_, name_node) in main.aliases.items():
        if alias not in main.used_names:
            ctx.error(
                main, codes.UNUSED, f"module '{alias}' is imported but never used", name_node.span
            )
    _lint_shadowing(ctx, main)


_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _maybe_used(ctx: Context, main: ModuleScope) -> frozenset[str]:
    """Names not to call unused, because an error may be why no use of them was seen: the
    names errors mention (`did you mean 'seek'?`), and, when the file has errors, every
    name written somewhere other than where it is declared (a check that stopped at an
    error records no uses).  Errors at a declaration itself say nothing about its uses."""
    errors = [
        item
        for item in ctx.diagnostics.sorted(include_warnings=False)
        if item.location.path == main.path
    ]
    if not errors:
        return frozenset()
    declarations = Counter[str]()
    declared_at: set[tuple[str, s.Span]] = set()
    for item in main.module.items:
        for name in getattr(item, "names", None) or [getattr(item, "name", None)]:
            if isinstance(name, s.Name):
                declarations[name.text] += 1
                declared_at.add((name.text, name.span))
    mentioned = {
        word
        for item in errors
        for text in (item.message, item.hint or "")
        for word in re.findall(r"'([A-Za-z_][A-Za-z0-9_]*)'", text)
        if (word, item.location.span) not in declared_at
    }
    written = Counter(_WORD.findall(main.module.source))
    return frozenset(mentioned | {word for word in written if written[word] > declarations[word]})


def _lint_never_achieved(
    ctx: Context, main: ModuleScope, symbol: Symbol, shape: TaskShape, checked: _Checked
) -> None:
    for step in shape.network.steps:
        fusion = checked.fusions.get(step.symbol)
        if fusion is None:
            continue
        condition = fusion.goal.condition
        if isinstance(condition, s.Bool) and not condition.value:
            ctx.error(
                main,
                codes.NEVER_ACHIEVED,
                f"step '{step.label}' of task '{symbol.name}' has a goal that is always false, "
                "so the task can never complete",
                step.use.span,
                hint="only the idle task should run forever",
            )


def _lint_shadowing(ctx: Context, main: ModuleScope) -> None:
    for item in main.module.items:
        params = getattr(item, "params", ())
        for param in params:
            shadowed = main.lookup(param.name.text)
            if shadowed is not None:
                ctx.error(
                    main,
                    codes.SHADOWED,
                    f"parameter '{param.name.text}' hides the {shadowed.kind} of the same name",
                    param.name.span,
                    related=[Related(shadowed.location, f"the {shadowed.kind}")],
                    hint="rename the parameter",
                )


# ---------------------------------------------------------------------------- lowering


def _lower(ctx: Context, main: ModuleScope, checked: _Checked) -> ir.Program:
    from bnet.compiler.lower import Lowering, declared_names, source_digest  # not for lint

    lowering = Lowering(ctx, checked.fusions, checked.networks)
    tasks = []
    for task in _first(main, s.TaskDecl):
        tasks.append(lowering.task(main, task, checked.tasks[main.declared[task.name.text]]))
    users = []
    for decl in _first(main, s.UserDecl):
        shape = checked.users[main.declared[decl.name.text]]
        users.append(
            ir.User(
                name=decl.name.text,
                title=decl.title.value if decl.title else decl.name.text,
                clothing=shape.clothing,
                requests=tuple(
                    ir.PostureBinding(posture=posture.name, task=task.name)
                    for posture, task in shape.bindings
                ),
            )
        )
    used_worlds = {scenario.world for scenario in checked.scenarios}
    worlds = [
        shape.world
        for name, shape in checked.worlds.items()
        if name in used_worlds or name in main.declared
    ]
    # Validated as a file would be read: what runs from source is what runs from its IR.
    program = ir.Program(
        source=main.path,
        source_sha256=source_digest(list(ctx.program.sources.values())),
        schemas=tuple(lowering.schemas.values()),
        sensors=tuple(sorted(lowering.sensors.values(), key=lambda sensor: sensor.name)),
        postures=declared_names(ctx.program.modules.values(), "posture"),
        targets=declared_names(ctx.program.modules.values(), "target"),
        behaviors=tuple(lowering.behaviors.values()),
        fusions=tuple(lowering.fusions.values()),
        networks=tuple(lowering.networks.values()),
        tasks=tuple(tasks),
        users=tuple(users),
        interaction=checked.interaction,
        queue=checked.queue,
        worlds=tuple(worlds),
        scenarios=tuple(checked.scenarios),
        default_scenario=checked.scenarios[0].name if checked.scenarios else None,
    )
    return ir.validated(program)
