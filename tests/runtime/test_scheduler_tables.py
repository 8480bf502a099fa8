"""Tables IV and V of King et al. at the scheduler level: the paper's request sequences must
give exactly the paper's rows (robot action, current task, task queue)."""

from __future__ import annotations

from runtime_builders import office_program

from bnet.ir import ExpectedRow, QueuePolicy
from bnet.runtime.scheduler import Scheduler
from bnet.runtime.trace import Trace, table_rows

BINDINGS = {
    ("user1", "kneeling"): "T1", ("user1", "arms_up"): "T2",
    ("user1", "kneeling_with_object"): "T3", ("user2", "kneeling"): "T4",
    ("user2", "arms_up"): "T5", ("user2", "kneeling_with_object"): "T6",
}  # fmt: skip


def run(policy: tuple[str, ...], script: list[tuple]) -> list[ExpectedRow]:
    program = office_program()
    trace = Trace()
    scheduler = Scheduler(program.tasks, QueuePolicy(keys=policy), trace, idle="T0")
    scheduler.start(0.0)
    for time, (what, *args) in enumerate(script, start=1):
        if what == "request":
            user, posture = args
            scheduler.request(BINDINGS[user, posture], user, posture, float(time * 10))
        else:
            (task,) = args
            assert scheduler.current == task, f"script expects {task} to finish"
            scheduler.finish(float(time * 10))
    return [ExpectedRow(**row.as_expected_row_fields()) for row in table_rows(trace)]


def start(current: str) -> ExpectedRow:
    return ExpectedRow(event="start", current=current, queue=())


def req(user, posture, request, action, current, queue) -> ExpectedRow:
    return ExpectedRow(
        event="request", user=user, posture=posture, request=request, action=action,
        current=current, queue=tuple(queue),
    )  # fmt: skip


def fin(task, current, queue) -> ExpectedRow:
    return ExpectedRow(event="finish", task=task, current=current, queue=tuple(queue))


TABLE_V_ROWS = [
    start("T0"),
    req("user1", "kneeling_with_object", "T3", "switch", "T3", ["T0"]),
    req("user2", "arms_up", "T5", "continue", "T3", ["T5", "T0"]),
    req("user1", "kneeling", "T1", "continue", "T3", ["T5", "T1", "T0"]),
    # T3, interrupted, keeps its request time: it waits ahead of T5 and T1.
    req("user2", "kneeling", "T4", "switch", "T4", ["T3", "T5", "T1", "T0"]),
    req("user2", "kneeling_with_object", "T6", "continue", "T4",
        ["T6", "T3", "T5", "T1", "T0"]),
    req("user1", "arms_up", "T2", "continue", "T4", ["T6", "T2", "T3", "T5", "T1", "T0"]),
    fin("T4", "T6", ["T2", "T3", "T5", "T1", "T0"]),
    fin("T6", "T2", ["T3", "T5", "T1", "T0"]),
    fin("T2", "T3", ["T5", "T1", "T0"]),
    fin("T3", "T5", ["T1", "T0"]),
    fin("T5", "T1", ["T0"]),
    fin("T1", "T0", []),
]  # fmt: skip
"""Table V of the paper: the rows scenario 2 must give (FIFO among equal priorities)."""


