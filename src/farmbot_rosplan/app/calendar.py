"""The APP on a clock: which transition runs next, and when (docs/calendar.md).

``Calendar.next(now, state, history, false_of)`` is asked between runs, never during one, so
runs never overlap. It answers one ``Decision``: a ``Run`` to take now, or the time to wait for.
Its order:

1. runs asked by hand (``ask``), first in first out, each as soon as the program is in its start
   state (the running one finishes first; unscheduled follow-ups may bring the program there);
   one whose guards are false then is refused with the guard's reason, not kept;
2. otherwise the due runs (a scheduled transition with a due time not yet handled) and the
   transitions without a schedule (due whenever applicable, as in the thesis's APP), picked by
   the APP's own rule (``AppController.select``: start state, guards, smallest history count,
   definition order);
3. nothing applicable: wait for the next due time of a transition out of the program's state
   (only those can run while it waits there; None: none is ever due again, the run stops).

Missed runs, one policy: a scheduled transition whose due times passed while the controller was
stopped, crashed or busy is run **once**, for the latest of them (``Run.missed`` lists the earlier
ones, each logged with its due time); with a ``window`` a due time older than the window is
**dropped** instead (logged once, and in ``Decision.dropped``); with several schedules each due
time follows its own schedule's window, and the run is for the latest one not past it. A run
asked by hand stands for the due runs of its transition not yet taken. Due times before the calendar began
(``CalendarState.since``, kept across resumes) are not runs of this farm and are not missed.

What a resume needs is ``CalendarState``: per scheduled transition the due time of its last run
taken or dropped (so none is run twice), and the runs asked by hand not yet taken; it is a frozen
value with a JSON form for the store. ``next`` marks a run as taken when it returns it: the
controller saves ``state`` with the run's pending progress before realizing it, and a resume
realizes that pending transition again rather than asking for it twice.
"""
from __future__ import annotations

import heapq
import itertools
import logging
from dataclasses import dataclass
from datetime import datetime, timedelta
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from ..errors import InputError, clip
from .controller import AppController, ApplicabilityFailure
from .model import Program, Proposition, Transition
from .schedule import Schedule, format_duration, utc

log = logging.getLogger(__name__)

#: how a run came about (``Run.kind``, and the records' and the view's wording)
SCHEDULED, FOLLOW_UP, BY_HAND = "scheduled", "follow-up", "by hand"

#: at most this many missed due times of one transition are listed one by one (then counted)
MISSED_LISTED = 100

FalseOf = Callable[[Sequence[Proposition]], Sequence[Proposition]]


@dataclass(frozen=True)
class CalendarState:
    """What a resume restores: when the calendar began, the due time of each scheduled
    transition's last run taken or dropped, and the runs asked by hand (name, asked at)."""

    since: datetime
    last: Tuple[Tuple[str, datetime], ...] = ()
    queued: Tuple[Tuple[str, datetime], ...] = ()

    def __post_init__(self):
        for value in (self.since,) + tuple(t for _, t in self.last + self.queued):
            if not isinstance(value, datetime) or value.utcoffset() is None:
                raise InputError(f"calendar state: {value!r} is not a time with a timezone offset")

    def to_json(self) -> dict:
        return {"since": self.since.isoformat(),
                "last": {name: due.isoformat() for name, due in self.last},
                "queued": [[name, asked.isoformat()] for name, asked in self.queued]}

    @classmethod
    def from_json(cls, data) -> "CalendarState":
        try:
            return cls(datetime.fromisoformat(data["since"]),
                       tuple((str(n), datetime.fromisoformat(t)) for n, t in data.get("last", {}).items()),
                       tuple((str(n), datetime.fromisoformat(t)) for n, t in data.get("queued", [])))
        except (KeyError, TypeError, ValueError, AttributeError) as err:
            raise InputError(f"calendar state: unreadable ({type(err).__name__}: {clip(err, 120)})") from None


