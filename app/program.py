"""Loading a program to run: a .bnet file through the compiler, or an IR file it wrote."""

from __future__ import annotations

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
