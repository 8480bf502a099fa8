"""The live views: the status line and the --gui overlay, driven by a real closed loop in a
DIRECT pybullet client (no window: the overlay's calls are watched on their way to it)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from bnet.app.live.gui import GuiOverlay, overlay_lines, overlay_text
from bnet.app.live.status import Progress, clock, status_line
from bnet.robots.readings import LaserScan
from bnet.runtime.trace import Trace, table_rows


@pytest.fixture
def loop(errand: Path):
    from bnet.app.loop.closed_loop import ClosedLoop
    from bnet.app.training.models import CameraSetup
    from bnet.compiler import compile_file

    program = compile_file(str(errand)).program
    assert program is not None
    scenario = program.scenarios[0]
    world = next(w for w in program.worlds if w.name == scenario.world)
    closed = ClosedLoop(program, scenario, world, [], seed=0, camera=CameraSetup(),
                        trace=Trace(), camera_enabled=False)  # fmt: skip
    yield closed
    closed.close()


class SpyClient:
    """Passes every call to the DIRECT client, and hands out ids for debug items as a GUI
    client would (a DIRECT one answers -1)."""

    def __init__(self, client: Any) -> None:
        self._client = client
        self.calls: list[tuple[str, tuple, dict]] = []
        self._next_id = 0

    def __getattr__(self, name: str) -> Any:
        target = getattr(self._client, name)
        if not callable(target):
            return target

        def call(*args: Any, **kwargs: Any) -> Any:
            self.calls.append((name, args, kwargs))
            result = target(*args, **kwargs)
            if name.startswith("addUserDebug"):
                replaced = kwargs.get("replaceItemUniqueId", -1)
                if replaced >= 0:
                    return replaced
                self._next_id += 1
                return self._next_id
            return result

        return call


def test_scan_heading_and_target_lines_are_where_they_point() -> None:
    angles = np.linspace(-math.pi / 2, math.pi / 2, 181)
    scan = LaserScan(0.0, angles, np.full(181, 2.0), 8.0, 0.3)
    lines = overlay_lines((1.0, 1.0, math.pi / 2), scan, (1.0, 0.0), (4.0, 5.0))
    ahead = lines[f"scan/{90 // 6}"]  # the beam straight ahead: the robot faces +y
    assert ahead.start == pytest.approx((1.0, 1.0, 0.3))
    assert ahead.end == pytest.approx((1.0, 3.0, 0.3), abs=1e-3)
    assert len([key for key in lines if key.startswith("scan/")]) == len(angles[::6])
    assert lines["heading"].end[:2] == pytest.approx((1.0, 2.0), abs=1e-3)
    assert lines["target"].end[:2] == pytest.approx((4.0, 5.0))
    idle = overlay_lines((1.0, 1.0, 0.0), None, None, None)
    assert idle["heading"].start == idle["heading"].end and idle["target"].end[:2] == (1.0, 1.0)
    assert overlay_text("T1", "1 visit(desk)", ("T0",)) == "T1 step 1 visit(desk) | queue: T0"


def test_the_overlay_follows_the_robot_and_replaces_its_items(loop) -> None:
    spy = SpyClient(loop.sim.client)
    overlay = GuiOverlay(spy)
    hidden = {args[0] for name, args, _ in spy.calls if name == "configureDebugVisualizer"}
    assert hidden == {spy.COV_ENABLE_GUI, spy.COV_ENABLE_RGB_BUFFER_PREVIEW,
                      spy.COV_ENABLE_DEPTH_BUFFER_PREVIEW,
                      spy.COV_ENABLE_SEGMENTATION_MARK_PREVIEW}  # fmt: skip
    loop.observers.append(overlay)
    ids_after = []
    for _ in range(5):
        loop.tick()
        ids_after.append(dict(overlay.items))
    assert ids_after[0] == ids_after[-1], "debug items were added, not replaced"
    assert {"heading", "target", "text"} <= set(overlay.items)
    cameras = [kwargs for name, _, kwargs in spy.calls if name == "resetDebugVisualizerCamera"]
    assert len(cameras) == 5
    pose = loop.sim.truth.robot_pose()
    assert cameras[-1]["cameraTargetPosition"][:2] == pytest.approx([pose.x, pose.y])
    assert cameras[-1]["cameraYaw"] == pytest.approx(math.degrees(pose.yaw) - 90.0)
    texts = [args[0] for name, args, _ in spy.calls if name == "addUserDebugText"]
    assert texts[-1].startswith("T0 step 1 wander | queue: -")


def test_the_status_line_shows_progress_the_bac_row_and_the_tables_queue(loop) -> None:
    for _ in range(10):
        loop.tick()
    line = status_line(loop, Progress(loop.sim.time, 90.0, wall_seconds=0.5))
    assert line.startswith("t=   1.0/90 s   1%  ETA 0:44  x 2.0  task T0 step 1 wander")
    assert "queue [-]" in line and "BAC wander " in line
    loop.runtime.request_task("T1", loop.sim.time)
    loop.tick()
    line = status_line(loop, Progress(loop.sim.time, 90.0, wall_seconds=0.6))
    last_row = table_rows(loop.runtime.trace)[-1]
    assert (last_row.current, last_row.queue) == ("T1", ("T0",))
    assert "task T1 step 1 visit(desk)" in line and "queue [T0]" in line
    assert "BAC visit(desk) " in line


def test_progress_and_eta() -> None:
    assert Progress(0.5, 90.0, 1.0).eta is None
    progress = Progress(30.0, 90.0, 10.0)
    assert (progress.fraction, progress.speed, progress.eta) == (pytest.approx(1 / 3), 3.0, 20.0)
    assert clock(125.4) == "2:05"
