"""A person standing against the robot, in pybullet with the camera and the detector: the
robot asks to pass, backs off, goes around her and finishes its task.  Without `GoAround`
the office's visit fusion pushes the robot into her until the task fails (300 s)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from bnet.app.loop.closed_loop import ClosedLoop
from bnet.app.program import load_program
from bnet.app.training.models import CameraSetup, ensure_models, missing_models
from bnet.runtime.trace import EventKind, Trace

PROGRAM = Path(__file__).with_name("blocked.bnet")
ANN = (1.6, 3.0)  # where she stands and where the desk is, as blocked.bnet places them
DESK = (5.0, 3.0)


@pytest.fixture(scope="module")
def run(errand_models: Path, tmp_path_factory: pytest.TempPathFactory):
    program = load_program(PROGRAM)
    camera = CameraSetup()
    assert not missing_models(program, errand_models, camera)  # errand.bnet's Ann, the same
    scenario = program.scenarios[0]
    world = next(w for w in program.worlds if w.name == scenario.world)
    truth = tmp_path_factory.mktemp("blocked") / "truth.jsonl"
    loop = ClosedLoop(program, scenario, world, ensure_models(program, errand_models, camera),
                      seed=0, camera=camera, trace=Trace(), truth_path=truth)  # fmt: skip
    try:
        loop.tick()
        loop.runtime.request_task("T1", loop.sim.time)
        while loop.sim.time < 60.0 and loop.runtime.current_task == "T1":
            loop.tick()
        pose = loop.sim.robot.pose_estimate()
    finally:
        loop.close()
    assert pose is not None
    records = [json.loads(line) for line in truth.read_text().splitlines()]
    heard = [r["event"] for r in records if r["kind"] == "robot_event"]
    return loop.runtime.trace.events, heard, (pose.x, pose.y)


def test_the_robot_asks_to_pass_then_goes_around_and_finishes(run) -> None:
    trace, heard, (x, y) = run
    kinds = [e.event for e in trace]
    assert EventKind.TASK_COMPLETED in kinds and EventKind.TASK_FAILED not in kinds
    asked = [e for e in trace if e.event is EventKind.SOUND_CUE and e.cue == "excuse_me"]
    backed = [e for e in trace if e.event is EventKind.BACKING_OUT]
    done = next(e for e in trace if e.event is EventKind.TASK_COMPLETED)
    assert asked and backed and asked[0].t < backed[0].t < done.t < 60.0
    # She was asked first: standing still, blocked_after (3 s) after the robot met her.
    assert asked[0].t < 10.0
    # The scenario heard the sound (for no one by name unless the camera knew her).
    assert [event[:2] for event in heard if event[0] == "sound"][:1] == [["sound", "excuse_me"]]
    # The robot got past her: it is beyond her, near the desk.
    assert x > ANN[0] + 1.0 and math.dist((x, y), DESK) < 1.3
