"""Ground truth, kept apart from anything the robot's decision path can reach.

`GroundTruth` answers evaluation questions (where is the robot really, what is each person
doing, is a person in the camera's view) and records them with the scenario's progress as
JSON Lines beside the robot's own trace.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import IO, TYPE_CHECKING, Protocol

import numpy as np

from .people import Person, PersonTruth
from .specs import Pose2D

if TYPE_CHECKING:
    from pybullet_utils.bullet_client import BulletClient

    from .readings import CameraIntrinsics
    from .render import Bodies

    # The camera's eye, forward and up vectors (world frame) and its intrinsics.
    CameraView = tuple[np.ndarray, np.ndarray, np.ndarray, CameraIntrinsics]


class SimulatedRobot(Protocol):
    def camera_intrinsics(self) -> CameraIntrinsics: ...


class Simulated(Protocol):
    """What ground truth reads of a `Simulation` (its public surfaces), named here so that
    this module need not import simulation.py, which imports it."""

    client: BulletClient

    @property
    def robot(self) -> SimulatedRobot: ...

    @property
    def bodies(self) -> Bodies: ...

    @property
    def gripper_object(self) -> str | None: ...

    def object_holder(self, name: str) -> str | None: ...

    def camera_pose(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


class GroundTruth:
    """Evaluation-only view of a `Simulation`.  Never hand this to the runtime.

    Its records go to the file at `path`, line by line; without a file they are kept in
    `records` (for tests and scripts).  Never both: a soak's hours of truth ticks held in
    memory grew the process by about 60 MB an hour."""

    def __init__(self, sim: Simulated, path: str | Path | None = None) -> None:
        self._sim = sim
        self.records: list[dict[str, object]] = []
        self._file: IO[str] | None = None
        if path is not None:
            self._file = Path(path).open("w", encoding="utf-8")  # noqa: SIM115 (closed in close)

    # ------------------------------------------------------------------ queries

    def robot_pose(self) -> Pose2D:
        return self._sim.bodies.robot.true_pose()

    def people(self) -> list[PersonTruth]:
        return [person.truth() for person in self._sim.bodies.people.values()]

    def person(self, name: str) -> PersonTruth:
        return self._sim.bodies.people[name].truth()

    def object_position(self, name: str) -> tuple[float, float, float]:
        body = self._sim.bodies.scene.objects[name]
        position, _ = self._sim.client.getBasePositionAndOrientation(body)
        return (position[0], position[1], position[2])

    def object_holder(self, name: str) -> str | None:
        """ "robot", a person's name, or None for an object lying free."""
        return self._sim.object_holder(name)

    def in_camera_view(self, name: str) -> bool:
        """True when part of the person projects into the current camera image unoccluded."""
        return self._visible(self._sim.bodies.people[name])

    def image_box(self, name: str) -> tuple[int, int, int, int] | None:
        """The person's box (x0, y0, x1, y1; x1, y1 exclusive) in the current camera image,
        from the corners of every body part, clipped to the image; None when out of view."""
        person = self._sim.bodies.people[name]
        camera = self._camera()
        if not self._visible(person, camera):
            return None
        sim = self._sim
        eye, forward, up, intrinsics = camera
        right = np.cross(forward, up)
        corners = []
        for body in person.bodies():
            low, high = sim.client.getAABB(body)
            corners += [(x, y, z) for x in (low[0], high[0]) for y in (low[1], high[1])
                        for z in (low[2], high[2])]  # fmt: skip
        rel = np.asarray(corners) - eye
        depth = np.maximum(rel @ forward, 1e-6)
        u = intrinsics.cx + intrinsics.fx * (rel @ right) / depth
        v = intrinsics.cy - intrinsics.fy * (rel @ up) / depth
        x0 = max(0, int(np.floor(u.min())))
        y0 = max(0, int(np.floor(v.min())))
        x1 = min(intrinsics.width, int(np.ceil(u.max())) + 1)
        y1 = min(intrinsics.height, int(np.ceil(v.max())) + 1)
        if x1 <= x0 or y1 <= y0:
            return None
        return (x0, y0, x1, y1)

    def distance_to(self, name: str) -> float:
        """True floor distance from the robot to the person (m)."""
        pose = self.robot_pose()
        person = self._sim.bodies.people[name]
        return float(np.hypot(person.x - pose.x, person.y - pose.y))

    def _camera(self) -> CameraView:
        eye, forward, up = self._sim.camera_pose()
        return eye, forward, up, self._sim.robot.camera_intrinsics()

    def _visible(self, person: Person, camera: CameraView | None = None) -> bool:
        """Whether part of `person` projects into the image unoccluded; `camera` (pose and
        intrinsics) when the caller has it already, for several people at one instant."""
        if not person.present:
            return False
        sim = self._sim
        eye, forward, up, intrinsics = camera if camera is not None else self._camera()
        right = np.cross(forward, up)
        points = np.asarray(person.key_points())
        rel = points - eye
        depth = rel @ forward
        u = intrinsics.cx + intrinsics.fx * (rel @ right) / np.maximum(depth, 1e-6)
        v = intrinsics.cy - intrinsics.fy * (rel @ up) / np.maximum(depth, 1e-6)
        inside = (
            (depth > 0.05)
            & (u >= 0)
            & (u <= intrinsics.width - 1)
            & (v >= 0)
            & (v <= intrinsics.height - 1)
        )
        if not inside.any():
            return False
        candidates = points[inside]
        hits = sim.client.rayTestBatch([eye.tolist()] * len(candidates), candidates.tolist())
        own = set(person.bodies())
        return any(hit[0] in own or hit[0] < 0 for hit in hits)

    # ------------------------------------------------------------------ recording

    def record(self, entry: dict[str, object]) -> None:
        if self._file is not None:
            self._file.write(json.dumps(entry, sort_keys=True) + "\n")
        else:
            self.records.append(entry)

    def snapshot(self, now: float) -> None:
        pose = self.robot_pose()
        camera = self._camera()
        people = []
        for person in self._sim.bodies.people.values():
            truth = person.truth()
            people.append(
                {
                    "name": truth.name,
                    "known": truth.known,
                    "present": truth.present,
                    "x": round(truth.x, 4),
                    "y": round(truth.y, 4),
                    "yaw": round(truth.yaw, 4),
                    "posture": truth.posture.value,
                    "activity": truth.activity,
                    "holding": truth.holding,
                    "in_view": self._visible(person, camera),
                }
            )
        self.record(
            {
                "t": round(now, 6),
                "kind": "truth",
                "robot": {"x": round(pose.x, 4), "y": round(pose.y, 4), "yaw": round(pose.yaw, 4)},
                "holding": self._sim.gripper_object,
                "people": people,
            }
        )

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
