"""farm.launch's argument check and farm_launch's verdict (launchcheck), without roslaunch."""
import json
import math
import os
import re
import time

import pytest

from farmbot_rosplan import launchcheck as lc
from farmbot_rosplan.app.node_params import APP_CONTROLLER
from farmbot_rosplan.params import BOOL, TIME_SCALE, Float, Int, ParamError, read_params
from farmbot_rosplan.planners import PLANNER_NAMES, make_planner
from farmbot_rosplan.sim.config import parse_time_scale
from farmbot_rosplan.sim.node_params import FARMBOT_SIM

DEFAULTS = {"domain": "cost", "planner": "lama", "fallback_planner": "lama-first", "sim": "true",
            "transitions": "21", "time_scale": "inf"}


def _check(**changes):
    return lc.check_farm_args({**DEFAULTS, **changes}, environ={})


def test_the_defaults_pass():
    assert _check() == []


@pytest.mark.parametrize("value", ["event", "inf", "EVENT", "100", "1", "0.5"])
def test_every_time_scale_a_node_reads_passes(value):
    assert _check(time_scale=value) == []
    # one parser: the simulator's and the APP controller's are the same function
    assert parse_time_scale(value) == TIME_SCALE(value) == next(
        p.parse for p in APP_CONTROLLER if p.name == "time_scale")(value)


@pytest.mark.parametrize("name,value", [("time_scale", "fast"), ("time_scale", "0"), ("transitions", "-1"),
                                        ("transitions", "2.5"), ("planner_time_limit", "0"),
                                        ("stop_grace", "-3"), ("log_max_mb", "lots"), ("sim", "maybe"),
                                        ("view", "yes please"), ("weed_spawn_probability", "2"),
                                        ("domain", "costs"), ("mqtt_port", "-1")])
def test_a_value_no_node_reads_is_refused_in_one_line_naming_the_argument(name, value):
    lines = _check(**{name: value})
    assert len(lines) == 1 and lines[0].startswith(f"farm.launch: {name}:={value} is not "), lines
    assert "\n" not in lines[0]


def test_event_time_is_infinite_and_the_parsers_refuse_with_a_value_error():
    assert TIME_SCALE("event") == math.inf
    with pytest.raises(ValueError, match="time_scale: 'x' is not a time scale"):
        TIME_SCALE("x")
    assert BOOL("TRUE") is True and BOOL(0) is False and Int(minimum=0)(3) == 3
    with pytest.raises(ParamError):
        Float(above=0)("nan")


def test_an_unknown_planner_names_the_known_ones_and_the_close_one():
    (line,) = _check(planner="FF", domain="classical")
    assert "planner:=FF is not a planner; did you mean planner:=ff?" in line
    assert ", ".join(PLANNER_NAMES) in line
    (line,) = _check(fallback_planner="warp")
    assert line.startswith("farm.launch: fallback_planner:=warp is not a planner")
    assert _check(fallback_planner="") == []     # no fallback


def test_a_planner_that_cannot_read_the_domain_is_refused_saying_what_would_work():
    (line,) = _check(planner="ff")
    assert "planner:=ff cannot read the cost domain (ff does not read :action-costs)" in line
    assert "domain:=classical" in line and "lama" in line
    assert _check(planner="ff", domain="classical") == []


def test_each_adapter_declares_the_requirements_it_reads():
    for name in PLANNER_NAMES:
        planner = make_planner(name)
        assert ":strips" in planner.requirements
        assert (":action-costs" in planner.requirements) == planner.accepts_costs, name
    assert make_planner("ff").unread_requirements((":strips", ":action-costs")) == (":action-costs",)


def test_sim_false_needs_credentials_and_only_their_presence_is_looked_at(tmp_path):
    (line,) = lc.check_farm_args({**DEFAULTS, "sim": "false"}, environ={})
    assert line.startswith("farm.launch: sim:=false needs a real FarmBot's credentials")
    assert lc.check_farm_args({**DEFAULTS, "sim": "false"}, environ={"FARMBOT_TOKEN": "secret-jwt"}) == []
    pair = {"FARMBOT_EMAIL": "a@b.c", "FARMBOT_PASSWORD": "pw"}
    assert lc.check_farm_args({**DEFAULTS, "sim": "false"}, environ=pair) == []
    (line,) = lc.check_farm_args({**DEFAULTS, "sim": "false"},
                                 environ={"FARMBOT_CREDENTIALS": str(tmp_path / "none.json")})
    assert "does not exist" in line and "secret" not in line


def test_every_farm_launch_argument_is_checked_and_passed_to_the_check():
    declared = lc.declared_args(lc.FARM_LAUNCH)
    assert "transitions" in declared and "store" not in declared      # store has a fixed value
    assert set(declared) == set(lc.FARM_ARGS), set(declared) ^ set(lc.FARM_ARGS)
    text = lc.FARM_LAUNCH.read_text()
    command = re.search(r'--what check ([^"]*)"', text).group(1)
    assert sorted(lc.assignments(command.split())) == sorted(declared)


