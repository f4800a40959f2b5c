"""What a planner run returns: a status, the plans found and when, VAL's verdicts."""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Optional, Tuple

from farmbot_rosplan.pddl.plan import Plan


class PlanStatus(enum.Enum):
    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"  # the time limit passed before any plan was written
    ERROR = "error"  # the planner failed; PlanResult.message says why
    NOT_INSTALLED = "not-installed"
    IO_ERROR = "io-error"  # a file the planning needs could not be written (disk full, read-only): no planner's fault


@dataclass(frozen=True)
class Validation:
    """VAL's verdict on one plan; ``value`` is VAL's "Final value" (the metric)."""

    valid: bool
    value: Optional[float]
    message: str


@dataclass(frozen=True)
class FoundPlan:
    """One plan a planner wrote, ``time`` seconds after it started.

    ``cost`` is VAL's value when the problem has a metric (None if VAL
    rejected the plan), else -- or when the plan was not validated -- the
    move cost from the garden distances when a ``distance`` was given to
    ``solve`` (None otherwise); ``move_cost`` is always the move cost when a
    distance was given, so plans of both domains compare (thesis Fig. 13).
    """

    plan: Plan
    time: float
    validation: Optional[Validation]
    cost: Optional[float]
    move_cost: Optional[float] = None

    @property
    def length(self) -> int:
        return len(self.plan.actions)


@dataclass(frozen=True)
class PlanResult:
    """One planner process run. ``wall_time``: its wall seconds; ``best_plan_time``:
    seconds to the best plan. These names mean the same in planning.PlanningOutcome,
    the PlannerStatus message and app.controller.PlanOutcome."""

    planner: str
    status: PlanStatus
    plans: Tuple[FoundPlan, ...]  # in the order found
    exit_code: Optional[int]  # negative: killed by that signal
    wall_time: float
    message: str
    log: str = ""  # the end of the planner's output, for diagnosis

    def __post_init__(self):
        if self.status is PlanStatus.SOLVED and not self.plans:
            raise ValueError(f"{self.planner}: a solved result needs at least one plan")

    @property
    def best(self) -> Optional[FoundPlan]:
        """The cheapest valid plan (the latest among equals, as anytime planners improve).

        Plans VAL rejected never count; when no plan was validated at all,
        every plan is a candidate. Without costs, the shortest plan wins.
        """
        candidates = [(i, p) for i, p in enumerate(self.plans) if p.validation is not None and p.validation.valid]
        if not candidates and all(p.validation is None for p in self.plans):
            candidates = list(enumerate(self.plans))
        if not candidates:
            return None

        def key(item):
            i, p = item
            cost = p.cost if p.cost is not None else math.inf
            return (cost, p.length, -i)

        return min(candidates, key=key)[1]

    @property
    def best_plan_time(self) -> Optional[float]:
        """Seconds from the start to the best plan (``best.time``); None without one."""
        best = self.best
        return best.time if best else None

    @property
    def plan(self) -> Optional[Plan]:
        best = self.best
        return best.plan if best else None

    @property
    def first(self) -> Optional[FoundPlan]:
        return self.plans[0] if self.plans else None

    def best_within(self, seconds: float) -> Optional[FoundPlan]:
        """The best plan among those found within ``seconds`` of the start."""
        earlier = PlanResult(
            self.planner,
            self.status,
            tuple(p for p in self.plans if p.time <= seconds),
            self.exit_code,
            self.wall_time,
            self.message,
        ) if any(p.time <= seconds for p in self.plans) else None
        return earlier.best if earlier else None
