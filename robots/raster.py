"""A renderer of the world's own primitives, faster than TinyRenderer and drawing its colours.

Every visual shape in this world is a box or a cylinder (walls, furniture, target posts,
carried objects, the people's body parts, the Pioneer's links), so a frame is a few hundred
flat convex faces.  `RasterScene` reads them once from a physics client built by the same
`build_bodies` as the simulation, and keeps their vertex arrays and colours (static ones in
world coordinates).  Per frame it poses the faces of what moves, culls back faces and faces
outside the view in bulk, clips those crossing the near plane, and depth-tests the rest into a
buffer of inverse depths (affine across a planar face in screen space), writing each pixel's
face id: large faces one at a time, nearest first, skipping any wholly behind what is drawn;
small ones (the people's parts) all at once, as fragments.  Colours come last, once per pixel:
TinyRenderer's shader (ambient, diffuse and its specular term, see `lighting.py`) evaluated in
float32 as it does, per face where the normal is constant (boxes), per pixel on cylinders,
whose normals TinyRenderer interpolates from vertex normals pointing away from the shape's
centre.  The floor is a face drawn only where nothing else is, in the colour the TinyRenderer
path paints it (`render.FloorPainter`).

Sampling follows TinyRenderer's, not the intrinsics' pixel centres: column c samples
NDC x = 2c/W - 1, output row r samples NDC y = 2(H-1-r)/H - 1; a pixel is covered when its
sample point lies inside a face or on its edge, as TinyRenderer's barycentric test has it.

What it does not draw: spheres (the Pioneer's caster, under its body and never in its own
camera's view) and the wheels' spin (their cylinders turn about their own axis).  Cylinders
are drawn as the 32-sided prisms TinyRenderer starts from; TinyRenderer draws the convex hull
of a few dozen support points of that prism, a little coarser, so a cylinder's outline can
differ from it by a pixel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient

from .lighting import Lighting
from .render import FloorPainter, RenderRequest, build_bodies, light_direction, painter_for
from .specs import DriveLimits, WorldSpec

CYLINDER_SIDES = 32  # TinyRenderer's tessellation of a cylinder before taking its hull
CLEAR = 255  # TinyRenderer clears its colour buffer to white

_BOX_FACES = (  # corner indices of each face (corners: bit 0 x, bit 1 y, bit 2 z)
    (0, 2, 6, 4),
    (1, 5, 7, 3),
    (0, 4, 5, 1),
    (2, 3, 7, 6),
    (0, 1, 3, 2),
    (4, 6, 7, 5),
)


def quaternion_matrices(quaternions: np.ndarray) -> np.ndarray:
    """Rotation matrices (N x 3 x 3) of quaternions (N x 4, x y z w, unit)."""
    x, y, z, w = quaternions.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )


def _pose_matrix(position: tuple[float, ...], orientation: tuple[float, ...]) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, :3] = quaternion_matrices(np.array([orientation], dtype=float))[0]
    matrix[:3, 3] = position
    return matrix


def box_faces(half: np.ndarray) -> list[np.ndarray]:
    """The six faces (4 x 3 corners each) of a box of half extents `half` about the origin."""
    corners = np.array(
        [[(i & 1) * 2 - 1, (i >> 1 & 1) * 2 - 1, (i >> 2) * 2 - 1] for i in range(8)]
    )
    corners = corners * half
    return [corners[list(face)] for face in _BOX_FACES]


def cylinder_faces(radius: float, length: float) -> list[np.ndarray]:
    """Side quads and the two caps of TinyRenderer's cylinder (axis z, about the origin)."""
    angles = 2 * math.pi * np.arange(CYLINDER_SIDES) / CYLINDER_SIDES
    ring = np.stack([radius * np.sin(angles), radius * np.cos(angles)], axis=1)
    top = np.column_stack([ring, np.full(CYLINDER_SIDES, length / 2)])
    bottom = np.column_stack([ring, np.full(CYLINDER_SIDES, -length / 2)])
    faces = [
        np.array([bottom[i], bottom[i - 1], top[i - 1], top[i]]) for i in range(CYLINDER_SIDES)
    ]
    return [*faces, top, bottom]


