"""The APP controller: goal reasoning (Algorithm 3) and online plan
realization (Algorithm 2), over narrow ports so it runs without ROS.

Beyond the thesis (its section IX-C calls these unsafe): when no transition
is applicable it says which conditions failed and stops cleanly (or waits and
retries); when no plan is found it retries once with a fallback planner; when
an action fails it replans from the current knowledge, a bounded number of
times. A stop always says where and why.

On a calendar (docs/calendar.md; ``calendar`` and ``garden_clock`` given) it asks
``Calendar.next`` between runs instead of selecting at once: a due run, a follow-up, a run
asked by hand, or the time to wait for; it parks the gantry and lets the garden's time pass
until then. A program without schedules is given no calendar and runs as the thesis's.
"""
from __future__ import annotations

import logging
import threading
import time
from collections import deque
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Callable, Deque, Dict, List, Optional, Protocol, Sequence, Tuple

from farmbot_rosplan.dispatch.actions import INFO_MOVE_MM, INFO_WEEDS_FOUND, INFO_WEEDS_REMOVED
from farmbot_rosplan.errors import InputError, KnowledgeError, is_estop, is_fault
from farmbot_rosplan.kb.interface import KnowledgeInterface
from farmbot_rosplan.kb.items import ItemKind, KnowledgeItem, UpdateKind, function
from farmbot_rosplan.params import PLANNER_TIME_LIMIT

from .model import Program, Proposition, Transition
from .totals import KEPT_RECORDS, RunTotals, measured

if TYPE_CHECKING:      # app.calendar imports this module: the controller takes its objects as given
    from .calendar import Calendar, Dropped, GardenClock, Run

log = logging.getLogger(__name__)

#: the planner of a transition whose achievement goals held before planning
NO_PLANNER = "none"
#: the stop reason of a run stopped by request_stop (app.assembly.after_signal says more)
STOP_REQUESTED = "stop requested"
#: how the reason of a run stopped by SIGINT/SIGTERM begins (app.assembly.after_signal)
SHUTDOWN_STOP = "stopped by a shutdown"
#: how the reason of a run stopped by a locked (emergency-stopped) device begins
ESTOP_STOP = "the device is emergency-stopped"
#: a stop the user asked for (request_stop, a signal): with transitions 0 the run did what it was asked
USER_STOPS = (STOP_REQUESTED, SHUTDOWN_STOP)
#: reasons of a run that was stopped rather than failed (farm_report's last line says "stopped")
STOPS = USER_STOPS + (ESTOP_STOP,)


# ---------------------------------------------------------------- ports

@dataclass(frozen=True)
class PlanOutcome:
    """What the planning port reports for one planning call (problem, plan, parse).

    ``wall_time`` and ``best_plan_time`` are named as in planners.PlanResult and
    planning.PlanningOutcome; a TransitionRecord sums them as ``planning_time``
    and ``last_plan_time`` (the report's, and Table IV's, names)."""

    found: bool
    planner: str
    wall_time: float                        # wall seconds of the planning call
    reason: str = ""
    best_plan_time: Optional[float] = None  # seconds to the best plan (anytime planners)
    length: int = 0
    cost: Optional[float] = None
    move_saved: Optional[float] = None      # move cost the route optimiser saved (None: it did not run)
    time_limit: Optional[float] = None      # the limit the planner ran under (None: it never ran)
    io_error: bool = False                  # a file could not be written (disk full, read-only): no planner's fault


@dataclass(frozen=True)
class ActionRecord:
    """One executed action, as the dispatch port saw it."""

    action_id: int
    name: str
    args: Tuple[str, ...]
    wall: float                  # dispatch to feedback, wall seconds
    device: float                # the device's own time for it (simulated seconds); = wall if unknown
    succeeded: bool
    info: Tuple[Tuple[str, str], ...] = ()


@dataclass(frozen=True)
class DispatchOutcome:
    success: bool
    goal_achieved: bool
    reason: str = ""
    actions: Tuple[ActionRecord, ...] = ()
    aborted: bool = False        # stopped by the after-action hook (maintenance goal violated)
    wall: Optional[float] = None  # the whole dispatch, wall seconds (None: the sum of the actions')


