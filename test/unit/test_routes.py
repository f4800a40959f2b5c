"""The route optimiser (farmbot_rosplan.routes): solvers against brute force, visits and blocks,
plans that stay valid and never get dearer."""
from __future__ import annotations

import itertools
import random
from dataclasses import replace

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.errors import InputError, PlannerError
from farmbot_rosplan.garden import layout, load_garden
from farmbot_rosplan.garden.generator import watering_garden_problem
from farmbot_rosplan.pddl.model import Atom, Literal
from farmbot_rosplan.pddl.plan import Plan, move_cost
from farmbot_rosplan.pddl.reader import load_domain
from farmbot_rosplan.pddl.writer import format_problem
from farmbot_rosplan.planners import FoundPlan, PlanResult, PlanStatus, Validation
from farmbot_rosplan.planners.distances import distances_of
from farmbot_rosplan.routes import (RouteError, RouteOptimizer, blocks, cut_plan, optimal_path, optimise_result,
                                    path_cost, replay, solve_path, split_route_suffix)
from farmbot_rosplan.routes.tsp import SOLVERS


def _installed(module: str) -> bool:
    try:
        __import__(module)
        return True
    except ImportError:
        return False


SOLVER_MODULES = {"elkai": "elkai", "fast-tsp": "fast_tsp", "ortools": "ortools", "exact": "scipy"}
AVAILABLE = [s for s in SOLVERS if _installed(SOLVER_MODULES[s])]


@pytest.fixture(scope="module")
def cost_domain():
    return load_domain(paths.domain_path("cost"))


@pytest.fixture(scope="module")
def classical_domain():
    return load_domain(paths.domain_path("classical"))