@dataclass
class FaceGroup:
    """Faces of one vertex count, in their owner's frame: `owner` -1 is the world (static),
    otherwise a row of `RenderRequest.poses`."""

    vertices: np.ndarray  # F x n x 3
    normals: np.ndarray  # F x 3, outward
    base: np.ndarray  # F x 3 float32: TinyRenderer's uchar(255 * rgb)
    centers: np.ndarray  # F x 3: the shape's centre (smooth faces), in the owner's frame
    smooth: np.ndarray  # F bools: normals interpolated (cylinders), not flat
    owner: np.ndarray  # F ints


def _outward(face: np.ndarray, center: np.ndarray) -> np.ndarray:
    normal = np.cross(face[1] - face[0], face[2] - face[0])
    normal /= np.linalg.norm(normal)
    return normal if normal @ (face.mean(axis=0) - center) > 0 else -normal


def _visual_faces(kind: int, dimensions: tuple[float, ...]) -> tuple[list[np.ndarray], bool]:
    if kind == pybullet.GEOM_BOX:
        return box_faces(np.asarray(dimensions, dtype=float) / 2), False
    if kind == pybullet.GEOM_CYLINDER:
        return cylinder_faces(dimensions[1], dimensions[0]), True
    return [], False


class _FaceCollector:
    def __init__(self) -> None:
        self.rows: dict[
            tuple[int, bool], list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool, int]]
        ] = {}

    def add(
        self, client: BulletClient, body: int, frame: dict[int, np.ndarray], owner: int
    ) -> None:
        """Every box and cylinder visual of `body`; `frame` maps the body's link frames (by
        link index, -1 the base's URDF frame) into the owner's frame."""
        for visual in client.getVisualShapeData(body):
            link, kind, dimensions = visual[1], visual[2], visual[3]
            faces, smooth = _visual_faces(kind, dimensions)
            if not faces:
                continue
            local = frame[link] @ _pose_matrix(visual[5], visual[6])
            rotation, offset = local[:3, :3], local[:3, 3]
            rgb = np.asarray(visual[7][:3], dtype=np.float32)
            base = np.floor(np.float32(255.0) * rgb).astype(np.float32)
            for face in faces:
                normal = _outward(face, np.zeros(3))
                self.rows.setdefault((len(face), owner < 0), []).append(
                    (face @ rotation.T + offset, rotation @ normal, base, offset, smooth, owner)
                )

    def groups(self) -> list[FaceGroup]:
        groups = []
        for rows in self.rows.values():
            vertices, normals, base, centers, smooth, owner = zip(*rows, strict=True)
            groups.append(
                FaceGroup(
                    np.array(vertices),
                    np.array(normals),
                    np.array(base, dtype=np.float32),
                    np.array(centers),
                    np.array(smooth, dtype=bool),
                    np.array(owner, dtype=int),
                )
            )
        return groups


def _link_frames(client: BulletClient, body: int) -> dict[int, np.ndarray]:
    """Per link (-1 the base), its URDF frame in the frame of the body's reported base pose
    (which is the base's inertial frame)."""
    position, orientation = client.getBasePositionAndOrientation(body)
    base_inertial = _pose_matrix(position, orientation)
    inertial_position, inertial_orientation = client.getDynamicsInfo(body, -1)[3:5]
    world_from_base = base_inertial @ np.linalg.inv(
        _pose_matrix(inertial_position, inertial_orientation)
    )
    inverse = np.linalg.inv(base_inertial)
    frames = {-1: inverse @ world_from_base}
    for link in range(client.getNumJoints(body)):
        state = client.getLinkState(body, link, computeForwardKinematics=True)
        frames[link] = inverse @ _pose_matrix(state[4], state[5])
    return frames


@dataclass
class _Camera:
    """The request's view and projection, and the affine maps from column and row to the
    eye-space ray (X, Y, -1) that TinyRenderer samples there."""

    view: np.ndarray
    projection: np.ndarray
    near: float
    far: float
    ax: float
    bx: float
    ay: float
    by: float
    size: tuple[int, int]  # height, width
    columns: np.ndarray  # 0 .. W-1 as float32

    @classmethod
    def of(cls, request: RenderRequest) -> _Camera:
        view = np.asarray(request.view, dtype=float).reshape(4, 4).T
        proj = np.asarray(request.projection, dtype=float).reshape(4, 4).T
        near = proj[2, 3] / (proj[2, 2] - 1.0)
        far = proj[2, 3] / (proj[2, 2] + 1.0)
        w, h = request.width, request.height
        # NDC x = 2c/W - 1 = P00 * x/(-z) - P02, so x/(-z) = (2c/W - 1 + P02) / P00.
        ax, bx = 2.0 / w / proj[0, 0], (proj[0, 2] - 1.0) / proj[0, 0]
        # NDC y = 2(H-1-r)/H - 1 for output row r (TinyRenderer flips its image).
        ay = -2.0 / h / proj[1, 1]
        by = (2.0 * (h - 1) / h - 1.0 + proj[1, 2]) / proj[1, 1]
        columns = np.arange(w, dtype=np.float32)
        return cls(view, proj, near, far, ax, bx, ay, by, (h, w), columns)


