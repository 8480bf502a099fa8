"""The office program closed-loop in a kinematic world: Table V's request scenario gives the
paper's rows, the same run gives the same trace bytes, and a run stopped half-way and
restored from its saved state gives the same remaining trace."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import pytest
from kinematic_world import Cue, Scenario, World, cues_from_ir, run_scenario
from runtime_builders import office_program
from test_scheduler_tables import TABLE_V_ROWS

from bnet.ir import ExpectedRow
from bnet.runtime import DriveConfig, EventKind, Runtime, RuntimeConfig, StateError, Trace
from bnet.runtime import table_rows as rows_of
from bnet.runtime.state import STATE_VERSION, dump_state, load_state

CONFIG = RuntimeConfig(drive=DriveConfig(max_forward=0.8))
DURATION = 420.0


def table_v_cues() -> list[Cue]:
    # Table V's request order.  Delays keep each user's requests more than ignore_requester
    # (15 s) apart, as the paper's users did; T4 interrupts T3 after its first two steps.
    return [
        Cue("at", None, "user1", "kneeling_with_object", at=20.0),
        Cue("task_started", "T3", "user2", "arms_up", delay=8.0),
        Cue("step_achieved", "T3", "user1", "kneeling", delay=2.0, path=(1,)),
        Cue("step_achieved", "T3", "user2", "kneeling", delay=12.0, path=(1,)),
        Cue("task_started", "T4", "user2", "kneeling_with_object", delay=20.0),
        Cue("task_started", "T4", "user1", "arms_up", delay=35.0),
    ]


def fresh(trace: Trace | None = None) -> tuple[Runtime, Scenario]:
    runtime = Runtime(office_program(("priority", "fifo")), config=CONFIG, trace=trace)
    scenario = Scenario(World(), table_v_cues())
    runtime.trace.subscribe(scenario.listen)
    return runtime, scenario


@pytest.fixture(scope="module")
def table_v_run() -> Runtime:
    runtime, scenario = fresh()
    run_scenario(runtime, scenario, start=0.0, stop=DURATION)
    return runtime


def test_table_v_closed_loop(table_v_run: Runtime) -> None:
    expected = TABLE_V_ROWS
    got = [ExpectedRow(**row.as_expected_row_fields()) for row in rows_of(table_v_run.trace)]
    assert got == expected


def test_interrupted_t3_resumes_with_its_remaining_steps_only(table_v_run: Runtime) -> None:
    t3 = [e for e in table_v_run.trace if e.task == "T3"]
    resumed = next(i for i, e in enumerate(t3) if e.event is EventKind.TASK_STARTED and e.reason)
    before = {e.path for e in t3[:resumed] if e.event is EventKind.STEP_ACHIEVED}
    after = [e.path for e in t3[resumed:] if e.event is EventKind.STEP_STARTED]
    assert before == {(0,), (1,)}
    assert after and not set(after) & before


def test_same_input_gives_the_same_trace_bytes(table_v_run: Runtime) -> None:
    again, scenario = fresh()
    run_scenario(again, scenario, start=0.0, stop=DURATION)
    assert again.trace.to_jsonl() == table_v_run.trace.to_jsonl()


def test_restored_run_gives_the_same_remaining_trace(table_v_run: Runtime) -> None:
    half = 150.0  # T6 runs, four tasks wait, T3 is half done
    first, scenario = fresh()
    run_scenario(first, scenario, start=0.0, stop=half)
    saved = dump_state(first)
    world_saved = copy.deepcopy(scenario)  # the simulator restores its own state

    restored, _ = fresh()
    load_state(restored, saved)
    world_saved.world.shows = list(world_saved.world.shows)
    restored.trace.subscribe(world_saved.listen)
    run_scenario(restored, world_saved, start=half, stop=DURATION)

    remaining = [e.to_json() for e in table_v_run.trace if e.t >= half]
    assert [e.to_json() for e in restored.trace] == remaining
    assert dump_state(restored) == dump_state(table_v_run)
    assert restored.state.placed_at == table_v_run.state.placed_at and restored.state.placed_at


def test_bad_states_are_refused_with_a_clear_error() -> None:
    runtime, _ = fresh()
    good = dump_state(runtime)
    with pytest.raises(StateError, match="version 99"):
        load_state(runtime, good.replace(f'"version": {STATE_VERSION}', '"version": 99'))
    with pytest.raises(StateError, match="invalid JSON"):
        load_state(runtime, good[:40])
    with pytest.raises(StateError, match="corrupt"):
        load_state(runtime, good.replace('"arrivals": 0', '"arrivals": "many"'))
    with pytest.raises(StateError, match="another program"):
        load_state(runtime, good.replace(runtime.program.source_sha256, "0" * 64))
    with pytest.raises(StateError, match="corrupt"):
        load_state(runtime, good.replace('"latched": []', '"latched": [999]', 1))


def compiled_office():
    from bnet.compiler import compile_file

    result = compile_file(Path(__file__).resolve().parents[2] / "tasks" / "office.bnet")
    if result.program is None:
        pytest.skip(f"tasks/office.bnet does not compile yet: {result.diagnostics[:1]}")
    return result.program


@pytest.mark.parametrize("name", ["table_iv"])
def test_compiled_office_program_plays_its_tables(name: str) -> None:
    """The scenario's cues, which wait only on what people perceive, give its rows (at the
    simulated robot's cruising speed: the cues' delays assume its pace)."""
    program = compiled_office()
    scenario = next(s for s in program.scenarios if s.name == name)
    world = next(w for w in program.worlds if w.name == scenario.world)
    held_by = {o.held_by: o.name for o in world.objects if o.held_by is not None}
    config = RuntimeConfig(drive=DriveConfig(max_forward=0.4))
    runtime = Runtime(dataclasses.replace(program, queue=scenario.queue), config=config)
    driver = Scenario(World(), cues_from_ir(scenario), held_by=held_by)
    runtime.trace.subscribe(driver.listen)
    run_scenario(runtime, driver, start=0.0, stop=1500.0)
    got = [ExpectedRow(**row.as_expected_row_fields()) for row in rows_of(runtime.trace)]
    assert got == list(scenario.expected)
    sounds = [(e.t, e.cue, e.user, e.request) for e in runtime.trace if e.cue]
    completed = [e for e in runtime.trace if e.event is EventKind.TASK_COMPLETED]
    requester = {e.request: e.user for e in runtime.trace if e.event.value == "request_received"}
    # Every completed task someone asked for is announced to them, as it completes.
    assert [(t, task) for t, cue, _, task in sounds if cue == "task_done"] == [
        (e.t, e.task) for e in completed
    ]
    assert all(user == requester[task] for _, cue, user, task in sounds if cue == "task_done")
    # The hand-over tasks start with their requesters long gone: the robot calls them.
    calls = [(user, task) for _, cue, user, task in sounds if cue == "calling"]
    assert ("user2", "T4") in calls and ("user1", "T1") in calls
    assert all(task in ("T1", "T3", "T4", "T6") for _, task in calls)  # a requester step
    # A task switched to on its requester's posture finds them in view: no call.
    switched = {
        e.t for e in runtime.trace if e.event.value == "request_received" and e.action == "switch"
    }
    assert not [t for t, cue, _, _ in sounds if cue == "calling" and t in switched]
