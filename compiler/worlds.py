"""Worlds: element kinds and their properties, bounds, placement of targets and people.

Rooms are lowered to wall segments with a gap at each door; everything else keeps its shape.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from types import ModuleType
from typing import TYPE_CHECKING, Any

from bnet.common import world_rules as rules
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
    """What a kind of world element is written with; _WorldChecker.add_<kind> checks the rest."""

    named: bool
    has_to: bool
    # property -> its type, checked by _WorldChecker.value_<type>: length, angle, color,
    # point, points, clothing, person
    props: dict[str, str]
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


@dataclass(frozen=True)
class _Placed:
    """An element whose kind, name, properties and corners checked out."""

    element: s.WorldElement
    props: dict[str, Any]
    at: ir.Point
    to: ir.Point | None  # given for the kinds that have two corners

    @property
    def name(self) -> str:
        return self.element.name.text if self.element.name else ""

    @property
    def name_node(self) -> s.Name:
        assert self.element.name is not None  # checked for the kinds that are named
        return self.element.name

    @property
    def far(self) -> ir.Point:
        assert self.to is not None  # checked for the kinds that have two corners
        return self.to


@dataclass
class _Parts:
    """What the elements of one world add up to, as they are checked."""

    bounds: list[tuple[s.WorldElement, ir.Rect]] = field(default_factory=list)
    robots: list[tuple[s.WorldElement, ir.RobotStart]] = field(default_factory=list)
    walls: list[ir.Wall] = field(default_factory=list)
    boxes: list[ir.Box] = field(default_factory=list)
    cylinders: list[ir.Cylinder] = field(default_factory=list)
    targets: list[ir.TargetPlacement] = field(default_factory=list)
    objects: list[ir.ObjectPlacement] = field(default_factory=list)
    places: list[ir.Place] = field(default_factory=list)
    exits: list[ir.Point] = field(default_factory=list)
    people: list[ir.PersonPlacement] = field(default_factory=list)
    holders: dict[str, s.Props] = field(default_factory=dict)  # object -> its properties
    located: list[tuple[s.Span, ir.Point]] = field(default_factory=list)  # for the bounds


class _WorldChecker:
    """Checks a world's elements, each kind by its own `add_<kind>` handler: adding a kind
    of element is an entry in ELEMENTS and one handler."""

    def __init__(
        self,
        ctx: Context,
        scope: ModuleScope,
        decl: s.WorldDecl,
        users: dict[str, ir.Clothing | None],
    ) -> None:
        self.ctx = ctx
        self.ir = ctx.ir
        self.scope = scope
        self.decl = decl
        self.users = users
        self.ok = True
        self.parts = _Parts()
        self.names: dict[str, s.Name] = {}
        self.shape = WorldShape(world=None)  # type: ignore[arg-type]  # set by finish()

    def error(self, code: codes.Code, message: str, span: s.Span, **extra: Any) -> None:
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

    # ------------------------------------------------------------------ the whole world

    def check(self) -> WorldShape | None:
        for element in self.decl.elements:
            placed = self.place(element)
            if placed is not None:
                handler: Callable[[_Placed], None] = getattr(self, f"add_{element.kind.text}")
                handler(placed)
        self.check_holders()
        self.check_one_each()
        if not self.parts.bounds or not self.parts.robots:
            return None  # the rest is checked even if other elements had errors
        self.check_placement()
        return self.finish() if self.ok else None

    def place(self, element: s.WorldElement) -> _Placed | None:
        """The element's kind, properties, corners and name, checked; None if any is wrong."""
        kind = ELEMENTS.get(element.kind.text)
        if kind is None:
            self.error(
                codes.UNKNOWN_ELEMENT,
                f"'{element.kind.text}' is not a kind of world element",
                element.kind.span,
                hint=did_you_mean(element.kind.text, ELEMENTS)
                or f"the kinds are: {', '.join(ELEMENTS)}",
            )
            return None
        props = self.properties(element, kind)
        if props is None:
            return None
        at = self.point(element.at, f"the position of this {element.kind.text}")
        to = self.point(element.to, "the far corner") if element.to is not None else None
        if at is None or (element.to is not None and to is None):
            return None
        self.parts.located.append((element.at.span, at))
        if element.to is not None and to is not None:
            self.parts.located.append((element.to.span, to))
        if element.name is not None and not self.claim(element.name):
            return None
        return _Placed(element, props, at, to)

    def claim(self, name: s.Name) -> bool:
        previous = self.names.get(name.text)
        problem = rules.duplicate_problem(name.text, self.names)
        if previous is not None and problem is not None:
            self.error(
                codes.DUPLICATE_NAME,
                problem,
                name.span,
                related=[Related(Location(self.scope.path, previous.span), "first here")],
            )
            return False
        self.names[name.text] = name
        return True

    def check_holders(self) -> None:
        # A person may hold several objects: they hand over one each time they kneel with one.
        for obj in self.parts.objects:
            if obj.held_by is None:
                continue
            span = self.property_span(self.parts.holders[obj.name], "held_by")
            problem = rules.holder_problem(obj.held_by, self.shape.people)
            if problem is not None:
                self.error(
                    codes.BAD_ELEMENT,
                    f"object '{obj.name}' {problem}",
                    span,
                    hint=did_you_mean(obj.held_by, self.shape.people),
                )
                continue

    @staticmethod
    def property_span(props: s.Props, name: str) -> s.Span:
        return next(prop.value.span for prop in props.items if prop.name.text == name)

    def check_one_each(self) -> None:
        """One bounds and one robot."""
        written = {element.kind.text for element in self.decl.elements}
        found: tuple[tuple[list[Any], str, str], ...] = (
            (self.parts.bounds, "bounds", "add `bounds (0 m, 0 m) to (20 m, 10 m)`"),
            (self.parts.robots, "robot", "add `robot (1 m, 1 m) { heading: 0 deg }`"),
        )
        for elements, label, hint in found:
            if label not in written:  # one with errors was reported where it is written
                self.error(
                    codes.WORLD_SHAPE,
                    f"world '{self.decl.name.text}' has no {label}",
                    self.decl.name.span,
                    hint=hint,
                )
            for extra, _ in elements[1:]:
                self.error(codes.WORLD_SHAPE, f"a second {label} in this world", extra.span)

    def check_placement(self) -> None:
        """Every point within the bounds, and the robot outside every box."""
        bounds_element, rect = self.parts.bounds[0]
        bounds = (rect.min.x, rect.min.y, rect.max.x, rect.max.y)
        for span, position in self.parts.located:
            problem = rules.outside_problem((position.x, position.y), bounds)
            if problem is not None:
                self.error(
                    codes.OUTSIDE_BOUNDS,
                    f"({position.x:g} m, {position.y:g} m) {problem}",
                    span,
                    related=[Related(Location(self.scope.path, bounds_element.span), "the bounds")],
                )
        robot_element, robot = self.parts.robots[0]
        start = (robot.position.x, robot.position.y)
        for box in self.parts.boxes:
            center, size = (box.center.x, box.center.y), (box.size.x, box.size.y)
            problem = rules.inside_box_problem(start, center, size, box.yaw, box.name)
            if problem is not None:
                self.error(codes.BAD_ELEMENT, f"the robot {problem}", robot_element.span)

    def finish(self) -> WorldShape:
        parts = self.parts
        self.shape.world = self.ir.World(
            name=self.decl.name.text,
            bounds=parts.bounds[0][1],
            walls=tuple(parts.walls),
            boxes=tuple(parts.boxes),
            cylinders=tuple(parts.cylinders),
            targets=tuple(parts.targets),
            objects=tuple(parts.objects),
            places=tuple(parts.places),
            robot=parts.robots[0][1],
            people=tuple(parts.people),
            exits=tuple(parts.exits),
        )
        return self.shape

    # ------------------------------------------------------------------ one handler per kind

    def add_bounds(self, e: _Placed) -> None:
        rect = self.ir.Rect(min=_min(self.ir, e.at, e.far), max=_max(self.ir, e.at, e.far))
        self.parts.bounds.append((e.element, rect))

    def add_robot(self, e: _Placed) -> None:
        start = self.ir.RobotStart(position=e.at, heading=e.props.get("heading", 0.0))
        self.parts.robots.append((e.element, start))

    def add_wall(self, e: _Placed) -> None:
        problem = rules.length_problem((e.at.x, e.at.y), (e.far.x, e.far.y))
        if problem is not None:
            self.error(codes.BAD_ELEMENT, f"this wall {problem}", e.element.span)
            return
        self.parts.walls.append(
            self.ir.Wall(
                start=e.at,
                end=e.far,
                thickness=e.props.get("thickness", DEFAULT_WALL_THICKNESS),
                height=e.props.get("height", DEFAULT_WALL_HEIGHT),
            )
        )

    def add_room(self, e: _Placed) -> None:
        self.parts.walls.extend(self.room_walls(e.element, e.at, e.far, e.props))
        center = self.ir.Point(x=(e.at.x + e.far.x) / 2, y=(e.at.y + e.far.y) / 2)
        self.shape.positions[e.name] = center

    def add_box(self, e: _Placed) -> None:
        size = e.props["size"]
        problem = rules.size_problem((size.x, size.y))
        if problem is not None:
            self.error(codes.BAD_ELEMENT, f"a box's {problem}", e.element.span)
            return
        self.parts.boxes.append(
            self.ir.Box(
                name=e.name,
                center=e.at,
                size=size,
                height=e.props.get("height", 0.75),
                yaw=e.props.get("yaw", 0.0),
                color=e.props.get("color", self.ir.Color(r=150, g=120, b=90)),
            )
        )

    def add_cylinder(self, e: _Placed) -> None:
        self.parts.cylinders.append(
            self.ir.Cylinder(
                name=e.name,
                center=e.at,
                radius=e.props["radius"],
                height=e.props.get("height", 1.0),
                color=e.props.get("color", self.ir.Color(r=128, g=128, b=128)),
            )
        )

    def add_target(self, e: _Placed) -> None:
        symbol = self.ctx.lookup_name(self.scope, e.name_node, ("target",), "a declared target")
        if symbol is None:
            self.ok = False
            return
        self.parts.targets.append(
            self.ir.TargetPlacement(name=symbol.name, position=e.at, color=e.props["color"])
        )
        self.shape.positions[e.name] = e.at

    def add_object(self, e: _Placed) -> None:
        assert e.element.props is not None  # an object's color is required
        size = e.props.get("size", 0.1)
        problem = rules.gripper_problem(size)
        if problem is not None:
            span = self.property_span(e.element.props, "size")
            self.error(codes.BAD_ELEMENT, f"'size' {problem}", span)
            return
        self.parts.objects.append(
            self.ir.ObjectPlacement(
                name=e.name,
                position=e.at,
                color=e.props["color"],
                size=size,
                held_by=e.props.get("held_by"),
            )
        )
        self.parts.holders[e.name] = e.element.props
        self.shape.positions[e.name] = e.at

    def add_exit(self, e: _Placed) -> None:
        self.parts.exits.append(e.at)

    def add_place(self, e: _Placed) -> None:
        self.parts.places.append(self.ir.Place(name=e.name, position=e.at))
        self.shape.positions[e.name] = e.at

    def add_person(self, e: _Placed) -> None:
        name, users = e.name, self.users
        clothing = e.props.get("clothing")
        if name in users and clothing is not None:
            self.error(
                codes.BAD_ELEMENT,
                f"'{name}' is a user: their clothing is given in the user declaration",
                e.name_node.span,
            )
            return
        if name not in users and clothing is None:
            self.error(
                codes.BAD_ELEMENT,
                f"person '{name}' is not a declared user, so the world must say what they wear",
                e.name_node.span,
                hint="add { clothing: { hair: ..., skin: ..., shirt: ..., trousers: ..., "
                "shoes: ... } }",
            )
            return
        if clothing is None and users[name] is None:
            self.ok = False  # the user's own declaration has the error
            return
        self.parts.people.append(
            self.ir.PersonPlacement(
                name=name,
                position=e.at,
                heading=e.props.get("heading", 0.0),
                user=name if name in users else None,
                clothing=clothing if clothing is not None else users[name],
            )
        )
        self.shape.people[name] = e.name_node.span

    # ------------------------------------------------------------------ properties

    def properties(self, element: s.WorldElement, kind: ElementKind) -> dict[str, Any] | None:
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
        values: dict[str, Any] = {}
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

    def property_value(self, type_name: str, prop: s.Prop, element: s.WorldElement) -> Any:
        """A property's value, checked by the handler of its type (`value_<type>`)."""
        handler: Callable[[s.Prop, s.WorldElement], Any] = getattr(self, f"value_{type_name}")
        return handler(prop, element)

    def value_person(self, prop: s.Prop, element: s.WorldElement) -> str | None:
        if isinstance(prop.value, s.Ref) and len(prop.value.parts) == 1:
            return prop.value.text
        self.error(
            codes.BAD_ELEMENT, f"'{prop.name.text}' names a person of this world", prop.value.span
        )
        return None

    def value_length(self, prop: s.Prop, element: s.WorldElement) -> float | None:
        label = f"'{prop.name.text}'"
        value = self.length(prop.value, label)
        problem = None if value is None else rules.positive_problem(value, label)
        if problem is not None:
            self.error(codes.BAD_ELEMENT, problem, prop.value.span)
            return None
        return value

    def value_angle(self, prop: s.Prop, element: s.WorldElement) -> float | None:
        return self.angle(prop.value, f"'{prop.name.text}'")

    def value_color(self, prop: s.Prop, element: s.WorldElement) -> ir.Color | None:
        color = color_of(self.ctx, self.scope, prop.value)
        self.ok &= color is not None
        return color

    def value_point(self, prop: s.Prop, element: s.WorldElement) -> ir.Point | None:
        return self.point(prop.value, f"'{prop.name.text}'")

    def value_points(
        self, prop: s.Prop, element: s.WorldElement
    ) -> list[tuple[ir.Point, s.Span]] | None:
        if not isinstance(prop.value, s.ListValue):
            self.error(
                codes.BAD_ELEMENT,
                f"'{prop.name.text}' is a list of points: [(x, y), ...]",
                prop.value.span,
            )
            return None
        points = [(self.point(item, "a door"), item.span) for item in prop.value.items]
        found = [(point, span) for point, span in points if point is not None]
        return found if len(found) == len(points) else None

    def value_clothing(self, prop: s.Prop, element: s.WorldElement) -> ir.Clothing | None:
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
                    f"'{element.name.text if element.name else ''}'",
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


def _side_of(corners: list[tuple[float, float]], door: ir.Point, tolerance: float) -> int | None:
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
    return _WorldChecker(ctx, scope, decl, users).check()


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
