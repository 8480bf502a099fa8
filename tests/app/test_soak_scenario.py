"""Which scenario `bnet soak` runs: the file's population scenario for the world, or one made
from the world's users and a passer-by; and the resident-memory figures it reports."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bnet import ir
from bnet.app.judge.memory import (
    MEMORY_JSON,
    RssSampler,
    memory_figures,
    read_memory,
    resident_mb,
)
from bnet.app.program import SOAK_ASK_EVERY, SOAK_PASS_EVERY, soak_scenario
from bnet.common.errors import BnetError
from bnet.compiler import compile_file

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def office() -> ir.Program:
    program = compile_file(REPO / "tasks" / "office.bnet").program
    assert program is not None
    return program


def _world(program: ir.Program, name: str) -> ir.World:
    return next(world for world in program.worlds if world.name == name)


@pytest.mark.parametrize(
    ("world", "scenario"), [("office", "office_day"), ("classroom", "classroom_day")]
)
def test_the_files_population_scenario_for_the_world_runs_for_the_hours(office, world, scenario):
    chosen = soak_scenario(office, _world(office, world), 2.5)
    assert chosen.name == scenario and chosen.duration == 9000.0
    assert chosen.population is not None and not chosen.expected


def test_a_world_without_population_gets_its_users_and_a_passer_by(office):
    bare = ir.Program(**{**office.__dict__, "scenarios": office.scenarios[:2]})
    chosen = soak_scenario(bare, _world(bare, "classroom"), 1.0)
    assert chosen.population is not None and chosen.world == "classroom"
    habits = chosen.population.habits
    assert [(h.kind, h.person, h.every) for h in habits] == [
        ("asks", "user1", SOAK_ASK_EVERY),
        ("asks", "user2", SOAK_ASK_EVERY),
        ("passes", "visitor", SOAK_PASS_EVERY),
    ]


def test_a_world_with_nobody_cannot_be_soaked(office):
    world = _world(office, "office")
    empty = ir.World(**{**world.__dict__, "people": (), "objects": ()})
    bare = ir.Program(**{**office.__dict__, "scenarios": ()})
    with pytest.raises(BnetError, match="nobody to soak with"):
        soak_scenario(bare, empty, 1.0)


def test_resident_memory_is_read_and_summed_up(tmp_path: Path) -> None:
    assert 5.0 < resident_mb() < 100_000.0
    samples = [{"t": 0.0, "rss_mb": 100.0}, {"t": 0.0, "rss_mb": 300.0},
               {"t": 30.0, "rss_mb": 320.0}, {"t": 60.0, "rss_mb": 310.0}]  # fmt: skip
    assert memory_figures(samples) == {
        "rss_start_mb": 300.0,  # once the loop ran: building it is not growth
        "rss_end_mb": 310.0,
        "rss_growth_mb": 10.0,
        "rss_peak_mb": 320.0,
        "memory_samples": 4,
    }
    sampler = RssSampler(tmp_path, every=30.0)

    class _Loop:
        class sim:
            time = 0.0

    for now in (0.0, 10.0, 31.0, 45.0, 62.0):
        _Loop.sim.time = now
        sampler.tick(_Loop)  # type: ignore[arg-type]
    document = json.loads((tmp_path / MEMORY_JSON).read_text())
    assert [s["t"] for s in document["samples"]] == [0.0, 0.0, 31.0, 62.0]
    assert read_memory(tmp_path) == sampler.figures()
    (tmp_path / MEMORY_JSON).write_text("{not json")
    assert read_memory(tmp_path) is None
