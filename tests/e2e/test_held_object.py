"""The office's requests hinge on kneeling with and without a parcel: the simulated user1
kneels 3.7-4.6 m in front of the robot in the office, with and without the cyan parcel the
program gives them, and the detector, trained in the studio as `bnet run` trains it, must
tell which.  The parcel is held in front of the shirt, so the two figures have almost one
silhouette; only the colors' proportions tell them apart (`PostureDetector.composition`)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from bnet.app.program import load_program
from bnet.app.training.models import CameraSetup, held_object, train_model
from bnet.app.wiring.mapping import world_spec
from bnet.perception.detector import PostureDetector
from bnet.robots import scenario as sim_scenario
from bnet.robots import specs
from bnet.robots.people import Posture
from bnet.robots.simulation import Simulation

OFFICE = Path(__file__).resolve().parents[2] / "tasks" / "office.bnet"
KNEELING = (Posture.KNEELING, Posture.KNEELING_WITH_OBJECT)
CAMERA = CameraSetup()


@pytest.fixture(scope="module")
def program():
    return load_program(OFFICE)


@pytest.fixture(scope="module")
def models(program):
    user = next(u for u in program.users if u.name == "user1")
    held = held_object(program, user)
    return [train_model(user, p.value, CAMERA, held=held) for p in KNEELING]


def office_frame(program, posture: Posture, distance: float, turn: float):
    """user1 in `posture`, `distance` m ahead of the robot in the office corridor, turned
    `turn` rad from facing it."""
    world = world_spec(next(w for w in program.worlds if w.name == "office"))
    x, y = world.robot_start.x + distance, world.robot_start.y
    cue = sim_scenario.Cue(
        "user1",
        sim_scenario.At(0.2),
        (sim_scenario.Appear((x, y), math.pi + turn), sim_scenario.ShowPosture(posture, 30.0)),
    )
    config = specs.RobotConfig(
        camera_width=CAMERA.width, camera_height=CAMERA.height, camera_hfov_deg=CAMERA.hfov_deg
    )
    with Simulation(world, config, scenario=sim_scenario.Scenario((cue,)), seed=1) as sim:
        sim.robot.point_camera(0.0, math.radians(CAMERA.tilt_deg))
        sim.advance(1.5)
        frame = sim.robot.camera()
    assert frame is not None
    return frame.rgb


# Users present themselves facing the robot (Approach); turned 23 degrees is checked nearer.
@pytest.mark.parametrize(
    ("distance", "turn"), [(3.7, 0.0), (4.0, 0.0), (4.3, 0.0), (4.6, 0.0), (3.7, 0.4), (4.0, 0.4)]
)
def test_kneeling_with_and_without_the_parcel(program, models, distance, turn):
    detector = PostureDetector(models)
    for posture in KNEELING:
        found = detector.detect(office_frame(program, posture, distance, turn))
        assert [d.posture for d in found] == [posture.value]
