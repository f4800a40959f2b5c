"""Issue 20: the task-level formulation grows linearly with the plants, and its plans are valid.

The task-level domain (pddl/domain-task.pddl) is planned without moves (routes/tasks.py): the
problem's objects and facts and the ground actions the planner reads are counted at 100, 500
and 1,000 plants; a 1,000-plant plan is expanded with its moves, replayed and checked by VAL
against the domain the KB executes, and the optimiser's route is the block layout's optimum.
"""
from __future__ import annotations

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.errors import PlannerError
from farmbot_rosplan.garden import layout
from farmbot_rosplan.garden.generator import initial_world_problem, resolve_domain, watering_garden_problem
from farmbot_rosplan.pddl.model import Atom, Literal
from farmbot_rosplan.pddl.plan import Plan, PlanAction, move_cost
from farmbot_rosplan.pddl.writer import write_problem
from farmbot_rosplan.planners import make_planner
from farmbot_rosplan.planners import val as val_module
from farmbot_rosplan.routes import RouteOptimizer
from farmbot_rosplan.routes.tasks import (TaskLevelPlanner, expand, ground_view, is_task_level, reduce_symmetric,
                                          task_problem, task_view)
from farmbot_rosplan.routes.visits import replay

pytest.importorskip("tarski")
SIZES = (100, 500, 1000)


@pytest.fixture(scope="module")
def task():
    return resolve_domain("task")


def _sowing(garden, domain):
    """The APP's first transition (d0): every plant sown where the garden places it."""
    world = initial_world_problem(garden, domain)
    goal = tuple(Literal(Atom("plant-at", (p, garden.plant_name(p)))) for p in garden.position_names)
    return world.__class__(world.name, world.domain_name, world.objects, world.init, world.functions, goal)


def _counts(problem, domain):
    view = task_view(domain)
    grounded = ground_view(view, task_problem(problem, view))
    return len(problem.objects), len(problem.init), len(grounded.actions)


def _linear(counts):
    """Exactly a * n + b over SIZES (100, 500, 1000): the steps 100 -> 500 and 500 -> 1000 are 4 : 5."""
    (c1, c5, c10) = counts
    return all((b10 - b5) * 4 == (b5 - b1) * 5 and b10 > b5 for b1, b5, b10 in zip(c1, c5, c10))


def test_the_task_domain_is_the_classical_one_with_plant_sites(task):
    classical = resolve_domain("classical")
    assert is_task_level(task) and not is_task_level(classical)
    assert {p.name for p in task.predicates} == {p.name for p in classical.predicates} | {"plant-site"}
    for op in classical.operators:
        mine = task.operator(op.name)
        extra = set(mine.precondition) - set(op.precondition)
        assert extra == ({Literal(Atom("plant-site", ("p", "x")))} if op.name == "place_seed" else set())
        assert (mine.parameters, mine.add_effects, mine.del_effects) == (op.parameters, op.add_effects,
                                                                         op.del_effects)
    assert paths.domain_path("task").name == "domain-task.pddl"


@pytest.mark.parametrize("make", [watering_garden_problem, _sowing], ids=["watering", "sowing"])
def test_objects_facts_and_ground_actions_grow_linearly(task, make):
    counts = [_counts(make(layout("block", n), task), task) for n in SIZES]
    assert _linear(counts), counts
    # ... and the thesis's cost domain does not: a move-distance for every pair of positions
    cost = resolve_domain("cost")
    values = [len(watering_garden_problem(layout("block", n), cost).functions) for n in (100, 200)]
    assert values[1] > 3.5 * values[0]     # (207 * 206) : (107 * 106)


def test_the_view_keeps_only_what_the_goal_needs(task):
    view = task_view(task)
    assert "move" not in {o.name for o in view.operators}
    assert all(l.atom.predicate != "farmbot-at" for o in view.operators for l in o.precondition)
    grounded = ground_view(view, task_problem(watering_garden_problem(layout("block", 10), task), view))
    names = {a.name for a in grounded.actions.values()}
    assert names == {"water_plant", "pick_up_tool", "put_down_tool"}     # no sowing, no weeding


