"""The numeric domain (pddl/domain-numeric.pddl) and ENHSP behind the planner adapter (issue 21)."""
import pytest

from farmbot_rosplan.errors import GardenError, PddlError
from farmbot_rosplan.garden.crops import load_crops
from farmbot_rosplan.garden.numeric import NUMERIC_DOMAIN, numeric_domain, numeric_watering_problem, plant_crops
from farmbot_rosplan.planners import EnhspPlanner, PlanStatus, make_planner
from farmbot_rosplan.planners.base import Run
from farmbot_rosplan.pddl.model import Comparison, Expression, FunctionTerm
from farmbot_rosplan.pddl.reader import load_domain, load_problem
from farmbot_rosplan.pddl.writer import format_domain, write_problem
from numeric_tools import READINGS, small_garden, watering_file

pytest.importorskip("tarski")


def test_numeric_domain_reads_and_round_trips(tmp_path):
    domain = numeric_domain()
    assert ":numeric-fluents" in domain.requirements
    water = domain.operator("water_plant")
    assert Comparison("<", FunctionTerm("moisture", ("p",)), FunctionTerm("target", ("p",))) in water.numeric_precondition
    deficit = Expression("*", (Expression("-", (FunctionTerm("target", ("p",)), FunctionTerm("moisture", ("p",)))),
                               FunctionTerm("ml-per-percent", ("p",))))
    assert any(e.fluent == FunctionTerm("water-used") and e.value == deficit for e in water.numeric_effects)
    ground = water.ground(["position1", "plant1"])
    assert str(ground.numeric_precondition[0]) == "(< (moisture plant1) (target plant1))"
    again = tmp_path / "domain.pddl"
    again.write_text(format_domain(domain))
    assert load_domain(again) == domain
    text = again.read_text()
    assert text.index("(:predicates") < text.index("(:functions")  # ENHSP's order


def test_numeric_problem_from_crops_and_readings(tmp_path):
    garden = small_garden(3, {0: "carrot"})
    domain = numeric_domain()
    problem = numeric_watering_problem(garden, {"position1": 20, "position2": 55, "position3": 37.5}, domain=domain)
    carrot, default = load_crops().crop("carrot"), load_crops().crop(None)
    assert problem.function_value(FunctionTerm("moisture", ("plant3",))) == 37.5
    assert problem.function_value(FunctionTerm("target", ("plant1",))) == carrot.target
    assert problem.function_value(FunctionTerm("target", ("plant2",))) == default.target
    facts = {str(a) for a in problem.init}
    # below the crop's threshold: needs water; at or above: does not
    assert "(need-water position1 plant1)" in facts and "(not-need-water position2 plant2)" in facts
    assert "(need-water position3 plant3)" in facts
    path = write_problem(problem, domain, tmp_path / "problem.pddl")
    assert load_problem(path, domain) == problem
    with pytest.raises(GardenError, match="no moisture reading for position3"):
        numeric_watering_problem(garden, {"position1": 20, "position2": 55}, domain=domain)
    with pytest.raises(GardenError, match=r"moisture of position2: 120 is not a % in \[0, 100\]"):
        numeric_watering_problem(garden, {"position1": 20, "position2": 120, "position3": 1}, domain=domain)


def test_a_numeric_goal_round_trips(tmp_path):
    domain = numeric_domain()
    text = NUMERIC_DOMAIN.read_text()
    assert "(:functions" in text
    problem_text = (
        "(define (problem g) (:domain numeric-domain-farmbot)\n (:objects home position1 - position plant1 - plant)\n"
        " (:init (farmbot-at home) (plant-at position1 plant1) (= (moisture plant1) 20.5))\n"
        " (:goal (and (watered position1 plant1) (>= (moisture plant1) (+ 10 (* 2 (target plant1)))))))\n")
    path = tmp_path / "goal.pddl"
    path.write_text(problem_text)
    problem = load_problem(path, domain)
    assert problem.numeric_goal == (Comparison(">=", FunctionTerm("moisture", ("plant1",)),
                                               Expression("+", (10.0, Expression("*", (2.0, FunctionTerm(
                                                   "target", ("plant1",))))))),)
    again = write_problem(problem, domain, tmp_path / "again.pddl")
    assert load_problem(again, domain) == problem
    path.write_text(problem_text.replace("(target plant1)", "(target plant9)"))
    with pytest.raises(PddlError, match="plant9"):
        load_problem(path, domain)


