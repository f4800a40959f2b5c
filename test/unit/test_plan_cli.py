"""The ``plan`` command: output on success, one clear line and a non-zero exit on bad input."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from farmbot_rosplan.cli.plan import EXIT_CODES, main
from farmbot_rosplan.planners import PlanStatus

REPO = Path(__file__).resolve().parents[2]
INPUTS = Path(__file__).parent / "data" / "planner_outputs" / "inputs"
VISIT = str(INPUTS / "visit-domain.pddl"), str(INPUTS / "visit-problem.pddl")
DETOUR = str(INPUTS / "detour-domain.pddl"), str(INPUTS / "detour-problem.pddl")


def run_cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_line(err: str) -> str:
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


@pytest.mark.planners
def test_prints_plan_length_cost_val_and_timings(capsys):
    code, out, err = run_cli(capsys, "--planner", "lama", "--time-limit", "5", *DETOUR)
    assert code == 0, err
    assert "status: solved" in out and "wall time:" in out
    assert "length 2, cost 2, VAL: valid" in out
    assert "(drive start hub)" in out and "(drive hub goal)" in out
    assert "plans found:" in out  # the anytime run's first plan (cost 100) and the improvement


@pytest.mark.planners
def test_json_output(capsys):
    code, out, _ = run_cli(capsys, "--planner", "ff", "--json", *VISIT)
    assert code == 0
    data = json.loads(out)
    assert data["planner"] == "ff" and data["status"] == "solved" and data["exit_code"] == 0
    best = data["plans"][data["best"]]
    assert best["valid"] is True and best["length"] == 4 and best["actions"][0] == "(drive start hub)"


@pytest.mark.planners
def test_unsolvable_problem(capsys):
    code, out, err = run_cli(capsys, "--planner", "ff", VISIT[0], str(INPUTS / "visit-deadend.pddl"))
    assert code == EXIT_CODES[PlanStatus.UNSOLVABLE]
    line = one_line(err)
    assert line.startswith(f"plan: {INPUTS / 'visit-deadend.pddl'}: unsolvable:")


def test_missing_file(capsys):
    code, _, err = run_cli(capsys, VISIT[0], str(INPUTS / "no-such-problem.pddl"))
    assert code == EXIT_CODES["bad input"]
    assert one_line(err) == f"plan: {INPUTS / 'no-such-problem.pddl'}: no such file"


def test_pddl_syntax_error_names_file_and_line(capsys):
    code, _, err = run_cli(capsys, str(INPUTS / "broken-domain.pddl"), VISIT[1])
    assert code == EXIT_CODES["bad input"]
    line = one_line(err)
    assert line.startswith(f"plan: {INPUTS / 'broken-domain.pddl'}:")


def test_unknown_planner(capsys):
    code, _, err = run_cli(capsys, "--planner", "popf", *VISIT)
    assert code == EXIT_CODES["bad input"]
    assert "unknown planner 'popf'" in one_line(err)


def test_planner_not_installed(capsys, monkeypatch, tmp_path):
    monkeypatch.setenv("FARMBOT_ROSPLAN_CACHE", str(tmp_path))
    code, _, err = run_cli(capsys, "--planner", "lama", "--no-check", *VISIT)
    assert code == EXIT_CODES[PlanStatus.NOT_INSTALLED]
    assert "Fast Downward 20.6.4 is not built" in one_line(err)


def test_usage_errors_are_one_line(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main([VISIT[0]])
    assert exit_info.value.code == EXIT_CODES["bad input"]
    assert "required: PROBLEM" in one_line(capsys.readouterr().err)
    code, _, err = run_cli(capsys, "--time-limit", "0", *VISIT)
    assert code == EXIT_CODES["bad input"] and "--time-limit must be positive" in one_line(err)


def test_a_problem_without_its_domain_says_both_are_needed(capsys):
    """Issue 25 item 5: ``plan pddl/problems/scenario2.pddl``, the domain forgotten."""
    with pytest.raises(SystemExit) as exit_info:
        main([str(REPO / "pddl" / "problems" / "scenario2.pddl")])
    assert exit_info.value.code == EXIT_CODES["bad input"]
    line = one_line(capsys.readouterr().err)
    assert "needs a DOMAIN and a PROBLEM file" in line and "scenario2.pddl" in line


def test_help_names_the_default_route_solver(capsys):
    """Issue 25 item 6: the default is routes.tsp.DEFAULT_SOLVER (fast-tsp), not elkai."""
    from farmbot_rosplan.routes.tsp import DEFAULT_SOLVER
    with pytest.raises(SystemExit):
        main(["--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert f"(default {DEFAULT_SOLVER};" in out and "elkai" not in out


@pytest.mark.planners
def test_the_script_shim_runs_main():
    env = dict(os.environ, PYTHONPATH=str(REPO / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    done = subprocess.run([sys.executable, str(REPO / "scripts" / "plan"), "--planner", "ff", "--json", *VISIT],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, timeout=120)
    assert done.returncode == 0, done.stderr.decode()
    assert json.loads(done.stdout)["status"] == "solved"
    assert len((REPO / "scripts" / "plan").read_text().splitlines()) <= 12


@pytest.mark.planners
def test_move_costs_from_the_cost_problem(capsys):
    from farmbot_rosplan import paths

    problems = paths.PDDL_DIR / "problems"
    code, out, _ = run_cli(capsys, "--planner", "ff", "--json", "--distances", str(problems / "scenario2-cost.pddl"),
                           str(paths.domain_path("classical")), str(problems / "scenario2.pddl"))
    classical = json.loads(out)["plans"][0]
    assert code == 0 and classical["cost"] == classical["move_cost"] > 0
    code, out, _ = run_cli(capsys, "--planner", "lama-first", "--json",
                           str(paths.domain_path("cost")), str(problems / "scenario2-cost.pddl"))
    cost = json.loads(out)["plans"][0]
    assert code == 0 and cost["cost"] == cost["val_value"] == cost["move_cost"]


def test_move_costs_are_the_problems_and_keep_the_service_distance(tmp_path):
    """``plan`` prices a move by the problem's own ``(move-distance a b)``, which the generator takes from
    ``Garden.distance``; so on a benchmark layout home and the tool bay are ``service_distance`` away,
    not their grid distance (a geometric copy of the rule that ignores service_distance disagrees here)."""
    from argparse import Namespace

    from farmbot_rosplan import paths
    from farmbot_rosplan.cli.plan import _distance
    from farmbot_rosplan.garden import layout
    from farmbot_rosplan.garden.generator import problem_positions, watering_garden_problem
    from farmbot_rosplan.pddl.reader import load_domain, load_problem
    from farmbot_rosplan.pddl.writer import write_problem

    garden = layout("block", 12)
    domain = load_domain(paths.domain_path("cost"))
    path = write_problem(watering_garden_problem(garden, domain), domain, tmp_path / "watering-12.pddl")
    problem = load_problem(path, domain)
    distance = _distance(Namespace(distances=None, problem=path), problem)
    far = garden.location(garden.position_names[-1]).point
    home = garden.home.point
    assert garden.service_distance == 1 < abs(far.x - home.x) + abs(far.y - home.y)
    assert distance(garden.home.name, garden.position_names[-1]) == 1
    names = problem_positions(problem, domain)
    assert garden.home.name in names
    for a in names:
        for b in names:
            if a != b:
                assert distance(a, b) == garden.distance(a, b), (a, b)
