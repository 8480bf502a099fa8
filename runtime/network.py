"""Hierarchical behavior networks (section IV.B), expanded per task and evaluated as arrays.

IR networks are templates.  Each task expands its top network into its own tree of
metabehavior instances (a node's subnetwork is expanded under it), so two tasks sharing a
network, or one fusion used twice in a sequence, never share progress.  The tree is stored
in depth-first order: a node's subtree is the contiguous range after it.

Semantics, per control tick, for the current task:
- a node is *in context* when its parent is active (the root: when its task is current);
- its link preconditions hold: ordering -> the source's goal was achieved at some time
  before (latched); enabling -> the source's goal holds when the node starts (once
  started, it no longer matters); permanent -> the source's goal holds throughout;
- a node in context whose preconditions hold and whose goal holds *achieves* it: the goal
  is latched, whether or not the node ever ran (a favorable change is not re-done);
- a node in context whose preconditions hold and whose goal is not latched is *active*;
- a latched source of an enabling or permanent link whose goal stops holding while its
  target still needs it is *undone*: the latch is cleared (with its subtree's) and the
  step runs again (an unfavorable change);
- a network node's goal is its explicit goal, else that all its sinks are latched.

Everything a tick does is a handful of numpy operations per tree level, repeated only while
latches change within the tick (lucky chains settle in the same tick), and skipped
entirely when no condition bit changed since the last evaluation.  Suspension keeps the
latches: resumption continues from the first step whose goal is not latched, re-grounded
in the current conditions.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from bnet import ir

from .errors import ProgramError
from .status import StepStatus

ORDERING, ENABLING, PERMANENT = 0, 1, 2
_LINK_CODE = {"ordering": ORDERING, "enabling": ENABLING, "permanent": PERMANENT}


@dataclass(frozen=True, slots=True)
class StepInfo:
    """What the trace says about a node: where it is and what it runs."""

    path: tuple[int, ...]
    label: str
    metabehavior: str
    is_leaf: bool


@dataclass(slots=True)
class _Level:
    nodes: np.ndarray
    parents: np.ndarray
    implicit_nodes: np.ndarray
    sink_nodes: np.ndarray
    sink_owner: np.ndarray
    sink_counts: np.ndarray
    link_src: np.ndarray
    link_dst: np.ndarray
    link_dst_position: np.ndarray  # each link's target as a position within `nodes`
    is_ordering: np.ndarray
    is_enabling: np.ndarray
    is_permanent: np.ndarray
    only_ordering: bool


@dataclass(slots=True)
class _Builder:
    parent: list[int] = field(default_factory=list)
    depth: list[int] = field(default_factory=list)
    fusion: list[str | None] = field(default_factory=list)
    goal_row: list[int] = field(default_factory=list)
    end: list[int] = field(default_factory=list)
    steps: list[StepInfo] = field(default_factory=list)
    links: list[tuple[int, int, int]] = field(default_factory=list)
    sinks: dict[int, list[int]] = field(default_factory=dict)


class TaskGraph:
    """The static expansion of one task: the metabehavior tree and its links, as arrays."""

    def __init__(
        self,
        task: ir.Task,
        networks: Mapping[str, ir.Network],
        fusions: Mapping[str, ir.Fusion],
        condition_row: Callable[[ir.Expr], int],
    ) -> None:
        if task.network not in networks:
            raise ProgramError(
                f"task {task.id!r} runs network {task.network!r}, which is not defined"
            )
        self.task = task.id
        b = _Builder()
        self._expand(b, networks[task.network], networks, fusions, condition_row, -1, (), (),
                     task.network)  # fmt: skip
        n = len(b.parent)
        self.size = n
        sentinel = n  # stands for "the task is current": the root's parent
        self.parent = np.array([p if p >= 0 else sentinel for p in b.parent], dtype=np.intp)
        self.depth = np.array(b.depth, dtype=np.intp)
        self.end = np.array(b.end, dtype=np.intp)
        self.is_leaf = np.array([f is not None for f in b.fusion], dtype=bool)
        self.fusion_of = b.fusion
        self.steps = b.steps
        self.leaf_nodes = np.flatnonzero(self.is_leaf)
        goal_row = np.array(b.goal_row, dtype=np.intp)
        # Explicit goals (every fusion's, and networks that state one) read conditions only,
        # which are fixed within a tick: they are gathered once per evaluation, not per pass.
        self.cond_nodes = np.flatnonzero(goal_row >= 0)
        self.cond_rows = goal_row[self.cond_nodes]
        links = np.array(b.links, dtype=np.intp).reshape(-1, 3)
        # The root's sinks when its goal is implicit (None: an explicit goal).
        self.root_sinks = None if goal_row[0] >= 0 else np.array(b.sinks[0], dtype=np.intp)
        self.levels: list[_Level] = []
        for depth in range(int(self.depth.max()) + 1):
            nodes = np.flatnonzero(self.depth == depth)
            implicit = [i for i in nodes.tolist() if goal_row[i] < 0]
            sink_nodes = [s for i in implicit for s in b.sinks[i]]
            sink_owner = [k for k, i in enumerate(implicit) for _ in b.sinks[i]]
            level_links = links[self.depth[links[:, 1]] == depth] if links.size else links
            kinds = level_links[:, 2]
            self.levels.append(
                _Level(
                    nodes=nodes,
                    parents=self.parent[nodes],
                    implicit_nodes=np.array(implicit, dtype=np.intp),
                    sink_nodes=np.array(sink_nodes, dtype=np.intp),
                    sink_owner=np.array(sink_owner, dtype=np.intp),
                    sink_counts=np.array([len(b.sinks[i]) for i in implicit], dtype=float),
                    link_src=level_links[:, 0].copy(),
                    link_dst=level_links[:, 1].copy(),
                    link_dst_position=np.searchsorted(nodes, level_links[:, 1]),
                    is_ordering=kinds == ORDERING,
                    is_enabling=kinds == ENABLING,
                    is_permanent=kinds == PERMANENT,
                    only_ordering=bool(np.all(kinds == ORDERING)),
                )
            )

    def _expand(
        self,
        b: _Builder,
        network: ir.Network,
        networks: Mapping[str, ir.Network],
        fusions: Mapping[str, ir.Fusion],
        condition_row: Callable[[ir.Expr], int],
        parent: int,
        path: tuple[int, ...],
        stack: tuple[str, ...],
        label: str,
    ) -> None:
        if network.id in stack:
            cycle = " -> ".join((*stack, network.id))
            raise ProgramError(f"network {network.id!r} contains itself ({cycle})")
        me = len(b.parent)
        b.parent.append(parent)
        b.depth.append(len(path))
        b.fusion.append(None)
        b.goal_row.append(condition_row(network.goal) if network.goal is not None else -1)
        b.end.append(-1)
        b.steps.append(StepInfo(path, label, network.id, is_leaf=False))
        position: dict[int, int] = {}
        for node in network.nodes:
            if node.index in position:
                raise ProgramError(f"network {network.id!r} has two nodes with index {node.index}")
            ref = node.metabehavior
            child_path = (*path, node.index)
            if ref.kind == "fusion":
                fusion = fusions.get(ref.id)
                if fusion is None:
                    raise ProgramError(
                        f"network {network.id!r} node {node.index} uses fusion {ref.id!r}, "
                        "which is not defined"
                    )
                position[node.index] = len(b.parent)
                b.parent.append(me)
                b.depth.append(len(child_path))
                b.fusion.append(fusion.id)
                b.goal_row.append(condition_row(fusion.goal))
                b.end.append(len(b.parent))
                b.steps.append(StepInfo(child_path, node.label, fusion.id, is_leaf=True))
            else:
                sub = networks.get(ref.id)
                if sub is None:
                    raise ProgramError(
                        f"network {network.id!r} node {node.index} uses network {ref.id!r}, "
                        "which is not defined"
                    )
                position[node.index] = len(b.parent)
                self._expand(b, sub, networks, fusions, condition_row, me, child_path,
                             (*stack, network.id), node.label)  # fmt: skip
        sources = set()
        for link in network.links:
            if link.source not in position or link.target not in position:
                raise ProgramError(
                    f"network {network.id!r} links {link.source} -> {link.target}, but has no "
                    "node with that index"
                )
            if link.source == link.target:
                raise ProgramError(f"network {network.id!r} links node {link.source} to itself")
            b.links.append((position[link.source], position[link.target], _LINK_CODE[link.kind]))
            sources.add(link.source)
        b.sinks[me] = [position[node.index] for node in network.nodes if node.index not in sources]
        b.end[me] = len(b.parent)


@dataclass(frozen=True, slots=True)
class StepChange:
    """A node whose status changed this tick."""

    node: int
    kind: str  # "achieved" | "undone" | "started"


class TaskProgress:
    """The run-time state of one task's metabehaviors: which goals are latched, which nodes
    are active.  Survives suspension; `reset` starts the task afresh for a new request."""

    def __init__(self, graph: TaskGraph) -> None:
        self.graph = graph
        n = graph.size
        self.latched = np.zeros(n + 1, dtype=bool)
        self.active = np.zeros(n + 1, dtype=bool)  # [n] is the sentinel: task is current
        self.started = np.zeros(n, dtype=bool)
        self.goal = np.zeros(n + 1, dtype=bool)
        self._last_conditions: bytes | None = None
        self._current_leaf: int | None = None  # cached: active only changes in evaluate
        self.passes = 0  # evaluation passes run (a measure for tests and benchmarks)

    # ------------------------------------------------------------------ lifecycle

    def reset(self) -> None:
        self.latched[:] = False
        self.deactivate()

    def deactivate(self) -> None:
        """Suspend: every node disabled, latches kept."""
        self.active[:] = False
        self.started[:] = False
        self._last_conditions = None
        self._current_leaf = None

    @property
    def achieved(self) -> bool:
        """The task's top network achieved its goal."""
        return bool(self.latched[0])

    def current_leaf(self) -> int | None:
        """The fusion step that drives the robot: the first active leaf in tree order."""
        return self._current_leaf

    def _find_current_leaf(self) -> int | None:
        leaves = self.graph.leaf_nodes
        active = self.active[leaves]
        first = int(active.argmax()) if leaves.size else 0
        return int(leaves[first]) if leaves.size and active[first] else None

    def status_of(self, node: int) -> StepStatus:
        if self.latched[node]:
            return StepStatus.ACHIEVED
        if self.active[node]:
            return StepStatus.ACTIVE
        return StepStatus.WAITING if self.active[self.graph.parent[node]] else StepStatus.DISABLED

    # ------------------------------------------------------------------ evaluation

    def evaluate(self, conditions: np.ndarray) -> list[StepChange]:
        """One tick of monitoring for the current task.  Returns the status changes."""
        key = conditions.tobytes()  # cheaper than np.array_equal for the arrays seen here
        if key == self._last_conditions:
            return []  # nothing the network reads changed: the last fixpoint still holds
        self._last_conditions = key
        n = self.graph.size
        before = self.latched[:n].copy()
        undone: list[int] = []
        self.active[n] = True
        latches_moved = False
        self.goal[self.graph.cond_nodes] = conditions[self.graph.cond_rows]
        for _ in range(2 * n + 4):
            self.passes += 1
            if not self._pass(conditions, undone):
                break
            latches_moved = True
        else:  # pragma: no cover - the rules are monotone within a tick; this is a bug guard
            raise RuntimeError(f"task {self.graph.task}: network evaluation did not settle")
        changes: list[StepChange] = []
        if latches_moved:
            flipped = np.flatnonzero(self.latched[:n] != before)
            for node in flipped.tolist():
                changes.append(StepChange(node, "achieved" if self.latched[node] else "undone"))
            # A step undone and re-achieved within one tick still happened; report it.
            for node in undone:
                if self.latched[node] and before[node]:
                    changes.append(StepChange(node, "undone"))
                    changes.append(StepChange(node, "achieved"))
        active = self.active[:n]
        if active.tobytes() != self.started.tobytes():  # usually equal: skip the bookkeeping
            newly = active & ~self.started
            changes.extend(StepChange(node, "started") for node in np.flatnonzero(newly).tolist())
            self.started[:] = active
            self._current_leaf = self._find_current_leaf()
        return changes

    def _pass(self, conditions: np.ndarray, undone: list[int]) -> bool:
        latched, active, goal, started = self.latched, self.active, self.goal, self.started
        changed = self._root_step()
        for level in self.graph.levels[1:]:
            if level.implicit_nodes.size:
                done = np.bincount(
                    level.sink_owner, weights=latched[level.sink_nodes],
                    minlength=level.implicit_nodes.size,
                )  # fmt: skip
                goal[level.implicit_nodes] = done >= level.sink_counts
            nodes = level.nodes
            if level.link_src.size:
                src, dst = level.link_src, level.link_dst
                source_done = latched[src]
                if level.only_ordering:
                    satisfied = source_done
                else:
                    holds = source_done & goal[src]
                    satisfied = np.where(
                        level.is_ordering, source_done, holds | (level.is_enabling & started[dst])
                    )
                    broken = (
                        ~level.is_ordering & source_done & ~goal[src] & ~latched[dst]
                        & active[self.graph.parent[dst]]
                        & (level.is_permanent | ~started[dst])
                    )  # fmt: skip
                    if broken.any():
                        self._undo(np.unique(src[broken]), undone)
                        changed = True
                open_ = active[level.parents] & ~latched[nodes]
                open_[level.link_dst_position[~satisfied]] = False  # a link does not hold
            else:
                open_ = active[level.parents] & ~latched[nodes]
            achieved = open_ & goal[nodes]
            if achieved.any():
                latched[nodes[achieved]] = True
                open_ &= ~achieved
                changed = True
            active[nodes] = open_
        return changed

    def _root_step(self) -> bool:
        """The task's own node (always alone on level 0, no links): scalars, not arrays."""
        graph = self.graph
        if graph.root_sinks is not None:
            self.goal[0] = bool(self.latched[graph.root_sinks].all())
        if not self.active[graph.size] or self.latched[0]:
            self.active[0] = False
            return False
        if self.goal[0]:
            self.latched[0] = True
            self.active[0] = False
            return True
        self.active[0] = True
        return False

    def _undo(self, sources: np.ndarray, undone: list[int]) -> None:
        for node in sources.tolist():
            # A network's subtree runs again from scratch, re-grounded in the conditions.
            end = int(self.graph.end[node])
            self.latched[node:end] = False
            self.active[node + 1 : end] = False
            self.started[node + 1 : end] = False
            undone.append(node)

    # ------------------------------------------------------------------ state

    def to_state(self) -> dict[str, list[int]]:
        n = self.graph.size
        return {
            "latched": np.flatnonzero(self.latched[:n]).tolist(),
            "active": np.flatnonzero(self.active[:n]).tolist(),
            "started": np.flatnonzero(self.started).tolist(),
        }

    def check_state(self, state: Mapping[str, list[int]]) -> None:
        """Raise ValueError (or KeyError) unless `state` fits this task's tree."""
        n = self.graph.size
        for key in ("latched", "active", "started"):
            indices = state[key]
            if not isinstance(indices, list) or not all(
                isinstance(i, int) and not isinstance(i, bool) and 0 <= i < n for i in indices
            ):
                raise ValueError(f"{key} node indices do not fit task {self.graph.task}")

    def restore(self, state: Mapping[str, list[int]]) -> None:
        self.check_state(state)
        n = self.graph.size
        for key, array in (("latched", self.latched), ("active", self.active),
                           ("started", self.started)):  # fmt: skip
            array[:n] = False
            array[state[key]] = True
        self._last_conditions = None
        self._current_leaf = self._find_current_leaf()
