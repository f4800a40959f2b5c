"""Issue 21's scaling: a problem with a move distance for every pair of positions is read once, its
values without the token tree, and VAL gets only the values a plan reads.

The numeric domain at 1,000 positions holds a million ``(move-distance a b)`` values (52 MB);
the planner at task level never reads them, but the planner interface, the route optimiser and
VAL did, each on its own (bench.scale: 13.8 s of which the planner 0.6 s at 500 positions).
"""
from __future__ import annotations

import threading
from dataclasses import replace

import pytest

from farmbot_rosplan.garden.numeric import NUMERIC_DOMAIN
from farmbot_rosplan.pddl import reader
from farmbot_rosplan.pddl.flat import read_flat_problem
from farmbot_rosplan.pddl.model import FunctionTerm
from farmbot_rosplan.pddl.plan import Plan, PlanAction
from farmbot_rosplan.pddl.reader import load_domain, load_problem
from farmbot_rosplan.pddl.trim import for_plan
from farmbot_rosplan.pddl.writer import write_problem
from farmbot_rosplan.planners import val as val_module
from numeric_tools import watering_file

pytest.importorskip("tarski")


@pytest.fixture()
def numeric(tmp_path):
    _, domain, problem, path = watering_file(tmp_path / "p.pddl", {0: "carrot"})
    return domain, problem, path


def _tarski(path, domain, monkeypatch):
    """The problem as tarski reads it (the fast path turned off)."""
    with monkeypatch.context() as m:
        m.setattr(reader, "_flat", lambda *_: None)
        return reader._load_problem(path, domain)


def test_the_flat_reader_takes_every_value_as_tarski_does(numeric, monkeypatch):
    domain, problem, path = numeric
    assert any(t.name == "move-distance" for t, _ in problem.functions)
    fast = read_flat_problem(path.read_text(), domain, str(path))
    assert fast == problem == _tarski(path, domain, monkeypatch)
    text = path.read_text()
    # a value outside (:init ...), a value that is no number, a commented-out one
    assert read_flat_problem(text.replace("(:goal (and", "(:goal (and (= (moisture plant1) 3)"), domain) is None
    assert read_flat_problem(text.replace("(:init", "(:init (= (moisture plant1) wet)"), domain) is None
    assert read_flat_problem(text.replace("(:init", "(:init (= (moisture ?p) 3)"), domain) is None
    assert read_flat_problem(text.replace("(:init", "(:init (= (wetness plant1) 3)"), domain) is None
    commented = read_flat_problem(text.replace("(:init", "(:init\n; (= (moisture plant1) 99)\n"), domain)
    assert commented == problem


def test_a_problem_file_is_read_once_until_it_changes_and_a_second_reader_waits_for_the_first(numeric, monkeypatch):
    domain, problem, path = numeric
    reads = []
    real = reader._load_problem
    gate = threading.Event()

    def counted(p, d):
        reads.append(p)
        gate.wait(5)
        return real(p, d)

    monkeypatch.setattr(reader, "_load_problem", counted)
    got = []
    threads = [threading.Thread(target=lambda: got.append(load_problem(path, domain))) for _ in range(2)]
    for t in threads:
        t.start()
    gate.set()
    for t in threads:
        t.join(10)
    assert len(reads) == 1 and len(got) == 2 and got[0] is got[1] == problem
    assert load_problem(path, domain) is got[0]
    # another domain object (read anew) is not given the first one's model
    other = replace(domain)
    assert load_problem(path, other) == problem and len(reads) == 2
    # the file rewritten: read again
    changed = replace(problem, functions=tuple((t, 21.0 if t == FunctionTerm("moisture", ("plant1",)) else v)
                                               for t, v in problem.functions))
    write_problem(changed, other, path)
    assert load_problem(path, other) == changed and len(reads) == 3


def _plan(*steps):
    return Plan(tuple(PlanAction(s[0], tuple(s[1:])) for s in steps))


def test_for_plan_keeps_the_facts_the_changing_values_and_the_distances_the_plan_reads(numeric):
    domain, problem, _ = numeric
    plan = _plan(("move", "home", "position1"), ("water_plant", "position1", "plant1"),
                 ("move", "position1", "position3"))
    trimmed = for_plan(domain, problem, plan)
    kept = {t for t, _ in trimmed.functions}
    assert {t.args for t in kept if t.name == "move-distance"} == {("home", "position1"), ("position1", "position3")}
    assert trimmed.init == problem.init and trimmed.objects == problem.objects and trimmed.goal == problem.goal
    # what an action changes, at every plant; a static value of plant1, which the plan waters, not of plant3
    for term, value in problem.functions:
        if term.name in ("moisture", "total-cost", "water-used") or term.args in (("plant1",), ()):
            assert (term, value) in trimmed.functions, term
        elif term.args == ("plant3",):
            assert term not in kept, term
    # nothing to leave out, an action the domain has not, a wrong number of arguments: the problem stays whole
    assert for_plan(domain, trimmed, plan) is None
    assert for_plan(domain, problem, _plan(("fly", "home"))) is None
    assert for_plan(domain, problem, _plan(("move", "home"))) is None
    assert for_plan(replace(domain, processes=("(:process drying)",)), problem, plan) is None


@pytest.mark.planners
def test_val_gives_the_same_verdict_and_value_on_a_large_problem_as_on_the_whole_one(numeric, monkeypatch):
    from farmbot_rosplan.planners import make_planner
    from farmbot_rosplan.routes.tasks import TaskLevelPlanner

    domain, problem, path = numeric
    planner = make_planner("kairos")
    try:
        planner.check_installed()
    except Exception as err:  # PlannerError: not installed here
        pytest.skip(str(err))
    plan = TaskLevelPlanner(planner).solve(NUMERIC_DOMAIN, path, time_limit=60).plan
    broken = Plan(plan.actions[1:])            # the first move left out: the gantry is not where it acts
    whole = [val_module.validate(NUMERIC_DOMAIN, path, p) for p in (plan, broken)]
    written = []
    real = val_module._problem_for

    def recorded(*args):
        written.append(real(*args))
        return written[-1]

    monkeypatch.setattr(val_module, "TRIM_ABOVE_BYTES", 0)
    monkeypatch.setattr(val_module, "_problem_for", recorded)
    trimmed = [val_module.validate(NUMERIC_DOMAIN, path, p) for p in (plan, broken)]
    assert written and all(w != path for w in written)     # VAL was given the trimmed copies
    assert whole[0].valid and trimmed[0].valid and trimmed[0].value == pytest.approx(whole[0].value)
    assert not whole[1].valid and not trimmed[1].valid
    assert load_domain(NUMERIC_DOMAIN) is load_domain(NUMERIC_DOMAIN)
