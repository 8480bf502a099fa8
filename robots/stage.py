"""What scripted people know of the scene: where the robot is and how it moves, and the ways
around walls, furniture and the robot itself.

People are solid and posed kinematically, so walking through the robot would shove it: every
walk a person starts is planned to keep `ROBOT_CLEARANCE` from it where it can be.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from bnet.common.angles import wrap_angle

from .people import Person
from .specs import Point, WorldSpec
from .walkable import WalkableGrid

ROBOT_CLEARANCE = 0.75  # m a person keeps from the robot's centre when walking past it
DETOURS = (1.4, 1.1, 0.85)  # m beside the robot of the waypoint that walks a person around it
# The robot's speed and turn rate as people see them: smoothed over a few updates.
SMOOTHING = 0.3


class Stage:
    """The scene as the scripted people see it, at the people's update rate."""

    def __init__(
        self,
        world: WorldSpec,
        robot_xy: Callable[[], Point],
        robot_yaw: Callable[[], float] | None = None,
        walkable: WalkableGrid | None = None,
        sight: WalkableGrid | None = None,
    ) -> None:
        """`walkable` routes people around obstacles (straight lines without it); `sight`
        (obstacles not grown) decides whether a person can see the robot; `robot_yaw`
        says where the robot faces (without it, people walk straight toward the robot)."""
        self.world = world
        self.robot_xy = robot_xy
        self.robot_yaw = robot_yaw
        self.walkable = walkable
        self.sight = sight
        self.now = 0.0
        self.robot_speed = 0.0  # smoothed, m/s: people see whether the robot slows for them
        self.robot_turn = 0.0  # smoothed, rad/s
        self._last_robot = robot_xy()
        self._last_yaw = robot_yaw() if robot_yaw is not None else 0.0

    def update(self, now: float) -> None:
        """Watch the robot move since the last update."""
        robot = self.robot_xy()
        yaw = self.robot_yaw() if self.robot_yaw is not None else 0.0
        if now > self.now:
            speed = math.dist(robot, self._last_robot) / (now - self.now)
            turn = abs(math.remainder(yaw - self._last_yaw, math.tau)) / (now - self.now)
            self.robot_speed += SMOOTHING * (speed - self.robot_speed)
            self.robot_turn += SMOOTHING * (turn - self.robot_turn)
        self._last_robot = robot
        self._last_yaw = yaw
        self.now = now

    # ------------------------------------------------------------------ the robot

    def face_robot_yaw(self, person: Person) -> float:
        rx, ry = self.robot_xy()
        return math.atan2(ry - person.y, rx - person.x)

    def facing_robot(self, person: Person) -> bool:
        """Whether the person faces the robot; if not, they start turning toward it."""
        heading = self.face_robot_yaw(person)
        if abs(wrap_angle(heading - person.yaw)) > 0.03:
            person.face(heading)
            return False
        return True

    def sees(self, person: Person, robot: Point) -> bool:
        return self.sight is None or self.sight.line_is_free((person.x, person.y), robot)

    # ------------------------------------------------------------------ ways

    def inside(self, point: Point) -> bool:
        xmin, ymin, xmax, ymax = self.world.bounds
        return xmin + 0.3 <= point[0] <= xmax - 0.3 and ymin + 0.3 <= point[1] <= ymax - 0.3

    def is_free(self, point: Point) -> bool:
        return self.walkable is None or self.walkable.is_free(point)

    def route(self, start: Point, points: tuple[Point, ...]) -> list[Point]:
        """Waypoints through `points` around obstacles (straight legs where none is found)."""
        route: list[Point] = []
        here = start
        for point in points:
            leg = None if self.walkable is None else self.walkable.plan(here, point)
            route.extend(leg if leg else [point])
            here = point
        return route

    def around_robot(self, person: Person, points: tuple[Point, ...]) -> list[Point]:
        """The route through `points`, its first leg around the robot when it can be (else
        as planned: the person then waits for the robot to pass)."""
        start = (person.x, person.y)
        route = self.route(start, points)
        if self.robot_yaw is None or self.clear_of_robot(start, route):
            return route
        first = self.way_around_robot(person, points[0])
        if first is None:
            return route
        return first + self.route(points[0], points[1:])

    def clear_of_robot(self, start: Point, route: list[Point]) -> bool:
        """Whether walking `route` from `start` keeps `ROBOT_CLEARANCE` from the robot (or,
        for someone already nearer, comes no nearer than they are)."""
        robot = self.robot_xy()
        limit = min(ROBOT_CLEARANCE, math.dist(robot, start) - 0.05)
        here = start
        for point in route:
            if segment_distance(robot, here, point) < limit:
                return False
            here = point
        return True

    def way_around_robot(self, person: Person, spot: Point) -> list[Point] | None:
        """The way to `spot` that keeps clear of the robot: straight or routed, else with a
        detour beside the robot; None when every way passes it (in a doorway, say): then
        wait."""
        rx, ry = self.robot_xy()
        start = (person.x, person.y)
        route = self.route(start, (spot,))
        if self.clear_of_robot(start, route):
            return route
        dx, dy = spot[0] - start[0], spot[1] - start[1]
        norm = math.hypot(dx, dy)
        if norm < 1e-9:
            return None
        # Pass the robot on the side the line to the spot passes it, or else the other.
        side = math.copysign(1.0, (rx - start[0]) * dy - (ry - start[1]) * dx)
        for reach in DETOURS:
            for sign in (side, -side):
                detour = (rx - sign * dy / norm * reach, ry + sign * dx / norm * reach)
                if not self.inside(detour) or not self.is_free(detour):
                    continue
                route = self.route(start, (detour, spot))
                if self.clear_of_robot(start, route):
                    return route
        return None


def segment_distance(p: Point, a: Point, b: Point) -> float:
    """Distance from `p` to the segment a-b."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length_sq = dx * dx + dy * dy
    t = (
        0.0
        if length_sq < 1e-12
        else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length_sq))
    )
    return math.hypot(a[0] + t * dx - p[0], a[1] + t * dy - p[1])


def cut_short(route: list[Point], start: Point, goal: Point, distance: float) -> list[Point]:
    """`route` from `start`, ended where it first comes within `distance` of `goal`."""
    kept: list[Point] = []
    here = start
    for point in route:
        if math.dist(point, goal) > distance:
            kept.append(point)
            here = point
            continue
        # Walk in along this leg to the point `distance` from the goal (0.1 m steps).
        length = math.dist(here, point)
        steps = max(1, math.ceil(length / 0.1))
        for i in range(1, steps + 1):
            t = i / steps
            p = (here[0] + (point[0] - here[0]) * t, here[1] + (point[1] - here[1]) * t)
            if math.dist(p, goal) <= distance:
                kept.append(p)
                break
        break
    return kept or [start]
