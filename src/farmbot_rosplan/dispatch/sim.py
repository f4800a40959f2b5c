"""A simulated action interface for tests and benchmarks: every action
succeeds at once, or after ``duration`` seconds, except those named in
``fail_on`` or picked with ``failure_probability`` (seeded, so repeatable)."""
from __future__ import annotations

import random
import time
from typing import Callable, Iterable, Optional

from farmbot_rosplan.dispatch.action_interface import ActionInterface, ActionOutcome
from farmbot_rosplan.errors import InputError


class SimulatedActionInterface(ActionInterface):
    """``fail_on`` entries: an operator name ("water_plant"), a ground action
    ("water_plant position2 plant2") or an action id ("#3")."""

    def __init__(self, action_names: Iterable[str], duration: float = 0.0, failure_probability: float = 0.0,
                 fail_on: Iterable[str] = (), seed: Optional[int] = 0,
                 sleep: Callable[[float], None] = time.sleep):
        if not 0.0 <= failure_probability <= 1.0:
            raise InputError(f"failure_probability must be in [0, 1], got {failure_probability}")
        if duration < 0:
            raise InputError(f"duration must not be negative, got {duration}")
        self.action_names = frozenset(n.lower() for n in action_names)
        self.duration = float(duration)
        self.failure_probability = float(failure_probability)
        self.fail_on = frozenset(" ".join(f.lower().split()) for f in fail_on)
        self._random = random.Random(seed)
        self._sleep = sleep
        self.executed = []

    def execute(self, action, kb) -> ActionOutcome:
        self.executed.append(action)
        if self.duration:
            self._sleep(self.duration)
        ground = " ".join([action.name, *action.args])
        for entry in (action.name, ground, f"#{action.action_id}"):
            if entry in self.fail_on:
                return ActionOutcome(False, f"simulated failure of ({ground}) (fail_on {entry!r})")
        if self.failure_probability and self._random.random() < self.failure_probability:
            return ActionOutcome(False, f"simulated random failure of ({ground}) "
                                        f"(failure_probability {self.failure_probability:g})")
        return ActionOutcome(True)