@dataclass(frozen=True)
class Run:
    """A transition to take now. ``due`` (UTC): the scheduled due time, or when it was asked by
    hand; None for a follow-up. ``missed``: earlier due times of it that this one run stands for;
    ``missed_count`` counts them all when there were more than MISSED_LISTED."""

    transition: Transition
    kind: str
    due: Optional[datetime] = None
    missed: Tuple[datetime, ...] = ()
    missed_count: int = 0

    @property
    def name(self) -> str:
        return self.transition.name


@dataclass(frozen=True)
class Dropped:
    """A due run not taken, and why (its window passed; a request whose guards were false)."""

    transition: str
    due: datetime
    reason: str


@dataclass(frozen=True)
class Decision:
    """``run``: take it now. Otherwise wait until ``wait_until`` (None: nothing is due ever again,
    a run should stop); ``why_not`` says why nothing runs now."""

    run: Optional[Run]
    wait_until: Optional[datetime] = None
    dropped: Tuple[Dropped, ...] = ()
    why_not: str = ""


class GardenClock:
    """The garden's date and time: ``start`` (farm.launch ``start_time:=``, default now) plus the
    seconds ``elapsed`` counted since the clock was made: the simulator's clock (``sim_time``) in
    event time or at a time scale, ``time.monotonic`` with a real FarmBot. ``wait(seconds)`` lets
    time pass: in event time a CeleryScript ``wait`` to the simulator (its clock jumps, the garden
    ages over it); on the wall clock a sleep that returns early when the run is stopped."""

    def __init__(self, start: datetime, elapsed: Callable[[], float], wait: Callable[[float], None]):
        self.start = utc(start)
        self._elapsed = elapsed
        self._origin = elapsed()
        self._wait = wait

    def now(self) -> datetime:
        return self.start + timedelta(seconds=self._elapsed() - self._origin)

    def wait_until(self, at: datetime) -> None:
        """Lets time pass until ``at`` (at once if it has come; ``wait`` may return early on a stop)."""
        left = (utc(at) - self.now()).total_seconds()
        if left > 0:
            self._wait(left)

    @property
    def epoch(self) -> datetime:
        """The garden's time at which the device's clock (``elapsed``) read 0, in UTC: what the
        controller saves with its progress, so that a resume can tell how far the device's
        clock is behind the garden's (``catch_up``)."""
        return self.start - timedelta(seconds=self._origin)

    def catch_up(self, epoch: datetime) -> float:
        """After a resume: the device's clock went on from where it was saved, while the garden's
        clock starts at ``start``, so the time the farm was down has not passed on the device.
        ``epoch`` is the saved ``epoch`` of the run before; the device's own garden time is
        ``epoch + elapsed``. Lets the device's time catch up with the garden's (``wait``: in event
        time a CeleryScript ``wait``, over which the garden ages as over a wait between runs),
        and the garden's clock stays where it was (the time waited had passed while the farm
        was down). Returns the downtime made up, seconds (0: the device is not behind; a negative
        gap, the garden's clock set before the device's, is not made up)."""
        gap = self.behind(epoch)
        if gap <= 0:
            return 0.0
        before = self._elapsed()
        self._wait(gap)
        self._origin += self._elapsed() - before
        return gap

    def behind(self, epoch: datetime) -> float:
        """How many seconds the device's garden time (``epoch + elapsed``) is behind the garden's now
        (negative: ahead); what ``catch_up`` would make up."""
        return (self.now() - (utc(epoch) + timedelta(seconds=self._elapsed()))).total_seconds()


class _Guards:
    """A KnowledgePort of just the guard check: what AppController.select asks."""

    def __init__(self, false_of: FalseOf):
        self.false_of = false_of

    def set_goals(self, props) -> None:       # never called by select
        raise AssertionError("the calendar sets no goals")


def pick(program: Program, candidates: Sequence[Transition], state: str, history: Mapping[str, int],
         false_of: FalseOf) -> Transition:
    """The APP's choice among ``candidates`` (Algorithm 3: start state, guards, smallest history
    count, definition order): ``AppController.select`` itself, over a program of only those
    transitions. Raises ApplicabilityFailure naming the false guards."""
    allowed = {t.name for t in candidates}
    view = AppController(Program(program.states, tuple(t for t in program.transitions if t.name in allowed),
                                 program.source), _Guards(false_of), None, None)
    view.state = state
    view.history.update({name: count for name, count in history.items() if name in view.history})
    return view.select()


