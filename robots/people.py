"""Human figures built from colored boxes, posed kinematically.

A person is a stack of the color regions the posture detector models (paper, sec. V): hair,
skin (face, neck, forearms), shirt (torso, sleeves), trousers (thighs, shins) and shoes, in
that vertical order.  Each part is a static box body; the figure is moved by resetting part
poses, which is cheap and keeps people solid for the laser and sonar.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from pybullet_utils.bullet_client import BulletClient

from bnet.common.angles import wrap_angle

from .colors import rgba
from .human import HUMAN
from .specs import PersonSpec

WALK_SPEED = HUMAN.walking_speed
BRISK_SPEED = HUMAN.hurrying_speed
TURN_RATE = math.radians(180.0)  # rad/s
HIDDEN_AT = (1000.0, 1000.0, -20.0)


class Posture(enum.Enum):
    """What a person shows the camera (paper, sec. V and Table III)."""

    STANDING = "standing"
    """Upright, arms at the sides: a user is near."""
    ARMS_UP = "arms_up"
    """Both arms raised above the head."""
    KNEELING = "kneeling"
    """On both knees, arms at the sides."""
    KNEELING_WITH_OBJECT = "kneeling_with_object"
    """On both knees, holding an object forward at chest height."""


# name -> (region, full size x, y, z) at 1.75 m body height, in the part's own frame.
_PARTS: dict[str, tuple[str, tuple[float, float, float]]] = {
    "shoe_l": ("shoes", (0.26, 0.10, 0.08)),
    "shoe_r": ("shoes", (0.26, 0.10, 0.08)),
    "shin_l": ("trousers", (0.12, 0.13, 0.40)),
    "shin_r": ("trousers", (0.12, 0.13, 0.40)),
    "thigh_l": ("trousers", (0.15, 0.15, 0.40)),
    "thigh_r": ("trousers", (0.15, 0.15, 0.40)),
    "torso": ("shirt", (0.22, 0.38, 0.55)),
    "sleeve_l": ("shirt", (0.09, 0.09, 0.30)),
    "sleeve_r": ("shirt", (0.09, 0.09, 0.30)),
    "forearm_l": ("skin", (0.08, 0.08, 0.32)),
    "forearm_r": ("skin", (0.08, 0.08, 0.32)),
    "neck": ("skin", (0.10, 0.10, 0.06)),
    "head": ("skin", (0.18, 0.16, 0.17)),
    "hair": ("hair", (0.21, 0.18, 0.09)),
}

_KNEEL_DROP = 0.36  # standing hip 0.88 m, kneeling hip 0.52 m
_HALF_PI = math.pi / 2


def _layout(posture: Posture) -> dict[str, tuple[float, float, float, float]]:
    """Part name -> (x, y, z of the part centre, pitch) in the person frame at 1.75 m."""
    arm_y = 0.245
    upper = {
        "torso": (0.0, 0.0, 1.155, 0.0),
        "neck": (0.0, 0.0, 1.46, 0.0),
        "head": (0.0, 0.0, 1.575, 0.0),
        "hair": (-0.01, 0.0, 1.705, 0.0),
        "sleeve_l": (0.0, arm_y, 1.28, 0.0),
        "sleeve_r": (0.0, -arm_y, 1.28, 0.0),
        "forearm_l": (0.0, arm_y, 0.97, 0.0),
        "forearm_r": (0.0, -arm_y, 0.97, 0.0),
    }
    if posture is Posture.ARMS_UP:
        upper["sleeve_l"] = (0.0, arm_y, 1.58, 0.0)
        upper["sleeve_r"] = (0.0, -arm_y, 1.58, 0.0)
        upper["forearm_l"] = (0.0, arm_y, 1.89, 0.0)
        upper["forearm_r"] = (0.0, -arm_y, 1.89, 0.0)
    if posture in (Posture.STANDING, Posture.ARMS_UP):
        legs = {
            "shoe_l": (0.04, 0.10, 0.04, 0.0),
            "shoe_r": (0.04, -0.10, 0.04, 0.0),
            "shin_l": (0.0, 0.10, 0.28, 0.0),
            "shin_r": (0.0, -0.10, 0.28, 0.0),
            "thigh_l": (0.0, 0.10, 0.68, 0.0),
            "thigh_r": (0.0, -0.10, 0.68, 0.0),
        }
        return {**legs, **upper}
    legs = {
        "shin_l": (-0.16, 0.10, 0.06, _HALF_PI),
        "shin_r": (-0.16, -0.10, 0.06, _HALF_PI),
        "shoe_l": (-0.40, 0.10, 0.13, _HALF_PI),
        "shoe_r": (-0.40, -0.10, 0.13, _HALF_PI),
        "thigh_l": (0.0, 0.10, 0.32, 0.0),
        "thigh_r": (0.0, -0.10, 0.32, 0.0),
    }
    dropped = {name: (x, y, z - _KNEEL_DROP, pitch) for name, (x, y, z, pitch) in upper.items()}
    if posture is Posture.KNEELING_WITH_OBJECT:
        elbow = 1.13 - _KNEEL_DROP
        dropped["forearm_l"] = (0.16, arm_y - 0.06, elbow, _HALF_PI)
        dropped["forearm_r"] = (0.16, -arm_y + 0.06, elbow, _HALF_PI)
    return {**legs, **dropped}


_LAYOUTS = {posture: _layout(posture) for posture in Posture}
# Where a held object sits in the person frame (between the hands), at 1.75 m.
HELD_OBJECT_AT = (0.36, 0.0, 1.13 - _KNEEL_DROP + 0.02)
# m from a person's centre within which they take an object the robot lets go of, when they
# are waiting to be handed one: the robot stops 0.8 m short (the paddles 0.3 m ahead of
# its centre) and its estimate of where they stand is up to 0.3 m off.
RECEIVE_REACH = 1.0
# Where it is when not held out: put away (in a bag, say), out of every camera's sight; a
# parcel carried in view beside the knees read as kneeling with an object.
PUT_AWAY_AT = (HIDDEN_AT[0] - 10.0, HIDDEN_AT[1], HIDDEN_AT[2])


@dataclass
class PersonTruth:
    """Ground truth about one person, for evaluation only."""

    name: str
    known: bool
    present: bool
    x: float
    y: float
    yaw: float
    posture: Posture
    activity: str
    holding: str | None


class Person:
    """One figure in the physics client, moved kinematically by `update`."""

    def __init__(self, client: BulletClient, spec: PersonSpec) -> None:
        self.client = client
        self.spec = spec
        self.scale = spec.height / 1.75
        self._reset = client.resetBasePositionAndOrientation
        self.parts: dict[str, int] = {}
        for name, (region, size) in _PARTS.items():
            half = [s * self.scale / 2 for s in size]
            color = getattr(spec.clothing, region)
            visual = client.createVisualShape(
                client.GEOM_BOX, halfExtents=half, rgbaColor=rgba(color)
            )
            collision = client.createCollisionShape(client.GEOM_BOX, halfExtents=half)
            self.parts[name] = client.createMultiBody(
                0.0, collision, visual, basePosition=HIDDEN_AT
            )
        self.x, self.y = spec.start
        self.yaw = spec.yaw
        self.present = spec.present
        self.posture = Posture.STANDING
        self.activity = "idle"
        self.holding: str | None = None  # what they hold out when kneeling with an object
        # What else they carry to hand over, put away; the next comes out when they kneel
        # with an object again (`set_posture`), so each kneel offers one object.
        self.carried: list[str] = []
        self.received: list[str] = []  # what they were handed, put away
        self.receiving = False  # ready to take what the robot lets go (set by the scenario)
        self._path: list[tuple[float, float]] = []
        self._speed = WALK_SPEED
        self._face: float | None = None
        self.yielding = False  # waiting for the robot to pass (set by the scenario runner)
        self._dirty = True
        self.place()

    # ------------------------------------------------------------------ motion

    def walk(self, points: list[tuple[float, float]], speed: float = WALK_SPEED) -> None:
        """Walk through `points` in order at `speed` (m/s), standing upright."""
        self._path = list(points)
        self._speed = speed
        self._face = None
        self.set_posture(Posture.STANDING)

    def face(self, yaw: float) -> None:
        """Turn on the spot to `yaw` (rad)."""
        self._path = []
        self._face = yaw

    def stop(self) -> None:
        self._path = []
        self._face = None

    @property
    def moving(self) -> bool:
        return bool(self._path) or self._face is not None

    @property
    def walking(self) -> bool:
        return bool(self._path)

    def next_waypoint(self) -> tuple[float, float] | None:
        return self._path[0] if self._path else None

    @property
    def destination(self) -> tuple[float, float] | None:
        return self._path[-1] if self._path else None

    @property
    def speed(self) -> float:
        return self._speed

    def give(self, name: str) -> None:
        """They carry `name` to hand over: in their hands if these are empty, else put away."""
        if self.holding is None:
            self.holding = name
        elif name != self.holding and name not in self.carried:
            self.carried.append(name)

    def set_posture(self, posture: Posture) -> None:
        if posture is not self.posture:
            if posture is Posture.KNEELING_WITH_OBJECT and self.holding is None and self.carried:
                self.holding = self.carried.pop(0)  # out of the bag, to offer the next one
            self.posture = posture
            self._dirty = True

    def hand_over(self) -> None:
        """What they held out has been taken: they stand up, hands empty until they kneel with
        an object again (kneeling on with nothing would read as a plain kneeling request)."""
        self.holding = None
        self.set_posture(Posture.STANDING)
        self._dirty = True

    @property
    def shown_posture(self) -> Posture:
        """The posture the figure shows: kneeling with an object and nothing left to hold out
        is plain kneeling (arms at the sides), whatever the script asked for."""
        if self.posture is Posture.KNEELING_WITH_OBJECT and self.holding is None:
            return Posture.KNEELING
        return self.posture

    def set_present(self, present: bool) -> None:
        if present != self.present:
            self.present = present
            self._dirty = True

    def teleport(self, x: float, y: float, yaw: float) -> None:
        self.x, self.y, self.yaw = x, y, yaw
        self._dirty = True

    def update(self, dt: float) -> None:
        """Advance walking or turning by `dt` seconds and re-pose the parts if anything moved.
        A person `yielding` to the robot stands where they are until it has passed."""
        if self._path and self.yielding:
            pass
        elif self._path:
            tx, ty = self._path[0]
            dx, dy = tx - self.x, ty - self.y
            distance = math.hypot(dx, dy)
            heading = math.atan2(dy, dx) if distance > 1e-9 else self.yaw
            self._turn_toward(heading, dt)
            step = self._speed * dt
            if distance <= step:
                self.x, self.y = tx, ty
                self._path.pop(0)
            else:
                self.x += dx / distance * step
                self.y += dy / distance * step
            self._dirty = True
        elif self._face is not None and self._turn_toward(self._face, dt):
            self._face = None
        if self._dirty:
            self.place()

    def _turn_toward(self, heading: float, dt: float) -> bool:
        error = wrap_angle(heading - self.yaw)
        limit = TURN_RATE * dt
        if abs(error) <= limit:
            self.yaw = heading
        else:
            self.yaw += math.copysign(limit, error)
        self._dirty = True
        return abs(error) <= limit

    # ------------------------------------------------------------------ posing

    def to_world(self, local: tuple[float, float, float]) -> tuple[float, float, float]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        x, y, z = (v * self.scale for v in local)
        return (self.x + c * x - s * y, self.y + s * x + c * y, z)

    def yaw_quaternion(self, pitch: float = 0.0) -> tuple[float, float, float, float]:
        """Quaternion (x, y, z, w) of yaw `self.yaw` then pitch `pitch` about the body's y."""
        cy, sy = math.cos(self.yaw / 2), math.sin(self.yaw / 2)
        cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
        return (-sy * sp, cy * sp, sy * cp, cy * cp)

    def place(self) -> None:
        """Reset every part's pose for the current position, heading and posture."""
        self._dirty = False
        reset = self._reset
        if not self.present:
            for i, body in enumerate(self.parts.values()):
                reset(body, (HIDDEN_AT[0] + i, HIDDEN_AT[1], HIDDEN_AT[2]), (0, 0, 0, 1))
            return
        layout = _LAYOUTS[self.shown_posture]
        upright = self.yaw_quaternion()
        pitched = self.yaw_quaternion(_HALF_PI)
        c, s, k = math.cos(self.yaw), math.sin(self.yaw), self.scale
        px, py = self.x, self.y
        for name, body in self.parts.items():
            x, y, z, pitch = layout[name]
            reset(
                body,
                (px + k * (c * x - s * y), py + k * (s * x + c * y), k * z),
                upright if pitch == 0.0 else pitched,
            )

    @property
    def holding_out(self) -> bool:
        """Whether they hold their object out (kneeling with it, in the scene)."""
        return (
            self.holding is not None
            and self.present
            and self.posture is Posture.KNEELING_WITH_OBJECT
        )

    def held_object_pose(self) -> tuple[tuple[float, float, float], tuple[float, ...]]:
        """Where the object this person holds is: held out in front when kneeling with it,
        else put away out of sight."""
        if self.holding_out:
            return self.to_world(HELD_OBJECT_AT), self.yaw_quaternion()
        return PUT_AWAY_AT, (0.0, 0.0, 0.0, 1.0)

    def truth(self) -> PersonTruth:
        return PersonTruth(
            self.spec.name,
            self.spec.known,
            self.present,
            self.x,
            self.y,
            self.yaw,
            self.shown_posture,
            self.activity,
            self.holding,
        )

    def bodies(self) -> list[int]:
        return list(self.parts.values())

    def key_points(self) -> list[tuple[float, float, float]]:
        """World points on the head, torso and legs, for in-view checks."""
        layout = _LAYOUTS[self.shown_posture]
        return [self.to_world(layout[name][:3]) for name in ("head", "torso", "thigh_l")]
