"""Scenarios: the world they run in, timelines of what people do, and expected table rows."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

from bnet.compiler import codes
from bnet.compiler.context import Context
from bnet.compiler.diagnostics import Location, Related, did_you_mean
from bnet.compiler.expressions import Bindings
from bnet.compiler.people import check_queue
from bnet.compiler.scope import ModuleScope, Symbol
from bnet.compiler.worlds import WorldShape
from bnet.dsl import syntax as s

if TYPE_CHECKING:  # built from ctx.ir: the pydantic models, or their plain twins for lint
    from bnet import ir


@dataclass(frozen=True)
class _Perceived:
    """A verb of `on robot VERB ...`: what it concerns, and whether `for` comes before it."""

    concerns: str  # "user", "target" or "object"
    takes_for: bool
    sound: str | None = None  # the robot's sound it stands for (None: not a sound)


PERCEIVED: dict[str, _Perceived] = {
    "beeps": _Perceived("user", takes_for=True, sound="request_received"),
    "calls": _Perceived("user", takes_for=False, sound="calling"),
    "finishes": _Perceived("user", takes_for=True, sound="task_done"),
    "at": _Perceived("target", takes_for=False),
    "carries": _Perceived("object", takes_for=False),
}
PERCEIVED_EXAMPLES = (
    "on robot beeps for user1`, `on robot calls user1`, `on robot finishes for user1`, "
    "`on robot at target3` or `on robot carries parcel_1"
)


@dataclass(frozen=True)
class _Verb:
    """What a scenario action takes; its handler is `_ScenarioChecker.act_<verb>`."""

    prepositions: tuple[str, ...]
    takes_object: bool = False  # `face robot`, `show kneeling`, `wait 5 s`


VERBS: dict[str, _Verb] = {
    "walk": _Verb(("to",)),
    "approach": _Verb(("within",)),
    "face": _Verb((), takes_object=True),
    "show": _Verb(("for",), takes_object=True),
    "stand": _Verb(("for",)),
    "receive": _Verb(("for",)),
    "wait": _Verb(("for",), takes_object=True),
    "leave": _Verb(("to",)),
    "enter": _Verb(("from",)),
}
ROW_WORDS = ("start", "finish", "fail")

# Population habits (`user1 asks every 6 min for 10 s within 4 m`): the prepositions each verb
# takes.  `for` is how long a posture is held (asks) or the person stands (stands), `within`
# how near the robot they come.
HABITS: dict[str, tuple[str, ...]] = {
    "asks": ("for", "within"),
    "passes": (),
    "stands": ("for", "within"),
}
# Their defaults: a task posture held as long as the paper's scenarios hold one, standing a
# while, and coming as near as those scenarios do (nearer than about 3.4 m the camera loses
# the feet, which it ranges people by).
ASK_HOLD = 6.0  # s
STAND_FOR = 20.0  # s
HABIT_DISTANCE = 4.0  # m
ROW_ACTIONS = ("switch", "continue")


@dataclass(frozen=True)
class ProgramFacts:
    """What the scenario checks need to know of the rest of the program."""

    worlds: dict[str, WorldShape]
    task_steps: dict[str, int | None]  # task -> steps of a plain sequence, None if branching
    bindings: dict[str, dict[str, str]]  # user -> posture -> task
    interaction: ir.Interaction
    queue: ir.QueuePolicy


class _ScenarioChecker:
    def __init__(self, ctx: Context, scope: ModuleScope, decl: s.ScenarioDecl, facts: ProgramFacts):
        self.ctx = ctx
        self.ir = ctx.ir
        self.scope = scope
        self.decl = decl
        self.facts = facts
        self.ok = True

    def error(self, code: codes.Code, message: str, span: s.Span, **extra: Any) -> None:
        self.ctx.error(self.scope, code, message, span, **extra)
        self.ok = False

    def constant(
        self, given: s.Expr | s.Point, type_name: str, what: str, *, above_zero: bool = False
    ) -> float | None:
        """A constant of `type_name`, not negative (`above_zero`: above zero, as a rate of
        once every 0 s is no rate) and finite."""
        # A point where a number belongs is reported by expect(): "a value was expected".
        expr = cast(s.Expr, given)
        env = self.ctx.env(self.scope)
        if not (
            self.ctx.expressions.expect(expr, env, type_name, what)
            and self.ctx.expressions.require_constant(expr, env, what)
        ):
            self.ok = False
            return None
        value = float(self.ctx.expressions.constant(expr, Bindings(self.scope)))
        if above_zero and not value > 0:
            unit = "s" if type_name == "time" else "m"
            self.error(
                codes.NOT_POSITIVE, f"{what} must be above zero, not {value:g} {unit}", expr.span
            )
            return None
        if value < 0:
            self.error(codes.TYPE_MISMATCH, f"{what} cannot be negative", expr.span)
            return None
        if above_zero and not math.isfinite(value):
            self.error(codes.NOT_FINITE, f"{what} is too large", expr.span)
            return None
        return value

    def task(self, name: s.Name) -> Symbol | None:
        symbol = self.ctx.lookup_name(self.scope, name, ("task",), "a task")
        self.ok &= symbol is not None
        return symbol

    def check(self) -> ir.Scenario | None:
        settings: dict[type, list[Any]] = {
            s.ScenarioWorld: [],
            s.ScenarioQueue: [],
            s.ScenarioDuration: [],
        }
        for item in self.decl.items:
            if type(item) in settings:
                settings[type(item)].append(item)
        words: dict[type, str] = {
            s.ScenarioWorld: "world",
            s.ScenarioQueue: "queue",
            s.ScenarioDuration: "duration",
        }
        for kind, found in settings.items():
            for extra in found[1:]:
                self.error(
                    codes.SCENARIO_SHAPE,
                    f"`{words[kind]}` is given twice in scenario '{self.decl.name.text}'",
                    extra.span,
                    related=[Related(Location(self.scope.path, found[0].span), "first set here")],
                )
        if not settings[s.ScenarioWorld]:
            self.error(
                codes.SCENARIO_SHAPE,
                f"scenario '{self.decl.name.text}' does not say which world it runs in",
                self.decl.name.span,
                hint="add `world NAME`",
            )
            return None
        world_name = settings[s.ScenarioWorld][0].world
        world_symbol = self.ctx.lookup_name(self.scope, world_name, ("world",), "a world")
        if world_symbol is None:
            return None
        world = self.facts.worlds.get(world_symbol.name)
        if world is None:
            return None  # the world itself has errors, reported where it is declared
        queue: ir.QueuePolicy | None = self.facts.queue
        if settings[s.ScenarioQueue]:
            queue = check_queue(self.ctx, self.scope, settings[s.ScenarioQueue][0].keys)
            self.ok &= queue is not None
        duration = None
        if settings[s.ScenarioDuration]:
            duration = self.constant(
                settings[s.ScenarioDuration][0].duration, "time", "the duration"
            )
        cues = [self.cue(item, world) for item in self.decl.items if isinstance(item, s.Cue)]
        expected = [
            self.row(row)
            for item in self.decl.items
            if isinstance(item, s.Expect)
            for row in item.rows
        ]
        population = self.population(world)
        if not self.ok:
            return None
        return self.ir.Scenario(
            name=self.decl.name.text,
            title=self.decl.title.value if self.decl.title else self.decl.name.text,
            world=world_symbol.name,
            queue=queue,
            duration=duration,
            cues=tuple(cues),
            expected=tuple(expected),
            population=population,
        )

    # ------------------------------------------------------------------ free timing

    def population(self, world: WorldShape) -> ir.Population | None:
        """The scenario's `population` block, if any: at most one, and never with `expect`
        rows (a run whose people act on their own timing is judged, not compared)."""
        blocks = [item for item in self.decl.items if isinstance(item, s.Population)]
        if not blocks:
            return None
        for extra in blocks[1:]:
            self.error(
                codes.SCENARIO_SHAPE,
                f"`population` is given twice in scenario '{self.decl.name.text}'",
                extra.span,
                related=[Related(Location(self.scope.path, blocks[0].span), "first given here")],
                hint="put every habit in one population block",
            )
        expects = [item for item in self.decl.items if isinstance(item, s.Expect)]
        if expects:
            self.error(
                codes.JUDGED_NOT_EXPECTED,
                f"scenario '{self.decl.name.text}' has both a population and expected rows",
                expects[0].span,
                related=[Related(Location(self.scope.path, blocks[0].span), "population here")],
                hint="people on their own timing make no fixed table: remove the `expect` "
                "block (`bnet judge` scores such a run), or script the people with cues",
            )
        habits: list[Any] = []
        seen: dict[tuple[str, str], s.Habit] = {}
        for habit in blocks[0].habits:
            key = (habit.person.text, habit.verb.text)
            if key in seen and habit.verb.text in HABITS:
                self.error(
                    codes.BAD_HABIT,
                    f"{habit.person.text} already {habit.verb.text} in this population",
                    habit.span,
                    related=[Related(Location(self.scope.path, seen[key].span), "first here")],
                    hint="one rate per person and habit: give the mean interval once",
                )
                continue
            seen[key] = habit
            habits.append(self.habit(habit, world))
        if not blocks[0].habits:
            self.error(
                codes.BAD_HABIT,
                "this population names nobody",
                blocks[0].span,
                hint="add a habit: user1 asks every 6 min",
            )
        if any(habit is None for habit in habits) or not habits:
            return None
        return self.ir.Population(habits=tuple(habits))

    def habit(self, habit: s.Habit, world: WorldShape) -> Any:
        verb = habit.verb.text
        allowed = HABITS.get(verb)
        if allowed is None:
            self.error(
                codes.BAD_HABIT,
                f"'{verb}' is not a habit a person of a population can have",
                habit.verb.span,
                hint=did_you_mean(verb, HABITS) or "the habits are: asks (a user), passes, stands",
            )
            return None
        person = self.habit_person(habit, world)
        every = self.constant(habit.every, "time", "the mean interval", above_zero=True)
        args = self.habit_arguments(habit, allowed)
        if person is None or every is None or args is None:
            return None
        if verb == "passes":
            return self.ir.Passes(person=person, every=every)
        held: float | None = ASK_HOLD if verb == "asks" else STAND_FOR
        if "for" in args:
            held = self.constant(
                args["for"].value, "time", f"how long {person} {verb}", above_zero=True
            )
        distance: float | None = HABIT_DISTANCE
        if "within" in args:
            distance = self.constant(
                args["within"].value, "length", "how near they come", above_zero=True
            )
        if held is None or distance is None:
            return None
        if verb == "asks":
            return self.ir.Asks(person=person, every=every, hold=held, distance=distance)
        return self.ir.Stands(person=person, every=every, duration=held, distance=distance)

    def habit_person(self, habit: s.Habit, world: WorldShape) -> str | None:
        name = habit.person.text
        if name not in world.people:
            self.error(
                codes.UNDEFINED_NAME,
                f"world '{world.world.name}' has no person '{name}'",
                habit.person.span,
                hint=did_you_mean(name, world.people)
                or f"place them in the world: person {name} (x, y)",
            )
            return None
        placement = next(person for person in world.world.people if person.name == name)
        if habit.verb.text == "asks" and placement.user is None:
            users = [person.name for person in world.world.people if person.user is not None]
            self.error(
                codes.NOT_A_USER,
                f"'{name}' is not a user, so they have no task to ask for",
                habit.person.span,
                notes=[f"the users of world '{world.world.name}': {', '.join(users) or 'none'}"],
                hint=f"let them pass or stand instead: {name} passes every 10 min",
            )
            return None
        return name

    def habit_arguments(
        self, habit: s.Habit, allowed: tuple[str, ...]
    ) -> dict[str, s.ActionArg] | None:
        args: dict[str, s.ActionArg] = {}
        for arg in habit.args:
            word = arg.preposition.text
            if word not in allowed:
                said = " or ".join(f"'{a}'" for a in allowed) or "nothing after the interval"
                self.error(
                    codes.BAD_HABIT,
                    f"'{habit.verb.text}' takes no '{word}'",
                    arg.preposition.span,
                    hint=f"'{habit.verb.text}' takes {said}",
                )
                return None
            if word in args:
                self.error(codes.BAD_HABIT, f"'{word}' is given twice", arg.preposition.span)
                return None
            args[word] = arg
        return args

    # ------------------------------------------------------------------ timelines

    def cue(self, cue: s.Cue, world: WorldShape) -> ir.Cue | None:
        trigger = self.trigger(cue.trigger, world)
        if cue.person.text not in world.people:
            self.error(
                codes.UNDEFINED_NAME,
                f"world '{world.world.name}' has no person '{cue.person.text}'",
                cue.person.span,
                hint=did_you_mean(cue.person.text, world.people)
                or f"place them in the world: person {cue.person.text} (x, y)",
            )
        actions = [self.action(action, world) for action in cue.actions]
        if trigger is None or any(action is None for action in actions):
            return None
        return self.ir.Cue(trigger=trigger, person=cue.person.text, actions=tuple(actions))

    def trigger(self, trigger: s.AtTime | s.OnEvent, world: WorldShape) -> Any:
        if isinstance(trigger, s.AtTime):
            time = self.constant(trigger.time, "time", "the time of a cue")
            return None if time is None else self.ir.AtTime(time=time)
        events = []
        for cue_event in trigger.events:
            event = self.cue_event(cue_event, world)
            if event is not None and event in events:
                self.error(
                    codes.BAD_TRIGGER, "this event is already named in the trigger", cue_event.span
                )
                event = None
            events.append(event)
        delay: float | None = 0.0
        if trigger.delay is not None:
            delay = self.constant(trigger.delay, "time", "the delay")
        if delay is None or any(event is None for event in events):
            return None
        return self.ir.OnEvent(events=tuple(events), delay=delay)

    def cue_event(self, event: s.CueEvent, world: WorldShape) -> Any:
        """`robot VERB [for] NAME`: something people perceive of the robot.  A task's own
        progress (`T1 started`) is the robot's internal state, which nobody sees."""
        if event.subject.text != "robot":
            is_task = self.scope.lookup(event.subject.text)
            what = (
                f"people cannot see task {event.subject.text}'s progress"
                if is_task is not None and is_task.kind == "task"
                else f"'{event.subject.text}' is not something people perceive"
            )
            self.error(
                codes.BAD_TRIGGER,
                f"{what}: a cue waits on what people perceive of the robot, or on time",
                event.subject.span,
                hint=f"write `{PERCEIVED_EXAMPLES}` (or `at 2 min`)",
            )
            return None
        verb = PERCEIVED.get(event.verb.text)
        if verb is None:
            self.error(
                codes.BAD_TRIGGER,
                f"'{event.verb.text}' is not something people perceive of the robot",
                event.verb.span,
                hint=did_you_mean(event.verb.text, PERCEIVED) or f"write `{PERCEIVED_EXAMPLES}`",
            )
            return None
        wording = f"robot {event.verb.text} {'for ' if verb.takes_for else ''}{verb.concerns}"
        if event.number is not None or event.object is None or event.has_for != verb.takes_for:
            self.error(
                codes.BAD_TRIGGER, f"write it as `{wording}`, e.g. `on {wording}1`", event.span
            )
            return None
        name = event.object.text
        known: list[str] = {
            "user": list(self.facts.bindings),
            "target": [target.name for target in world.world.targets],
            "object": [item.name for item in world.world.objects],
        }[verb.concerns]
        if name not in known:
            where = "the program" if verb.concerns == "user" else f"world '{world.world.name}'"
            self.error(
                codes.UNDEFINED_NAME,
                f"{where} has no {verb.concerns} '{name}'",
                event.object.span,
                hint=did_you_mean(name, known)
                or (f"the {verb.concerns}s: {', '.join(known)}" if known else f"{where} has none"),
            )
            return None
        if verb.sound is not None:
            return self.ir.Sound(sound=verb.sound, user=name)
        if verb.concerns == "target":
            return self.ir.RobotAt(target=name)
        return self.ir.Carries(object=name)

    def place(self, value: s.Value, world: WorldShape) -> tuple[ir.Point, str | None] | None:
        if isinstance(value, s.Point):
            coordinates: list[float] = []
            for axis in (value.x, value.y):
                env = self.ctx.env(self.scope)
                if self.ctx.expressions.expect(
                    axis, env, "length", "a coordinate"
                ) and self.ctx.expressions.require_constant(axis, env, "a coordinate"):
                    coordinates.append(
                        float(self.ctx.expressions.constant(axis, Bindings(self.scope)))
                    )
            if len(coordinates) < 2:
                self.ok = False
                return None
            bounds = world.world.bounds
            x, y = coordinates
            if not (bounds.min.x <= x <= bounds.max.x and bounds.min.y <= y <= bounds.max.y):
                self.error(
                    codes.OUTSIDE_BOUNDS,
                    f"({x:g} m, {y:g} m) lies outside the bounds of world '{world.world.name}'",
                    value.span,
                    notes=[
                        f"the bounds are ({bounds.min.x:g} m, {bounds.min.y:g} m) to "
                        f"({bounds.max.x:g} m, {bounds.max.y:g} m)"
                    ],
                )
                return None
            return self.ir.Point(x=x, y=y), None
        if isinstance(value, s.Ref) and len(value.parts) == 1:
            position = world.positions.get(value.text)
            if position is not None:
                return position, value.text
            self.error(
                codes.UNDEFINED_NAME,
                f"world '{world.world.name}' has no place named '{value.text}'",
                value.span,
                hint=did_you_mean(value.text, world.positions)
                or "name a room, target, object or place of the world, or give a point (x, y)",
            )
            return None
        self.error(codes.BAD_ACTION, "a place is a point (x, y) or the name of one", value.span)
        return None

    def action(self, action: s.Action, world: WorldShape) -> Any:
        """One action of a cue, checked by the handler of its verb (`act_<verb>`)."""
        verb = action.verb.text
        grammar = VERBS.get(verb)
        if grammar is None:
            self.error(
                codes.BAD_ACTION,
                f"'{verb}' is not something a person in a scenario can do",
                action.verb.span,
                hint=did_you_mean(verb, VERBS) or f"the actions are: {', '.join(VERBS)}",
            )
            return None
        args = self.arguments(action, grammar)
        if args is None:
            return None
        if action.object is not None and not grammar.takes_object:
            self.error(codes.BAD_ACTION, f"'{verb}' takes no object here", action.object.span)
            return None
        handler: Callable[[s.Action, dict[str, s.ActionArg], WorldShape], Any]
        handler = getattr(self, f"act_{verb}")
        return handler(action, args, world)

    def arguments(self, action: s.Action, grammar: _Verb) -> dict[str, s.ActionArg] | None:
        """The action's arguments by preposition, each one the verb takes, none twice."""
        verb, allowed = action.verb.text, grammar.prepositions
        args: dict[str, s.ActionArg] = {}
        for arg in action.args:
            word = arg.preposition.text
            if word not in allowed:
                self.error(
                    codes.BAD_ACTION,
                    f"'{verb}' takes no '{word}'",
                    arg.preposition.span,
                    hint=f"write {verb} {' '.join(f'{a} ...' for a in allowed)}".rstrip(),
                )
                return None
            if word in args:
                self.error(codes.BAD_ACTION, f"'{word}' is given twice", arg.preposition.span)
                return None
            args[word] = arg
        return args

    def duration(self, action: s.Action, args: dict[str, s.ActionArg]) -> float | None:
        verb = action.verb.text
        if "for" in args:
            return self.constant(args["for"].value, "time", f"how long to {verb}")
        if verb == "wait" and isinstance(action.object, s.Quantity):
            return self.constant(action.object, "time", "how long to wait")
        self.error(codes.BAD_ACTION, f"say how long: {verb} ... for 5 s", action.span)
        return None

    # ------------------------------------------------------------------ one handler per verb

    def act_walk(self, action: s.Action, args: dict[str, s.ActionArg], world: WorldShape) -> Any:
        if "to" not in args:
            self.error(
                codes.BAD_ACTION, "say where: walk to (x, y) or walk to a place", action.span
            )
            return None
        place = self.place(args["to"].value, world)
        return None if place is None else self.ir.WalkTo(to=place[0], place=place[1])

    def act_approach(
        self, action: s.Action, args: dict[str, s.ActionArg], world: WorldShape
    ) -> Any:
        if "within" in args:
            distance = self.constant(args["within"].value, "length", "the approach distance")
        else:
            distance = self.facts.interaction.approach_distance
        return None if distance is None else self.ir.Approach(distance=distance)

    def act_face(self, action: s.Action, args: dict[str, s.ActionArg], world: WorldShape) -> Any:
        if not (isinstance(action.object, s.Ref) and action.object.text == "robot"):
            self.error(codes.BAD_ACTION, "write `face robot`", action.span)
            return None
        return self.ir.FaceRobot()

    def act_show(self, action: s.Action, args: dict[str, s.ActionArg], world: WorldShape) -> Any:
        if not isinstance(action.object, s.Ref):
            self.error(codes.BAD_ACTION, "say which posture: show kneeling for 6 s", action.span)
            return None
        symbol = self.ctx.lookup(self.scope, action.object, ("posture",), "a posture")
        if symbol is None:
            self.ok = False
            return None
        time = self.duration(action, args)
        return None if time is None else self.ir.Show(posture=symbol.name, duration=time)

    def act_stand(self, action: s.Action, args: dict[str, s.ActionArg], world: WorldShape) -> Any:
        posture = self.facts.interaction.attention_posture
        time = self.duration(action, args)
        return None if time is None else self.ir.Show(posture=posture, duration=time)

    def act_receive(self, action: s.Action, args: dict[str, s.ActionArg], world: WorldShape) -> Any:
        time = self.duration(action, args)
        return None if time is None else self.ir.Receive(duration=time)

    def act_wait(self, action: s.Action, args: dict[str, s.ActionArg], world: WorldShape) -> Any:
        time = self.duration(action, args)
        return None if time is None else self.ir.Wait(duration=time)

    def act_leave(self, action: s.Action, args: dict[str, s.ActionArg], world: WorldShape) -> Any:
        if "to" not in args:
            return self.ir.Leave()
        place = self.place(args["to"].value, world)
        return None if place is None else self.ir.Leave(to=place[0])

    def act_enter(self, action: s.Action, args: dict[str, s.ActionArg], world: WorldShape) -> Any:
        if "from" not in args:
            self.error(codes.BAD_ACTION, "say where from: enter from (x, y)", action.span)
            return None
        place = self.place(args["from"].value, world)
        return None if place is None else self.ir.Enter(at=place[0])

    # ------------------------------------------------------------------ expected rows

    def row(self, row: s.ExpectRow) -> ir.ExpectedRow | None:
        if row.arrow.arrow != "->":
            self.error(
                codes.BAD_ARROW, f"an expected row uses ->, not {row.arrow.arrow}", row.arrow.span
            )
        current = self.task(row.current)
        queue = [self.task(name) for name in row.queue]
        queued = tuple(task.name for task in queue if task is not None)
        if current is None or len(queued) < len(queue):
            return None
        common = {"current": current.name, "queue": queued}
        if row.request is not None:
            assert row.action is not None  # the grammar gives a request its action
            user_name, posture_name = row.words
            user = self.ctx.lookup_name(self.scope, user_name, ("user",), "a user")
            posture = self.ctx.lookup_name(self.scope, posture_name, ("posture",), "a posture")
            request = self.task(row.request)
            if row.action.text not in ROW_ACTIONS:
                self.ctx.unknown_word(
                    self.scope, codes.EXPECTATION_MISMATCH, "robot action", row.action, ROW_ACTIONS
                )
                self.ok = False
            if user is None or posture is None or request is None:
                self.ok = False
                return None
            bound = self.facts.bindings.get(user.name, {}).get(posture.name)
            if bound != request.name:
                said = f"requests {bound}" if bound else "requests no task"
                self.error(
                    codes.EXPECTATION_MISMATCH,
                    f"{user.name}'s {posture.name} {said}, not {request.name}",
                    row.request.span,
                    notes=[
                        "the bindings in the user declaration decide which task a posture requests"
                    ],
                )
                return None
            return self.ir.ExpectedRow(
                event="request",
                user=user.name,
                posture=posture.name,
                request=request.name,
                action=row.action.text if row.action.text in ROW_ACTIONS else None,
                **common,
            )
        word = row.words[0]
        if word.text not in ROW_WORDS:
            self.ctx.unknown_word(
                self.scope, codes.EXPECTATION_MISMATCH, "row kind", word, ROW_WORDS
            )
            self.ok = False
            return None
        if word.text == "start":
            if len(row.words) > 1:
                self.error(codes.EXPECTATION_MISMATCH, "`start` names no task", row.words[1].span)
                return None
            return self.ir.ExpectedRow(event="start", **common)
        if len(row.words) < 2:
            self.error(codes.EXPECTATION_MISMATCH, f"say which task: {word.text} T1", word.span)
            return None
        task = self.task(row.words[1])
        if task is None:
            return None
        return self.ir.ExpectedRow(event=word.text, task=task.name, **common)


def check_scenario(
    ctx: Context, scope: ModuleScope, decl: s.ScenarioDecl, facts: ProgramFacts
) -> ir.Scenario | None:
    return _ScenarioChecker(ctx, scope, decl, facts).check()
