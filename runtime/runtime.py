"""The runtime: one object that runs a compiled program, one control tick at a time.

Per tick (`Runtime.tick(time, snapshot, postures)`, sim time passed in):
1. posture events -> persistence filter -> requests -> scheduler (preempt or queue);
2. attention to people (waiting for a standing user, approaching one who asks);
3. sensor predicates from the snapshot -> every condition of the program, as one array;
4. the current task's behavior network is monitored; completed or stalled tasks end and
   the queue is served;
5. the motion chain (motion.py, arbiters.py): the current step's fusion primitive (eq. 1)
   -> unit heading -> drive command, overridden in turn by coming about, attention,
   backing out of a released object, going around someone in the way, and backing out of
   a wedge.
Every decision goes to the trace.  Nothing here reads a clock or sleeps.  What the runtime
remembers across ticks lives in dataclass records (`RuntimeState`, the scheduler's, the
attention's, the posture filter's, the arbiters'), which `state.py` saves and restores.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from bnet import ir
from bnet.common.angles import wrap_angle

from .arbiters import FollowStep, motion_chain
from .attention import Attention
from .conditions import ConditionTable, collect_keys
from .drive import DriveConfig
from .errors import PostureEventError, ProgramError, RuntimeInputError, SnapshotError
from .fusion import FusionOutput, FusionPrimitive
from .motion import MotionInput
from .network import StepChange, TaskGraph, TaskProgress
from .postures import FilterConfig, PostureFilter, PostureTrack
from .registry import SchemaRegistry
from .scheduler import Scheduler
from .schemas import MotorSchema
from .sensors import SensorColumns, SensorView, check_signatures, check_snapshot
from .snapshot import MotionCommand, Pose, PostureEvent, SensorSnapshot, TargetObservation
from .status import AttentionMode, IgnoreReason, StepStatus, TaskStatus
from .trace import EventKind, Trace, TraceEvent
from .view import RuntimeView

REQUESTER = "requester"
# A sighting without a posture places a user only this near where they were last placed, plus
# a walk at this speed since then.
SIGHTING_GATE = 0.6  # m
WALKING_SPEED = 1.5  # m/s
SOUND_REQUEST_RECEIVED = "request_received"
SOUND_CALLING = "calling"
SOUND_TASK_DONE = "task_done"
# A requester not seen for this long when a step that needs them starts is called for.
CALL_UNSEEN = 2.0  # s
# A request for a task already running or queued is not taken, but it was heard: without a
# sound of its own the person, hearing nothing, would ask again and again.
SOUND_ALREADY_REQUESTED = "already_requested"
DUPLICATES = frozenset((IgnoreReason.ALREADY_RUNNING, IgnoreReason.ALREADY_QUEUED))

Hook = Callable[["Runtime", float], None]
Navigator = Callable[[Pose, tuple[float, float]], "tuple[float, float] | None"]
"""Where to head for a map position out of sight: a point on the way to it (None: straight)."""


@dataclass(frozen=True, slots=True)
class RuntimeConfig:
    drive: DriveConfig = field(default_factory=DriveConfig)
    step_timeout: float = 300.0
    """Seconds a task may run without any step changing status before it fails."""
    posture_gap: float = 0.8
    """Missed detector frames tolerated (s) before a person counts as gone."""
    posture_wrong_frames: int = 2
    """Consecutive wrong-posture frames tolerated before the filtered posture changes."""
    load_plugins: bool = True
    """Load third-party schemas from the `bnet.schemas` entry-point group."""


@dataclass(slots=True)
class RuntimeState:
    """The runtime's own memory across ticks (beside its parts' records)."""

    time: float | None = None
    """Sim time of the last tick (None before the first)."""
    active_task: str | None = None
    """The task whose network was last activated."""
    people: dict[str, tuple[float, float]] = field(default_factory=dict)
    """The last known map position of each user."""
    placed_at: dict[str, float] = field(default_factory=dict)
    """When each user was placed there."""
    stall: dict[str, float] = field(default_factory=dict)
    """Per task: running time (s) since any of its steps last changed status."""
    outcomes: dict[str, TaskStatus] = field(default_factory=dict)
    """How each task last ended."""


class Runtime:
    def __init__(
        self,
        program: ir.Program,
        *,
        config: RuntimeConfig | None = None,
        trace: Trace | None = None,
        schemas: Sequence[type[MotorSchema]] = (),
        navigator: Navigator | None = None,
    ) -> None:
        """`navigator` (optional) plans the way to a remembered person on the robot's map;
        without it the requester out of sight is sought in a straight line."""
        self.program = program
        self.navigator = navigator
        self.config = config or RuntimeConfig()
        self.trace = trace if trace is not None else Trace()
        self.registry = SchemaRegistry(load_plugins=self.config.load_plugins)
        for schema in schemas:
            self.registry.register(schema)
        check_signatures([(s.name, len(s.params)) for s in program.sensors])

        behaviors = {b.id: b for b in program.behaviors}
        fusions = {f.id: f for f in program.fusions}
        networks = {n.id: n for n in program.networks}
        expressions: list[ir.Expr] = [b.precondition for b in program.behaviors]
        expressions += [f.goal for f in program.fusions]
        expressions += [n.goal for n in program.networks if n.goal is not None]
        self.columns = SensorColumns(collect_keys(expressions))
        self.conditions = ConditionTable(self.columns.column)
        # Every behavior's schema is built (and so checked), used by a fusion or not.
        built = {b.id: self._build_schema(b, program) for b in program.behaviors}
        self._fusions = {f.id: self._build_fusion(f, built, behaviors) for f in program.fusions}
        self._need_requester = {
            f.id for f in program.fusions if any(_uses_requester(behaviors[b]) for b in f.behaviors)
        }
        self.graphs = {
            t.id: TaskGraph(t, networks, fusions, self.conditions.add) for t in program.tasks
        }
        self.conditions.freeze()
        self.progress = {task: TaskProgress(graph) for task, graph in self.graphs.items()}

        idle = [t.id for t in program.tasks if t.idle]
        if len(idle) > 1:
            raise ProgramError(f"the program has {len(idle)} idle tasks ({', '.join(idle)}); "
                               "at most one can run when nothing else is requested")  # fmt: skip
        self.idle_task = idle[0] if idle else None
        self._bindings = self._build_bindings(program)
        self._targets_needed = [t for t in program.targets if t != REQUESTER]
        self._postures = frozenset(program.postures)
        self._users = frozenset(u.name for u in program.users)

        rules = program.interaction
        self.scheduler = Scheduler(program.tasks, program.queue, self.trace, self.idle_task)
        self.attention = Attention(rules, self.trace)
        self.postures = PostureFilter(
            FilterConfig(rules.request_after, self.config.posture_gap,
                         self.config.posture_wrong_frames)
        )  # fmt: skip
        self.state = RuntimeState(stall={task: 0.0 for task in self.graphs})
        # Users placed this tick by an event without a posture: (distance, bearing).
        self._sighted: dict[str, tuple[float, float]] = {}
        self.motion = motion_chain(self.config.drive, rules, self.trace)
        self._follow_step = next(a for a in self.motion.arbiters if isinstance(a, FollowStep))
        self._last_command: MotionCommand | None = None
        self.pre_tick: list[Hook] = []
        self.post_tick: list[Hook] = []

    # ------------------------------------------------------------------ construction

    def _build_schema(self, behavior: ir.Behavior, program: ir.Program) -> MotorSchema:
        """The schema instance of one behavior, its arguments checked against the program's
        signature (defaults filled in, targets declared) and the schema class."""
        schema_class = self.registry.get(behavior.schema)
        signature = next((s for s in program.schemas if s.name == behavior.schema), None)
        params = signature.params if signature is not None else ()
        for param in params:
            value = behavior.params.get(param.name)
            if param.type == "target" and value is not None and value not in program.targets:
                raise ProgramError(
                    f"behavior {behavior.id!r} aims {behavior.schema!r} at "
                    f"{value!r}, which is not a target of the program",
                    hint="targets: " + ", ".join(program.targets),
                )
        defaults = {p.name: p.default for p in params if p.default is not None}
        return schema_class(behavior.id, {**defaults, **behavior.params})

    def _build_fusion(
        self,
        fusion: ir.Fusion,
        schemas: dict[str, MotorSchema],
        behaviors: dict[str, ir.Behavior],
    ) -> FusionPrimitive:
        missing = [b for b in fusion.behaviors if b not in schemas]
        if missing:
            raise ProgramError(
                f"fusion {fusion.id!r} uses behavior {missing[0]!r}, which is not defined"
            )
        rows = [self.conditions.add(behaviors[b].precondition) for b in fusion.behaviors]
        return FusionPrimitive(fusion, [schemas[b] for b in fusion.behaviors], rows)

    def _build_bindings(self, program: ir.Program) -> dict[tuple[str, str], str]:
        tasks = {t.id for t in program.tasks}
        bindings: dict[tuple[str, str], str] = {}
        for user in program.users:
            for binding in user.requests:
                if binding.task not in tasks:
                    raise ProgramError(
                        f"user {user.name!r} binds {binding.posture!r} to task "
                        f"{binding.task!r}, which is not defined"
                    )
                bindings[user.name, binding.posture] = binding.task
        return bindings

    # ------------------------------------------------------------------ queries

    @property
    def current_task(self) -> str | None:
        return self.scheduler.current

    @property
    def requester(self) -> str | None:
        """The user whose request the current task serves (None for the idle task)."""
        request = self.scheduler.current_request
        return request.user if request is not None else None

    @property
    def time(self) -> float | None:
        """Sim time of the last tick (None before the first)."""
        return self.state.time

    @property
    def last_fusion(self) -> FusionOutput | None:
        """The last tick's fusion step (BAC index, vectors, gripper); None if none drove."""
        return self._follow_step.last_output

    def view(self) -> RuntimeView:
        """What the runtime is doing, as of the last tick: a read-only copy for the loop,
        a status line or a test (see `RuntimeView`)."""
        task = self.scheduler.current
        step = None
        if task is not None:
            leaf = self.progress[task].current_leaf()
            step = None if leaf is None else self.graphs[task].steps[leaf]
        attention = self.attention.state
        track = self.postures.tracks.get(attention.user) if attention.user else None
        return RuntimeView(
            time=self.state.time,
            task=task,
            idle_task=self.idle_task,
            requester=self.requester,
            step=step,
            queue=self.scheduler.waiting(),
            attention=attention.mode,
            attended=attention.user,
            attended_bearing=None if track is None else track.bearing,
            command=self._last_command,
            fusion=self.last_fusion,
        )

    def task_status(self, task: str) -> TaskStatus:
        if task == self.scheduler.current:
            return TaskStatus.RUNNING
        if task in self.scheduler.waiting():
            return TaskStatus.QUEUED
        return self.state.outcomes.get(task, TaskStatus.IDLE)

    def step_statuses(self, task: str) -> dict[tuple[int, ...], StepStatus]:
        """Status of every metabehavior of `task`, keyed by its path (() is the task)."""
        progress = self.progress[task]
        return {
            step.path: progress.status_of(node) for node, step in enumerate(self.graphs[task].steps)
        }

    def request_task(self, task: str, time: float, *, user: str | None = None) -> None:
        """Request `task` programmatically (not through a posture), under the same rules.
        Takes effect at the next tick at or after `time`."""
        if task not in self.graphs:
            raise RuntimeInputError(f"there is no task {task!r} to request")
        if self.state.time is None:
            self.state.time = time
            self.scheduler.start(time)
        self.scheduler.request(task, user, None, time)

    # ------------------------------------------------------------------ the tick

    def tick(
        self, time: float, snapshot: SensorSnapshot, postures: Sequence[PostureEvent] = ()
    ) -> MotionCommand:
        """Advance the runtime to sim time `time` and answer with this tick's command."""
        self._validate(time, snapshot, postures)  # before anything changes: bad input is inert
        if self.state.time is None:
            self.state.time = time
            self.scheduler.start(time)
        dt = time - self.state.time
        self.state.time = time
        for hook in self.pre_tick:
            hook(self, time)

        self._hear(time, snapshot.pose, postures)
        attended = self.attention.update(time, self.postures.tracks)
        view, conditions = self._sense(time, snapshot)
        sensed_for = self.requester
        # Each pass ends at most one task; the next one is judged in the same tick.
        for _ in range(len(self.graphs) + 1):
            if not self._monitor(time, dt, conditions):
                break
            dt = 0.0  # this tick's time was already counted
            if self.requester != sensed_for:
                # The new task serves someone else: `requester` must mean them before its
                # network is judged or its step drives.
                view, conditions = self._sense(time, snapshot)
                sensed_for = self.requester
        command = self._command(conditions, view, attended)
        for hook in self.post_tick:
            hook(self, time)
        return command

    def _validate(
        self, time: float, snapshot: SensorSnapshot, postures: Sequence[PostureEvent]
    ) -> None:
        if not math.isfinite(time):
            raise RuntimeInputError(f"tick time must be a finite number of seconds, got {time}")
        if self.state.time is not None and time < self.state.time:
            raise RuntimeInputError(
                f"tick time went backwards: {time} s after {self.state.time} s; sim time must not "
                "decrease"
            )
        check_snapshot(snapshot)
        for name in self._targets_needed:
            if name not in snapshot.targets:
                raise SnapshotError(
                    f"the snapshot has no observation of target {name!r}, which the program "
                    "declares",
                    hint="fill SensorSnapshot.targets with one TargetObservation per target",
                )
        for event in postures:
            if event.user is None:
                continue  # an unknown person: nobody's request
            if not math.isfinite(event.bearing) or math.isnan(event.distance):
                raise PostureEventError(
                    f"posture event for {event.user!r} has bearing {event.bearing} and "
                    f"distance {event.distance}; the bearing must be finite (distance may be "
                    "inf when unknown)"
                )
            if event.posture is not None and event.posture not in self._postures:
                raise PostureEventError(
                    f"posture event for {event.user!r} names posture {event.posture!r}, which "
                    "the program does not declare",
                    hint="declared: " + ", ".join(self.program.postures),
                )
            if event.user not in self._users:
                raise PostureEventError(
                    f"posture event names user {event.user!r}, who is not declared; report "
                    "unknown people with user None"
                )

    def _sense(self, time: float, snapshot: SensorSnapshot) -> tuple[SensorView, np.ndarray]:
        targets = dict(snapshot.targets)
        if REQUESTER not in targets:
            targets[REQUESTER] = self.requester_observation(time, snapshot.pose)
        view = self.columns.view(snapshot, targets, check=False)  # validated on entry
        return view, self.conditions.evaluate(self.columns.fill(view))

    # -- people

    def _hear(self, time: float, pose: Pose, postures: Sequence[PostureEvent]) -> None:
        known = [e for e in postures if e.user is not None]  # unknown people are no one's
        self._sighted = {}
        for event in sorted(known, key=lambda e: (e.time, e.user or "", e.posture or "")):
            user = event.user
            assert user is not None  # known
            if event.posture is not None:
                self.postures.observe(event)
            if not math.isfinite(event.distance):  # an unranged person cannot be placed
                continue
            heading = pose.yaw + event.bearing
            at = (
                pose.x + event.distance * math.cos(heading),
                pose.y + event.distance * math.sin(heading),
            )
            if event.posture is None:
                if not self._plausible(user, at, time):
                    continue  # far from where they were just now: something else
                self._sighted[user] = (event.distance, event.bearing)
            self.state.people[user] = at
            self.state.placed_at[user] = time
        self.postures.expire(time)
        for track in self.postures.due_requests(self.program.interaction.attention_posture):
            self._request(time, track)

    def _plausible(self, user: str, at: tuple[float, float], time: float) -> bool:
        """Whether a sighting without a posture (ranged by the laser along a bearing, which
        may meet a desk before the person) lies where `user` could have walked since they
        were last placed."""
        last = self.state.people.get(user)
        if last is None:
            return True
        reach = SIGHTING_GATE + WALKING_SPEED * (time - self.state.placed_at[user])
        return math.dist(last, at) <= reach

    def _request(self, time: float, track: PostureTrack) -> None:
        track.fired = True
        task = self._bindings.get((track.user, track.posture))
        reason = None
        if self.attention.is_requester_ignored(track.user, time):
            reason = "requester_cooldown"
        elif task is None:
            reason = "unbound_posture"
        if reason is not None:
            self.trace.emit(
                TraceEvent(
                    time, EventKind.REQUEST_IGNORED, user=track.user, posture=track.posture,
                    request=task, reason=reason, current=self.scheduler.current,
                    queue=self.scheduler.waiting(),
                )
            )  # fmt: skip
            return
        assert task is not None
        outcome = self.scheduler.request(task, track.user, track.posture, time)
        self.attention.requested(track.user, time)
        if outcome.action is not None:
            cue = SOUND_REQUEST_RECEIVED
        elif outcome.ignored in DUPLICATES:
            cue = SOUND_ALREADY_REQUESTED
        else:
            return
        self.trace.emit(TraceEvent(time, EventKind.SOUND_CUE, user=track.user, request=task,
                                   cue=cue))  # fmt: skip

    def requester_observation(self, time: float, pose: Pose) -> TargetObservation:
        """Where the runtime places the current requester, seen from `pose` at sim `time`:
        the `requester` target a snapshot without one is given (see docs/runtime.md)."""
        user = self.requester
        if user is None or user not in self.state.people:
            return TargetObservation(False, math.inf, 0.0)
        track = self.postures.tracks.get(user)
        if track is not None and track.last_frame >= time - 1e-9:
            return TargetObservation(True, track.distance, track.bearing)
        if user in self._sighted:  # seen too near for their posture, ranged all the same
            return TargetObservation(True, *self._sighted[user])
        # Not seen this tick: the runtime keeps the requester placed where last seen, and
        # heads there along the way the navigator finds (around walls, through doors).
        x, y = self.state.people[user]
        dx, dy = x - pose.x, y - pose.y
        distance = math.hypot(dx, dy)
        if self.navigator is not None:
            waypoint = self.navigator(pose, (x, y))
            if waypoint is not None:
                dx, dy = waypoint[0] - pose.x, waypoint[1] - pose.y
        return TargetObservation(True, distance, wrap_angle(math.atan2(dy, dx) - pose.yaw))

    # -- tasks

    def _activate(self, task: str | None) -> None:
        if self.state.active_task == task:
            return
        if self.state.active_task is not None:
            self.progress[self.state.active_task].deactivate()
        self.state.active_task = task

    def _monitor(self, time: float, dt: float, conditions: np.ndarray) -> bool:
        """Monitor the current task's network; True if the task ended (another took over)."""
        task = self.scheduler.current
        self._activate(task)
        if task is None:
            return False
        progress = self.progress[task]
        changes = progress.evaluate(conditions)
        if changes:
            self._report(time, task, changes)
            self.state.stall[task] = 0.0
        if task == self.idle_task:
            return False
        if progress.achieved:
            self._end(time, task, failed=None)
            return True
        if self.attention.state.mode is AttentionMode.NONE:
            self.state.stall[task] += dt
        if self.state.stall[task] > self.config.step_timeout:
            self._end(time, task, failed=self._stall_reason(task))
            return True
        return False

    def _stall_reason(self, task: str) -> str:
        progress = self.progress[task]
        leaf = progress.current_leaf()
        timeout = self.config.step_timeout
        if leaf is None:
            return f"no step could start for {timeout:g} s (link preconditions never held)"
        step = self.graphs[task].steps[leaf]
        where = ".".join(str(i) for i in step.path)
        return f"step {where} ({step.label}) made no progress for {timeout:g} s"

    def _end(self, time: float, task: str, *, failed: str | None) -> None:
        requester = self.requester
        if failed is None and requester is not None:
            self.trace.emit(TraceEvent(time, EventKind.SOUND_CUE, user=requester, request=task,
                                       cue=SOUND_TASK_DONE))  # fmt: skip
        self.progress[task].reset()  # a later request for it starts afresh
        self.state.stall[task] = 0.0
        outcome = TaskStatus.FAILED if failed is not None else TaskStatus.COMPLETED
        self.state.outcomes[task] = outcome
        if self.state.active_task == task:
            self.state.active_task = None
        self.scheduler.finish(time, failed=failed)

    def _report(self, time: float, task: str, changes: list[StepChange]) -> None:
        kinds = {
            "achieved": EventKind.STEP_ACHIEVED,
            "undone": EventKind.STEP_UNDONE,
            "started": EventKind.STEP_STARTED,
        }
        steps = self.graphs[task].steps
        for change in changes:
            step = steps[change.node]
            if not step.path:
                continue  # the task's own goal: reported as task_completed
            self.trace.emit(
                TraceEvent(
                    time, kinds[change.kind], task=task, step=step.path[-1] + 1, path=step.path,
                    label=step.label, detail=step.metabehavior,
                )
            )  # fmt: skip
            if change.kind == "started":
                self._call_requester(time, task, change.node)

    def _call_requester(self, time: float, task: str, node: int) -> None:
        """A step that needs the requester (one of its behaviors acts on them) starts while
        the robot has not seen them for `CALL_UNSEEN`: it calls them, as it cannot do the
        step without them."""
        user = self.requester
        if user is None or self.graphs[task].fusion_of[node] not in self._need_requester:
            return
        track = self.postures.tracks.get(user)
        if user in self._sighted or (track is not None and track.last_frame >= time - CALL_UNSEEN):
            return
        self.trace.emit(TraceEvent(time, EventKind.SOUND_CUE, user=user, request=task,
                                   cue=SOUND_CALLING))  # fmt: skip

    # -- motion

    def _people_seen(self, time: float, view: SensorView) -> tuple[tuple[str, float, float], ...]:
        """(user, distance, bearing) of the users placed within the last `posture_gap` s,
        from where the robot is now: who may be the person in its way."""
        pose, since = view.snapshot.pose, time - self.config.posture_gap
        seen = []
        for user in sorted(self.state.people):
            if self.state.placed_at[user] < since:
                continue
            x, y = self.state.people[user]
            dx, dy = x - pose.x, y - pose.y
            bearing = wrap_angle(math.atan2(dy, dx) - pose.yaw)
            seen.append((user, math.hypot(dx, dy), bearing))
        return tuple(seen)

    def _command(
        self, conditions: np.ndarray, view: SensorView, attended: PostureTrack | None
    ) -> MotionCommand:
        task = self.scheduler.current
        fusion: FusionPrimitive | None = None
        if task is not None:
            leaf = self.progress[task].current_leaf()
            if leaf is not None:
                fusion_id = self.graphs[task].fusion_of[leaf]
                assert fusion_id is not None
                fusion = self._fusions[fusion_id]
        assert self.state.time is not None  # set by the tick
        tick = MotionInput(
            self.state.time, view.snapshot, view, conditions, task, fusion,
            self.attention.state.mode, attended, self._people_seen(self.state.time, view),
        )  # fmt: skip
        command = self.motion.command(tick)
        self._last_command = command
        return command


def _uses_requester(behavior: ir.Behavior) -> bool:
    """Whether `behavior` acts on the requester (a parameter or its precondition names them)."""
    return REQUESTER in behavior.params.values() or _mentions(behavior.precondition, REQUESTER)


def _mentions(expr: object, name: str) -> bool:
    """Whether the expression tree `expr` names the entity `name` anywhere."""
    stack = [expr]
    while stack:
        node = stack.pop()
        if isinstance(node, ir.Entity) and node.name == name:
            return True
        for field_name in getattr(node, "__dataclass_fields__", ()):
            value = getattr(node, field_name)
            if isinstance(value, tuple):
                stack.extend(value)
            elif hasattr(value, "__dataclass_fields__"):
                stack.append(value)
    return False