def test_one_plant_per_class_is_planned_and_repeated(task):
    garden = layout("block", 30)
    problem = watering_garden_problem(garden, task)
    # a third of the plants needs no water: two classes of plants (and home on its own)
    dry = set(garden.position_names[::3])
    init = {a for a in problem.init if not (a.predicate == "need-water" and a.args[0] in dry)}
    init |= {Atom("not-need-water", (p, garden.plant_name(p))) for p in dry}
    problem = problem.__class__(problem.name, problem.domain_name, problem.objects, frozenset(init),
                                problem.functions, problem.goal)
    view = task_view(task)
    reduction = reduce_symmetric(task_problem(problem, view))
    assert (reduction.classes, reduction.units) == (3, 31)
    reps = [o for o in reduction.rep_of if o.startswith("position")]
    rep_wet = next(r for r in reps if r not in dry)
    rep_dry = next(r for r in reps if r in dry)
    plan = Plan((PlanAction("pick_up_tool", ("wateringnozzlepos", "wateringnozzle")),
                 PlanAction("water_plant", (rep_wet, garden.plant_name(rep_wet))),
                 PlanAction("skip_watering_plant", (rep_dry, garden.plant_name(rep_dry)))))
    copied = reduction.replicate(plan)
    assert sum(a.name == "water_plant" for a in copied.actions) == 20
    assert sum(a.name == "skip_watering_plant" for a in copied.actions) == 10
    assert replay(task, problem, expand(task, problem, copied)) == ""
    mixed = Plan((PlanAction("water_plant", (rep_wet, garden.plant_name(rep_dry))),))
    assert reduction.replicate(mixed) is None   # a step on two classes: the caller plans all


def _planner(name):
    planner = make_planner(name)
    try:
        planner.check_installed()
    except PlannerError as err:
        pytest.skip(str(err))
    return planner


@pytest.mark.parametrize("symmetry", [True, False], ids=["per-class", "all-plants"])
def test_a_thousand_plants_are_watered_on_the_optimal_route_and_val_accepts_it(task, tmp_path, symmetry):
    n = 1000 if symmetry else 100        # FF on every plant at once is quadratic: the fallback at 100
    garden = layout("block", n)
    problem = watering_garden_problem(garden, task)
    path = write_problem(problem, task, tmp_path / "w.pddl")
    result = TaskLevelPlanner(_planner("ff"), symmetry=symmetry).solve(
        paths.domain_path("task"), path, 60, distance=garden.distance, models=(task, problem))
    assert result.best is not None, result.message
    assert result.best.validation.valid
    report = RouteOptimizer().optimise(task, problem, result.best.plan, garden.distance,
                                       lambda p: val_module.validate(paths.domain_path("task"), path, p))
    assert report.validation is not None and report.validation.valid
    # the block layout's optimum is n + 1; fast-tsp's search is bounded in time (0.1 s a block),
    # so on a loaded machine it may end a step or two above: the target is 1 %
    assert n + 1 <= move_cost(report.plan, garden.distance) <= 1.01 * (n + 1)
    assert sum(a.name == "water_plant" for a in report.plan.actions) == n


def test_a_thousand_plants_are_sown_in_a_val_valid_plan(task, tmp_path):
    garden = layout("block", 1000)
    problem = _sowing(garden, task)
    path = write_problem(problem, task, tmp_path / "s.pddl")
    result = TaskLevelPlanner(_planner("ff")).solve(paths.domain_path("task"), path, 60, models=(task, problem))
    assert result.best is not None, result.message
    assert result.best.validation.valid
    assert sum(a.name == "place_seed" for a in result.best.plan.actions) == 1000


def test_the_planner_interface_plans_the_task_domain_at_task_level(task, tmp_path):
    """``domain:=task``: run_planner (the planner interface's core) wraps its planner, the route
    optimiser orders the visits on the garden's distances, and the plan has its moves."""
    from farmbot_rosplan.garden import load_garden
    from farmbot_rosplan.planning.run import PlannerConfig, run_planner
    from farmbot_rosplan.routes.yardstick import watering_optimum

    _planner("ff")
    garden = load_garden("large")
    problem = watering_garden_problem(garden, task)
    path = write_problem(problem, task, tmp_path / "problem.pddl")
    config = PlannerConfig(planner="ff", planner_time_limit=30, domain_path=str(paths.domain_path("task")),
                           problem_path=str(path), data_path=str(tmp_path), route_garden="large")
    outcome = run_planner(config, None)
    assert outcome.plan_found, outcome.message
    assert "task level" in outcome.message
    moves = [a for a in outcome.plan.actions if a.name == "move"]
    assert len(moves) == len(garden.position_names) + 1
    optimum = watering_optimum(garden, time_limit=30)
    assert move_cost(outcome.plan, garden.distance) <= optimum.cost * 1.01
    assert (tmp_path / "plan.pddl").read_text().count("(move ") == len(moves)


