"""The route optimiser: a valid plan in, the same work on a shorter route out (or the plan as it was).

``RouteOptimizer(solver).optimise(domain, problem, plan, distance, validate)``:

1. cuts the plan into visits (``visits.cut_plan``) and drops the moves that
   stop nowhere (a visit without actions, unless the goal fixes where the
   FarmBot ends);
2. groups the visits into blocks of pairwise commuting visits
   (``visits.blocks``) and orders each block by a path from where the
   FarmBot is to, when the next block is a single stop, that stop
   (``tsp.solve_path``); stops at the same position in one block merge;
3. rebuilds the moves, replays the new plan from the problem's initial state
   (``visits.replay``) and, when ``validate`` is given (VAL), checks it;
4. keeps the new plan only when it replays, VAL accepts it and its move
   cost is lower; the ``RouteReport`` says what happened either way.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence, Tuple

from farmbot_rosplan.errors import FarmbotRosplanError
from farmbot_rosplan.pddl.model import Domain, Problem
from farmbot_rosplan.pddl.plan import Plan, PlanAction, move_cost
from farmbot_rosplan.routes import tsp
from farmbot_rosplan.routes.visits import Grounder, Visit, blocks, cut_plan, goal_fixes_position, rebuild, replay

log = logging.getLogger(__name__)

Distance = Callable[[str, str], float]


@dataclass(frozen=True)
class RouteReport:
    """What the optimiser did to one plan.

    ``plan`` is the plan to use: the new one when ``changed``, else the
    original. Costs are move costs (the sum of the moves' distances).
    ``validation`` is VAL's verdict on the new plan (None: VAL not asked, or
    no new plan). ``message`` says what was done, or why the plan was kept.
    """

    plan: Plan
    changed: bool
    cost_before: float
    cost_after: float
    seconds: float
    solver: str
    visits: int
    blocks: int
    message: str
    validation: Optional[object] = None

    @property
    def saved(self) -> float:
        return self.cost_before - self.cost_after

    def summary(self) -> str:
        what = "optimised" if self.changed else "kept"
        return (f"route {what}: move cost {self.cost_before:g} -> {self.cost_after:g} "
                f"({self.saved:g} saved), {self.visits} visits in {self.blocks} blocks, {self.solver}, "
                f"{self.seconds * 1000:.0f} ms; {self.message}")


#: Up to this many nodes a block's matrix is asked pair by pair (a sowing plan has 2,000 blocks of one or two).
SMALL_BLOCK = 16


class GardenDistance:
    """A garden's ``distance``, the garden loaded at the first distance asked (``load()`` gives it);
    whole blocks through ``Garden.distance_matrix``."""

    def __init__(self, load: Callable[[], object]):
        self._load = load

    def __call__(self, a: str, b: str) -> float:
        return self._load().distance(a, b)

    def distance_matrix(self, nodes: Sequence[str]):
        return self._load().distance_matrix(nodes)


def distance_matrix(distance: Distance, nodes: Sequence[str]):
    """``[[distance(a, b) for b in nodes] for a in nodes]`` (0 on the diagonal). A distance that can
    give them all at once (``GardenDistance``, a bound ``Garden.distance``) is asked so
    (``Garden.distance_matrix``): a 1,000-visit block has a million pairs, 9 s one call at a time."""
    if len(nodes) <= SMALL_BLOCK:   # a few pairs: numpy's set-up costs more than the calls
        return [[0.0 if a == b else float(distance(a, b)) for b in nodes] for a in nodes]
    whole = getattr(distance, "distance_matrix", None)
    owner = getattr(distance, "__self__", None)
    if whole is None and getattr(distance, "__name__", "") == "distance":
        whole = getattr(owner, "distance_matrix", None)
    if whole is not None:
        return whole(nodes)
    return [[0.0 if a == b else float(distance(a, b)) for b in nodes] for a in nodes]


class RouteOptimizer:
    """``solver``: one of ``tsp.SOLVERS``; ``time_limit``: seconds per block for the solvers that take one
    (fast-tsp stops earlier when its search has converged; docs/routes.md has the measurements)."""

    def __init__(self, solver: str = tsp.DEFAULT_SOLVER, time_limit: float = 0.1):
        if solver not in tsp.SOLVERS:
            raise tsp.RouteError(f"unknown route solver {solver!r}; expected one of {', '.join(tsp.SOLVERS)}")
        self.solver = solver
        self.time_limit = time_limit

    def optimise(self, domain: Domain, problem: Problem, plan: Plan, distance: Distance,
                 validate: Optional[Callable[[Plan], object]] = None) -> RouteReport:
        """``validate(plan) -> Validation`` (``planners.val.validate`` bound to the files) or None."""
        started = time.perf_counter()
        before = move_cost(plan, distance)
        used: set = set()  # the solvers that ordered a block (the fallback's name shows when it was needed)

        def report(new: Optional[Plan], message: str, n_visits: int = 0, n_blocks: int = 0,
                   validation=None) -> RouteReport:
            changed = new is not None
            after = move_cost(new, distance) if changed else before
            solver = "+".join(sorted(used)) if used else self.solver
            result = RouteReport(new if changed else plan, changed, before, after, time.perf_counter() - started,
                                 solver, n_visits, n_blocks, message, validation)
            log.info("%s", result.summary())
            return result

        try:
            grounder = Grounder(domain)
            cut = cut_plan(domain, problem, plan, grounder)
            candidate, n_blocks = self._reorder(cut, problem, distance, used)
        except FarmbotRosplanError as err:
            return report(None, f"not optimised: {err}")
        n_visits = len(cut.visits)
        if candidate.actions == plan.actions:
            return report(None, "no shorter order found", n_visits, n_blocks)
        after = move_cost(candidate, distance)
        if not after < before:
            return report(None, f"the reordered plan is not cheaper ({after:g})", n_visits, n_blocks)
        reason = replay(domain, problem, candidate, grounder)
        if reason:
            return report(None, f"the reordered plan does not replay ({reason}): kept the original",
                          n_visits, n_blocks)
        validation = None
        if validate is not None:
            try:
                validation = validate(candidate)
            except FarmbotRosplanError as err:  # VAL missing or stuck: no verdict, no change
                return report(None, f"VAL could not check the reordered plan ({err}): kept the original",
                              n_visits, n_blocks)
            if not validation.valid:
                return report(None, f"VAL rejected the reordered plan ({validation.message}): kept the original",
                              n_visits, n_blocks, validation)
        checked = "replayed and VAL-valid" if validate is not None else "replayed (VAL not asked)"
        return report(candidate, checked, n_visits, n_blocks, validation)

    def _reorder(self, cut, problem: Problem, distance: Distance, used: set) -> Tuple[Plan, int]:
        keep_last = goal_fixes_position(problem)
        visits = [v for k, v in enumerate(cut.visits)
                  if not v.empty or (keep_last and k == len(cut.visits) - 1)]
        runs = blocks(visits, keep_last=keep_last)
        order: List[Tuple[str, Sequence[PlanAction]]] = []
        here = cut.start
        for k, run in enumerate(runs):
            following = runs[k + 1] if k + 1 < len(runs) else ()
            next_stops = {v.position for v in following}
            end = next(iter(next_stops)) if len(next_stops) == 1 else None
            stops = self._order_run(run, here, end, distance, used)
            order.extend(stops)
            if stops:
                here = stops[-1][0]
        return rebuild(cut.start, cut.prefix, order), len(runs)

    def _order_run(self, run: Sequence[Visit], here: str, end: Optional[str], distance: Distance,
                   used: set) -> List[Tuple[str, Tuple[PlanAction, ...]]]:
        """The run's stops (one per position, actions in plan order) in the solver's order, or in
        the plan's order when that is no longer (so a block never gets worse)."""
        stops: Dict[str, List[PlanAction]] = {}
        for visit in run:
            stops.setdefault(visit.position, []).extend(visit.actions)
        first = [(here, tuple(stops.pop(here)))] if here in stops else []  # done where it stands
        names = list(stops)
        if not names:
            return first
        # nodes: 0 = here, 1..k = the stops, k+1 = the next block's stop when it is not one of them
        nodes = [here] + names
        end_index = None
        if end is not None:
            if end in names:
                end_index = 1 + names.index(end)
            elif end != here:
                nodes.append(end)
                end_index = len(nodes) - 1
        matrix = distance_matrix(distance, nodes)
        try:
            solution = tsp.solve_path(matrix, end_index, self.solver, self.time_limit)
        except tsp.RouteError:
            if self.solver != tsp.DEFAULT_SOLVER:
                raise
            # fast-tsp takes symmetric matrices with small weights only
            solution = tsp.solve_path(matrix, end_index, tsp.FALLBACK_SOLVER, self.time_limit)
        used.add(solution.solver)
        plan_order = list(range(len(nodes)))
        if end_index is not None and end_index != plan_order[-1]:
            plan_order.remove(end_index)
            plan_order.append(end_index)
        chosen = solution.order if solution.cost < tsp.path_cost(matrix, plan_order) else tuple(plan_order)
        return first + [(nodes[i], tuple(stops[nodes[i]])) for i in chosen[1:] if nodes[i] in stops]
