"""Worlds: element kinds and their properties, bounds, placement of targets and people.

Rooms are lowered to wall segments with a gap at each door; everything else keeps its shape.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import ModuleType
from typing import TYPE_CHECKING

from bnet.compiler import codes
from bnet.compiler.context import Context
from bnet.compiler.diagnostics import Location, Related, did_you_mean
from bnet.compiler.expressions import Bindings
from bnet.compiler.people import clothing_of, color_of
from bnet.compiler.scope import ModuleScope
from bnet.dsl import syntax as s

if TYPE_CHECKING:  # built from ctx.ir: the pydantic models, or their plain twins for lint
    from bnet import ir

DEFAULT_WALL_THICKNESS = 0.15
DEFAULT_WALL_HEIGHT = 1.2
DEFAULT_DOOR_WIDTH = 1.0


@dataclass(frozen=True)
class ElementKind:
    named: bool
    has_to: bool
    props: dict[str, str]  # property -> type: length, angle, color, point, points, clothing
    required: tuple[str, ...] = ()


ELEMENTS: dict[str, ElementKind] = {
    "bounds": ElementKind(False, True, {}),
    "wall": ElementKind(False, True, {"thickness": "length", "height": "length"}),
    "room": ElementKind(
        True,
        True,
        {"doors": "points", "door_width": "length", "thickness": "length", "height": "length"},
    ),
    "box": ElementKind(
        True,
        False,
        {"size": "point", "height": "length", "yaw": "angle", "color": "color"},
        ("size",),
    ),
    "cylinder": ElementKind(
        True, False, {"radius": "length", "height": "length", "color": "color"}, ("radius",)
    ),
    "target": ElementKind(True, False, {"color": "color"}, ("color",)),
    "object": ElementKind(
        True, False, {"color": "color", "size": "length", "held_by": "person"}, ("color",)
    ),
    "place": ElementKind(True, False, {}),
    "exit": ElementKind(False, False, {}),
    "robot": ElementKind(False, False, {"heading": "angle"}),
    "person": ElementKind(True, False, {"heading": "angle", "clothing": "clothing"}),
}


@dataclass
class WorldShape:
    world: ir.World
    positions: dict[str, ir.Point] = field(default_factory=dict)  # every named place
    people: dict[str, s.Span] = field(default_factory=dict)


class _WorldChecker:
    def __init__(self, ctx: Context, scope: ModuleScope, decl: s.WorldDecl) -> None:
        self.ctx = ctx
        self.ir = ctx.ir
        self.scope = scope
        self.decl = decl
        self.ok = True

    def error(self, code: codes.Code, message: str, span: s.Span, **extra) -> None:
        self.ctx.error(self.scope, code, message, span, **extra)
        self.ok = False

    def length(self, expr: s.Value, what: str) -> float | None:
        if isinstance(expr, (s.Point, s.Props, s.ListValue)):
            self.error(codes.TYPE_MISMATCH, f"{what} must be a length", expr.span)
            return None
        env = self.ctx.env(self.scope)
        if not (
            self.ctx.expressions.expect(expr, env, "length", what)
            and self.ctx.expressions.require_constant(expr, env, what)
        ):
            self.ok = False
            return None
        return float(self.ctx.expressions.constant(expr, Bindings(self.scope)))

    def angle(self, expr: s.Value, what: str) -> float | None:
        env = self.ctx.env(self.scope)
        if (
            isinstance(expr, (s.Point, s.Props, s.ListValue))
            or not self.ctx.expressions.expect(expr, env, "angle", what)
            or not self.ctx.expressions.require_constant(expr, env, what)
        ):
            self.ok = False
            return None
        return float(self.ctx.expressions.constant(expr, Bindings(self.scope)))

    def point(self, value: s.Value, what: str) -> ir.Point | None:
        if not isinstance(value, s.Point):
            self.error(codes.TYPE_MISMATCH, f"{what} must be a point (x, y)", value.span)
            return None
        x = self.length(value.x, f"the x of {what}")
        y = self.length(value.y, f"the y of {what}")
        return None if x is None or y is None else self.ir.Point(x=x, y=y)

    def check(self, users: dict[str, ir.Clothing | None]) -> WorldShape | None:
        bounds: list[tuple[s.WorldElement, ir.Rect]] = []
        robots: list[tuple[s.WorldElement, ir.RobotStart]] = []
        walls: list[ir.Wall] = []
        boxes: list[ir.Box] = []
        cylinders: list[ir.Cylinder] = []
        targets: list[ir.TargetPlacement] = []
        objects: list[ir.ObjectPlacement] = []
        places: list[ir.Place] = []
        exits: list[ir.Point] = []
        holders: dict[str, s.Props] = {}
        people: list[ir.PersonPlacement] = []
        names: dict[str, s.Name] = {}
        located: list[tuple[s.Span, ir.Point]] = []
        shape = WorldShape(world=None)  # type: ignore[arg-type]

        for element in self.decl.elements:
            kind = ELEMENTS.get(element.kind.text)
            if kind is None:
                self.error(
                    codes.UNKNOWN_ELEMENT,
                    f"'{element.kind.text}' is not a kind of world element",
                    element.kind.span,
                    hint=did_you_mean(element.kind.text, ELEMENTS)
                    or f"the kinds are: {', '.join(ELEMENTS)}",
                )
                continue
            props = self.properties(element, kind)
            if props is None:
                continue
            at = self.point(element.at, f"the position of this {element.kind.text}")
            to = self.point(element.to, "the far corner") if element.to is not None else None
            if at is None or (element.to is not None and to is None):
                continue
            located.append((element.at.span, at))
            if to is not None:
                located.append((element.to.span, to))
            if element.name is not None:
                previous = names.get(element.name.text)
                if previous is not None:
                    self.error(
                        codes.DUPLICATE_NAME,
                        f"'{element.name.text}' names two elements of this world",
                        element.name.span,
                        related=[Related(Location(self.scope.path, previous.span), "first here")],
                    )
                    continue
                names[element.name.text] = element.name
            name = element.name.text if element.name else ""
            what = element.kind.text
            if what == "bounds":
                bounds.append(
                    (element, self.ir.Rect(min=_min(self.ir, at, to), max=_max(self.ir, at, to)))
                )
            elif what == "robot":
                heading = props.get("heading", 0.0)
                robots.append((element, self.ir.RobotStart(position=at, heading=heading)))
            elif what == "wall":
                if math.dist((at.x, at.y), (to.x, to.y)) < 1e-6:
                    self.error(codes.BAD_ELEMENT, "this wall has no length", element.span)
                    continue
                walls.append(
                    self.ir.Wall(
                        start=at,
                        end=to,
                        thickness=props.get("thickness", DEFAULT_WALL_THICKNESS),
                        height=props.get("height", DEFAULT_WALL_HEIGHT),
                    )
                )
            elif what == "room":
                walls.extend(self.room_walls(element, at, to, props))
                shape.positions[name] = self.ir.Point(x=(at.x + to.x) / 2, y=(at.y + to.y) / 2)
            elif what == "box":
                size = props["size"]
                if size.x <= 0 or size.y <= 0:
                    self.error(codes.BAD_ELEMENT, "a box's size must be positive", element.span)
                    continue
                boxes.append(
                    self.ir.Box(
                        name=name,
                        center=at,
                        size=size,
                        height=props.get("height", 0.75),
                        yaw=props.get("yaw", 0.0),
                        color=props.get("color", self.ir.Color(r=150, g=120, b=90)),
                    )
                )
            elif what == "cylinder":
                cylinders.append(
                    self.ir.Cylinder(
                        name=name,
                        center=at,
                        radius=props["radius"],
                        height=props.get("height", 1.0),
                        color=props.get("color", self.ir.Color(r=128, g=128, b=128)),
                    )
                )
            elif what == "target":
                symbol = self.ctx.lookup_name(
                    self.scope, element.name, ("target",), "a declared target"
                )
                if symbol is None:
                    self.ok = False
                    continue
                targets.append(
                    self.ir.TargetPlacement(name=symbol.name, position=at, color=props["color"])
                )
                shape.positions[name] = at
            elif what == "object":
                objects.append(
                    self.ir.ObjectPlacement(
                        name=name,
                        position=at,
                        color=props["color"],
                        size=props.get("size", 0.1),
                        held_by=props.get("held_by"),
                    )
                )
                holders[name] = element.props
                shape.positions[name] = at
            elif what == "exit":
                exits.append(at)
            elif what == "place":
                places.append(self.ir.Place(name=name, position=at))
                shape.positions[name] = at
            elif what == "person":
                clothing = props.get("clothing")
                if name in users and clothing is not None:
                    self.error(
                        codes.BAD_ELEMENT,
                        f"'{name}' is a user: their clothing is given in the user declaration",
                        element.name.span,
                    )
                    continue
                if name not in users and clothing is None:
                    self.error(
                        codes.BAD_ELEMENT,
                        f"person '{name}' is not a declared user, so the world must say "
                        "what they wear",
                        element.name.span,
                        hint="add { clothing: { hair: ..., skin: ..., shirt: ..., trousers: ..., "
                        "shoes: ... } }",
                    )
                    continue
                if clothing is None and users[name] is None:
                    self.ok = False  # the user's own declaration has the error
                    continue
                people.append(
                    self.ir.PersonPlacement(
                        name=name,
                        position=at,
                        heading=props.get("heading", 0.0),
                        user=name if name in users else None,
                        clothing=clothing if clothing is not None else users[name],
                    )
                )
                shape.people[name] = element.name.span

        written = {element.kind.text for element in self.decl.elements}
        for obj in objects:
            if obj.held_by is not None and obj.held_by not in shape.people:
                prop = next(p for p in holders[obj.name].items if p.name.text == "held_by")
                self.error(
                    codes.BAD_ELEMENT,
                    f"object '{obj.name}' is held by '{obj.held_by}', who is not a person "
                    "of this world",
                    prop.value.span,
                    hint=did_you_mean(obj.held_by, shape.people),
                )
        for found, label in ((bounds, "bounds"), (robots, "robot")):
            if label not in written:  # one with errors was reported where it is written
                self.error(
                    codes.WORLD_SHAPE,
                    f"world '{self.decl.name.text}' has no {label}",
                    self.decl.name.span,
                    hint="add `bounds (0 m, 0 m) to (20 m, 10 m)`"
                    if label == "bounds"
                    else "add `robot (1 m, 1 m) { heading: 0 deg }`",
                )
            for extra, _ in found[1:]:
                self.error(codes.WORLD_SHAPE, f"a second {label} in this world", extra.span)
        if not bounds or not robots:  # the rest is checked even if other elements had errors
            return None
        rect = bounds[0][1]
        for span, position in located:
            if not (
                rect.min.x - 1e-9 <= position.x <= rect.max.x + 1e-9
                and rect.min.y - 1e-9 <= position.y <= rect.max.y + 1e-9
            ):
                self.error(
                    codes.OUTSIDE_BOUNDS,
                    f"({position.x:g} m, {position.y:g} m) lies outside the world's bounds",
                    span,
                    related=[Related(Location(self.scope.path, bounds[0][0].span), "the bounds")],
                )
        robot = robots[0][1]
        for box in boxes:
            if (
                abs(robot.position.x - box.center.x) < box.size.x / 2
                and abs(robot.position.y - box.center.y) < box.size.y / 2
            ):
                self.error(
                    codes.BAD_ELEMENT,
                    f"the robot starts inside box '{box.name}'",
                    robots[0][0].span,
                )
        if not self.ok:
            return None
        shape.world = self.ir.World(
            name=self.decl.name.text,
            bounds=rect,
            walls=tuple(walls),
            boxes=tuple(boxes),
            cylinders=tuple(cylinders),
            targets=tuple(targets),
            objects=tuple(objects),
            places=tuple(places),
            robot=robot,
            people=tuple(people),
            exits=tuple(exits),
        )
        return shape

    def properties(self, element: s.WorldElement, kind: ElementKind) -> dict | None:
        what = element.kind.text
        ok = True
        if kind.named and element.name is None:
            self.error(
                codes.BAD_ELEMENT,
                f"a {what} needs a name",
                element.kind.span,
                hint=f"write {what} NAME (x, y) ...",
            )
            ok = False
        if not kind.named and element.name is not None:
            self.error(codes.BAD_ELEMENT, f"a {what} has no name", element.name.span)
            ok = False
        if kind.has_to and element.to is None:
            self.error(
                codes.BAD_ELEMENT, f"a {what} needs two corners: (x, y) to (x, y)", element.at.span
            )
            ok = False
        if not kind.has_to and element.to is not None:
            self.error(codes.BAD_ELEMENT, f"a {what} has one position, not two", element.to.span)
            ok = False
        values: dict = {}
        given = {prop.name.text: prop for prop in element.props.items} if element.props else {}
        if element.props is not None:
            seen: set[str] = set()
            for prop in element.props.items:
                name = prop.name.text
                if name not in kind.props:
                    self.error(
                        codes.BAD_ELEMENT,
                        f"a {what} has no property '{name}'",
                        prop.name.span,
                        hint=did_you_mean(name, kind.props)
                        or (
                            f"its properties are: {', '.join(kind.props)}"
                            if kind.props
                            else f"a {what} takes no properties"
                        ),
                    )
                    ok = False
                    continue
                if name in seen:
                    self.error(codes.BAD_ELEMENT, f"'{name}' is set twice", prop.name.span)
                    ok = False
                    continue
                seen.add(name)
                value = self.property_value(kind.props[name], prop, element)
                if value is None:
                    ok = False
                    continue
                values[name] = value
        for name in kind.required:
            if name not in given:
                self.error(
                    codes.BAD_ELEMENT,
                    f"this {what} needs a '{name}'",
                    element.span,
                    hint=f"add {{ {name}: ... }}",
                )
                ok = False
        return values if ok else None

    def property_value(self, type_name: str, prop: s.Prop, element: s.WorldElement):
        label = f"'{prop.name.text}'"
        if type_name == "person":
            if isinstance(prop.value, s.Ref) and len(prop.value.parts) == 1:
                return prop.value.text
            self.error(codes.BAD_ELEMENT, f"{label} names a person of this world", prop.value.span)
            return None
        if type_name == "length":
            value = self.length(prop.value, label)
            if value is not None and value <= 0:
                self.error(codes.BAD_ELEMENT, f"{label} must be positive", prop.value.span)
                return None
            return value
        if type_name == "angle":
            return self.angle(prop.value, label)
        if type_name == "color":
            color = color_of(self.ctx, self.scope, prop.value)
            self.ok &= color is not None
            return color
        if type_name == "point":
            return self.point(prop.value, label)
        if type_name == "points":
            if not isinstance(prop.value, s.ListValue):
                self.error(
                    codes.BAD_ELEMENT,
                    f"{label} is a list of points: [(x, y), ...]",
                    prop.value.span,
                )
                return None
            points = [self.point(item, "a door") for item in prop.value.items]
            return (
                None
                if any(point is None for point in points)
                else [
                    (point, item.span) for point, item in zip(points, prop.value.items, strict=True)
                ]
            )
        assert type_name == "clothing"
        if not isinstance(prop.value, s.Props):
            self.error(
                codes.BAD_CLOTHING,
                "clothing is a block: { hair: ..., shirt: ... }",
                prop.value.span,
            )
            return None
        clothing = clothing_of(self.ctx, self.scope, prop.value, element.name or element.kind)
        self.ok &= clothing is not None
        return clothing

    def room_walls(
        self, element: s.WorldElement, at: ir.Point, to: ir.Point, props: dict
    ) -> list[ir.Wall]:
        low, high = _min(self.ir, at, to), _max(self.ir, at, to)
        thickness = props.get("thickness", DEFAULT_WALL_THICKNESS)
        height = props.get("height", DEFAULT_WALL_HEIGHT)
        door_width = props.get("door_width", DEFAULT_DOOR_WIDTH)
        corners = [
            (low.x, low.y), (high.x, low.y), (high.x, high.y), (low.x, high.y), (low.x, low.y)
        ]  # fmt: skip
        gaps: list[list[tuple[float, float]]] = [[] for _ in range(4)]
        for door, span in props.get("doors", []):
            side = _side_of(corners, door, thickness)
            if side is None:
                self.error(
                    codes.BAD_ELEMENT,
                    f"door ({door.x:g} m, {door.y:g} m) is not on a wall of room "
                    f"'{element.name.text}'",
                    span,
                )
                continue
            (x0, y0), (x1, y1) = corners[side], corners[side + 1]
            length = math.dist((x0, y0), (x1, y1))
            along = math.dist((x0, y0), (door.x, door.y))
            gaps[side].append(
                (max(0.0, along - door_width / 2), min(length, along + door_width / 2))
            )
        walls = []
        for side in range(4):
            (x0, y0), (x1, y1) = corners[side], corners[side + 1]
            length = math.dist((x0, y0), (x1, y1))
            start = 0.0
            for gap_start, gap_end in [*sorted(gaps[side]), (length, length)]:
                if gap_start - start > 1e-6:
                    walls.append(
                        self.ir.Wall(
                            start=_along(self.ir, x0, y0, x1, y1, start / length),
                            end=_along(self.ir, x0, y0, x1, y1, gap_start / length),
                            thickness=thickness,
                            height=height,
                        )
                    )
                start = max(start, gap_end)
        return walls


def _side_of(corners, door: ir.Point, tolerance: float) -> int | None:
    for side in range(4):
        (x0, y0), (x1, y1) = corners[side], corners[side + 1]
        on_line = (
            abs(x0 - x1) < 1e-9
            and abs(door.x - x0) <= tolerance
            and min(y0, y1) <= door.y <= max(y0, y1)
        ) or (
            abs(y0 - y1) < 1e-9
            and abs(door.y - y0) <= tolerance
            and min(x0, x1) <= door.x <= max(x0, x1)
        )
        if on_line:
            return side
    return None


def _along(
    models: ModuleType, x0: float, y0: float, x1: float, y1: float, fraction: float
) -> ir.Point:
    return models.Point(
        x=round(x0 + (x1 - x0) * fraction, 9), y=round(y0 + (y1 - y0) * fraction, 9)
    )


def _min(models: ModuleType, a: ir.Point, b: ir.Point) -> ir.Point:
    return models.Point(x=min(a.x, b.x), y=min(a.y, b.y))


def _max(models: ModuleType, a: ir.Point, b: ir.Point) -> ir.Point:
    return models.Point(x=max(a.x, b.x), y=max(a.y, b.y))


def check_world(
    ctx: Context, scope: ModuleScope, decl: s.WorldDecl, users: dict[str, ir.Clothing | None]
) -> WorldShape | None:
    return _WorldChecker(ctx, scope, decl).check(users)


def check_targets_placed(
    ctx: Context, scope: ModuleScope, decl: s.WorldDecl, shape: WorldShape, targets: list[str]
) -> None:
    placed = {target.name for target in shape.world.targets}
    for target in targets:
        if target not in placed:
            ctx.error(
                scope,
                codes.TARGET_NOT_PLACED,
                f"world '{decl.name.text}' does not place target '{target}', which a task visits",
                decl.name.span,
                hint=f"add `target {target} (x, y) {{ color: red }}`",
            )
