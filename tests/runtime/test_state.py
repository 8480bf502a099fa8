"""The state snapshot: records written field by field from their type hints and read back
checked; a dump of a restored runtime is the dump it was restored from; a runtime restored
in the middle of backing out goes on exactly as the original."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace

import pytest
from runtime_builders import office_program, snapshot

from bnet.runtime import GripperCommand, Runtime, StateError, TaskStatus
from bnet.runtime.records import decode, encode
from bnet.runtime.snapshot import Pose
from bnet.runtime.state import dump_state, load_state

TARGETS = ("target1", "target2", "target3", "requester")


@dataclass(frozen=True, slots=True)
class Spot:
    x: float
    y: float


@dataclass(slots=True)
class Record:
    until: float = -math.inf
    where: Spot | None = None
    path: tuple[int, ...] = ()
    pair: tuple[float, float] = (0.0, 0.0)
    status: TaskStatus = TaskStatus.IDLE
    seen: dict[str, float] = field(default_factory=dict)
    names: list[str] = field(default_factory=list)


def test_records_round_trip_through_json() -> None:
    record = Record(math.inf, Spot(1.5, -2.0), (1, 0, 2), (0.25, math.inf), TaskStatus.FAILED,
                    {"b": 1.0, "a": -math.inf}, ["x"])  # fmt: skip
    text = json.dumps(encode(record), allow_nan=False)
    assert decode(Record, json.loads(text)) == record
    assert list(json.loads(text)["seen"]) == ["a", "b"]  # sorted: same record, same bytes
    assert json.loads(text)["until"] == "inf"


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"until": True}, r"record\.until: expected a number, got True"),
        ({"where": {"x": 1.0}}, r"record\.where: fields differ \(missing \['y'\]"),
        ({"pair": [1.0]}, r"record\.pair: expected 2 values, got 1"),
        ({"status": "asleep"}, r"record\.status: 'asleep' is not a TaskStatus"),
        ({"names": "x"}, r"record\.names: expected a list, got str"),
        ({"seen": {"a": "soon"}}, r"record\.seen\.a: expected a number, got 'soon'"),
        ({"extra": 1}, r"unknown \['extra'\]"),
    ],
)
def test_a_value_that_does_not_fit_its_type_is_refused_naming_where(
    change: dict[str, object], message: str
) -> None:
    document = {**json.loads(json.dumps(encode(Record()))), **change}
    with pytest.raises(ValueError, match=message):
        decode(Record, document, "record")


def wedged_run(ticks: int, runtime: Runtime | None = None, start: int = 0) -> Runtime:
    """T5 drives toward target2 while the pose stands still: after 8 s the robot backs out."""
    if runtime is None:
        runtime = Runtime(office_program())
        runtime.request_task("T5", 0.0, user="user2")
    for i in range(start, start + ticks):
        runtime.tick(round(0.1 * i, 9), replace(snapshot(targets=TARGETS), pose=Pose(0, 0, 0)))
    return runtime


def test_a_restored_runtime_dumps_the_same_state() -> None:
    runtime = wedged_run(90)  # backing out of the wedge
    saved = dump_state(runtime)
    motion = json.loads(saved)["motion"]
    assert motion["unwedge"]["until"] == pytest.approx(10.1)
    restored = Runtime(office_program())
    load_state(restored, saved)
    assert dump_state(restored) == saved


def test_a_runtime_restored_while_backing_out_goes_on_as_the_original() -> None:
    original = wedged_run(200)
    half = wedged_run(90)
    restored = Runtime(office_program())
    load_state(restored, dump_state(half))
    wedged_run(110, restored, start=90)
    remaining = [e.to_json() for e in original.trace if e.t >= 9.0]
    assert [e.to_json() for e in restored.trace] == remaining
    assert dump_state(restored) == dump_state(original)


def test_a_release_seen_before_saving_still_backs_out_after_restoring() -> None:
    runtime = Runtime(office_program())
    runtime.request_task("T1", 0.0, user="user1")
    near = {"requester": 0.5}
    command = runtime.tick(0.0, snapshot(near, holding=True, targets=TARGETS))
    assert command.gripper is GripperCommand.OPEN
    restored = Runtime(office_program())
    load_state(restored, dump_state(runtime))
    assert restored.tick(0.1, snapshot(near, in_reach=True, targets=TARGETS)).forward < 0


def test_motion_records_of_another_shape_are_refused() -> None:
    runtime = wedged_run(10)
    document = json.loads(dump_state(runtime))
    del document["motion"]["unwedge"]
    with pytest.raises(StateError, match="motion records"):
        load_state(Runtime(office_program()), json.dumps(document))
    document = json.loads(dump_state(runtime))
    document["motion"]["come_about"]["turning"] = "yes"
    fresh = Runtime(office_program())
    before = dump_state(fresh)
    with pytest.raises(StateError, match=r"motion\.come_about\.turning: expected true or false"):
        load_state(fresh, json.dumps(document))
    assert dump_state(fresh) == before  # a refused state changes nothing
