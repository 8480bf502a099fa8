"""Behavior network semantics (section IV.B) on hand-built snapshots: tick, then assert
statuses.  Fusions here are one-behavior "go to target" primitives so the goals are easy
to drive: near(t, 1.0 m) is made true by putting the target 0.5 m away."""

from __future__ import annotations

from runtime_builders import (
    all_of,
    behavior,
    chain,
    flag,
    fusion,
    near,
    node,
    not_,
    office_program,
    program,
    snapshot,
    task,
    user,
    visible,
)

from bnet import ir
from bnet.runtime import EventKind, GripperCommand, PostureEvent, Runtime, RuntimeConfig

NEAR, FAR = 0.5, 5.0


def base_parts():
    behaviors = [behavior(f"seek({t})", "goal_attraction", visible(t), goal=t)
                 for t in ("target1", "target2", "target3")]  # fmt: skip
    behaviors.append(behavior("grab", "pick_up", flag("object_in_reach")))
    fusions = [fusion(f"at{k}", [f"seek(target{k})"], near(f"target{k}", 1.0)) for k in (1, 2, 3)]
    fusions.append(fusion("hold", ["grab"], flag("holding")))
    return behaviors, fusions


def make(networks, tasks=None, config=None) -> Runtime:
    behaviors, fusions = base_parts()
    tasks = tasks or [task("T", "medium", networks[-1].id)]
    prog = program(behaviors=behaviors, fusions=fusions, networks=networks, tasks=tasks)
    return Runtime(prog, config=config)


def at(*near_targets: str, holding: bool = False):
    return snapshot({t: NEAR for t in near_targets}, holding=holding)


def statuses(runtime: Runtime, task_id: str = "T") -> dict[tuple[int, ...], str]:
    return runtime.step_statuses(task_id)


def events(runtime: Runtime, kind: EventKind, task_id: str = "T") -> list[tuple[int, ...]]:
    return [e.path for e in runtime.trace if e.event is kind and e.task == task_id]


def started(runtime: Runtime, task_id: str = "T") -> list[tuple[int, ...]]:
    return events(runtime, EventKind.STEP_STARTED, task_id)


def test_ordering_link_is_latched() -> None:
    rt = make([chain("N", ["at1", "at2"])])
    rt.request_task("T", 0.0)
    rt.tick(0.0, at())
    assert statuses(rt) == {(): "active", (0,): "active", (1,): "waiting"}
    rt.tick(0.1, at("target1"))
    assert statuses(rt)[(0,)] == "achieved" and statuses(rt)[(1,)] == "active"
    rt.tick(0.2, at())  # the robot leaves target 1: what was done stays done
    assert statuses(rt)[(0,)] == "achieved" and statuses(rt)[(1,)] == "active"
    rt.tick(0.3, at("target2"))
    assert rt.task_status("T") == "completed"
    assert [e.task for e in rt.trace if e.event is EventKind.TASK_COMPLETED] == ["T"]


def test_a_goal_achieved_by_luck_is_not_redone() -> None:
    rt = make([chain("N", ["at1", "at2", "at3"])])
    rt.request_task("T", 0.0)
    rt.tick(0.0, at("target2"))  # step 1's goal holds, but step 0 comes first
    assert statuses(rt)[(0,)] == "active" and statuses(rt)[(1,)] == "waiting"
    rt.tick(0.1, at("target1", "target2"))
    assert statuses(rt)[(1,)] == "achieved" and statuses(rt)[(2,)] == "active"
    assert (1,) not in started(rt)  # it was never executed
    assert events(rt, EventKind.STEP_ACHIEVED) == [(0,), (1,)]


def link_network(kind: str) -> ir.Network:
    """hold =kind=> at2 and at1 -> at2: at2 cannot start before at1, so `kind`'s behaviour
    before and after at2 starts can both be observed."""
    return ir.Network(
        id="N",
        nodes=(node(0, "hold"), node(1, "at1"), node(2, "at2")),
        links=(
            ir.Link(source=0, target=2, kind=kind),
            ir.Link(source=1, target=2, kind="ordering"),
        ),
    )


def test_enabling_link_must_hold_when_the_node_starts_only() -> None:
    rt = make([link_network("enabling")])
    rt.request_task("T", 0.0)
    rt.tick(0.0, at(holding=True))
    assert statuses(rt)[(0,)] == "achieved" and statuses(rt)[(2,)] == "waiting"
    rt.tick(0.1, at(holding=False))  # undone before at2 could start: hold must run again
    assert statuses(rt)[(0,)] == "active"
    assert events(rt, EventKind.STEP_UNDONE) == [(0,)]
    rt.tick(0.2, at("target1", holding=True))
    assert statuses(rt)[(2,)] == "active"
    rt.tick(0.3, at(holding=False))  # once started, the enabling condition no longer matters
    assert statuses(rt)[(0,)] == "achieved" and statuses(rt)[(2,)] == "active"
    assert events(rt, EventKind.STEP_UNDONE) == [(0,)]


