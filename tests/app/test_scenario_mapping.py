"""A compiled scenario becomes the simulator's: actions by kind, triggers as perceived events."""

from __future__ import annotations

import typing
from pathlib import Path

import pytest

from bnet import ir
from bnet.app.wiring.mapping import scenario_spec
from bnet.common.errors import BnetError
from bnet.compiler import compile_file
from bnet.robots import scenario as sim

GOLDEN = Path(__file__).parents[1] / "golden" / "valid" / "scenario.bnet"


def test_every_ir_action_has_a_simulator_action_of_its_kind() -> None:
    union = typing.get_args(typing.get_args(ir.Action)[0])
    kinds = {record.__dataclass_fields__["kind"].default for record in union}
    assert kinds == set(sim.ACTIONS)


def test_a_compiled_scenario_maps_every_action_and_trigger() -> None:
    program = compile_file(GOLDEN).program
    assert program is not None
    spec = scenario_spec(next(s for s in program.scenarios if s.name == "every_kind"))
    first, second, third, *_rest, last = spec.cues
    assert first.actions == (
        sim.Approach(1.5),
        sim.FaceRobot(),
        sim.ShowPosture(sim.Posture.KNEELING, 3.0),
        sim.Leave(),
    )
    assert second.actions[:2] == (sim.Appear((8.0, 4.0)), sim.WalkTo(((6.0, 4.0),)))
    assert second.actions[-1] == sim.Leave((8.0, 0.0))
    assert third.trigger == sim.On((("sound", "request_received", "ann"),))
    assert last.trigger == sim.On((("at", "spot"), ("sound", "request_received", "ann")), delay=3.0)


def test_a_posture_the_simulator_cannot_show_is_a_clear_error() -> None:
    scenario = ir.Scenario(
        name="odd",
        title="odd",
        world="room",
        queue=ir.QueuePolicy(keys=("priority", "fifo")),
        duration=None,
        cues=(
            ir.Cue(
                trigger=ir.AtTime(time=0.0),
                person="ann",
                actions=(ir.Show(posture="waving", duration=1.0),),
            ),
        ),
        expected=(),
    )
    with pytest.raises(BnetError, match=r"scenario 'odd'.*'waving' cannot be shown"):
        scenario_spec(scenario)
