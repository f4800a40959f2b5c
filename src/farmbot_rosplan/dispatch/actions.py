"""Dispatch actions and feedback values, and parsing a plan into them.

A ``DispatchAction`` is ROSPlan's ActionDispatch without ROS: ``action_id``
0, 1, 2 … in plan order, parameter keys the operator's parameter names
without ``?``.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Tuple

from farmbot_rosplan.errors import InputError, PddlError
from farmbot_rosplan.pddl.plan import Plan


class PlanDomainError(InputError):
    """A well-formed plan that does not fit the domain (unknown operator, wrong arity, a parameter
    without a value). Planner output that is not a plan at all is ``planners.PlanParseError``."""


class FeedbackStatus(enum.IntEnum):
    """ActionFeedback.status (ROSPlan's integer constants)."""
    ACTION_PRECONDITION_FALSE = 0
    ACTION_ENABLED = 1
    ACTION_SUCCEEDED_TO_GOAL_STATE = 2
    ACTION_DISPATCHED_TO_START_STATE = 3
    ACTION_SUCCEEDED_TO_START_STATE = 4
    ACTION_FAILED = 10

    # ROSPlan gives the value 1 two names
    ACTION_DISPATCHED_TO_GOAL_STATE = 1


@dataclass(frozen=True)
class DispatchAction:
    action_id: int
    plan_id: int
    name: str
    parameters: Tuple[Tuple[str, str], ...]
    duration: float = 0.0
    dispatch_time: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "name", self.name.lower())
        object.__setattr__(self, "parameters", tuple((k.lower(), v.lower()) for k, v in self.parameters))

    @property
    def args(self) -> Tuple[str, ...]:
        return tuple(v for _, v in self.parameters)

    def arg(self, key: str) -> str:
        for k, v in self.parameters:
            if k == key.lower().lstrip("?"):
                return v
        raise KeyError(f"action {self} has no parameter {key!r}")

    def with_plan_id(self, plan_id: int) -> "DispatchAction":
        return DispatchAction(self.action_id, plan_id, self.name, self.parameters, self.duration, self.dispatch_time)

    def __str__(self) -> str:
        return f"[{self.action_id}] ({' '.join([self.name, *self.args])})"


#: keys of a feedback's ``information``, written by the action interfaces and the dispatcher,
#: read by the APP controller, the benchmarks and the tests: one home for each
INFO_REASON = "reason"                   # a failed action (or a false precondition): why
INFO_DEVICE_SECONDS = "device_seconds"   # the action's duration on the device's clock
INFO_WALL_SECONDS = "wall_seconds"
INFO_WEEDS_FOUND = "weeds_found"         # detect_weed: weeds not seen before
INFO_WEEDS_REMOVED = "weeds_removed"     # remove_weed: weeds pulled
INFO_MOVE_MM = "move_mm"                 # move: the length of the move in the bed's plane, mm (from the garden)
INFO_PLANNED_ML = "planned_ml"           # water_plant: the millilitres the plan asked for (numeric domain)
#: the simulated garden's measures since the previous action, from the device's status (issue 21):
#: plant-seconds below threshold, millilitres dispensed and of them run off; absent for a real FarmBot
INFO_STRESS_PLANT_S, INFO_WATER_ML, INFO_RUNOFF_ML = "stress_plant_s", "water_ml", "runoff_ml"
INFO_MEASURES = (INFO_STRESS_PLANT_S, INFO_WATER_ML, INFO_RUNOFF_ML)


@dataclass(frozen=True)
class ActionFeedback:
    action_id: int
    plan_id: int
    status: FeedbackStatus
    information: Tuple[Tuple[str, str], ...] = ()

    @property
    def reason(self) -> str:
        for key, value in self.information:
            if key in (INFO_REASON, "message", "error"):
                return value
        return ""


def parse_plan(plan: Plan, domain, plan_id: int = 0) -> Tuple[DispatchAction, ...]:
    """The plan's actions as DispatchActions, checked against the domain.

    ``domain`` is anything with ``operator(name) -> Operator`` (a Domain, a
    KnowledgeBase, or the ROS knowledge-base client); an unknown operator or a
    wrong number of arguments raises PlanDomainError naming the action.
    """
    out = []
    for index, action in enumerate(plan.actions):
        label = f"({' '.join([action.name, *action.args])})"
        try:
            op = domain.operator(action.name)
        except (KeyError, InputError) as err:
            raise PlanDomainError(f"plan action {index} {label}: unknown operator {action.name!r}"
                                 f" ({getattr(err, 'reason', err)})") from None
        if len(op.parameters) != len(action.args):
            raise PlanDomainError(f"plan action {index} {label}: operator {op.name} takes "
                                 f"{len(op.parameters)} argument(s), got {len(action.args)}")
        keys = tuple(p.name.lstrip("?").lower() for p in op.parameters)
        out.append(DispatchAction(index, plan_id, action.name, tuple(zip(keys, action.args)),
                                  duration=float(action.duration), dispatch_time=float(action.start_time)))
    return tuple(out)


def ground(action: DispatchAction, operator):
    """The operator grounded with the action's objects, taken by parameter name
    (ROSPlan's keys), or by position where the keys are absent."""
    try:
        return operator.ground_named(action.parameters)
    except PddlError as err:
        raise PlanDomainError(f"action {action}: {err.reason}") from None


def plan_text(actions, with_times: bool = True) -> str:
    """ROSPlan's planner-output lines ``t: (name args)  [d]``."""
    actions = list(actions)
    # a sequential plan has no times: number the steps, as ROSPlan's FF interface does
    sequential = all(a.start_time == 0 for a in actions)
    lines = []
    for index, a in enumerate(actions):
        body = f"({' '.join([a.name, *a.args])})"
        if with_times:
            start = float(index) if sequential else a.start_time
            lines.append(f"{start:.3f}: {body}  [{a.duration or 1.0:.3f}]")
        else:
            lines.append(body)
    return "\n".join(lines) + ("\n" if lines else "")
