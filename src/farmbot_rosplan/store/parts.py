"""What each owner keeps in the store, and how it comes back: the KB's state, the program's
progress (ProgressPort for the APP controller). Anything malformed is a StoreError with the
store's path and the part, never a half-restored owner."""
from __future__ import annotations

import logging
from collections import deque
from typing import Iterator, Optional

from farmbot_rosplan.app.controller import Progress, TransitionRecord
from farmbot_rosplan.app.totals import RunTotals
from farmbot_rosplan.dispatch.action_interface import ActionInterface
from farmbot_rosplan.errors import FarmbotRosplanError

from .codec import problem_from_json, record_from_json, record_to_json
from .db import FarmStore, StoreError

log = logging.getLogger(__name__)


FUNCTIONS = "kb/functions/"
FACTS = "kb/facts/"
OBJECTS = "kb/objects"
GOALS = "kb/goals"


class KbSaver:
    """Saves the KB's state after every update, one transaction per save. Part ``kb`` (the
    domain's name and the metric) is written every time; the objects, the goals, each
    predicate's facts and each function's values are parts of their own, written only when
    they changed: a move rewrites the gantry's position and total-cost, not the 4,000 facts
    and 3,000 objects of a 1,000-plant garden (issue 20: the whole state as JSON took 40 ms a
    save there, and the KB node saves after every action's effects), nor the move distances."""

    def __init__(self, store: FarmStore):
        self.store = store
        self._saved: dict = {}

    def save(self, kb) -> None:
        metric = kb.metric_term()
        tables = {OBJECTS: kb.instance_table(), GOALS: kb.goal_table(),
                  **{FACTS + p: t for p, t in kb.fact_tables().items()},
                  **{FUNCTIONS + f: t for f, t in kb.function_tables().items()}}
        parts = {name: _part(name, t) for name, t in tables.items() if self._saved.get(name) != t}
        parts.update({name: _part(name, {}) for name in self._saved if name not in tables})
        parts["kb"] = {"name": "stored", "domain": kb.domain_name,
                       "metric": [metric[0], metric[1].name, list(metric[1].args)] if metric else None}
        self.store.put_many(parts)
        self._saved = tables


def _part(name: str, table: dict) -> dict:
    if name == OBJECTS:
        return {"objects": [[n, t] for n, t in table.items()]}
    if name == GOALS:
        return {"goal": [[p, list(args), neg] for (p, args), neg in table.items()]}
    if name.startswith(FACTS):
        return {"init": [list(args) for args, neg in table.items() if not neg]}
    return {"values": [[list(args), v] for args, v in table.items()]}


def save_kb(store: FarmStore, kb) -> None:
    """The KB's objects, facts, functions, goals and metric (a kb.KnowledgeBase), all parts."""
    KbSaver(store).save(kb)


def restore_kb(store: FarmStore, kb) -> bool:
    """Replaces the KB's state by the stored one; False when none is stored."""
    data = store.get("kb")
    if data is None:
        return False
    try:
        data = dict(data, functions=[[name[len(FUNCTIONS):], args, value]
                                     for name, part in sorted(store.parts_under(FUNCTIONS).items())
                                     for args, value in part["values"]])
        if "objects" not in data:     # saved in parts (KbSaver); a store written before kept them in "kb"
            data["objects"] = (store.get(OBJECTS) or {"objects": []})["objects"]
            data["goal"] = (store.get(GOALS) or {"goal": []})["goal"]
            data["init"] = [[name[len(FACTS):], *args] for name, part in sorted(store.parts_under(FACTS).items())
                            for args in part["init"]]
        problem = problem_from_json(data)
    except (KeyError, TypeError, ValueError, IndexError, FarmbotRosplanError) as err:
        raise StoreError(f"part 'kb' is malformed: {err!r}", str(store.path)) from None
    try:
        kb.restore(problem)
    except FarmbotRosplanError as err:
        raise StoreError(f"the stored KB does not fit the domain: {err}", str(store.path)) from None
    return True


def _progress_json(p: Progress) -> dict:
    out = {"state": p.state, "history": [list(h) for h in p.history], "pending": p.pending, "phase": p.phase,
           "wall": p.wall}
    if p.calendar is not None:      # the calendar's state and the pending run's times (docs/calendar.md)
        out["calendar"] = p.calendar
    return out


class StoreProgress:
    """ProgressPort over a FarmStore: the program part at each step, a record per transition.

    ``wall`` accumulates this part's wall seconds so that a resume after a kill still
    reports the whole run's time (up to the last finished transition)."""

    def __init__(self, store: FarmStore, clock=None):
        import time
        self.store = store
        self._clock = clock or time.monotonic
        self._t0 = self._clock()

    def _with_wall(self, p: Progress) -> dict:
        out = _progress_json(p)
        out["wall"] = p.wall + (self._clock() - self._t0)
        return out

    def started(self, progress: Progress) -> None:
        self.store.put("program", self._with_wall(progress))

    def finished(self, record: TransitionRecord, progress: Progress) -> None:
        self.store.finish_transition(record.index, record_to_json(record), self._with_wall(progress))


def load_progress(store: FarmStore, keep: Optional[int] = None) -> Optional[Progress]:
    """The stored progress, with the sums over every finished record and the records themselves
    (only the last ``keep`` of them, if given: a long run's resume stays small); None when
    nothing is stored yet."""
    data = store.get("program")
    if data is None:
        return None
    totals, kept = RunTotals(), deque(maxlen=keep)
    for record in stored_records(store):
        totals = totals.plus(record)
        kept.append(record)
    try:
        return Progress(str(data["state"]), tuple((str(n), int(c)) for n, c in data["history"]),
                        data.get("pending") or None, str(data.get("phase", "")), tuple(kept),
                        float(data.get("wall", 0.0)), totals, calendar=_calendar_json(data.get("calendar")))
    except (KeyError, TypeError, ValueError) as err:
        raise StoreError(f"part 'program' is malformed: {err!r}", str(store.path)) from None


def _calendar_json(data) -> Optional[dict]:
    if data is None:
        return None
    if not isinstance(data, dict) or not isinstance(data.get("state"), dict):
        raise TypeError(f"the calendar is not an object with a state: {data!r:.200}")
    return data


def stored_records(store: FarmStore) -> Iterator[TransitionRecord]:
    """Every finished transition's record, in order, read as it goes (for a run's final report)."""
    for r in store.iter_transitions():
        try:
            yield record_from_json(r)
        except (KeyError, TypeError, ValueError) as err:
            raise StoreError(f"a transition record is malformed: {err!r}", str(store.path)) from None


class StoredActionInterface(ActionInterface):
    """An action interface whose kept world (``kept_state()``: weeds, last status) is saved
    after every action, before its feedback goes out (``handle`` runs ``execute`` first),
    so a kill after the feedback never loses what the action saw."""

    def __init__(self, inner, save):
        self.inner = inner
        self.action_names = inner.action_names
        self._save = save

    def serves(self, action) -> bool:
        return self.inner.serves(action)

    def execute(self, action, kb):
        try:
            return self.inner.execute(action, kb)
        finally:
            try:
                self._save(self.inner.kept_state())
            except Exception as err:  # the action's outcome stands; the store is behind
                log.error("cannot save the action interface's state: %s", err)
