"""The five thesis scenarios (Appendix C) solved by every planner of their domain.

Every plan must pass VAL, and the observations of the thesis's Table III must
hold on the best plan. Classical problems (pddl/problems/scenarioN.pddl) go
to FF, BFWS, LAMA's first plan and LAMA; the cost versions
(scenarioN-cost.pddl) to LAMA, LAMA's first plan and Dual-BFWS. Anytime
planners get a few seconds (the scenarios are small; they usually finish
earlier). Classical plans get a move cost from the cost version's distances,
so both domains' plans are priced the same way.
"""
from pathlib import Path
from typing import List, Tuple

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.errors import PlannerError
from farmbot_rosplan.planners import PlanStatus, make_planner
from farmbot_rosplan.planners.distances import problem_distances

pytestmark = pytest.mark.planners

PROBLEMS = paths.PDDL_DIR / "problems"
CLASSICAL_PLANNERS = ("ff", "bfws", "lama-first", "lama")
COST_PLANNERS = ("lama", "lama-first", "dual-bfws")
ANYTIME_LIMIT = 5.0
LIMIT = 60.0  # non-anytime planners stop by themselves long before
PLANTS = {("posa", "a"), ("posb", "b"), ("posc", "c"), ("posd", "d")}

Step = Tuple[str, ...]


def steps(plan) -> List[Step]:
    return [(a.name, *a.args) for a in plan.actions]


def work(plan) -> List[Step]:
    """The plan without its moves."""
    return [s for s in steps(plan) if s[0] != "move"]


def final_position(plan, start: str = "home") -> str:
    position = start
    for step in steps(plan):
        if step[0] == "move":
            assert step[1] == position, f"{step} does not start where the FarmBot is ({position})"
            position = step[2]
    return position


def index_of(plan_steps: List[Step], name: str, *args: str) -> int:
    for i, step in enumerate(plan_steps):
        if step[0] == name and all(a in step[1:] for a in args):
            return i
    raise AssertionError(f"no ({name} ... {' '.join(args)}) in the plan: {plan_steps}")


def scenario1(plan):
    """Picks up the seeder, then alternates tray and position to place all four seeds."""
    done = work(plan)
    assert done[0] == ("pick_up_tool", "seederpos", "seeder")
    assert [s[0] for s in done[1:]] == ["pick_up_seed", "place_seed"] * 4
    assert all(s[1] == "posseedtray" for s in done[1::2])  # each seed from the tray
    for pick, place in zip(done[1::2], done[2::2]):
        assert pick[2] == place[2]  # the seed just picked up is the one placed
    assert {(s[1], s[3]) for s in done[2::2]} == PLANTS


def scenario2(plan):
    """Puts the weeder down before picking up the watering nozzle and waters all four plants."""
    done = work(plan)
    down = index_of(done, "put_down_tool", "weeder")
    up = index_of(done, "pick_up_tool", "wateringnozzle")
    assert down < up
    waters = [i for i, s in enumerate(done) if s[0] == "water_plant"]
    assert {(done[i][1], done[i][2]) for i in waters} == PLANTS
    assert min(waters) > up


def scenario3(plan):
    """Puts the wrong tool down, uses the soil sensor on all four plants and ends at home."""
    done = work(plan)
    down = index_of(done, "put_down_tool", "weeder")
    up = index_of(done, "pick_up_tool", "soilsensor")
    assert down < up
    checks = [i for i, s in enumerate(done) if s[0] == "check_need_water"]
    assert {(done[i][1], done[i][2]) for i in checks} == PLANTS
    assert min(checks) > up
    assert final_position(plan) == "home"


def scenario4(plan):
    """Puts the weeder down, detects weeds at all four plants with the camera and ends at home."""
    done = work(plan)
    down = index_of(done, "put_down_tool", "weeder")
    detections = [i for i, s in enumerate(done) if s[0] == "detect_weed"]
    assert {(done[i][1], done[i][2]) for i in detections} == PLANTS
    assert min(detections) > down
    assert not any(s[0] == "pick_up_tool" for s in done)  # the camera needs no tool
    assert final_position(plan) == "home"


def scenario5(plan):
    """Picks up the weeder and removes the weeds around the two plants that have
    them (Appendix B's form: one remove_weed per plant position; the action
    interface pulls each of the three weeds around them)."""
    done = work(plan)
    up = index_of(done, "pick_up_tool", "weeder")
    removals = [i for i, s in enumerate(done) if s[0] == "remove_weed"]
    assert sorted(done[i][1] for i in removals) == ["posa", "posb"]
    assert min(removals) > up


OBSERVATIONS = {1: scenario1, 2: scenario2, 3: scenario3, 4: scenario4, 5: scenario5}


def solve(planner_name: str, domain: Path, problem: Path, distance=None):
    planner = make_planner(planner_name)
    try:
        planner.check_installed()
    except PlannerError as err:
        pytest.skip(str(err))
    limit = ANYTIME_LIMIT if planner.anytime else LIMIT
    result = planner.solve(domain, problem, limit, distance=distance)
    assert result.status is PlanStatus.SOLVED, f"{planner_name} on {problem.name}: {result.message}"
    for found in result.plans:
        assert found.validation is not None and found.validation.valid, (
            f"{planner_name} on {problem.name}: VAL: {found.validation}")
    return result


@pytest.mark.parametrize("planner_name", CLASSICAL_PLANNERS)
@pytest.mark.parametrize("number", sorted(OBSERVATIONS))
def test_classical_scenario(number, planner_name):
    distance = problem_distances(PROBLEMS / f"scenario{number}-cost.pddl")
    result = solve(planner_name, paths.domain_path("classical"), PROBLEMS / f"scenario{number}.pddl", distance)
    OBSERVATIONS[number](result.plan)
    assert result.best.move_cost is not None and result.best.move_cost > 0
    assert result.best.cost == result.best.move_cost  # no metric: the cost is the move cost


@pytest.mark.parametrize("planner_name", COST_PLANNERS)
@pytest.mark.parametrize("number", sorted(OBSERVATIONS))
def test_cost_scenario(number, planner_name):
    problem = PROBLEMS / f"scenario{number}-cost.pddl"
    result = solve(planner_name, paths.domain_path("cost"), problem, problem_distances(problem))
    OBSERVATIONS[number](result.plan)
    # VAL's value of (total-cost) is exactly the summed move distances.
    assert all(found.cost == found.move_cost for found in result.plans)
    assert result.best.cost == min(found.cost for found in result.plans)


def test_the_observations_reject_a_wrong_plan():
    """The checks above can fail: scenario 2 without putting the weeder down first."""
    from farmbot_rosplan.pddl.plan import Plan

    wrong = Plan.from_steps([("move", "home", "wateringnozzlepos"),
                             ("pick_up_tool", "wateringnozzlepos", "wateringnozzle"),
                             ("move", "wateringnozzlepos", "weederpos"),
                             ("put_down_tool", "weederpos", "weeder", "weederrack")]
                            + [s for p, x in sorted(PLANTS) for s in (("move", "weederpos", p), ("water_plant", p, x))])
    with pytest.raises(AssertionError):
        scenario2(wrong)
    with pytest.raises(AssertionError):
        scenario3(Plan.from_steps([("move", "home", "posa")]))