# -- ENHSP ------------------------------------------------------------------------------------

def _installed():
    planner = make_planner("enhsp")
    try:
        planner.check_installed()
    except Exception as err:  # PlannerError: not installed here
        pytest.skip(str(err))
    return planner


@pytest.mark.planners
def test_enhsp_plans_a_small_watering_problem_and_val_accepts_it(tmp_path):
    planner = _installed()
    readings = READINGS
    garden, _, _, path = watering_file(tmp_path / "problem.pddl", {0: "carrot", 2: "lettuce"}, readings)
    result = planner.solve(NUMERIC_DOMAIN, path, time_limit=60)
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.best.validation.valid, result.best.validation.message
    actions = [(a.name, a.args) for a in result.plan.actions]
    watered = {args[0] for name, args in actions if name == "water_plant"}
    assert watered == {"position1", "position3"}  # position2 (55 %) is above the default crop's 50 %
    assert ("skip_watering_plant", ("position2", "plant2")) in actions
    # the metric is the move cost plus one per millilitre: VAL's value minus the moves is the deficits' water
    crops = plant_crops(garden)
    water = sum(crops[garden.plant_name(p)].water_ml(readings[p]) for p in watered)
    moves = sum(garden.distance(*a.args) for a in result.plan.actions if a.name == "move")
    assert result.best.validation.value == pytest.approx(moves + water)


def test_enhsp_without_java_says_what_is_missing_and_how_setup_installs_it(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))  # no java on it
    result = EnhspPlanner().solve(NUMERIC_DOMAIN, NUMERIC_DOMAIN, time_limit=5)
    assert result.status is PlanStatus.NOT_INSTALLED
    if "ENHSP is not installed" not in result.message:
        assert "Java is not installed" in result.message
        assert "default-jre-headless" in result.message and "tools/setup.sh" in result.message


def _run(stdout="", stderr="", code=0):
    return Run(("java",), code, 1.0, False, stdout, stderr)


def test_enhsp_failures_are_read_from_its_output():
    planner = EnhspPlanner()
    status, message = planner.explain_failure(_run(
        "Unsolvable Problem\n", "SEVERE: null\njava.lang.RuntimeException: Predicate (q) is not valid\n\tat x.y(Z.java:1)\n"))
    assert status is PlanStatus.ERROR and message == "enhsp: java.lang.RuntimeException: Predicate (q) is not valid"
    status, message = planner.explain_failure(_run("Problem Detected as Unsolvable by AIBR during preprocessing\n"
                                                   "Unsolvable Problem\n"))
    assert status is PlanStatus.UNSOLVABLE and message == "enhsp: Unsolvable Problem"
    status, message = planner.explain_failure(_run("", "Error: java.lang.UnsupportedClassVersionError: main has been "
                                                       "compiled by a more recent version", 1))
    assert status is PlanStatus.NOT_INSTALLED and "Java 17" in message and "default-jre-headless" in message
    assert planner.unread_requirements((":strips", ":typing", ":numeric-fluents")) == ()
    assert make_planner("lama-first").unread_requirements(numeric_domain().requirements) == (":numeric-fluents",)


