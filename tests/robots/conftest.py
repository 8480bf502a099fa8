"""The `make_sim` fixture: simulations that are closed after each test."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import pytest
from robots_helpers import quiet_config

from bnet.robots import RobotConfig, Simulation, WorldSpec


@pytest.fixture
def make_sim() -> Iterator[Callable[..., Simulation]]:
    made: list[Simulation] = []

    def build(world: WorldSpec, config: RobotConfig | None = None, **kwargs: object) -> Simulation:
        sim = Simulation(world, config or quiet_config(), **kwargs)  # type: ignore[arg-type]
        made.append(sim)
        return sim

    yield build
    for sim in made:
        sim.close()
