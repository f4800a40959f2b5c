"""The APP controller's state as one JSON-able message, for watchers such as the live view.

``AppStateTracker`` follows a running ``AppController`` through the two hooks it
offers (a knowledge port whose ``set_goals`` starts each transition, and
``on_transition`` that ends it) and builds the message: the program as a graph,
the current program state, the history counts, the current transition and its
goals, and the figures so far (per-transition records and Table IV's sums).
No ROS here; the node publishes ``message()`` on a latched topic.
"""
from __future__ import annotations

import logging
import threading
import time
from collections import deque
from typing import Any, Callable, Deque, Dict, Optional, Sequence

from ..app.controller import RunReport, TransitionRecord
from ..app.model import Program, Proposition
from ..app.totals import RunTotals

LOG = logging.getLogger(__name__)

#: Per-transition records carried in a message and kept: a run of thousands stays a small
#: message in bounded memory (Table IV's sums, kept as running totals, cover every transition).
MAX_RECORDS = 100


def program_graph(program: Program) -> Dict[str, Any]:
    return {
        "states": list(program.states),
        "transitions": [{"name": t.name, "start": t.start, "end": t.end,
                         "guards": [str(p) for p in t.guards],
                         "maintenance": [str(p) for p in t.maintenance],
                         "achievement": [str(p) for p in t.achievement]} for t in program.transitions],
    }


def record_figures(r: TransitionRecord) -> Dict[str, Any]:
    return {"index": r.index, "name": r.name, "start": r.start, "end": r.end, "succeeded": r.succeeded,
            "planning_time": r.planning_time, "exec_device": r.exec_device, "exec_wall": r.exec_wall,
            "move_device": r.move_device, "other_wall": r.other_wall, "plan_length": r.plan_length,
            "replans": r.replans}


class KnowledgeWatch:
    """A KnowledgePort that tells ``on_goals`` when the controller sets a transition's goals
    (the controller does so once, as each transition begins)."""

    def __init__(self, inner, on_goals: Callable[[Sequence[Proposition]], None]):
        self._inner = inner
        self._on_goals = on_goals

    def false_of(self, props):
        return self._inner.false_of(props)

    def set_value(self, name: str, value: float) -> bool:
        set_value = getattr(self._inner, "set_value", None)
        return bool(set_value and set_value(name, value))

    def set_goals(self, props) -> None:
        self._inner.set_goals(props)
        try:
            self._on_goals(props)
        except Exception:  # watching must never stop the run
            LOG.exception("APP state: goals hook failed")


class AppStateTracker:
    """Builds the APP's state message; ``publish(dict)`` is called on every change."""

    def __init__(self, program: Program, publish: Callable[[Dict[str, Any]], None],
                 clock: Callable[[], float] = time.monotonic):
        self.program = program
        self._publish = publish
        self._clock = clock
        self._start = clock()
        self._lock = threading.Lock()
        self._graph = program_graph(program)
        self.controller = None
        self._seen_history: Dict[str, int] = {t.name: 0 for t in program.transitions}
        self._current: Optional[Dict[str, Any]] = None
        self._state = program.initial_state
        self._records: Deque[TransitionRecord] = deque(maxlen=MAX_RECORDS)
        self._totals = RunTotals()
        self._running = True
        self._stop_reason = ""
        self._total: Optional[float] = None   # the run's own total, once it has ended

    def attach(self, controller) -> None:
        """Follow ``controller``; call just before its ``run()`` (Table IV's total counts from here)."""
        self.controller = controller
        self._state = getattr(controller, "state", self._state)
        self._start = self._clock()
        self._emit()

    def on_goals(self, goals: Sequence[Proposition]) -> None:
        """A transition begins: the one whose history count has just gone up."""
        history = dict(getattr(self.controller, "history", {}) or {})
        with self._lock:
            started = [n for n, c in history.items() if c > self._seen_history.get(n, 0)]
            self._seen_history = history
            goal_set = set(goals)
            t = next((t for t in self.program.transitions if t.name in started), None) or next(
                (t for t in self.program.transitions if t.start == self._state and set(t.achievement) == goal_set),
                None)
            self._current = {"name": t.name if t else None, "start": t.start if t else self._state,
                             "end": t.end if t else None, "goals": [str(p) for p in goals]}
        self._emit()

    def on_transition(self, record: TransitionRecord) -> None:
        with self._lock:
            self._records.append(record)
            self._totals = self._totals.plus(record)
            if record.succeeded:
                self._state = record.end
        self._emit()

    def finished(self, report: RunReport) -> None:
        with self._lock:
            self._running = False
            self._state = report.final_state
            self._stop_reason = report.stop_reason
            self._total = report.total_wall
        self._emit()

    def message(self) -> Dict[str, Any]:
        with self._lock:
            history = dict(getattr(self.controller, "history", {}) or self._seen_history)
            total = self._total if self._total is not None else self._clock() - self._start
            return {
                "program": self._graph,
                "state": self._state,
                "history": history,
                "current": dict(self._current) if self._current else None,
                "running": self._running,
                "stop_reason": self._stop_reason,
                "transition_count": self._totals.count,
                "records": [record_figures(r) for r in self._records],
                "breakdown": self._totals.breakdown(total) if self._totals.count else None,
                # on a calendar (docs/calendar.md): the next due runs, the last ones, what it waits for
                "calendar": self._calendar(),
            }

    def _calendar(self) -> Optional[Dict[str, Any]]:
        view = getattr(self.controller, "calendar_view", None)
        return view() if callable(view) else None

    def on_wait(self) -> None:
        """The controller waits for the next due time (on a calendar): the view says so."""
        self._emit()

    def _emit(self) -> None:
        try:
            self._publish(self.message())
        except Exception:  # watching must never stop the run
            LOG.exception("APP state: publishing failed")