class KnowledgePort(Protocol):
    """The KB in the APP's terms (propositions); ``KbKnowledge`` is it over any
    ``kb.KnowledgeInterface`` (the core KB, or the ROS client)."""

    def false_of(self, props: Sequence[Proposition]) -> Tuple[Proposition, ...]:
        """The propositions of ``props`` that do not hold in the KB now."""

    def set_goals(self, props: Sequence[Proposition]) -> None:
        """Replaces the KB's goals by ``props``."""

    def set_value(self, name: str, value: float) -> bool:
        """``(= (name) value)`` for a function of no arguments the KB holds; False when it holds
        none (a port without numbers need not have this method: the controller then writes none)."""


class KbKnowledge:
    """KnowledgePort over the one KB contract: ``query`` for the conditions; ``goals`` then one
    ``update_array`` (remove the old goals, add the new ones) for a transition's goals.

    Used from the controller's thread (goal reasoning) and from a dispatch callback
    (maintenance checks); the lock keeps set_goals' two calls together."""

    def __init__(self, kb: KnowledgeInterface):
        self.kb = kb
        self._lock = threading.Lock()

    @staticmethod
    def _fact(p: Proposition) -> KnowledgeItem:
        return KnowledgeItem(ItemKind.FACT, name=p.predicate, values=p.parameters)

    def false_of(self, props: Sequence[Proposition]) -> Tuple[Proposition, ...]:
        if not props:
            return ()
        result = self.kb.query([self._fact(p) for p in props])
        return tuple(p for p, ok in zip(props, result.results) if not ok)

    def set_value(self, name: str, value: float) -> bool:
        """``(= (name) value)`` when the KB holds a value of ``name`` (a function of no arguments);
        False, and nothing written, when it does not (a domain without it)."""
        with self._lock:
            if not any(not item.values for item in self.kb.functions(name)):
                return False
            try:
                self.kb.update(UpdateKind.ADD_KNOWLEDGE, function(name, value=value))
            except KnowledgeError as err:
                raise KnowledgeError(f"the KB refused ({name}) = {value:g}: {err.reason}") from None
            return True

    def set_goals(self, props: Sequence[Proposition]) -> None:
        with self._lock:
            old = self.kb.goals()
            kinds = [UpdateKind.REMOVE_GOAL] * len(old) + [UpdateKind.ADD_GOAL] * len(props)
            try:
                self.kb.update_array(kinds, list(old) + [self._fact(p) for p in props])
            except KnowledgeError as err:
                raise KnowledgeError(f"the KB refused the goals: {err.reason}") from None


class PlanningPort(Protocol):
    def plan(self, planner: str, time_limit: float) -> PlanOutcome:
        """Generates the problem from the KB, plans under ``time_limit`` and hands the plan to the dispatcher."""


class DispatchPort(Protocol):
    def dispatch(self, after_action: Callable[[ActionRecord], Optional[str]]) -> DispatchOutcome:
        """Dispatches the parsed plan; ``after_action`` returns a reason to abort, or None."""


# ---------------------------------------------------------------- config and records

@dataclass(frozen=True)
class ControllerConfig:
    transitions: int = 21              # as in the thesis; 0 = until stopped
    planner: str = "lama"
    time_limit: float = PLANNER_TIME_LIMIT    # one default for every node (params)
    fallback_planner: Optional[str] = "lama-first"
    max_replans: int = 2               # after an action failure
    wait_for_applicable: float = 0.0   # seconds to keep retrying when nothing is applicable; 0 = stop at once
    retry_interval: float = 2.0
    # After a broker or device fault (errors.is_fault) the replan waits first, 1, 2, 4 ...
    # s up to backoff_max, for up to max_fault_replans replans (not counted in max_replans):
    # 1+2+4+8+16+16 = 47 s, so a 30 s broker outage is survived.
    backoff_initial: float = 1.0
    backoff_max: float = 16.0
    max_fault_replans: int = 6

    def __post_init__(self):
        if self.transitions < 0:
            raise InputError("transitions must be >= 0")
        if self.time_limit <= 0:
            raise InputError("time_limit must be > 0")
        if self.max_replans < 0:
            raise InputError("max_replans must be >= 0")
        if self.max_fault_replans < 0 or self.backoff_initial < 0 or self.backoff_max < self.backoff_initial:
            raise InputError("max_fault_replans and backoff_initial must be >= 0, backoff_max >= backoff_initial")


