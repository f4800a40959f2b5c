"""Weeding that scales (pddl/README.md, "Weeds"): a d4 problem with 500 weeds
around the 50 plants of the thesis's large garden has the objects and facts of
the same garden with no weeds, FF and LAMA solve it, VAL accepts the plans, and
dispatching the plan on the simulated FarmBot pulls every one of the 500 weeds.

The weeds come from the real path (bench_weeding's staging): the simulator
grows ten around every plant, the FarmBot action interface's detect_weed sees
them through plant-detection over a real mosquitto, and its KB updates go into
the in-process knowledge base, which writes the problem.
"""
import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.bench.weeding import close_staged, detect_weeds_everywhere, staged_garden, staged_kb
from farmbot_rosplan.dispatch import SimpleDispatcher, parse_plan
from farmbot_rosplan.dispatch.actions import INFO_WEEDS_REMOVED
from farmbot_rosplan.dispatch.dispatcher import DispatchStatus
from farmbot_rosplan.errors import PlannerError
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.kb.items import ItemKind, KnowledgeItem, UpdateKind
from farmbot_rosplan.pddl.writer import format_problem
from farmbot_rosplan.planners import PlanStatus, make_planner

pytestmark = pytest.mark.planners

ROUNDS = 10          # one weed per plant per round: 500 weeds on 50 plants
LAMA_LIMIT = 20.0    # generous on a loaded machine; the first plan comes in about a second


@pytest.fixture(scope="module")
def garden():
    return load_garden("large")


@pytest.fixture(scope="module")
def weedy(garden):
    """The sensing updates of detect_weed at each of the 50 plants after ten spawn rounds,
    with the simulator and interface that made them (bench_weeding's staging)."""
    staged = staged_garden(garden, ROUNDS)
    _, sim, _, interface = staged
    try:
        kb = staged_kb(garden, "classical", "d4")
        updates, found = detect_weeds_everywhere(garden, interface, kb)
        yield {"updates": updates, "found": found, "sim": sim, "interface": interface}
    finally:
        close_staged(staged)


def d4_problems(garden, kind, updates):
    """(with weeds, without): the same garden after d3, with the camera's updates or none seen."""
    kb = staged_kb(garden, kind, "d4")
    kb.update_array([k for k, _ in updates], [i for _, i in updates])
    clean = staged_kb(garden, kind, "d4")
    none = [KnowledgeItem(ItemKind.FACT, name="no-weed-at", values=(("x", p),)) for p in garden.position_names]
    clean.update_array([UpdateKind.ADD_KNOWLEDGE] * len(none), none)
    return kb.domain, kb, clean


@pytest.mark.parametrize("kind", ["classical", "cost"])
def test_500_weeds_leave_the_d4_problem_as_small_as_a_weedless_one(garden, weedy, kind):
    assert weedy["found"] == ROUNDS * len(garden.positions) == 500
    assert len(weedy["sim"].state_tree()["sim"]["weeds"]) == weedy["found"]   # none grew while detecting
    _, kb, clean = d4_problems(garden, kind, weedy["updates"])
    with_weeds, without = kb.to_problem("d4"), clean.to_problem("d4")
    assert len(with_weeds.objects) == len(without.objects)
    assert len(with_weeds.init) == len(without.init)
    assert len(with_weeds.functions) == len(without.functions)
    assert {a.args for a in with_weeds.init if a.predicate == "weed-at"} == {(p,) for p in garden.position_names}


def solve(planner_name, domain_kind, text, tmp_path, limit):
    planner = make_planner(planner_name)
    try:
        planner.check_installed()
    except PlannerError as err:
        pytest.skip(str(err))
    problem = tmp_path / f"d4-{domain_kind}.pddl"
    problem.write_text(text)
    result = planner.solve(paths.domain_path(domain_kind), problem, limit)
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.plans and all(f.validation is not None and f.validation.valid for f in result.plans), \
        [f.validation for f in result.plans]
    return result.best.plan


def test_lama_solves_the_500_weed_problem_with_valid_plans(garden, weedy, tmp_path):
    domain, kb, _ = d4_problems(garden, "cost", weedy["updates"])
    plan = solve("lama", "cost", format_problem(kb.to_problem("d4"), domain), tmp_path, LAMA_LIMIT)
    removals = [a.args[0] for a in plan.actions if a.name == "remove_weed"]
    assert sorted(removals) == sorted(garden.position_names)


def test_ff_plan_for_500_weeds_pulls_every_weed_on_the_device(garden, weedy, tmp_path):
    domain, kb, _ = d4_problems(garden, "classical", weedy["updates"])
    plan = solve("ff", "classical", format_problem(kb.to_problem("d4"), domain), tmp_path, 120.0)
    assert sorted(a.args[0] for a in plan.actions if a.name == "remove_weed") == sorted(garden.position_names)
    # execute it: the interface visits every kept weed; the simulator ends with none of them standing
    sim, interface = weedy["sim"], weedy["interface"]
    standing = {w["id"] for w in sim.state_tree()["sim"]["weeds"]}
    feedback = []

    def record(fb):
        feedback.append(fb)
        dispatcher.on_feedback(fb)

    dispatcher = SimpleDispatcher(kb, lambda a: interface.handle(a, kb, record), record, action_timeout=600)
    result = dispatcher.dispatch(parse_plan(plan, kb))
    assert result.status == DispatchStatus.COMPLETED, result.message
    assert result.goal_achieved
    removed = sum(int(dict(f.information).get(INFO_WEEDS_REMOVED, 0)) for f in feedback if f.information)
    assert removed == weedy["found"]
    left = {w["id"] for w in sim.state_tree()["sim"]["weeds"]}
    assert not (standing & left), f"{len(standing & left)} detected weeds still standing"


def test_bench_weeding_and_its_results_section(tmp_path, capsys):
    from farmbot_rosplan.bench import results
    from farmbot_rosplan.cli import bench_weeding

    out = tmp_path / "weeding.csv"
    assert bench_weeding.main(["--garden", "small", "--rounds", "2", "--planners", "ff", "--repeats", "1",
                               "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "small: 15 plants, 30 weeds found by detect_weed" in printed
    rows = list(__import__("csv").DictReader(out.open()))
    assert {(r["stage"], r["domain"]) for r in rows} == {("d3", "classical"), ("d4", "classical")}
    assert all(r["valid"] == "True" for r in rows)
    d3, d4 = (next(r for r in rows if r["stage"] == s) for s in ("d3", "d4"))
    assert d3["objects"] == d4["objects"] and d4["weeds"] == "30"
    section = "\n".join(results.weeding_section(rows))
    assert "## Weeding that scales" in section and "| FF | classical | 30 |" in section
    assert bench_weeding.main(["--planners", "ff:strips"]) == 2
    assert "the domain is classical or cost" in capsys.readouterr().err