def test_permanent_link_must_hold_throughout() -> None:
    rt = make([link_network("permanent")])
    rt.request_task("T", 0.0)
    rt.tick(0.0, at("target1", holding=True))
    assert statuses(rt)[(2,)] == "active"
    rt.tick(0.1, at(holding=False))  # the object is dropped on the way
    assert statuses(rt)[(0,)] == "active" and statuses(rt)[(2,)] == "waiting"
    assert events(rt, EventKind.STEP_UNDONE) == [(0,)]
    rt.tick(0.2, at(holding=True))
    assert statuses(rt)[(0,)] == "achieved" and statuses(rt)[(2,)] == "active"
    assert started(rt).count((2,)) == 2  # at2 ran again after the undo


def test_permanent_link_stops_mattering_once_the_dependent_step_is_done() -> None:
    rt = make([chain("N", ["hold", "at3", "at2"], ["permanent", "ordering"])])
    rt.request_task("T", 0.0)
    rt.tick(0.0, at(holding=True))
    rt.tick(0.1, at("target3", holding=True))
    assert statuses(rt)[(1,)] == "achieved"
    rt.tick(0.2, at(holding=False))
    assert statuses(rt)[(0,)] == "achieved" and statuses(rt)[(2,)] == "active"


def test_the_same_fusion_twice_in_a_sequence_is_two_steps() -> None:
    rt = make([chain("N", ["at3", "at2", "at3"])])
    rt.request_task("T", 0.0)
    rt.tick(0.0, at("target3"))
    assert statuses(rt) == {(): "active", (0,): "achieved", (1,): "active", (2,): "waiting"}
    rt.tick(0.1, at("target2"))
    assert statuses(rt)[(2,)] == "active"
    rt.tick(0.2, at())
    assert rt.task_status("T") == "running"
    rt.tick(0.3, at("target3"))
    assert rt.task_status("T") != "running"


def test_two_tasks_sharing_a_network_do_not_share_progress() -> None:
    net = chain("N", ["at1", "at2"])
    rt = make([net], tasks=[task("A", "medium", "N"), task("B", "high", "N")])
    rt.request_task("A", 0.0)
    rt.tick(0.0, at("target1"))
    rt.tick(0.1, at())
    assert statuses(rt, "A")[(0,)] == "achieved"
    rt.request_task("B", 0.2)
    rt.tick(0.2, at())
    assert rt.current_task == "B"
    assert statuses(rt, "B")[(0,)] == "active"
    assert statuses(rt, "A") == {(): "disabled", (0,): "achieved", (1,): "disabled"}


def nested_runtime() -> Runtime:
    inner = chain("inner", ["at1", "at2"])
    middle = chain("middle", [("network", "inner"), "at3"])
    top = chain("top", ["hold", ("network", "middle")])
    return make([inner, middle, top],
                tasks=[task("T", "medium", "top"), task("H", "high", "inner")])  # fmt: skip


def test_nested_networks_three_levels_deep() -> None:
    rt = nested_runtime()
    rt.request_task("T", 0.0)
    rt.tick(0.0, at())
    assert statuses(rt) == {
        (): "active", (0,): "active", (1,): "waiting", (1, 0): "disabled",
        (1, 0, 0): "disabled", (1, 0, 1): "disabled", (1, 1): "disabled",
    }  # fmt: skip
    rt.tick(0.1, at(holding=True))
    s = statuses(rt)
    assert [s[(1,)], s[(1, 0)], s[(1, 0, 0)]] == ["active"] * 3 and s[(1, 1)] == "waiting"
    rt.tick(0.2, at("target1", holding=True))
    assert statuses(rt)[(1, 0, 0)] == "achieved" and statuses(rt)[(1, 0, 1)] == "active"
    rt.tick(0.3, at("target2", holding=True))
    assert statuses(rt)[(1, 0)] == "achieved" and statuses(rt)[(1, 1)] == "active"
    rt.tick(0.4, at("target3", holding=True))
    assert [e.task for e in rt.trace if e.event is EventKind.TASK_COMPLETED] == ["T"]


def test_deactivating_a_network_disables_everything_below_and_keeps_latches() -> None:
    rt = nested_runtime()
    rt.request_task("T", 0.0)
    rt.tick(0.0, at(holding=True))
    rt.tick(0.1, at("target1", holding=True))
    rt.request_task("H", 0.2)  # a higher-priority task interrupts mid-step
    rt.tick(0.2, at(holding=True))
    assert rt.current_task == "H"
    s = statuses(rt)
    assert "active" not in s.values()
    assert s[(0,)] == "achieved" and s[(1, 0, 0)] == "achieved"
    rt.tick(0.3, at("target1", holding=True))
    rt.tick(0.4, at("target2", holding=True))  # H done: T resumes where it was
    assert rt.current_task == "T"
    assert statuses(rt)[(1, 0)] == "achieved"  # target 2 reached while T was suspended
    assert statuses(rt)[(1, 1)] == "active"


