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


# --- issue 12, items 8, 9 and 12: every wrong JSON type gets its path; no tracebacks ----------
@pytest.mark.parametrize("change,message", [
    ({"StartState": ["p0"]}, "$.Transitions[0].StartState: must be a state name (a string), not a list"),
    ({"EndState": {"a": 1}}, "$.Transitions[0].EndState: must be a state name (a string), not an object"),
    ({"StartState": None}, "$.Transitions[0].StartState: must be a state name (a string), not null"),
    ({"StartState": 3}, "$.Transitions[0].StartState: must be a state name (a string), not a number"),
    ({"name": ["d0"]}, "$.Transitions[0].name: a transition needs a name"),
    ({"Guards": 7}, "$.Transitions[0].Guards: must be a list of propositions"),
    ({"Guards": ["plant-at"]}, "$.Transitions[0].Guards[0]: must be an object"),
    ({"Guards": [{"predicate": 5}]}, "$.Transitions[0].Guards[0]: must be an object"),
    ({"Guards": [{"predicate": "plant-at", "parameters": ["x"]}]}, "$.Transitions[0].Guards[0].parameters"),
    ({"Guards": [{"predicate": "plant-at", "parameters": {"x": 1, "p": "plant1"}}]}, "Guards[0].parameters"),
])
def test_wrong_json_types_are_errors_with_their_path(change, message):
    assert message in error_of(program(**change))


@pytest.mark.parametrize("data,message", [
    ({"States": "p0", "Transitions": []}, "$.States: must be a non-empty list"),
    ({"States": [["p0"]], "Transitions": []}, "$.States: must be a non-empty list"),
    ({"States": ["p0"], "Transitions": 5}, "$.Transitions: must be a list"),
    ({"States": ["p0"], "Transitions": ["d0"]}, "$.Transitions[0]: must be an object"),
    ([1, 2], "$: the program must be a JSON object"),
])
def test_wrong_top_level_types(data, message):
    assert message in error_of(data)


def test_huge_names_are_cut_short_in_the_errors():
    big = "x" * 1_000_000
    text = error_of(program(StartState=big, Guards=[{"predicate": big, "parameters": {}}],
                            AchievementGoals=[{"predicate": "no-plant-at", "parameters": {"x": big}}]))
    assert len(text) < 2000 and "1000002 characters" in text


# --- the template ------------------------------------------------------------------------------
from farmbot_rosplan.app.template import instantiate  # noqa: E402
from farmbot_rosplan.garden import load_garden  # noqa: E402


def template(**transition):
    t = {"name": "d0", "StartState": "p0", "EndState": "p1",
         "AchievementGoals": [{"predicate": "watered", "foreach": "plant",
                               "parameters": {"x": "{position}", "p": "{plant}"}}]}
    t.update(transition)
    return {"States": ["p0", "p1"], "Transitions": [t]}


def template_error(data):
    with pytest.raises(AppDefinitionError) as info:
        instantiate(data, load_garden("small"), "t.json")
    assert str(info.value).startswith("t.json: ")
    return str(info.value)


@pytest.mark.parametrize("data,message", [
    (template(Guards=[{"parameters": {"x": "home"}}]), "$.Transitions[0].Guards[0].predicate: a proposition needs"),
    (template(Guards=[{"predicate": "farmbot-at", "parameters": {"x": "{0}"}}]),
     "$.Transitions[0].Guards[0].parameters.x: cannot substitute {0}; known placeholders: none"),
    (template(AchievementGoals=[{"predicate": "watered", "foreach": "plant", "parameters": {"x": "{plant.x}"}}]),
     "cannot substitute {plant.x}; known placeholders: {i}, {position}, {plant}, {seed}"),
    (template(AchievementGoals=[{"predicate": "watered", "foreach": "plant", "parameters": {"x": "{i:>999999999}"}}]),
     "cannot substitute {i:>999999999}"),
    (template(Guards=[{"predicate": "farmbot-at", "parameters": {"x": "home}"}}]), "an unmatched brace"),
    (template(Guards=[{"predicate": "farmbot-at", "parameters": {"x": 5}}]), "parameters.x: must be an object name"),
    (template(Guards=[{"predicate": "farmbot-at", "parameters": ["x"]}]), "Guards[0].parameters: must map"),
    (template(Guards=7), "$.Transitions[0].Guards: must be a list of propositions, not a number"),
    (template(Guards=["farmbot-at"]), "$.Transitions[0].Guards[0]: must be an object"),
    (template(Guards=[{"predicate": "p", "foreach": "weed"}]), "Guards[0].foreach: unknown \"weed\""),
    ({"States": ["p0"], "Transitions": 5}, "$.Transitions: must be a list of transitions, not a number"),
    ({"States": ["p0"], "Transitions": ["d0"]}, "$.Transitions[0]: must be an object, not a string"),
    ({"States": 3, "Transitions": []}, "$.States: must be a list"),
    ([], "$: a template is a JSON object"),
])
def test_malformed_templates_are_errors_with_their_path(data, message):
    assert message in template_error(data)


def test_a_template_error_in_a_foreach_is_reported_once_and_all_errors_together():
    text = template_error(template(Guards=7, AchievementGoals=[
        {"predicate": "watered", "foreach": "plant", "parameters": {"x": "{nope}"}}]))
    assert text.count("{nope}") == 1 and "2 error(s)" in text


def test_the_shipped_template_still_instantiates():
    from farmbot_rosplan.app.template import load_template
    from farmbot_rosplan.cli.prepare_world import DEFAULT_TEMPLATE
    out = instantiate(load_template(DEFAULT_TEMPLATE), load_garden("small"))
    assert out["Transitions"] and all(isinstance(t, dict) for t in out["Transitions"])
