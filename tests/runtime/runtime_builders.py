"""Hand-built IR programs for the runtime tests (until the compiler exists, and after: these
stay small and exact).  Every builder returns frozen `bnet.ir` models."""

from __future__ import annotations

import hashlib
import math
from collections.abc import Iterable, Sequence

import numpy as np

from bnet import ir
from bnet.runtime import Pose, SensorSnapshot, TargetObservation

STD_SCHEMAS = (
    ir.SchemaSignature(name="laser_avoid", params=(
        ir.ParamSignature(name="safe_distance", type="length", default=0.8),
        ir.ParamSignature(name="gain", type="number", default=1.0))),
    ir.SchemaSignature(name="goal_attraction", params=(
        ir.ParamSignature(name="goal", type="target"),
        ir.ParamSignature(name="gain", type="number", default=1.0))),
    ir.SchemaSignature(name="space_attraction", params=(
        ir.ParamSignature(name="gain", type="number", default=1.0),)),
    ir.SchemaSignature(name="wall_attraction", params=(
        ir.ParamSignature(name="distance", type="length", default=0.8),
        ir.ParamSignature(name="gain", type="number", default=1.0))),
    ir.SchemaSignature(name="rear_sonar_avoid", params=(
        ir.ParamSignature(name="safe_distance", type="length", default=0.5),
        ir.ParamSignature(name="gain", type="number", default=1.0))),
    ir.SchemaSignature(name="wall_follow", params=(
        ir.ParamSignature(name="distance", type="length", default=0.7),
        ir.ParamSignature(name="gain", type="number", default=1.0))),
    ir.SchemaSignature(name="circular_avoid", params=(
        ir.ParamSignature(name="radius", type="length", default=0.6),
        ir.ParamSignature(name="gain", type="number", default=1.0))),
    ir.SchemaSignature(name="pick_up", params=(
        ir.ParamSignature(name="reach", type="length", default=0.45),)),
    ir.SchemaSignature(name="drop", params=(
        ir.ParamSignature(name="reach", type="length", default=0.6),)),
)  # fmt: skip

STD_SENSORS = (
    ir.SensorSignature(name="nearest_obstacle", params=(), type="length"),
    ir.SensorSignature(name="front_obstacle", params=(), type="length"),
    ir.SensorSignature(name="rear_obstacle", params=(), type="length"),
    ir.SensorSignature(name="wall_distance", params=(), type="length"),
    ir.SensorSignature(name="open_space", params=(), type="length"),
    ir.SensorSignature(name="holding", params=(), type="bool"),
    ir.SensorSignature(name="object_in_reach", params=(), type="bool"),
    ir.SensorSignature(name="visible", params=("target",), type="bool"),
    ir.SensorSignature(name="distance_to", params=("target",), type="length"),
    ir.SensorSignature(name="bearing_to", params=("target",), type="angle"),
)

POSTURES = ("standing", "arms_up", "kneeling", "kneeling_with_object")


# ---------------------------------------------------------------------------- expressions


def sensor(name: str, *targets: str, type_: ir.ValueType = "length") -> ir.SensorRead:
    return ir.SensorRead(
        type=type_, name=name, args=tuple(ir.Entity(type="target", name=t) for t in targets)
    )


def const(value: float | bool, type_: ir.ValueType = "length") -> ir.Const:
    return ir.Const(type="bool" if isinstance(value, bool) else type_, value=value)


def less(read: ir.SensorRead, value: float) -> ir.Compare:
    return ir.Compare(op="<", left=read, right=const(value))


def near(target: str, within: float) -> ir.Compare:
    """std's `near(t, within)`, inlined as the compiler does: distance_to(t) <= within."""
    return ir.Compare(op="<=", left=sensor("distance_to", target), right=const(within))


def flag(name: str) -> ir.SensorRead:
    return sensor(name, type_="bool")


def visible(target: str) -> ir.SensorRead:
    return sensor("visible", target, type_="bool")


def not_(expr: ir.Expr) -> ir.Not:
    return ir.Not(operand=expr)


def all_of(*exprs: ir.Expr) -> ir.AllOf:
    return ir.AllOf(operands=exprs)


FALSE = const(False)


# ---------------------------------------------------------------------------- declarations


def behavior(
    id_: str, schema: str, precondition: ir.Expr = ir.TRUE, **params: float | bool | str
) -> ir.Behavior:
    return ir.Behavior(id=id_, schema=schema, params=params, precondition=precondition)


def dense_weights(n: int, rows: dict[int, Sequence[float]], default: Sequence[float]):
    return tuple(tuple(rows.get(index, default)) for index in range(2**n))


def fusion(
    id_: str,
    behaviors: Sequence[str],
    goal: ir.Expr,
    rows: dict[int, Sequence[float]] | None = None,
    default: Sequence[float] | None = None,
) -> ir.Fusion:
    n = len(behaviors)
    default = default if default is not None else (1.0,) * n
    return ir.Fusion(
        id=id_, behaviors=tuple(behaviors), weights=dense_weights(n, rows or {}, default), goal=goal
    )


