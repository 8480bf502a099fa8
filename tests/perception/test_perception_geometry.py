"""Range and bearing from the ground plane against a known geometry."""

from __future__ import annotations

import math

import pytest

from bnet.perception.errors import PerceptionError
from bnet.perception.geometry import GroundCamera


def test_level_camera_by_hand():
    cam = GroundCamera(320, 240, focal=300.0, height=1.0)  # principal point (159.5, 119.5)
    # a floor point 3 m ahead is seen 1/3 * 300 = 100 px below the centre row
    assert cam.range_bearing(159.5, 219.5) == pytest.approx((3.0, 0.0))
    # and 1 m to the left at 3 m ahead: 100 px left of centre
    d, b = cam.range_bearing(59.5, 219.5)
    assert d == pytest.approx(math.hypot(3.0, 1.0))
    assert b == pytest.approx(math.atan2(1.0, 3.0))
    assert cam.range_bearing(159.5, 119.5) is None  # the horizon
    assert cam.range_bearing(159.5, 50.0) is None  # above it


def test_tilted_camera_by_hand():
    tilt = math.radians(20)
    cam = GroundCamera(320, 240, focal=300.0, height=1.5, tilt=tilt)
    # the optical axis meets the floor at height / tan(tilt)
    assert cam.range_bearing(159.5, 119.5)[0] == pytest.approx(1.5 / math.tan(tilt))
    # a row 50 px below the centre looks down by tilt + atan(50 / 300)
    want = 1.5 / math.tan(tilt + math.atan(50 / 300))
    assert cam.range_bearing(159.5, 169.5)[0] == pytest.approx(want)


@pytest.mark.parametrize(("forward", "left"), [(2.0, 0.0), (4.0, 1.5), (7.5, -2.0), (3.0, -0.4)])
def test_project_and_back(forward, left):
    cam = GroundCamera.from_fov(
        width=320, height_px=240, hfov=math.radians(60), height=1.1, tilt=math.radians(8)
    )
    u, v = cam.project(forward, left)
    d, b = cam.range_bearing(u, v)
    assert d == pytest.approx(math.hypot(forward, left))
    assert b == pytest.approx(math.atan2(left, forward))
    assert cam.bearing(u, v) == pytest.approx(b)


def test_field_of_view_and_bad_camera():
    cam = GroundCamera.from_fov(width=320, height_px=240, hfov=math.radians(90), height=1.0)
    assert cam.focal == pytest.approx(160.0)
    with pytest.raises(PerceptionError):
        GroundCamera(320, 240, focal=0.0, height=1.0)
    with pytest.raises(PerceptionError, match="behind"):
        cam.project(-1.0, 0.0)


def test_non_square_pixels():
    cam = GroundCamera(320, 240, focal=300.0, focal_y=150.0, height=1.0)
    # rows are half as many pixels per radian: 3 m ahead is 50 px below the centre
    assert cam.range_bearing(159.5, 169.5) == pytest.approx((3.0, 0.0))
    u, v = cam.project(2.0, 0.5)
    assert cam.range_bearing(u, v) == pytest.approx((math.hypot(2.0, 0.5), math.atan2(0.5, 2.0)))


@pytest.mark.parametrize(
    ("forward", "left", "up"), [(3.0, 0.0, 1.7), (4.5, 1.2, 1.3), (6.0, -2.0, 0.2)]
)
def test_height_at_a_known_distance_inverts_the_projection(forward, left, up):
    cam = GroundCamera.from_fov(
        width=320, height_px=240, hfov=math.radians(48), height=0.48, tilt=-math.radians(10)
    )  # looking up, as the robot's camera
    u, v = cam.project(forward, left, up)
    assert cam.height_at(u, v, math.hypot(forward, left)) == pytest.approx(up)
