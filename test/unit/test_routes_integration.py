"""The route optimiser where plans are made: plan --route, the planner interface's run_planner,
bench_planners' NAME+route, and the APP report's move cost saved."""
from __future__ import annotations

import json
import math

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.app.controller import RunReport, TransitionRecord
from farmbot_rosplan.app import report as app_report
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.garden.generator import watering_garden_problem
from farmbot_rosplan.pddl.reader import load_domain
from farmbot_rosplan.pddl.writer import format_problem
from farmbot_rosplan.planners import make_planner


def _installed(name):
    try:
        make_planner(name).check_installed()
        return True
    except Exception:  # PlannerError: not built here
        return False


needs_lama = pytest.mark.skipif(not _installed("lama-first"), reason="Fast Downward not installed")


@pytest.fixture(scope="module")
def small_watering(tmp_path_factory):
    domain = load_domain(paths.domain_path("cost"))
    path = tmp_path_factory.mktemp("routes") / "w-small.pddl"
    path.write_text(format_problem(watering_garden_problem(load_garden("small"), domain), domain))
    return path


@needs_lama
def test_plan_route_json_reports_the_move_cost_before_and_after(small_watering, capsys):
    from farmbot_rosplan.cli.plan import run

    assert run(["--planner", "lama-first", "--route", "--json", str(paths.domain_path("cost")),
                str(small_watering)]) == 0
    out = json.loads(capsys.readouterr().out)
    route = out["route"]
    assert route["changed"] and route["move_cost_after"] == 11638 < route["move_cost_before"]
    assert out["plans"][out["best"]]["move_cost"] == 11638 and out["plans"][out["best"]]["valid"]
    assert run(["--planner", "lama-first", "--json", str(paths.domain_path("cost")), str(small_watering)]) == 0
    assert json.loads(capsys.readouterr().out)["route"] is None


@needs_lama
def test_the_planner_interface_optimises_unless_told_not_to(small_watering, tmp_path):
    from farmbot_rosplan.planning import PlannerConfig, run_planner

    config = PlannerConfig(planner="lama-first", planner_time_limit=10, domain_path=str(paths.domain_path("cost")),
                           problem_path=str(small_watering), data_path=str(tmp_path), use_problem_topic=False)
    routed = run_planner(config, None)
    assert routed.plan_found and routed.route.changed and routed.cost == routed.route.cost_after == 11638
    assert (tmp_path / "plan.pddl").read_text() == routed.plan_text
    plain = run_planner(PlannerConfig(**{**config.__dict__, "route_optimizer": False}), None)
    assert plain.plan_found and plain.route is None and plain.cost == routed.route.cost_before


@pytest.mark.skipif(not _installed("ff"), reason="FF not installed")
def test_the_planner_interface_optimises_a_classical_plan_on_the_gardens_distances(tmp_path):
    """A classical problem has no (move-distance a b) values: with ~route_garden (farm.launch passes
    its garden) the optimiser orders the visits on the garden's; without it the plan stands."""
    from farmbot_rosplan.planning import PlannerConfig, run_planner

    domain = load_domain(paths.domain_path("classical"))
    problem = tmp_path / "w-small-classical.pddl"
    problem.write_text(format_problem(watering_garden_problem(load_garden("small"), domain), domain))
    config = PlannerConfig(planner="ff", planner_time_limit=10, domain_path=str(paths.domain_path("classical")),
                           problem_path=str(problem), data_path=str(tmp_path), use_problem_topic=False,
                           route_garden="small")
    routed = run_planner(config, None)
    assert routed.plan_found and routed.route is not None and routed.route.changed, routed.message
    assert routed.route.cost_after == 11638 < routed.route.cost_before      # the proven optimum (docs/routes.md)
    assert routed.move_saved == routed.route.cost_before - 11638
    plain = run_planner(PlannerConfig(**{**config.__dict__, "route_garden": ""}), None)
    assert plain.plan_found and not plain.route.changed and "not optimised" in plain.message


def test_bench_accepts_route_variants_and_real_gardens():
    from farmbot_rosplan.bench.scaleup import BenchConfig, BenchmarkError, Job, parse_planners

    assert parse_planners("ff+route,lama-first+route:classical") == (("ff+route", "classical"),
                                                                     ("lama-first+route", "classical"))
    with pytest.raises(BenchmarkError, match="unknown planner 'fd\\+route'"):
        parse_planners("fd+route")
    with pytest.raises(BenchmarkError, match="no real garden has 20 positions"):
        Job("ff", "classical", "garden", 20, 0, 1.0)
    config = BenchConfig((("ff+route", "classical"),), (15, 20, 50), ("garden", "block"), 1, 5.0, 5.0)
    assert [(j.layout, j.size) for j in config.jobs()] == [("garden", 15), ("block", 15), ("block", 20),
                                                            ("garden", 50), ("block", 50)]