@dataclass(frozen=True)
class TransitionRecord:
    index: int
    name: str
    start: str
    end: str
    succeeded: bool
    planner: str
    planning_time: float           # wall seconds in planning calls (PlanOutcome.wall_time, all attempts)
    planner_limit: float           # the time limits given (all attempts)
    last_plan_time: float          # seconds to the last plan found (PlanOutcome.best_plan_time), summed over attempts
    plan_length: int
    plan_cost: Optional[float]
    exec_wall: float               # dispatching and executing, wall seconds (whole dispatch calls)
    exec_device: float             # executing, in the device's seconds (sum over actions)
    move_device: float
    move_wall: float
    total_wall: float
    replans: int
    action_counts: Tuple[Tuple[str, int], ...]
    weeds_found: int               # weeds the camera saw for the first time (detect_weed feedback)
    weeds_removed: int = 0         # weeds the weeder pulled (remove_weed feedback)
    reason: str = ""
    move_saved: Optional[float] = None   # move cost the route optimiser saved on the plan (None: it did not run)
    # "PLANNER: why" when the fallback planner found the plan after PLANNER found none ("" = no fallback)
    fallback_from: str = ""
    # on a calendar (docs/calendar.md), ISO 8601 in the garden's timezone: the due time it ran for
    # ("" for a follow-up), when it was taken, how it came about (Calendar SCHEDULED, FOLLOW_UP,
    # BY_HAND; "" = no calendar) and how many missed due times it ran once for
    due: str = ""
    started: str = ""
    kind: str = ""
    missed_count: int = 0
    # the route it executed, mm: the executed moves' lengths their feedback gave (None: none said)
    move_mm: Optional[float] = None
    # issue 21, measured by the simulated device (None: it said nothing, a real FarmBot): plant-seconds
    # below threshold, millilitres dispensed and of them run off (app.totals.measured)
    stress_plant_s: Optional[float] = None
    water_ml: Optional[float] = None
    runoff_ml: Optional[float] = None

    @property
    def other_wall(self) -> float:
        return max(0.0, self.total_wall - self.planning_time - self.exec_wall)

    def count(self, action: str) -> int:
        return dict(self.action_counts).get(action, 0)


@dataclass(frozen=True)
class RunReport:
    """A run's outcome. ``transitions`` lists every finished transition, except in a run without
    end (transitions 0), which keeps its last KEPT_RECORDS (the store has them all); ``totals``
    covers every one, and Table IV (report.breakdown) is built from it."""

    transitions: Tuple[TransitionRecord, ...]
    completed: bool
    stop_reason: str
    final_state: str
    total_wall: float
    history: Tuple[Tuple[str, int], ...]
    # the transition a stop request interrupted (what it did so far); it stays pending for a resume
    interrupted: Optional[TransitionRecord] = None
    totals: Optional[RunTotals] = None     # None: the sums of ``transitions``

    @property
    def sequence(self) -> Tuple[str, ...]:
        return tuple(t.name for t in self.transitions if t.succeeded)


@dataclass(frozen=True)
class Progress:
    """Where a run of a program stands: what the store keeps, and what a resume starts from.

    ``pending`` is a transition that was taken and not finished (the process stopped or
    died during it); a resume realizes it again, replanning from the current knowledge,
    without counting it twice. ``records`` are the finished transitions of the earlier
    parts of the run (or the last of them: ``totals`` then covers them all; None: the sums of
    ``records``) and ``wall`` their wall seconds, so the report covers the whole run.
    """

    state: str
    history: Tuple[Tuple[str, int], ...]
    pending: Optional[str] = None
    phase: str = ""                  # "planning" or "dispatching" while pending
    records: Tuple[TransitionRecord, ...] = ()
    wall: float = 0.0
    totals: Optional[RunTotals] = None
    # on a calendar: {"state": CalendarState.to_json(), "run": the pending run's Calendar.fields}
    # (saved with ``pending`` before it is realized, so a resume never takes a due run twice)
    calendar: Optional[dict] = None


class ProgressPort(Protocol):
    def started(self, progress: Progress) -> None:
        """A transition was taken, or its phase changed (``progress.pending`` set; no records)."""

    def finished(self, record: TransitionRecord, progress: Progress) -> None:
        """A transition ended with ``record``; ``progress`` is the state after it (no records)."""


