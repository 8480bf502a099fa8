"""Laser and sonar ranges against walls at known distances."""

from __future__ import annotations

import math

import numpy as np
import pytest
from robots_helpers import WALL_HALF, person, quiet_config, room

from bnet.robots import Box, NoiseConfig, Pose2D


def laser_origin(sim) -> tuple[float, float]:
    position, _ = sim.bodies.robot.link_pose("laser_frame")
    return position[0], position[1]


def test_laser_geometry(make_sim):
    sim = make_sim(room())
    scan = sim.robot.laser()
    assert scan.ranges.shape == (181,)
    assert scan.angles[0] == pytest.approx(-math.pi / 2)
    assert scan.angles[-1] == pytest.approx(math.pi / 2)
    assert scan.angles[90] == pytest.approx(0.0)
    assert scan.max_range == 8.0
    assert 0.25 < scan.height < 0.4


def test_laser_ranges_match_known_walls(make_sim):
    sim = make_sim(room(start=Pose2D(2.0, 1.5, 0.0)))
    sim.advance(0.5)
    scan = sim.robot.laser()
    x, y = laser_origin(sim)
    yaw = sim.truth.robot_pose().yaw
    # Straight ahead the east wall's inner face, to the left the north wall, to the right
    # the south wall.
    assert scan.ranges[90] == pytest.approx(6.0 - WALL_HALF - x, abs=0.02)
    assert scan.ranges[180] == pytest.approx(4.0 - WALL_HALF - y, abs=0.03)
    assert scan.ranges[0] == pytest.approx(y - WALL_HALF, abs=0.03)
    # Every beam against the room's rectangle, by ray-box intersection.
    for angle, measured in zip(scan.angles, scan.ranges, strict=True):
        dx, dy = math.cos(angle + yaw), math.sin(angle + yaw)
        tx = (
            ((6.0 - WALL_HALF - x) / dx)
            if dx > 1e-9
            else ((WALL_HALF - x) / dx if dx < -1e-9 else math.inf)
        )
        ty = (
            ((4.0 - WALL_HALF - y) / dy)
            if dy > 1e-9
            else ((WALL_HALF - y) / dy if dy < -1e-9 else math.inf)
        )
        assert measured == pytest.approx(min(tx, ty, 8.0), abs=0.03)


def test_laser_beyond_range_reads_max_and_sees_obstacles(make_sim):
    world = room(start=Pose2D(1.0, 2.0, 0.0), boxes=(Box((3.0, 2.0), (0.4, 0.4, 0.5)),))
    sim = make_sim(world, quiet_config(laser_max_range=1.5))
    scan = sim.robot.laser()
    # The box's near face at x = 2.8 is beyond 1.5 m of range.
    assert scan.ranges[90] == 1.5
    sim2 = make_sim(world)
    x, _ = laser_origin(sim2)
    assert sim2.robot.laser().ranges[90] == pytest.approx(2.8 - x, abs=0.02)


def test_laser_sees_a_person_as_an_obstacle(make_sim):
    sim = make_sim(room(people=(person(at=(3.5, 2.0)),)))
    sim.advance(0.1)
    x, _ = laser_origin(sim)
    ahead = sim.robot.laser().ranges[85:96]
    # The person's legs stand 3.5 m +- 0.08 m from the origin, well before the far wall.
    assert ahead.min() == pytest.approx(3.5 - x - 0.075, abs=0.05)


def test_laser_noise_has_the_configured_spread(make_sim):
    noisy = quiet_config(
        noise=NoiseConfig(
            laser_range=0.02, sonar_range=0.0, odometry_per_meter=0.0, pose_xy=0.0, pose_yaw=0.0
        )
    )
    clean = make_sim(room())
    sim = make_sim(room(), noisy, seed=11)
    difference = sim.robot.laser().ranges - clean.robot.laser().ranges
    assert 0.012 < float(np.std(difference)) < 0.03


def test_sonar_rings_front_and_rear(make_sim):
    sim = make_sim(room(start=Pose2D(3.0, 2.0, 0.0)))
    sim.advance(0.5)
    sonar = sim.robot.sonar()
    assert sonar.front.shape == (8,) and sonar.rear.shape == (8,)
    assert sonar.max_range == 5.0
    pose = sim.truth.robot_pose()
    # Transducer 3 and 4 of the front ring look +-10 deg ahead at the east wall; the rear
    # ring's 3 and 4 look +-170 deg at the west wall.  A cone reads its nearest echo, so it
    # is at most the axis distance and no less than the distance at the cone's edge.
    front_axis = 6.0 - WALL_HALF - (pose.x + 0.04 + 0.21 * math.cos(math.radians(10)))
    rear_axis = (pose.x - 0.08 - 0.21 * math.cos(math.radians(10))) - WALL_HALF
    edge = math.cos(math.radians(22.0))
    for value in sonar.front[3:5]:
        assert front_axis * edge - 0.02 <= value <= front_axis / math.cos(math.radians(10))
    for value in sonar.rear[3:5]:
        assert rear_axis * edge - 0.02 <= value <= rear_axis / math.cos(math.radians(10))
    # Side transducers (+-90 deg) see the north and south walls 2 m away.
    side = 2.0 - WALL_HALF - 0.21
    assert sonar.front[0] == pytest.approx(side, abs=0.1)
    assert sonar.front[7] == pytest.approx(side, abs=0.1)


def test_rear_sonar_sees_an_obstacle_behind(make_sim):
    world = room(start=Pose2D(3.0, 2.0, 0.0), boxes=(Box((2.2, 2.0), (0.3, 0.6, 0.5)),))
    sim = make_sim(world)
    sim.advance(0.2)
    sonar = sim.robot.sonar()
    pose = sim.truth.robot_pose()
    # The box's east face is at x = 2.35; the rear transducers sit about 0.29 m behind the
    # axle, so the echo is near 0.36 m.
    assert min(sonar.rear[3:5]) == pytest.approx(pose.x - 0.29 - 2.35, abs=0.05)
    assert min(sonar.front[3:5]) > 2.0


def test_ray_casts_on_all_cores_hit_what_one_core_hits(make_sim):
    # RAY_THREADS splits a batch over threads for speed; the hits must not depend on it.
    from bnet.robots import office_world
    from bnet.robots.sensors import RAY_THREADS

    assert RAY_THREADS != 1  # else this test compares the default with itself
    sim = make_sim(office_world())
    rng = np.random.default_rng(3)
    starts = np.column_stack([rng.uniform(0, 18, 400), rng.uniform(0, 10, 400), np.full(400, 0.3)])
    angles = rng.uniform(-math.pi, math.pi, 400)
    ends = starts + 8.0 * np.column_stack([np.cos(angles), np.sin(angles), np.zeros(400)])
    one = sim.client.rayTestBatch(starts.tolist(), ends.tolist(), numThreads=1)
    many = sim.client.rayTestBatch(starts.tolist(), ends.tolist(), numThreads=RAY_THREADS)
    assert [(hit[0], hit[2]) for hit in many] == [(hit[0], hit[2]) for hit in one]
    assert sum(hit[0] >= 0 for hit in one) > 100  # most rays meet something
