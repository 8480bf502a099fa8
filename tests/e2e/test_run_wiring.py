"""`bnet run`'s wiring of simulator, detector and runtime: how people are ranged, and the
live status line."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bnet.app.loop.closed_loop import MAP_CLEARANCE, ClosedLoop, person_range
from bnet.app.program import load_program
from bnet.app.training.models import CameraSetup
from bnet.app.wiring.mapping import world_spec
from bnet.commands.run import _status_text
from bnet.robots.walkable import RouteField, WalkableGrid
from bnet.runtime.trace import Trace

PROGRAM = Path(__file__).with_name("errand.bnet")
OFFICE = Path(__file__).parents[2] / "tasks" / "office.bnet"


def test_the_status_names_the_task_and_its_step() -> None:
    program = load_program(PROGRAM)
    scenario = program.scenarios[0]
    world = next(w for w in program.worlds if w.name == scenario.world)
    loop = ClosedLoop(program, scenario, world, [], seed=0, camera=CameraSetup(),
                      trace=Trace(), camera_enabled=False)  # fmt: skip
    try:
        loop.tick()
        idle = loop.status()
        assert idle.current == "T0" and idle.step == "1 wander"
        loop.runtime.request_task("T1", loop.sim.time)
        loop.tick()
        busy = loop.status()
        assert busy.current == "T1" and busy.step == "1 visit(desk)"
        # The queue as the table shows it: the idle task waits behind T1.
        line = _status_text(loop, started=0.0, until=90.0)
        assert "task T1 step 1 visit(desk)  queue [T0]" in line
    finally:
        loop.close()


def test_a_person_is_ranged_by_the_camera_when_whole_by_the_laser_when_cut() -> None:
    assert person_range(3.9, True, 3.7) == 3.9  # the paper's range: feet on the floor
    assert person_range(None, True, 3.7) == 3.7  # the camera could not range them
    assert person_range(None, True, math.inf) == math.inf  # attended by bearing alone
    # Cut by the frame's bottom edge 3.36 m off: nearer than that, as the legs are ...
    assert person_range(3.36, False, 2.9) == 2.9
    # ... and a return beyond it is the wall behind a figure sliding out of the view.
    assert person_range(3.36, False, 4.45) is None
    assert person_range(3.36, False, math.inf) is None


@pytest.mark.parametrize("name", ["office", "classroom"])
def test_the_robots_map_has_a_way_to_every_target_from_everywhere(name: str) -> None:
    # The map the runtime plans its way to targets on (walls and furniture grown by the
    # robot's clearance).  In the classroom a target post before the door closed it off:
    # a robot that had followed a user out into the hallway found no way back to its target.
    world = world_spec(next(w for w in load_program(OFFICE).worlds if w.name == name))
    grid = WalkableGrid(world, clearance=MAP_CLEARANCE)
    for target in world.targets:
        cut_off = np.isinf(RouteField(grid, target.position).distance) & grid.free
        assert not cut_off.any(), f"{target.name}: {int(cut_off.sum())} free cells without a way"
