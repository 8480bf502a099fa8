"""The compiler's value rules, applied to an IR read from a file.

A hand-edited IR must not do what no source can: a weight that is NaN or negative, a BAC
table of the wrong size, a link to a step that does not exist, a network that contains
itself.  Each rule here restates one the compiler enforces on the source (its code is named
beside it), so that `bnet run` refuses such a file by name and JSON path instead of failing
part-way through a simulation.  The shape (fields, types, tags) pydantic has checked first.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator

from bnet.ir.model import (
    MAX_FUSION_BEHAVIORS,
    Enter,
    Fusion,
    Leave,
    Network,
    PerceivedEvent,
    Point,
    Program,
    Rect,
    Scenario,
    User,
    WalkTo,
    World,
)

# A value of the IR and where it sits in the JSON document: "fusions[0].weights[3][1]".
Path = str


def problems(program: Program) -> list[tuple[Path, str]]:
    """Every broken rule as (JSON path, what is wrong), in document order within each rule."""
    found: list[tuple[Path, str]] = []
    found += _non_finite(program, "")
    found += _fusions(program)
    found += _networks(program)
    found += _tasks(program)
    found += _users(program)
    found += _worlds(program)
    found += _scenarios(program)
    return found


def _non_finite(value: object, path: Path) -> Iterator[tuple[Path, str]]:
    """E306: every number is finite (JSON text may say NaN or Infinity; no source can)."""
    if isinstance(value, float):
        if not math.isfinite(value):
            yield path, f"{value} is not a finite number"
    elif dataclasses.is_dataclass(value):
        for field in dataclasses.fields(value):
            yield from _non_finite(getattr(value, field.name), _key(path, field.name))
    elif isinstance(value, tuple):
        for index, item in enumerate(value):
            yield from _non_finite(item, f"{path}[{index}]")
    elif isinstance(value, dict):
        for key, item in value.items():
            yield from _non_finite(item, _key(path, str(key)))


def _key(path: Path, name: str) -> Path:
    return f"{path}.{name}" if path else name


def _fusions(program: Program) -> Iterator[tuple[Path, str]]:
    behaviors = {behavior.id for behavior in program.behaviors}
    for index, fusion in enumerate(program.fusions):
        path = f"fusions[{index}]"
        for position, name in enumerate(fusion.behaviors):
            if name not in behaviors:
                yield f"{path}.behaviors[{position}]", f"no behavior has the id {name!r}"
        yield from _table(fusion, path)
    schemas = {schema.name for schema in program.schemas}
    for index, behavior in enumerate(program.behaviors):
        if behavior.schema not in schemas:
            yield f"behaviors[{index}].schema", f"no motor schema is named {behavior.schema!r}"


def _table(fusion: Fusion, path: Path) -> Iterator[tuple[Path, str]]:
    """E407, E405, E406: at most MAX_FUSION_BEHAVIORS behaviors, a dense table of 2**n rows
    of n weights each, every weight finite and non-negative."""
    width = len(fusion.behaviors)
    if width > MAX_FUSION_BEHAVIORS:
        yield f"{path}.behaviors", f"{width} behaviors; the most is {MAX_FUSION_BEHAVIORS}"
        return
    if len(fusion.weights) != 2**width:
        yield (
            f"{path}.weights",
            f"{len(fusion.weights)} rows, but {width} behavior(s) need 2**{width} = {2**width}",
        )
    for row_index, row in enumerate(fusion.weights):
        if len(row) != width:
            yield (
                f"{path}.weights[{row_index}]",
                f"{len(row)} weight(s), but the fusion primitive uses {width} behavior(s)",
            )
        for column, weight in enumerate(row):
            if math.isfinite(weight) and weight < 0:
                yield (
                    f"{path}.weights[{row_index}][{column}]",
                    f"weight {weight:g} is not a finite, non-negative number",
                )


def _networks(program: Program) -> Iterator[tuple[Path, str]]:
    ids = {
        "fusion": {fusion.id for fusion in program.fusions},
        "network": {network.id for network in program.networks},
    }
    for index, network in enumerate(program.networks):
        path = f"networks[{index}]"
        if not network.nodes:
            yield f"{path}.nodes", f"network {network.id!r} has no steps"  # E505
        for position, node in enumerate(network.nodes):
            ref = node.metabehavior
            if ref.id not in ids[ref.kind]:
                yield f"{path}.nodes[{position}].metabehavior.id", f"no {ref.kind} {ref.id!r}"
        yield from _links(network, path)
    yield from _recursion(program)


def _links(network: Network, path: Path) -> Iterator[tuple[Path, str]]:
    """Links join existing steps, none to itself, without a cycle (E501)."""
    count = len(network.nodes)
    for position, link in enumerate(network.links):
        for end in ("source", "target"):
            step = getattr(link, end)
            if not 0 <= step < count:
                yield f"{path}.links[{position}].{end}", f"step {step} of {count} does not exist"
    links = [
        (link.source, link.target)
        for link in network.links
        if 0 <= link.source < count and 0 <= link.target < count
    ]
    if _has_cycle(count, links):
        yield f"{path}.links", f"the steps of {network.id!r} depend on each other in a cycle"


def _has_cycle(count: int, edges: list[tuple[int, int]]) -> bool:
    """Kahn's algorithm: iterative, so a long chain cannot exhaust the stack."""
    incoming = [0] * count
    after: list[list[int]] = [[] for _ in range(count)]
    for source, target in edges:
        after[source].append(target)
        incoming[target] += 1
    ready = [node for node in range(count) if incoming[node] == 0]
    removed = 0
    while ready:
        node = ready.pop()
        removed += 1
        for target in after[node]:
            incoming[target] -= 1
            if incoming[target] == 0:
                ready.append(target)
    return removed < count


