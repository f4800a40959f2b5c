"""The optimiser after a planner: one call from a ``PlanResult`` to a ``PlanResult`` with the shorter route.

``optimise_result(result, domain_path, problem_path, distance)`` optimises
the planner's best plan and, when the optimiser keeps a new plan, returns
the result with that plan appended (found when the planner ended plus the
optimiser's time; VAL's verdict and cost as the planners give them), so
``result.best`` is the new plan. The ``RouteReport`` says what was done.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Optional, Tuple, Union

from farmbot_rosplan.errors import PddlError
from farmbot_rosplan.pddl.plan import Plan
from farmbot_rosplan.routes.optimizer import Distance, RouteOptimizer, RouteReport

PathLike = Union[str, Path]
#: The suffix that names a planner with the optimiser after it: "lama-first+route".
ROUTE_SUFFIX = "+route"


def split_route_suffix(name: str) -> Tuple[str, bool]:
    """``"ff+route"`` -> ``("ff", True)``; ``"ff"`` -> ``("ff", False)``."""
    name = name.strip().lower()
    if name.endswith(ROUTE_SUFFIX):
        return name[: -len(ROUTE_SUFFIX)], True
    return name, False


def optimise_result(result, domain_path: PathLike, problem_path: PathLike, distance: Optional[Distance] = None,
                    optimizer: Optional[RouteOptimizer] = None, validate: bool = True, *,
                    domain=None, problem=None):
    """``(result', report)``; ``report`` is None when ``result`` has no plan to optimise.

    ``distance`` defaults to the problem's ``(move-distance a b)`` values (the
    cost domain); a classical problem needs the garden's (``Garden.distance``).
    ``domain``/``problem``: the files' models when the caller has them (reading
    a problem with all its move distances takes longer than optimising it).
    """
    from farmbot_rosplan.pddl.reader import load_domain, load_problem
    from farmbot_rosplan.planners import FoundPlan, Validation
    from farmbot_rosplan.planners import val as val_module
    from farmbot_rosplan.planners.distances import distances_of

    best = result.best
    if best is None:
        return result, None
    optimizer = optimizer or RouteOptimizer()
    domain = domain or load_domain(domain_path)
    problem = problem or load_problem(problem_path, domain)
    if distance is None:
        try:
            distance = distances_of(problem, str(problem_path))
        except PddlError as err:  # a classical problem without distances
            report = RouteReport(best.plan, False, float("nan"), float("nan"), 0.0, optimizer.solver, 0, 0,
                                 f"not optimised: {err}")
            return replace(result, message=_join(result.message, report.summary())), report

    def check(plan: Plan) -> Validation:
        return val_module.validate(domain_path, problem_path, plan)

    report = optimizer.optimise(domain, problem, best.plan, distance, check if validate else None)
    message = _join(result.message, report.summary())
    if not report.changed:
        return replace(result, message=message), report
    validation = report.validation
    if validation is not None and problem.metric is not None:   # the model is read: no second pass over the file
        cost = validation.value
    else:
        cost = report.cost_after
    found = FoundPlan(report.plan, result.wall_time + report.seconds, validation, cost, report.cost_after)
    return replace(result, plans=result.plans + (found,), wall_time=result.wall_time + report.seconds,
                   message=message), report


def _join(*parts: str) -> str:
    return "; ".join(p for p in parts if p)
