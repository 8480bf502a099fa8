# The checks CI runs (ruff check, ruff format, mypy, bnet fmt), before each commit:
# `pip install pre-commit && pre-commit install`.
# Local hooks use the tools of the project's own environment (`pip install -e '.[test]'`),
# so the versions are the ones CI pins and nothing is fetched.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format --check
        entry: ruff format --check --force-exclude
        language: system
        types: [python]
      - id: mypy
        name: mypy (.ci/typecheck)
        entry: bash .ci/typecheck
        language: system
        types: [python]
        pass_filenames: false
      - id: bnet-fmt
        name: bnet fmt --check
        entry: bnet fmt --check
        language: system
        files: ^(tasks|tests/golden/valid)/.*\.bnet$
