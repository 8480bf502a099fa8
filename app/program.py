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