def node(index: int, ref: str, kind: str = "fusion", label: str | None = None) -> ir.Node:
    return ir.Node(
        index=index, label=label or ref, metabehavior=ir.MetabehaviorRef(kind=kind, id=ref)
    )


def chain(
    id_: str,
    steps: Sequence[str | tuple[str, str]],
    kinds: Sequence[str] | None = None,
    goal: ir.Expr | None = None,
) -> ir.Network:
    """A sequence network: steps joined by links (`kinds[i]` between step i and i+1).
    A step is a fusion id, or ("network", id) for a nested network."""
    nodes = []
    for index, step in enumerate(steps):
        kind, ref = ("fusion", step) if isinstance(step, str) else step
        nodes.append(node(index, ref, kind))
    kinds = kinds or ["ordering"] * (len(steps) - 1)
    links = tuple(ir.Link(source=i, target=i + 1, kind=kind) for i, kind in enumerate(kinds))
    return ir.Network(id=id_, nodes=tuple(nodes), links=links, goal=goal)


def task(
    id_: str, priority: ir.Priority, network: str, idle: bool = False, title: str = ""
) -> ir.Task:
    return ir.Task(id=id_, title=title or id_, priority=priority, network=network, idle=idle)


CLOTHES = ir.Clothing(
    hair=ir.Color(r=0, g=0, b=0), skin=ir.Color(r=224, g=172, b=125),
    shirt=ir.Color(r=255, g=0, b=0), trousers=ir.Color(r=0, g=0, b=128),
    shoes=ir.Color(r=0, g=0, b=0),
)  # fmt: skip


def user(name: str, bindings: dict[str, str]) -> ir.User:
    return ir.User(
        name=name,
        title=name,
        clothing=CLOTHES,
        requests=tuple(ir.PostureBinding(posture=p, task=t) for p, t in bindings.items()),
    )


def program(
    *,
    behaviors: Iterable[ir.Behavior] = (),
    fusions: Iterable[ir.Fusion] = (),
    networks: Iterable[ir.Network] = (),
    tasks: Iterable[ir.Task] = (),
    users: Iterable[ir.User] = (),
    targets: Sequence[str] = ("target1", "target2", "target3", "requester"),
    interaction: ir.Interaction | None = None,
    queue: Sequence[str] = ("priority", "fifo"),
    schemas: Sequence[ir.SchemaSignature] = STD_SCHEMAS,
) -> ir.Program:
    source = "<hand-built>"
    return ir.Program(
        source=source,
        source_sha256=hashlib.sha256(source.encode()).hexdigest(),
        schemas=tuple(schemas),
        sensors=STD_SENSORS,
        postures=POSTURES,
        targets=tuple(targets),
        behaviors=tuple(behaviors),
        fusions=tuple(fusions),
        networks=tuple(networks),
        tasks=tuple(tasks),
        users=tuple(users),
        interaction=interaction or ir.Interaction(),
        queue=ir.QueuePolicy(keys=tuple(queue)),
        worlds=(),
        scenarios=(),
        default_scenario=None,
    )


# ---------------------------------------------------------------------------- the office program


