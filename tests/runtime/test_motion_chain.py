"""The motion chain's arbiters, each on its own: given a tick and a proposed command, each
passes it through or overrides it, and keeps its own state record."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import ClassVar

import numpy as np
import pytest
from runtime_builders import SONAR, snapshot

from bnet import ir
from bnet.runtime import AttentionMode, DriveConfig, EventKind, GripperCommand, Trace
from bnet.runtime.arbiters import (
    Attend,
    BackOffAfterRelease,
    ComeAbout,
    FollowStep,
    GoAround,
    Unwedge,
    motion_chain,
)
from bnet.runtime.drive import drive
from bnet.runtime.fusion import FusionPrimitive
from bnet.runtime.motion import STANDING_STILL, Arbiter, MotionChain, MotionInput, Proposal
from bnet.runtime.postures import PostureTrack
from bnet.runtime.schemas import MotorSchema
from bnet.runtime.sensors import SensorColumns, SensorView
from bnet.runtime.snapshot import Pose, SensorSnapshot

CONFIG = DriveConfig()
RULES = ir.Interaction()
AHEAD = Proposal((1.0, 0.0), 0.4, 0.0, GripperCommand.HOLD)
NO_ROOM_BEHIND = np.full(SONAR.size, 0.2)


def tick(
    time: float = 0.0,
    *,
    snap: SensorSnapshot | None = None,
    fusion: FusionPrimitive | None = None,
    attention: AttentionMode = AttentionMode.NONE,
    attended: PostureTrack | None = None,
) -> MotionInput:
    snap = snap if snap is not None else snapshot()
    view = SensorColumns(()).view(snap, snap.targets)
    conditions = np.array([True])
    return MotionInput(time, snap, view, conditions, "T", fusion, attention, attended)


def person(distance: float, bearing: float, posture: str = "standing") -> PostureTrack:
    return PostureTrack("user1", posture, 0.0, 0.0, 0.0, bearing, distance)


class Toward(MotorSchema):
    """A constant pull toward `angle`; counts its lifecycle calls."""

    name = "toward"
    parameters: ClassVar[Mapping[str, type]] = {"angle": float}

    def __init__(self, behavior_id: str, params: dict[str, float]) -> None:
        super().__init__(behavior_id, params)
        self.calls: list[str] = []

    def initialise(self) -> None:
        self.calls.append("initialise")

    def terminate(self) -> None:
        self.calls.append("terminate")

    def vector(self, view: SensorView) -> tuple[float, float]:
        angle = self.number("angle")
        return math.cos(angle), math.sin(angle)


def fusion_toward(fusion_id: str, angle: float) -> FusionPrimitive:
    goal = ir.Const(type="bool", value=False)
    spec = ir.Fusion(id=fusion_id, behaviors=("pull",), weights=((0.0,), (1.0,)), goal=goal)
    return FusionPrimitive(spec, [Toward("pull", {"angle": angle})], [0])


# ---------------------------------------------------------------------------- the chain


def test_the_chain_runs_in_its_documented_order() -> None:
    chain = motion_chain(CONFIG, RULES, Trace())
    kinds = [type(a) for a in chain.arbiters]
    assert kinds == [FollowStep, ComeAbout, Attend, BackOffAfterRelease, GoAround, Unwedge]
    assert set(chain.records()) == {"come_about", "back_off_after_release", "go_around", "unwedge"}


def test_the_chain_makes_the_command_of_its_last_proposal() -> None:
    class Fixed(Arbiter):
        name = "fixed"

        def update(self, tick: MotionInput, proposal: Proposal) -> Proposal:
            assert proposal == STANDING_STILL
            return Proposal((0.0, 1.0), 0.1, 0.2, GripperCommand.OPEN)

    command = MotionChain([Fixed()]).command(tick(attention=AttentionMode.WAITING))
    assert (command.forward, command.turn, command.heading) == (0.1, 0.2, (0.0, 1.0))
    assert command.gripper is GripperCommand.OPEN
    assert command.attention is AttentionMode.WAITING


def test_two_arbiters_of_one_name_are_refused() -> None:
    with pytest.raises(ValueError, match="share a name"):
        MotionChain([ComeAbout(CONFIG), ComeAbout(CONFIG)])


# ---------------------------------------------------------------------------- FollowStep


def test_follow_step_drives_the_fusion_heading_and_runs_its_lifecycle() -> None:
    follow = FollowStep(CONFIG)
    left, right = fusion_toward("L", 0.5), fusion_toward("R", -0.5)
    proposal = follow.update(tick(fusion=left), STANDING_STILL)
    assert proposal.heading == pytest.approx((math.cos(0.5), math.sin(0.5)))
    assert (proposal.forward, proposal.turn) == drive(proposal.heading, CONFIG)
    assert follow.last_output is not None and follow.last_output.bac == 1
    follow.update(tick(fusion=left), STANDING_STILL)
    follow.update(tick(fusion=right), STANDING_STILL)
    assert left.schemas[0].calls == ["initialise", "terminate"]  # type: ignore[attr-defined]
    assert right.schemas[0].calls == ["initialise"]  # type: ignore[attr-defined]
    assert follow.update(tick(), AHEAD) == AHEAD  # no step: nothing proposed
    assert follow.last_output is None
    assert right.schemas[0].calls == ["initialise", "terminate"]  # type: ignore[attr-defined]


# ---------------------------------------------------------------------------- ComeAbout


def test_come_about_turns_on_the_spot_until_the_heading_is_ahead() -> None:
    come = ComeAbout(CONFIG)
    aside = AHEAD._replace(heading=(math.cos(2.2), math.sin(2.2)))
    assert come.update(tick(), aside) == aside  # not yet past behind_error (3/4 pi)
    well_behind = AHEAD._replace(heading=(math.cos(-2.6), math.sin(-2.6)))
    turning = come.update(tick(), well_behind)
    assert (turning.forward, turning.turn) == (0.0, CONFIG.max_turn)
    assert come.state.turning
    # On the other side now, still past about_done_error: it keeps turning left.
    side = AHEAD._replace(heading=(math.cos(2.0), math.sin(2.0)))
    assert come.update(tick(), side).turn == CONFIG.max_turn
    assert come.update(tick(), AHEAD) == AHEAD
    assert not come.state.turning


# ---------------------------------------------------------------------------- Attend


def test_attend_passes_through_without_anyone_attended() -> None:
    attend = Attend(CONFIG, RULES)
    assert attend.update(tick(), AHEAD) == AHEAD
    assert attend.update(tick(attention=AttentionMode.WAITING), AHEAD) == AHEAD


def test_attend_approaches_a_posture_and_stops_near() -> None:
    attend = Attend(CONFIG, RULES)
    far = tick(attention=AttentionMode.APPROACHING, attended=person(3.0, -0.8, "kneeling"))
    proposal = attend.update(far, AHEAD)
    assert proposal.heading == (math.cos(-0.8), math.sin(-0.8))
    assert proposal.forward > 0 and proposal.turn < 0 and proposal.settled
    near_distance = RULES.approach_distance
    near = far._replace(attended=person(near_distance, -0.8, "kneeling"))
    assert attend.update(near, AHEAD).forward == 0.0


def test_attend_waits_slowly_then_faces_a_standing_user() -> None:
    attend = Attend(CONFIG, RULES)
    far = tick(attention=AttentionMode.WAITING, attended=person(4.0, 0.6))
    slow = attend.update(far, AHEAD)
    assert slow.heading == AHEAD.heading  # the task's heading, slowed
    assert slow.forward == pytest.approx(CONFIG.max_forward * CONFIG.attention_speed)
    near = far._replace(attended=person(RULES.approach_distance - 0.1, 0.6))
    facing = attend.update(near, AHEAD)
    assert facing.forward == 0.0 and facing.turn > 0 and facing.settled


# ---------------------------------------------------------------------------- backing out


def test_back_off_after_release_reverses_for_back_out_seconds() -> None:
    back = BackOffAfterRelease(CONFIG)
    assert back.update(tick(0.0, snap=snapshot(holding=True)), AHEAD) == AHEAD
    released = back.update(tick(0.1), AHEAD)
    assert (released.forward, released.turn) == (-CONFIG.back_off_speed, 0.0)
    assert released.settled and back.state.until == pytest.approx(2.1)
    assert back.update(tick(2.0), AHEAD).forward < 0
    assert back.update(tick(2.2), AHEAD) == AHEAD


def test_back_off_after_release_yields_to_a_settled_command_and_to_a_wall() -> None:
    back = BackOffAfterRelease(CONFIG)
    back.update(tick(0.0, snap=snapshot(holding=True)), AHEAD)
    settled = AHEAD._replace(settled=True)
    assert back.update(tick(0.1), settled) == settled  # attention has the wheels...
    assert not back.state.was_holding  # ...but the release was seen
    wall = tick(0.2, snap=snapshot(sonar=NO_ROOM_BEHIND))
    assert back.update(wall, AHEAD) == AHEAD
    assert back.state.until == -math.inf  # no room: the back-out is over


def still_at(time: float, x: float = 0.0, **kw: object) -> MotionInput:
    return tick(time, snap=replace(snapshot(**kw), pose=Pose(x, 0.0, 0.0)))  # type: ignore[arg-type]


def test_unwedge_backs_out_after_wedged_after_seconds_and_says_so() -> None:
    trace = Trace()
    unwedge = Unwedge(CONFIG, trace)
    times = [round(0.1 * i, 9) for i in range(120)]
    proposals = [unwedge.update(still_at(t), AHEAD) for t in times]
    backing = [t for t, p in zip(times, proposals, strict=True) if p.forward < 0]
    assert backing[0] == pytest.approx(CONFIG.wedged_after + 0.1)
    assert backing[-1] - backing[0] == pytest.approx(CONFIG.back_out_seconds - 0.1)
    events = [e for e in trace if e.event is EventKind.BACKING_OUT]
    assert len(events) == 1 and events[0].task == "T"


def test_unwedge_does_not_judge_a_robot_that_moves_or_is_settled() -> None:
    unwedge = Unwedge(CONFIG, Trace())
    for i in range(120):
        assert unwedge.update(still_at(0.1 * i, x=0.03 * i), AHEAD) == AHEAD
    settled = AHEAD._replace(settled=True)
    watched = Unwedge(CONFIG, Trace())
    for i in range(120):
        assert watched.update(still_at(0.1 * i), settled) == settled
    assert watched.state.moved_at is None  # a settled command is not its to judge


def test_unwedge_without_room_behind_drives_on() -> None:
    trace = Trace()
    unwedge = Unwedge(CONFIG, trace)
    for i in range(120):
        proposal = unwedge.update(still_at(0.1 * i, sonar=NO_ROOM_BEHIND), AHEAD)
        assert proposal == AHEAD
    assert [e.event for e in trace] == [EventKind.BACKING_OUT]
