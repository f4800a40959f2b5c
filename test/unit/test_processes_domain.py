"""The processes domain (pddl/domain-processes.pddl, issue 21): drying as a PDDL+ process until the
next visit, read and written by this package, planned by ENHSP at task level and checked by VAL."""
from dataclasses import replace

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.errors import PddlError, PlannerError
from farmbot_rosplan.garden.numeric import DEFAULT_HORIZON_S, numeric_watering_problem, plant_crops
from farmbot_rosplan.pddl.model import FunctionTerm
from farmbot_rosplan.pddl.plan import Plan, PlanAction
from farmbot_rosplan.pddl.reader import declares_processes, load_domain
from farmbot_rosplan.pddl.writer import format_domain, write_problem
from farmbot_rosplan.planners import PlanStatus, make_planner
from farmbot_rosplan.planners.parsers import parse_plan_file

from numeric_tools import small_garden

pytest.importorskip("tarski")
DOMAIN = paths.domain_path("processes")


def _problem(garden, readings, horizon=None, tmp_path=None, name="p.pddl"):
    domain = load_domain(DOMAIN)
    problem = numeric_watering_problem(garden, readings, domain=domain)
    if horizon is not None:
        problem = replace(problem, functions=tuple((t, horizon if t.name == "horizon" else v)
                                                   for t, v in problem.functions))
    return write_problem(problem, domain, tmp_path / name) if tmp_path else problem


def test_the_processes_are_read_kept_and_written_back(tmp_path):
    domain = load_domain(DOMAIN)
    assert ":time" in domain.requirements and declares_processes(DOMAIN)
    assert [p.split()[1] for p in domain.processes] == ["time_to_next_visit", "drying"]
    assert "(decrease (moisture ?p) (* #t (loss-per-second ?p)))" in domain.processes[1]
    again = tmp_path / "domain.pddl"
    again.write_text(format_domain(domain))
    assert load_domain(again) == domain and declares_processes(again)
    assert not declares_processes(paths.domain_path("numeric"))
    # the view the planner is given keeps them
    from farmbot_rosplan.routes.tasks import is_task_level, task_view

    assert is_task_level(domain) and task_view(domain).processes == domain.processes


def test_a_process_without_time_is_refused_naming_the_file(tmp_path):
    text = DOMAIN.read_text().replace(" :time)", ")")
    bad = tmp_path / "bad.pddl"
    bad.write_text(text)
    with pytest.raises(PddlError, match=r"bad.pddl.*needs :time"):
        load_domain(bad)


def test_the_generator_writes_the_crops_drying_and_the_default_horizon():
    garden = small_garden(3, {1: "lettuce"})
    problem = _problem(garden, {"position1": 20, "position2": 40, "position3": 55})
    lettuce = plant_crops(garden)["plant2"]
    assert problem.function_value(FunctionTerm("threshold", ("plant2",))) == lettuce.threshold
    assert problem.function_value(FunctionTerm("loss-per-second", ("plant2",))) == lettuce.loss_per_second
    assert problem.function_value(FunctionTerm("horizon")) == DEFAULT_HORIZON_S
    assert problem.function_value(FunctionTerm("waited")) == 0
    numeric = numeric_watering_problem(garden, {"position1": 20, "position2": 40, "position3": 55})
    assert numeric.function_value(FunctionTerm("horizon")) is None   # the numeric domain has none


def test_an_enhsp_plan_file_of_a_pddl_plus_domain_is_read_with_its_times():
    plan = parse_plan_file("0: (pick_up_tool wateringnozzlepos wateringnozzle)\n0: (wait_for_next_visit)\n"
                           "1000: (next_visit)\n1000.0: @PlanEND \n")
    assert [a.name for a in plan.actions] == ["pick_up_tool", "wait_for_next_visit", "next_visit"]
    assert plan.actions[2].start_time == 1000
    assert plan.timed_text().splitlines() == ["0.000000: (pick_up_tool wateringnozzlepos wateringnozzle)",
                                              "0.001000: (wait_for_next_visit)", "1000.002000: (next_visit)"]
    # an action the route optimiser put after a later one is never timed before it
    reordered = Plan((PlanAction("next_visit", (), 1000.0), PlanAction("move", ("a", "b"))))
    assert reordered.timed_text().splitlines()[1] == "1000.001000: (move a b)"


def _enhsp():
    planner = make_planner("enhsp")
    try:
        planner.check_installed()
    except PlannerError as err:
        pytest.skip(str(err))
    return planner


