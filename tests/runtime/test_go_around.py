"""`GoAround` on its own, on synthetic scans: a person standing against the robot (a circle
in a small kinematic scene) is asked to let it pass, then gone around; what the robot is
still closing in on, turns away from, or leaves to attention is not a block."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace

import numpy as np
from runtime_builders import LASER, snapshot
from test_motion_chain import AHEAD, CONFIG, tick

from bnet.common.angles import wrap_angle
from bnet.runtime import EventKind, Trace
from bnet.runtime.arbiters import Blockage, GoAround, Passing
from bnet.runtime.drive import drive
from bnet.runtime.motion import MotionInput, Proposal
from bnet.runtime.records import decode, encode
from bnet.runtime.snapshot import Pose

DT = 0.1
PERSON = (0.6, 0.0)  # map frame; the robot starts at the origin facing +x
PERSON_RADIUS = 0.25
WALL_Y = -0.9  # a wall along the robot's right: the freer side is the left
GOAL = (4.0, 0.0)  # what the behaviors head for, behind the person
CONTACT = 0.15  # m: the laser range at which the robot touches the person and stops moving


def ray(x: float, y: float, angle: float) -> float:
    """The range along one beam from (x, y) to the person's circle or the wall (else 8 m)."""
    dx, dy = math.cos(angle), math.sin(angle)
    best = 8.0
    px, py = PERSON[0] - x, PERSON[1] - y
    along = px * dx + py * dy
    miss2 = px * px + py * py - along * along
    if along > 0 and miss2 <= PERSON_RADIUS**2:
        best = min(best, along - math.sqrt(PERSON_RADIUS**2 - miss2))
    if dy < 0:
        best = min(best, (WALL_Y - y) / dy)
    return best


@dataclass
class Scene:
    """The robot, a person who does not move, and a wall, kinematic: the robot moves as
    commanded, except forward while pressed against her.  The camera has placed her."""

    go: GoAround = field(default_factory=lambda: GoAround(CONFIG, Trace()))
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    t: float = 0.0

    def sense(self) -> MotionInput:
        ranges = np.array([ray(self.x, self.y, self.yaw + a) for a in LASER])
        snap = replace(snapshot(laser=ranges), pose=Pose(self.x, self.y, self.yaw))
        dx, dy = PERSON[0] - self.x, PERSON[1] - self.y
        people = (("user1", math.hypot(dx, dy), wrap_angle(math.atan2(dy, dx) - self.yaw)),)
        return tick(self.t, snap=snap)._replace(people=people)

    def behaviors(self) -> Proposal:
        """The fused field's pull toward the goal, blind to the person (as at a standstill
        against them, where it pushes on)."""
        gx, gy = GOAL[0] - self.x, GOAL[1] - self.y
        a = math.atan2(gy, gx) - self.yaw
        heading = (math.cos(a), math.sin(a))
        forward, turn = drive(heading, CONFIG)
        return AHEAD._replace(heading=heading, forward=forward, turn=turn)

    def step(self) -> Proposal:
        facts = self.sense()
        command = self.go.update(facts, self.behaviors())
        ahead = float(facts.snapshot.laser_ranges[np.abs(LASER) <= math.radians(30)].min())
        forward = command.forward
        if forward > 0 and ahead <= CONTACT:
            forward = 0.0  # pressed against her: the wheels slip
        self.x += forward * math.cos(self.yaw) * DT
        self.y += forward * math.sin(self.yaw) * DT
        self.yaw += command.turn * DT
        self.t = round(self.t + DT, 9)
        return command


