"""The runs a sweep makes, and which of them a folder already holds."""

from __future__ import annotations

import json
import re
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from bnet import ir
from bnet.common.errors import BnetError, UsageError

RUNS = "runs"
DONE = "sweep-run.json"
"""Written into a run's folder last, once all its files are in: its presence means done."""

_SEEDS = re.compile(r"^\s*(\d+)\s*(?:-\s*(\d+))?\s*$")
MAX_SEED = 2**32 - 1


def parse_seeds(text: str) -> tuple[int, ...]:
    """'1-8', '3', '1,4,7' or '1-3,9' as the seeds in order, each once."""
    seeds: list[int] = []
    for part in text.split(","):
        match = _SEEDS.match(part)
        if match is None:
            raise UsageError(f"'{text}' is not a list of seeds; write for example 1-8 or 1,3,5")
        first = int(match[1])
        last = int(match[2]) if match[2] is not None else first
        if last < first or last > MAX_SEED:
            raise UsageError(f"'{part.strip()}' is not a seed range from 0 to {MAX_SEED}")
        seeds.extend(seed for seed in range(first, last + 1) if seed not in seeds)
    return tuple(seeds)


SOAK = "soak"
"""The scenario name of a sweep's soak runs: `bnet soak` picks the world's own."""


@dataclass(frozen=True, slots=True)
class RunSpec:
    scenario: str
    world: str
    seed: int
    until: float | None = None
    soak_hours: float | None = None
    """Set: a `bnet soak` of this many simulated hours in `world` (scenario `SOAK`)."""

    @property
    def name(self) -> str:
        return f"{self.scenario}-{self.world}-seed{self.seed}"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _names(text: str | None) -> list[str] | None:
    return None if text is None else [name.strip() for name in text.split(",") if name.strip()]


def plan_runs(
    program: ir.Program,
    *,
    scenarios: str | None,
    worlds: str | None,
    seeds: tuple[int, ...],
    until: float | None,
    soak_hours: float | None = None,
) -> list[RunSpec]:
    """Every (scenario, world, seed): scenarios default to all the file's, worlds to each
    scenario's own.  With `soak_hours`, a soak of that many hours per (world, seed) instead,
    worlds defaulting to all the file's."""
    known_scenarios = {scenario.name: scenario for scenario in program.scenarios}
    known_worlds = {world.name for world in program.worlds}
    if soak_hours is not None:
        if scenarios is not None or until is not None:
            raise UsageError("--soak-hours soaks each world for its hours; it takes no --scenario "
                             "or --until")  # fmt: skip
        chosen_worlds = _names(worlds) or [world.name for world in program.worlds]
        for name in chosen_worlds:
            if name not in known_worlds:
                raise UsageError(f"no world '{name}'; the file has: {', '.join(known_worlds)}")
        return [
            RunSpec(SOAK, w, seed, soak_hours=soak_hours) for w in chosen_worlds for seed in seeds
        ]
    chosen = _names(scenarios) or list(known_scenarios)
    if not chosen:
        raise BnetError(f"{program.source} declares no scenario to sweep")
    for name in chosen:
        if name not in known_scenarios:
            raise UsageError(f"no scenario '{name}'; the file has: {', '.join(known_scenarios)}")
    world_names = _names(worlds)
    for name in world_names or []:
        if name not in known_worlds:
            raise UsageError(f"no world '{name}'; the file has: {', '.join(sorted(known_worlds))}")
    return [
        RunSpec(name, world, seed, until)
        for name in chosen
        for world in (world_names or [known_scenarios[name].world])
        for seed in seeds
    ]


def run_folder(out: Path, run: RunSpec) -> Path:
    return out / RUNS / run.name


def is_done(out: Path, run: RunSpec) -> bool:
    marker = run_folder(out, run) / DONE
    if not marker.is_file():
        return False
    try:
        return json.loads(marker.read_text(encoding="utf-8")).get("run") == run.to_dict()
    except (json.JSONDecodeError, UnicodeDecodeError, AttributeError):
        return False
