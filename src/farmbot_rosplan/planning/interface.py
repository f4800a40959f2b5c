"""The one planning contract (PlanSys2's PlannerInterface): a request, one outcome.

Whoever asks for a plan (the APP controller, ``tools/planning_time.py``, the
unit tests) goes through ``PlanningInterface.plan(PlanningRequest)`` and gets
one ``PlanningOutcome``: the plan, its actions for dispatch, the status (why
there is none), the planner that ran, under which time limit, its times and
cost, and the route optimiser's report. Two classes implement it:
``planning.InProcessPlanning`` (the core: the planner runs in this process's
child) and ``ros.planning_client.PlanningServiceClient`` (the same call over the
planner interface node's ``~plan`` service, srv/PlanningOutcomeService.srv).
``test/unit/test_planning_interface.py`` checks both against the Protocol.

The request's time limit is the limit the planner runs under (None: the
implementation's own, the node's ``~planner_time_limit``); the outcome says which
limit that was. A request that cannot be served (an unknown planner, a path
outside the node's data directory) gives an outcome with status "error" and the
reason; a planning service that cannot be reached raises ``PlanningUnreachable``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Protocol, Tuple, runtime_checkable

from farmbot_rosplan.dispatch.actions import DispatchAction, plan_text
from farmbot_rosplan.errors import FarmbotRosplanError, RequestError
from farmbot_rosplan.pddl.plan import Plan


class PlanningUnreachable(FarmbotRosplanError):
    """The planning service did not answer (its node is down or the connection dropped)."""


@dataclass(frozen=True)
class PlanningRequest:
    """One planning call. "" / None = the implementation's own setting (the node's ``~`` parameters)."""

    planner: str = ""                    # an adapter (planners.PLANNER_NAMES), a named command; NAME+route
    time_limit: Optional[float] = None   # seconds the planner may run
    route: Optional[bool] = None         # optimise the plan's route (NAME+route: on)
    domain_path: str = ""
    problem_path: str = ""

    def __post_init__(self):
        if self.time_limit is not None and not (isinstance(self.time_limit, (int, float))
                                                and math.isfinite(self.time_limit) and self.time_limit > 0):
            raise RequestError(f"time_limit must be a positive number of seconds, not {self.time_limit!r}",
                               "planning request time_limit")
        object.__setattr__(self, "planner", str(self.planner).strip())


@dataclass(frozen=True)
class RouteSummary:
    """What the route optimiser did to one plan (routes.RouteReport without the plan itself)."""

    changed: bool
    cost_before: Optional[float]       # the planner's plan's move cost (None: not measured)
    cost_after: Optional[float]        # the plan kept (= cost_before when not changed)
    seconds: float                     # the optimiser's time, replay and VAL included

    @classmethod
    def of(cls, report) -> "RouteSummary":
        """From a ``routes.RouteReport`` (its NaN costs: not measured)."""
        def measured(value: float) -> Optional[float]:
            return None if value is None or math.isnan(value) else float(value)
        return cls(bool(report.changed), measured(report.cost_before), measured(report.cost_after),
                   float(report.seconds))

    @property
    def saved(self) -> Optional[float]:
        if self.cost_before is None or self.cost_after is None:
            return None
        return self.cost_before - self.cost_after

    def summary(self) -> str:
        if self.saved is None:
            return f"route not optimised (move cost not measured), {self.seconds * 1000:.0f} ms"
        return (f"route {'optimised' if self.changed else 'kept'}: move cost {self.cost_before:g} -> "
                f"{self.cost_after:g} ({self.saved:g} saved), {self.seconds * 1000:.0f} ms")


@dataclass(frozen=True)
class PlanningOutcome:
    """One planning run: the plan (written to plan.pddl by the node), or why there is none.

    ``wall_time`` and ``best_plan_time`` name what ``PlanResult.wall_time`` and
    ``PlanResult.best_plan_time`` name (the planner's wall seconds, the optimiser's
    added; the seconds from the start to the plan returned). ``cost`` is the plan's
    (FoundPlan.cost: VAL's metric value, counted from the problem's initial total-cost).
    """

    plan_found: bool
    status: str                      # a PlanStatus value: solved, unsolvable, timeout, error, not-installed
    message: str
    planner: str = ""                # the planner that ran (its adapter's name)
    time_limit: Optional[float] = None   # the limit it ran under (None: it never ran)
    plan: Plan = Plan()
    actions: Tuple[DispatchAction, ...] = ()   # the plan, checked against the domain, as the dispatcher gets it
    exit_code: Optional[int] = None  # the planner process's (None: it never ran)
    wall_time: float = 0.0
    cost: Optional[float] = None
    best_plan_time: Optional[float] = None
    plans_found: int = 0
    route: Optional[RouteSummary] = None   # None: the route optimiser did not run
    route_before: Tuple[str, ...] = ()     # the planner's route (positions), when the optimiser changed it

    @property
    def plan_text(self) -> str:
        """ROSPlan's planner output lines (``t: (action args)  [d]``), "" without a plan."""
        return plan_text(self.plan.actions) if self.plan_found else ""

    @property
    def length(self) -> int:
        return len(self.plan)

    @property
    def move_saved(self) -> Optional[float]:
        """The move cost the route optimiser saved (0 when it kept the plan; None when it did not run)."""
        return None if self.route is None else self.route.saved

    def failure(self) -> str:
        """``status: message`` of an outcome without a plan ("" with one)."""
        return "" if self.plan_found else f"{self.status}: {self.message}"


@runtime_checkable
class PlanningInterface(Protocol):
    """What a user of the planner may call."""

    def plan(self, request: PlanningRequest) -> PlanningOutcome:
        """Plan the problem (the request's, else the implementation's own file) under the request's
        limit; an outcome with the reason when there is no plan; PlanningUnreachable when no answer."""
