"""`bnet lsp`: a Language Server Protocol server for .bnet files (see docs/lsp.md).

It knows the language only through the compiler (diagnostics and the symbol index) and
never imports the runtime, the simulator or perception."""