def test_the_generators_problems_for_the_numeric_domain_carry_the_crops():
    from farmbot_rosplan.garden.generator import initial_world_problem

    garden = small_garden(3, {1: "tomato"})
    problem = initial_world_problem(garden, numeric_domain())
    tomato = load_crops().crop("tomato")
    assert problem.function_value(FunctionTerm("target", ("plant2",))) == tomato.target
    assert problem.function_value(FunctionTerm("ml-per-percent", ("plant1",))) == load_crops().crop(None).ml_per_percent
    assert problem.function_value(FunctionTerm("water-used")) == 0
    assert problem.function_value(FunctionTerm("moisture", ("plant1",))) is None  # the soil check writes it
    weighted = numeric_watering_problem(garden, {"position1": 20, "position2": 20, "position3": 20},
                                        water_weight=0.5)
    assert weighted.function_value(FunctionTerm("water-weight")) == 0.5


@pytest.mark.planners
def test_the_plan_command_plans_the_numeric_domain(tmp_path, capsys):
    import json

    from farmbot_rosplan.cli.plan import main

    _installed()
    garden = small_garden(2)
    domain = numeric_domain()
    path = write_problem(numeric_watering_problem(garden, {"position1": 20, "position2": 45}, domain=domain),
                         domain, tmp_path / "problem.pddl")
    code = main(["--planner", "enhsp", "--json", "--time-limit", "60", str(NUMERIC_DOMAIN), str(path)])
    out, err = capsys.readouterr()
    assert code == 0, err
    data = json.loads(out)
    best = data["plans"][data["best"]]
    assert best["valid"] is True
    assert sum(a.startswith("(water_plant ") for a in best["actions"]) == 2


@pytest.mark.planners
def test_the_plan_command_takes_the_thesis_order_of_declarations(tmp_path, capsys):
    """Item 8: :constants after :predicates, as the thesis's appendices write them."""
    from farmbot_rosplan import paths
    from farmbot_rosplan.cli.plan import main

    planner = make_planner("lama-first")
    try:
        planner.check_installed()
    except Exception as err:
        pytest.skip(str(err))
    text = paths.domain_path("cost").read_text()
    start = text.index("  (:constants")
    end = text.index("  )\n", start) + len("  )\n")
    constants, rest = text[start:end], text[:start] + text[end:]
    after = rest.index("  )\n", rest.index("  (:predicates")) + len("  )\n")
    thesis = tmp_path / "thesis-domain.pddl"
    thesis.write_text(rest[:after] + constants + rest[after:])
    problem = paths.PDDL_DIR / "problems" / "scenario2-cost.pddl"
    code = main(["--planner", "lama-first", "--time-limit", "60", str(thesis), str(problem)])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "VAL: valid" in out


def test_the_numeric_domains_task_view_keeps_its_numbers_and_leaves_out_the_moves():
    from farmbot_rosplan.routes.tasks import is_numeric, is_task_level, task_problem, task_view

    domain = numeric_domain()
    assert is_task_level(domain) and is_numeric(domain)
    view = task_view(domain)
    assert "move" not in {o.name for o in view.operators}
    assert view.operator("water_plant").numeric_precondition == domain.operator("water_plant").numeric_precondition
    assert view.operator("water_plant").numeric_effects == domain.operator("water_plant").numeric_effects
    assert {f.name for f in view.functions} == {f.name for f in domain.functions} - {"move-distance"}
    assert "plant-site" in {l.atom.predicate for l in view.operator("place_seed").precondition}
    problem = numeric_watering_problem(small_garden(3), {"position1": 20, "position2": 55, "position3": 37.5},
                                       domain=domain)
    assert any(t.name == "move-distance" for t, _ in problem.functions)
    reduced = task_problem(problem, view)
    assert not any(t.name == "move-distance" for t, _ in reduced.functions)
    assert reduced.function_value(FunctionTerm("moisture", ("plant3",))) == 37.5
    assert reduced.metric == problem.metric and not any(a.predicate == "farmbot-at" for a in reduced.init)
    from farmbot_rosplan import paths

    assert not is_numeric(load_domain(paths.domain_path("task")))   # only total-cost, or nothing
    assert is_numeric(load_domain(paths.domain_path("cost")))               # it reads move-distance
    assert not is_numeric(task_view(load_domain(paths.domain_path("cost"))))  # its view only adds to total-cost


