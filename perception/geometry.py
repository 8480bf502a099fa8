"""Distance and bearing of a person from the camera, assuming feet on a flat floor.

Camera frame: x right, y down, z along the optical axis.  The camera stands `height` metres
above the floor, pitched down by `tilt` radians, with no roll.  The ground frame has its origin
on the floor below the camera, `forward` along the camera's heading and `left` to its left.
Bearing is measured from the heading, positive to the left (counter-clockwise seen from above,
as in ROS REP 103); distance is the horizontal distance along the floor from the point below
the camera to the feet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import PerceptionError


@dataclass(frozen=True)
class GroundCamera:
    """Pinhole camera over a flat floor.

    Attributes:
        width: image width in pixels.
        height_px: image height in pixels.
        focal: focal length in pixels (square pixels).
        height: camera height above the floor in metres.
        tilt: downward pitch of the optical axis in radians (0: horizontal).
        cx: principal point column; the image centre if None.
        cy: principal point row; the image centre if None.
        focal_y: vertical focal length in pixels if pixels are not square (None: `focal`).
    """

    width: int
    height_px: int
    focal: float
    height: float
    tilt: float = 0.0
    cx: float | None = None
    cy: float | None = None
    focal_y: float | None = None

    def __post_init__(self) -> None:
        if self.focal <= 0 or self.height <= 0 or self.width <= 0 or self.height_px <= 0:
            raise PerceptionError("camera focal length, height and image size must be positive")
        if self.focal_y is not None and self.focal_y <= 0:
            raise PerceptionError("camera focal_y must be positive")

    @property
    def fy(self) -> float:
        """Vertical focal length in pixels."""
        return self.focal if self.focal_y is None else self.focal_y

    @classmethod
    def from_fov(
        cls, *, width: int, height_px: int, hfov: float, height: float, tilt: float = 0.0
    ) -> GroundCamera:
        """A camera given its horizontal field of view `hfov` in radians."""
        return cls(width, height_px, (width / 2.0) / math.tan(hfov / 2.0), height, tilt)

    @property
    def principal(self) -> tuple[float, float]:
        """(cx, cy) in pixels."""
        cx = (self.width - 1) / 2.0 if self.cx is None else self.cx
        cy = (self.height_px - 1) / 2.0 if self.cy is None else self.cy
        return cx, cy

    def ground_point(self, u: float, v: float) -> tuple[float, float] | None:
        """Floor point (forward, left) in metres seen at pixel (u, v); None above the horizon."""
        cx, cy = self.principal
        dx, dy = (u - cx) / self.focal, (v - cy) / self.fy
        c, s = math.cos(self.tilt), math.sin(self.tilt)
        forward = c - dy * s
        up = -s - dy * c
        if up >= -1e-9:
            return None
        t = self.height / -up
        return forward * t, -dx * t

    def range_bearing(self, u: float, v: float) -> tuple[float, float] | None:
        """(distance m, bearing rad) of the floor point at pixel (u, v); None above horizon."""
        p = self.ground_point(u, v)
        if p is None:
            return None
        forward, left = p
        return math.hypot(forward, left), math.atan2(left, forward)

    def height_at(self, u: float, v: float, distance: float) -> float | None:
        """Height in metres above the floor of the point seen at pixel (u, v) that lies
        `distance` metres away along the floor; None for a ray that does not go out."""
        cx, cy = self.principal
        dx, dy = (u - cx) / self.focal, (v - cy) / self.fy
        c, s = math.cos(self.tilt), math.sin(self.tilt)
        out = math.hypot(c - dy * s, dx)  # horizontal run of the ray per unit of depth
        if out <= 1e-9:
            return None
        return self.height + (-s - dy * c) * distance / out

    def bearing(self, u: float, v: float | None = None) -> float:
        """Bearing in radians of the ray through column `u` (and row `v`, default centre)."""
        cx, cy = self.principal
        v = cy if v is None else v
        dx, dy = (u - cx) / self.focal, (v - cy) / self.fy
        forward = math.cos(self.tilt) - dy * math.sin(self.tilt)
        return math.atan2(-dx, forward)

    def project(self, forward: float, left: float, up: float = 0.0) -> tuple[float, float]:
        """Pixel (u, v) of the world point (forward, left, up) in metres."""
        c, s = math.cos(self.tilt), math.sin(self.tilt)
        rel_up = up - self.height
        z = forward * c - rel_up * s
        if z <= 1e-9:
            raise PerceptionError("the point is behind the camera")
        y = -(forward * s + rel_up * c)
        x = -left
        cx, cy = self.principal
        return cx + self.focal * x / z, cy + self.fy * y / z
