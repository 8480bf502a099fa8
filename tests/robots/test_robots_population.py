"""A population's habits drawn into cues: deterministic per seed, at the declared rates, only
for people the world has, and with the actions each habit promises."""

from __future__ import annotations

import itertools
import math
import statistics

import numpy as np
import pytest
from robots_helpers import person, room

from bnet.robots import Approach, At, CarryObject, Leave, Posture, Receive, ShowPosture, WalkTo
from bnet.robots.population import (
    OFFER_HOLD,
    RECEIVE_WAIT,
    Asking,
    Passing,
    Population,
    Standing,
    arrival_times,
    expand,
    gaps,
)
from bnet.robots.scenario import Appear, Scenario, validate_scenario

TASK_POSTURES = (Posture.KNEELING, Posture.ARMS_UP, Posture.KNEELING_WITH_OBJECT)


def world(**extra: object):
    return room(
        people=(
            person("Ann", at=(1.0, 3.5)),
            person("Bob", "blue", at=(5.0, 3.5)),
            person("Eve", "green", at=(5.5, 0.5), known=False),
        ),
        exits=((0.2, 2.0), (5.8, 2.0)),
        **extra,
    )


def day(**asking: object) -> Population:
    return Population(
        (
            Asking("Ann", 360.0, TASK_POSTURES, **asking),  # type: ignore[arg-type]
            Asking("Bob", 360.0, TASK_POSTURES, **asking),  # type: ignore[arg-type]
            Passing("Eve", 600.0),
            Standing("Eve", 900.0, duration=20.0),
        ),
        places=((3.0, 1.0),),
    )


def test_the_same_seed_draws_the_same_cues_and_another_seed_others() -> None:
    first = expand(day(), world(), 3600.0, seed=5)
    assert first == expand(day(), world(), 3600.0, seed=5)
    assert first != expand(day(), world(), 3600.0, seed=6)
    assert [cue.trigger.time for cue in first] == sorted(cue.trigger.time for cue in first)


def test_a_habit_added_changes_no_other_habits_times() -> None:
    alone = Population((Asking("Ann", 360.0, TASK_POSTURES),))
    times = [cue.trigger for cue in expand(alone, world(), 3600.0, 1)]
    together = expand(day(), world(), 3600.0, 1)
    assert [cue.trigger for cue in together if cue.person == "Ann"] == times


@pytest.mark.parametrize("every", [30.0, 360.0])
def test_gaps_are_exponential_with_the_declared_mean(every: float) -> None:
    rng = np.random.default_rng(0)
    duration = every * 4000
    times = arrival_times(rng, every, duration)
    spaced = np.diff(times)
    assert statistics.fmean(spaced) == pytest.approx(every, rel=0.05)
    # Exponential: the standard deviation equals the mean, and about 1 - 1/e fall below it.
    assert statistics.pstdev(spaced) == pytest.approx(every, rel=0.08)
    assert np.mean(spaced < every) == pytest.approx(1 - np.exp(-1), abs=0.03)
    assert len(times) == pytest.approx(duration / every, rel=0.05)


def test_the_expansion_keeps_the_rate_of_each_habit() -> None:
    found = [g for seed in range(40) for g in gaps(expand(day(), world(), 7200.0, seed), "Bob")]
    assert statistics.fmean(found) == pytest.approx(360.0, rel=0.1)


def test_two_users_sometimes_ask_within_seconds_and_a_user_sometimes_asks_again() -> None:
    near_together = repeated = 0
    for seed in range(30):
        cues = expand(day(), world(), 3600.0, seed)
        asks = [cue for cue in cues if cue.person in ("Ann", "Bob")]
        near_together += sum(
            1
            for a, b in itertools.pairwise(asks)
            if a.person != b.person and b.trigger.time - a.trigger.time < 30.0
        )
        for who in ("Ann", "Bob"):
            shown = [
                (cue.trigger.time, cue.actions[1].posture) for cue in asks if cue.person == who
            ]
            repeated += sum(
                1
                for (t1, p1), (t2, p2) in itertools.pairwise(shown)
                if p1 == p2 and t2 - t1 < 300.0
            )
    assert near_together >= 5  # about 30 s / 360 s of the asks, two ways, 30 hours
    assert repeated >= 5


