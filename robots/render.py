"""Rendering camera frames with pybullet's TinyRenderer, in-process or in child processes.

Frames are rendered from a `SceneMirror`: a render-only copy of the world in its own DIRECT
client, built from the same spec by the same code, to which the simulation sends the pose of
everything that moves and the camera.  `InlineRenderer` keeps one mirror in-process;
`ProcessRenderer` keeps one per child process and deals each frame out in horizontal bands,
so rendering overlaps physics.  Both return identical pixels for identical requests.

What the mirror does for speed, measured (TinyRenderer shades ~120 ns per covered pixel, so
cost follows covered pixels and overdraw, not triangles): no shadows, no segmentation mask;
the floor is painted analytically (`FloorPainter`); static bodies are re-created in near-to-far
order whenever the camera has moved, so hidden walls fail the depth test before shading.

RGBA comes back from pybullet; it is converted to RGB once, here.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import math
import multiprocessing as mp
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from typing import Protocol

import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient

from bnet.common.quiet import descriptors_silenced, restore_stderr, send_stderr

from .lighting import DEFAULT_LIGHT, Lighting
from .people import Person
from .pioneer import Pioneer3DX
from .readings import CameraIntrinsics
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


def build_bodies(
    client: BulletClient, spec: WorldSpec, limits: DriveLimits, *, floor_visual: bool = False
) -> Bodies:
    """Build scene, robot and people; the renderer mirror calls this too."""
    scene = build_scene(client, spec, floor_visual=floor_visual)
    robot = Pioneer3DX(client, spec.robot_start, limits)
    people = {person.name: Person(client, person) for person in spec.people}
    return Bodies(scene, robot, people)


@dataclass(frozen=True)
class RenderRequest:
    """Everything a renderer needs for one frame: camera and the pose of all that moves."""

    intrinsics: CameraIntrinsics
    eye: np.ndarray
    forward: np.ndarray
    up: np.ndarray
    view: list[float]
    projection: list[float]
    far: float
    poses: np.ndarray  # N x 7: position, quaternion of `Bodies.movable()`
    wheels: tuple[float, float]
    # Carried by every frame, so a change reaches the renderer processes in order with the
    # frames (no separate message to race them) and in-process and async frames agree.
    lighting: Lighting = field(default_factory=Lighting)

    @property
    def width(self) -> int:
        return self.intrinsics.width

    @property
    def height(self) -> int:
        return self.intrinsics.height


@functools.lru_cache(maxsize=32)
def floor_shade(rgb: tuple[float, float, float], lighting: Lighting) -> tuple[int, int, int]:
    """The color TinyRenderer gives an upward-facing surface of `rgb` under `lighting`: the
    light turns with the camera (`light_direction`), so its elevation over the floor never
    changes, and it has no visible specular term on a plane, so one sample fits the whole
    floor from any viewpoint."""
    client = BulletClient(connection_mode=pybullet.DIRECT)
    try:
        shape = client.createVisualShape(
            client.GEOM_BOX, halfExtents=(5.0, 5.0, 0.025), rgbaColor=(*rgb, 1.0)
        )
        client.createMultiBody(0.0, -1, shape, basePosition=(0.0, 0.0, -0.025))
        view = client.computeViewMatrix((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0))
        projection = client.computeProjectionMatrixFOV(40.0, 1.0, 0.05, 30.0)
        _, _, pixels, _, _ = client.getCameraImage(
            16,
            16,
            view,
            projection,
            renderer=pybullet.ER_TINY_RENDERER,
            shadow=0,
            flags=pybullet.ER_NO_SEGMENTATION_MASK,
            **light_options(lighting, np.array([1.0, 0.0, 0.0])),
        )
        r, g, b = np.asarray(pixels, dtype=np.uint8).reshape(16, 16, 4)[12, 8, :3]
        return int(r), int(g), int(b)
    finally:
        client.disconnect()


class FloorPainter:
    """Paints the floor where TinyRenderer drew nothing and the pixel's ray meets the floor
    rectangle: the floor is one flat, evenly lit color, so this is what rasterising it would
    give, at a fraction of the cost (the renderer shades ~120 ns per covered pixel)."""

    def __init__(
        self, rect: tuple[float, float, float, float], rgb: tuple[float, float, float]
    ) -> None:
        self.rect = rect
        self.rgb = rgb
        self._grid: tuple[CameraIntrinsics, np.ndarray, np.ndarray] | None = None

    def color(self, lighting: Lighting) -> np.ndarray:
        return np.array(floor_shade(self.rgb, lighting), dtype=np.uint8)

    def _rays(self, k: CameraIntrinsics) -> tuple[np.ndarray, np.ndarray]:
        """Per pixel (flattened), the ray's right and up components for a unit forward."""
        if self._grid is None or self._grid[0] != k:
            u = (np.arange(k.width) - k.cx) / k.fx
            v = -(np.arange(k.height) - k.cy) / k.fy
            right_u, up_v = np.meshgrid(u, v)
            self._grid = (k, right_u.ravel(), up_v.ravel())
        return self._grid[1], self._grid[2]

    def paint(self, rgb: np.ndarray, depth: np.ndarray, request: RenderRequest) -> None:
        empty = np.flatnonzero(depth.ravel() >= 1.0)
        if empty.size == 0:
            return
        right_u, up_v = self._rays(request.intrinsics)
        ru, uv = right_u[empty], up_v[empty]
        forward, up = request.forward, request.up
        right = np.cross(forward, up)
        dz = right[2] * ru + up[2] * uv + forward[2]
        down = dz < -1e-9
        if not down.any():
            return
        empty, ru, uv, dz = empty[down], ru[down], uv[down], dz[down]
        eye = request.eye
        t = -eye[2] / dz  # depth along the optical axis where the ray meets z = 0
        x = eye[0] + t * (right[0] * ru + up[0] * uv + forward[0])
        y = eye[1] + t * (right[1] * ru + up[1] * uv + forward[1])
        xmin, ymin, xmax, ymax = self.rect
        hit = (t < request.far) & (x >= xmin) & (x <= xmax) & (y >= ymin) & (y <= ymax)
        rgb.reshape(-1, 3)[empty[hit]] = self.color(request.lighting)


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


