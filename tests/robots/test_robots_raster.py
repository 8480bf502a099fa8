"""The raster renderer draws what TinyRenderer draws: the same colours, the same people."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from robots_helpers import person, quiet_config, room

from bnet.robots import (
    LIGHTING_PRESETS,
    Lighting,
    Posture,
    Simulation,
    WorldError,
    WorldSpec,
    classroom_world,
    office_world,
)
from bnet.robots.people import HIDDEN_AT
from bnet.robots.raster import RasterScene
from bnet.robots.render import RenderRequest, SceneMirror, snapshot
from bnet.robots.sensors import camera_matrices

# The match the raster renderer keeps with TinyRenderer on every view below (docs/robots.md,
# "Two renderers"): nearly every pixel within 8 levels per channel, and each person covering
# the same pixels.
WITHIN = 8
MIN_SHARE = 0.99
MIN_IOU = 0.9


def request_of(
    sim: Simulation,
    *,
    eye: np.ndarray | None = None,
    target: np.ndarray | None = None,
    lighting: Lighting | None = None,
) -> RenderRequest:
    """The request `Simulation` would make now, or one from `eye` toward `target`."""
    if eye is None or target is None:
        eye, forward, up = sim.camera_pose()
    else:
        forward = (target - eye) / np.linalg.norm(target - eye)
        right = np.cross(forward, (0.0, 0.0, 1.0))
        up = np.cross(right / np.linalg.norm(right), forward)
    k = sim.robot.camera_intrinsics()
    view, projection = camera_matrices(sim.client, eye, forward, up, k, far=30.0)
    poses, wheels = snapshot(sim.client, sim.bodies)
    return RenderRequest(
        k, eye, forward, up, view, projection, 30.0, poses, wheels, lighting or Lighting()
    )


def without_people(sim: Simulation, request: RenderRequest) -> RenderRequest:
    """`request` with every person's parts moved out of sight."""
    poses = request.poses.copy()
    rows = {body: row for row, body in enumerate(sim.bodies.movable())}
    for person_ in sim.bodies.people.values():
        for body in person_.bodies():
            poses[rows[body], :3] = HIDDEN_AT
    return dataclasses.replace(request, poses=poses)


def people_mask(render, sim: Simulation, request: RenderRequest) -> np.ndarray:
    return (render(request) != render(without_people(sim, request))).any(axis=2)


def assert_matches(
    world: WorldSpec, requests: list[RenderRequest], sim: Simulation, *, people: bool = False
) -> None:
    """Every request's frames agree; with `people`, each view must show some of them."""
    mirror = SceneMirror(world, sim.config.drive)
    raster = RasterScene(world, sim.config.drive)
    try:
        for request in requests:
            tiny, drawn = mirror.render(request)[0], raster.render(request)
            close = (np.abs(tiny.astype(int) - drawn).max(axis=2) <= WITHIN).mean()
            assert close >= MIN_SHARE, f"only {close:.3%} of pixels within {WITHIN} levels"
            expected = people_mask(lambda r: mirror.render(r)[0], sim, request)
            assert expected.sum() >= 50 or not people, "nobody in view"
            if expected.sum() < 50:
                continue
            got = people_mask(raster.render, sim, request)
            iou = (expected & got).sum() / (expected | got).sum()
            assert iou >= MIN_IOU, f"people's pixels overlap {iou:.3f} IoU"
    finally:
        mirror.close()


def test_office_drive_matches_tinyrenderer():
    world = office_world()
    with Simulation(world, quiet_config(), seed=1) as sim:
        sim.robot.set_velocity(0.4, 0.3)
        requests = []
        for pan in (0.0, 0.9, -0.9):
            sim.robot.point_camera(pan, 0.0)
            sim.advance(1.5)
            requests.append(request_of(sim))
        sim.robot.point_camera(0.0, math.radians(-20.0))
        sim.robot.zoom_camera(math.radians(20.0))
        sim.advance(2.0)
        requests.append(request_of(sim))
        assert_matches(world, requests[:1], sim, people=True)
        assert_matches(world, requests[1:], sim)


@pytest.mark.parametrize("posture", list(Posture))
def test_people_in_every_posture_match(posture):
    world = room(people=(person(at=(3.5, 2.0)), person("Bob", shirt="blue", at=(4.5, 1.2))))
    with Simulation(world, quiet_config(), seed=0) as sim:
        for figure in sim.bodies.people.values():
            figure.set_posture(posture)
            figure.place()
        requests = [
            request_of(sim),
            request_of(sim, eye=np.array([5.5, 3.5, 1.2]), target=np.array([3.5, 2.0, 0.8])),
        ]
        assert_matches(world, requests, sim, people=True)


def test_cylinders_and_lighting_presets_match():
    world = classroom_world()
    with Simulation(world, quiet_config(), seed=0) as sim:
        eye, target = np.array([1.0, 1.5, 1.2]), np.array([5.0, 4.5, 0.3])
        requests = [
            request_of(sim, eye=eye, target=target, lighting=lighting)
            for lighting in LIGHTING_PRESETS.values()
        ]
        assert_matches(world, requests, sim)


def test_the_robot_seen_from_outside_matches():
    world = room()
    with Simulation(world, quiet_config(), seed=0) as sim:
        request = request_of(sim, eye=np.array([2.2, 2.6, 0.8]), target=np.array([1.0, 2.0, 0.2]))
        assert_matches(world, [request], sim)


def test_same_request_same_bytes():
    world = office_world()
    with Simulation(world, quiet_config(), seed=1) as sim:
        sim.advance(1.0)
        request = request_of(sim)
        first = RasterScene(world, sim.config.drive).render(request)
        again = RasterScene(world, sim.config.drive)
        assert again.render(request).tobytes() == first.tobytes()
        assert again.render(request).tobytes() == first.tobytes()


def test_simulation_with_the_raster_renderer_is_deterministic():
    config = quiet_config(camera_enabled=True, renderer="raster")
    frames = []
    for _ in range(2):
        with Simulation(office_world(), config, seed=3) as sim:
            sim.robot.set_velocity(0.3, 0.2)
            sim.advance(1.0)
            frame = sim.robot.camera()
            assert frame is not None and frame.rgb.shape == (240, 320, 3)
            frames.append(frame.rgb.tobytes())
    assert frames[0] == frames[1]


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"renderer": "opengl"}, "renderer must be one of tiny, raster"),
        ({"renderer": "raster", "async_render": True}, "async_render needs the tiny renderer"),
    ],
)
def test_renderer_choice_is_checked(overrides, message):
    with pytest.raises(WorldError, match=message):
        quiet_config(**overrides).validate()
