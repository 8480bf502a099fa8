"""The arbiters of the motion chain, and their order (`motion_chain`).

1. `FollowStep` — the current step's fusion primitive (eq. 1) proposes a heading and the
   gripper, turned into wheel speeds; it runs the fusions' lifecycle.
2. `ComeAbout` — a heading well behind: turn on the spot until it is ahead again.
3. `Attend` — a person attention is on takes the wheels from the task (settles).
4. `BackOffAfterRelease` — having let an object go, reverse out of it (settles).
5. `GoAround` — blocked ahead (a person standing against the robot): ask to pass, then
   back off, turn away and drive on beside it (settles).
6. `Unwedge` — driving forward without moving: reverse out of the wedge (settles).

Attention comes before backing out so that a robot attending to someone neither reverses
nor counts itself wedged or blocked; backing out of a released object comes before the
block and wedge watches, which do not judge a robot that is reversing anyway.  A block is
seen (3 s) before a wedge (8 s): the wedge watch is left what the laser does not see.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from bnet import ir
from bnet.common.angles import wrap_angle

from .drive import DriveConfig, coming_about, drive
from .fusion import FusionOutput, FusionPrimitive
from .motion import Arbiter, MotionChain, MotionInput, Proposal
from .sensors import SensorView, rear_obstacle
from .snapshot import SensorSnapshot
from .status import AttentionMode
from .trace import EventKind, Trace, TraceEvent

BACK_OFF_CLEARANCE = 0.3  # m of rear sonar range the robot keeps when backing off
WEDGE_MOVE = 0.15  # m, and
WEDGE_TURN = 0.35  # rad: moving less than both while driving forward is standing still
# Blocked ahead: a front range falling by more than this is the robot still closing in.
BLOCK_CLOSING = 0.05  # m
GO_AROUND_TURN = math.pi / 2  # rad: the most it turns away from what blocks it
# A recognised person this near and this close to ahead is the one in the way.
IN_THE_WAY = 1.0  # m
IN_THE_WAY_BEARING = math.radians(45)
SOUND_EXCUSE_ME = "excuse_me"


def motion_chain(config: DriveConfig, rules: ir.Interaction, trace: Trace) -> MotionChain:
    """The chain, in its order (see the module docstring for why this order)."""
    return MotionChain(
        (
            FollowStep(config),
            ComeAbout(config),
            Attend(config, rules),
            BackOffAfterRelease(config),
            GoAround(config, trace),
            Unwedge(config, trace),
        )
    )


def _room_behind(snapshot: SensorSnapshot) -> bool:
    """Whether the rear sonar leaves room to back out (without a rear ring, no knowing)."""
    return bool(snapshot.sonar_ranges.size) and rear_obstacle(snapshot) > BACK_OFF_CLEARANCE


def _backing(proposal: Proposal, config: DriveConfig) -> Proposal:
    """Straight back at `back_off_speed`, for good this tick."""
    return Proposal(proposal.heading, -config.back_off_speed, 0.0, proposal.gripper, True)


class FollowStep(Arbiter):
    """The current step drives: its fusion's heading and gripper, and the wheel speeds the
    heading gives.  A fusion that starts driving is initialised, one that stops terminated
    (the schemas' lifecycle); which one drives is not state: after a restore the current
    one is initialised afresh."""

    name = "follow_step"

    def __init__(self, config: DriveConfig) -> None:
        self.config = config
        self.driving: FusionPrimitive | None = None
        self.last_output: FusionOutput | None = None

    def update(self, tick: MotionInput, proposal: Proposal) -> Proposal:
        fusion = tick.fusion
        if fusion is not self.driving:
            if self.driving is not None:
                self.driving.terminate()
            if fusion is not None:
                fusion.initialise()
            self.driving = fusion
        if fusion is None:
            self.last_output = None
            return proposal
        output = fusion.step(tick.conditions, tick.view)
        self.last_output = output
        forward, turn = drive(output.heading, self.config)
        return Proposal(output.heading, forward, turn, output.gripper, proposal.settled)


@dataclass(slots=True)
class ComingAbout:
    turning: bool = False
    """Turning on the spot toward a heading behind (see `drive.coming_about`)."""


class ComeAbout(Arbiter):
    """A heading well behind flips sides with the smallest change, and steering toward
    whichever side it is on rocks the robot in place: once it is behind, turn left on the
    spot until it is comfortably ahead (`DriveConfig.behind_error`, `about_done_error`)."""

    name = "come_about"

    def __init__(self, config: DriveConfig) -> None:
        self.config = config
        self.state: ComingAbout = ComingAbout()

    def update(self, tick: MotionInput, proposal: Proposal) -> Proposal:
        state = self.state
        state.turning = coming_about(proposal.heading, self.config, already=state.turning)
        if not state.turning:
            return proposal
        forward, turn = drive(proposal.heading, self.config, about=True)
        return proposal._replace(forward=forward, turn=turn)


class Attend(Arbiter):
    """Attention to a person (attention.py) takes the wheels: approaching someone who shows
    a posture, up to `approach_distance`; waiting for someone standing, at
    `attention_speed` on the task's heading, and once they are near, stopped and facing
    them (so that they see they were noticed and the camera sees their posture whole)."""

    name = "attend"

    def __init__(self, config: DriveConfig, rules: ir.Interaction) -> None:
        self.config = config
        self.approach_distance = rules.approach_distance

    def update(self, tick: MotionInput, proposal: Proposal) -> Proposal:
        person = tick.attended
        if person is None or tick.attention is AttentionMode.NONE:
            return proposal
        near = person.distance <= self.approach_distance
        toward = (math.cos(person.bearing), math.sin(person.bearing))
        if tick.attention is AttentionMode.APPROACHING:
            forward, turn = drive(toward, self.config)
            return Proposal(toward, 0.0 if near else forward, turn, proposal.gripper, True)
        if near:
            _, turn = drive(toward, self.config)
            return Proposal(toward, 0.0, turn, proposal.gripper, True)
        forward, turn = drive(
            proposal.heading, self.config, speed_scale=self.config.attention_speed
        )
        return Proposal(proposal.heading, forward, turn, proposal.gripper, True)


@dataclass(slots=True)
class Release:
    was_holding: bool = False
    """The gripper held an object at the last tick."""
    until: float = -math.inf
    """Sim time until which the robot backs out of what it let go."""


class BackOffAfterRelease(Arbiter):
    """Let go (or taken by a person): what was held lies between the open paddles, where
    driving on pushes it along and turning catches a paddle on it.  So the robot backs out
    straight for `back_out_seconds`, while the rear sonar leaves room (no room: the
    behaviors drive).  It watches the gripper even while something else has the wheels."""

    name = "back_off_after_release"

    def __init__(self, config: DriveConfig) -> None:
        self.config = config
        self.state: Release = Release()

    def update(self, tick: MotionInput, proposal: Proposal) -> Proposal:
        state = self.state
        holding = tick.snapshot.holding
        if state.was_holding and not holding:
            state.until = tick.time + self.config.back_out_seconds
        state.was_holding = holding
        if proposal.settled or tick.time >= state.until:
            return proposal
        if _room_behind(tick.snapshot):
            return _backing(proposal, self.config)
        state.until = -math.inf
        return proposal


class Passing(StrEnum):
    """Where a blocked robot is in getting past what blocks it."""

    CLEAR = "clear"
    """Not blocked (or not for `blocked_after` yet): the behaviors drive."""
    ASKING = "asking"
    """It asked to pass (`excuse_me`) and stands still for `excuse_wait`."""
    BACKING = "backing"
    """Backing off straight for `back_out_seconds`, while there is room behind."""
    TURNING = "turning"
    """Turning on the spot toward the freer side until the front is clear."""
    PASSING = "passing"
    """Driving straight ahead at `pass_speed` for `pass_seconds`, beside what blocked it."""


@dataclass(slots=True)
class Blockage:
    phase: Passing = Passing.CLEAR
    since: float | None = None
    """When the front was last found blocked afresh while driving forward (None: clear)."""
    front: float = math.inf
    """The front range then (a falling range is the robot still closing in)."""
    yaw: float = 0.0
    """The heading then, or when the turn away began."""
    until: float = -math.inf
    """Sim time the current phase ends."""
    side: float = 1.0
    """The way it turns away: 1 left, -1 right."""


def _front(view: SensorView) -> float:
    """The nearest laser return within 30 degrees of ahead (the `front_obstacle` sensor)."""
    ahead = view.laser.ahead
    return float(view.snapshot.laser_ranges[ahead].min()) if ahead.size else math.inf


def _freer_side(view: SensorView) -> float:
    """1 (left) or -1 (right): the half of the scan with more room, ranges capped at 3 m."""
    ranges = view.snapshot.laser_ranges
    angles = view.laser.angles
    room = np.minimum(ranges, 3.0)
    left = float(room[angles > 0].sum())
    right = float(room[angles < 0].sum())
    return 1.0 if left >= right else -1.0


class GoAround(Arbiter):
    """Blocked ahead: a laser return within `blocked_range` of ahead for `blocked_after`
    seconds while the robot drives forward, the range neither clearing nor falling (it is
    not closing in on something it means to reach) and the robot not turning away.  That is
    a person standing against it, whom the fused field alone pushes into for as long as
    they stand.  So the robot asks to pass (the sound `excuse_me`, for the person in the way
    when the camera recognised them) and stands still for `excuse_wait`; if the way does not
    clear, it backs off (`back_out_seconds`, while there is room behind), turns on the spot
    toward the freer side until the front is clear (at most `GO_AROUND_TURN`), drives
    ahead beside what blocked it, and the behaviors carry on.  Only its own sensors decide:
    the laser, the rear sonar, the pose estimate and the people the camera placed."""

    name = "go_around"

    def __init__(self, config: DriveConfig, trace: Trace) -> None:
        self.config = config
        self.trace = trace
        self.state: Blockage = Blockage()

    def update(self, tick: MotionInput, proposal: Proposal) -> Proposal:
        state = self.state
        if proposal.settled:  # attention or a release has the wheels: not blocked, not passing
            state.phase, state.since = Passing.CLEAR, None
            return proposal
        front = _front(tick.view)
        if state.phase is Passing.CLEAR and not self._blocked(tick, proposal, front):
            return proposal
        return self._get_past(tick, proposal, front)

    def _blocked(self, tick: MotionInput, proposal: Proposal, front: float) -> bool:
        """Watch for a block; True when it has lasted `blocked_after` (the robot asks)."""
        state, config, yaw = self.state, self.config, tick.snapshot.pose.yaw
        if proposal.forward <= 0.0 or front >= config.blocked_range:
            state.since = None
            return False
        closing = front < state.front - BLOCK_CLOSING
        if state.since is None or closing or abs(wrap_angle(yaw - state.yaw)) > WEDGE_TURN:
            state.since, state.front, state.yaw = tick.time, front, yaw
            return False
        if tick.time - state.since < config.blocked_after:
            return False
        state.since = None
        state.phase, state.until = Passing.ASKING, tick.time + config.excuse_wait
        self.trace.emit(
            TraceEvent(tick.time, EventKind.SOUND_CUE, user=_in_the_way(tick), cue=SOUND_EXCUSE_ME)
        )
        return True

    def _get_past(self, tick: MotionInput, proposal: Proposal, front: float) -> Proposal:
        state, config, now = self.state, self.config, tick.time
        if state.phase is Passing.ASKING:
            if front >= config.clear_range:  # they stepped aside: carry on
                state.phase = Passing.CLEAR
                return proposal
            if now < state.until:
                return Proposal(proposal.heading, 0.0, 0.0, proposal.gripper, True)
            self.trace.emit(
                TraceEvent(now, EventKind.BACKING_OUT, task=tick.task,
                           detail=f"blocked for {config.blocked_after + config.excuse_wait:g} s")
            )  # fmt: skip
            state.phase, state.until = Passing.BACKING, now + config.back_out_seconds
        if state.phase is Passing.BACKING:
            if now < state.until and _room_behind(tick.snapshot):
                return _backing(proposal, config)
            state.phase, state.side = Passing.TURNING, _freer_side(tick.view)
            state.yaw = tick.snapshot.pose.yaw
            state.until = now + 2 * GO_AROUND_TURN / config.max_turn  # turning held up: give up
        if state.phase is Passing.TURNING:
            turned = abs(wrap_angle(tick.snapshot.pose.yaw - state.yaw))
            if front < config.clear_range and turned < GO_AROUND_TURN and now < state.until:
                side = (0.0, state.side)
                return Proposal(side, 0.0, state.side * config.max_turn, proposal.gripper, True)
            state.phase, state.until = Passing.PASSING, now + config.pass_seconds
        if state.phase is Passing.PASSING and now < state.until and front > config.blocked_range:
            return Proposal((1.0, 0.0), config.pass_speed, 0.0, proposal.gripper, True)
        state.phase = Passing.CLEAR
        return proposal


def _in_the_way(tick: MotionInput) -> str | None:
    """The recognised person nearest ahead within `IN_THE_WAY`, if the camera placed one."""
    near = [
        (distance, user) for user, distance, bearing in tick.people
        if distance <= IN_THE_WAY and abs(bearing) <= IN_THE_WAY_BEARING
    ]  # fmt: skip
    return min(near)[1] if near else None


@dataclass(slots=True)
class Anchor:
    """Where and when the robot last moved (or last drove anything but forward)."""

    time: float
    x: float
    y: float
    yaw: float


@dataclass(slots=True)
class Wedge:
    moved_at: Anchor | None = None
    until: float = -math.inf
    """Sim time until which the robot backs out of a wedge."""


class Unwedge(Arbiter):
    """Driving forward for `wedged_after` seconds without moving `WEDGE_MOVE` or turning
    `WEDGE_TURN` (a door jamb against the front corner, where the fused field stands
    still): back out straight for `back_out_seconds`, while the rear sonar leaves room.
    The start is marked in the trace (`backing_out`)."""

    name = "unwedge"

    def __init__(self, config: DriveConfig, trace: Trace) -> None:
        self.config = config
        self.trace = trace
        self.state: Wedge = Wedge()

    def update(self, tick: MotionInput, proposal: Proposal) -> Proposal:
        if proposal.settled:
            return proposal
        state = self.state
        now, snapshot = tick.time, tick.snapshot
        if now < state.until:
            if _room_behind(snapshot):
                return _backing(proposal, self.config)
            state.until = -math.inf
        pose = snapshot.pose
        here = Anchor(now, pose.x, pose.y, pose.yaw)
        if proposal.forward <= 0.0 or self._moved(state.moved_at, here):
            state.moved_at = here
            return proposal
        assert state.moved_at is not None  # not moved: there is an anchor
        if now - state.moved_at.time <= self.config.wedged_after:
            return proposal
        self.trace.emit(
            TraceEvent(
                now,
                EventKind.BACKING_OUT,
                task=tick.task,
                detail=f"wedged for {self.config.wedged_after:g} s",
            )
        )
        if _room_behind(snapshot):
            state.until = now + self.config.back_out_seconds
            state.moved_at = None
            return _backing(proposal, self.config)
        state.moved_at = here
        return proposal

    @staticmethod
    def _moved(anchor: Anchor | None, here: Anchor) -> bool:
        return (
            anchor is None
            or math.hypot(here.x - anchor.x, here.y - anchor.y) > WEDGE_MOVE
            or abs(wrap_angle(here.yaw - anchor.yaw)) > WEDGE_TURN
        )
