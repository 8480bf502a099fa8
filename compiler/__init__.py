"""Checks, diagnostics, the typed IR and its emitters: from syntax tree to runtime graph."""
