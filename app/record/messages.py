"""Message bodies of the recorded channels, as plain JSON-ready dicts (pure functions).

Frames: `world` is the map frame, `base_link` the robot's body (x ahead, y to the left, z up).
"""

from __future__ import annotations

import base64
import math
from collections.abc import Sequence
from typing import Any

import cv2
import numpy as np

from bnet.perception.detector import Detection
from bnet.robots.people import PersonTruth
from bnet.robots.readings import CameraFrame, LaserScan, SonarReadings
from bnet.robots.specs import WorldSpec

Message = dict[str, Any]
# The primitive lists of a foxglove.SceneEntity that bnet leaves empty.
_UNUSED_PRIMITIVES = ("arrows", "spheres", "lines", "triangles", "models")

WORLD_FRAME = "world"
BODY_FRAME = "base_link"
CAMERA_FRAME = "camera"
JPEG_QUALITY = 80
# Millimetres are finer than the laser's noise: rounding keeps the file small and its text
# the same on every platform.
RANGE_DECIMALS = 3
PERSON_HEIGHT = 1.75
PERSON_DIAMETER = 0.5


def stamp(seconds: float) -> Message:
    nanoseconds = nanos(seconds)
    return {"sec": nanoseconds // 1_000_000_000, "nsec": nanoseconds % 1_000_000_000}


def nanos(seconds: float) -> int:
    return max(0, round(seconds * 1e9))


def yaw_quaternion(yaw: float) -> Message:
    return {"x": 0.0, "y": 0.0, "z": round(math.sin(yaw / 2), 6), "w": round(math.cos(yaw / 2), 6)}


def _vector(x: float, y: float, z: float = 0.0) -> Message:
    return {"x": round(x, 4), "y": round(y, 4), "z": round(z, 4)}


def _pose(x: float, y: float, yaw: float, z: float = 0.0) -> Message:
    return {"position": _vector(x, y, z), "orientation": yaw_quaternion(yaw)}


def _color(r: float, g: float, b: float, a: float = 1.0) -> Message:
    return {"r": r, "g": g, "b": b, "a": a}


def compressed_image(frame: CameraFrame) -> Message:
    """The frame as JPEG (OpenCV), base64 as Foxglove's JSON encoding of `bytes` wants."""
    ok, jpeg = cv2.imencode(
        ".jpg",
        cv2.cvtColor(np.ascontiguousarray(frame.rgb), cv2.COLOR_RGB2BGR),
        [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY],
    )
    assert ok, "OpenCV cannot encode JPEG"
    return {
        "timestamp": stamp(frame.stamp),
        "frame_id": CAMERA_FRAME,
        "format": "jpeg",
        "data": base64.b64encode(jpeg.tobytes()).decode("ascii"),
    }


_BOX_COLOR = _color(1.0, 0.85, 0.1)
_PARTIAL_COLOR = _color(0.6, 0.6, 0.6)


def image_annotations(frame: CameraFrame, detections: Sequence[Detection]) -> Message:
    """Each detection's box (a closed polygon) and a label "user posture score" above it."""
    time = stamp(frame.stamp)
    height, width = frame.rgb.shape[:2]
    boxes, labels = [], []
    for detection in detections:
        x0, y0, x1, y1 = (float(v) for v in detection.box)
        x0, x1 = max(0.0, x0), min(float(width - 1), x1 - 1)
        y0, y1 = max(0.0, y0), min(float(height - 1), y1 - 1)
        boxes.append(
            {
                "timestamp": time,
                "type": 2,
                "points": [
                    {"x": x0, "y": y0},
                    {"x": x1, "y": y0},
                    {"x": x1, "y": y1},
                    {"x": x0, "y": y1},
                ],
                "outline_color": _BOX_COLOR,
                "outline_colors": [],
                "fill_color": _color(0.0, 0.0, 0.0, 0.0),
                "thickness": 2.0,
            }
        )
        labels.append(
            {
                "timestamp": time,
                "position": {"x": x0, "y": max(0.0, y0 - 2.0)},
                "text": f"{detection.user} {detection.posture} {float(detection.score):.2f}",
                "font_size": 11.0,
                "text_color": _color(0.0, 0.0, 0.0),
                "background_color": _BOX_COLOR,
            }
        )
    return {"circles": [], "points": boxes, "labels": labels}


def laser_scan(scan: LaserScan) -> Message:
    angles = np.asarray(scan.angles)
    return {
        "timestamp": stamp(scan.stamp),
        "frame_id": BODY_FRAME,
        "pose": _pose(0.0, 0.0, 0.0, scan.height),
        "start_angle": round(float(angles[0]), 6),
        "end_angle": round(float(angles[-1]), 6),
        "ranges": np.round(np.asarray(scan.ranges, dtype=float), RANGE_DECIMALS).tolist(),
        "intensities": [],
    }


def sonar(readings: SonarReadings) -> Message:
    def rounded(values: np.ndarray, decimals: int) -> list[float]:
        return np.round(np.asarray(values, dtype=float), decimals).tolist()

    return {
        "timestamp": stamp(readings.stamp),
        "frame_id": BODY_FRAME,
        "max_range": readings.max_range,
        "front_angles": rounded(readings.front_angles, 4),
        "front_ranges": rounded(readings.front, RANGE_DECIMALS),
        "rear_angles": rounded(readings.rear_angles, 4),
        "rear_ranges": rounded(readings.rear, RANGE_DECIMALS),
    }


def pose_in_frame(time: float, frame_id: str, x: float, y: float, yaw: float) -> Message:
    return {"timestamp": stamp(time), "frame_id": frame_id, "pose": _pose(x, y, yaw)}


def body_transform(time: float, x: float, y: float, yaw: float) -> Message:
    return {
        "transforms": [
            {
                "timestamp": stamp(time),
                "parent_frame_id": WORLD_FRAME,
                "child_frame_id": BODY_FRAME,
                "translation": _vector(x, y),
                "rotation": yaw_quaternion(yaw),
            }
        ]
    }


def people_update(time: float, people: Sequence[PersonTruth]) -> Message:
    """One entity per person present, marked as ground truth (the simulator's, never the
    robot's belief): a cylinder where they stand and their name and posture above it."""
    entities = []
    for person in people:
        if not person.present:
            continue
        colour = _color(0.2, 0.5, 0.9, 0.8) if person.known else _color(0.6, 0.6, 0.6, 0.8)
        entities.append(
            {
                "timestamp": stamp(time),
                "frame_id": WORLD_FRAME,
                "id": f"person/{person.name}",
                "lifetime": {"sec": 0, "nsec": 0},
                "frame_locked": False,
                **{name: [] for name in (*_UNUSED_PRIMITIVES, "cubes")},
                "metadata": [
                    {"key": "ground_truth", "value": "true"},
                    {"key": "posture", "value": person.posture.value},
                    {"key": "activity", "value": person.activity},
                ],
                "cylinders": [
                    {
                        "pose": _pose(person.x, person.y, person.yaw, PERSON_HEIGHT / 2),
                        "size": _vector(PERSON_DIAMETER, PERSON_DIAMETER, PERSON_HEIGHT),
                        "bottom_scale": 1.0,
                        "top_scale": 1.0,
                        "color": colour,
                    }
                ],
                "texts": [
                    {
                        "pose": _pose(person.x, person.y, 0.0, PERSON_HEIGHT + 0.3),
                        "billboard": True,
                        "font_size": 14.0,
                        "scale_invariant": True,
                        "color": _color(1.0, 1.0, 1.0),
                        "text": f"{person.name} {person.posture.value} (truth)",
                    }
                ],
            }
        )
    deletions = [{"timestamp": stamp(time), "type": 1, "id": ""}]
    return {"deletions": deletions, "entities": entities}


def world_geometry(world: WorldSpec) -> Message:
    """The static world, floor plan first: what the browser view draws its map from."""
    return {
        "name": world.name,
        "bounds": list(world.bounds),
        "walls": [
            {"start": list(wall.start), "end": list(wall.end), "thickness": wall.thickness}
            for wall in world.walls
        ],
        "boxes": [
            {"center": list(box.center), "size": list(box.size), "yaw": box.yaw, "name": box.name}
            for box in world.boxes
        ],
        "cylinders": [
            {"center": list(c.center), "radius": c.radius, "name": c.name} for c in world.cylinders
        ],
        "targets": [{"name": t.name, "position": list(t.position)} for t in world.targets],
    }


def world_update(world: WorldSpec) -> Message:
    """The static world as scene entities: walls and furniture as cubes, targets as posts."""
    cubes = []
    for wall in world.walls:
        (x0, y0), (x1, y1) = wall.start, wall.end
        length = math.hypot(x1 - x0, y1 - y0)
        cubes.append(
            {
                "pose": _pose(
                    (x0 + x1) / 2, (y0 + y1) / 2, math.atan2(y1 - y0, x1 - x0), wall.height / 2
                ),
                "size": _vector(length, wall.thickness, wall.height),
                "color": _color(0.75, 0.75, 0.72, 0.6),
            }
        )
    for box in world.boxes:
        cubes.append(
            {
                "pose": _pose(box.center[0], box.center[1], box.yaw, box.size[2] / 2),
                "size": _vector(*box.size),
                "color": _color(0.6, 0.45, 0.3, 0.9),
            }
        )
    posts = [
        *((c.center, c.radius, c.height, _color(0.5, 0.5, 0.5, 0.9)) for c in world.cylinders),
        *((t.position, t.radius, t.height, _color(0.1, 0.8, 0.3, 1.0)) for t in world.targets),
    ]
    cylinders = [
        {
            "pose": _pose(x, y, 0.0, height / 2),
            "size": _vector(2 * radius, 2 * radius, height),
            "bottom_scale": 1.0,
            "top_scale": 1.0,
            "color": colour,
        }
        for (x, y), radius, height, colour in posts
    ]
    texts = [
        {
            "pose": _pose(*target.position, 0.0, target.height + 0.2),
            "billboard": True,
            "font_size": 14.0,
            "scale_invariant": True,
            "color": _color(0.1, 0.8, 0.3),
            "text": target.name,
        }
        for target in world.targets
    ]
    entity = {
        "timestamp": stamp(0.0),
        "frame_id": WORLD_FRAME,
        "id": f"world/{world.name}",
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": False,
        "metadata": [],
        **{name: [] for name in _UNUSED_PRIMITIVES},
        "cubes": cubes,
        "cylinders": cylinders,
        "texts": texts,
    }
    return {"deletions": [], "entities": [entity]}
