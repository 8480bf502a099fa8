"""Build a `WorldSpec`'s static geometry, targets and carry objects into a physics client.

The same function builds the main simulation and the renderer process's mirror, so both get
identical bodies in identical order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pybullet
from pybullet_utils.bullet_client import BulletClient

from .colors import Color, parse_color, rgba
from .specs import WorldSpec

FLOOR_THICKNESS = 0.05


@dataclass(frozen=True)
class StaticVisual:
    """A static body's `createVisualShape` arguments, pose and floor-plane extent."""

    shape: dict[str, object]
    position: tuple[float, float, float]
    orientation: tuple[float, ...]
    xy_min: tuple[float, float]
    xy_max: tuple[float, float]


@dataclass
class Scene:
    """Body ids of what `build_scene` created.  The floor has no visual shape unless built
    with `floor_visual=True`: the renderers paint it analytically (see `render.FloorPainter`),
    which halves the TinyRenderer's work."""

    floor: int
    floor_rect: tuple[float, float, float, float]
    floor_rgb: tuple[float, float, float]
    static: list[int] = field(default_factory=list)
    # Per static body (walls, boxes, cylinders, targets): how to make its visual again, for
    # a render mirror that re-creates them in near-to-far order.
    static_visuals: dict[int, StaticVisual] = field(default_factory=dict)
    targets: dict[str, int] = field(default_factory=dict)
    objects: dict[str, int] = field(default_factory=dict)


def box_body(
    client: BulletClient,
    center: tuple[float, float, float],
    half_extents: tuple[float, float, float],
    color: Color,
    *,
    yaw: float = 0.0,
    mass: float = 0.0,
    collide: bool = True,
    visual: bool = True,
) -> int:
    """One box body (static when `mass` is 0).  With `visual=False` it gets a 2 mm visual
    box hidden inside it: a body without a visual shape would be drawn by the TinyRenderer
    from its collision shape, in white."""
    if visual:
        shape = client.createVisualShape(
            client.GEOM_BOX, halfExtents=half_extents, rgbaColor=rgba(color)
        )
    else:
        shape = client.createVisualShape(
            client.GEOM_BOX, halfExtents=(0.001,) * 3, rgbaColor=rgba(color)
        )
    collision = (
        client.createCollisionShape(client.GEOM_BOX, halfExtents=half_extents) if collide else -1
    )
    return client.createMultiBody(
        mass,
        collision,
        shape,
        basePosition=center,
        baseOrientation=client.getQuaternionFromEuler((0, 0, yaw)),
    )


def _box_shape(half_extents: tuple[float, float, float], color: Color) -> dict[str, object]:
    return {"shapeType": pybullet.GEOM_BOX, "halfExtents": half_extents, "rgbaColor": rgba(color)}


def cylinder_body(
    client: BulletClient,
    center: tuple[float, float, float],
    radius: float,
    height: float,
    color: Color,
) -> int:
    visual = client.createVisualShape(
        client.GEOM_CYLINDER, radius=radius, length=height, rgbaColor=rgba(color)
    )
    collision = client.createCollisionShape(client.GEOM_CYLINDER, radius=radius, height=height)
    return client.createMultiBody(0.0, collision, visual, basePosition=center)


def build_scene(client: BulletClient, spec: WorldSpec, *, floor_visual: bool = False) -> Scene:
    """Create floor, walls, boxes, cylinders, target posts and carry objects; return their ids.
    The spec must already have passed `validate_world`."""
    xmin, ymin, xmax, ymax = spec.bounds
    cx, cy = (xmin + xmax) / 2, (ymin + ymax) / 2
    half = ((xmax - xmin) / 2 + 1.0, (ymax - ymin) / 2 + 1.0, FLOOR_THICKNESS / 2)
    floor = box_body(
        client, (cx, cy, -FLOOR_THICKNESS / 2), half, spec.floor_color, visual=floor_visual
    )
    client.changeDynamics(floor, -1, lateralFriction=1.0)
    scene = Scene(
        floor=floor,
        floor_rect=(cx - half[0], cy - half[1], cx + half[0], cy + half[1]),
        floor_rgb=parse_color(spec.floor_color),
    )

    def remember(body: int, shape: dict[str, object]) -> int:
        position, orientation = client.getBasePositionAndOrientation(body)
        low, high = client.getAABB(body)
        scene.static_visuals[body] = StaticVisual(
            shape, tuple(position), tuple(orientation), (low[0], low[1]), (high[0], high[1])
        )
        return body

    for wall in spec.walls:
        (x0, y0), (x1, y1) = wall.start, wall.end
        length = math.hypot(x1 - x0, y1 - y0)
        yaw = math.atan2(y1 - y0, x1 - x0)
        half = (length / 2 + wall.thickness / 2, wall.thickness / 2, wall.height / 2)
        scene.static.append(
            remember(
                box_body(
                    client,
                    ((x0 + x1) / 2, (y0 + y1) / 2, wall.height / 2),
                    half,
                    wall.color,
                    yaw=yaw,
                ),
                _box_shape(half, wall.color),
            )
        )
    for box in spec.boxes:
        sx, sy, sz = box.size
        half = (sx / 2, sy / 2, sz / 2)
        scene.static.append(
            remember(
                box_body(
                    client, (box.center[0], box.center[1], sz / 2), half, box.color, yaw=box.yaw
                ),
                _box_shape(half, box.color),
            )
        )
    for cyl in spec.cylinders:
        scene.static.append(
            remember(
                cylinder_body(
                    client,
                    (cyl.center[0], cyl.center[1], cyl.height / 2),
                    cyl.radius,
                    cyl.height,
                    cyl.color,
                ),
                {
                    "shapeType": client.GEOM_CYLINDER,
                    "radius": cyl.radius,
                    "length": cyl.height,
                    "rgbaColor": rgba(cyl.color),
                },
            )
        )
    for target in spec.targets:
        # A square post: four faces are cheaper to render than a tessellated cylinder and
        # look the same to a color detector.
        r = target.radius
        half = (r, r, target.height / 2)
        scene.targets[target.name] = remember(
            box_body(
                client,
                (target.position[0], target.position[1], target.height / 2),
                half,
                target.color,
            ),
            _box_shape(half, target.color),
        )
    for obj in spec.objects:
        h = obj.size / 2
        body = box_body(
            client,
            (obj.position[0], obj.position[1], h + 0.001),
            (h, h, h),
            obj.color,
            mass=obj.mass,
        )
        client.changeDynamics(body, -1, lateralFriction=0.8)
        scene.objects[obj.name] = body
    return scene
