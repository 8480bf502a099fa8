"""Differential drive: what the wheels do against what was commanded."""

from __future__ import annotations

import math

import pytest
from robots_helpers import quiet_config, room

from bnet.robots import DriveLimits, NoiseConfig, Pose2D
from bnet.robots.pioneer import WHEEL_RADIUS, WHEEL_TRACK


def test_straight_line_matches_commanded_speed(make_sim):
    sim = make_sim(room())
    sim.advance(0.5)  # settle on the wheels
    start = sim.truth.robot_pose()
    sim.robot.set_velocity(0.4, 0.0)
    sim.advance(2.0)  # 0.5 m/s^2 reaches 0.4 m/s after 0.8 s
    mid = sim.truth.robot_pose()
    sim.advance(2.0)
    end = sim.truth.robot_pose()
    # Cruising for the last 2 s: 0.8 m straight ahead.
    assert math.hypot(end.x - mid.x, end.y - mid.y) == pytest.approx(0.8, abs=0.02)
    assert abs(end.y - start.y) < 0.02
    assert abs(end.yaw - start.yaw) < math.radians(1.0)
    _, _, left_rate, right_rate = sim.bodies.robot.wheel_states()
    assert left_rate * WHEEL_RADIUS == pytest.approx(0.4, abs=0.01)
    assert right_rate * WHEEL_RADIUS == pytest.approx(0.4, abs=0.01)
    odo = sim.robot.odometry()
    assert odo.forward == pytest.approx(0.4, abs=0.01)
    assert math.hypot(odo.x, odo.y) == pytest.approx(
        math.hypot(end.x - start.x, end.y - start.y) + 0.0, abs=0.05
    )


def test_turn_in_place_matches_commanded_rate(make_sim):
    sim = make_sim(room(start=Pose2D(3.0, 2.0, 0.0)))
    sim.advance(0.5)
    rate = math.radians(60.0)
    sim.robot.set_velocity(0.0, rate)
    sim.advance(1.0)  # 200 deg/s^2 reaches 60 deg/s in 0.3 s
    before = sim.truth.robot_pose()
    sim.advance(1.0)
    after = sim.truth.robot_pose()
    turned = (after.yaw - before.yaw) % (2 * math.pi)
    assert turned == pytest.approx(rate * 1.0, abs=math.radians(2.0))
    # Turning on the spot: the centre barely moves.
    assert math.hypot(after.x - before.x, after.y - before.y) < 0.03
    _, _, left_rate, right_rate = sim.bodies.robot.wheel_states()
    expected_wheel = rate * WHEEL_TRACK / 2 / WHEEL_RADIUS
    assert right_rate == pytest.approx(expected_wheel, rel=0.03)
    assert left_rate == pytest.approx(-expected_wheel, rel=0.03)
    assert sim.robot.odometry().turn == pytest.approx(rate, rel=0.03)


def test_speed_and_acceleration_limits(make_sim):
    limits = DriveLimits(max_speed=1.2, accel=0.5)
    sim = make_sim(room(start=Pose2D(0.6, 2.0, 0.0)), quiet_config(drive=limits))
    sim.advance(0.2)
    sim.robot.set_velocity(5.0, 0.0)  # clamped to 1.2 m/s
    sim.advance(1.0)
    # After 1 s at 0.5 m/s^2 the robot can only be doing 0.5 m/s.
    assert sim.robot.odometry().forward == pytest.approx(0.5, abs=0.05)
    sim.robot.set_velocity(0.0, 100.0)
    assert sim.bodies.robot.target[1] == pytest.approx(math.radians(300.0))


def test_odometry_noise_is_proportional_to_distance(make_sim):
    noisy = quiet_config(
        noise=NoiseConfig(
            odometry_per_meter=0.05, laser_range=0.0, sonar_range=0.0, pose_xy=0.0, pose_yaw=0.0
        )
    )
    clean = make_sim(room(), seed=3)
    sim = make_sim(room(), noisy, seed=3)
    for s in (clean, sim):
        s.advance(1.0)
    # Standing still, the noise has nothing to scale: no drift.
    assert sim.robot.odometry().x == pytest.approx(clean.robot.odometry().x, abs=1e-5)
    for s in (clean, sim):
        s.robot.set_velocity(0.5, 0.0)
        s.advance(6.0)
    assert sim.truth.robot_pose().x == pytest.approx(clean.truth.robot_pose().x, abs=1e-6)
    error = math.hypot(
        sim.robot.odometry().x - clean.robot.odometry().x,
        sim.robot.odometry().y - clean.robot.odometry().y,
    )
    assert error > 1e-3  # the noise is there...
    assert error < 0.3  # ...and about 5 % of 2.6 m at most


def test_pose_estimate_is_truth_plus_configured_noise(make_sim):
    sim = make_sim(room(), quiet_config(noise=NoiseConfig(pose_xy=0.05, pose_yaw=0.0)), seed=5)
    errors = []
    for _ in range(40):
        sim.advance(0.2)
        estimate, truth = sim.robot.pose_estimate(), sim.truth.robot_pose()
        errors.append(estimate.x - truth.x)
    spread = (sum(e * e for e in errors) / len(errors)) ** 0.5
    assert 0.03 < spread < 0.08
    assert sim.robot.pose_estimate().std_xy == 0.05
