"""JSON forms of what the store keeps: a KB state (as a Problem) and transition records."""
from __future__ import annotations

from typing import Mapping

from farmbot_rosplan.app.controller import TransitionRecord
from farmbot_rosplan.kb.numeric_goals import comparison_from_json, comparison_to_json
from farmbot_rosplan.pddl.model import Atom, FunctionTerm, Literal, Problem, TypedName

_RECORD_FIELDS = tuple(TransitionRecord.__dataclass_fields__)


def problem_to_json(problem: Problem) -> dict:
    metric = None
    if problem.metric is not None:
        metric = [problem.metric[0], problem.metric[1].name, list(problem.metric[1].args)]
    return {
        "name": problem.name, "domain": problem.domain_name,
        "objects": [[o.name, o.type] for o in problem.objects],
        "init": sorted([a.predicate, *a.args] for a in problem.init),
        "functions": [[t.name, list(t.args), v] for t, v in problem.functions],
        "goal": [[lit.atom.predicate, list(lit.atom.args), lit.negated] for lit in problem.goal],
        "metric": metric,
        # issue 21: numeric goals, only when there are (older stores have none)
        **({"numeric_goal": [comparison_to_json(c) for c in problem.numeric_goal]} if problem.numeric_goal else {}),
    }


def problem_from_json(data: Mapping) -> Problem:
    """The Problem back; KeyError/TypeError/ValueError on a malformed value (the caller says where)."""
    metric = data.get("metric")
    return Problem(
        name=str(data["name"]), domain_name=str(data["domain"]),
        objects=tuple(TypedName(str(n), str(t)) for n, t in data["objects"]),
        init=frozenset(Atom(str(a[0]), tuple(map(str, a[1:]))) for a in data["init"]),
        functions=tuple((FunctionTerm(str(n), tuple(map(str, args))), float(v)) for n, args, v in data["functions"]),
        goal=tuple(Literal(Atom(str(p), tuple(map(str, args))), bool(neg)) for p, args, neg in data["goal"]),
        metric=(str(metric[0]), FunctionTerm(str(metric[1]), tuple(map(str, metric[2])))) if metric else None,
        numeric_goal=tuple(comparison_from_json(c) for c in data.get("numeric_goal", ())),
    )


def record_to_json(record: TransitionRecord) -> dict:
    out = {k: getattr(record, k) for k in _RECORD_FIELDS}
    out["action_counts"] = [list(p) for p in record.action_counts]
    return out


def record_from_json(data: Mapping) -> TransitionRecord:
    values = {k: data[k] for k in _RECORD_FIELDS if k in data}
    values["action_counts"] = tuple((str(n), int(c)) for n, c in data.get("action_counts", ()))
    return TransitionRecord(**values)
