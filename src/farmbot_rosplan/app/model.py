"""The Agent Planning Program as values (thesis section VII, Definition 2).

A program is a set of program states and transitions ``<v, guard, maintenance,
achievement, v'>``; the history counts ``h`` live in the controller, not here,
so a program value never changes while it runs.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

from ..errors import AppDefinitionError
from .schedule import Schedule


@dataclass(frozen=True)
class Proposition:
    """A ground atom as the thesis's JSON writes it.

    ``parameters`` keeps the (parameter name, object) pairs in the order of the
    predicate's parameters in the domain, so ``args`` is the positional form.
    """

    predicate: str
    parameters: Tuple[Tuple[str, str], ...] = ()

    def __post_init__(self):
        if not self.predicate:
            raise AppDefinitionError("a proposition needs a predicate name")

    @property
    def args(self) -> Tuple[str, ...]:
        return tuple(value for _, value in self.parameters)

    def __str__(self) -> str:
        return "(" + " ".join((self.predicate,) + self.args) + ")"

    def to_json(self) -> dict:
        return {"predicate": self.predicate, "parameters": dict(self.parameters)}


@dataclass(frozen=True)
class Transition:
    name: str
    start: str
    end: str
    guards: Tuple[Proposition, ...] = ()
    maintenance: Tuple[Proposition, ...] = ()
    achievement: Tuple[Proposition, ...] = ()
    # when it is due (app/calendar.py), like FarmBot's farm events, several of which may run one
    # sequence; none: whenever it is applicable, as in the thesis's APP
    schedules: Tuple[Schedule, ...] = ()

    @property
    def conditions(self) -> Tuple[Proposition, ...]:
        """Guard and maintenance goals: what must hold for the transition to be applicable."""
        return self.guards + self.maintenance

    def to_json(self) -> dict:
        out = {
            "name": self.name,
            "StartState": self.start,
            "EndState": self.end,
            "Guards": [p.to_json() for p in self.guards],
            "MaintenanceGoals": [p.to_json() for p in self.maintenance],
            "AchievementGoals": [p.to_json() for p in self.achievement],
        }
        if self.schedules:      # only then: a program without one keeps its store digest
            out["Schedule"] = (self.schedules[0].to_json() if len(self.schedules) == 1
                               else [s.to_json() for s in self.schedules])
        return out


@dataclass(frozen=True)
class Program:
    states: Tuple[str, ...]
    transitions: Tuple[Transition, ...]
    source: str = ""

    def __post_init__(self):
        if not self.states:
            raise AppDefinitionError("a program needs at least one state", self.source or None)

    @property
    def initial_state(self) -> str:
        """The first state listed is the initial one (thesis section VII-C1)."""
        return self.states[0]

    def transition(self, name: str) -> Transition:
        for t in self.transitions:
            if t.name == name:
                return t
        raise KeyError(name)

    def to_json(self) -> dict:
        return {"States": list(self.states), "Transitions": [t.to_json() for t in self.transitions]}