@pytest.mark.planners
def test_enhsp_waters_what_lasts_until_the_next_visit_and_val_checks_the_drying(tmp_path):
    from farmbot_rosplan.planners import val
    from farmbot_rosplan.routes.tasks import TaskLevelPlanner

    planner = _enhsp()
    garden = small_garden(3)
    # plant1 needs water now; plant2 is above its threshold (50 %) but would fall below it within
    # the 1000 s to the next visit (0.02 %/s: 20 %); plant3 has enough to last
    readings = {"position1": 20, "position2": 55, "position3": 75}
    path = _problem(garden, readings, horizon=1000.0, tmp_path=tmp_path)
    result = TaskLevelPlanner(planner).solve(DOMAIN, path, time_limit=60)
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.best.validation.valid, result.best.validation.message
    names = [(a.name, a.args[:1]) for a in result.plan.actions]
    assert ("water_plant", ("position1",)) in names and ("water_plant", ("position2",)) in names
    assert ("skip_watering_plant", ("position3",)) in names
    order = [a.name for a in result.plan.actions]
    assert order.index("wait_for_next_visit") > max(i for i, n in enumerate(order) if n == "water_plant")
    assert order.index("next_visit") < order.index("confirm_watered")
    # the water is what lasts 1000 s: up to 50 + 0.02 * 1000 = 70 %, 10 ml a %
    crop = plant_crops(garden)["plant1"]
    water = sum((crop.threshold + crop.loss_per_second * 1000 - readings[p]) * crop.ml_per_percent
                for p in ("position1", "position2"))
    moves = sum(garden.distance(*a.args) for a in result.plan.actions if a.name == "move")
    assert result.best.validation.value == pytest.approx(moves + water)
    # VAL runs the drying: the same plan's next visit 500 s later finds the plants below their threshold
    late = Plan(tuple(replace(a, start_time=1500.0) if a.start_time >= 1000 else a for a in result.plan.actions))
    verdict = val.validate(DOMAIN, path, late)
    assert not verdict.valid and "confirm_watered" in verdict.message and "moisture" in verdict.message


def test_every_action_but_the_watering_is_the_numeric_domains():
    processes, numeric = load_domain(DOMAIN), load_domain(paths.domain_path("numeric"))
    changed = {"check_need_water", "water_plant", "skip_watering_plant"}
    added = {"fill_plant", "wait_for_next_visit", "next_visit", "confirm_watered", "confirm_filled"}
    assert {o.name for o in processes.operators} == {o.name for o in numeric.operators} | added
    for op in numeric.operators:
        if op.name not in changed:
            assert processes.operator(op.name) == op, op.name


def test_kairos_failures_are_read_from_its_exit_status():
    from farmbot_rosplan.planners.base import Run
    from farmbot_rosplan.planners.kairos import KairosPlanner

    planner = KairosPlanner()
    status, message = planner.explain_failure(Run(("kairos",), 10, 1.0, False, "", "unsolvable: goal unreachable\n"))
    assert status is PlanStatus.UNSOLVABLE and message.startswith("kairos: unsolvable (proved)")
    status, message = planner.explain_failure(Run(("kairos",), 2, 1.0, False, "", "error: d.pddl:3:1: bad\n"))
    assert status is PlanStatus.ERROR and "invalid input" in message and "d.pddl:3:1" in message
    assert planner.unread_requirements(load_domain(DOMAIN).requirements) == ()
    assert make_planner("lama-first").unread_requirements(load_domain(DOMAIN).requirements) == (
        ":numeric-fluents", ":time")


@pytest.mark.planners
def test_kairos_plans_the_processes_domain_at_task_level_and_val_accepts_it(tmp_path):
    from farmbot_rosplan.routes.tasks import TaskLevelPlanner

    planner = make_planner("kairos")
    try:
        planner.check_installed()
    except PlannerError as err:
        pytest.skip(str(err))
    garden = small_garden(3)
    path = _problem(garden, {"position1": 20, "position2": 55, "position3": 75}, horizon=1000.0, tmp_path=tmp_path)
    result = TaskLevelPlanner(planner).solve(DOMAIN, path, time_limit=60)
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.best.validation.valid, result.best.validation.message
    names = [(a.name, a.args[:1]) for a in result.plan.actions]
    assert ("water_plant", ("position2",)) in names and ("skip_watering_plant", ("position3",)) in names
    assert result.plan.actions[[a.name for a in result.plan.actions].index("next_visit")].start_time == 1000.0


def test_the_moisture_figure_is_drawn_from_the_benchmark_rows(tmp_path):
    pytest.importorskip("matplotlib")
    from farmbot_rosplan.bench.simulation_plots import plot_moisture

    csv_path = tmp_path / "runs.csv"
    csv_path.write_text("garden,domain,planner,repetition,total_time,stress_plant_s,water_ml\n"
                        "small,cost,lama-first+route,1,2520.5,30458.1,3000\n"
                        "small,processes,enhsp+route,1,2796.6,13452.8,12104.9\n"
                        "large,cost,lama-first+route,1,9160.7,382998,10000\n")
    written = plot_moisture([csv_path], tmp_path)
    assert [p.name for p in written] == ["moisture_small.png", "moisture_small.svg"]
    assert all(p.stat().st_size > 1000 for p in written)
    assert plot_moisture([csv_path], tmp_path, "nowhere") == []     # no rows of that garden: no figure