# Over C901's 15: one straight listing of Table III; its branches are the BAC tables' rows,
# spelled out as the paper prints them.
def office_program(queue: Sequence[str] = ("priority", "fifo")) -> ir.Program:  # noqa: C901
    """tasks/office.bnet as the compiler should lower it (Table III), written out by hand."""
    behaviors = [
        behavior("avoid", "laser_avoid", less(sensor("nearest_obstacle"), 0.9), safe_distance=0.6),
        behavior("avoid_rear", "rear_sonar_avoid", less(sensor("rear_obstacle"), 0.4),
                 safe_distance=0.4),
        behavior("dodge", "circular_avoid", less(sensor("front_obstacle"), 0.5), radius=0.6),
        behavior("explore", "space_attraction"),
        behavior("hug_wall", "wall_follow", less(sensor("wall_distance"), 1.2), distance=0.7),
        behavior("grab", "pick_up", all_of(flag("object_in_reach"), not_(flag("holding")))),
        behavior("release", "drop", all_of(flag("holding"), near("requester", 0.8))),
    ]  # fmt: skip
    fusions = []
    for target in ("target1", "target2", "target3", "requester"):
        behaviors.append(
            behavior(f"seek({target})", "goal_attraction", visible(target), goal=target)
        )
    for target in ("target1", "target2", "target3"):
        # patterns 1x1x, 1x0x, 0x1x, default over (avoid, dodge, seek, explore)
        rows = {}
        for index in range(16):
            bits = [(index >> (3 - k)) & 1 for k in range(4)]
            if bits[0] and bits[2]:
                rows[index] = (0.55, 0.15, 0.30, 0.0)
            elif bits[0]:
                rows[index] = (0.60, 0.15, 0.0, 0.25)
            elif bits[2]:
                rows[index] = (0.0, 0.20, 0.80, 0.0)
        fusions.append(
            fusion(f"visit({target})", ["avoid", "dodge", f"seek({target})", "explore"],
                   near(target, 1.0), rows, (0.0, 0.0, 0.0, 1.0))
        )  # fmt: skip

    def carry_rows():
        # patterns xx1x (the action), 1x0x, 0x0x over (avoid, seek(requester), action, explore)
        rows = {}
        for index in range(16):
            bits = [(index >> (3 - k)) & 1 for k in range(4)]
            if bits[2]:
                rows[index] = (0.0, 0.0, 1.0, 0.0)
            elif bits[0]:
                rows[index] = (0.5, 0.5, 0.0, 0.0)
            else:
                rows[index] = (0.0, 1.0, 0.0, 0.0)
        return rows

    fusions.append(
        fusion(
            "take_object",
            ["avoid", "seek(requester)", "grab", "explore"],
            flag("holding"),
            carry_rows(),
            (0.0, 0.0, 0.0, 1.0),
        )
    )
    fusions.append(
        fusion(
            "drop_object",
            ["avoid", "seek(requester)", "release", "explore"],
            not_(flag("holding")),
            carry_rows(),
            (0.0, 0.0, 0.0, 1.0),
        )
    )
    wander_rows = {}
    for index in range(16):
        bits = [(index >> (3 - k)) & 1 for k in range(4)]
        if bits[0]:
            wander_rows[index] = (0.6, 0.1, 0.3, 0.0)
        elif bits[1]:
            wander_rows[index] = (0.0, 0.7, 0.3, 0.0)
        elif bits[2] and bits[3]:
            wander_rows[index] = (0.0, 0.0, 0.7, 0.3)
    fusions.append(fusion("wander", ["avoid", "avoid_rear", "explore", "hug_wall"], FALSE,
                          wander_rows, (0.0, 0.0, 1.0, 0.0)))  # fmt: skip

    def visits(*numbers: int) -> list[str]:
        return [f"visit(target{n})" for n in numbers]

    networks = [
        chain("T0", ["wander"]),
        chain("T1", ["drop_object", *visits(1, 3, 2, 3)]),
        chain("T2", visits(3, 1, 3)),
        chain("T3", ["take_object", *visits(3, 2, 3)], ["permanent", "ordering", "ordering"]),
        chain("T4", ["drop_object", *visits(1, 3, 2)]),
        chain("T5", visits(2, 3, 1)),
        chain("T6", ["take_object", *visits(1, 3, 2)], ["permanent", "ordering", "ordering"]),
    ]
    tasks = [
        task("T0", "low", "T0", idle=True),
        task("T1", "medium", "T1"),
        task("T2", "high", "T2"),
        task("T3", "medium", "T3"),
        task("T4", "high", "T4"),
        task("T5", "medium", "T5"),
        task("T6", "high", "T6"),
    ]
    users = [
        user("user1", {"kneeling": "T1", "arms_up": "T2", "kneeling_with_object": "T3"}),
        user("user2", {"kneeling": "T4", "arms_up": "T5", "kneeling_with_object": "T6"}),
    ]
    interaction = ir.Interaction(
        request_after=2.0, ignore_requester=15.0, ignore_passerby=20.0,
        attention_timeout=5.0, approach_distance=1.2,
    )  # fmt: skip
    return program(
        behaviors=behaviors, fusions=fusions, networks=networks, tasks=tasks, users=users,
        interaction=interaction, queue=queue,
    )  # fmt: skip


# ---------------------------------------------------------------------------- snapshots

LASER = np.linspace(-math.pi / 2, math.pi / 2, 181)
SONAR = np.linspace(math.pi - 0.8, math.pi + 0.8, 8)


def snapshot(
    distances: dict[str, float] | None = None,
    *,
    holding: bool = False,
    in_reach: bool = False,
    laser: np.ndarray | None = None,
    sonar: np.ndarray | None = None,
    bearings: dict[str, float] | None = None,
    visible: tuple[str, ...] = (),
    targets: tuple[str, ...] = ("target1", "target2", "target3"),
) -> SensorSnapshot:
    """An open-space snapshot; `distances` places targets (default: 5 m away, unseen)."""
    distances = distances or {}
    bearings = bearings or {}
    return SensorSnapshot(
        laser_ranges=np.full(LASER.size, 8.0) if laser is None else laser,
        laser_angles=LASER,
        sonar_ranges=np.full(SONAR.size, 5.0) if sonar is None else sonar,
        sonar_angles=SONAR,
        holding=holding,
        object_in_reach=in_reach,
        pose=Pose(0.0, 0.0, 0.0),
        targets={
            t: TargetObservation(t in visible, distances.get(t, 5.0), bearings.get(t, 0.0))
            for t in targets
        },
    )