def test_no_cue_for_someone_the_world_does_not_have() -> None:
    population = Population((Asking("Zed", 60.0, TASK_POSTURES), Passing("Eve", 600.0)))
    cues = expand(population, world(), 3600.0, 2)
    assert cues and {cue.person for cue in cues} == {"Eve"}


def test_a_user_asking_walks_up_shows_one_of_their_postures_and_goes_back() -> None:
    cues = expand(Population((Asking("Ann", 120.0, (Posture.KNEELING,)),)), world(), 3600, 3)
    assert len(cues) > 10
    sides = set()
    for cue in cues:
        approach, show, back = cue.actions
        assert approach == Approach(4.0)
        assert show == ShowPosture(Posture.KNEELING, 6.0)
        assert back in (Leave(), WalkTo(((1.0, 3.5),)))
        sides.add(type(back))
    assert sides == {Leave, WalkTo}  # so they come from their place and from an exit


def test_an_object_is_offered_only_while_one_is_left_and_held_out_until_taken() -> None:
    parcel = CarryObject("parcel", (1.0, 3.5), "cyan", size=0.3, held_by="Ann")
    two = world(objects=(parcel, CarryObject("box", (1.0, 3.5), "cyan", 0.3, held_by="Ann")))
    population = Population((Asking("Ann", 60.0, TASK_POSTURES),))
    for spec, objects in ((world(), 0), (world(objects=(parcel,)), 1), (two, 2)):
        shows = [cue.actions[1] for cue in expand(population, spec, 3600.0, 4)]
        offered = [show for show in shows if show.posture is Posture.KNEELING_WITH_OBJECT]
        assert len(offered) == objects
        assert all(show.duration == OFFER_HOLD for show in offered)


def test_a_user_asking_to_be_handed_something_waits_to_receive_it() -> None:
    population = Population(
        (Asking("Ann", 120.0, (Posture.KNEELING, Posture.ARMS_UP),
                receives=frozenset({Posture.KNEELING})),)
    )  # fmt: skip
    for cue in expand(population, world(), 3600.0, 7):
        waits = [action for action in cue.actions if isinstance(action, Receive)]
        handed = cue.actions[1].posture is Posture.KNEELING
        assert waits == ([Receive(RECEIVE_WAIT)] if handed else [])


def test_a_passer_by_enters_at_an_exit_crosses_free_floor_and_leaves() -> None:
    spec = world()
    cues = expand(Population((Passing("Eve", 60.0),), ((3.0, 1.0),)), spec, 3600.0, 8)
    assert len(cues) > 20
    for cue in cues:
        appear, walk, leave = cue.actions
        assert isinstance(appear, Appear) and appear.position in spec.exits
        assert isinstance(leave, Leave) and leave.exit in spec.exits
        assert isinstance(walk, WalkTo)
        end = walk.points[-1]  # at the exit, or the free floor nearest it
        assert math.dist(end, leave.exit) < 0.5
        for x, y in walk.points:
            assert 0.0 < x < 6.0 and 0.0 < y < 4.0
    validate_scenario(Scenario(cues), spec)


def test_someone_standing_comes_up_and_stands_asking_nothing() -> None:
    cues = expand(Population((Standing("Eve", 300.0, 15.0, 3.0),)), world(), 3600.0, 9)
    assert cues
    for cue in cues:
        assert cue.actions[:2] == (Approach(3.0), ShowPosture(Posture.STANDING, 15.0))
        assert isinstance(cue.trigger, At)


def test_a_mean_interval_of_zero_is_refused() -> None:
    with pytest.raises(ValueError, match="above zero"):
        arrival_times(np.random.default_rng(0), 0.0, 10.0)
