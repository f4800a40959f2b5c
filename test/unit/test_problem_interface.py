"""Problem generation from KB state and the planner-interface run, without a master.

The ProblemGenerator reads the KB through the same calls the service client
offers; the in-process KnowledgeBase offers them too, so it stands in here.
Planner runs use stub planner commands (python -c ...) through ROSPlan's
planner_command, so no real planner is needed.
"""
import sys

import pytest

from farmbot_rosplan.kb import KnowledgeBase, UpdateKind, fact
from farmbot_rosplan.kb.problem import problem_from_state
from farmbot_rosplan.paths import PDDL_DIR

from farmbot_rosplan.planning import PlannerConfig, run_planner  # noqa: E402  (no ROS needed)
from farmbot_rosplan.kb.problem import ProblemGenerator  # noqa: E402

COST_PROBLEM = """(define (problem water1) (:domain classical-domain-farmbot-plan-metric)
  (:objects home pos1 - position a - plant)
  (:init (farmbot-at home) (tool-mount-free) (carry-camera) (plant-at pos1 a) (need-water pos1 a)
         (tool-at wateringnozzlepos wateringnozzle)
         (tool-rack-at wateringnozzlerack wateringnozzle wateringnozzlepos)
         (= (move-distance home pos1) 12) (= (move-distance pos1 home) 12)
         (= (move-distance home wateringnozzlepos) 3) (= (move-distance wateringnozzlepos home) 3)
         (= (move-distance pos1 wateringnozzlepos) 10) (= (move-distance wateringnozzlepos pos1) 10)
         (= (total-cost) 0))
  (:goal (and (watered pos1 a)))
  (:metric minimize (total-cost)))
"""


@pytest.fixture
def cost(tmp_path):
    from farmbot_rosplan.pddl.reader import load_domain, load_problem
    domain = load_domain(PDDL_DIR / "domain-cost.pddl")
    (tmp_path / "p.pddl").write_text(COST_PROBLEM)
    problem = load_problem(tmp_path / "p.pddl", domain)
    kb = KnowledgeBase(domain)
    kb.load_problem(problem)
    return domain, problem, kb


def test_generated_problem_has_the_same_objects_facts_functions_goals_and_metric(cost, tmp_path):
    from farmbot_rosplan.pddl.reader import load_problem
    domain, problem, kb = cost
    text = ProblemGenerator(domain, kb).generate()
    assert text.startswith("(define (problem task) (:domain classical-domain-farmbot-plan-metric)")
    (tmp_path / "generated.pddl").write_text(text)
    again = load_problem(tmp_path / "generated.pddl", domain)
    assert (again.objects, again.init, again.functions, again.goal, again.metric) == \
        (problem.objects, problem.init, problem.functions, problem.goal, problem.metric)


def test_generation_follows_the_kb_and_drops_explicitly_false_facts(cost):
    domain, problem, kb = cost
    kb.update_array([UpdateKind.ADD_KNOWLEDGE, UpdateKind.ADD_GOAL],
                    [fact("need-water", "pos1", "a", negated=True), fact("farmbot-at", "home")])
    text = ProblemGenerator(domain, kb).generate()
    assert "(need-water pos1 a)" not in text
    assert "(farmbot-at home)" in text.split("(:goal")[1]


def test_problem_from_state_refuses_a_state_that_does_not_fit(cost):
    from farmbot_rosplan.errors import KnowledgeError
    domain, problem, kb = cost
    with pytest.raises(KnowledgeError, match="unknown object 'pos9'"):
        problem_from_state(domain, [("home", "position")], [fact("farmbot-at", "pos9")], [], [], None)


def _config(tmp_path, command, **kw):
    return PlannerConfig(planner_command=command, planner_time_limit=kw.pop("limit", 60.0),
                         domain_path=str(PDDL_DIR / "domain-classical.pddl"),
                         problem_path=str(tmp_path / "problem.pddl"), data_path=str(tmp_path) + "/",
                         use_problem_topic=True, validate=False, **kw)


def stub(code):
    return f"{sys.executable} -c \"{code}\" DOMAIN PROBLEM"


def test_a_plan_from_a_planner_command_is_written_and_returned(tmp_path):
    problem = (PDDL_DIR / "problems" / "scenario2.pddl").read_text()
    outcome = run_planner(_config(tmp_path, stub("print('(move home posa)'); print('(move posa posb)')")), problem)
    assert outcome.plan_found and outcome.status == "solved"
    assert outcome.plan_text.splitlines() == ["0.000: (move home posa)  [1.000]", "1.000: (move posa posb)  [1.000]"]
    assert (tmp_path / "plan.pddl").read_text() == outcome.plan_text
    assert (tmp_path / "problem.pddl").read_text() == problem


def test_a_crash_keeps_its_exit_status(tmp_path):
    problem = (PDDL_DIR / "problems" / "scenario2.pddl").read_text()
    outcome = run_planner(_config(tmp_path, stub("import sys; sys.exit(5)")), problem)
    assert not outcome.plan_found
    assert (outcome.status, outcome.exit_code) == ("error", 5)
    assert "5" in outcome.message


def test_a_missing_planner_is_not_installed(tmp_path):
    outcome = run_planner(_config(tmp_path, "no_such_planner_here DOMAIN PROBLEM"), "")
    assert (outcome.plan_found, outcome.status) == (False, "not-installed")
    assert "no_such_planner_here" in outcome.message


def test_a_command_without_placeholders_is_refused(tmp_path):
    outcome = run_planner(_config(tmp_path, "ff -o domain.pddl"), "")
    assert not outcome.plan_found and "DOMAIN" in outcome.message


def test_an_unknown_adapter_name(tmp_path):
    config = PlannerConfig(planner="popf", domain_path="d", problem_path="p")
    outcome = run_planner(config, None)
    assert outcome.status == "not-installed" and "popf" in outcome.message


def test_a_problem_file_newer_than_the_last_message_wins(tmp_path):
    import os
    from farmbot_rosplan.planning import NoProblem, problem_from_topic
    path = tmp_path / "problem.pddl"
    assert problem_from_topic("(old message)", 1000.0, str(path)) == "(old message)"   # no file
    path.write_text("(new problem)")
    os.utime(path, (2000.0, 2000.0))
    assert problem_from_topic("(old message)", 1000.0, str(path)) is None              # plan the file
    assert problem_from_topic("(new message)", 3000.0, str(path)) == "(new message)"
    with pytest.raises(NoProblem, match="problem_generation_server"):
        problem_from_topic(None, 3000.0, str(path))          # a file older than the node: never used
    assert problem_from_topic(None, 1500.0, str(path)) is None