def test_an_undeclared_argument_is_named_with_the_closest_declared_one():
    declared = lc.declared_args(lc.FARM_LAUNCH)
    (line,) = lc.undeclared(["transitons", "garden"], declared)
    assert line == "farm.launch: transitons:= is not an argument of farm.launch; did you mean transitions:=?"
    (line,) = lc.undeclared(["zzz"], declared)
    assert "it declares" in line and "transitions" in line


@pytest.mark.parametrize("argv,expected", [
    (["/usr/bin/python3", "/opt/ros/noetic/bin/roslaunch", "farmbot_rosplan", "farm.launch", "transitons:=3"],
     {"transitons": "3"}),
    (["roslaunch", "-p", "11312", "--screen", "farmbot_rosplan", "farm.launch", "a:=1", "__name:=x"], {"a": "1"}),
    (["roslaunch", str(lc.FARM_LAUNCH), "a:=1"], {"a": "1"}),
    (["roslaunch", "--port=1", "farmbot_rosplan", "farm.launch"], {}),
])
def test_the_parents_arguments_are_read_when_it_is_roslaunch_on_farm_launch(argv, expected):
    assert lc.roslaunch_assignments(argv) == expected


@pytest.mark.parametrize("argv", [
    ["roslaunch", "farmbot_rosplan", "other.launch", "a:=1"],                 # farm.launch included
    ["roslaunch", "farmbot_rosplan", "farm.launch", "x.launch", "a:=1"],      # several files
    ["roslaunch", "--args", "/app_controller", "farmbot_rosplan", "farm.launch"],
    ["/usr/bin/python3", "-m", "pytest", "a:=1"],                             # rostest, the API
    ["roslaunch", "--unknown-option", "farmbot_rosplan", "farm.launch"],
])
def test_any_other_parent_is_not_read(argv):
    assert lc.roslaunch_assignments(argv) is None


def test_this_process_parent_is_not_roslaunch():
    assert lc.parent_assignments() is None


def _report(**fields):
    return {"config": {"transitions": 2}, "completed": False, "stop_reason": "", "transition_count": 0,
            "transitions": [], **fields}


def test_the_verdict_is_zero_only_when_the_run_did_what_it_was_asked():
    ok = lc.run_verdict(_report(completed=True, transition_count=2), "/r.json")
    assert ok.code == 0 and "completed: 2 transition(s)" in ok.reason
    early = lc.run_verdict(_report(transition_count=1, stop_reason="transition t1 failed: x"), "/r.json")
    assert early.code == 1 and "stopped after 1 of 2 transition(s): transition t1 failed: x" in early.reason
    warp = lc.run_verdict(_report(config={"transitions": 21},
                                  stop_reason="unknown planner 'warp'; the known planners are lama"), "/r.json")
    assert warp.code != 0 and "unknown planner 'warp'" in warp.reason
    sigint = "stopped by a shutdown (SIGINT) before the run ended"
    stopped = lc.run_verdict(_report(config={"transitions": 0}, stop_reason=sigint, transition_count=5,
                                     completed=True), "p")
    assert stopped.code == 0 and stopped.reason.startswith("farm_launch: stopped as asked after 5 transition(s)")
    assert lc.run_verdict(_report(stop_reason=sigint, transition_count=1), "p").code == 1   # asked for 2
    none = lc.run_verdict(None, "/w/report.json", 0)
    assert none.code == 1 and "no report written by this launch (/w/report.json)" in none.reason
    assert lc.run_verdict(None, "p", 3).code == 3


def test_a_report_older_than_the_launch_is_not_this_launchs(tmp_path):
    path = tmp_path / "report.json"
    path.write_text(json.dumps(_report(completed=True)))
    assert lc.read_fresh_report(str(path), time.time() - 60)["completed"] is True
    os.utime(path, (time.time() - 120, time.time() - 120))
    assert lc.read_fresh_report(str(path), time.time() - 60) is None
    assert lc.read_fresh_report(str(tmp_path / "none.json"), 0) is None


def test_the_node_tables_read_their_defaults_and_refuse_bad_values():
    values = read_params(FARMBOT_SIM, lambda name, default: default)
    assert values["garden"] == "small" and values["moisture_initial"] == 20.0
    with pytest.raises(ParamError, match="transitions: -1 is not an integer >= 0"):
        read_params(APP_CONTROLLER, lambda name, default: {"transitions": -1}.get(name, default or "x"))
    with pytest.raises(ParamError, match="app_path"):
        read_params(APP_CONTROLLER, lambda name, default: default)


def test_the_planner_time_limit_has_one_default():
    from farmbot_rosplan.app.controller import ControllerConfig
    from farmbot_rosplan.params import PLANNER_TIME_LIMIT
    from farmbot_rosplan.planning.run import PlannerConfig
    assert ControllerConfig().time_limit == PlannerConfig().planner_time_limit == PLANNER_TIME_LIMIT
    assert _check(planner_time_limit="") == [] and _check(planner_time_limit="2") == []
    for launch in ("farm.launch", "planning_system.launch", "includes/app_controller.launch",
                   "includes/rosplan_planner_interface.launch"):
        text = (lc.LAUNCH_DIR / launch).read_text()
        assert '<arg name="planner_time_limit" default="" />' in text, launch


