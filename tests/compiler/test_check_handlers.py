"""Every kind the checks' tables name has its handler, so adding one is an entry and a handler."""

from __future__ import annotations

from bnet.compiler import scenarios, worlds


def test_every_world_element_kind_and_property_type_has_a_handler() -> None:
    for kind, spec in worlds.ELEMENTS.items():
        assert callable(getattr(worlds._WorldChecker, f"add_{kind}", None)), kind
        for prop, type_name in spec.props.items():
            handler = getattr(worlds._WorldChecker, f"value_{type_name}", None)
            assert callable(handler), (kind, prop, type_name)


def test_every_scenario_verb_has_a_handler() -> None:
    for verb in scenarios.VERBS:
        assert callable(getattr(scenarios._ScenarioChecker, f"act_{verb}", None)), verb
