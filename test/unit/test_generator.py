"""The problem generator: APP initial world state, scale-up watering problems, cost versions."""
from dataclasses import replace

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.errors import GardenError
from farmbot_rosplan.garden import Tool, block_layout, load_garden, row_layout
from farmbot_rosplan.garden.generator import (initial_world_problem, problem_positions,
                                              scenario_problem, watering_problem, with_move_costs)
from farmbot_rosplan.pddl.model import Atom, FunctionTerm, Literal, Problem
from farmbot_rosplan.pddl.plan import Plan, move_cost
from farmbot_rosplan.pddl.reader import load_domain, load_problem
from farmbot_rosplan.pddl.writer import format_problem

from pddl_tools import ff, final_value, lama_first, validate

pytest.importorskip("tarski")

SIZES = (1, 15, 50, 100)
LAYOUTS = {"block": block_layout, "row": row_layout}


@pytest.fixture(scope="module")
def domains():
    return {kind: load_domain(paths.domain_path(kind)) for kind in ("classical", "cost")}


def _distances(problem: Problem):
    return {t.args: v for t, v in problem.functions if t.name == "move-distance"}


def assert_distances_complete_and_symmetric(problem, domain, garden):
    positions = problem_positions(problem, domain)
    table = _distances(problem)
    expected = {(a, b) for a in positions for b in positions if a != b}
    assert set(table) == expected
    for (a, b), v in table.items():
        assert v == table[(b, a)] == garden.distance(a, b)
        assert v == int(v) and v >= 0
    assert problem.function_value(FunctionTerm("total-cost")) == 0
    assert problem.metric == ("minimize", FunctionTerm("total-cost"))


def test_initial_world_state_small(domains):
    garden = load_garden("small")
    problem = initial_world_problem(garden, domains["classical"])
    assert problem.goal == () and problem.functions == () and problem.metric is None
    objects = {o.name: o.type for o in problem.objects}
    for i in range(1, 16):
        assert objects[f"position{i}"] == "position"
        assert objects[f"plant{i}"] == "plant" and objects[f"seed{i}"] == "seed"
        assert Atom("no-plant-at", (f"position{i}",)) in problem.init
        assert Atom("container-has", ("seedtray", f"seed{i}")) in problem.init
        assert Atom("match-seed-type-n-plant-type", (f"seed{i}", f"plant{i}")) in problem.init
    assert objects["home"] == "position"
    assert not {"seederpos", "seedtray", "weeder"} & set(objects)  # constants are not repeated
    for fact in [("farmbot-at", "home"), ("carry-camera",), ("tool-mount-free",), ("seeder-free",),
                 ("bin-at", "posseedbin", "seedbin"), ("container-at", "posseedtray", "seedtray"),
                 ("tool-at", "wateringnozzlepos", "wateringnozzle"), ("tool-at", "seederpos", "seeder"),
                 ("tool-at", "weederpos", "weeder"), ("tool-at", "soilsensorpos", "soilsensor"),
                 ("tool-rack-at", "weederrack", "weeder", "weederpos")]:
        assert Atom(fact[0], fact[1:]) in problem.init
    assert not any(a.predicate in ("plant-at", "carry-tool", "need-water") for a in problem.init)
    # weeds live at plant level (pddl/README.md, "Weeds"): no weed or count objects
    assert not any(a.predicate in ("weed-at", "one-less", "weeds-left") for a in problem.init)
    assert set(objects.values()) <= {"position", "plant", "seed"}


@pytest.mark.parametrize("name", ["small", "large"])
def test_initial_world_state_cost(domains, name):
    garden = load_garden(name)
    problem = initial_world_problem(garden, domains["cost"])
    assert problem.domain_name == "classical-domain-farmbot-plan-metric"
    assert_distances_complete_and_symmetric(problem, domains["cost"], garden)
    assert len(_distances(problem)) == (len(garden.positions) + 7) * (len(garden.positions) + 6)  # + home + bay


