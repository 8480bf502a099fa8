"""`bnet sweep --soak-hours`: a judged soak per (world, seed) instead of scenarios."""

from __future__ import annotations

from pathlib import Path

import pytest

from bnet.app.program import load_program
from bnet.app.sweep.plan import SOAK, RunSpec, plan_runs
from bnet.app.sweep.worker import bnet_command
from bnet.common.errors import UsageError

OFFICE = Path(__file__).parents[2] / "tasks" / "office.bnet"


def test_a_soak_sweep_soaks_every_world_for_every_seed() -> None:
    program = load_program(OFFICE)
    runs = plan_runs(program, scenarios=None, worlds=None, seeds=(5, 6), until=None, soak_hours=2)
    assert [(r.scenario, r.world, r.seed, r.soak_hours) for r in runs] == [
        (SOAK, "office", 5, 2), (SOAK, "office", 6, 2),
        (SOAK, "classroom", 5, 2), (SOAK, "classroom", 6, 2),
    ]  # fmt: skip
    one = plan_runs(program, scenarios=None, worlds="classroom", seeds=(1,), until=None,
                    soak_hours=0.5)  # fmt: skip
    assert [(r.world, r.name) for r in one] == [("classroom", "soak-classroom-seed1")]


@pytest.mark.parametrize(
    ("scenarios", "worlds", "until", "message"),
    [
        ("table_iv", None, None, "takes no --scenario"),
        (None, None, 60.0, "or --until"),
        (None, "attic", None, "no world 'attic'"),
    ],
)
def test_a_soak_sweep_refuses_what_it_cannot_do(scenarios, worlds, until, message) -> None:
    program = load_program(OFFICE)
    with pytest.raises(UsageError, match=message):
        plan_runs(program, scenarios=scenarios, worlds=worlds, seeds=(1,), until=until,
                  soak_hours=1)  # fmt: skip


def test_a_soak_run_is_a_bnet_soak_and_a_scenario_run_a_checked_bnet_run() -> None:
    where = (Path("p.ir.json"), Path("models"), Path("out"))
    soak = bnet_command(RunSpec(SOAK, "office", 7, soak_hours=1.5), *where)
    assert soak[2:] == ["bnet", "soak", "p.ir.json", "--world", "office", "--hours", "1.5",
                        "--seed", "7", "--models", "models", "--out", "out", "--quiet"]  # fmt: skip
    run = bnet_command(RunSpec("table_v", "classroom", 2, until=90.0), *where)
    assert run[2:4] == ["bnet", "run"] and "--check" in run and run[-2:] == ["--until", "90.0s"]