@pytest.mark.planners
def test_enhsp_at_task_level_plans_the_view_and_val_checks_the_whole_plan(tmp_path):
    from farmbot_rosplan.routes.tasks import TaskLevelPlanner

    planner = _installed()
    readings = READINGS
    garden, _, _, path = watering_file(tmp_path / "p.pddl", {0: "carrot", 2: "lettuce"}, readings)
    result = TaskLevelPlanner(planner).solve(NUMERIC_DOMAIN, path, time_limit=60)
    assert result.status is PlanStatus.SOLVED, result.message
    assert "the view lifted" in result.message and "moves written" in result.message
    assert result.best.validation.valid, result.best.validation.message   # against pddl/domain-numeric.pddl
    actions = [(a.name, a.args) for a in result.plan.actions]
    assert {args[0] for name, args in actions if name == "water_plant"} == {"position1", "position3"}
    moves = [args for name, args in actions if name == "move"]
    assert moves and moves[0][0] == "home"
    crops = plant_crops(garden)
    water = sum(crops[garden.plant_name(p)].water_ml(readings[p]) for p in ("position1", "position3"))
    assert result.best.validation.value == pytest.approx(sum(garden.distance(*m) for m in moves) + water)


@pytest.mark.planners
def test_the_plan_command_plans_the_numeric_domain_at_task_level_unless_whole(tmp_path, capsys):
    import json

    from farmbot_rosplan.cli.plan import main

    _installed()
    domain = numeric_domain()
    path = write_problem(numeric_watering_problem(small_garden(2), {"position1": 20, "position2": 45}, domain=domain),
                         domain, tmp_path / "problem.pddl")
    notes = {}
    for flags in ([], ["--whole"]):
        code = main(["--planner", "enhsp", "--json", "--time-limit", "60", *flags, str(NUMERIC_DOMAIN), str(path)])
        out, err = capsys.readouterr()
        assert code == 0, err
        data = json.loads(out)
        assert data["plans"][data["best"]]["valid"] is True
        notes[bool(flags)] = data.get("message", "")
    assert "task level" in notes[False] and "task level" not in notes[True]


def test_plants_with_other_numbers_are_not_interchangeable():
    from farmbot_rosplan.routes.tasks import reduce_symmetric, task_problem, task_view

    domain = numeric_domain()
    view = task_view(domain)
    garden = small_garden(4, {3: "tomato"})
    same = task_problem(numeric_watering_problem(garden, {p: 20 for p in garden.position_names}, domain=domain), view)
    reduction = reduce_symmetric(same)
    # plants 1-3 (default crop, 20 %) are one class, the tomato its own: two classes of plants (and home)
    assert (reduction.classes, reduction.units) == (3, 5)
    kept = {t.args[0] for t, _ in reduction.problem.functions if t.name == "moisture"}
    assert kept == {o.name for o in reduction.problem.objects if o.type == "plant"} and len(kept) == 2
    readings = {"position1": 20, "position2": 20.5, "position3": 20, "position4": 20}
    varied = reduce_symmetric(task_problem(numeric_watering_problem(garden, readings, domain=domain), view))
    assert (varied.classes, varied.units) == (4, 5)    # plant2's reading differs: its own class
    from dataclasses import replace

    from farmbot_rosplan.pddl.model import Comparison

    goal = Comparison(">=", FunctionTerm("moisture", ("plant1",)), 50.0)
    kept_all = reduce_symmetric(replace(same, numeric_goal=(goal,)))
    assert kept_all.classes == kept_all.units and kept_all.problem.numeric_goal == (goal,)   # not reduced
