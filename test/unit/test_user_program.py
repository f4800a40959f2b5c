"""The gardener's own program: prepare_world --app (what farm.launch app:=FILE runs before any
node starts) and the controller's no-planner success when a transition's goals already hold."""
import json

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.app.controller import NO_PLANNER, AppController, ControllerConfig
from farmbot_rosplan.app.loader import load_program
from farmbot_rosplan.cli.prepare_world import main as prepare_world

from test_app_controller import World

pytest.importorskip("tarski")

HERB = paths.APPS_DIR / "herb_patch.json"
TIE = paths.PACKAGE_ROOT / "test" / "rostest" / "data" / "app_three_way_tie.json"


@pytest.mark.parametrize("garden", ["small", "large"])
def test_the_readme_example_validates_on_both_gardens(garden, tmp_path, capsys):
    out = tmp_path / "app.json"
    assert prepare_world(["--what", "app", "--garden", garden, "--domain", "cost", f"--app={HERB}", "-o",
                          str(out)]) == 0
    data = json.loads(out.read_text())
    assert [t["name"] for t in data["Transitions"]] == ["sow", "check-soil", "water", "look-for-weeds",
                                                       "pull-weeds", "park"]
    assert data["States"] == json.loads(HERB.read_text())["States"]


def test_full_format_passes_unchanged(tmp_path, capsys):
    out = tmp_path / "app.json"
    assert prepare_world(["--what", "app", "--domain", "classical", f"--app={TIE}", "-o", str(out)]) == 0
    assert load_program(str(out)).to_json() == load_program(str(TIE)).to_json()


def test_a_compact_template_is_instantiated_on_the_garden(tmp_path, capsys):
    template = {"States": ["a", "b"], "Transitions": [
        {"name": "look", "StartState": "a", "EndState": "b", "Guards": [], "MaintenanceGoals": [],
         "AchievementGoals": [{"foreach": "plant", "predicate": "checked-weed-exist",
                               "parameters": {"x": "{position}"}}]},
        {"name": "back", "StartState": "b", "EndState": "a"}]}
    src, out = tmp_path / "t.json", tmp_path / "app.json"
    src.write_text(json.dumps(template))
    assert prepare_world(["--what", "app", "--garden", "small", f"--app={src}", "-o", str(out)]) == 0
    goals = json.loads(out.read_text())["Transitions"][0]["AchievementGoals"]
    assert [g["parameters"]["x"] for g in goals] == [f"position{i}" for i in range(1, 16)]


def test_every_error_with_its_json_path_and_nothing_written(tmp_path, capsys):
    bad = json.loads(TIE.read_text())
    bad["States"].append("home")
    t = bad["Transitions"]
    t[0]["AchievementGoals"][0]["parameters"] = {"x": "position99"}          # not in the small garden
    t[1]["AchievementGoals"][0]["predicate"] = "farmbot-near"
    t[2]["AchievementGoals"][0]["parameters"] = {"x": "position1", "y": "home"}
    t[3]["StartState"] = "nowhere"
    t[4]["AchievementGoals"][0]["parameters"] = {"x": "plant1"}
    src, out = tmp_path / "bad.json", tmp_path / "app.json"
    src.write_text(json.dumps(bad))
    assert prepare_world(["--what", "app", "--garden", "small", f"--app={src}", "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert f"{src}: 6 error(s)" in err
    for where in ("$.States[3]: duplicate state 'home'",
                  "$.Transitions[0].AchievementGoals[0].parameters.x: unknown object 'position99'",
                  "$.Transitions[1].AchievementGoals[0].predicate: unknown predicate 'farmbot-near'",
                  "$.Transitions[2].AchievementGoals[0].parameters: farmbot-at takes 1 parameter(s)",
                  "$.Transitions[3].StartState: unknown state 'nowhere'",
                  "$.Transitions[4].AchievementGoals[0].parameters.x: object 'plant1' is a plant"):
        assert where in err, err
    assert not out.exists()


def test_a_missing_or_broken_file_is_one_line(tmp_path, capsys):
    src = tmp_path / "broken.json"
    src.write_text('{"States": [')
    assert prepare_world(["--what", "app", f"--app={src}", "-o", str(tmp_path / "a.json")]) == 1
    assert f"{src}:1: invalid JSON" in capsys.readouterr().err
    assert prepare_world(["--what", "app", f"--app={tmp_path / 'none.json'}", "-o", str(tmp_path / "a.json")]) == 1
    assert "none.json" in capsys.readouterr().err


def test_goals_that_already_hold_succeed_without_a_planner_call():
    program = load_program({"States": ["s", "t"], "Transitions": [
        {"name": "go", "StartState": "s", "EndState": "t",
         "AchievementGoals": [{"predicate": "at", "parameters": {"x": "home"}}]},
        {"name": "back", "StartState": "t", "EndState": "s",
         "AchievementGoals": [{"predicate": "far", "parameters": {"x": "home"}}]}]})
    world = World(facts=[program.transition("go").achievement[0]])
    report = AppController(program, world, world, world, ControllerConfig(transitions=3)).run()
    assert report.completed and report.sequence == ("go", "back", "go")
    first = report.transitions[0]
    assert (first.succeeded, first.planner, first.planning_time, first.planner_limit, first.plan_length) == \
        (True, NO_PLANNER, 0.0, 0.0, 0)
    # only 'back' planned and dispatched; the second 'go' found its goal still holding
    assert world.calls == [("plan", "lama"), ("dispatch",)]


def test_a_garden_file_with_its_own_position_names_and_an_app_naming_them(tmp_path, capsys):
    garden = json.loads((paths.GARDENS_DIR / "small.json").read_text())
    names = ["rose", "mint", "basil-3", "bed_a"] + [f"row2-{i}" for i in range(11)]
    for pos, name in zip(garden["positions"], names):
        pos["name"] = name
    garden["name"] = "mine"
    gfile = tmp_path / "mine.json"
    gfile.write_text(json.dumps(garden))
    app = {"States": ["s", "t"], "Transitions": [
        {"name": "visit-mint", "StartState": "s", "EndState": "t",
         "AchievementGoals": [{"predicate": "farmbot-at", "parameters": {"x": "mint"}}]},
        {"name": "look", "StartState": "t", "EndState": "s",
         "AchievementGoals": [{"foreach": "plant", "predicate": "checked-weed-exist",
                               "parameters": {"x": "{position}"}}]}]}
    afile, out = tmp_path / "app.json", tmp_path / "out.json"
    afile.write_text(json.dumps(app))
    assert prepare_world(["--what", "app", "--garden", str(gfile), f"--app={afile}", "-o", str(out)]) == 0
    data = json.loads(out.read_text())
    assert [g["parameters"]["x"] for g in data["Transitions"][1]["AchievementGoals"]] == names
    app["Transitions"][0]["AchievementGoals"][0]["parameters"]["x"] = "position2"    # not in this garden
    afile.write_text(json.dumps(app))
    assert prepare_world(["--what", "app", "--garden", str(gfile), f"--app={afile}", "-o", str(out)]) == 1
    assert "$.Transitions[0].AchievementGoals[0].parameters.x: unknown object 'position2'" in capsys.readouterr().err
