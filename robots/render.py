"""Rendering camera frames with pybullet's TinyRenderer, in-process or in a second process.

`InlineRenderer` renders in the simulation's own client.  `ProcessRenderer` keeps a mirror of
the world in a child process (its own DIRECT client, built from the same spec in the same
order), sends it the poses of everything that moves and the camera matrices, and collects the
frame later, so rendering overlaps physics on a second core.  Both return identical pixels for
identical poses: the frame is a function of the world at the exposure time only.

RGBA comes back from pybullet; it is converted to RGB once, here.
"""

from __future__ import annotations

import multiprocessing as mp
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Protocol

import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient

from .people import Person
from .pioneer import Pioneer3DX
from .scene import Scene, build_scene
from .specs import DriveLimits, WorldSpec


@dataclass
class Bodies:
    """Everything `build_bodies` created, in creation order."""

    scene: Scene
    robot: Pioneer3DX
    people: dict[str, Person]

    def movable(self) -> list[int]:
        """Bodies whose pose the renderer mirror must copy, in a fixed order."""
        ids = [self.robot.body, *self.scene.objects.values()]
        for person in self.people.values():
            ids.extend(person.bodies())
        return ids


def build_bodies(client: BulletClient, spec: WorldSpec, limits: DriveLimits) -> Bodies:
    """Build scene, robot and people; the renderer mirror calls this too."""
    scene = build_scene(client, spec)
    robot = Pioneer3DX(client, spec.robot_start, limits)
    people = {person.name: Person(client, person) for person in spec.people}
    return Bodies(scene, robot, people)


@dataclass(frozen=True)
class RenderRequest:
    width: int
    height: int
    view: list[float]
    projection: list[float]
    poses: np.ndarray  # N x 7: position, quaternion of `Bodies.movable()`
    wheels: tuple[float, float]


def snapshot(client: BulletClient, bodies: Bodies) -> tuple[np.ndarray, tuple[float, float]]:
    ids = bodies.movable()
    poses = np.empty((len(ids), 7))
    get = client.getBasePositionAndOrientation
    for row, body in enumerate(ids):
        position, orientation = get(body)
        poses[row, :3] = position
        poses[row, 3:] = orientation
    left, right, _, _ = bodies.robot.wheel_states()
    return poses, (left, right)


def render_rgb(client: BulletClient, request: RenderRequest) -> np.ndarray:
    """TinyRenderer, no shadows, no segmentation mask; returns H x W x 3 uint8."""
    _, _, pixels, _, _ = client.getCameraImage(
        request.width, request.height, request.view, request.projection,
        renderer=pybullet.ER_TINY_RENDERER, shadow=0, flags=pybullet.ER_NO_SEGMENTATION_MASK)
    rgba = np.asarray(pixels, dtype=np.uint8).reshape(request.height, request.width, 4)
    return np.ascontiguousarray(rgba[:, :, :3])


def apply_poses(client: BulletClient, bodies: Bodies, request: RenderRequest) -> None:
    reset = client.resetBasePositionAndOrientation
    for body, row in zip(bodies.movable(), request.poses, strict=True):
        reset(body, row[:3].tolist(), row[3:].tolist())
    for joint, angle in zip(bodies.robot.wheels, request.wheels, strict=True):
        client.resetJointState(bodies.robot.body, joint, angle)


class Renderer(Protocol):
    def submit(self, request: RenderRequest) -> None: ...
    def collect(self) -> np.ndarray: ...
    def rebuild(self, spec: WorldSpec, limits: DriveLimits) -> None: ...
    def close(self) -> None: ...


class InlineRenderer:
    """Renders in the simulation's client at submit time."""

    def __init__(self, client: BulletClient) -> None:
        self.client = client
        self._frames: list[np.ndarray] = []

    def submit(self, request: RenderRequest) -> None:
        self._frames.append(render_rgb(self.client, request))

    def collect(self) -> np.ndarray:
        return self._frames.pop(0)

    def rebuild(self, spec: WorldSpec, limits: DriveLimits) -> None:
        self._frames.clear()

    def close(self) -> None:
        self._frames.clear()


def _worker(conn: Connection) -> None:
    client = BulletClient(connection_mode=pybullet.DIRECT)
    bodies: Bodies | None = None
    while True:
        message = conn.recv()
        kind = message[0]
        if kind == "build":
            client.resetSimulation()
            bodies = build_bodies(client, message[1], message[2])
            conn.send("built")
        elif kind == "render":
            assert bodies is not None
            request: RenderRequest = message[1]
            apply_poses(client, bodies, request)
            conn.send_bytes(render_rgb(client, request).tobytes())
        else:
            conn.close()
            return


class ProcessRenderer:
    """Renders in a child process that mirrors the world; `collect` blocks until done."""

    def __init__(self, spec: WorldSpec, limits: DriveLimits) -> None:
        context = mp.get_context("spawn")
        self._conn, child = context.Pipe()
        self._process = context.Process(target=_worker, args=(child,), daemon=True,
                                        name="bnet-renderer")
        self._process.start()
        child.close()
        self._shapes: list[tuple[int, int]] = []
        self.rebuild(spec, limits)

    def rebuild(self, spec: WorldSpec, limits: DriveLimits) -> None:
        while self._shapes:
            self.collect()
        self._conn.send(("build", spec, limits))
        if self._conn.recv() != "built":
            raise RuntimeError("renderer process failed to build the world")

    def submit(self, request: RenderRequest) -> None:
        self._conn.send(("render", request))
        self._shapes.append((request.height, request.width))

    def collect(self) -> np.ndarray:
        height, width = self._shapes.pop(0)
        data = self._conn.recv_bytes()
        return np.frombuffer(data, dtype=np.uint8).reshape(height, width, 3)

    def close(self) -> None:
        if self._process.is_alive():
            try:
                while self._shapes:
                    self.collect()
                self._conn.send(("stop",))
            except (BrokenPipeError, EOFError, OSError):
                pass
            self._process.join(timeout=5)
            if self._process.is_alive():
                self._process.terminate()
        self._conn.close()
