"""People on their own timing: a population's habits drawn into scenario cues from a seed.

A `Population` says how often each person does what (`Asking`, `Passing`, `Standing`), as a
mean interval; `expand` turns it into the `Cue`s a `ScenarioRunner` plays, for one world,
one duration and one seed.  The draw is deterministic (one numpy Generator per habit, seeded
from the run's seed and the habit, so adding a habit changes no other's times) and uses only
what the world spec says: where people start, the exits, the places, the free floor.

- Gaps between a habit's cues are exponential with the habit's mean (a Poisson process), so
  two users sometimes ask within seconds of each other and a user sometimes asks again for a
  task still queued: nothing schedules either, both fall out of independent timing.
- A user asking walks up from wherever they are (`Approach`: from their place, or from the
  exit they last left by), shows one of their task postures drawn uniformly, and then either
  walks back to their place or leaves by the nearest exit (even odds), so the next time they
  come from another side.  A posture that hands an object over (`offers`) is drawn only while
  they still have one of the objects they held at the start to give (one per such posture
  drawn; the run may go otherwise, the draw cannot know), and is held out until it is taken,
  at most `OFFER_HOLD`.  After a posture whose task hands them something (`receives`), they
  wait where they are, ready to take it, for at most `RECEIVE_WAIT`.
- A passer-by appears at an exit, walks to one or two random free points (a named place half
  the time), along walkable routes, and leaves by an exit.
- Someone standing comes up like a user asking and stands, asking nothing, for the habit's
  duration.

A habit of a person the world does not have makes no cue: a population written for one world
can run in another that lacks some of its people.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from .noise import generator
from .people import Posture
from .scenario import Action, Appear, Approach, At, Cue, Leave, Receive, ShowPosture, WalkTo
from .specs import Point, WorldSpec
from .walkable import WalkableGrid

OFFER_HOLD = 40.0  # s an object is held out for the robot to take, at most
RECEIVE_WAIT = 180.0  # s a user waits to be handed what they asked for, at most
RANDOM_POINT_TRIES = 50  # draws of a free, reachable point before a passer-by settles for a place


@dataclass(frozen=True)
class Asking:
    """`person` asks for a task every `every` s on average: one of `postures`, drawn at
    random, held `hold` s about `distance` m in front of the robot.  `offers`: the postures
    that hand the robot an object; `receives`: those whose task hands the person one."""

    person: str
    every: float
    postures: tuple[Posture, ...]
    hold: float = 6.0
    distance: float = 4.0
    offers: frozenset[Posture] = frozenset({Posture.KNEELING_WITH_OBJECT})
    receives: frozenset[Posture] = frozenset()


@dataclass(frozen=True)
class Passing:
    """`person` crosses the scene every `every` s on average."""

    person: str
    every: float


@dataclass(frozen=True)
class Standing:
    """`person` stands about `distance` m in front of the robot for `duration` s, every
    `every` s on average, asking nothing."""

    person: str
    every: float
    duration: float = 20.0
    distance: float = 4.0


Habit = Asking | Passing | Standing


@dataclass(frozen=True)
class Population:
    """Habits, and the named points of the world (`places`) passers-by may walk to."""

    habits: tuple[Habit, ...] = field(default_factory=tuple)
    places: tuple[Point, ...] = ()


def arrival_times(rng: np.random.Generator, every: float, duration: float) -> list[float]:
    """The times in [0, duration) of a Poisson process of mean interval `every`."""
    if not every > 0:
        raise ValueError(f"a mean interval must be above zero, not {every}")
    times: list[float] = []
    t = float(rng.exponential(every))
    while t < duration:
        times.append(round(t, 3))
        t += float(rng.exponential(every))
    return times


def expand(population: Population, world: WorldSpec, duration: float, seed: int) -> tuple[Cue, ...]:
    """The cues `population` makes in `world` over `duration` seconds under `seed`, in the
    order of their times (ties by person)."""
    people = {person.name: person for person in world.people}
    drawer = _Drawer(world, population.places)
    cues: list[Cue] = []
    for habit in population.habits:
        if habit.person not in people:
            continue
        rng = generator(seed, f"population/{type(habit).__name__}/{habit.person}")
        times = arrival_times(rng, habit.every, duration)
        if isinstance(habit, Asking):
            cues += drawer.asking(habit, times, rng)
        elif isinstance(habit, Passing):
            cues += [Cue(habit.person, At(t), drawer.crossing(rng)) for t in times]
        else:
            home = people[habit.person].start
            cues += [
                Cue(
                    habit.person,
                    At(t),
                    (
                        Approach(habit.distance),
                        ShowPosture(Posture.STANDING, habit.duration),
                        *drawer.going_back(home, rng),
                    ),
                )
                for t in times
            ]
    assert all(isinstance(cue.trigger, At) for cue in cues)
    return tuple(sorted(cues, key=lambda cue: (cue.trigger.time, cue.person)))  # type: ignore[union-attr]


class _Drawer:
    """The world's exits, places and free floor, for drawing where people go."""

    def __init__(self, world: WorldSpec, places: tuple[Point, ...]) -> None:
        self.world = world
        self.exits = list(world.exits)
        self.places = list(places)
        self._grid: WalkableGrid | None = None

    @property
    def grid(self) -> WalkableGrid:
        if self._grid is None:  # built only for passers-by
            self._grid = WalkableGrid(self.world)
        return self._grid

    def asking(self, habit: Asking, times: list[float], rng: np.random.Generator) -> list[Cue]:
        home = next(person.start for person in self.world.people if person.name == habit.person)
        held = sum(obj.held_by == habit.person for obj in self.world.objects)
        cues = []
        for t in times:
            choices = [p for p in habit.postures if p not in habit.offers or held > 0]
            if not choices:
                break
            posture = choices[int(rng.integers(len(choices)))]
            hold = habit.hold
            if posture in habit.offers:
                held -= 1
                hold = max(hold, OFFER_HOLD)
            actions: list[Action] = [Approach(habit.distance), ShowPosture(posture, hold)]
            if posture in habit.receives:
                actions.append(Receive(RECEIVE_WAIT))
            actions += self.going_back(home, rng)
            cues.append(Cue(habit.person, At(t), tuple(actions)))
        return cues

    def going_back(self, home: Point, rng: np.random.Generator) -> tuple[Action, ...]:
        """Back to their place, or out by the nearest exit, at even odds."""
        if self.exits and rng.random() < 0.5:
            return (Leave(),)
        return (WalkTo((home,)),)

    def crossing(self, rng: np.random.Generator) -> tuple[Action, ...]:
        """In by an exit, through one or two random points, out by an exit."""
        ends = self.exits or [person.start for person in self.world.people]
        entry = ends[int(rng.integers(len(ends)))]
        way = [entry]
        for _ in range(1 + int(rng.integers(2))):
            way.append(self._point(rng, way[-1]))
        out = ends[int(rng.integers(len(ends)))]
        route: list[Point] = []
        for a, b in zip(way, [*way[1:], out], strict=True):
            route += [(round(x, 2), round(y, 2)) for x, y in self.grid.plan(a, b) or [b]]
        return (Appear(entry), WalkTo(tuple(route)), Leave(out))

    def _point(self, rng: np.random.Generator, start: Point) -> Point:
        if self.places and rng.random() < 0.5:
            return self.places[int(rng.integers(len(self.places)))]
        xmin, ymin, xmax, ymax = self.world.bounds
        for _ in range(RANDOM_POINT_TRIES):
            point = (
                round(float(rng.uniform(xmin, xmax)), 2),
                round(float(rng.uniform(ymin, ymax)), 2),
            )
            if self.grid.is_free(point) and self.grid.plan(start, point) is not None:
                return point
        return self.places[0] if self.places else start


def gaps(cues: tuple[Cue, ...], person: str) -> list[float]:
    """The intervals between one person's cues, for checking rates."""
    times = [
        cue.trigger.time for cue in cues if cue.person == person and isinstance(cue.trigger, At)
    ]
    return [b - a for a, b in itertools.pairwise(times)]


__all__ = [
    "OFFER_HOLD",
    "RECEIVE_WAIT",
    "Asking",
    "Habit",
    "Passing",
    "Population",
    "Standing",
    "arrival_times",
    "expand",
    "gaps",
]