def light_direction(
    forward: np.ndarray, direction: tuple[float, float, float] = DEFAULT_LIGHT
) -> tuple[float, float, float]:
    """The light turned with the camera's heading: `direction` when the camera looks along
    +x.  With the world's fixed light, a person's shirt had other colors seen from the west
    than from the east, and models trained looking one way found nobody looking the other;
    turned with the camera, a surface's shade depends only on how it faces the camera.  The
    floor (normal up) keeps one shade, so `floor_shade` holds for every heading."""
    yaw = math.atan2(float(forward[1]), float(forward[0]))
    c, s = math.cos(yaw), math.sin(yaw)
    x, y, z = direction
    return (c * x - s * y, s * x + c * y, z)


def light_options(lighting: Lighting, forward: np.ndarray) -> dict[str, object]:
    """`getCameraImage`'s light arguments for `lighting` and a camera looking along
    `forward`.  All are always passed: TinyRenderer's built-in values give the same pixels
    as passing them (measured), and one code path keeps the default byte for byte."""
    ambient, diffuse, specular = lighting.coefficients()
    return {
        "lightDirection": light_direction(forward, lighting.direction),
        "lightColor": lighting.color,
        "lightAmbientCoeff": ambient,
        "lightDiffuseCoeff": diffuse,
        "lightSpecularCoeff": specular,
    }


def render_rgb(
    client: BulletClient, request: RenderRequest, floor: FloorPainter | None = None
) -> np.ndarray:
    """TinyRenderer, no shadows, no segmentation mask, lit by `request.lighting` turned with
    the camera (see `light_direction`), the floor painted by `floor`; returns H x W x 3
    uint8."""
    _, _, pixels, depth, _ = client.getCameraImage(
        request.width,
        request.height,
        request.view,
        request.projection,
        renderer=pybullet.ER_TINY_RENDERER,
        shadow=0,
        flags=pybullet.ER_NO_SEGMENTATION_MASK,
        **light_options(request.lighting, request.forward),
    )
    rgba = np.asarray(pixels, dtype=np.uint8).reshape(request.height, request.width, 4)
    rgb = np.ascontiguousarray(rgba[:, :, :3])
    if floor is not None:
        floor.paint(rgb, np.asarray(depth).reshape(request.height, request.width), request)
    return rgb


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
    def pids(self) -> tuple[int, ...]: ...


def painter_for(scene: Scene) -> FloorPainter:
    return FloorPainter(scene.floor_rect, scene.floor_rgb)


RESORT_DISTANCE = 0.5  # m the camera moves before static bodies are re-ordered