def test_explicit_network_goal_ends_the_task_when_it_holds() -> None:
    net = ir.Network(id="N", nodes=(node(0, "at1"), node(1, "at2")),
                     links=(ir.Link(source=0, target=1, kind="ordering"),),
                     goal=near("target3", 1.0))  # fmt: skip
    rt = make([net])
    rt.request_task("T", 0.0)
    rt.tick(0.0, at())
    assert rt.current_task == "T"
    rt.tick(0.1, at("target3"))
    assert rt.current_task != "T"
    assert events(rt, EventKind.STEP_ACHIEVED) == []


def test_interrupted_task_resumes_from_its_first_unachieved_step() -> None:
    # Fig. 8, scenario 2: T3 is interrupted after its first steps and resumed with the rest.
    rt = Runtime(office_program())
    rt.request_task("T3", 0.0, user="user1")
    rt.tick(0.0, snapshot({}, holding=True))
    rt.tick(0.1, snapshot({"target3": NEAR}, holding=True))
    assert rt.step_statuses("T3")[(2,)] == "active"
    rt.request_task("T2", 0.2, user="user1")
    rt.tick(0.2, snapshot({"target3": NEAR}, holding=True))
    assert rt.current_task == "T2"
    assert rt.step_statuses("T3") == {
        (): "disabled", (0,): "achieved", (1,): "achieved", (2,): "disabled", (3,): "disabled",
    }  # fmt: skip
    rt.tick(0.3, snapshot({"target1": NEAR}, holding=True))
    resumed_from = len(rt.trace)
    rt.tick(0.4, snapshot({"target3": NEAR}, holding=True))  # T2 completes
    assert rt.current_task == "T3"
    after = [e.path for e in rt.trace.events[resumed_from:]
             if e.event is EventKind.STEP_STARTED and e.task == "T3"]  # fmt: skip
    assert after == [(2,)]
    resume = [e for e in rt.trace if e.event is EventKind.TASK_STARTED and e.task == "T3"]
    assert [e.reason for e in resume] == [None, "resumed"]


def test_a_stalled_task_fails_with_a_reason_and_the_robot_moves_on() -> None:
    idle = chain("idle", ["at3"])
    rt = make([chain("N", ["at1", "at2"]), idle],
              tasks=[task("T", "medium", "N"), task("I", "low", "idle", idle=True)],
              config=RuntimeConfig(step_timeout=2.0))  # fmt: skip
    rt.request_task("T", 0.0)
    for k in range(25):
        rt.tick(k * 0.1, at())
        if k == 5:
            assert rt.current_task == "T"
    failed = [e for e in rt.trace if e.event is EventKind.TASK_FAILED]
    assert len(failed) == 1 and failed[0].task == "T"
    assert "step 0 (at1)" in failed[0].reason
    assert rt.current_task == "I"
    assert rt.task_status("T") == "failed"


def test_a_task_that_takes_over_is_judged_with_its_own_requester() -> None:
    # A completes; B, queued for another user, takes over in the same tick.  B's drop step
    # may only open the gripper near *its* requester, not near the one A served.
    behaviors, fusions = base_parts()
    behaviors.append(behavior("release", "drop", all_of(flag("holding"), near("requester", 0.8))))
    fusions.append(fusion("give", ["release"], not_(flag("holding"))))
    prog = program(
        behaviors=behaviors, fusions=fusions,
        networks=[chain("NA", ["at1"]), chain("NB", ["give"])],
        tasks=[task("A", "medium", "NA"), task("B", "medium", "NB")],
        users=[user("u1", {"kneeling": "A"}), user("u2", {"kneeling": "B"})],
    )  # fmt: skip
    rt = Runtime(prog)
    rt.tick(0.0, at(holding=True), [PostureEvent("u1", "standing", 0.0, 0.0, 0.5),
                                    PostureEvent("u2", "standing", 0.0, 3.0, 5.0)])  # fmt: skip
    rt.request_task("A", 0.1, user="u1")
    rt.request_task("B", 0.1, user="u2")
    rt.tick(0.1, at(holding=True))
    assert rt.current_task == "A"
    command = rt.tick(0.2, at("target1", holding=True))
    assert rt.current_task == "B" and rt.requester == "u2"
    assert command.gripper is GripperCommand.HOLD  # u2 is 5 m away
    assert statuses(rt, "B")[(0,)] == "active"