class ApplicabilityFailure(Exception):
    def __init__(self, state: str, failed: Dict[str, Tuple[Proposition, ...]]):
        self.state = state
        self.failed = failed
        if failed:
            parts = [f"{name}: {', '.join(map(str, props[:5]))}{' …' if len(props) > 5 else ''} "
                     f"({len(props)} false)" for name, props in failed.items()]
            msg = f"no applicable transition from {state}: " + "; ".join(parts)
        else:
            msg = f"no transition starts in state {state}"
        super().__init__(msg)


# ---------------------------------------------------------------- the controller

class AppController:
    """Runs a Program over the ports; ``run()`` returns a RunReport and never raises on a failed step."""

    def __init__(self, program: Program, knowledge: KnowledgePort, planning: PlanningPort,
                 dispatch: DispatchPort, config: ControllerConfig = ControllerConfig(),
                 clock: Callable[[], float] = time.monotonic, sleep: Callable[[float], None] = time.sleep,
                 on_transition: Optional[Callable[[TransitionRecord], None]] = None,
                 progress: Optional[ProgressPort] = None, resume: Optional[Progress] = None,
                 calendar: Optional["Calendar"] = None, garden_clock: Optional["GardenClock"] = None,
                 park: Optional[Callable[[str], Transition]] = None,
                 on_wait: Optional[Callable[[str, object], None]] = None,
                 wake: Optional[threading.Event] = None):
        """``calendar`` and ``garden_clock`` (both or neither): run on the calendar; ``park(state)``,
        what to realize before waiting (app.calendar.parking; None: wait where the gantry is);
        ``on_wait(why, until)`` is told what the controller waits for (the view, the log);
        ``wake`` is set by request_stop and ask (a wall-clock wait may wait on it)."""
        if (calendar is None) != (garden_clock is None):
            raise InputError("a calendar needs a garden clock, and a garden clock a calendar")
        self.program = program
        self.knowledge = knowledge
        self.planning = planning
        self.dispatcher = dispatch
        self.config = config
        self._clock = clock
        self._sleep = sleep
        self._on_transition = on_transition
        self.state = program.initial_state
        self.history: Dict[str, int] = {t.name: 0 for t in program.transitions}
        self._stop_requested = False
        self._progress = progress
        self._resume = resume
        self._pending: Optional[str] = None
        self._wall_before = 0.0
        self.calendar = calendar
        self.garden_clock = garden_clock
        self._park = park
        self._on_wait = on_wait
        self._run_fields: dict = {}        # Calendar.fields of the run being realized
        #: due runs not taken (windows passed, requests refused), the last KEPT_RECORDS of them
        self.dropped: Deque["Dropped"] = deque(maxlen=KEPT_RECORDS)
        #: the last runs taken from the calendar: (Run, started), for the view
        self.recent: Deque[Tuple["Run", object]] = deque(maxlen=20)
        #: the garden's seconds so far (flat out: the device's seconds of every action) and when each
        #: transition last started in them, for (horizon): the processes domain's next visit
        self._device_elapsed = 0.0
        self._last_started: Dict[str, float] = {}
        self._run_began: Optional[float] = None
        self._garden_now = None            # the garden's time when the calendar was last asked
        self._waiting = ""                 # what the controller waits for ("" = it is not waiting)
        # set by request_stop and ask: a wall-clock wait (the node's GardenClock) ends early on it
        self.wake = wake if wake is not None else threading.Event()
        self._calendar_lock = threading.Lock()   # ask comes from a service thread; the calendar is not thread-safe
        if resume is not None:
            self.state = resume.state
            self.history.update({n: c for n, c in resume.history if n in self.history})
            self._wall_before = resume.wall
            if resume.pending and resume.calendar:
                self._run_fields = dict(resume.calendar.get("run") or {})

    def request_stop(self) -> None:
        """Asks the run to stop after the current transition (e.g. on shutdown)."""
        self._stop_requested = True
        self.wake.set()

    @property
    def stop_requested(self) -> bool:
        return self._stop_requested

    def ask(self, name: str) -> None:
        """A run of ``name`` asked by hand (the node's ~ask): it goes after the running one;
        InputError naming the transitions there are when the program has no such one."""
        if self.calendar is None:
            raise InputError("this program has no schedule: its transitions run back to back, "
                             "none can be asked for")
        now = self.garden_clock.now()
        with self._calendar_lock:
            self.calendar.ask(name, now)
        self.wake.set()

    # Algorithm 3 -------------------------------------------------------

    def select(self) -> Transition:
        """The applicable transition with the smallest history count; ties by definition order.

        Does not change the history; raises ApplicabilityFailure naming what failed.
        """
        failed: Dict[str, Tuple[Proposition, ...]] = {}
        best: Optional[Transition] = None
        for t in self.program.transitions:
            if t.start != self.state:
                continue
            false = self.knowledge.false_of(t.conditions) if t.conditions else ()
            if false:
                failed[t.name] = false
                continue
            if best is None or self.history[t.name] < self.history[best.name]:
                best = t
        if best is None:
            raise ApplicabilityFailure(self.state, failed)
        return best

    # Algorithm 2 -------------------------------------------------------

    def progress(self, phase: str = "") -> Progress:
        """The run's state now, without the records (what the store keeps at each step)."""
        calendar = None
        if self.calendar is not None:
            with self._calendar_lock:
                state = self.calendar.state.to_json()
            # "epoch": the garden's time at the device's clock 0, for the catch-up after a resume
            # (GardenClock.catch_up: the device's clock stood still while the farm was down)
            calendar = {"state": state, "run": dict(self._run_fields) if self._pending else {},
                        "epoch": self.garden_clock.epoch.isoformat()}
        return Progress(self.state, tuple(self.history.items()), self._pending, phase if self._pending else "",
                        (), self._wall_before, calendar=calendar)

    def run(self) -> RunReport:
        start = self._clock()
        resumed = self._resume
        limit = self.config.transitions
        # a run without end keeps its last records and the sums of all (memory stays bounded)
        records: Deque[TransitionRecord] = deque(resumed.records if resumed else (),
                                                 maxlen=None if limit else KEPT_RECORDS)
        totals = resumed.totals if resumed and resumed.totals is not None else RunTotals.of(records)
        pending = resumed.pending if resumed else None
        if pending is not None and pending not in self.history:
            log.warning("the stored pending transition %s is not in the program; choosing anew", pending)
            pending = None
        stop_reason = ""
        interrupted: Optional[TransitionRecord] = None
        while not self._stop_requested and (limit == 0 or totals.count < limit):
            if pending is not None:
                # taken before the restart and not finished: realized again from what the KB
                # knows now (its guards may no longer hold half-way through), counted once
                transition, pending = self.program.transition(pending), None
                log.info("resuming transition %s (%s -> %s): replanning from the current state%s",
                         transition.name, transition.start, transition.end,
                         "" if self.calendar is None else
                         f" at {self.calendar.show(transition.name, self.garden_clock.now())} (its record keeps "
                         f"due {self._run_fields.get('due') or '-'}, started {self._run_fields.get('started') or '-'})")
            else:
                try:
                    transition = self._select_or_wait() if self.calendar is None else self._next_on_calendar()
                except ApplicabilityFailure as err:
                    stop_reason = str(err)
                    break
                except CalendarStop as err:
                    stop_reason = str(err)
                    break
                except Exception as err:     # a port gone (a service at shutdown): stop and say why
                    stop_reason = "" if self._stop_requested else f"choosing a transition failed: {_said(err)}"
                    break
                if transition is None:       # stopped while waiting
                    continue
                self.history[transition.name] += 1
            self._pending = transition.name
            self._save_phase("planning")
            try:
                record = self._realize(transition, totals.count)
            except Exception as err:         # as above; the transition stays pending for a resume
                if not self._stop_requested:
                    log.exception("%s: a port failed", transition.name)
                    stop_reason = f"transition {transition.name} ({transition.start} -> {transition.end}): {_said(err)}"
                break
            if not record.succeeded and is_estop(record.reason):
                # the device is locked: stop at once; the transition stays pending, so a resume
                # after emergency_unlock replans it from where the KB says the gantry stopped
                stop_reason = (f"{ESTOP_STOP} (locked) during {transition.name}: {record.reason}; "
                               f"emergency_unlock it, then resume")
                break
            if not record.succeeded and self._stop_requested:
                # interrupted, not failed: it stays pending in the store, and a resume replans it
                log.warning("%s interrupted by the stop request: %s", transition.name, record.reason)
                interrupted = record
                break
            if self._run_fields:
                record = replace(record, due=self._run_fields.get("due", ""),
                                 started=self._run_fields.get("started", ""), kind=self._run_fields.get("kind", ""),
                                 missed_count=int(self._run_fields.get("missed_count", 0)))
            records.append(record)
            totals = totals.plus(record)
            self._device_elapsed += record.exec_device
            if record.succeeded:
                self.state = transition.end
            self._pending = None
            self._run_fields = {}
            save_error = ""
            if self._progress is not None:
                try:
                    self._progress.finished(record, self.progress())
                except Exception as err:     # the store cannot be written (disk full, read-only): stop, say why
                    save_error = f"the farm store could not save transition {record.name}: {_said(err)}"
            if self._on_transition:
                self._on_transition(record)
            if save_error:
                stop_reason = save_error
                break
            if not record.succeeded:
                stop_reason = f"transition {record.name} ({record.start} -> {record.end}) failed: {record.reason}"
                break
        completed = not stop_reason and (limit == 0 or totals.count == limit)
        if self._stop_requested and not stop_reason:
            stop_reason = STOP_REQUESTED
            completed = limit == 0
        if stop_reason:
            log.warning("APP stopped in state %s after %d transition(s): %s", self.state, totals.count, stop_reason)
        return RunReport(tuple(records), completed, stop_reason, self.state,
                         self._wall_before + self._clock() - start, tuple(self.history.items()), interrupted,
                         totals)

    def _save_phase(self, phase: str) -> None:
        if self._progress is not None:
            self._progress.started(self.progress(phase))

    def _wait_unless_stopped(self, seconds: float) -> None:
        deadline = self._clock() + seconds
        while not self._stop_requested:
            left = deadline - self._clock()
            if left <= 0:
                return
            self._sleep(min(0.5, left))

    def _next_on_calendar(self) -> Optional[Transition]:
        """The calendar's next run (docs/calendar.md); with none due, parks once and lets the
        garden's time pass until the next due time. None: a stop came while waiting. Raises
        CalendarStop when nothing from the program's state is ever due again."""
        parked = False
        while not self._stop_requested:
            self.wake.clear()      # before asking: a request that comes after it ends the wait below
            now = self._garden_now = self.garden_clock.now()
            with self._calendar_lock:
                decision = self.calendar.next(now, self.state, self.history, self.knowledge.false_of)
            self._waiting = ""
            self.dropped.extend(decision.dropped)
            if decision.run is not None:
                run = decision.run
                self._run_fields = {k: v for k, v in self.calendar.fields(run, now).items() if k != "missed"}
                self.recent.append((run, now))
                log.info("%s (%s)%s, started %s", run.name, run.kind,
                         f" for due {self._run_fields['due']}" if run.due is not None else "",
                         self._run_fields["started"])
                return run.transition
            if decision.wait_until is None:
                raise CalendarStop(decision.why_not)
            if not parked and self._park is not None:
                parked = True
                self._park_now()
                continue           # the garden's time went on while parking: ask again
            until = decision.wait_until
            shown = self.calendar.show(self.program.transitions[0].name, until)
            log.info("waiting until %s: %s", shown, decision.why_not)
            self._waiting = f"until {shown}: {decision.why_not}"
            if self._on_wait is not None:
                self._on_wait(decision.why_not, until)
            if self._stop_requested:
                break
            self.garden_clock.wait_until(until)
        return None

    def calendar_view(self, limit: int = 5) -> Optional[dict]:
        """What the live view shows of the calendar (None: no calendar): the garden's time, the
        next due runs, the last runs taken (due and started), the runs asked by hand and what the
        controller waits for; times ISO 8601 in the garden's timezone."""
        if self.calendar is None or self._garden_now is None:
            return None
        cal, now = self.calendar, self._garden_now
        with self._calendar_lock:
            upcoming, queued = cal.upcoming(now, limit), cal.queued
        return {"now": cal.show(self.program.transitions[0].name, now),
                "next": [{"name": n, "due": cal.show(n, at)} for at, n in upcoming],
                "last": [{"name": r.name, "kind": r.kind, "due": cal.show(r.name, r.due) if r.due else "",
                          "started": cal.show(r.name, started)} for r, started in list(self.recent)[-limit:]],
                "asked": [{"name": n, "asked": cal.show(n, at)} for n, at in queued],
                "waiting": self._waiting,
                "dropped": [{"name": d.transition, "due": cal.show(d.transition, d.due), "reason": d.reason}
                            for d in list(self.dropped)[-limit:]]}

    def _park_now(self) -> None:
        """Tools away, gantry home (app.calendar.parking), before a wait; not a transition of the
        program (no history count, no record); a failure is logged and the wait goes on."""
        t = self._park(self.state)
        try:
            record = self._realize(t, -1)
        except Exception as err:      # a port gone: the next run will say so; the wait still holds
            log.warning("parking failed: %s", _said(err))
            return
        if record.succeeded:
            log.info("parked: %s", ", ".join(map(str, t.achievement)) + (
                f" ({record.plan_length} action(s))" if record.plan_length else " (already)"))
        else:
            log.warning("parking failed: %s", record.reason)

    def _select_or_wait(self) -> Transition:
        deadline = self._clock() + self.config.wait_for_applicable
        while True:
            try:
                return self.select()
            except ApplicabilityFailure as err:
                if self._clock() >= deadline or self._stop_requested:
                    raise
                log.info("%s; retrying in %.1f s", err, self.config.retry_interval)
                self._sleep(self.config.retry_interval)

    def _garden_seconds(self) -> float:
        if self.garden_clock is not None:
            return self.garden_clock.now().timestamp()
        return self._device_elapsed

    def _write_horizon(self, name: str) -> None:
        """``(horizon)``, the seconds until this transition's next run, as the time since its last
        run began (the program's cycle as it ran last; the first time, the time since the run
        began), in whole seconds (ENHSP's time steps): the processes domain waters what lasts that
        long. A KB without ``(horizon)`` (every other domain) is left alone; so is the first
        transition of a run (nothing measured yet: the domain's default stays)."""
        now = self._garden_seconds()
        if self._run_began is None:
            self._run_began = now
        since = self._last_started.get(name, self._run_began)
        self._last_started[name] = now
        gap = round(now - since)
        set_value = getattr(self.knowledge, "set_value", None)   # a KnowledgePort may keep no numbers
        if gap >= 1 and set_value is not None and set_value("horizon", float(gap)):
            log.info("%s: (horizon) = %d s, the time since its last run began", name, gap)

    def _realize(self, t: Transition, index: int) -> TransitionRecord:
        cfg = self.config
        begin = self._clock()
        self._write_horizon(t.name)
        self.knowledge.set_goals(t.achievement)
        planning_time = last_plan_time = planner_limit = 0.0
        actions: List[ActionRecord] = []
        dispatch_wall = 0.0
        replans = fault_replans = 0
        backoff = cfg.backoff_initial
        planner_used = cfg.planner
        fallback_from = ""
        outcome: Optional[PlanOutcome] = None
        reason = ""
        succeeded = False

        def after_action(rec: ActionRecord) -> Optional[str]:
            if t.maintenance:
                false = self.knowledge.false_of(t.maintenance)
                if false:
                    return f"maintenance goal violated after {rec.name}: {', '.join(map(str, false))}"
            return None

        # Goals that already hold need no plan: a planner would spend its whole limit
        # (LAMA searches on for a cheaper empty plan) to find that out.
        if not self.knowledge.false_of(t.achievement):
            log.info("%s: its achievement goals already hold; no planner call", t.name)
            return TransitionRecord(
                index=index, name=t.name, start=t.start, end=t.end, succeeded=True, planner=NO_PLANNER,
                planning_time=0.0, planner_limit=0.0, last_plan_time=0.0, plan_length=0, plan_cost=None,
                exec_wall=0.0, exec_device=0.0, move_device=0.0, move_wall=0.0,
                total_wall=self._clock() - begin, replans=0, action_counts=(), weeds_found=0, move_mm=0.0)

        while True:
            outcome = self.planning.plan(cfg.planner, cfg.time_limit)
            planner_used = cfg.planner
            planning_time += outcome.wall_time
            planner_limit += _limit(outcome, cfg.time_limit)
            if not outcome.found and cfg.fallback_planner and cfg.fallback_planner != cfg.planner \
                    and not self._stop_requested and not outcome.io_error:
                log.warning("%s: %s found no plan (%s); retrying with %s",
                            t.name, cfg.planner, outcome.reason, cfg.fallback_planner)
                first_reason = outcome.reason
                outcome = self.planning.plan(cfg.fallback_planner, cfg.time_limit)
                planner_used = cfg.fallback_planner
                planning_time += outcome.wall_time
                planner_limit += _limit(outcome, cfg.time_limit)
                if not outcome.found:
                    outcome = PlanOutcome(False, planner_used, outcome.wall_time,
                                          f"{cfg.planner}: {first_reason}; {planner_used}: {outcome.reason}")
                else:
                    fallback_from = f"{cfg.planner}: {first_reason}"
            if not outcome.found:
                # a full or read-only disk is said as what it is: another planner would not help
                reason = outcome.reason if outcome.io_error else f"no plan found ({outcome.reason})"
                break
            last_plan_time += outcome.best_plan_time if outcome.best_plan_time is not None else outcome.wall_time
            if self._stop_requested:      # it came during planning: no dispatch
                reason = "stopped before dispatching the plan"
                break
            self._save_phase("dispatching")
            result = self.dispatcher.dispatch(after_action)
            actions.extend(result.actions)
            dispatch_wall += result.wall if result.wall is not None else sum(a.wall for a in result.actions)
            if result.aborted:
                reason = result.reason
                break
            if result.success:
                missing = self.knowledge.false_of(t.achievement)
                if not missing:
                    succeeded = True
                    break
                reason = "plan executed but achievement goals do not hold: " + ", ".join(map(str, missing[:5]))
            else:
                reason = result.reason or "dispatch failed"
            if self._stop_requested:      # stopping: no replan (the transition stays pending for a resume)
                break
            if not result.success and is_estop(reason):   # a locked device: no plan can run until it is unlocked
                break
            if not result.success and is_fault(reason) and fault_replans < cfg.max_fault_replans:
                fault_replans += 1
                log.warning("%s: %s; a broker or device fault: replanning in %g s (%d/%d)",
                            t.name, reason, backoff, fault_replans, cfg.max_fault_replans)
                self._wait_unless_stopped(backoff)
                backoff = min(2 * backoff, cfg.backoff_max)
                if self._stop_requested:
                    break
                continue
            if replans >= cfg.max_replans:
                reason = f"{reason} (after {replans} replan(s))"
                break
            replans += 1
            log.warning("%s: %s; replanning from the current state (%d/%d)", t.name, reason, replans, cfg.max_replans)

        counts: Dict[str, int] = {}
        for a in actions:
            if a.succeeded:
                counts[a.name] = counts.get(a.name, 0) + 1
        weeds = sum(_info_int(a.info, INFO_WEEDS_FOUND) for a in actions)
        pulled = sum(_info_int(a.info, INFO_WEEDS_REMOVED) for a in actions)
        moves = [a for a in actions if a.name == "move"]
        return TransitionRecord(
            index=index, name=t.name, start=t.start, end=t.end, succeeded=succeeded,
            planner=planner_used, planning_time=planning_time, planner_limit=planner_limit,
            last_plan_time=last_plan_time,
            plan_length=outcome.length if outcome and outcome.found else 0,
            plan_cost=outcome.cost if outcome and outcome.found else None,
            exec_wall=dispatch_wall, exec_device=sum(a.device for a in actions),
            move_device=sum(a.device for a in moves), move_wall=sum(a.wall for a in moves),
            total_wall=self._clock() - begin, replans=replans + fault_replans,
            action_counts=tuple(sorted(counts.items())), weeds_found=weeds, weeds_removed=pulled,
            reason=reason, move_saved=outcome.move_saved if outcome and outcome.found else None,
            fallback_from=fallback_from, move_mm=_move_mm(moves), **measured(actions))


def _move_mm(moves: Sequence[ActionRecord]) -> Optional[float]:
    """The executed moves' lengths (INFO_MOVE_MM); 0 without moves, None when a move did not say."""
    lengths = [dict(a.info).get(INFO_MOVE_MM) for a in moves if a.succeeded]
    try:
        return None if None in lengths else sum(float(v) for v in lengths)
    except (TypeError, ValueError):
        return None


class CalendarStop(Exception):
    """Nothing from the program's state is ever due again (the calendar's why_not)."""


def _limit(outcome: PlanOutcome, asked: float) -> float:
    """The limit the planner ran under, as its outcome says (the one asked when it never ran)."""
    return outcome.time_limit if outcome.time_limit is not None else asked


def _said(err: Exception) -> str:
    return f"{type(err).__name__}: {err}"


def _info_int(info, key: str) -> int:
    try:
        return int(dict(info).get(key, 0) or 0)
    except (TypeError, ValueError):
        return 0
