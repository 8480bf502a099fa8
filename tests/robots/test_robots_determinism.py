"""One seed, one stream: two runs with a seed give identical sensor readings."""

from __future__ import annotations

import math

import numpy as np
from robots_helpers import quiet_config

from bnet.robots import (
    At,
    Cue,
    NoiseConfig,
    Posture,
    RobotConfig,
    Scenario,
    ShowPosture,
    Simulation,
    WalkTo,
    office_world,
)

NOISY = NoiseConfig(
    laser_range=0.01,
    sonar_range=0.03,
    odometry_per_meter=0.02,
    pose_xy=0.05,
    pose_yaw=math.radians(2.0),
    camera_pixel=2.0,
)
SCENARIO = Scenario(
    (Cue("User1", At(0.2), (WalkTo(((5.0, 5.5),)), ShowPosture(Posture.ARMS_UP, 0.5))),)
)


def stream(sim: Simulation, seconds: float) -> list[tuple]:
    out = []
    sim.robot.set_velocity(0.5, 0.2)
    sim.robot.point_camera(0.3, 0.1)
    for _ in range(round(seconds / 0.1)):
        sim.advance(0.1)
        odo, pose = sim.robot.odometry(), sim.robot.pose_estimate()
        frame = sim.robot.camera()
        out.append(
            (
                sim.robot.laser().ranges.copy(),
                sim.robot.sonar().front.copy(),
                sim.robot.sonar().rear.copy(),
                (odo.x, odo.y, odo.yaw),
                (pose.x, pose.y, pose.yaw),
                None if frame is None else frame.rgb.copy(),
            )
        )
    return out


def same(a: list[tuple], b: list[tuple]) -> bool:
    for row_a, row_b in zip(a, b, strict=True):
        for x, y in zip(row_a, row_b, strict=True):
            if x is None or y is None:
                if x is not y:
                    return False
            elif not np.array_equal(np.asarray(x), np.asarray(y)):
                return False
    return True


def test_same_seed_same_streams_and_reset_replays():
    config = RobotConfig(noise=NOISY, camera_enabled=True)
    with (
        Simulation(office_world(), config, scenario=SCENARIO, seed=7) as one,
        Simulation(office_world(), config, scenario=SCENARIO, seed=7) as two,
    ):
        first, second = stream(one, 1.5), stream(two, 1.5)
        assert same(first, second)
        assert first[-1][5] is not None
        one.reset(seed=7)
        assert same(stream(one, 1.5), first)
        one.reset(seed=8)
        assert not same(stream(one, 1.5), first)


def test_noise_sources_are_independent():
    # Turning the laser noise off must not change the sonar's noise stream.
    base = quiet_config(noise=NOISY)
    other = quiet_config(
        noise=NoiseConfig(
            laser_range=0.0,
            sonar_range=0.03,
            odometry_per_meter=0.02,
            pose_xy=0.05,
            pose_yaw=math.radians(2.0),
        )
    )
    with (
        Simulation(office_world(), base, seed=3) as a,
        Simulation(office_world(), other, seed=3) as b,
    ):
        a.advance(0.5)
        b.advance(0.5)
        assert np.array_equal(a.robot.sonar().front, b.robot.sonar().front)
        assert not np.array_equal(a.robot.laser().ranges, b.robot.laser().ranges)
