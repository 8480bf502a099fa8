"""The PTZ camera: rendered people and markers land where the intrinsics say they should."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from robots_helpers import person, quiet_config, room

from bnet.robots import LIGHTING_PRESETS, Pose2D, Posture, Target, WorldSpec, office_world
from bnet.robots.colors import PALETTE


def camera_config(**overrides: object):
    return quiet_config(camera_enabled=True, **overrides)


def project(sim, point: tuple[float, float, float]) -> tuple[float, float]:
    eye, forward, up = sim.camera_pose()
    k = sim.robot.camera_intrinsics()
    rel = np.asarray(point) - eye
    right = np.cross(forward, up)
    depth = rel @ forward
    return k.cx + k.fx * (rel @ right) / depth, k.cy - k.fy * (rel @ up) / depth


def nearest_palette(pixel: np.ndarray, names: list[str]) -> str:
    """The palette color nearest to `pixel` under any shading factor in [0.4, 1.2]
    (the renderer's diffuse lighting scales a face's color)."""
    p = np.asarray(pixel, dtype=float)

    def distance(name: str) -> float:
        c = np.array(PALETTE[name]) * 255
        shade = float(np.clip(p @ c / max(c @ c, 1e-6), 0.4, 1.2))
        return float(np.linalg.norm(p - shade * c))

    return min(names, key=distance)


def test_frame_shape_intrinsics_and_stamps(make_sim):
    sim = make_sim(room(), camera_config())
    frame = sim.robot.camera()
    latency = sim.config.camera_latency
    sim.advance(latency - 0.01)
    assert sim.robot.camera() is None  # exposed at t = 0, delivered after the latency
    sim.advance(0.02)
    frame = sim.robot.camera()
    assert frame.rgb.shape == (240, 320, 3) and frame.rgb.dtype == np.uint8
    assert frame.stamp == 0.0
    k = frame.intrinsics
    assert (k.cx, k.cy) == (159.5, 119.5)
    assert k.hfov == pytest.approx(math.radians(48.0))
    assert k.fx == pytest.approx(160.0 / math.tan(math.radians(24.0)))
    assert frame.height == pytest.approx(0.477, abs=1e-6)
    sim.advance(0.5)
    assert sim.robot.camera().stamp == pytest.approx(round(sim.time - latency, 1))


def test_shirt_color_where_the_person_stands(make_sim):
    sim = make_sim(room(people=(person(shirt="red", at=(4.5, 2.0)),)), camera_config())
    sim.advance(0.2)
    frame = sim.robot.camera()
    alice = sim.bodies.people["Alice"]
    u, v = project(sim, alice.to_world((0.0, 0.0, 1.10)))
    assert 0 <= u < 320 and 0 <= v < 240
    patch = frame.rgb[int(v) - 2 : int(v) + 3, int(u) - 2 : int(u) + 3].reshape(-1, 3)
    choices = ["red", "orange", "blue", "green", "wall", "floor", "denim", "skin_light"]
    assert nearest_palette(np.median(patch, axis=0), choices) == "red"
    # Where nobody stands (left of her) there is wall or floor, not shirt.
    left = frame.rgb[int(v), max(int(u) - 60, 0)]
    assert nearest_palette(left, choices) != "red"


def test_regions_stack_in_the_detector_order(make_sim):
    sim = make_sim(room(people=(person(shirt="green", at=(5.5, 2.0)),)), camera_config())
    sim.robot.point_camera(0.0, math.radians(8.0))
    sim.advance(0.5)
    frame = sim.robot.camera()
    alice = sim.bodies.people["Alice"]
    names = ["hair_brown", "skin_light", "green", "denim", "black", "wall", "floor"]
    # (part, where on it in the person frame at 1.75 m, expected color)
    probes = [
        ("hair", (0.0, 0.0, 1.72), "hair_brown"),
        ("face", (0.0, 0.0, 1.57), "skin_light"),
        ("shirt", (0.0, 0.0, 1.15), "green"),
        ("trousers", (0.0, 0.10, 0.5), "denim"),
        ("shoes", (0.1, 0.10, 0.04), "black"),
    ]
    rows = []
    for part, local, color in probes:
        u, v = project(sim, alice.to_world(local))
        assert 0 <= u < 320 and 0 <= v < 240, part
        pixel = frame.rgb[round(v), round(u)]
        assert nearest_palette(pixel, names) == color, (part, pixel)
        rows.append(v)
    assert rows == sorted(rows)  # hair above skin above shirt above trousers above shoes


def top_row_of(frame, color: str, column: int) -> int:
    target = np.array(PALETTE[color]) * 255
    col = frame.rgb[:, column].astype(float)
    close = np.where(
        np.abs(col / np.maximum(col.sum(1, keepdims=True), 1) - target / target.sum()).sum(1) < 0.08
    )[0]
    return int(close.min()) if close.size else -1


def test_postures_change_what_the_camera_sees(make_sim):
    sim = make_sim(room(people=(person(shirt="orange", at=(5.0, 2.0)),)), camera_config())
    sim.robot.point_camera(0.0, math.radians(14.0))
    sim.advance(0.5)
    alice = sim.bodies.people["Alice"]
    u, _ = project(sim, alice.to_world((0.0, 0.0, 1.0)))
    standing_top = top_row_of(sim.robot.camera(), "orange", int(u))
    alice.set_posture(Posture.KNEELING)
    sim.advance(0.2)
    kneeling_top = top_row_of(sim.robot.camera(), "orange", int(u))
    assert standing_top >= 0 and kneeling_top > standing_top + 10  # the shirt drops
    alice.set_posture(Posture.ARMS_UP)
    sim.advance(0.2)
    sleeve_u, _ = project(sim, alice.to_world((0.0, 0.245, 1.6)))
    frame = sim.robot.camera()
    _, head_v = project(sim, alice.to_world((0.0, 0.0, 1.60)))
    sleeve_top = top_row_of(frame, "orange", int(sleeve_u))
    assert 0 <= sleeve_top < head_v  # sleeves above the face


def test_marker_on_the_optical_axis_lands_at_the_principal_point(make_sim):
    world = room(targets=(Target("T", (4.0, 2.0), "magenta", height=1.6, radius=0.1),))
    sim = make_sim(world, camera_config())
    sim.advance(0.2)
    frame = sim.robot.camera()
    eye, _, _ = sim.camera_pose()
    target = np.array(PALETTE["magenta"]) * 255
    rgb = frame.rgb.astype(float)
    chroma = rgb / np.maximum(rgb.sum(2, keepdims=True), 1)
    mask = np.abs(chroma - target / target.sum()).sum(2) < 0.08
    columns = np.where(mask.any(0))[0]
    centre = (columns.min() + columns.max()) / 2
    k = frame.intrinsics
    assert centre == pytest.approx(k.cx + k.fx * (2.0 - eye[1]) / (4.0 - eye[0]), abs=1.5)
    width = columns.max() - columns.min() + 1
    assert width == pytest.approx(k.fx * 0.2 / (4.0 - 0.1 - eye[0]), abs=3)


def test_a_frame_reports_the_ptz_readings_not_the_bodys_pitch(make_sim):
    """The P3DX has no tilt sensor: a frame's tilt and height are what the robot knows (head
    reading, calibrated mount), while the body pitches under the view (docs/robots.md)."""
    sim = make_sim(room(start=Pose2D(0.6, 2.0, 0.0)), camera_config())
    sim.robot.point_camera(0.0, 0.1)
    pitches = []
    for forward in (0.5, 0.0):  # speed up, then brake
        sim.robot.set_velocity(forward, 0.0)
        for _ in range(15):
            sim.advance(0.1)
            frame = sim.robot.camera()
            assert frame.height == pytest.approx(0.477, abs=1e-6)
            # the head's reading at the exposure, 0.1 s ago
            assert frame.tilt == pytest.approx(min(0.1, math.radians(70.0) * frame.stamp))
            _, forward_axis, _ = sim.camera_pose()
            pitches.append(math.asin(forward_axis[2]) - sim.robot.ptz().tilt)
    assert max(abs(p) for p in pitches) > math.radians(0.05)  # the body did pitch


def test_pan_and_tilt_respect_their_speed_limits(make_sim):
    sim = make_sim(room(), camera_config())
    sim.robot.point_camera(math.radians(90.0), math.radians(60.0))
    sim.advance(0.5)
    ptz = sim.robot.ptz()
    assert ptz.pan == pytest.approx(math.radians(45.0), abs=1e-6)
    assert ptz.tilt == pytest.approx(math.radians(35.0), abs=1e-6)
    sim.advance(1.0)
    assert sim.robot.ptz().pan == pytest.approx(math.radians(90.0))
    sim.robot.point_camera(math.radians(500.0), 0.0)
    sim.advance(3.0)
    assert sim.robot.ptz().pan == pytest.approx(math.radians(100.0))  # mechanical limit
    sim.robot.zoom_camera(math.radians(20.0))
    sim.advance(2.0)
    assert sim.robot.camera_intrinsics().hfov == pytest.approx(math.radians(20.0))
    assert sim.robot.camera().pan == pytest.approx(math.radians(100.0))


@pytest.mark.parametrize(("workers", "in_main"), [(1, True), (2, False)])
def test_renderer_processes_give_the_same_pixels(make_sim, workers, in_main):
    world = room(people=(person(shirt="blue", at=(4.0, 2.4)),))
    inline = make_sim(world, camera_config())
    other = make_sim(
        world, camera_config(async_render=True, render_workers=workers, render_in_main=in_main)
    )
    for _ in range(2):
        for sim in (inline, other):
            sim.robot.set_velocity(0.5, 0.2)
            sim.advance(2.0)  # far enough for the mirrors to re-order their walls
        a, b = inline.robot.camera(), other.robot.camera()
        assert a.stamp == b.stamp == pytest.approx(2.0 - inline.config.camera_latency)
        assert np.array_equal(a.rgb, b.rgb)
        assert int(np.count_nonzero(a.rgb != a.rgb[0, 0])) > 1000  # not a blank frame
        for sim in (inline, other):
            sim.reset(seed=3)  # the renderer processes rebuild their mirrors


def test_draw_order_does_not_change_the_pixels(make_sim):
    from bnet.robots.render import RenderRequest, SceneMirror, snapshot
    from bnet.robots.sensors import camera_matrices

    world = office_world()
    sim = make_sim(world)
    sim.advance(0.1)
    eye, forward, up = sim.camera_pose()
    k = sim.robot.camera_intrinsics()
    view, projection = camera_matrices(sim.client, eye, forward, up, k, far=30.0)
    poses, wheels = snapshot(sim.client, sim.bodies)
    request = RenderRequest(k, eye, forward, up, view, projection, 30.0, poses, wheels)
    near_first = SceneMirror(world, sim.config.drive)
    elsewhere = SceneMirror(world, sim.config.drive, resort_distance=math.inf)
    try:
        far_eye = np.array([17.0, 9.0, eye[2]])
        elsewhere.render(dataclasses.replace(request, eye=far_eye))  # sorted for another spot
        a, b = near_first.render(request)[0], elsewhere.render(request)[0]  # ...and kept
        assert near_first.draw_order != elsewhere.draw_order
        assert np.array_equal(a, b)
    finally:
        near_first.close()
        elsewhere.close()


@pytest.mark.parametrize("lighting", ["default", "dim", "bright", "warm_side"])
def test_painted_floor_matches_a_rasterised_one(make_sim, lighting):
    import pybullet
    from pybullet_utils.bullet_client import BulletClient

    from bnet.robots.render import (
        RenderRequest,
        apply_poses,
        build_bodies,
        painter_for,
        render_rgb,
        snapshot,
    )
    from bnet.robots.sensors import camera_matrices

    world = office_world()
    sim = make_sim(world)
    sim.robot.point_camera(0.4, -0.2)
    sim.advance(1.0)
    eye, forward, up = sim.camera_pose()
    k = sim.robot.camera_intrinsics()
    view, projection = camera_matrices(sim.client, eye, forward, up, k, far=30.0)
    poses, wheels = snapshot(sim.client, sim.bodies)
    request = RenderRequest(
        k, eye, forward, up, view, projection, 30.0, poses, wheels, LIGHTING_PRESETS[lighting]
    )
    frames = []
    for floor_visual in (False, True):
        client = BulletClient(connection_mode=pybullet.DIRECT)
        try:
            bodies = build_bodies(client, world, sim.config.drive, floor_visual=floor_visual)
            apply_poses(client, bodies, request)
            frames.append(render_rgb(client, request, painter_for(bodies.scene)))
        finally:
            client.disconnect()
    painted, rasterised = frames
    floor = np.all(rasterised == painted[-1, 160], axis=2)
    assert floor.mean() > 0.2  # a good part of the view is floor
    differ = np.any(painted != rasterised, axis=2)
    assert differ.mean() < 0.005, differ.mean()  # edge pixels at most


def test_ground_truth_box_frames_the_person_and_only_the_person(make_sim):
    sim = make_sim(room(people=(person(shirt="red", at=(4.5, 2.0)),)), camera_config())
    sim.advance(0.2)
    box = sim.truth.image_box("Alice")
    assert box is not None
    x0, y0, x1, y1 = box
    red = np.all(np.abs(sim.robot.camera().rgb.astype(int) - [208, 28, 28]) < 60, axis=2)
    rows, cols = np.nonzero(red)
    assert rows.size > 50
    # Every shirt pixel lies in the box, and the box is not much wider than the figure.
    assert x0 <= cols.min() and cols.max() < x1 and y0 <= rows.min() and rows.max() < y1
    assert (x1 - x0) < 3 * (cols.max() - cols.min() + 1)
    assert sim.truth.distance_to("Alice") == pytest.approx(
        math.dist((4.5, 2.0), (1.0, 2.0)), abs=0.3
    )


def test_a_person_facing_the_camera_looks_the_same_from_any_heading(make_sim):
    """The light turns with the camera: the posture models are trained looking one way and
    must recognise people seen from every other."""
    frames = []
    for heading in (0.0, math.pi / 2, math.pi):
        c, s = math.cos(heading), math.sin(heading)
        start = Pose2D(3.0 - 1.5 * c, 2.0 - 1.5 * s, heading)
        alice = person(at=(3.0 + 1.5 * c, 2.0 + 1.5 * s), yaw=heading + math.pi)
        world = WorldSpec(
            name="open", bounds=(-2.0, -2.0, 8.0, 6.0), robot_start=start, people=(alice,)
        )
        sim = make_sim(world, quiet_config(camera_enabled=True))
        sim.advance(0.3)
        box = sim.truth.image_box("Alice")
        assert box is not None
        x0, y0, x1, y1 = box
        figure = sim.robot.camera().rgb[y0:y1, x0:x1].reshape(-1, 3)
        colors, counts = np.unique(figure, axis=0, return_counts=True)
        frames.append({tuple(c) for c in colors[counts > 40].tolist()})  # the big regions
    assert frames[0] == frames[1] == frames[2]
