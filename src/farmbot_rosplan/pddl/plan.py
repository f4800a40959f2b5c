"""The plan model shared by every planner, the dispatcher and VAL."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable, Tuple

from farmbot_rosplan.errors import PddlError
from farmbot_rosplan.pddl.model import _name


@dataclass(frozen=True)
class PlanAction:
    """One step: ``(move home position1)``; times for temporal plans (0 here)."""

    name: str
    args: Tuple[str, ...] = ()
    start_time: float = 0.0
    duration: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "name", _name(str(self.name).lower(), "action name"))
        object.__setattr__(self, "args", tuple(_name(str(a).lower(), f"argument of {self.name}") for a in self.args))
        if self.start_time < 0 or self.duration < 0:
            raise PddlError(f"{self}: negative start time or duration")

    def __str__(self) -> str:
        return "(" + " ".join((self.name,) + self.args) + ")"


#: Seconds between two actions of a timed plan (``Plan.timed_text``), VAL's default tolerance.
TIMED_EPSILON = 0.001


@dataclass(frozen=True)
class Plan:
    actions: Tuple[PlanAction, ...] = ()

    def __post_init__(self):
        actions = tuple(self.actions)
        for a in actions:
            if not isinstance(a, PlanAction):
                raise PddlError(f"a plan holds PlanAction values, got {a!r}")
        object.__setattr__(self, "actions", actions)

    def __len__(self) -> int:
        return len(self.actions)

    def __iter__(self):
        return iter(self.actions)

    def to_text(self) -> str:
        """One ``(name a b)`` per line, as VAL reads a sequential plan."""
        return "".join(f"{a}\n" for a in self.actions)

    def timed_text(self, epsilon: float = TIMED_EPSILON) -> str:
        """``time: (name a b)`` per line, as VAL reads a PDDL+ plan: each action at its start time
        (the planner's; never before the one before it) plus ``epsilon`` times its index, so that
        no two actions share a time (VAL would take them as one happening) and the time between
        two of them is never shorter than the planner's. Only a domain's processes make the time
        between actions matter (its waits)."""
        lines, base = [], 0.0
        for i, a in enumerate(self.actions):
            base = max(base, a.start_time)
            lines.append(f"{base + i * epsilon:.6f}: {a}\n")
        return "".join(lines)

    @classmethod
    def from_steps(cls, steps: Iterable[Tuple[str, ...]]) -> "Plan":
        """``Plan.from_steps([("move", "home", "position1"), ...])``."""
        return cls(tuple(PlanAction(s[0], tuple(s[1:])) for s in steps))


def move_cost(plan: Plan, distance: Callable[[str, str], float]) -> float:
    """Sum of ``distance(x, y)`` over the plan's ``(move x y)`` actions."""
    total = 0.0
    for a in plan.actions:
        if a.name == "move":
            if len(a.args) != 2:
                raise PddlError(f"{a}: move takes two positions")
            total += distance(a.args[0], a.args[1])
    return total


def route_of(plan: Plan) -> Tuple[str, ...]:
    """The positions the gantry passes through, in order: the first move's
    origin, then every move's destination (empty for a plan without moves)."""
    moves = [a for a in plan.actions if a.name == "move" and len(a.args) == 2]
    return (moves[0].args[0],) + tuple(a.args[1] for a in moves) if moves else ()
