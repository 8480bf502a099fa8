"""Checks, diagnostics, the typed IR and its emitters: from syntax tree to runtime graph.

result = compile_source(text, path)   # or compile_file(path)
result.program        # bnet.ir.Program, or None if there were errors
result.diagnostics    # sorted Diagnostic records
"""

from bnet.compiler.pipeline import CompileResult, compile_file, compile_source

__all__ = ["CompileResult", "compile_file", "compile_source"]