class SceneMirror:
    """A render-only copy of the world in its own DIRECT client.

    Its static bodies are drawn nearest-first from the eye, re-sorted once the eye has moved
    `resort_distance` (m) since the last sort (the order changes no pixel, only speed)."""

    def __init__(
        self, spec: WorldSpec, limits: DriveLimits, *, resort_distance: float = RESORT_DISTANCE
    ) -> None:
        self.client = BulletClient(connection_mode=pybullet.DIRECT)
        self.resort_distance = resort_distance
        self.build(spec, limits)

    @property
    def draw_order(self) -> tuple[int, ...]:
        """The static bodies' order of creation, as indices into the scene's visuals."""
        return tuple(self._order)

    def build(self, spec: WorldSpec, limits: DriveLimits) -> None:
        client = self.client
        client.resetSimulation()
        self.bodies = build_bodies(client, spec, limits)
        self.floor = painter_for(self.bodies.scene)
        visuals = self.bodies.scene.static_visuals
        self._static = list(visuals.values())
        self._static_ids = list(visuals)
        self._shapes: list[int] | None = None
        self._order = list(range(len(self._static)))
        self._sorted_at: np.ndarray | None = None
        low = np.array([v.xy_min for v in self._static]).reshape(-1, 2)
        high = np.array([v.xy_max for v in self._static]).reshape(-1, 2)
        self._low, self._high = low, high

    def _resort(self, eye: np.ndarray) -> None:
        """Re-create the static bodies nearest-first (by floor-plane distance from the eye)
        once the eye has moved `resort_distance` since the last sort."""
        if not self._static:
            return
        xy = eye[:2]
        if self._sorted_at is not None and np.hypot(*(xy - self._sorted_at)) < self.resort_distance:
            return
        self._sorted_at = xy.copy()
        gap = np.maximum(np.maximum(self._low - xy, xy - self._high), 0.0)
        distance = np.hypot(gap[:, 0], gap[:, 1])
        order = sorted(range(len(self._static)), key=lambda i: (float(distance[i]), i))
        if order == self._order and self._shapes is not None:
            return
        client = self.client
        if self._shapes is None:
            self._shapes = [client.createVisualShape(**v.shape) for v in self._static]
        for body in self._static_ids:
            client.removeBody(body)
        self._static_ids = [
            client.createMultiBody(
                0.0,
                -1,
                self._shapes[i],
                basePosition=self._static[i].position,
                baseOrientation=self._static[i].orientation,
            )
            for i in order
        ]
        self._order = order

    def render(
        self, request: RenderRequest, bands: list[tuple[int, int]] | None = None
    ) -> list[np.ndarray]:
        """The frame (or the given row bands of it) for `request`."""
        apply_poses(self.client, self.bodies, request)
        self._resort(request.eye)
        if bands is None:
            return [render_rgb(self.client, request, self.floor)]
        return [
            render_rgb(self.client, band_request(self.client, request, rows), self.floor)
            for rows in bands
        ]

    def close(self) -> None:
        with contextlib.suppress(pybullet.error):
            self.client.disconnect()


class InlineRenderer:
    """Renders in-process, from its own mirror, at submit time."""

    def __init__(self, spec: WorldSpec, limits: DriveLimits) -> None:
        self.mirror = SceneMirror(spec, limits)
        self._frames: list[np.ndarray] = []

    def submit(self, request: RenderRequest) -> None:
        self._frames.append(self.mirror.render(request)[0])

    def collect(self) -> np.ndarray:
        return self._frames.pop(0)

    def rebuild(self, spec: WorldSpec, limits: DriveLimits) -> None:
        self.mirror.build(spec, limits)
        self._frames.clear()

    def pids(self) -> tuple[int, ...]:
        """None: it renders in this process."""
        return ()

    def close(self) -> None:
        self._frames.clear()
        self.mirror.close()


def band_rows(height: int, bands: int) -> list[tuple[int, int]]:
    """Row ranges [start, stop) of `bands` horizontal bands covering an image."""
    edges = [round(height * i / bands) for i in range(bands + 1)]
    return [(edges[i], edges[i + 1]) for i in range(bands) if edges[i + 1] > edges[i]]


def band_request(
    client: BulletClient, request: RenderRequest, rows: tuple[int, int], near: float = 0.05
) -> RenderRequest:
    """The request for rows [start, stop) alone: an off-axis frustum that is an exact slice
    of the full one, so the bands stack up to the very pixels of a full-frame render."""
    k = request.intrinsics
    start, stop = rows
    top = near * (k.cy + 0.5) / k.fy
    right = near * (k.cx + 0.5) / k.fx
    band_top = top - near * start / k.fy
    band_bottom = top - near * stop / k.fy
    projection = client.computeProjectionMatrix(
        -right, right, band_bottom, band_top, near, request.far
    )
    intrinsics = CameraIntrinsics(k.width, stop - start, k.fx, k.fy, k.cx, k.cy - start)
    return dataclasses.replace(request, intrinsics=intrinsics, projection=list(projection))