def test_the_garden_models_values_have_one_default():
    """farm.launch and farmbot_sim.launch pass no moisture/weed value unless given: the models' own."""
    names = ("moisture_initial", "moisture_loss_per_second", "moisture_per_watering", "weed_period",
             "weed_spawn_probability", "weed_spawn_radius")
    for launch in ("farm.launch", "includes/farmbot_sim.launch"):
        text = (lc.LAUNCH_DIR / launch).read_text()
        for name in names:
            assert f'<arg name="{name}" default="" />' in text, (launch, name)
            assert _check(**{name: ""}) == []
    values = read_params(FARMBOT_SIM, lambda name, default: default)
    from farmbot_rosplan.sim.garden_state import MoistureModel, WeedModel
    assert (values["moisture_initial"], values["weed_period"]) == (MoistureModel().initial, WeedModel().period)


def test_prepare_world_prints_its_path_with_a_newline_and_checks_in_one_line_each(tmp_path, capsys, monkeypatch):
    from farmbot_rosplan.cli import prepare_world
    out = tmp_path / "initial.pddl"
    assert prepare_world.main(["--what", "problem", "--garden", "small", "-o", str(out)]) == 0
    assert capsys.readouterr().out == f"{out}\n"
    info = tmp_path / "info.json"
    monkeypatch.setenv(lc.INFO_ENV, str(info))
    args = [f"{k}:={v}" for k, v in {**DEFAULTS, "transitions": "-1", "report_path": "/w/r.json"}.items()]
    assert prepare_world.main(["--what", "check", *args]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == "farm.launch: transitions:=-1 is not an integer >= 0\n"
    assert json.loads(info.read_text()) == {"report_path": "/w/r.json",
                                            "refusals": ["farm.launch: transitions:=-1 is not an integer >= 0"]}
    assert prepare_world.main(["--what", "check", *[f"{k}:={v}" for k, v in DEFAULTS.items()]]) == 0


def test_farm_launch_refuses_an_undeclared_argument_before_roslaunch(capsys, monkeypatch):
    from farmbot_rosplan.cli import farm_launch
    monkeypatch.setattr(farm_launch.subprocess, "Popen", lambda *a, **k: pytest.fail("roslaunch was started"))
    assert farm_launch.main(["transitons:=3", "garden:=small"]) == 2
    assert capsys.readouterr().err.strip().splitlines()[-1] == \
        "farm.launch: transitons:= is not an argument of farm.launch; did you mean transitions:=?"
    assert farm_launch.main(["--launch", "planning_system.launch", "problem_pth:=x"]) == 2
    assert "did you mean problem_path:=?" in capsys.readouterr().err


def test_farm_launchs_verdict_reads_what_the_check_left(tmp_path):
    from farmbot_rosplan.cli.farm_launch import _verdict
    info, report = tmp_path / "info.json", tmp_path / "report.json"
    assert _verdict(info, time.time(), 1).code == 1                          # the check never ran
    info.write_text(json.dumps({"report_path": str(report), "refusals": ["farm.launch: a:=1 is bad"]}))
    assert _verdict(info, time.time(), 1) == lc.Verdict(2, "farm.launch: a:=1 is bad")
    info.write_text(json.dumps({"report_path": str(report), "refusals": []}))
    started = time.time() - 1
    report.write_text(json.dumps(_report(completed=True, transition_count=2)))
    assert _verdict(info, started, 0).code == 0
    assert _verdict(info, time.time() + 60, 0).code == 1                      # written before this launch


def test_a_required_node_that_died_is_named_and_fails_even_a_run_without_end():
    lines = ["[rosplan_knowledge_base-4] process has died [pid 12, exit code -9, cmd ...]",
             "================================================================================"
             "REQUIRED process [rosplan_knowledge_base-4] has died!",
             "REQUIRED process [app_controller-9] has died!", "REQUIRED process [rosplan_knowledge_base-4] has died!"]
    died = lc.died_nodes(lines)
    assert died == ("rosplan_knowledge_base",)
    sigint = "stopped by a shutdown (SIGINT) before the run ended"
    early = lc.run_verdict(_report(stop_reason=sigint, transition_count=1), "p", died=died)
    assert early.code == 1 and early.reason.endswith("required node(s) died: rosplan_knowledge_base "
                                                      "(their log: ROS_HOME/log/latest/)")
    endless = lc.run_verdict(_report(config={"transitions": 0}, stop_reason=sigint, completed=True), "p", died=died)
    assert endless.code == 1 and "rosplan_knowledge_base" in endless.reason
    done = lc.run_verdict(_report(completed=True, transition_count=2), "p", died=died)
    assert done.code == 0
