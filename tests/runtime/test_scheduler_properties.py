"""Random request sequences against a small reference model of the paper's rules."""

from __future__ import annotations

from functools import cmp_to_key

from hypothesis import given, settings
from hypothesis import strategies as st
from runtime_builders import task

from bnet.ir import PRIORITY_RANK, QueuePolicy
from bnet.runtime.scheduler import Scheduler
from bnet.runtime.trace import EventKind, Trace

TASKS = ["A", "B", "C", "D", "E"]
POLICIES = [("priority", "fifo"), ("priority", "lifo"), ("fifo",), ("lifo",)]


class ReferenceModel:
    """The rules written plainly: a list, a comparison function, no sorting keys."""

    def __init__(self, rank: dict[str, int], policy: tuple[str, ...]) -> None:
        self.rank = rank
        self.policy = policy
        self.current: tuple[str, float, int] | None = None
        self.queue: list[tuple[str, float, int]] = []
        self.count = 0

    def compare(self, a, b) -> int:
        for key in self.policy:
            if key == "priority" and self.rank[a[0]] != self.rank[b[0]]:
                return self.rank[b[0]] - self.rank[a[0]]
            if key in ("fifo", "lifo") and a[1] != b[1]:
                earlier = -1 if a[1] < b[1] else 1
                return earlier if key == "fifo" else -earlier
        if a[2] == b[2]:
            return 0
        earlier = -1 if a[2] < b[2] else 1
        return -earlier if "lifo" in self.policy else earlier

    def order(self) -> list[str]:
        return [entry[0] for entry in sorted(self.queue, key=cmp_to_key(self.compare))]

    def request(self, name: str, time: float) -> str | None:
        if (self.current and self.current[0] == name) or any(e[0] == name for e in self.queue):
            return None
        self.count += 1
        entry = (name, time, self.count)
        if self.current is None or self.rank[name] > self.rank[self.current[0]]:
            if self.current is not None:
                self.queue.append(self.current)
            self.current = entry
            return "switch"
        self.queue.append(entry)
        return "continue"

    def finish(self) -> None:
        ordered = sorted(self.queue, key=cmp_to_key(self.compare))
        self.current = ordered[0] if ordered else None
        if ordered:
            self.queue.remove(ordered[0])


operations = st.lists(
    st.one_of(
        st.tuples(st.just("request"), st.sampled_from(TASKS), st.sampled_from([0.0, 0.5, 3.0])),
        st.tuples(st.just("finish"), st.none(), st.sampled_from([0.0, 1.0])),
    ),
    max_size=40,
)


@settings(max_examples=300, deadline=None)
@given(
    priorities=st.lists(st.sampled_from(["low", "medium", "high"]), min_size=5, max_size=5),
    policy=st.sampled_from(POLICIES),
    script=operations,
)
def test_scheduler_matches_reference_model(priorities, policy, script) -> None:
    tasks = [task(name, priority, name) for name, priority in zip(TASKS, priorities, strict=True)]
    rank = {t.id: PRIORITY_RANK[t.priority] for t in tasks}
    trace = Trace()
    scheduler = Scheduler(tasks, QueuePolicy(keys=policy), trace, idle=None)
    model = ReferenceModel(rank, policy)
    time = 0.0
    accepted: list[str] = []
    finished: list[str] = []
    scheduler.start(time)
    for what, name, step in script:
        time += step
        if what == "request":
            before = scheduler.current
            outcome = scheduler.request(name, "someone", "kneeling", time)
            expected = model.request(name, time)
            assert (outcome.action.value if outcome.action else None) == expected
            if outcome.action is not None:
                accepted.append(name)
            if outcome.action == "switch" and before is not None:
                assert rank[name] > rank[before], "preempted by a task of no higher priority"
        elif scheduler.current is not None:
            finished.append(scheduler.current)
            scheduler.finish(time)
            model.finish()
        assert scheduler.current == (model.current[0] if model.current else None)
        assert list(scheduler.waiting()) == model.order()
    # Nothing lost, nothing run twice: every accepted request is finished, current or waiting.
    outstanding = [scheduler.current] if scheduler.current else []
    outstanding += list(scheduler.waiting())
    assert sorted(finished + outstanding) == sorted(accepted)
    # Never two tasks at once: task_started and the end of a task alternate per switch.
    running: set[str] = set()
    for event in trace:
        if event.event is EventKind.TASK_STARTED:
            running.add(event.task)
        elif event.event in (EventKind.TASK_SUSPENDED, EventKind.TASK_COMPLETED):
            running.discard(event.task)
        assert len(running) <= 1


# ---------------------------------------------------------------------------- end to end