def _recursion(program: Program) -> Iterator[tuple[Path, str]]:
    """E504: no network uses itself, directly or through others."""
    index_of = {network.id: index for index, network in enumerate(program.networks)}
    edges = [
        (index, index_of[node.metabehavior.id])
        for index, network in enumerate(program.networks)
        for node in network.nodes
        if node.metabehavior.kind == "network" and node.metabehavior.id in index_of
    ]
    if _has_cycle(len(program.networks), edges):
        yield "networks", "a network contains itself, directly or through other networks"


def _tasks(program: Program) -> Iterator[tuple[Path, str]]:
    networks = {network.id for network in program.networks}
    for index, task in enumerate(program.tasks):
        if task.network not in networks:
            yield f"tasks[{index}].network", f"no network {task.network!r}"
    idle = [task.id for task in program.tasks if task.idle]
    if program.tasks and len(idle) != 1:  # E602
        yield "tasks", f"{len(idle)} tasks are marked idle; exactly one must be"


def _users(program: Program) -> Iterator[tuple[Path, str]]:
    for name, value in dataclasses.asdict(program.interaction).items():
        if isinstance(value, float) and value < 0:
            yield f"interaction.{name}", f"{value:g} cannot be negative"
    for index, user in enumerate(program.users):
        yield from _requests(program, user, f"users[{index}]")


def _requests(program: Program, user: User, path: Path) -> Iterator[tuple[Path, str]]:
    """E701, E702: each posture requests one task, the attention posture none."""
    postures, tasks = set(program.postures), {task.id for task in program.tasks}
    bound: set[str] = set()
    for position, request in enumerate(user.requests):
        where = f"{path}.requests[{position}]"
        if request.posture not in postures:
            yield f"{where}.posture", f"no posture {request.posture!r}"
        elif request.posture == program.interaction.attention_posture:
            yield f"{where}.posture", f"{request.posture!r} is the attention posture"
        elif request.posture in bound:
            yield f"{where}.posture", f"{request.posture!r} is bound twice for {user.name!r}"
        bound.add(request.posture)
        if request.task not in tasks:
            yield f"{where}.task", f"no task {request.task!r}"


def _worlds(program: Program) -> Iterator[tuple[Path, str]]:
    for index, world in enumerate(program.worlds):
        path = f"worlds[{index}]"
        bounds = world.bounds
        if bounds.min.x > bounds.max.x or bounds.min.y > bounds.max.y:
            yield f"{path}.bounds", "its min corner lies beyond its max corner"
        yield from _sizes(world, path)
        for where, point in _placed(world, path):
            if not _inside(point, bounds):
                yield where, f"({point.x:g} m, {point.y:g} m) lies outside the world's bounds"


def _sizes(world: World, path: Path) -> Iterator[tuple[Path, str]]:
    """E902: every length of a world element is positive."""
    lengths: list[tuple[Path, float]] = []
    for index, wall in enumerate(world.walls):
        where = f"{path}.walls[{index}]"
        lengths += [(f"{where}.thickness", wall.thickness), (f"{where}.height", wall.height)]
    for index, box in enumerate(world.boxes):
        where = f"{path}.boxes[{index}]"
        lengths += [(f"{where}.size.x", box.size.x), (f"{where}.size.y", box.size.y)]
        lengths.append((f"{where}.height", box.height))
    for index, cylinder in enumerate(world.cylinders):
        where = f"{path}.cylinders[{index}]"
        lengths += [(f"{where}.radius", cylinder.radius), (f"{where}.height", cylinder.height)]
    for index, item in enumerate(world.objects):
        lengths.append((f"{path}.objects[{index}].size", item.size))
    for where, value in lengths:
        if value <= 0:
            yield where, f"{value:g} m must be positive"