@pytest.mark.skipif(not _installed("ff"), reason="FF not installed")
def test_a_bench_job_records_the_optimum_and_the_route():
    from farmbot_rosplan.bench.scaleup import Job, run_job

    plain = run_job(Job("ff", "classical", "garden", 15, 0, 30.0)).run
    routed = run_job(Job("ff+route", "classical", "garden", 15, 0, 30.0)).run
    assert plain.optimal_cost == routed.optimal_cost == 11638 and plain.optimal_exact
    assert plain.cost_ratio == pytest.approx(plain.cost_last / 11638) and plain.route_time is None
    assert routed.cost_ratio == 1.0 and routed.route_cost_before == plain.cost_last and routed.route_time > 0


def _record(index, name, saved):
    return TransitionRecord(index=index, name=name, start="s0", end="s1", succeeded=True, planner="lama",
                            planning_time=1.0, planner_limit=5.0, last_plan_time=0.5, plan_length=10,
                            plan_cost=100.0, exec_wall=2.0, exec_device=20.0, move_device=15.0, move_wall=1.0,
                            total_wall=3.5, replans=0, action_counts=(("move", 4),), weeds_found=0,
                            move_saved=saved)


def test_the_app_report_shows_the_move_cost_saved_per_transition():
    records = (_record(0, "d0", None), _record(1, "d1", 2500.0), _record(2, "d2", 0.0))
    run = RunReport(records, True, "", "s1", 10.0, ())
    assert "route saved 2500" in app_report.progress_line(records[1])
    assert "route saved" not in app_report.progress_line(records[0])
    b = app_report.breakdown(run)
    assert b["move_cost_saved"] == 2500.0 and b["route_optimised_plans"] == 2
    text = app_report.table(run)
    assert "move cost saved 2500 in 2 plan(s), 1250 per transition; by transition: d1 2500 d2 0" in text
    again = app_report.from_json(app_report.to_json(run))
    assert [r.move_saved for r in again.transitions] == [None, 2500.0, 0.0]
    assert not math.isnan(b["move_cost_saved"])


def test_make_results_reports_each_planner_against_the_optimum(tmp_path):
    from farmbot_rosplan.bench.scaleup import JobOutcome, ResultStore, RunRow
    from farmbot_rosplan.cli import make_results

    def row(planner, domain, cost, ratio, route_time=None):
        return RunRow(planner, domain, "garden", 50, 0, 5.0, "solved", 0, 0.1, 0.2, 1, cost, cost, 102, 102, True,
                      0.3, "", "", optimal_cost=20186.0, optimal_exact=True, cost_ratio=ratio,
                      route_cost_before=None if route_time is None else 76134.0, route_time=route_time)

    store = ResultStore(tmp_path / "routes")
    for run in (row("lama-first", "cost", 76134.0, 3.7716), row("lama-first+route", "cost", 20186.0, 1.0, 0.28),
                RunRow("ff+route", "classical", "garden", 50, 0, 5.0, "timeout", None, None, None, 0, None, None,
                       None, None, None, 5.0, "", "time limit", optimal_cost=20186.0, optimal_exact=True)):
        store.append(JobOutcome(run))
    out = tmp_path / "doc" / "results.md"
    assert make_results.main(["--bench", str(tmp_path / "none"), "--routes", str(tmp_path / "routes"),
                              "--out", str(out)]) == 0
    text = out.read_text()
    assert "## Optimal routes (issue 10)" in text
    assert "- LAMA-first (5 s limit): worst 3.772x the optimum (garden 50); within 1% in 0 of 1 runs" in text
    assert "- LAMA-first + route (5 s limit): worst 1.000x the optimum (garden 50); within 1% in all 1 runs" in text
    assert "| LAMA-first + route | cost | 5 | garden | 50 | 1 | 20186 | 20186 | 1.000 | 1.000 | 1/1 | 0.280 | 0.280 |" in text
    assert (out.parent / "results" / "fig26_cost_ratio_garden.png").exists()
    assert make_results.main(["--bench", str(tmp_path / "none"), "--routes", str(tmp_path / "nowhere"),
                              "--out", str(out)]) == 2
