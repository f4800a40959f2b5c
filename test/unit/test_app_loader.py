"""APP JSON validation: every error with its JSON path and reason."""
import json

import pytest

from farmbot_rosplan.app.loader import Vocabulary, load_program
from farmbot_rosplan.errors import AppDefinitionError

VOCAB = Vocabulary(
    predicates={"plant-at": (("x", "position"), ("p", "plant")), "no-plant-at": (("x", "position"),)},
    objects={"position1": "position", "plant1": "plant", "home": "position"},
)


def program(**transition):
    t = {"name": "d0", "StartState": "p0", "EndState": "p1", "Guards": [], "MaintenanceGoals": [], "AchievementGoals": []}
    t.update(transition)
    return {"States": ["p0", "p1"], "Transitions": [t]}


def error_of(data):
    with pytest.raises(AppDefinitionError) as info:
        load_program(data, VOCAB)
    return str(info.value)


def test_a_valid_program_keeps_parameters_in_predicate_order():
    p = load_program(program(AchievementGoals=[{"predicate": "plant-at", "parameters": {"p": "plant1", "x": "position1"}}]), VOCAB)
    goal = p.transitions[0].achievement[0]
    assert goal.args == ("position1", "plant1")
    assert str(goal) == "(plant-at position1 plant1)"
    assert p.initial_state == "p0"


def test_unknown_state():
    assert "$.Transitions[0].EndState: unknown state 'p9'" in error_of(program(EndState="p9"))


def test_duplicate_names():
    data = program()
    data["Transitions"].append(dict(data["Transitions"][0]))
    data["States"].append("p0")
    msg = error_of(data)
    assert "$.Transitions[1].name: duplicate transition name 'd0'" in msg
    assert "$.States[2]: duplicate state 'p0'" in msg


def test_unknown_predicate():
    msg = error_of(program(Guards=[{"predicate": "flying", "parameters": {}}]))
    assert "$.Transitions[0].Guards[0].predicate: unknown predicate 'flying'" in msg


def test_wrong_parameter_names_and_arity():
    msg = error_of(program(Guards=[{"predicate": "plant-at", "parameters": {"x": "position1"}},
                                   {"predicate": "no-plant-at", "parameters": {"y": "position1"}}]))
    assert "$.Transitions[0].Guards[0].parameters: plant-at takes 2 parameter(s) (x, p), got x" in msg
    assert "$.Transitions[0].Guards[1].parameters: no-plant-at takes 1 parameter(s) (x), got y" in msg


def test_object_the_garden_does_not_have_and_wrong_type():
    msg = error_of(program(MaintenanceGoals=[{"predicate": "plant-at", "parameters": {"x": "position99", "p": "home"}}]))
    assert "$.Transitions[0].MaintenanceGoals[0].parameters.x: unknown object 'position99'" in msg
    assert "parameters.p: object 'home' is a position, plant-at wants a plant" in msg


def test_file_errors_name_the_file(tmp_path):
    bad = tmp_path / "app.json"
    bad.write_text('{"States": [\n  "p0",\n}')
    with pytest.raises(AppDefinitionError) as info:
        load_program(bad, VOCAB)
    assert str(info.value).startswith(f"{bad}:3: invalid JSON")
    with pytest.raises(AppDefinitionError, match="cannot read"):
        load_program(tmp_path / "missing.json", VOCAB)


def test_all_errors_are_reported_together():
    msg = error_of({"States": ["p0"], "Transitions": [{"name": "a", "StartState": "x", "EndState": "y", "Bogus": 1}]})
    assert "3 error(s)" in msg and "unknown key(s) 'Bogus'" in msg
