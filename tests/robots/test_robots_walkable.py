"""People walk around walls and furniture instead of through them."""

from __future__ import annotations

import itertools
import math

import pytest
from robots_helpers import person, room

from bnet.robots import Approach, At, Cue, Pose2D, Scenario, WalkTo, Wall, office_world
from bnet.robots.walkable import WalkableGrid

# A wall across the room from y = 0 to y = 3 at x = 3: the way round is the gap at the top.
DIVIDED = {"extra_walls": (Wall((3.0, 0.0), (3.0, 3.0)),)}


def crossed_the_wall(track: list[tuple[float, float]]) -> bool:
    """Did any step of the track pass through the divider's footprint?"""
    for (x0, y0), (x1, y1) in itertools.pairwise(track):
        if (x0 - 3.0) * (x1 - 3.0) <= 0 and min(y0, y1) < 3.05:
            return True
    return False


def test_office_paths_go_through_doors():
    world = office_world()
    grid = WalkableGrid(world)
    sight = WalkableGrid(world, clearance=0.0)
    path = grid.plan((3.0, 9.0), (15.0, 2.0))  # room N1 to room S3
    assert path is not None and path[-1] == (15.0, 2.0)
    legs = zip([(3.0, 9.0), *path], path, strict=False)
    assert all(sight.line_is_free(a, b) for a, b in legs)  # no leg cuts a wall
    assert not sight.line_is_free((3.0, 9.0), (15.0, 2.0))
    # Through the doors at x = 3 (north) and x = 15 (south).
    assert any(abs(x - 3.0) < 0.5 and 5.5 < y < 6.5 for x, y in path)
    assert any(abs(x - 15.0) < 0.5 and 3.5 < y < 4.5 for x, y in path)


def test_no_way_through_gives_none():
    world = room(extra_walls=(Wall((3.0, 0.0), (3.0, 4.0)),))
    assert WalkableGrid(world).plan((1.5, 2.0), (4.5, 2.0)) is None


def test_walk_to_goes_round_a_wall(make_sim):
    world = room(people=(person(at=(2.0, 1.0)),), start=Pose2D(5.0, 3.5, 0.0), **DIVIDED)
    scenario = Scenario((Cue("Alice", At(0.0), (WalkTo(((4.5, 1.0),)),)),))
    sim = make_sim(world, scenario=scenario)
    track = []
    for _ in range(120):
        sim.advance(0.1)
        alice = sim.truth.person("Alice")
        track.append((alice.x, alice.y))
    assert track[-1] == pytest.approx((4.5, 1.0))
    assert not crossed_the_wall(track)
    assert max(y for _, y in track) > 3.0  # went round the end of the wall


def approach_track(make_sim, robot_x: float):
    """Alice, behind the divider, presents herself to a robot at `robot_x` facing the wall."""
    world = room(people=(person(at=(1.5, 1.0)),), start=Pose2D(robot_x, 1.0, math.pi), **DIVIDED)
    scenario = Scenario((Cue("Alice", At(0.0), (Approach(1.2),)),))
    sim = make_sim(world, scenario=scenario)
    track = []
    for _ in range(150):
        sim.advance(0.1)
        alice = sim.truth.person("Alice")
        track.append((alice.x, alice.y))
    return sim, track


def test_approach_goes_round_a_wall_and_stops_in_sight(make_sim):
    sim, track = approach_track(make_sim, robot_x=4.0)
    robot = sim.truth.robot_pose()
    alice = sim.truth.person("Alice")
    assert not crossed_the_wall(track)
    assert math.hypot(alice.x - robot.x, alice.y - robot.y) <= 1.25
    assert alice.x > 3.0  # on the robot's side of the wall
    # Facing the wall 1 m off, the robot has no free spot in view: she waits beside it for it
    # to turn.
    assert alice.activity == "Approach"


def test_approach_with_room_only_near_the_robot_presents_there(make_sim):
    # 1.5 m from the wall there is no room to wait farther off (2.4 m), but there is at the
    # distance itself: she stands there, in front, and is done.
    sim, track = approach_track(make_sim, robot_x=4.5)
    robot = sim.truth.robot_pose()
    alice = sim.truth.person("Alice")
    assert not crossed_the_wall(track)
    gap = math.hypot(alice.x - robot.x, alice.y - robot.y)
    bearing = math.remainder(math.atan2(alice.y - robot.y, alice.x - robot.x) - robot.yaw, math.tau)
    assert 0.85 * 1.2 <= gap <= 1.15 * 1.2
    assert abs(bearing) < math.radians(20)
    assert alice.activity == "idle"


def test_a_route_field_leads_through_the_doors_to_its_goal():
    from bnet.robots.walkable import RouteField

    world = office_world()
    grid = WalkableGrid(world, clearance=0.3)
    goal = (15.0, 2.0)  # room S3, behind its door
    field = RouteField(grid, goal)
    here = (3.0, 9.0)  # room N1
    track = [here]
    for _ in range(60):
        waypoint = field.waypoint(here)
        assert waypoint is not None
        step = min(1.0, math.dist(here, waypoint))
        if step < 1e-6:
            break
        here = (
            here[0] + (waypoint[0] - here[0]) / math.dist(here, waypoint) * step,
            here[1] + (waypoint[1] - here[1]) / math.dist(here, waypoint) * step,
        )
        assert grid.is_free(here) or math.dist(here, goal) < 0.8
        track.append(here)
        if math.dist(here, goal) < 0.5:
            break
    assert math.dist(here, goal) < 0.5
    # Geodesic, not straight: the way out of N1 and into S3 is longer than the crow flies.
    assert field.distance[grid.cell((3.0, 9.0))] > math.dist((3.0, 9.0), goal) + 1.0


def test_lines_tried_together_judge_each_line_as_it_alone_is_judged():
    # Sampled as np.linspace samples one segment, every sample point the same: the batch is
    # a speed-up, never a different answer (a route's look-ahead tries dozens per tick).
    import numpy as np

    grid = WalkableGrid(office_world())
    rng = np.random.default_rng(7)
    answers: set[bool] = set()
    for _ in range(40):
        start = (float(rng.uniform(0.0, 18.0)), float(rng.uniform(0.0, 10.0)))
        ends = [(float(x), float(y)) for x, y in rng.uniform((0.0, 0.0), (18.0, 10.0), (25, 2))]
        ends.append(start)  # a segment of length 0
        one_by_one = []
        for end in ends:
            steps = max(1, math.ceil(math.dist(start, end) / (grid.resolution / 2)))
            t = np.linspace(0.0, 1.0, steps + 1)
            cols = np.floor((start[0] + (end[0] - start[0]) * t - grid.origin[0]) / grid.resolution)
            rows = np.floor((start[1] + (end[1] - start[1]) * t - grid.origin[1]) / grid.resolution)
            cols = np.clip(cols.astype(np.int64), 0, grid.cols - 1)
            rows = np.clip(rows.astype(np.int64), 0, grid.rows - 1)
            one_by_one.append(bool(grid.free[rows, cols].all()))
        assert grid.lines_are_free(start, ends).tolist() == one_by_one
        assert [grid.line_is_free(start, end) for end in ends] == one_by_one
        answers.update(one_by_one)
    assert answers == {True, False}  # both answers were exercised
    assert grid.lines_are_free((1.0, 1.0), []).tolist() == []