def _matrix(n: int, seed: int):
    rng = random.Random(seed)
    pts = [(rng.randint(0, 300), rng.randint(0, 300)) for _ in range(n)]
    return [[float(round(((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2) ** 0.5)) for b in pts] for a in pts]


def _brute(matrix, end):
    n = len(matrix)
    return min(path_cost(matrix, (0,) + p) for p in itertools.permutations(range(1, n))
               if end is None or p[-1] == end)


# -- solvers -----------------------------------------------------------------------


@pytest.mark.parametrize("solver", AVAILABLE)
@pytest.mark.parametrize("n", [1, 2, 3, 4, 6, 8])
def test_solvers_find_the_shortest_path_of_small_problems(solver, n):
    for seed in range(3):
        matrix = _matrix(n, seed)
        for end in (None, n - 1) if n > 1 else (None,):
            solution = solve_path(matrix, end, solver, time_limit=0.2)
            assert solution.order[0] == 0 and sorted(solution.order) == list(range(n))
            if end is not None:
                assert solution.order[-1] == end
            assert solution.cost == pytest.approx(_brute(matrix, end))


def test_asymmetric_distances_keep_their_direction():
    # 0 -> 1 -> 2 is cheap, 0 -> 2 -> 1 dear; the reverse would be the other way round
    matrix = [[0, 1, 50, 50], [50, 0, 1, 50], [50, 50, 0, 1], [1, 50, 50, 0]]
    assert solve_path(matrix, None, "elkai").order == (0, 1, 2, 3)


def test_optimal_path_is_exact_and_bounds_itself():
    for seed in range(4):
        matrix = _matrix(8, seed)
        for end in (None, 7):
            optimum = optimal_path(matrix, end)
            assert optimum.exact and optimum.bound == optimum.cost
            assert optimum.cost == pytest.approx(_brute(matrix, end))


def test_optimal_path_out_of_time_gives_a_bound_below_the_best():
    matrix = _matrix(40, 1)
    optimum = optimal_path(matrix, None, time_limit=1e-9)
    assert not optimum.exact and optimum.bound <= optimum.cost
    assert "bound" in optimum.method


@pytest.mark.parametrize("bad, end, reason", [
    ([[0, 1], [1]], None, "square"),
    ([[0, -1], [1, 0]], None, "non-negative"),
    ([[0, 1], [1, 0]], 2, "end"),
])
def test_bad_matrices_are_refused_with_the_reason(bad, end, reason):
    with pytest.raises(RouteError, match=reason):
        solve_path(bad, end)


def test_unknown_solver_is_refused():
    with pytest.raises(RouteError, match="unknown route solver 'lkh'"):
        RouteOptimizer("lkh")
    assert issubclass(RouteError, InputError)


# -- plans -------------------------------------------------------------------------


def _watering(garden, domain):
    return watering_garden_problem(garden, domain)


def _water_plan(garden, order, *, put_down=False):
    steps = [("move", garden.home.name, "wateringnozzlepos"), ("pick_up_tool", "wateringnozzlepos", "wateringnozzle")]
    here = "wateringnozzlepos"
    for p in order:
        steps += [("move", here, p), ("water_plant", p, garden.plant_name(p))]
        here = p
    if put_down:
        steps += [("move", here, "wateringnozzlepos"),
                  ("put_down_tool", "wateringnozzlepos", "wateringnozzle", "wateringnozzlerack")]
    return Plan.from_steps(steps)


def _check_then_water_plan(garden, order):
    """Soil sensor: check every plant; then the nozzle: water every plant (need-water is known)."""
    steps = [("move", garden.home.name, "soilsensorpos"), ("pick_up_tool", "soilsensorpos", "soilsensor")]
    here = "soilsensorpos"
    for p in order:
        steps += [("move", here, p), ("check_need_water", p, garden.plant_name(p))]
        here = p
    steps += [("move", here, "soilsensorpos"), ("put_down_tool", "soilsensorpos", "soilsensor", "soilsensorrack"),
              ("move", "soilsensorpos", "wateringnozzlepos"),
              ("pick_up_tool", "wateringnozzlepos", "wateringnozzle")]
    here = "wateringnozzlepos"
    for p in reversed(order):
        steps += [("move", here, p), ("water_plant", p, garden.plant_name(p))]
        here = p
    return Plan.from_steps(steps)


def _shuffled(names, seed=3):
    names = list(names)
    random.Random(seed).shuffle(names)
    return names


def test_cut_plan_and_blocks_follow_the_state(cost_domain):
    garden = load_garden("small")
    problem = _watering(garden, cost_domain)
    plan = _check_then_water_plan(garden, garden.position_names)
    cut = cut_plan(cost_domain, problem, plan)
    assert cut.start == garden.home.name and cut.prefix == ()
    assert len(cut.visits) == 2 * len(garden.position_names) + 3  # + sensor up, sensor down, nozzle up
    runs = blocks(cut.visits)
    # pick up sensor | checks | put down sensor | pick up nozzle | waterings
    assert [len(r) for r in runs] == [1, 15, 1, 1, 15]
    assert {v.position for v in runs[1]} == set(garden.position_names)
    # a check and a watering of the same plant do not commute; of two plants they do
    check, water = runs[1][0], runs[4][-1]
    assert check.position == water.position and check.footprint.conflicts(water.footprint)
    assert not runs[1][0].footprint.conflicts(runs[1][1].footprint)


def test_the_optimiser_finds_the_known_optimum_of_the_small_garden(cost_domain, tmp_path):
    """issue 10: 11,638 mm is the proven shortest watering route of the small garden."""
    garden = load_garden("small")
    problem = _watering(garden, cost_domain)
    plan = _water_plan(garden, _shuffled(garden.position_names))
    report = RouteOptimizer().optimise(cost_domain, problem, plan, distances_of(problem))
    assert report.changed and report.cost_before == move_cost(plan, garden.distance) > 11638
    assert report.cost_after == move_cost(report.plan, garden.distance) == 11638
    assert replay(cost_domain, problem, report.plan) == ""
    def work(p):
        return sorted(str(a) for a in p if a.name != "move")

    assert work(report.plan) == work(plan)  # the same actions, moves aside
    assert report.seconds > 0 and "saved" in report.summary()


def test_reordering_stays_inside_blocks_and_is_checked_by_val(cost_domain, tmp_path):
    from farmbot_rosplan.planners import val

    garden = load_garden("small")
    problem = _watering(garden, cost_domain)
    problem_file = tmp_path / "p.pddl"
    problem_file.write_text(format_problem(problem, cost_domain))
    plan = _check_then_water_plan(garden, _shuffled(garden.position_names))
    try:
        val.validate(paths.domain_path("cost"), problem_file, plan)
    except PlannerError as err:
        pytest.skip(f"VAL not installed: {err}")
    seen = []

    def check(candidate):
        seen.append(candidate)
        return val.validate(paths.domain_path("cost"), problem_file, candidate)

    report = RouteOptimizer().optimise(cost_domain, problem, plan, distances_of(problem), check)
    assert report.changed and report.validation.valid and seen == [report.plan]
    assert report.cost_after < report.cost_before
    names = [a.name for a in report.plan.actions if a.name != "move"]
    # every check still comes before the tool change, every watering after it
    change = names.index("put_down_tool")
    assert set(names[1:change]) == {"check_need_water"} and set(names[change + 2:]) == {"water_plant"}


def test_an_optimal_plan_is_kept_as_it_is(cost_domain):
    garden = load_garden("small")
    problem = _watering(garden, cost_domain)
    first = RouteOptimizer().optimise(cost_domain, problem, _water_plan(garden, garden.position_names[::-1]),
                                      distances_of(problem))
    again = RouteOptimizer().optimise(cost_domain, problem, first.plan, distances_of(problem))
    assert not again.changed and again.plan == first.plan and again.cost_after == again.cost_before


def test_a_plan_val_rejects_is_never_used(cost_domain):
    garden = load_garden("small")
    problem = _watering(garden, cost_domain)
    plan = _water_plan(garden, _shuffled(garden.position_names))
    report = RouteOptimizer().optimise(cost_domain, problem, plan, distances_of(problem),
                                       lambda p: Validation(False, None, "Goal not satisfied"))
    assert not report.changed and report.plan == plan and report.cost_after == report.cost_before
    assert "VAL rejected" in report.message and "Goal not satisfied" in report.message

    def no_val(p):
        raise PlannerError("VAL at /nowhere cannot run")

    report = RouteOptimizer().optimise(cost_domain, problem, plan, distances_of(problem), no_val)
    assert not report.changed and "could not check" in report.message


def test_a_goal_on_the_final_position_keeps_the_last_stop(cost_domain):
    garden = load_garden("small")
    problem = _watering(garden, cost_domain)
    problem = replace(problem, goal=problem.goal + (Literal(Atom("farmbot-at", ("wateringnozzlepos",))),))
    plan = _water_plan(garden, _shuffled(garden.position_names), put_down=True)
    report = RouteOptimizer().optimise(cost_domain, problem, plan, distances_of(problem))
    assert report.changed and report.plan.actions[-2].args[1] == "wateringnozzlepos"
    assert replay(cost_domain, problem, report.plan) == ""


def test_moves_that_stop_nowhere_are_dropped(cost_domain):
    garden = load_garden("small")
    problem = _watering(garden, cost_domain)
    plan = _water_plan(garden, garden.position_names[:1])
    detour = Plan(plan.actions[:2] + Plan.from_steps([("move", "wateringnozzlepos", "position9"),
                                                      ("move", "position9", "position1"),
                                                      ("water_plant", "position1", "plant1")]).actions)
    problem = replace(problem, goal=problem.goal[:1])
    report = RouteOptimizer().optimise(cost_domain, problem, detour, distances_of(problem))
    assert report.changed and "position9" not in report.plan.to_text()


def test_replay_names_the_step_that_fails(cost_domain):
    garden = load_garden("small")
    problem = _watering(garden, cost_domain)
    plan = _water_plan(garden, garden.position_names)
    broken = Plan(plan.actions[:1] + plan.actions[2:])  # no tool picked up
    assert replay(cost_domain, problem, broken).startswith("step 2 (water_plant position1 plant1): precondition false")
    assert replay(cost_domain, problem, Plan(plan.actions[:-1])).startswith("the goal is not reached")


def test_seeding_pairs_stay_paired(cost_domain):
    """Seed tray and plant visits all touch the seeder: nothing to reorder, the plan stays valid."""
    from farmbot_rosplan.garden.generator import initial_world_problem

    garden = load_garden("small")
    problem = initial_world_problem(garden, cost_domain)
    targets = garden.position_names[:4]
    problem = replace(problem, goal=tuple(Literal(Atom("plant-at", (p, garden.plant_name(p)))) for p in targets))
    steps = [("move", "home", "seederpos"), ("pick_up_tool", "seederpos", "seeder")]
    here = "seederpos"
    for p in targets[::-1]:
        steps += [("move", here, "posseedtray"), ("pick_up_seed", "posseedtray", garden.seed_name(p), "seedtray"),
                  ("move", "posseedtray", p), ("place_seed", p, garden.seed_name(p), garden.plant_name(p))]
        here = p
    plan = Plan.from_steps(steps)
    assert replay(cost_domain, problem, plan) == ""
    report = RouteOptimizer().optimise(cost_domain, problem, plan, distances_of(problem))
    assert replay(cost_domain, problem, report.plan) == ""
    assert report.cost_after <= report.cost_before


def test_classical_plans_use_the_garden_distances(classical_domain):
    garden = layout("block", 30)
    problem = _watering(garden, classical_domain)
    plan = _water_plan(garden, _shuffled(garden.position_names))
    report = RouteOptimizer().optimise(classical_domain, problem, plan, garden.distance)
    # block layout: 1 to the tool, 1 to the first plant, then one grid step per plant
    assert report.changed and report.cost_after == 2 + len(garden.position_names) - 1


def test_optimise_result_appends_the_new_plan_and_reports(cost_domain, tmp_path):
    garden = load_garden("small")
    problem = _watering(garden, cost_domain)
    problem_file = tmp_path / "w.pddl"
    problem_file.write_text(format_problem(problem, cost_domain))
    plan = _water_plan(garden, _shuffled(garden.position_names))
    found = FoundPlan(plan, 0.5, None, move_cost(plan, garden.distance), move_cost(plan, garden.distance))
    result = PlanResult("lama-first", PlanStatus.SOLVED, (found,), 0, 0.6, "")
    routed, report = optimise_result(result, paths.domain_path("cost"), problem_file, validate=False)
    assert report.changed and len(routed.plans) == 2 and routed.best.plan == report.plan
    assert routed.best.cost == routed.best.move_cost == 11638
    assert routed.best.time == pytest.approx(0.6 + report.seconds) and "route optimised" in routed.message
    unsolved = PlanResult("ff", PlanStatus.TIMEOUT, (), None, 1.0, "time limit")
    assert optimise_result(unsolved, paths.domain_path("cost"), problem_file) == (unsolved, None)


def test_optimise_result_without_distances_says_so(classical_domain, tmp_path):
    garden = load_garden("small")
    problem = _watering(garden, classical_domain)
    problem_file = tmp_path / "w.pddl"
    problem_file.write_text(format_problem(problem, classical_domain))
    plan = _water_plan(garden, garden.position_names)
    result = PlanResult("ff", PlanStatus.SOLVED, (FoundPlan(plan, 0.1, None, None),), 0, 0.2, "")
    routed, report = optimise_result(result, paths.domain_path("classical"), problem_file, validate=False)
    assert not report.changed and routed.plans == result.plans and "move-distance" in report.message


def test_route_suffix():
    assert split_route_suffix("FF+route") == ("ff", True)
    assert split_route_suffix("lama-first") == ("lama-first", False)


def test_the_watering_yardstick_matches_the_issue_and_the_grid():
    from farmbot_rosplan.routes.yardstick import watering_optimum

    small = watering_optimum(load_garden("small"))
    assert small.exact and small.cost == small.bound == 11638  # issue 10, proven by Held-Karp and a MILP
    large = watering_optimum(load_garden("large"))
    assert large.exact and large.cost == 20186
    # block layout: one step to the tool, one to the first plant, then one per plant
    block = watering_optimum(layout("block", 60))
    assert block.exact and block.cost == 61


def test_the_default_solver_falls_back_on_matrices_it_cannot_take(cost_domain):
    garden = load_garden("small")
    problem = _watering(garden, cost_domain)
    plan = _water_plan(garden, _shuffled(garden.position_names))

    def one_way(a, b):  # asymmetric: fast-tsp refuses it
        return garden.distance(a, b) + (1 if a < b else 0)

    report = RouteOptimizer().optimise(cost_domain, problem, plan, one_way)
    assert report.changed and "elkai" in report.solver
    with pytest.raises(RouteError, match="symmetric"):
        solve_path([[0, 1, 2], [2, 0, 1], [1, 1, 0]], None, "fast-tsp")


def test_bookkeeping_after_a_move_rides_with_the_stop_before(cost_domain):
    """skip_watering_plant needs no position: a move made only for it is a waypoint."""
    garden = load_garden("small")
    problem = _watering(garden, cost_domain)
    p1, p2 = garden.position_names[:2]
    init = (problem.init - {Atom("need-water", (p2, garden.plant_name(p2)))}) | {
        Atom("not-need-water", (p2, garden.plant_name(p2)))}
    problem = replace(problem, init=init, goal=problem.goal[:2])
    plan = Plan.from_steps([("move", "home", "wateringnozzlepos"),
                            ("pick_up_tool", "wateringnozzlepos", "wateringnozzle"),
                            ("move", "wateringnozzlepos", p1), ("water_plant", p1, garden.plant_name(p1)),
                            ("move", p1, p2), ("skip_watering_plant", p2, garden.plant_name(p2))])
    assert replay(cost_domain, problem, plan) == ""
    cut = cut_plan(cost_domain, problem, plan)
    assert cut.visits[-1].empty and [a.name for a in cut.visits[-2].actions] == ["water_plant", "skip_watering_plant"]
    report = RouteOptimizer().optimise(cost_domain, problem, plan, distances_of(problem))
    assert report.changed and f"(move {p1} {p2})" not in report.plan.to_text()
    assert replay(cost_domain, problem, report.plan) == ""


def test_a_failing_solver_library_leaves_the_plan_as_it_was(cost_domain, monkeypatch):
    from farmbot_rosplan.routes import tsp

    def broken(matrix, time_limit):
        raise ValueError("All distances must be between 0 and 65535")

    monkeypatch.setitem(tsp._TOUR_SOLVERS, "fast-tsp", broken)
    monkeypatch.setitem(tsp._TOUR_SOLVERS, "elkai", broken)
    garden = load_garden("small")
    problem = _watering(garden, cost_domain)
    plan = _water_plan(garden, _shuffled(garden.position_names))
    report = RouteOptimizer().optimise(cost_domain, problem, plan, distances_of(problem))
    assert not report.changed and report.plan == plan and "solver elkai failed: ValueError" in report.message


def test_the_move_time_bound_is_the_least_any_order_of_the_forced_visits_takes():
    """bench.time_bound (issue 10's 40 % target against it): on the large garden's 10 x 5 grid the
    shortest path through every plant, in move time, is the column-by-column serpentine; the
    sowing bound counts every tray round trip and its Z moves."""
    from farmbot_rosplan.garden import load_garden
    from farmbot_rosplan.bench.time_bound import bounds
    from farmbot_rosplan.sim.motion import MotionModel

    b = bounds("large")
    motion, garden = MotionModel(), load_garden("large")
    points = [garden.location(n).point for n in garden.position_names]
    columns = sorted({p.x for p in points})
    serpentine = [p for i, x in enumerate(columns)
                  for p in sorted((p for p in points if p.x == x), key=lambda p: p.y, reverse=bool(i % 2))]
    t = sum(motion.duration((a.x, a.y, 0), (c.x, c.y, 0)) for a, c in zip(serpentine, serpentine[1:]))
    assert b["exact"] and t - 0.05 <= b["visit_all"] <= t          # whole milliseconds, rounded down
    tray = garden.seed_tray.point
    legs = [motion.duration((tray.x, tray.y, 0), (p.x, p.y, 0)) for p in points]
    assert b["d0"] == pytest.approx(2 * sum(legs) - max(legs) + 100 * b["z_tray"])
    assert b["program_21"] == pytest.approx(b["d0"] + 20 * b["visit_all"])
