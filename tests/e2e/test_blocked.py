"""A person against the robot, in pybullet with the camera and the detector.  One who does
not step aside (kneeling there: the person model keeps someone asking where they are): the
robot asks to pass, backs off, goes around her and finishes its task; without `GoAround`
the office's visit fusion pushes it into her until the task fails (300 s).  One who only
stands there makes way when asked, and the robot drives on without backing off."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bnet.app.loop.closed_loop import ClosedLoop
from bnet.app.program import load_program
from bnet.app.training.models import CameraSetup, ensure_models, missing_models
from bnet.runtime.trace import EventKind, Trace, TraceEvent

PROGRAM = Path(__file__).with_name("blocked.bnet")
ANN = (1.6, 3.0)  # where she stands and where the desk is, as blocked.bnet places them
DESK = (5.0, 3.0)
UNTIL = 60.0


@dataclass
class Outcome:
    trace: list[TraceEvent]
    heard: list[list[Any]]
    """Every robot sound the simulated people perceived, as `["sound", cue, user]`."""
    truth: list[dict[str, Any]]
    where: tuple[float, float]
    """The robot's position (its pose estimate) at the end."""

    def of(self, kind: EventKind) -> list[TraceEvent]:
        return [e for e in self.trace if e.event is kind]


def run(scenario_name: str, models: Path, truth: Path) -> Outcome:
    """T1 requested at the start; run until it ends or UNTIL."""
    program = load_program(PROGRAM)
    camera = CameraSetup()
    assert not missing_models(program, models, camera)  # errand.bnet's Ann, the same
    scenario = next(s for s in program.scenarios if s.name == scenario_name)
    world = next(w for w in program.worlds if w.name == scenario.world)
    loop = ClosedLoop(program, scenario, world, ensure_models(program, models, camera),
                      seed=0, camera=camera, trace=Trace(), truth_path=truth)  # fmt: skip
    try:
        loop.tick()
        loop.runtime.request_task("T1", loop.sim.time)
        while loop.sim.time < UNTIL and loop.runtime.current_task == "T1":
            loop.tick()
        pose = loop.sim.robot.pose_estimate()
    finally:
        loop.close()
    assert pose is not None
    records = [json.loads(line) for line in truth.read_text().splitlines()]
    heard = [r["event"] for r in records if r["kind"] == "perceived" and r["event"][0] == "sound"]
    return Outcome(loop.runtime.trace.events, heard, records, (pose.x, pose.y))


def test_a_person_who_does_not_step_aside_is_asked_then_gone_around(
    errand_models: Path, tmp_path: Path
) -> None:
    outcome = run("blocked", errand_models, tmp_path / "truth.jsonl")
    assert not outcome.of(EventKind.TASK_FAILED)
    done = outcome.of(EventKind.TASK_COMPLETED)
    asked = [e for e in outcome.of(EventKind.SOUND_CUE) if e.cue == "excuse_me"]
    backed = outcome.of(EventKind.BACKING_OUT)
    # Asked first, blocked_after (3 s) after the robot met her; then backed off, went on.
    assert asked and backed and done
    assert asked[0].t < 10.0 and asked[0].t < backed[0].t < done[0].t < UNTIL
    assert backed[0].detail == "blocked for 6 s"
    # She heard it (for no one by name: too near for the camera to know her) and stayed.
    assert ["sound", "excuse_me", None] in outcome.heard
    assert not [r for r in outcome.truth if r["kind"] == "making_way"]
    # The robot got past her: beyond her, near the desk.
    assert outcome.where[0] > ANN[0] + 1.0 and math.dist(outcome.where, DESK) < 1.3


def test_a_person_who_makes_way_when_asked_lets_the_robot_drive_on(
    errand_models: Path, tmp_path: Path
) -> None:
    outcome = run("makes_way", errand_models, tmp_path / "truth.jsonl")
    asked = [e for e in outcome.of(EventKind.SOUND_CUE) if e.cue == "excuse_me"]
    assert len(asked) == 1 and ["sound", "excuse_me", None] in outcome.heard
    assert [r["kind"] for r in outcome.truth if r["kind"] == "making_way"] == ["making_way"]
    assert not outcome.of(EventKind.BACKING_OUT)  # the way cleared while it waited
    done = outcome.of(EventKind.TASK_COMPLETED)
    assert done and done[0].t < asked[0].t + 20.0
    assert math.dist(outcome.where, DESK) < 1.3