def clip_near(polygon: np.ndarray, near: float) -> np.ndarray:
    """The part of a convex eye-space polygon at depth >= `near` (Sutherland-Hodgman)."""
    kept = []
    count = len(polygon)
    for index in range(count):
        a, b = polygon[index], polygon[(index + 1) % count]
        inside_a, inside_b = -a[2] >= near, -b[2] >= near
        if inside_a:
            kept.append(a)
        if inside_a != inside_b:
            t = (-near - a[2]) / (b[2] - a[2])
            kept.append(a + t * (b - a))
    return np.array(kept).reshape(-1, 3)


# Faces whose box covers at most this many pixels are filled in bulk (`_fill_fragments`):
# each one alone would cost more in numpy calls than in pixels.
SMALL_FACE_AREA = 2000
# Flat pixel index, 1 / depth (float32), face id, per covered pixel of such faces.
_Fragments = tuple[np.ndarray, np.ndarray, np.ndarray]


@dataclass
class _Buffers:
    inverse_depth: np.ndarray  # H x W float32, 1 / far where nothing is drawn
    face_id: np.ndarray  # H x W int32: 0 nothing, -1 the floor, else a face's slot + 1


@dataclass
class _Face:
    """One face set up for filling: per row of its box, the span of columns inside it
    [low, high], and 1 / depth = dc * column + row_depth (float32)."""

    ident: int
    box: tuple[int, int, int, int]  # first row, last row, first column, last column
    low: np.ndarray
    high: np.ndarray
    row_depth: np.ndarray
    dc: np.float32
    nearest: float  # the largest 1 / depth over the face


def _prepare(
    polygons: np.ndarray,
    normals: np.ndarray,
    offsets: np.ndarray,
    slots: np.ndarray,
    camera: _Camera,
    *,
    bulk: bool = True,
) -> tuple[list[_Face], list[_Fragments]]:
    """Set up faces (F x n x 3 eye-space polygons, their normals and plane offsets) for
    `_fill`, and with `bulk` the small ones as fragments for `_fill_fragments`; faces
    crossing the near plane are clipped first."""
    crossing = (-polygons[..., 2] < camera.near).any(axis=1)
    if crossing.any():
        clipped = [clip_near(polygons[index], camera.near) for index in np.flatnonzero(crossing)]
        count = max(polygons.shape[1], *(len(polygon) for polygon in clipped))
        # All padded to one vertex count by repeating the last vertex, to be set up together:
        # a zero-length edge constrains nothing.
        polygons = _pad(polygons[~crossing], count)
        normals, offsets, slots = (
            np.concatenate([x[~crossing], x[crossing][[len(p) >= 3 for p in clipped]]])
            for x in (normals, offsets, slots)
        )
        kept = [_pad(p[None], count) for p in clipped if len(p) >= 3]
        polygons = np.concatenate([polygons, *kept])
    faces, pieces = _prepare_batch(polygons, normals, offsets, slots, camera, bulk=bulk)
    return faces, [] if pieces is None else [pieces]


def _pad(polygons: np.ndarray, count: int) -> np.ndarray:
    """Polygons (F x n x 3) with their last vertex repeated up to `count` vertices."""
    extra = count - polygons.shape[1]
    if extra <= 0:
        return polygons
    return np.concatenate([polygons, np.repeat(polygons[:, -1:], extra, axis=1)], axis=1)


def _boxes(polygons: np.ndarray, camera: _Camera) -> np.ndarray:
    """Per polygon, the rows and columns of the sample points its projection may cover
    (F x 4: first row, last row, first column, last column)."""
    depth = -polygons[..., 2]
    columns = (polygons[..., 0] / depth - camera.bx) / camera.ax
    rows = (polygons[..., 1] / depth - camera.by) / camera.ay
    h, w = camera.size
    return np.stack(
        [
            np.maximum(0, np.ceil(rows.min(axis=1))),
            np.minimum(h - 1, np.floor(rows.max(axis=1))),
            np.maximum(0, np.ceil(columns.min(axis=1))),
            np.minimum(w - 1, np.floor(columns.max(axis=1))),
        ],
        axis=1,
    ).astype(int)


