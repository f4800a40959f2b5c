"""The optimiser after a planner: ``RoutePlanner``, one decorator over any planner (``NAME+route``).

``RoutePlanner(planner).solve_with_report(domain, problem, limit)`` runs the
planner, then the route optimiser on its best plan: ``(PlanResult, RouteReport)``.
Its ``solve`` is ``Planner.solve`` (the report dropped), so it goes wherever a
planner goes. ``routed_planner("ff+route")`` builds one from a name
(``planners.split_route_suffix`` parses the suffix, in one place). The planner
interface (planning.run), ``plan`` (cli/plan.py) and the benchmarks
(bench/scaleup.py) use it; none of them optimises a route by hand.

``optimise_result(result, domain_path, problem_path, distance)`` is the step
itself: it optimises the planner's best plan and, when the optimiser keeps a
new plan, returns the result with that plan appended (found when the planner
ended plus the optimiser's time; VAL's verdict and cost as the planners give
them), so ``result.best`` is the new plan. The ``RouteReport`` says what was done.
"""
from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path
from typing import Optional, Union

from farmbot_rosplan.errors import FarmbotRosplanError, PddlError
from farmbot_rosplan.pddl.plan import Plan
from farmbot_rosplan.planners import ROUTE_SUFFIX, Planner, make_planner, split_route_suffix
from farmbot_rosplan.routes.optimizer import Distance, RouteOptimizer, RouteReport

PathLike = Union[str, Path]
__all__ = ["ROUTE_SUFFIX", "RoutePlanner", "optimise_result", "routed_planner", "split_route_suffix"]


class RoutePlanner(Planner):
    """``planner``, then the route optimiser on its best plan (the plan is kept only when it replays,
    VAL accepts it and it moves less).

    ``fallback_distance``: the distances to use when ``solve`` gets none and the problem has no
    ``(move-distance a b)`` values (the classical domain: the garden's ``Garden.distance``); without
    one such a plan is kept as the planner made it ("not optimised"). An optimiser that fails
    leaves the planner's plan, and the result's message says why.
    """

    def __init__(self, planner: Planner, optimizer: Optional[RouteOptimizer] = None,
                 fallback_distance: Optional[Distance] = None):
        self.planner = planner
        self.optimizer = optimizer
        self.fallback_distance = fallback_distance
        self.name = planner.name + ROUTE_SUFFIX
        self.anytime, self.needs_costs, self.accepts_costs = planner.anytime, planner.needs_costs, planner.accepts_costs

    def check_installed(self) -> None:
        self.planner.check_installed()

    def solve(self, domain: PathLike, problem: PathLike, time_limit: float, *,
              validate: bool = True, distance: Optional[Distance] = None):
        return self.solve_with_report(domain, problem, time_limit, validate=validate, distance=distance)[0]

    def solve_with_report(self, domain: PathLike, problem: PathLike, time_limit: float, *,
                          validate: bool = True, distance: Optional[Distance] = None):
        """``(result, report)``; ``report`` is None when the planner found no plan or the optimiser failed."""
        reader = ThreadPoolExecutor(max_workers=1)
        try:
            # The optimiser needs the problem as a model: read it (0.2 s at 50 positions, 0.7 s at 100)
            # while the planner runs in its own process, not after it.
            models = reader.submit(_read_models, domain, problem)
            result = self.planner.solve(domain, problem, time_limit, validate=validate, distance=distance)
            if result.best is None:
                return result, None
            try:
                domain_model, problem_model = models.result()
                return optimise_result(result, domain, problem, distance or self._fallback(problem_model),
                                       self.optimizer, validate=validate, domain=domain_model,
                                       problem=problem_model)
            except FarmbotRosplanError as err:  # the planner's plan stands; the message says why
                return replace(result, message=_join(result.message, f"route not optimised: {err}")), None
        finally:
            reader.shutdown(wait=False)   # no plan: the read is not waited for

    def _fallback(self, problem) -> Optional[Distance]:
        from farmbot_rosplan.planners.distances import MOVE_DISTANCE
        if self.fallback_distance is None or any(term.name == MOVE_DISTANCE for term, _ in problem.functions):
            return None       # the problem's own distances
        return self.fallback_distance

    def __repr__(self) -> str:
        return f"<RoutePlanner {self.planner!r}>"


def routed_planner(name: str, optimizer: Optional[RouteOptimizer] = None,
                   fallback_distance: Optional[Distance] = None, route: bool = False) -> Planner:
    """The planner ``name`` (``NAME`` or ``NAME+route``), decorated with the optimiser when the name
    has the suffix or ``route`` is true; PlannerError for an unknown name."""
    base, suffixed = split_route_suffix(name)
    planner = make_planner(base)
    return RoutePlanner(planner, optimizer, fallback_distance) if (suffixed or route) else planner


def _read_models(domain_path: PathLike, problem_path: PathLike):
    from farmbot_rosplan.pddl.reader import load_domain, load_problem
    domain = load_domain(domain_path)
    return domain, load_problem(problem_path, domain)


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
