"""A robot camera frame as perception's floor geometry (the one place the two meet)."""

from __future__ import annotations

from bnet.perception.geometry import GroundCamera
from bnet.robots.readings import CameraFrame


def ground_camera(frame: CameraFrame) -> GroundCamera:
    """The floor geometry of a frame (the simulator's tilt is positive up, the model's down)."""
    intrinsics = frame.intrinsics
    return GroundCamera(
        width=intrinsics.width,
        height_px=intrinsics.height,
        focal=intrinsics.fx,
        height=frame.height,
        tilt=-frame.tilt,
        cx=intrinsics.cx,
        cy=intrinsics.cy,
    )
