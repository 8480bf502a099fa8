"""Programs as deep as they are long compile without overflowing Python's stack.

A chain of thousands of steps, networks nested thousands deep and a long chain of imports
are each walked iteratively by the compiler: `bnet lint` and `bnet compile`, run as
processes, end with exit 0 or 1 and a diagnostic, never with "internal error" (exit 3).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from stress_programs import PRELUDE as HEAD

# Without the W102 silencing: the positions below are counted from this head.
PRELUDE = HEAD.replace("# bnet: allow-file W102\n", "") + "target t0, t1, t2\n"

STEPS = 5000


def bnet(*argv: str | Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bnet", *map(str, argv)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=300,
    )


def assert_clean_exit(result: subprocess.CompletedProcess[str], code: int) -> None:
    output = result.stdout + result.stderr
    assert "internal error" not in output
    assert "Traceback" not in output
    assert result.returncode == code, output[-2000:]


def chain(count: int) -> str:
    return " -> ".join(f"visit(t{index % 3})" for index in range(count))


def test_a_chain_of_5000_steps_in_a_network_and_in_a_task_compiles(tmp_path: Path) -> None:
    source = tmp_path / "long.bnet"
    source.write_text(
        PRELUDE
        + f"network tour {{\n    {chain(STEPS)}\n}}\n"
        + f"task T1 {{\n    priority high\n    tour -> {chain(STEPS)}\n}}\n",
        encoding="utf-8",
    )
    assert_clean_exit(bnet("lint", source, cwd=tmp_path), 0)
    assert_clean_exit(bnet("compile", source, "-o", tmp_path / "long.ir.json", cwd=tmp_path), 0)
    assert (tmp_path / "long.ir.json").stat().st_size > 0


def test_a_cycle_through_5000_steps_is_a_diagnostic(tmp_path: Path) -> None:
    source = tmp_path / "cycle.bnet"
    source.write_text(
        PRELUDE
        + "task T1 {\n    priority high\n    node first = visit(t0)\n"
        + f"    first -> {chain(STEPS)} -> first\n}}\n",
        encoding="utf-8",
    )
    result = bnet("lint", source, cwd=tmp_path)
    assert_clean_exit(result, 1)
    output = result.stdout + result.stderr
    assert "cycle.bnet:21:6: error[E501]" in output
    assert output.count("error[") == 1


def test_networks_nested_5000_deep_compile(tmp_path: Path) -> None:
    nested = ["network n0 { visit(t0) }"]
    nested += [f"network n{index} {{ n{index - 1} }}" for index in range(1, STEPS)]
    source = tmp_path / "nested.bnet"
    source.write_text(
        PRELUDE + "\n".join(nested) + f"\ntask T1 {{ priority high n{STEPS - 1} }}\n",
        encoding="utf-8",
    )
    assert_clean_exit(bnet("lint", source, cwd=tmp_path), 0)
    assert_clean_exit(bnet("compile", source, "-o", tmp_path / "nested.ir.json", cwd=tmp_path), 0)


def test_networks_containing_each_other_through_a_long_loop_are_reported(tmp_path: Path) -> None:
    count = 300
    nested = [f"network n{index} {{ n{(index + 1) % count} }}" for index in range(count)]
    source = tmp_path / "loop.bnet"
    source.write_text(
        PRELUDE + "\n".join(nested) + "\ntask T1 { priority high n0 }\n", encoding="utf-8"
    )
    result = bnet("lint", source, cwd=tmp_path)
    assert_clean_exit(result, 1)
    output = result.stdout + result.stderr
    assert output.count("error[E504]") == count
    assert "n0 contains n1 contains n2" in output


def test_a_chain_of_2000_imports_loads(tmp_path: Path) -> None:
    count = 2000
    for index in range(count):
        line = f'import "m{index + 1}.bnet" as m{index + 1}\n' if index < count - 1 else ""
        (tmp_path / f"m{index}.bnet").write_text(line + f"target t{index}\n", encoding="utf-8")
    # An absolute main path: its imports are found beside it, whatever the working folder.
    result = bnet("lint", tmp_path / "m0.bnet", cwd=Path(__file__).parent)
    assert_clean_exit(result, 0)
    assert "error[" not in result.stdout + result.stderr


def predicates(lines: list[str]) -> str:
    return (
        PRELUDE.replace("from std import", "from std import distance_to,")
        + "\n".join(lines)
        + "\nbehavior go = goal_attraction(goal: t0) when last(t0)\n"
        + "fusion trip { uses go weights { default: 1.0 } goal near(t0, 1 m) }\n"
        + "task T1 { priority high trip }\n"
    )


def test_predicates_chained_5000_deep_are_refused_not_overflowed(tmp_path: Path) -> None:
    chain = ["predicate p0(t: target) = distance_to(t) <= 1 m"]
    chain += [
        f"predicate p{index}(t: target) = p{index - 1}(t) and distance_to(t) < 2 m"
        for index in range(1, STEPS)
    ]
    chain.append(f"predicate last(t: target) = p{STEPS - 1}(t)")
    source = tmp_path / "chain.bnet"
    source.write_text(predicates(chain), encoding="utf-8")
    for command in (("lint", source), ("compile", source, "-o", tmp_path / "chain.ir.json")):
        result = bnet(*command, cwd=tmp_path)
        assert_clean_exit(result, 1)
        output = result.stdout + result.stderr
        # p0 is two levels deep and each predicate adds one: p99 is the first past 100.
        assert "error[E307]: predicate 'p99' nests 101 levels deep" in output
        assert output.count("error[") == 1
    assert not (tmp_path / "chain.ir.json").exists()


def test_predicates_chained_within_the_limit_compile(tmp_path: Path) -> None:
    chain = ["predicate p0(t: target) = distance_to(t) <= 1 m"]
    chain += [
        f"predicate p{index}(t: target) = p{index - 1}(t) and distance_to(t) < 2 m"
        for index in range(1, 98)
    ]
    chain.append("predicate last(t: target) = p97(t)")
    source = tmp_path / "chain.bnet"
    source.write_text(predicates(chain), encoding="utf-8")
    assert_clean_exit(bnet("compile", source, "-o", tmp_path / "chain.ir.json", cwd=tmp_path), 0)


def test_a_predicate_that_uses_itself_is_reported(tmp_path: Path) -> None:
    loop = [
        "predicate p0(t: target) = p1(t) and distance_to(t) <= 1 m",
        "predicate p1(t: target) = not p0(t)",
        "predicate last(t: target) = p0(t)",
    ]
    source = tmp_path / "loop.bnet"
    source.write_text(predicates(loop), encoding="utf-8")
    result = bnet("compile", source, "-o", tmp_path / "loop.ir.json", cwd=tmp_path)
    assert_clean_exit(result, 1)
    output = result.stdout + result.stderr
    assert "loop.bnet:21:11: error[E307]: predicate 'p0' uses itself" in output
    assert "note: p0 uses p1 uses p0" in output
    assert "predicate 'p1' uses itself" in output
    assert "predicate 'last'" not in output
