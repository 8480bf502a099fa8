"""Loading a program to run: a .bnet file through the compiler, or an IR file it wrote."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from bnet import ir
from bnet.common.errors import BnetError
from bnet.compiler import CompileResult, compile_file


class ProgramNotCompiled(BnetError):
    """The .bnet file has errors; `result` holds its diagnostics for printing."""

    def __init__(self, result: CompileResult, path: str) -> None:
        super().__init__(f"{path} has errors", path=path)
        self.result = result


def load_program(path: str | Path) -> ir.Program:
    """The IR of a .bnet file (compiled now) or of an IR JSON file written by bnet compile.

    Raises ProgramNotCompiled for a .bnet with errors and BnetError for an IR file that is
    unreadable, foreign, of another version, malformed or breaking a rule of the compiler."""
    path = Path(path)
    if path.suffix == ".json":
        try:
            return ir.load(path)
        except OSError as error:
            raise BnetError(f"cannot read the IR file: {error.strerror}", path=path) from None
        except ir.IRError as error:  # bnet.ir knows nothing of BnetError: converted here
            raise BnetError(str(error)) from None
    result = compile_file(path)
    if result.program is None:
        raise ProgramNotCompiled(result, str(path))
    return result.program


def check_runnable(program: ir.Program, scenario: ir.Scenario, world: ir.World) -> None:
    """Raise the BnetError that running `scenario` in `world` would end in at its start (a
    bad BAC table or schema in a hand-edited IR, a world the simulator cannot build), so
    that a command can refuse the run before training models or making its folder.  It
    builds what the closed loop builds first, without the simulator."""
    from bnet.app.wiring.mapping import scenario_spec, world_spec
    from bnet.robots.scenario import validate_scenario
    from bnet.robots.specs import validate_world
    from bnet.runtime.runtime import Runtime

    Runtime(replace(program, queue=scenario.queue))
    spec = world_spec(world)
    validate_world(spec)
    validate_scenario(scenario_spec(scenario, program=program, world=world), spec)


# A soak of a world whose file declares no population for it: each user asks this often, and
# the world's first person who is no user crosses this often.
SOAK_ASK_EVERY = 360.0  # s
SOAK_PASS_EVERY = 600.0  # s


def soak_scenario(program: ir.Program, world: ir.World, hours: float) -> ir.Scenario:
    """The free-timing scenario `bnet soak` runs in `world` for `hours`: the program's first
    population scenario of that world, or else one made from the world's users at the default
    rates plus one passer-by (the first person who is not a user, if the world has one)."""
    from bnet.compiler.scenarios import ASK_HOLD, HABIT_DISTANCE

    duration = hours * 3600.0
    for scenario in program.scenarios:
        if scenario.population is not None and scenario.world == world.name:
            return replace(scenario, duration=duration)
    habits: list[ir.Habit] = [
        ir.Asks(person=person.name, every=SOAK_ASK_EVERY, hold=ASK_HOLD, distance=HABIT_DISTANCE)
        for person in world.people
        if person.user is not None
    ]
    strangers = [person.name for person in world.people if person.user is None]
    if strangers:
        habits.append(ir.Passes(person=strangers[0], every=SOAK_PASS_EVERY))
    if not habits:
        raise BnetError(
            f"world '{world.name}' has nobody to soak with: no user and no other person",
            hint="place the program's users in the world: person user1 (x, y)",
        )
    return ir.Scenario(
        name=f"soak_{world.name}",
        title=f"Soak: {world.name}'s people at the default rates",
        world=world.name,
        queue=program.queue,
        duration=duration,
        cues=(),
        expected=(),
        population=ir.Population(habits=tuple(habits)),
    )
