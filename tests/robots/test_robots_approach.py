"""The approach state machine (robots/approach.py), one phase at a time: a stand-in person
who walks the moment they are told to (`arrive`) and turns at once, on the real stage of a
6 x 4 m room with its walls."""

from __future__ import annotations

import math

import pytest
from robots_helpers import room

from bnet.robots.approach import NOTICE_MARGIN, NOTICE_WAIT, ApproachState, Phase, Presenter
from bnet.robots.specs import Pose2D
from bnet.robots.stage import Stage
from bnet.robots.walkable import WalkableGrid

DISTANCE = 2.5


class Walker:
    """Stands in for `robots.people.Person`: a position, a heading and a planned walk."""

    def __init__(self, x: float, y: float, yaw: float = 0.0) -> None:
        self.x, self.y, self.yaw = x, y, yaw
        self.route: list[tuple[float, float]] = []

    @property
    def walking(self) -> bool:
        return bool(self.route)

    moving = walking

    def walk(self, route, speed: float) -> None:
        self.route = list(route)

    def stop(self) -> None:
        self.route = []

    def face(self, yaw: float) -> None:
        self.yaw = yaw

    def arrive(self) -> None:
        self.x, self.y = self.route[-1]
        self.route = []


class Scene:
    def __init__(self, robot: Pose2D) -> None:
        world = room(start=robot)
        self.robot = robot
        self.stage = Stage(
            world,
            lambda: (self.robot.x, self.robot.y),
            lambda: self.robot.yaw,
            WalkableGrid(world),
            WalkableGrid(world, clearance=0.0),
        )
        self.presenter = Presenter(self.stage, lambda person: [])
        self.state = ApproachState()

    def advance(self, walker: Walker, seconds: float = 0.1) -> bool:
        self.stage.now += seconds
        return self.presenter.advance(walker, DISTANCE, 1.4, self.state)  # type: ignore[arg-type]

    def gap(self, walker: Walker) -> float:
        return math.hypot(walker.x - self.robot.x, walker.y - self.robot.y)


def walk_and_wait(scene: Scene, walker: Walker, updates: int = 5) -> bool:
    """Advance a few updates, arriving wherever the walker is sent."""
    for _ in range(updates):
        if scene.advance(walker):
            return True
        if walker.walking:
            walker.arrive()
    return False


def test_walk_to_the_noticing_spot_then_step_in_once_noticed() -> None:
    scene = Scene(Pose2D(1.0, 2.0, 0.0))  # still: it has noticed whoever waits before it
    walker = Walker(5.5, 3.5)
    assert not scene.advance(walker) and scene.state.phase is Phase.WALK
    assert walker.route[-1] == pytest.approx((1.0 + DISTANCE + NOTICE_MARGIN, 2.0))
    walker.arrive()
    assert not scene.advance(walker)  # turns to face the robot
    assert not scene.advance(walker) and scene.state.phase is Phase.STEP_IN
    assert not scene.advance(walker)  # the step in
    assert walker.route[-1] == pytest.approx((1.0 + DISTANCE, 2.0))
    walker.arrive()
    assert scene.advance(walker)
    assert abs(math.remainder(walker.yaw - math.pi, math.tau)) < 1e-9


def test_a_robot_that_has_not_noticed_them_is_given_notice_wait() -> None:
    scene = Scene(Pose2D(1.0, 2.0, 0.0))
    scene.stage.robot_speed = 0.5  # as if driving on: not slowed for them
    walker = Walker(1.0 + DISTANCE + NOTICE_MARGIN, 2.0, yaw=math.pi)
    assert not scene.advance(walker) and scene.state.phase is Phase.NOTICED
    waited = scene.stage.now
    while scene.state.phase is Phase.NOTICED:
        assert not scene.advance(walker)
    assert scene.state.phase is Phase.STEP_IN
    assert scene.stage.now - waited == pytest.approx(NOTICE_WAIT, abs=0.11)


