"""The problem as one plan needs it: the values of static functions that the plan never reads left out.

A cost or numeric problem of a 1,000-position garden holds a ``(move-distance a b)``
for every pair, a million values (52 MB), and a plan of it reads about a thousand.
VAL reads the whole file at every check (issue 21: three checks a plan took 3.5 s
at 500 positions, the planner 0.6 s). ``for_plan`` keeps what VAL can need:

- every fact, object, goal and metric, and the values a numeric goal reads;
- every value of a function some action changes (``total-cost``, ``moisture``);
- of a static function (no action changes it), the values the plan's actions
  read, ground by their arguments.

The plan is not judged here: an action the domain does not have, or with the
wrong number of arguments, leaves the problem whole, so that VAL says what is
wrong as it always has. A domain with PDDL+ processes is left whole too (its
processes read functions of every object, and this package does not read them).
"""
from __future__ import annotations

from dataclasses import replace
from typing import Optional, Set

from farmbot_rosplan.errors import PddlError
from farmbot_rosplan.pddl.model import Domain, FunctionTerm, Problem
from farmbot_rosplan.pddl.plan import Plan


def changed_functions(domain: Domain) -> Set[str]:
    """Names of the functions some operator's effect changes."""
    return {e.fluent.name for op in domain.operators for e in op.numeric_effects}


def for_plan(domain: Domain, problem: Problem, plan: Plan) -> Optional[Problem]:
    """``problem`` without the static function values ``plan`` does not read; None when nothing
    would be left out or the problem must stay whole (see the module's doc)."""
    if domain.processes or not problem.functions:
        return None
    changed = changed_functions(domain)
    operators = {op.name: op for op in domain.operators}
    read: Set[FunctionTerm] = {t for c in problem.numeric_goal for t in c.terms()}
    whole: Set[str] = set()      # static functions whose terms a ground action leaves open
    for action in plan.actions:
        op = operators.get(action.name)
        if op is None:
            return None
        try:
            ground = op.ground(action.args)
        except PddlError:
            return None
        terms = [t for e in ground.numeric_effects for t in e.terms()]
        terms += [t for c in ground.numeric_precondition for t in c.terms()]
        for term in terms:
            if any(a.startswith("?") for a in term.args):
                whole.add(term.name)
            else:
                read.add(term)
    kept = tuple((term, value) for term, value in problem.functions
                 if term.name in changed or term.name in whole or not term.args or term in read)
    if len(kept) == len(problem.functions):
        return None
    return replace(problem, functions=kept)