def test_the_flat_reader_reads_what_tarski_reads_and_leaves_the_rest_to_it(task, tmp_path):
    from farmbot_rosplan.pddl.flat import read_flat_problem
    from farmbot_rosplan.pddl.reader import load_problem

    for path in sorted((paths.PDDL_DIR / "problems").glob("*.pddl")):
        domain = resolve_domain("cost" if "cost" in path.name else "classical")
        fast = read_flat_problem(path.read_text(), domain, str(path))
        assert fast is not None and fast == load_problem(path, domain), path.name
    problem = _sowing(layout("block", 20), task)
    path = write_problem(problem, task, tmp_path / "s.pddl")
    assert read_flat_problem(path.read_text(), task) == problem == load_problem(path, task)
    text = path.read_text()
    # what the fast path does not read is tarski's: a quantified goal, a fact on an undeclared object
    assert read_flat_problem(text.replace("(:goal (and", "(:goal (and (forall (?p - plant) (plant-at home ?p))"),
                             task) is None
    assert read_flat_problem(text.replace("(:init", "(:init (plant-at nowhere plant1)"), task) is None


def _big_garden(tmp_path, n):
    import json

    from farmbot_rosplan.garden.loader import garden_to_dict, load_garden
    data = garden_to_dict(load_garden("small"))
    data["bed"] = {"x": 100000, "y": 100000, "z": data["bed"].get("z", 0)}
    data["positions"] = [{"name": f"position{k + 1}", "x": k % 1000, "y": k // 1000, "z": 0} for k in range(n)]
    path = tmp_path / f"garden{n}.json"
    path.write_text(json.dumps(data))
    return path


def test_a_garden_too_large_for_this_machine_is_refused_naming_the_file_and_the_limit(tmp_path):
    from farmbot_rosplan.cli.prepare_world import main as prepare_world
    from farmbot_rosplan.errors import GardenError
    from farmbot_rosplan.garden.loader import MAX_GARDEN_BYTES, MAX_POSITIONS, load_garden

    path = _big_garden(tmp_path, 100_000)
    assert path.stat().st_size < MAX_GARDEN_BYTES       # refused for its positions, not its bytes
    with pytest.raises(GardenError) as refused:
        load_garden(path)
    assert str(path) in str(refused.value)
    assert "100000 positions" in str(refused.value) and f"at most {MAX_POSITIONS}" in str(refused.value)
    huge = tmp_path / "huge.json"
    with huge.open("wb") as f:      # 50 MB that are never read
        f.truncate(50_000_000)
    with pytest.raises(GardenError) as refused:
        load_garden(huge)
    assert str(huge) in str(refused.value) and "50.0 MB" in str(refused.value)
    # prepare_world (what farm.launch runs before any node) refuses it and writes nothing
    out = tmp_path / "world" / "initial.pddl"
    assert prepare_world(["--what", "problem", "--garden", str(path), "--domain", "task", "-o", str(out)]) == 1
    assert not out.exists()
    # 1,000 plants are fine
    assert len(load_garden(_big_garden(tmp_path, 1000)).positions) == 1000


def test_fast_tsp_takes_a_thousand_garden_positions_in_millimetres():
    """Issue 25 item 5: 'weights up to 93182 exceed its largest, 65535' -- the dummy node's weight
    was a whole path's length; the longest edge plus one is enough on a symmetric matrix."""
    from farmbot_rosplan.routes import tsp
    from farmbot_rosplan.routes.measure import random_matrix

    matrix = random_matrix(1000)
    solution = tsp.solve_path(matrix, None, "fast-tsp", 0.2)
    assert sorted(solution.order) == list(range(1001)) and solution.order[0] == 0
    greedy = tsp.path_cost(matrix, tsp._greedy_path(tsp._integers(matrix), None))
    assert solution.cost < greedy
    end = tsp.solve_path(matrix, 500, "fast-tsp", 0.2)
    assert end.order[-1] == 500


def test_measure_says_in_one_line_which_solver_is_missing(capsys):
    from farmbot_rosplan.routes import measure, tsp

    if not tsp.unavailable("ortools"):
        pytest.skip("ortools is installed here")
    assert measure.main(["--sizes", "15", "--solvers", "fast-tsp,ortools"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["measure: solver ortools: the package ortools (not in requirements.txt: pip install "
                   "ortools==9.15.6755) is not installed; measure the others with --solvers fast-tsp"]


def test_when_the_plan_of_one_plant_per_class_is_no_plan_every_plant_is_planned(task, tmp_path, monkeypatch):
    from farmbot_rosplan.routes import tasks

    garden = layout("block", 30)
    problem = watering_garden_problem(garden, task)
    path = write_problem(problem, task, tmp_path / "w.pddl")
    monkeypatch.setattr(tasks.Reduction, "replicate", lambda self, plan: Plan(plan.actions[:1]))  # drops steps
    result = TaskLevelPlanner(_planner("ff")).solve(paths.domain_path("task"), path, 30, models=(task, problem))
    assert result.best is not None and result.best.validation.valid, result.message
    assert "is no plan of all" in result.message and "planned all 31 units" in result.message
    assert sum(a.name == "water_plant" for a in result.best.plan.actions) == 30


def test_the_farm_benchmark_makes_its_grid_and_reads_the_dispatch_rate_from_the_log(tmp_path):
    from farmbot_rosplan.bench.scale_farm import action_rate, format_result, grid_garden
    from farmbot_rosplan.garden import load_garden
    garden = load_garden(str(grid_garden(1000, tmp_path / "g.json")))
    assert len(garden.positions) == 1000 and garden.tools          # the large garden's bay kept
    log = tmp_path / "log" / "run1" / "farmbot_action_interface-9.log"
    log.parent.mkdir(parents=True)
    line = "[rosout][INFO] 2026-12-22 06:48:{:02d},{:03d}: farmbot_rosplan.dispatch.action_interface: " \
           "action [{}] (move a b) succeeded\n"
    log.write_text("".join(line.format(s, 0, i) for i, s in enumerate((4, 6, 8, 14))) + "some other line\n")
    (tmp_path / "log" / "latest").symlink_to(log.parent)       # as roslaunch leaves it: counted once
    rate = action_rate(tmp_path)
    assert rate == {"actions": 4, "span_s": 10.0, "per_s": pytest.approx(0.3)}
    text = format_result({"garden": "g", "transitions": 1, "wall_s": 12.0, "exit": 0, "stopped_after_s": None,
                          "peak_rss_total_mb": 700.0, "peak_rss_process_mb": 90.0, "peak_process": "kb",
                          "samples": 3, "dispatch": rate, "picked": "", "completed": True, "stop_reason": "",
                          "records": [{"name": "d0", "succeeded": True, "planner": "ff", "plan_length": 4002,
                                       "planning_s": 1.5, "exec_wall_s": 400.0, "actions_per_s": 10.0,
                                       "move_mm": 123456.0, "reason": ""}]})
    assert "all processes together at most 700 MB" in text and "| d0 | yes | ff | 4002 | 1.50 | 400.0 | 10.00 | 123456 |" in text
    assert "4 actions finished, 0.30 a second over 10 s" in text


def test_the_action_interfaces_kept_state_records_the_status_without_the_simulated_plants():
    from farmbot_rosplan.farmbot.action_interface import FarmbotActionInterface
    from farmbot_rosplan.garden import load_garden

    class Client:
        reboots = 0

        def status(self):
            return {"location_data": {"position": {"x": 1, "y": 2, "z": 0}},
                    "sim": {"clock": 5.0, "plants": [{"id": i} for i in range(1000)], "weeds_count": 3}}

    kept = FarmbotActionInterface(Client(), load_garden("small")).kept_state()
    assert kept["status"]["sim"] == {"clock": 5.0, "weeds_count": 3}
    assert kept["status"]["location_data"]["position"]["x"] == 1