def test_someone_before_a_robot_that_stopped_for_them_steps_in_at_once() -> None:
    scene = Scene(Pose2D(1.0, 2.0, 0.0))
    walker = Walker(1.0 + DISTANCE * 1.1, 2.0)  # within PRESENTED_BAND, her back to it
    assert not scene.advance(walker) and scene.state.phase is Phase.STEP_IN
    assert walker.route == [pytest.approx((1.0 + DISTANCE, 2.0))]  # no walk out and back
    walker.arrive()
    assert not scene.advance(walker)  # turns round
    assert scene.advance(walker)


def test_step_in_starts_over_when_the_robot_turns_away() -> None:
    scene = Scene(Pose2D(1.0, 2.0, 0.0))
    walker = Walker(1.0 + DISTANCE + NOTICE_MARGIN, 2.0, yaw=math.pi)
    scene.state.phase = Phase.STEP_IN
    scene.robot = Pose2D(1.0, 2.0, math.pi / 2)  # now it faces +y: she is out of its view
    assert not scene.advance(walker) and scene.state.phase is Phase.WALK
    assert walker.walking  # to a spot in front of it again


def test_no_room_farther_off_presents_at_the_distance_itself() -> None:
    # The robot faces the east wall 2.8 m away: no noticing spot at 3.7 m, one at 2.5 m.
    scene = Scene(Pose2D(3.2, 2.0, 0.0))
    scene.stage.robot_speed = 0.5  # not slowing for her: she waits NOTICE_WAIT there
    walker = Walker(1.0, 3.0)
    assert not scene.advance(walker) and scene.state.phase is Phase.WALK
    walker.arrive()
    assert scene.gap(walker) == pytest.approx(DISTANCE)  # (8 degrees aside: the wall)
    assert not scene.advance(walker)  # turns to face it
    arrived = scene.stage.now
    while not scene.advance(walker):
        assert scene.state.phase is Phase.NEAR and not walker.walking
    assert scene.stage.now - arrived == pytest.approx(NOTICE_WAIT, abs=0.11)


def test_with_no_spot_in_front_they_wait_cornered_until_the_robot_turns() -> None:
    scene = Scene(Pose2D(4.5, 2.0, 0.0))  # facing the wall 1.5 m ahead
    walker = Walker(1.0, 2.0)
    for _ in range(150):  # 15 s: walks up behind it and waits there
        assert not scene.advance(walker)
        if walker.walking:
            walker.arrive()
    assert scene.state.phase is Phase.CORNERED
    assert scene.gap(walker) == pytest.approx(DISTANCE, abs=0.1)
    scene.robot = Pose2D(4.5, 2.0, math.pi)  # it turns toward the room, and her
    assert walk_and_wait(scene, walker, updates=10)
    assert scene.state.phase is Phase.STEP_IN


def test_too_near_with_no_spot_in_front_they_back_away() -> None:
    # The robot drove up to her and drives on: 1.2 m before it, with no spot at 2.5 m (nor
    # farther) free, she steps straight back to 2.5 m.  (Were it stopped for her, she would
    # step back all the same, as one presented already: STEP_IN.)
    scene = Scene(Pose2D(2.8, 2.0, 0.0))
    scene.stage.robot_speed = 0.5
    walker = Walker(4.0, 2.0, yaw=math.pi)
    scene.presenter.claims = lambda person: [((5.3, 2.0), None)]  # someone stands there
    assert not scene.advance(walker) and scene.state.phase is Phase.BACKING
    assert walker.route[-1] == pytest.approx((2.8 + DISTANCE, 2.0))
    walker.arrive()
    # Backed off, still with no spot in front, she waits there as one cornered.
    arrived = scene.stage.now
    while not scene.advance(walker):
        assert scene.state.phase is Phase.CORNERED and not walker.walking
    assert scene.stage.now - arrived == pytest.approx(NOTICE_WAIT + 0.1, abs=0.11)