def _spans(
    polygons: np.ndarray, box: np.ndarray, camera: _Camera
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For every row of every polygon's box (concatenated), the first and last column
    inside the polygon (empty when last < first), with the row numbers and the index of
    each polygon's first row."""
    # Edge planes through the eye: m . ray >= 0 inside (signs set by the centroid).
    edges = np.cross(polygons, polygons[:, np.r_[1 : polygons.shape[1], 0]])
    signs = np.sign(np.einsum("fni,fi->fn", edges, polygons.mean(axis=1)))
    edges *= signs[..., None]
    a = edges[..., 0] * camera.ax
    b = edges[..., 1] * camera.ay
    c = edges[..., 0] * camera.bx + edges[..., 1] * camera.by - edges[..., 2]
    counts = box[:, 1] - box[:, 0] + 1
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    owner = np.repeat(np.arange(len(polygons)), counts)
    rows = box[owner, 0] + np.arange(len(owner)) - starts[owner]
    # a * column + b * row + c >= 0: a lower bound on the column where a > 0, an upper one
    # where a < 0, as slope and intercept in the row; other edges bound nothing (-inf, inf).
    with np.errstate(divide="ignore", invalid="ignore"):
        slope, intercept = -b / a, -c / a
    rising, falling = a > 0, a < 0
    low = (
        np.where(rising, slope, 0.0)[owner] * rows[:, None]
        + np.where(rising, intercept, -np.inf)[owner]
    ).max(axis=1)
    high = (
        np.where(falling, slope, 0.0)[owner] * rows[:, None]
        + np.where(falling, intercept, np.inf)[owner]
    ).min(axis=1)
    low = np.maximum(np.ceil(low - 1e-9), box[owner, 2])
    high = np.minimum(np.floor(high + 1e-9), box[owner, 3])
    level = a == 0
    if level.any():  # an edge along a row: the rows on its outer side are empty
        values = b[owner] * rows[:, None] + c[owner]
        blocked = (level[owner] & (values < 0)).any(axis=1)
        high[blocked] = low[blocked] - 1
    return low, high, rows, starts


def _prepare_batch(
    polygons: np.ndarray,
    normals: np.ndarray,
    offsets: np.ndarray,
    slots: np.ndarray,
    camera: _Camera,
    *,
    bulk: bool,
) -> tuple[list[_Face], _Fragments | None]:
    if len(polygons) == 0:
        return [], None
    box = _boxes(polygons, camera)
    seen = (box[:, 0] <= box[:, 1]) & (box[:, 2] <= box[:, 3])
    if not seen.any():
        return [], None
    polygons, normals, offsets, slots, box = (
        polygons[seen],
        normals[seen],
        offsets[seen],
        slots[seen],
        box[seen],
    )
    low, high, rows, starts = _spans(polygons, box, camera)
    # 1 / depth = (normal . (X, Y, -1)) / offset, affine in column and row.
    dc = normals[:, 0] * camera.ax / offsets
    dr = normals[:, 1] * camera.ay / offsets
    d0 = (normals[:, 0] * camera.bx + normals[:, 1] * camera.by - normals[:, 2]) / offsets
    heights = box[:, 1] - box[:, 0] + 1
    owner = np.repeat(np.arange(len(polygons)), heights)
    row_depth = (dr[owner] * rows + d0[owner]).astype(np.float32)
    nearest = (-1.0 / polygons[..., 2]).max(axis=1)
    ends = np.append(starts[1:], len(rows))
    low, high = low.astype(np.float32), high.astype(np.float32)
    small = heights * (box[:, 3] - box[:, 2] + 1) <= SMALL_FACE_AREA
    if not bulk:
        small[:] = False
    fragments = None
    if small.any():
        spans = np.flatnonzero(small[owner])
        fragments = _fragments(
            low[spans], high[spans], rows[spans], row_depth[spans], dc[owner[spans]],
            slots[owner[spans]] + 1, camera,
        )  # fmt: skip
    faces = [
        _Face(
            int(slots[i]) + 1,
            (int(box[i, 0]), int(box[i, 1]), int(box[i, 2]), int(box[i, 3])),
            low[starts[i] : ends[i]],
            high[starts[i] : ends[i]],
            row_depth[starts[i] : ends[i]],
            np.float32(dc[i]),
            float(nearest[i]),
        )
        for i in np.flatnonzero(~small)
    ]
    return faces, fragments


def _fragments(
    low: np.ndarray,
    high: np.ndarray,
    rows: np.ndarray,
    row_depth: np.ndarray,
    dc: np.ndarray,
    ident: np.ndarray,
    camera: _Camera,
) -> _Fragments:
    """Every covered pixel of the given row spans: flat pixel index, 1 / depth, face id."""
    lengths = np.maximum(high - low + 1, 0).astype(np.int64)
    span = np.repeat(np.arange(len(lengths)), lengths)
    first = np.cumsum(lengths) - lengths
    columns = low.astype(np.int64)[span] + (np.arange(len(span)) - first[span])
    inverse = dc.astype(np.float32)[span] * columns.astype(np.float32) + row_depth[span]
    pixels = rows[span] * camera.size[1] + columns
    return pixels, inverse, ident[span].astype(np.int32)


def _fill_fragments(fragments: list[_Fragments], buffers: _Buffers) -> None:
    """Depth-test fragments in bulk: a positive float32's bits order as the float does, so
    the nearest per pixel is a `maximum.at` over them as uint32."""
    if not fragments:
        return
    pixels = np.concatenate([f[0] for f in fragments])
    keys = np.concatenate([f[1] for f in fragments]).view(np.uint32)
    ident = np.concatenate([f[2] for f in fragments])
    depth = buffers.inverse_depth.reshape(-1).view(np.uint32)
    np.maximum.at(depth, pixels, keys)
    won = keys == depth[pixels]
    buffers.face_id.reshape(-1)[pixels[won]] = ident[won]


def _fill(face: _Face, buffers: _Buffers, camera: _Camera, *, empty_only: bool = False) -> None:
    """Depth-test `face` into the buffers; with `empty_only`, only where nothing is drawn
    (and nearer than the far plane)."""
    r0, r1, c0, c1 = face.box
    stored = buffers.inverse_depth[r0 : r1 + 1, c0 : c1 + 1]
    if not empty_only and face.nearest < stored.min():
        return  # wholly behind what is drawn already
    ids = buffers.face_id[r0 : r1 + 1, c0 : c1 + 1]
    column_index = camera.columns[c0 : c1 + 1]
    inside = (column_index >= face.low[:, None]) & (column_index <= face.high[:, None])
    inverse = face.dc * column_index + face.row_depth[:, None]
    if empty_only:
        draw = inside & (ids == 0) & (inverse >= np.float32(1.0 / camera.far))
    else:
        draw = inside & (inverse >= stored)
    np.copyto(stored, inverse, where=draw)
    np.copyto(ids, np.int32(face.ident), where=draw)


class RasterScene:
    """The faces of a world, ready to be drawn for any `RenderRequest` of its simulation."""

    def __init__(self, spec: WorldSpec, limits: DriveLimits) -> None:
        self.build(spec, limits)

    def build(self, spec: WorldSpec, limits: DriveLimits) -> None:
        client = BulletClient(connection_mode=pybullet.DIRECT)
        try:
            bodies = build_bodies(client, spec, limits)
            self.floor: FloorPainter = painter_for(bodies.scene)
            collector = _FaceCollector()
            movable = bodies.movable()
            moving = set(movable)
            for row, body in enumerate(movable):
                collector.add(client, body, _link_frames(client, body), row)
            for body in range(client.getNumBodies()):
                body_id = client.getBodyUniqueId(body)
                if body_id in moving:
                    continue
                position, orientation = client.getBasePositionAndOrientation(body_id)
                world = _pose_matrix(position, orientation)
                frames = {link: world @ m for link, m in _link_frames(client, body_id).items()}
                collector.add(client, body_id, frames, -1)
            self.groups = collector.groups()
        finally:
            client.disconnect()

    # ------------------------------------------------------------------ per frame

    def _world_faces(
        self, group: FaceGroup, poses: tuple[np.ndarray, np.ndarray]
    ) -> tuple[np.ndarray, ...]:
        """The group's vertices, normals and centres in world coordinates, given the
        rotations and offsets of the world (row 0) and of each pose (rows 1...)."""
        if (group.owner < 0).all():
            return group.vertices, group.normals, group.centers  # static: kept in the world
        rotations, offsets = poses
        index = group.owner + 1
        rotation, offset = rotations[index], offsets[index]
        vertices = np.einsum("fij,fnj->fni", rotation, group.vertices) + offset[:, None]
        normals = np.einsum("fij,fj->fi", rotation, group.normals)
        centers = np.einsum("fij,fj->fi", rotation, group.centers) + offset
        return vertices, normals, centers

    def render(self, request: RenderRequest) -> np.ndarray:
        """The frame for `request`, H x W x 3 uint8."""
        camera = _Camera.of(request)
        h, w = request.height, request.width
        buffers = _Buffers(
            np.full((h, w), np.float32(1.0 / camera.far), dtype=np.float32),
            np.zeros((h, w), dtype=np.int32),
        )
        normals: list[np.ndarray] = []
        base: list[np.ndarray] = []
        centers: list[np.ndarray] = []
        smooth: list[np.ndarray] = []
        # Per vertex count, the faces that face the camera inside the view, in eye space.
        seen: dict[int, list[tuple[np.ndarray, np.ndarray, np.ndarray]]] = {}
        rotation, translation = camera.view[:3, :3], camera.view[:3, 3]
        poses = (
            np.concatenate([np.eye(3)[None], quaternion_matrices(request.poses[:, 3:])]),
            np.concatenate([np.zeros((1, 3)), request.poses[:, :3]]),
        )
        for group in self.groups:
            vertices, world_normals, world_centers = self._world_faces(group, poses)
            eye_vertices = vertices @ rotation.T + translation
            eye_normals = world_normals @ rotation.T
            offsets = np.einsum("fi,fi->f", eye_normals, eye_vertices[:, 0])
            chosen = np.flatnonzero((offsets < 0) & self._in_view(eye_vertices, camera))
            slots = np.arange(len(chosen)) + sum(map(len, normals))
            seen.setdefault(vertices.shape[1], []).append(
                (
                    eye_vertices[chosen],
                    eye_normals[chosen],
                    np.column_stack([offsets[chosen], slots]),
                )
            )
            normals.append(world_normals[chosen])
            base.append(group.base[chosen])
            centers.append(world_centers[chosen])
            smooth.append(group.smooth[chosen])
        jobs: list[_Face] = []
        fragments: list[_Fragments] = []
        for parts in seen.values():
            polygons, eye_normals, offsets_slots = (
                np.concatenate(p) for p in zip(*parts, strict=True)
            )
            faces, pieces = _prepare(
                polygons, eye_normals, offsets_slots[:, 0], offsets_slots[:, 1].astype(int), camera
            )
            jobs += faces
            fragments += pieces
        # Nearest first, so that faces hidden behind drawn ones are skipped whole.
        jobs.sort(key=lambda job: -job.nearest)
        for job in jobs:
            _fill(job, buffers, camera)
        _fill_fragments(fragments, buffers)
        floor = self._floor_face(camera)
        if floor is not None:
            _fill(floor, buffers, camera, empty_only=True)
        return self._colour(
            request,
            camera,
            buffers,
            np.concatenate(normals),
            np.concatenate(base),
            np.concatenate(centers),
            np.concatenate(smooth),
        )

    def _floor_face(self, camera: _Camera) -> _Face | None:
        """The floor rectangle as a face drawn only where nothing else is, with the id -1:
        TinyRenderer's path paints it so (`render.FloorPainter`), under everything."""
        xmin, ymin, xmax, ymax = self.floor.rect
        corners = np.array(
            [[xmin, ymin, 0.0], [xmax, ymin, 0.0], [xmax, ymax, 0.0], [xmin, ymax, 0.0]]
        )
        rotation, translation = camera.view[:3, :3], camera.view[:3, 3]
        eye = corners @ rotation.T + translation
        normal = rotation @ np.array([0.0, 0.0, 1.0])
        offset = float(normal @ eye[0])
        if offset >= 0:
            return None
        faces, _ = _prepare(
            eye[None], normal[None], np.array([offset]), np.array([-2]), camera, bulk=False
        )
        return faces[0] if faces else None

    @staticmethod
    def _in_view(eye_vertices: np.ndarray, camera: _Camera) -> np.ndarray:
        """Faces with some vertex inside each side of the view frustum (a conservative
        test: a face across a corner may pass and then cover no pixel)."""
        p = camera.projection
        x = eye_vertices @ p[0, :3] + p[0, 3]
        y = eye_vertices @ p[1, :3] + p[1, 3]
        w = -eye_vertices[..., 2]
        return (
            (w > camera.near).any(axis=1)
            & (w < camera.far).any(axis=1)
            & (x <= w).any(axis=1)
            & (x >= -w).any(axis=1)
            & (y <= w).any(axis=1)
            & (y >= -w).any(axis=1)
        )

    def _colour(
        self,
        request: RenderRequest,
        camera: _Camera,
        buffers: _Buffers,
        normals: np.ndarray,
        base: np.ndarray,
        centers: np.ndarray,
        smooth: np.ndarray,
    ) -> np.ndarray:
        """Shade every pixel once: per face where it is flat, per pixel on cylinders."""
        light = np.asarray(light_direction(request.forward, request.lighting.direction))
        light = (light / np.linalg.norm(light)).astype(np.float32)
        # Rows: nothing (white), the faces by slot, the floor last (face id -1).
        table = np.empty((len(normals) + 2, 3), dtype=np.uint8)
        table[0] = CLEAR
        table[1:-1] = shade(normals.astype(np.float32), base, light, request.lighting)
        table[-1] = self.floor.color(request.lighting)
        face_id = buffers.face_id
        packed = np.zeros((len(table), 4), dtype=np.uint8)
        packed[:, :3] = table
        rgba = np.take(packed.view(np.uint32).ravel(), face_id).view(np.uint8)
        rgb = cv2.cvtColor(rgba.reshape(*face_id.shape, 4), cv2.COLOR_RGBA2RGB)
        if smooth.any():
            flat_ids = face_id.ravel()
            pixels = np.flatnonzero(np.concatenate([[False], smooth, [False]])[flat_ids])
            rows, columns = np.divmod(pixels, face_id.shape[1])
            depth = 1.0 / buffers.inverse_depth.ravel()[pixels].astype(float)
            eye_points = np.stack(
                [
                    (camera.ax * columns + camera.bx) * depth,
                    (camera.ay * rows + camera.by) * depth,
                    -depth,
                ],
                axis=1,
            )
            rotation, translation = camera.view[:3, :3], camera.view[:3, 3]
            world = (eye_points - translation) @ rotation
            faces = flat_ids[pixels] - 1
            radial = world - centers[faces]
            radial /= np.linalg.norm(radial, axis=1, keepdims=True)
            rgb.reshape(-1, 3)[pixels] = shade(
                radial.astype(np.float32), base[faces], light, request.lighting
            )
        return rgb


def shade(
    normals: np.ndarray, base: np.ndarray, light: np.ndarray, lighting: Lighting
) -> np.ndarray:
    """TinyRenderer's shader in float32 (N x 3 unit normals, N x 3 base colours in 0..255,
    unit direction toward the light): ambient * c + (diffuse * max(0, n.l) + specular *
    max(0, r_z)^2) * c * light colour, truncated, at most 255; r is l mirrored about n, and
    TinyRenderer takes its world z (not the view's) for the highlight."""
    ambient, diffuse, specular = (np.float32(k) for k in lighting.coefficients())
    facing = normals @ light
    reflected = normals * (facing * np.float32(2.0))[:, None] - light
    reflected /= np.linalg.norm(reflected, axis=1, keepdims=True)
    highlight = np.maximum(reflected[:, 2], np.float32(0.0)) ** np.float32(2.0)
    lit = diffuse * np.maximum(np.float32(0.0), facing) + specular * highlight
    colour = np.asarray(lighting.color, dtype=np.float32)
    value = ambient * base + (lit[:, None] * base) * colour
    return np.minimum(np.nan_to_num(value), 255).astype(np.uint8)


class RasterRenderer:
    """The `Renderer` of `RasterScene`: renders in-process, at submit time."""

    def __init__(self, spec: WorldSpec, limits: DriveLimits) -> None:
        self.scene = RasterScene(spec, limits)
        self._frames: list[np.ndarray] = []

    def submit(self, request: RenderRequest) -> None:
        self._frames.append(self.scene.render(request))

    def collect(self) -> np.ndarray:
        return self._frames.pop(0)

    def rebuild(self, spec: WorldSpec, limits: DriveLimits) -> None:
        self.scene.build(spec, limits)
        self._frames.clear()

    def close(self) -> None:
        self._frames.clear()

    def pids(self) -> tuple[int, ...]:
        """No renderer processes: it draws in the simulation's own."""
        return ()