#: the name of the parking transition (not one of the program's: it is not counted in the history)
PARKING = "(parking)"


def parking(state: str, home: str) -> Transition:
    """What the controller realizes before it waits for the next due time: the tools back in
    their slots and the gantry at ``home`` (the garden's home position), the goals of the herb
    patch's "park"; planned and dispatched like a transition, and the program stays in ``state``."""
    return Transition(PARKING, state, state, achievement=(
        Proposition("tool-mount-free"), Proposition("farmbot-at", (("x", home),))))


class Calendar:
    """The due runs of a program on a clock; see the module docstring. Not thread-safe: one
    controller asks it, between runs."""

    def __init__(self, program: Program, now: datetime, state: Optional[CalendarState] = None):
        self.program = program
        self.scheduled = tuple(t for t in program.transitions if t.schedules)
        names = {t.name for t in program.transitions}
        self._since = utc(state.since) if state else utc(now)
        self._last: Dict[str, datetime] = {}
        self._queued: List[Tuple[str, datetime]] = []
        # the latest due time dropped and logged, per transition (a due run that waits is asked
        # about again: its earlier drops are not logged twice)
        self._reported: Dict[str, datetime] = {}
        if state is not None:
            for name, due in state.last:
                if name in names:
                    self._last[name] = utc(due)
                else:
                    log.warning("calendar state: %s is not in the program; its last run is forgotten", name)
            self._queued = [(n, utc(t)) for n, t in state.queued if n in names]

    @property
    def state(self) -> CalendarState:
        return CalendarState(self._since, tuple(sorted(self._last.items())), tuple(self._queued))

    def last_due(self, name: str) -> Optional[datetime]:
        return self._last.get(name)

    # ------------------------------------------------------------ asking by hand

    def ask(self, name: str, now: datetime) -> None:
        """Queues a run of ``name`` by hand: it goes after the running one (module docstring)."""
        try:
            self.program.transition(name)
        except KeyError:
            raise InputError(f"no transition {clip(repr(name), 80)} in the program; it has "
                             f"{clip(', '.join(t.name for t in self.program.transitions), 300)}") from None
        self._queued.append((name, utc(now)))
        log.info("%s asked by hand at %s; queued (%d waiting)", name, self.show(name, now), len(self._queued))

    @property
    def queued(self) -> Tuple[Tuple[str, datetime], ...]:
        return tuple(self._queued)

    # ------------------------------------------------------------ what is due

    def _pending(self, t: Transition, now: datetime) -> Optional["_Pending"]:
        """The due times of ``t`` not yet handled at ``now``, sorted by the policy; None if none."""
        done = self._last.get(t.name)
        # due times before the calendar began are not this farm's runs: the lower bound is
        # the last handled one (exclusive) or ``since`` (inclusive)
        bound = done if done is not None else self._since - timedelta(microseconds=1)
        parts = []
        for s in t.schedules:
            k = s.index_at_or_before(now)
            floor = s.index_at_or_before(bound)
            first = 0 if floor is None else floor + 1
            if k is not None and k >= first:
                parts.append((s, first, k))
        if not parts:
            return None
        newest = max(s.occurrence(k) for s, _, k in parts)
        alive = [s.occurrence(k) for s, _, k in parts if s.window is None or now - s.occurrence(k) <= s.window]
        due = max(alive) if alive else None
        missed: List[datetime] = []
        drops: List[Tuple[datetime, Schedule]] = []
        missed_count = drop_count = 0
        for s, first, k in parts:
            # indexes first..cut are past the window (dropped), cut+1..k are not (run once, with due)
            cut = first - 1
            if s.window is not None:
                late = s.index_at_or_before(now - s.window - timedelta(microseconds=1))
                cut = min(k, late) if late is not None and late >= first else first - 1
            drops += [(at, s) for at in _listed(s, first, cut + 1)]
            drop_count += cut - first + 1
            missed += [at for at in _listed(s, cut + 1, k + 1) if at != due]
            missed_count += k - cut - (1 if due is not None and s.occurrence(k) == due else 0)
        return _Pending(due, newest, tuple(sorted(set(missed))[:MISSED_LISTED]), missed_count,
                        tuple(sorted(drops, key=lambda d: d[0])[:MISSED_LISTED]), drop_count)

    def due(self, now: datetime) -> Tuple[Tuple[datetime, str], ...]:
        """The due runs not yet handled (the due time each would run for), in time order."""
        now = utc(now)
        out = []
        for t in self.scheduled:
            p = self._pending(t, now)
            if p is not None and p.due is not None:
                out.append((p.due, t.name))
        return tuple(sorted(out))

    def upcoming(self, now: datetime, limit: int = 10) -> Tuple[Tuple[datetime, str], ...]:
        """The next due times after ``now`` over every scheduled transition, in time order
        (ties by definition order; two schedules of one transition at once count once): what
        the live view lists as coming."""
        now = utc(now)

        def stream(i: int, t: Transition, s: Schedule):
            return ((at, i, t.name) for at in s.from_(now))

        streams = [stream(i, t, s) for i, t in enumerate(self.scheduled) for s in t.schedules]
        merged = (key for key, _ in itertools.groupby(heapq.merge(*streams)))
        return tuple((at, name) for at, _, name in itertools.islice(merged, limit))

    def next_due(self, now: datetime, state: Optional[str] = None) -> Optional[Tuple[datetime, str]]:
        """The first due time after ``now`` and its transition (None: none ever again); with
        ``state``, of the transitions that start in it: while the program waits in a state, only
        they can run (the others come due and wait, or are dropped), so they are what to wake for."""
        now = utc(now)
        best = None
        for t in self.scheduled:
            if state is None or t.start == state:
                for s in t.schedules:
                    at = s.after(now)
                    if at is not None and (best is None or at < best[0]):
                        best = (at, t.name)
        return best

    # ------------------------------------------------------------ the choice

    def next(self, now: datetime, state: str, history: Mapping[str, int], false_of: FalseOf) -> Decision:
        """What to do at ``now`` with the program in ``state`` (see the module docstring). A run
        returned is marked taken (its due time handled): ``next`` never returns it again."""
        now = utc(now)
        dropped: List[Dropped] = []
        # 1. by hand
        for name, asked in list(self._queued):
            t = self.program.transition(name)
            if t.start != state:
                continue          # waits until the program reaches its start state
            self._queued.remove((name, asked))
            try:
                pick(self.program, [t], state, history, false_of)
            except ApplicabilityFailure as err:
                reason = f"asked by hand at {self.show(name, asked)}, not taken: {err}"
                log.warning("%s: %s", name, reason)
                dropped.append(Dropped(name, asked, reason))
                continue
            missed: Tuple[datetime, ...] = ()
            count = 0
            p = self._pending(t, now)
            if p is not None:      # it stands for its due runs too: none of them runs again
                dropped.extend(self._drop(t, p, now))
                missed = tuple(sorted(p.missed + ((p.due,) if p.due is not None else ())))
                count = p.missed_count + (p.due is not None)
                self._last[name] = p.newest
            return Decision(Run(t, BY_HAND, asked, missed, count), None, tuple(dropped))
        # 2. due runs and the unscheduled transitions, by the APP's rule
        due: Dict[str, _Pending] = {}
        for t in self.scheduled:
            p = self._pending(t, now)
            if p is None:
                continue
            dropped.extend(self._drop(t, p, now))
            if p.due is None:      # every one past its window
                self._last[t.name] = p.newest
                continue
            due[t.name] = p
        candidates = [t for t in self.program.transitions if not t.schedules or t.name in due]
        try:
            chosen = pick(self.program, candidates, state, history, false_of)
        except ApplicabilityFailure as err:
            wake = self.next_due(now, state)
            return Decision(None, wake[0] if wake else None, tuple(dropped), self._why_not(err, due, state, wake))
        if not chosen.schedules:
            return Decision(Run(chosen, FOLLOW_UP), None, tuple(dropped))
        p = due[chosen.name]
        for at in p.missed:
            log.warning("%s: due %s was missed; run once, for due %s, at %s", chosen.name,
                        self.show(chosen.name, at), self.show(chosen.name, p.due), self.show(chosen.name, now))
        if p.missed_count > len(p.missed):
            log.warning("%s: and %d more missed due times, run once with them", chosen.name,
                        p.missed_count - len(p.missed))
        self._last[chosen.name] = p.newest
        return Decision(Run(chosen, SCHEDULED, p.due, p.missed, p.missed_count), None, tuple(dropped))

    def _drop(self, t: Transition, p: "_Pending", now: datetime) -> List[Dropped]:
        """The due times of ``p`` past their window, each logged once (a due run that waits is
        asked about again)."""
        out = []
        seen = self._reported.get(t.name)
        for at, s in p.drops:
            if seen is not None and at <= seen:
                continue
            reason = (f"due {self.show(t.name, at)}, not started within its window "
                      f"({format_duration(s.window)}); dropped at {self.show(t.name, now)}")
            log.warning("%s: %s", t.name, reason)
            out.append(Dropped(t.name, at, reason))
        if p.drops:
            if p.drop_count > len(p.drops) and (seen is None or p.drops[-1][0] > seen):
                log.warning("%s: and %d more due times dropped", t.name, p.drop_count - len(p.drops))
            self._reported[t.name] = max(p.drops[-1][0], seen or p.drops[-1][0])
        return out

    def _why_not(self, err: ApplicabilityFailure, due: Mapping[str, "_Pending"], state: str,
                 wake: Optional[Tuple[datetime, str]]) -> str:
        parts = []
        elsewhere = [n for n in due if self.program.transition(n).start != state]
        if err.failed or not self.scheduled or any(self.program.transition(n).start == state for n in due):
            parts.append(str(err))
        for name in elsewhere:
            t = self.program.transition(name)
            at = due[name].due
            parts.append(f"{name} is due since {self.show(name, at)} but starts in {t.start}, "
                         f"the program is in {state}")
        if not parts:
            parts.append(f"nothing due in state {state}")
        waiting = [f"{n} (starts in {self.program.transition(n).start})" for n, _ in self._queued]
        if waiting:
            parts.append(f"asked by hand, waiting for their start state: {clip(', '.join(waiting), 300)}")
        if wake is not None:
            parts.append(f"next due: {wake[1]} at {self.show(wake[1], wake[0])}")
        elif self.scheduled:
            parts.append(f"no transition from {state} is ever due again")
        return "; ".join(parts)

    def fields(self, run: Run, started: datetime) -> dict:
        """What a record of ``run`` (report.json, the store, the view) says of its time, ISO 8601
        in the garden's timezone: ``due`` ("" for a follow-up), ``started``, ``kind``, the missed
        due times it ran once for and how many there were."""
        return {"due": self.show(run.name, run.due) if run.due is not None else "",
                "started": self.show(run.name, started), "kind": run.kind,
                "missed": [self.show(run.name, at) for at in run.missed], "missed_count": run.missed_count}

    def show(self, name: str, at: datetime) -> str:
        """``at`` as ISO 8601 in the garden's timezone: the transition's schedule's, else the first
        schedule's, else UTC (the records' ``due`` and ``started``, the logs, the view)."""
        t = self.program.transition(name)
        s = (t.schedules or (self.scheduled[0].schedules if self.scheduled else (None,)))[0]
        return (s.local(at) if s else utc(at)).isoformat()


@dataclass(frozen=True)
class _Pending:
    """A scheduled transition's due times not yet handled: ``due``, the one it runs for (the
    latest still within its window; None: all are past it); ``newest``, the latest of all (what is
    handled once it runs); ``missed``, the others it runs once for (schedules without a window);
    ``drops``, those past their window. The lists hold at most MISSED_LISTED; the counts count all."""

    due: Optional[datetime]
    newest: datetime
    missed: Tuple[datetime, ...]
    missed_count: int
    drops: Tuple[Tuple[datetime, Schedule], ...]
    drop_count: int


def _listed(s: Schedule, first: int, stop: int) -> Tuple[datetime, ...]:
    """The due times of indexes first..stop-1, at most MISSED_LISTED of them."""
    return tuple(s.occurrence(i) for i in range(first, min(stop, first + MISSED_LISTED)))