def _worker(conn: Connection) -> None:
    restore_stderr(conn)  # pybullet is imported by now: its build time went to /dev/null
    mirror: SceneMirror | None = None
    while True:
        message = conn.recv()
        kind = message[0]
        if kind == "build":
            if mirror is None:
                mirror = SceneMirror(message[1], message[2])
            else:
                mirror.build(message[1], message[2])
            conn.send("built")
        elif kind == "render":
            assert mirror is not None
            for band in mirror.render(message[1], message[2]):
                conn.send_bytes(band.tobytes())
        else:
            if mirror is not None:
                mirror.close()
            conn.close()
            return


class ProcessRenderer:
    """Renders in `workers` child processes, each mirroring the world in its own DIRECT
    client, and with `share_main` also in this process, from a mirror of its own.  A frame
    is cut into 2 bands per participant, dealt out in turn (the top of a view holds walls,
    the bottom mostly floor, so interleaving balances the work).  This process renders its
    share at `submit`, after sending the others theirs; `collect` blocks until every band is
    back."""

    def __init__(
        self, spec: WorldSpec, limits: DriveLimits, workers: int = 2, *, share_main: bool = False
    ) -> None:
        context = mp.get_context("spawn")
        self._conns: list[Connection] = []
        self._processes = []
        # Started with standard output and error on /dev/null: pybullet prints its build time
        # and "argv[0]=" as a child starts, into the middle of the user's output.  Each child
        # then gets this process's standard error back for its own tracebacks (`_worker`).
        with descriptors_silenced(1, 2):
            for index in range(max(1, workers)):
                conn, child = context.Pipe()
                process = context.Process(
                    target=_worker, args=(child,), daemon=True, name=f"bnet-renderer-{index}"
                )
                process.start()
                child.close()
                self._conns.append(conn)
                self._processes.append(process)
        for conn, process in zip(self._conns, self._processes, strict=True):
            assert process.pid is not None  # started above
            send_stderr(conn, process.pid)
        self._mirror = SceneMirror(spec, limits) if share_main else None
        self._pending: list[tuple[int, int, list[list[tuple[int, int]]], list[np.ndarray]]] = []
        self.rebuild(spec, limits)

    def rebuild(self, spec: WorldSpec, limits: DriveLimits) -> None:
        while self._pending:
            self.collect()
        for conn in self._conns:
            conn.send(("build", spec, limits))
        if self._mirror is not None:
            self._mirror.build(spec, limits)
        for conn in self._conns:
            if conn.recv() != "built":
                raise RuntimeError("a renderer process failed to build the world")

    def submit(self, request: RenderRequest) -> None:
        shares = self._shares(request.height)
        # Every worker sees every frame (a mirror's draw order depends on the camera's path),
        # even one with no band to render this time.
        for conn, share in zip(self._conns, shares, strict=False):
            conn.send(("render", request, share))
        own = [] if self._mirror is None else self._mirror.render(request, shares[-1])
        self._pending.append((request.height, request.width, shares, own))

    def _shares(self, height: int) -> list[list[tuple[int, int]]]:
        """Bands per worker, then this process's share last.  This process also steps the
        physics, so it takes one band in three and the workers split the rest."""
        workers = len(self._conns)
        if self._mirror is None:
            bands = band_rows(height, 2 * workers if workers > 1 else 1)
            return [bands[i::workers] for i in range(workers)]
        bands = band_rows(height, 3 * (workers + 1))
        mine = bands[1::3]
        rest = [band for index, band in enumerate(bands) if index % 3 != 1]
        return [rest[i::workers] for i in range(workers)] + [mine]

    def collect(self) -> np.ndarray:
        height, width, shares, own = self._pending.pop(0)
        frame = np.empty((height, width, 3), dtype=np.uint8)
        for conn, share in zip(self._conns, shares, strict=False):
            for start, stop in share:
                data = conn.recv_bytes()
                frame[start:stop] = np.frombuffer(data, dtype=np.uint8).reshape(
                    stop - start, width, 3
                )
        if self._mirror is not None:
            for (start, stop), band in zip(shares[-1], own, strict=True):
                frame[start:stop] = band
        return frame

    def pids(self) -> tuple[int, ...]:
        """The worker processes' ids."""
        return tuple(p.pid for p in self._processes if p.pid is not None)

    def close(self) -> None:
        try:
            while self._pending:
                self.collect()
        except (BrokenPipeError, EOFError, OSError):
            self._pending.clear()
        for conn, process in zip(self._conns, self._processes, strict=True):
            if process.is_alive():
                with contextlib.suppress(BrokenPipeError, OSError):
                    conn.send(("stop",))
                process.join(timeout=5)
                if process.is_alive():
                    process.terminate()
            conn.close()
        if self._mirror is not None:
            self._mirror.close()
