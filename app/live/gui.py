"""The pybullet window made worth looking at (`bnet run --gui`): the debug camera follows the
robot, pybullet's three empty preview panes and its side panel are hidden, and debug lines
show the laser scan, the fused heading and the way to the current target, with the current
task and queue written above the robot.

Each drawn item is replaced in place (`replaceItemUniqueId`), so the window holds the same
few items however long the run.  What is drawn is computed by `overlay_lines` and
`overlay_text`, apart from the calls that draw it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from bnet.robots.readings import LaserScan

from .facts import current_target, table_queue

if TYPE_CHECKING:
    from bnet.app.loop.closed_loop import ClosedLoop

SCAN_STRIDE = 6  # every 6th beam of the 181: enough to see the room's shape
HEADING_LENGTH = 1.0  # m
FOLLOW_DISTANCE = 4.0  # m from the robot
FOLLOW_PITCH = -50.0  # deg: looking down at the robot from behind
TEXT_HEIGHT = 1.4  # m above the floor

Point3 = tuple[float, float, float]
Color = tuple[float, float, float]
SCAN_COLOR: Color = (1.0, 0.2, 0.2)
HEADING_COLOR: Color = (0.1, 0.3, 1.0)
TARGET_COLOR: Color = (0.1, 0.75, 0.3)


@dataclass(frozen=True)
class Line:
    start: Point3
    end: Point3
    color: Color
    width: float = 1.0


def _on_floor(x: float, y: float, z: float) -> Point3:
    return (round(x, 4), round(y, 4), round(z, 4))


def overlay_lines(
    pose: tuple[float, float, float],
    scan: LaserScan | None,
    heading: tuple[float, float] | None,
    target: tuple[float, float] | None,
) -> dict[str, Line]:
    """The debug lines for one instant, by a key that stays the same from tick to tick:
    `scan/i` per drawn beam, `heading`, `target`.  `pose` is (x, y, yaw) in the world;
    `heading` a vector in the robot's frame; `target` a world point.  An item with nothing to
    show is a zero-length line (so that its slot is kept and nothing stale stays drawn)."""
    x, y, yaw = pose
    cos, sin = math.cos(yaw), math.sin(yaw)
    lines: dict[str, Line] = {}
    if scan is not None:
        z = scan.height
        angles = np.asarray(scan.angles)[::SCAN_STRIDE]
        ranges = np.asarray(scan.ranges)[::SCAN_STRIDE]
        for index, (angle, distance) in enumerate(zip(angles, ranges, strict=True)):
            bx, by = distance * math.cos(angle), distance * math.sin(angle)
            end = _on_floor(x + cos * bx - sin * by, y + sin * bx + cos * by, z)
            lines[f"scan/{index}"] = Line(_on_floor(x, y, z), end, SCAN_COLOR)
    origin = _on_floor(x, y, 0.45)
    if heading is not None and (heading[0] or heading[1]):
        angle = yaw + math.atan2(heading[1], heading[0])
        tip = _on_floor(
            x + HEADING_LENGTH * math.cos(angle), y + HEADING_LENGTH * math.sin(angle), 0.45
        )
        lines["heading"] = Line(origin, tip, HEADING_COLOR, 3.0)
    else:
        lines["heading"] = Line(origin, origin, HEADING_COLOR)
    goal = origin if target is None else _on_floor(target[0], target[1], 0.05)
    lines["target"] = Line(_on_floor(x, y, 0.05), goal, TARGET_COLOR, 2.0)
    return lines


def overlay_text(current: str | None, step: str | None, queue: tuple[str, ...]) -> str:
    task = current or "-"
    return f"{task}{f' step {step}' if step else ''} | queue: {', '.join(queue) or '-'}"


class GuiOverlay:
    """A `LoopObserver` that draws into the loop's pybullet window (`client`: the simulation's
    client; with a DIRECT one the calls are accepted and draw nothing)."""

    def __init__(self, client: Any) -> None:
        self.client = client
        self.items: dict[str, int] = {}
        for flag in (
            "COV_ENABLE_GUI",
            "COV_ENABLE_RGB_BUFFER_PREVIEW",
            "COV_ENABLE_DEPTH_BUFFER_PREVIEW",
            "COV_ENABLE_SEGMENTATION_MARK_PREVIEW",
        ):
            client.configureDebugVisualizer(getattr(client, flag), 0)

    def frame(self, loop: ClosedLoop, frame: object, detections: object) -> None:
        """Frames are not drawn: the window shows the scene itself."""

    def tick(self, loop: ClosedLoop) -> None:
        pose = loop.sim.truth.robot_pose()
        self.client.resetDebugVisualizerCamera(
            cameraDistance=FOLLOW_DISTANCE,
            # pybullet's yaw 0 looks along +y: behind the robot is its heading less 90 deg.
            cameraYaw=math.degrees(pose.yaw) - 90.0,
            cameraPitch=FOLLOW_PITCH,
            cameraTargetPosition=[pose.x, pose.y, 0.3],
        )
        fusion = loop.runtime.last_fusion
        target = current_target(loop)
        targets = {t.name: t.position for t in loop.world.targets}
        lines = overlay_lines(
            (pose.x, pose.y, pose.yaw),
            loop.sim.robot.laser(),
            None if fusion is None else fusion.heading,
            targets.get(target) if target else None,
        )
        for key, line in lines.items():
            self.items[key] = self.client.addUserDebugLine(
                line.start,
                line.end,
                lineColorRGB=line.color,
                lineWidth=line.width,
                replaceItemUniqueId=self.items.get(key, -1),
            )
        status = loop.status()
        queue = table_queue(status.current, status.queue, loop.runtime.idle_task)
        self.items["text"] = self.client.addUserDebugText(
            overlay_text(status.current, status.step, queue),
            [pose.x, pose.y, TEXT_HEIGHT],
            textColorRGB=[0.1, 0.1, 0.1],
            textSize=1.3,
            replaceItemUniqueId=self.items.get("text", -1),
        )
