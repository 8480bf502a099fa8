"""`bnet run`'s live status line says the current task and the step it is on."""

from __future__ import annotations

from pathlib import Path

from bnet.closed_loop import ClosedLoop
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
