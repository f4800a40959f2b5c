"""Planners: one small class per planner behind one adapter; VAL; plan parsers.

>>> result = make_planner("lama").solve(domain, problem, time_limit=10)
>>> result.status, result.best.cost, result.plan.to_text()
"""
from __future__ import annotations

from typing import Tuple

from farmbot_rosplan.errors import PlannerError
from farmbot_rosplan.planners.base import Distance, ExternalPlanner, Planner, problem_has_metric
from farmbot_rosplan.planners.command import CommandPlanner
from farmbot_rosplan.planners.enhsp import EnhspPlanner
from farmbot_rosplan.planners.fast_downward import LamaFd26Planner, LamaFirstPlanner, LamaPlanner
from farmbot_rosplan.planners.ff import FFPlanner
from farmbot_rosplan.planners.kairos import KairosPlanner
from farmbot_rosplan.planners.lapkt import BfwsPlanner, DualBfwsPlanner
from farmbot_rosplan.planners.parsers import PlanParseError, parse_plan_file, split_plans
from farmbot_rosplan.planners.results import FoundPlan, PlanResult, PlanStatus, Validation
from farmbot_rosplan.planners.val import validate

#: Each name with its class; a tuple, so nothing can register at run time.
_PLANNERS: Tuple[Tuple[str, type], ...] = (
    ("lama", LamaPlanner),
    ("lama-first", LamaFirstPlanner),
    ("ff", FFPlanner),
    ("bfws", BfwsPlanner),
    ("dual-bfws", DualBfwsPlanner),
    ("lama-fd26", LamaFd26Planner),
    ("enhsp", EnhspPlanner),  # numeric (pddl/domain-numeric.pddl)
    ("kairos", KairosPlanner),  # numeric and PDDL+ (pddl/domain-processes.pddl)
)
PLANNER_NAMES: Tuple[str, ...] = tuple(name for name, _ in _PLANNERS)

#: The suffix that names a planner with the route optimiser after it: "lama-first+route"
#: (routes.planning.RoutePlanner; parsed here only, by split_route_suffix).
ROUTE_SUFFIX = "+route"


def split_route_suffix(name: str) -> Tuple[str, bool]:
    """``"ff+route"`` -> ``("ff", True)``; ``"ff"`` -> ``("ff", False)`` (folded to lower case)."""
    name = name.strip().lower()
    if name.endswith(ROUTE_SUFFIX):
        return name[: -len(ROUTE_SUFFIX)], True
    return name, False


def make_planner(name: str) -> Planner:
    """The planner called ``name`` (one of PLANNER_NAMES); PlannerError for any other name."""
    for known, cls in _PLANNERS:
        if known == name.strip().lower():
            return cls()
    raise PlannerError(f"unknown planner {name!r}; expected one of {', '.join(PLANNER_NAMES)}")


def command_planner(command: str) -> Planner:
    """A planner from ROSPlan's ``planner_command`` (placeholders DOMAIN and PROBLEM; no shell)."""
    return CommandPlanner(command)


__all__ = [
    "BfwsPlanner", "CommandPlanner", "Distance", "DualBfwsPlanner", "EnhspPlanner", "ExternalPlanner", "FFPlanner", "KairosPlanner", "FoundPlan",
    "LamaFd26Planner", "LamaFirstPlanner", "LamaPlanner", "PLANNER_NAMES", "PlanParseError", "PlanResult",
    "PlanStatus", "Planner", "ROUTE_SUFFIX", "Validation", "command_planner", "make_planner", "parse_plan_file",
    "problem_has_metric", "split_plans", "split_route_suffix", "validate",
]
