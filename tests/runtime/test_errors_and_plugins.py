"""Bad input raises a BnetError subclass with a clear message; plugins run from .bnet."""

from __future__ import annotations

import math
from importlib.metadata import EntryPoint

import numpy as np
import pytest
from runtime_builders import (
    STD_SCHEMAS,
    behavior,
    chain,
    flag,
    fusion,
    office_program,
    program,
    sensor,
    snapshot,
    task,
)

from bnet import ir
from bnet.common.errors import BnetError
from bnet.runtime import (
    PostureEvent,
    PostureEventError,
    ProgramError,
    Runtime,
    RuntimeInputError,
    SnapshotError,
    UnknownSchemaError,
)
from bnet.runtime import registry as registry_module


def one_behavior_program(schema: str, precondition: ir.Expr = ir.TRUE, **params) -> ir.Program:
    signatures = (*STD_SCHEMAS, ir.SchemaSignature(name=schema, params=()))
    return program(
        behaviors=[behavior("b", schema, precondition, **params)],
        fusions=[fusion("F", ["b"], flag("holding"))],
        networks=[chain("N", ["F"])],
        tasks=[task("T", "medium", "N", idle=True)],
        schemas=signatures,
    )


def test_every_runtime_error_is_a_bnet_error() -> None:
    for error in (SnapshotError, UnknownSchemaError, ProgramError, PostureEventError):
        assert issubclass(error, BnetError)


def test_a_snapshot_missing_a_target_the_program_reads(office: ir.Program) -> None:
    runtime = Runtime(office)
    partial = snapshot(targets=("target1", "target2"))
    with pytest.raises(SnapshotError, match="target3"):
        runtime.tick(0.0, partial)


def test_a_snapshot_with_mismatched_arrays(office: ir.Program) -> None:
    runtime = Runtime(office)
    good = snapshot()
    bad = type(good)(**{**{f: getattr(good, f) for f in good.__slots__},
                        "laser_ranges": np.ones(3)})  # fmt: skip
    with pytest.raises(SnapshotError, match="laser_ranges has 3 beams"):
        runtime.tick(0.0, bad)


def test_an_unknown_schema_is_named_with_what_exists() -> None:
    with pytest.raises(UnknownSchemaError, match="no motor schema named 'teleport'") as caught:
        Runtime(one_behavior_program("teleport"))
    assert "laser_avoid" in caught.value.hint and "bnet.schemas" in caught.value.hint


def test_an_unknown_sensor_is_refused_when_the_runtime_is_built() -> None:
    prog = one_behavior_program(
        "space_attraction", ir.Compare(op="<", left=sensor("battery"), right=ir.Const(
            type="number", value=0.2)),
    )  # fmt: skip
    with pytest.raises(ProgramError, match="sensor 'battery'"):
        Runtime(prog)


def test_posture_events_must_name_declared_users_and_postures(office: ir.Program) -> None:
    runtime = Runtime(office)
    with pytest.raises(PostureEventError, match="posture 'waving'"):
        runtime.tick(0.0, snapshot(), [PostureEvent("user1", "waving", 0.0, 0.0, 2.0)])
    with pytest.raises(PostureEventError, match="user 'mallory'"):
        runtime.tick(0.1, snapshot(), [PostureEvent("mallory", "standing", 0.1, 0.0, 2.0)])


def test_sim_time_must_not_go_backwards(office: ir.Program) -> None:
    runtime = Runtime(office)
    runtime.tick(1.0, snapshot())
    with pytest.raises(RuntimeInputError, match="backwards"):
        runtime.tick(0.5, snapshot())


def fake_entry_points(monkeypatch, value: str) -> None:
    entry = EntryPoint(name="sidestep", value=value, group=registry_module.ENTRY_POINT_GROUP)

    def entry_points(*, group: str):
        return [entry] if group == registry_module.ENTRY_POINT_GROUP else []

    monkeypatch.setattr(registry_module, "entry_points", entry_points)


def test_a_schema_from_the_entry_point_group_runs_from_a_program(monkeypatch) -> None:
    fake_entry_points(monkeypatch, "runtime_plugin_example:Sidestep")
    runtime = Runtime(one_behavior_program("sidestep", angle=-math.pi / 2))
    command = runtime.tick(0.0, snapshot())
    assert command.heading == pytest.approx((0.0, -1.0))
    assert command.turn < 0 and command.forward == 0.0


def test_a_broken_plugin_is_reported_not_crashed_on(monkeypatch) -> None:
    fake_entry_points(monkeypatch, "runtime_plugin_example:NOT_A_SCHEMA")
    with pytest.raises(ProgramError, match=r"not a bnet\.runtime\.MotorSchema"):
        Runtime(one_behavior_program("sidestep"))
    fake_entry_points(monkeypatch, "no_such_module_anywhere:Thing")
    with pytest.raises(ProgramError, match="failed to load"):
        Runtime(one_behavior_program("sidestep"))


def test_a_behavior_aimed_at_an_undeclared_target_is_refused() -> None:
    prog = program(
        behaviors=[behavior("seek", "goal_attraction", goal="target9")],
        fusions=[fusion("F", ["seek"], flag("holding"))],
        networks=[chain("N", ["F"])],
        tasks=[task("T", "medium", "N")],
    )
    with pytest.raises(ProgramError, match="'target9', which is not a target"):
        Runtime(prog)


def test_unknown_people_and_unranged_people_are_handled() -> None:
    from bnet.runtime.state import dump_state, load_state

    runtime = Runtime(office_program())
    events = [
        PostureEvent(None, "kneeling", 0.0, 0.2, 3.0),
        PostureEvent("user2", "standing", 0.0, 0.3, math.inf),
    ]
    runtime.tick(0.0, snapshot(), events)
    assert "user2" in runtime.postures.tracks and "user2" not in runtime.state.people
    restored = Runtime(office_program())
    load_state(restored, dump_state(runtime))
    assert restored.postures.tracks["user2"].distance == math.inf
    with pytest.raises(PostureEventError, match="bearing must be finite"):
        runtime.tick(0.1, snapshot(), [PostureEvent("user1", "kneeling", 0.1, math.nan, 2.0)])


def test_a_refused_tick_changes_nothing(office: ir.Program) -> None:
    from bnet.runtime.state import dump_state

    runtime = Runtime(office)
    runtime.tick(0.0, snapshot())
    before = dump_state(runtime)
    events = [PostureEvent("user1", "kneeling", 0.1, 0.0, 2.0)]
    with pytest.raises(SnapshotError):
        runtime.tick(0.1, snapshot(targets=("target1",)), events)
    with pytest.raises(PostureEventError):
        runtime.tick(0.1, snapshot(), [*events, PostureEvent("user1", "dancing", 0.1, 0.0, 2.0)])
    assert dump_state(runtime) == before