def test_table_iv_priority_then_lifo() -> None:
    script = [
        ("request", "user1", "kneeling"), ("finish", "T1"),
        ("request", "user1", "kneeling_with_object"), ("request", "user1", "arms_up"),
        ("request", "user2", "kneeling"), ("finish", "T2"), ("finish", "T4"), ("finish", "T3"),
        ("request", "user2", "arms_up"), ("request", "user2", "kneeling_with_object"),
        ("request", "user1", "kneeling"), ("finish", "T6"), ("finish", "T1"), ("finish", "T5"),
    ]  # fmt: skip
    # Table IV, row by row, as printed in the paper ("NULL" is an empty queue).
    expected = [
        start("T0"),
        req("user1", "kneeling", "T1", "switch", "T1", ["T0"]),
        fin("T1", "T0", []),
        req("user1", "kneeling_with_object", "T3", "switch", "T3", ["T0"]),
        req("user1", "arms_up", "T2", "switch", "T2", ["T3", "T0"]),
        req("user2", "kneeling", "T4", "continue", "T2", ["T4", "T3", "T0"]),
        fin("T2", "T4", ["T3", "T0"]),
        fin("T4", "T3", ["T0"]),
        fin("T3", "T0", []),
        req("user2", "arms_up", "T5", "switch", "T5", ["T0"]),
        req("user2", "kneeling_with_object", "T6", "switch", "T6", ["T5", "T0"]),
        req("user1", "kneeling", "T1", "continue", "T6", ["T1", "T5", "T0"]),
        fin("T6", "T1", ["T5", "T0"]),
        fin("T1", "T5", ["T0"]),
        fin("T5", "T0", []),
    ]
    assert run(("priority", "lifo"), script) == expected


def test_table_v_priority_then_fifo() -> None:
    script = [
        ("request", "user1", "kneeling_with_object"), ("request", "user2", "arms_up"),
        ("request", "user1", "kneeling"), ("request", "user2", "kneeling"),
        ("request", "user2", "kneeling_with_object"), ("request", "user1", "arms_up"),
        ("finish", "T4"), ("finish", "T6"), ("finish", "T2"), ("finish", "T3"),
        ("finish", "T5"), ("finish", "T1"),
    ]  # fmt: skip
    expected = TABLE_V_ROWS
    assert run(("priority", "fifo"), script) == expected


def test_lifo_serves_the_latest_request_first_among_equals() -> None:
    # The same Table V requests under LIFO give a different order: this is what the policy
    # changes, so the test above cannot pass by accident of insertion order.
    script = [
        ("request", "user1", "kneeling_with_object"), ("request", "user2", "arms_up"),
        ("request", "user1", "kneeling"),
    ]  # fmt: skip
    rows = run(("priority", "lifo"), script)
    assert rows[-1].queue == ("T1", "T5", "T0")


def test_requests_for_running_or_queued_tasks_are_ignored() -> None:
    program = office_program()
    trace = Trace()
    scheduler = Scheduler(program.tasks, program.queue, trace, idle="T0")
    scheduler.start(0.0)
    scheduler.request("T3", "user1", "kneeling_with_object", 1.0)
    scheduler.request("T5", "user2", "arms_up", 2.0)
    running = scheduler.request("T3", "user1", "kneeling_with_object", 3.0)
    queued = scheduler.request("T5", "user2", "arms_up", 4.0)
    assert running.ignored == "already_running"
    assert queued.ignored == "already_queued"
    assert scheduler.current == "T3"
    assert scheduler.waiting() == ("T5",)
    assert [e.reason for e in trace if e.event == "request_ignored"] == [
        "already_running", "already_queued",
    ]  # fmt: skip


def test_table_mismatches_says_which_row_differs() -> None:
    from bnet.runtime import Trace, table_mismatches

    program = office_program()
    trace = Trace()
    scheduler = Scheduler(program.tasks, QueuePolicy(keys=("priority", "fifo")), trace, "T0")
    scheduler.start(0.0)
    scheduler.request("T1", "user1", "kneeling", 1.0)
    right = [start("T0"), req("user1", "kneeling", "T1", "switch", "T1", ["T0"])]
    assert table_mismatches(trace, right) == []
    wrong = [start("T0"), req("user1", "kneeling", "T1", "continue", "T0", ["T1"])]
    (problem,) = table_mismatches(trace, wrong)
    assert problem.startswith("row 2: expected 'user1 kneeling requests T1: continue -> T0 [T1]'")
    assert "the run gave 'user1 kneeling requests T1: switch -> T1 [T0]'" in problem
    assert table_mismatches(trace, [*right, fin("T1", "T0", [])]) == [
        "row 3: expected 'finish T1 -> T0 [empty queue]', the run ended first"
    ]
