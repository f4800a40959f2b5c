"""The real planners on tiny problems: plans, VAL, statuses, and costs that LAPKT must not drop."""
from pathlib import Path

import pytest

from farmbot_rosplan.errors import PlannerError
from farmbot_rosplan.planners import DualBfwsPlanner, PlanStatus, make_planner

pytestmark = pytest.mark.planners

INPUTS = Path(__file__).parent / "data" / "planner_outputs" / "inputs"
VISIT = INPUTS / "visit-domain.pddl"
DETOUR = INPUTS / "detour-domain.pddl", INPUTS / "detour-problem.pddl"


def installed(planner):
    try:
        planner.check_installed()
    except PlannerError as err:
        pytest.skip(str(err))
    return planner


@pytest.mark.parametrize("name", ["ff", "bfws", "lama-first", "lama"])
def test_classical_planners_solve_and_val_agrees(name):
    result = installed(make_planner(name)).solve(VISIT, INPUTS / "visit-problem.pddl", time_limit=20)
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.best.validation.valid, result.best.validation.message
    visited = {a.args[1] for a in result.plan.actions}
    assert {"a", "b"} <= visited
    assert result.best.cost is None  # no metric and no distance given


@pytest.mark.parametrize("name", ["ff", "bfws", "lama-first"])
@pytest.mark.parametrize("problem", ["visit-deadend.pddl", "visit-unsolvable.pddl"])
def test_unsolvable_problems_are_reported_as_unsolvable(name, problem):
    result = installed(make_planner(name)).solve(VISIT, INPUTS / problem, time_limit=20)
    assert result.status is PlanStatus.UNSOLVABLE, result.message
    assert result.plans == ()
    assert result.message.startswith(name + ":")


@pytest.mark.parametrize("name", ["lama", "dual-bfws", "lama-fd26"])
def test_anytime_planners_improve_to_the_cheap_detour(name):
    result = installed(make_planner(name)).solve(*DETOUR, time_limit=5)
    assert result.status is PlanStatus.SOLVED, result.message
    assert all(p.validation.valid for p in result.plans)
    assert result.best.cost == 2.0  # VAL's value of the metric
    assert result.plans[0].cost == 100.0  # the first plan takes the direct road
    assert [p.time for p in result.plans] == sorted(p.time for p in result.plans)


def test_dual_bfws_uses_the_action_costs():
    """Unpatched LAPKT 0.2.1 gives every action cost 1 and never leaves the direct road."""
    with_costs = installed(DualBfwsPlanner()).solve(*DETOUR, time_limit=5)
    unit_costs = DualBfwsPlanner(keep_costs=False).solve(*DETOUR, time_limit=5)
    assert with_costs.best.cost == 2.0
    assert with_costs.best.cost < with_costs.plans[0].cost
    assert [p.cost for p in unit_costs.plans] == [100.0]


def test_lama_first_on_the_cost_problem():
    result = installed(make_planner("lama-first")).solve(*DETOUR, time_limit=20)
    assert result.status is PlanStatus.SOLVED and len(result.plans) == 1
    assert result.best.cost in (2.0, 100.0) and result.best.validation.valid


def test_ff_refuses_action_costs_with_the_reason():
    result = installed(make_planner("ff")).solve(*DETOUR, time_limit=20)
    assert result.status is PlanStatus.ERROR
    assert "syntax error in line 4, ':action-costs'" in result.message


def test_fast_downward_syntax_error_names_the_file():
    result = installed(make_planner("lama-first")).solve(
        INPUTS / "broken-domain.pddl", INPUTS / "visit-problem.pddl", time_limit=20)
    assert result.status is PlanStatus.ERROR
    assert result.exit_code == 30
    assert "Could not parse domain file" in result.message and "broken-domain.pddl" in result.message


def test_lama_stopped_by_the_time_limit_keeps_its_plans(tmp_path):
    """At 50 plants LAMA is still improving when the limit kills its process group."""
    from farmbot_rosplan import paths
    from farmbot_rosplan.garden.generator import watering_problem
    from farmbot_rosplan.garden.layouts import layout
    from farmbot_rosplan.pddl.reader import load_domain
    from farmbot_rosplan.pddl.writer import write_problem

    planner = installed(make_planner("lama"))
    domain = load_domain(paths.domain_path("cost"))
    problem = write_problem(watering_problem(50, "block", domain), domain, tmp_path / "watering-50.pddl")
    result = planner.solve(paths.domain_path("cost"), problem, time_limit=6, distance=layout("block", 50).distance)
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.exit_code < 0 and "stopped at the time limit of 6 s" in result.message
    assert all(p.validation.valid and p.cost == p.move_cost for p in result.plans)
    assert result.best.cost == min(p.cost for p in result.plans)
    assert all(p.time <= result.wall_time for p in result.plans)
