"""The .bnet language: grammar, parser and syntax tree. Knows nothing of the compiler."""
