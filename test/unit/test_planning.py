"""farmbot_rosplan.planning: the planner interface's run and its input rules, without ROS.

(run_planner with stub planners and request_config: test_problem_interface.py and
test_request_confinement.py.)
"""
import math
import os
import sys

import pytest

from farmbot_rosplan.errors import PlannerError
from farmbot_rosplan.paths import PDDL_DIR
from farmbot_rosplan.planners.parsers import PlanParseError
from farmbot_rosplan.planners.results import FoundPlan, PlanResult, PlanStatus
from farmbot_rosplan.planning import (PlannerConfig, PlanningOutcome, RouteSummary, check_planners,
                                      named_commands, newer_than, plan_from_output, run_planner)
from farmbot_rosplan.pddl.plan import Plan, PlanAction


def test_a_file_is_newer_only_when_modified_after_the_message(tmp_path):
    path = tmp_path / "plan.pddl"
    assert newer_than(str(path), 0.0) is None            # no file
    assert newer_than("", 0.0) is None                   # no path configured
    path.write_text("(move a b)\n")
    os.utime(path, (2000.0, 2000.0))
    assert newer_than(str(path), 1000.0) == path
    assert newer_than(str(path), 2000.0) is None         # not after: the message is as new
    assert newer_than(str(path), 3000.0) is None
    assert newer_than(str(tmp_path), 0.0) is None        # a directory is not a file


def test_a_plan_file_or_the_last_plan_of_a_planners_output():
    assert plan_from_output("(move home posa)\n(move posa posb)\n", "f").actions[1].args == ("posa", "posb")
    ff = "ff: found legal plan as follows\nstep    0: MOVE HOME POSA\n         1: MOVE POSA POSB\n"
    plan = plan_from_output(ff, "ff stdout")    # not a plan file: the planner's output, split
    assert [a.name for a in plan.actions] == ["move", "move"]
    with pytest.raises(PlanParseError):
        plan_from_output("no plan here at all", "stdout")


def _plan(*moves):
    return Plan(tuple(PlanAction("move", m) for m in moves))


def test_the_best_plan_time_is_the_best_plans_time():
    plans = (FoundPlan(_plan(("a", "b"), ("b", "c")), 0.5, None, 9.0), FoundPlan(_plan(("a", "c")), 1.5, None, 4.0))
    result = PlanResult("lama", PlanStatus.SOLVED, plans, 0, 2.0, "")
    assert (result.best_plan_time, result.best.time, result.wall_time) == (1.5, 1.5, 2.0)
    assert PlanResult("lama", PlanStatus.TIMEOUT, (), None, 2.0, "").best_plan_time is None


def test_an_outcome_names_its_times_as_the_planner_result_does(tmp_path):
    code = "print('(move home posa)')"
    config = PlannerConfig(planner_command=f"{sys.executable} -c \"{code}\" DOMAIN PROBLEM",
                           domain_path=str(PDDL_DIR / "domain-classical.pddl"),
                           problem_path=str(PDDL_DIR / "problems" / "scenario2.pddl"), data_path=str(tmp_path),
                           validate=False)
    outcome = run_planner(config, None)
    assert outcome.plan_found and outcome.plans_found == 1
    assert 0.0 <= outcome.best_plan_time <= outcome.wall_time
    failed = PlanningOutcome(False, "error", "no domain_path is set")
    assert (failed.best_plan_time, failed.wall_time, failed.move_saved) == (None, 0.0, None)


def test_the_move_saved_by_the_route_optimiser():
    from farmbot_rosplan.routes import RouteReport
    report = RouteReport(_plan(("a", "b")), True, 30.0, 20.0, 0.1, "fast-tsp", 2, 1, "")
    assert PlanningOutcome(True, "solved", "", route=RouteSummary.of(report)).move_saved == 10.0
    unmeasured = RouteReport(_plan(("a", "b")), False, math.nan, math.nan, 0.0, "fast-tsp", 0, 0, "not optimised")
    assert PlanningOutcome(True, "solved", "", route=RouteSummary.of(unmeasured)).move_saved is None


def test_planner_commands_and_the_start_check():
    assert named_commands({"b": "x DOMAIN PROBLEM", "a": "y DOMAIN PROBLEM"}) == \
        (("a", "y DOMAIN PROBLEM"), ("b", "x DOMAIN PROBLEM"))
    assert named_commands(None) == ()
    with pytest.raises(PlannerError, match="must map planner names"):
        named_commands(["x"])
    check_planners(PlannerConfig(planner="ff"))
    with pytest.raises(PlannerError, match="unknown planner 'popf'"):
        check_planners(PlannerConfig(planner="popf"))
    with pytest.raises(PlannerError, match="name of a planner adapter"):
        check_planners(PlannerConfig(planner_commands=(("ff", "ff DOMAIN PROBLEM"),)))
    with pytest.raises(PlannerError, match="^warp: "):
        check_planners(PlannerConfig(planner_commands=(("warp", "warp -o domain"),)))


def test_a_problem_or_plan_that_cannot_be_written_is_an_io_error_not_no_plan(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    code = "print('(move home posa)')"
    base = dict(planner_command=f"{sys.executable} -c \"{code}\" DOMAIN PROBLEM",
                domain_path=str(PDDL_DIR / "domain-classical.pddl"), validate=False)
    problem = (PDDL_DIR / "problems" / "scenario2.pddl").read_text()
    outcome = run_planner(PlannerConfig(problem_path=str(blocker / "problem.pddl"), **base), problem)
    assert (outcome.plan_found, outcome.status) == (False, "io-error")
    assert f"cannot write {blocker / 'problem.pddl'}" in outcome.message
    plan_dir = PlannerConfig(problem_path=str(PDDL_DIR / "problems" / "scenario2.pddl"),
                             data_path=str(blocker / "data"), **base)
    outcome = run_planner(plan_dir, None)
    assert (outcome.plan_found, outcome.status) == (False, "io-error") and "cannot write" in outcome.message