def _placed(world: World, path: Path) -> Iterator[tuple[Path, Point]]:
    """E903: where the source gave a position, which must lie within the bounds."""
    yield f"{path}.robot.position", world.robot.position
    for field in ("targets", "objects", "places", "people"):
        for index, item in enumerate(getattr(world, field)):
            yield f"{path}.{field}[{index}].position", item.position
    for field in ("boxes", "cylinders"):
        for index, item in enumerate(getattr(world, field)):
            yield f"{path}.{field}[{index}].center", item.center
    for index, point in enumerate(world.exits):
        yield f"{path}.exits[{index}]", point


def _inside(point: Point, bounds: Rect) -> bool:
    slack = 1e-9  # the compiler's own tolerance for points on the edge
    return (
        bounds.min.x - slack <= point.x <= bounds.max.x + slack
        and bounds.min.y - slack <= point.y <= bounds.max.y + slack
    )


def _scenarios(program: Program) -> Iterator[tuple[Path, str]]:
    worlds = {world.name: world for world in program.worlds}
    names = [scenario.name for scenario in program.scenarios]
    if program.default_scenario is not None and program.default_scenario not in names:
        yield "default_scenario", f"no scenario {program.default_scenario!r}"
    for index, scenario in enumerate(program.scenarios):
        path = f"scenarios[{index}]"
        world = worlds.get(scenario.world)
        if world is None:
            yield f"{path}.world", f"no world {scenario.world!r}"
        yield from _cues(scenario, world, {user.name for user in program.users}, path)
        yield from _population(scenario, world, path)


def _perceived(
    event: PerceivedEvent, world: World | None, users: set[str], path: Path
) -> Iterator[tuple[Path, str]]:
    """A cue's event names a user of the program, or a target or object of its world."""
    if event.kind == "sound":
        if event.user not in users:
            yield f"{path}.user", f"no user {event.user!r}"
    elif world is not None:
        field, name = ("target", event.target) if event.kind == "at" else ("object", event.object)
        known = {item.name for item in (world.targets if field == "target" else world.objects)}
        if name not in known:
            yield f"{path}.{field}", f"world {world.name!r} has no {field} {name!r}"


def _population(scenario: Scenario, world: World | None, path: Path) -> Iterator[tuple[Path, str]]:
    """A free-timing scenario: rates and times above zero, its people in its world (users
    for `asks`), and no expected rows."""
    if scenario.population is None:
        return
    if scenario.expected:
        yield f"{path}.expected", "a scenario with a population has no expected rows"
    people = {person.name: person for person in world.people} if world is not None else None
    for index, habit in enumerate(scenario.population.habits):
        where = f"{path}.population.habits[{index}]"
        for name in ("every", "hold", "duration", "distance"):
            value = getattr(habit, name, None)
            if isinstance(value, float) and not value > 0:
                yield f"{where}.{name}", f"{value:g} must be above zero"
        if people is None:
            continue
        person = people.get(habit.person)
        if person is None:
            yield f"{where}.person", f"no person {habit.person!r} in world {scenario.world!r}"
        elif habit.kind == "asks" and person.user is None:
            yield f"{where}.person", f"{habit.person!r} is not a user"


def _cues(
    scenario: Scenario, world: World | None, users: set[str], path: Path
) -> Iterator[tuple[Path, str]]:
    """Times, durations and distances are not negative; walks stay within the bounds."""
    if scenario.duration is not None and scenario.duration < 0:
        yield f"{path}.duration", f"{scenario.duration:g} s cannot be negative"
    for index, cue in enumerate(scenario.cues):
        where = f"{path}.cues[{index}]"
        trigger = cue.trigger
        amount = trigger.time if trigger.kind == "at" else trigger.delay
        if amount < 0:
            yield f"{where}.trigger", f"{amount:g} s cannot be negative"
        if trigger.kind == "on":
            for position, event in enumerate(trigger.events):
                yield from _perceived(event, world, users, f"{where}.trigger.events[{position}]")
        for position, action in enumerate(cue.actions):
            at = f"{where}.actions[{position}]"
            for name in ("duration", "distance"):
                value = getattr(action, name, None)
                if isinstance(value, float) and value < 0:
                    yield f"{at}.{name}", f"{value:g} cannot be negative"
            point = _destination(action)
            if world is not None and point is not None and not _inside(point, world.bounds):
                yield at, f"({point.x:g} m, {point.y:g} m) lies outside world {world.name!r}"


def _destination(action: object) -> Point | None:
    if isinstance(action, WalkTo):
        return action.to
    if isinstance(action, Enter):
        return action.at
    if isinstance(action, Leave):
        return action.to
    return None
