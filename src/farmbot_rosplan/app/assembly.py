"""What the APP controller node computes between ROS and the controller, without ROS: a planning
outcome as the controller's ``PlanOutcome`` (the plan's own cost), and the run report's last touches
(the stop reason after a signal, every record from the store).

The node (ros/app_controller.py) only wires these to its services and topics.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Iterable, Optional, Sequence, Tuple

from farmbot_rosplan.errors import clip
from farmbot_rosplan.kb.items import KnowledgeItem
from farmbot_rosplan.planners import PlanStatus, split_route_suffix
from farmbot_rosplan.planning.interface import PlanningOutcome

from .controller import SHUTDOWN_STOP, STOP_REQUESTED, PlanOutcome, RunReport, TransitionRecord

#: the metric's fluent: VAL's value of a plan counts from its value in the KB when the problem is made
TOTAL_COST = "total-cost"


def total_cost(functions: Sequence[KnowledgeItem]) -> float:
    """The KB's ``(total-cost)`` among ``functions`` (``kb.functions("total-cost")``); 0 without one."""
    for item in functions:
        if item.name == TOTAL_COST and not item.values:
            return item.function_value
    return 0.0


def unknown_planners(names: Sequence[Optional[str]], known: Sequence[str]) -> Optional[str]:
    """The reason to refuse the run when a planner name (NAME or NAME+route) is not one the planner
    interface knows (``known``: its adapters and named commands), else None."""
    bad = [n for n in names if n and split_route_suffix(n)[0] not in known and n.strip() not in known]
    if not bad:
        return None
    return (f"unknown planner {', '.join(repr(clip(n, 60)) for n in bad)}; the known planners are "
            f"{', '.join(known)} (each optionally with +route)")


def plan_outcome(outcome: PlanningOutcome, planner: str, wall_time: float, base_cost: float = 0.0) -> PlanOutcome:
    """The controller's view of one planning call: ``planner`` as asked, ``wall_time`` the call's
    seconds, the cost the plan's own (VAL's value counts from the KB's total-cost, ``base_cost``,
    which grows plan after plan)."""
    if not outcome.plan_found:
        io_error = outcome.status == PlanStatus.IO_ERROR.value
        return PlanOutcome(False, planner, wall_time, reason=(outcome.message if io_error else outcome.failure())
                           or "no plan", time_limit=outcome.time_limit, io_error=io_error)
    cost = None if outcome.cost is None else outcome.cost - base_cost
    return PlanOutcome(True, planner, wall_time, length=outcome.length, cost=cost,
                       best_plan_time=outcome.best_plan_time, move_saved=outcome.move_saved,
                       time_limit=outcome.time_limit)


def after_signal(report: RunReport, signal_name: Optional[str], shut_down: bool) -> RunReport:
    """A run that stopped because the node was signalled or shut down says so, not "stop requested"."""
    if (signal_name or shut_down) and report.stop_reason == STOP_REQUESTED:
        return replace(report, stop_reason=f"{SHUTDOWN_STOP} ({signal_name or 'SIGINT'}) before the run ended")
    return report


def with_records(report: RunReport, records: Iterable[TransitionRecord]) -> Tuple[RunReport, str]:
    """The report listing ``records`` (every finished transition of the run, from the store) instead of
    the ones kept in memory, and "" ; or the report unchanged and why, when the store's count differs."""
    records = tuple(records)
    count = report.totals.count if report.totals is not None else len(report.transitions)
    if len(records) != count:
        return report, (f"the store has {len(records)} transition records, the run {count}; "
                        f"the report lists the ones kept in memory")
    return replace(report, transitions=records), ""