USERS = ["u1", "u2", "u3"]
ASKING = ["arms_up", "kneeling", "kneeling_with_object"]
REQUEST_AFTER, IGNORE_REQUESTER, FRAME = 0.5, 3.0, 0.1


def end_to_end_program(priorities, bindings, policy):
    from runtime_builders import behavior, chain, fusion, program, user, visible

    from bnet import ir

    targets = [f"done_{name}" for name in TASKS]
    behaviors = [behavior("explore", "space_attraction")]
    fusions = [fusion(f"F{name}", ["explore"], visible(f"done_{name}")) for name in TASKS]
    networks = [chain(f"N{name}", [f"F{name}"]) for name in TASKS]
    networks.append(chain("Nidle", ["Fidle"]))
    fusions.append(fusion("Fidle", ["explore"], ir.Const(type="bool", value=False)))
    tasks = [task(name, p, f"N{name}") for name, p in zip(TASKS, priorities, strict=True)]
    tasks.append(task("I", "low", "Nidle", idle=True))
    users = [user(u, {posture: bindings[u, posture] for posture in ASKING}) for u in USERS]
    rules = ir.Interaction(request_after=REQUEST_AFTER, ignore_requester=IGNORE_REQUESTER,
                           ignore_passerby=2.0, attention_timeout=1.0)  # fmt: skip
    return program(
        behaviors=behaviors, fusions=fusions, networks=networks, tasks=tasks, users=users,
        targets=tuple(targets), interaction=rules, queue=policy,
    )  # fmt: skip


steps = st.lists(
    st.one_of(
        st.tuples(st.just("show"), st.sampled_from(USERS), st.sampled_from(ASKING)),
        st.tuples(st.just("finish"), st.none(), st.none()),
        st.tuples(st.just("wait"), st.none(), st.none()),
    ),
    max_size=25,
)


@settings(max_examples=60, deadline=None)
@given(
    priorities=st.lists(st.sampled_from(["low", "medium", "high"]), min_size=5, max_size=5),
    choices=st.lists(st.sampled_from(TASKS), min_size=9, max_size=9),
    policy=st.sampled_from(POLICIES),
    script=steps,
)
def test_runtime_serves_posture_requests_like_the_reference_model(
    priorities, choices, policy, script
) -> None:
    """Requests made by showing postures (filter, cooldown, scheduler, network completion)
    against the reference model plus the requester-cooldown rule."""
    from runtime_builders import snapshot

    from bnet.runtime import PostureEvent, Runtime

    bindings = {(u, p): choices[3 * i + j] for i, u in enumerate(USERS)
                for j, p in enumerate(ASKING)}  # fmt: skip
    runtime = Runtime(end_to_end_program(priorities, bindings, policy))
    rank = {name: PRIORITY_RANK[p] for name, p in zip(TASKS, priorities, strict=True)}
    model = ReferenceModel(rank, policy)
    cooldown_until: dict[str, float] = {}
    targets = tuple(f"done_{name}" for name in TASKS)
    clock = [0]

    def tick(events=(), done: str | None = None) -> None:
        time = round(clock[0] * FRAME, 9)
        seen = (f"done_{done}",) if done else ()
        runtime.tick(time, snapshot(targets=targets, visible=seen), list(events))
        clock[0] += 1

    tick()
    for what, who, posture in script:
        if what == "show":
            onset = round(clock[0] * FRAME, 9)
            for _ in range(round(REQUEST_AFTER / FRAME) + 2):
                time = round(clock[0] * FRAME, 9)
                tick([PostureEvent(who, posture, time, 0.0, 2.0)])
            for _ in range(10):  # out of sight for longer than the gap tolerance
                tick()
            fired = onset + REQUEST_AFTER
            if cooldown_until.get(who, -1.0) <= fired + 1e-9:
                model.request(bindings[who, posture], fired)
                cooldown_until[who] = fired + IGNORE_REQUESTER
        elif what == "finish":
            current = runtime.current_task
            tick(done=current)
            if current != "I":
                model.finish()
        else:
            for _ in range(20):
                tick()
        expected_current = model.current[0] if model.current else "I"
        assert runtime.current_task == expected_current
        assert list(runtime.scheduler.waiting()) == model.order()
    # Nothing run twice: a task completes at most once per accepted request for it.
    for name in TASKS:
        completed = sum(1 for e in runtime.trace
                        if e.event is EventKind.TASK_COMPLETED and e.task == name)  # fmt: skip
        accepted = sum(1 for e in runtime.trace
                       if e.event is EventKind.REQUEST_RECEIVED and e.request == name)  # fmt: skip
        assert completed <= accepted
