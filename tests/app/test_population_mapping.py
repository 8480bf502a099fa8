"""The IR's population to the simulator's: users' postures from their bindings, the tasks
that hand them something, and the cues drawn from the run's seed."""

from __future__ import annotations

from pathlib import Path

import pytest

from bnet.app.wiring.mapping import population_spec, scenario_spec
from bnet.compiler import compile_file
from bnet.robots import Posture, Receive
from bnet.robots.population import Asking, Passing, Standing

OFFICE = Path(__file__).resolve().parents[2] / "tasks" / "office.bnet"


@pytest.fixture(scope="module")
def program():
    result = compile_file(OFFICE)
    assert result.program is not None
    return result.program


def _scenario(program, name: str):
    return next(s for s in program.scenarios if s.name == name)


def test_office_declares_a_population_for_each_world_after_the_paper_scenarios(program):
    assert program.default_scenario == "table_iv"
    worlds = {s.world for s in program.scenarios if s.population is not None}
    assert worlds == {"office", "classroom"}
    assert all(not s.expected for s in program.scenarios if s.population is not None)


def test_users_ask_with_their_postures_and_wait_for_what_is_handed_to_them(program):
    scenario = _scenario(program, "office_day")
    world = next(w for w in program.worlds if w.name == "office")
    habits = population_spec(scenario, program, world).habits
    asking = {h.person: h for h in habits if isinstance(h, Asking)}
    assert set(asking) == {"user1", "user2"}
    assert set(asking["user1"].postures) == {
        Posture.KNEELING,
        Posture.ARMS_UP,
        Posture.KNEELING_WITH_OBJECT,
    }
    # T1 and T4 (each user's kneeling) hand them an object: drop_object's `drop`.
    assert asking["user1"].receives == {Posture.KNEELING}
    assert asking["user2"].receives == {Posture.KNEELING}
    assert any(isinstance(h, Passing) and h.person == "visitor" for h in habits)
    assert any(isinstance(h, Standing) and h.person == "visitor" for h in habits)


def test_the_cues_are_drawn_from_the_seed(program):
    scenario = _scenario(program, "office_day")
    world = next(w for w in program.worlds if w.name == "office")
    first = scenario_spec(scenario, program=program, world=world, seed=3)
    again = scenario_spec(scenario, program=program, world=world, seed=3)
    other = scenario_spec(scenario, program=program, world=world, seed=4)
    assert first == again and first != other
    assert first.listening and len(first.cues) > 10
    assert all(cue.trigger.time < 3600.0 for cue in first.cues)
    kneels = [
        c for c in first.cues if c.person == "user1" and c.actions[1].posture is Posture.KNEELING
    ]
    assert kneels and all(any(isinstance(a, Receive) for a in c.actions) for c in kneels)


def test_a_scenario_without_population_keeps_only_its_cues(program):
    scenario = _scenario(program, "table_iv")
    world = next(w for w in program.worlds if w.name == "office")
    spec = scenario_spec(scenario, program=program, world=world, seed=3)
    assert len(spec.cues) == len(scenario.cues)
