"""`bnet run`'s wiring of simulator, detector and runtime: how people are ranged, and the
live status line."""

from __future__ import annotations

import math
from pathlib import Path

from bnet.closed_loop import ClosedLoop, person_range
from bnet.commands.run import _status_text
from bnet.models import CameraSetup
from bnet.program import load_program
from bnet.runtime.trace import Trace

PROGRAM = Path(__file__).with_name("errand.bnet")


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
        assert "task T1 step 1 visit(desk)  queue [-]" in _status_text(loop, started=0.0)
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