@pytest.mark.planners
def test_initial_world_plants_every_position(domains, tmp_path):
    """d0 from the generated s0 on the small garden, cost domain, lama-first + VAL."""
    garden = load_garden("small")
    problem = initial_world_problem(garden, domains["cost"])
    goal = tuple(Literal(Atom("plant-at", (p, garden.plant_name(p)))) for p in garden.position_names)
    path = tmp_path / "d0.pddl"
    path.write_text(format_problem(replace(problem, goal=goal), domains["cost"]))
    steps = lama_first(paths.domain_path("cost"), path, tmp_path)
    out = validate(paths.domain_path("cost"), path, steps, tmp_path)
    assert sum(s[0] == "place_seed" for s in steps) == 15
    assert final_value(out) == move_cost(Plan.from_steps(steps), garden.distance)


@pytest.mark.parametrize("layout", sorted(LAYOUTS))
@pytest.mark.parametrize("n", SIZES)
def test_watering_problem_shape(domains, layout, n):
    garden = LAYOUTS[layout](n)
    cost = watering_problem(n, layout, domains["cost"])
    classical = watering_problem(n, layout, "classical")
    assert classical.functions == () and classical.metric is None
    assert cost.init == classical.init and cost.goal == classical.goal
    assert cost.goal == tuple(Literal(Atom("watered", (f"position{i}", f"plant{i}"))) for i in range(1, n + 1))
    for i in range(1, n + 1):
        assert Atom("need-water", (f"position{i}", f"plant{i}")) in cost.init
        assert Atom("plant-at", (f"position{i}", f"plant{i}")) in cost.init
    assert Atom("tool-at", ("wateringnozzlepos", "wateringnozzle")) in cost.init
    assert Atom("tool-mount-free", ()) in cost.init
    assert_distances_complete_and_symmetric(cost, domains["cost"], garden)


@pytest.mark.planners
@pytest.mark.parametrize("layout", sorted(LAYOUTS))
@pytest.mark.parametrize("n", SIZES)
def test_watering_problems_solved_and_validated(domains, tmp_path, layout, n):
    garden = LAYOUTS[layout](n)
    for kind, planner in (("classical", ff), ("cost", lama_first)):
        domain_file = paths.domain_path(kind)
        problem = watering_problem(n, layout, domains[kind])
        path = tmp_path / f"watering-{layout}-{n}-{kind}.pddl"
        path.write_text(format_problem(problem, domains[kind]))
        steps = planner(domain_file, path, tmp_path)
        out = validate(domain_file, path, steps, tmp_path)
        assert sum(s[0] == "water_plant" for s in steps) == n
        assert ("pick_up_tool", "wateringnozzlepos", "wateringnozzle") in steps
        if kind == "cost":
            # VAL's cost is the generator's distances summed over the moves
            cost = final_value(out)
            assert cost == move_cost(Plan.from_steps(steps), garden.distance)
            assert cost >= n + 1  # home -> nozzle -> first plant, then n - 1 steps at least


def test_large_problem_round_trip(domains, tmp_path):
    problem = watering_problem(100, "block", domains["cost"])
    path = tmp_path / "w100.pddl"
    path.write_text(format_problem(problem, domains["cost"]))
    assert load_problem(path, domains["cost"]) == problem
    assert len(problem.functions) == 1 + 107 * 106  # home, 100 plants, 6 in the bay


@pytest.mark.parametrize("number", range(1, 6))
def test_committed_cost_scenarios_match_generator(domains, number):
    committed = load_problem(paths.PDDL_DIR / "problems" / f"scenario{number}-cost.pddl", domains["cost"])
    assert committed == scenario_problem(number, "cost")
    classical = scenario_problem(number, "classical")
    assert (committed.objects, committed.init, committed.goal) == (classical.objects, classical.init, classical.goal)
    assert_distances_complete_and_symmetric(committed, domains["cost"], load_garden("scenarios"))


def test_garden_must_match_domain_constants(domains):
    garden = load_garden("small")
    tool = garden.tools[0]
    odd = replace(garden, tools=(Tool("vacuum", tool.display_name, tool.slot, tool.rack),) + garden.tools[1:])
    with pytest.raises(GardenError, match="vacuum is not a tool constant"):
        initial_world_problem(odd, domains["classical"])
    clash = replace(garden, home=replace(garden.home, name="weederpos2"))
    initial_world_problem(clash, domains["classical"])  # any non-constant name is fine
    with pytest.raises(GardenError, match="no location posa"):
        with_move_costs(scenario_problem(5), domains["cost"], garden)