def test_a_person_standing_against_the_robot_is_asked_then_gone_around() -> None:
    scene = Scene()
    commands = [scene.step() for _ in range(round(30.0 / DT))]
    events = [(e.t, e.event, e.cue, e.user) for e in scene.go.trace]
    asked = [e for e in events if e[1] is EventKind.SOUND_CUE]
    # It touches her at about 0.5 s; blocked_after (3 s) later it asks, naming her.
    assert [(cue, user) for _, _, cue, user in asked][:1] == [("excuse_me", "user1")]
    first = asked[0][0]
    assert 3.0 <= first <= 4.0
    # It stands still for excuse_wait, then backs off (and says so), then turns left: the
    # wall is on the right.
    waiting = commands[round(first / DT) : round((first + CONFIG.excuse_wait) / DT) - 1]
    assert all(c.forward == 0.0 and c.turn == 0.0 and c.settled for c in waiting)
    backing = [e[0] for e in events if e[1] is EventKind.BACKING_OUT]
    assert backing[0] == round(first + CONFIG.excuse_wait, 9)
    assert any(c.forward < 0 for c in commands) and any(
        c.turn > 0 and c.forward == 0 for c in commands
    )
    assert all(c.turn >= 0 for c in commands if c.settled)  # never toward the wall
    # ... and it gets past her, the behaviors driving again.
    assert scene.x > PERSON[0] + 1.0
    assert scene.go.state.phase is Passing.CLEAR


def test_a_person_who_steps_aside_when_asked_lets_the_robot_carry_on() -> None:
    go = GoAround(CONFIG, Trace())
    blocked = np.where(np.abs(LASER) < 0.3, 0.17, 8.0)
    t = 0.0
    for _ in range(round(3.5 / DT)):
        go.update(tick(t, snap=snapshot(laser=blocked)), AHEAD)
        t = round(t + DT, 9)
    assert go.state.phase is Passing.ASKING
    assert [e.user for e in go.trace] == [None]  # nobody recognised: for no one by name
    assert '"user"' not in go.trace.events[0].to_json()
    clear = go.update(tick(t, snap=snapshot()), AHEAD)
    assert clear == AHEAD and go.state.phase is Passing.CLEAR
    assert [e.event for e in go.trace] == [EventKind.SOUND_CUE]  # no backing off


def run(go: GoAround, scans: list[np.ndarray], yaws: list[float] | None = None,
        proposal: Proposal = AHEAD) -> list[Proposal]:  # fmt: skip
    out = []
    for k, scan in enumerate(scans):
        snap = snapshot(laser=scan)
        if yaws is not None:
            snap = replace(snap, pose=Pose(0.0, 0.0, yaws[k]))
        out.append(go.update(tick(round(k * DT, 9), snap=snap), proposal))
    return out


def test_closing_in_turning_away_or_attending_is_not_being_blocked() -> None:
    ticks = round(6.0 / DT)
    # Creeping up on what it means to reach: the range keeps falling.
    closing = [np.where(np.abs(LASER) < 0.3, 0.34 - 0.05 * k * DT, 8.0) for k in range(ticks)]
    go = GoAround(CONFIG, Trace())
    assert run(go, closing) == [AHEAD] * ticks and not go.trace.events
    # Turning away from a wall in a corner, the range flat.
    wall = [np.where(np.abs(LASER) < 0.3, 0.25, 8.0)] * ticks
    go = GoAround(CONFIG, Trace())
    assert run(go, wall, yaws=[0.15 * k for k in range(ticks)]) == [AHEAD] * ticks
    assert not go.trace.events
    # Stopped (nothing pulls it forward), or attention has the wheels.
    go = GoAround(CONFIG, Trace())
    stopped = AHEAD._replace(forward=0.0)
    assert run(go, wall, proposal=stopped) == [stopped] * ticks
    settled = AHEAD._replace(settled=True)
    assert run(go, wall, proposal=settled) == [settled] * ticks and not go.trace.events
    # The same range held, driving forward, is a block.
    go = GoAround(CONFIG, Trace())
    run(go, wall)
    assert [e.cue for e in go.trace] == ["excuse_me"]


def test_a_go_around_restored_from_its_record_goes_on_as_the_original() -> None:
    # What the state snapshot saves of the arbiter is its `Blockage` record, written out as
    # JSON and read back by its type hints: restored mid-way, it carries on the same.
    original, copy = Scene(), Scene()
    for _ in range(round(7.0 / DT)):  # asked at 3.5 s, backing off from 6.5 s
        original.step()
    assert original.go.state.phase is Passing.BACKING
    saved = json.loads(json.dumps(encode(original.go.state)))
    copy.go.state = decode(Blockage, saved)
    copy.x, copy.y, copy.yaw, copy.t = original.x, original.y, original.yaw, original.t
    for _ in range(round(10.0 / DT)):
        assert copy.step() == original.step()
    assert copy.go.state == original.go.state
