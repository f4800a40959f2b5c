"""Pairing each dispatched action with its final feedback, and timing it (no ROS).

The APP controller's dispatch port sees two streams: the dispatcher's action
messages and the action interfaces' feedback. They arrive on separate
connections, so a feedback can overtake its dispatch message; ``ActionPairing``
completes an action from whichever comes second. An action's wall time runs
from its dispatch message to its final feedback; its device time is the
feedback's ``device_seconds`` (the simulator's clock; wall time on a real
FarmBot) or, when the feedback has none, the wall time times the device's time
scale. After each successful action the controller's hook may return a reason
to abort (a violated maintenance goal): the first such reason is kept and
``cancel`` is called once.
"""
from __future__ import annotations

import math
import threading
import time
from typing import Callable, Dict, List, Optional, Sequence, Tuple

from farmbot_rosplan.dispatch.actions import INFO_DEVICE_SECONDS

from .controller import ActionRecord

AfterAction = Callable[[ActionRecord], Optional[str]]


class ActionPairing:
    """Thread-safe: ``dispatched`` and ``finished`` come from callback threads.

    ``cancel`` stops the dispatch (called once, when the hook asks to abort);
    ``clock`` gives the arrival times (monotonic seconds).
    """

    def __init__(self, time_scale: float, cancel: Callable[[], None] = lambda: None,
                 clock: Callable[[], float] = time.monotonic):
        self._time_scale = time_scale
        self._cancel = cancel
        self._clock = clock
        self._lock = threading.Lock()
        self._dispatched: Dict[int, Tuple[str, Tuple[str, ...], float]] = {}
        self._early: Dict[int, Tuple[bool, Tuple[Tuple[str, str], ...], float]] = {}
        self._in_hook = 0
        self._records: List[ActionRecord] = []
        self._hook: Optional[AfterAction] = None
        self._abort_reason: Optional[str] = None
        self._owed: Optional[ActionRecord] = None     # a success whose hook was put off (check=False)

    def begin(self, after_action: Optional[AfterAction]) -> None:
        """A new dispatch: forget the last one's actions; ``after_action`` runs after each success."""
        with self._lock:
            self._records = []
            self._dispatched = {}
            self._early = {}
            self._hook = after_action
            self._abort_reason = None
            self._owed = None

    def dispatched(self, action_id: int, name: str, args: Sequence[str], at: Optional[float] = None,
                   check: bool = True) -> None:
        """The dispatcher sent action ``action_id``. ``check=False``: an action this completes has its
        hook put off until ``check_owed`` (which runs it once, for the last such success)."""
        now = self._clock() if at is None else at
        with self._lock:
            early = self._early.pop(action_id, None)
            if early is None:
                self._dispatched[action_id] = (name, tuple(args), now)
                return
        # The feedback overtook its dispatch message (separate connections): complete it now.
        self._complete(action_id, name, tuple(args), now, *early, check=check)

    def finished(self, action_id: int, succeeded: bool, info: Sequence[Tuple[str, str]],
                 at: Optional[float] = None, check: bool = True) -> None:
        """The final feedback (succeeded or failed) of action ``action_id``, with its information pairs
        (``check`` as for ``dispatched``)."""
        now = self._clock() if at is None else at
        info = tuple(info)
        with self._lock:
            entry = self._dispatched.pop(action_id, None)
            if entry is None:
                self._early[action_id] = (succeeded, info, now)
                return
        self._complete(action_id, entry[0], entry[1], entry[2], succeeded, info, now, check=check)

    def _complete(self, action_id: int, name: str, args: Tuple[str, ...], t0: float,
                  succeeded: bool, pairs: Tuple[Tuple[str, str], ...], t1: float, check: bool = True) -> None:
        wall = max(0.0, t1 - t0)
        info = dict(pairs)
        try:
            device = float(info[INFO_DEVICE_SECONDS])
        except (KeyError, ValueError):
            device = wall * self._time_scale if math.isfinite(self._time_scale) else wall
        rec = ActionRecord(action_id, name, args, wall, device, succeeded, tuple(sorted(info.items())))
        with self._lock:
            self._records.append(rec)
            if rec.succeeded and not check:
                self._owed = rec
                return
        if rec.succeeded:
            self._run_hook(rec)

    def check_owed(self) -> None:
        """Runs the hook put off by ``check=False``, once, for the last success that put it off."""
        with self._lock:
            rec, self._owed = self._owed, None
        if rec is not None:
            self._run_hook(rec)

    def _run_hook(self, rec: ActionRecord) -> None:
        with self._lock:
            hook = self._hook
            self._in_hook += 1
            self._owed = None          # a check now covers every success before it
        try:
            if hook is not None and self._abort_reason is None:
                reason = hook(rec)
                if reason:
                    self._abort_reason = reason
                    self._cancel()
        finally:
            with self._lock:
                self._in_hook -= 1

    @property
    def records(self) -> Tuple[ActionRecord, ...]:
        """The actions completed so far, in the order they completed."""
        with self._lock:
            return tuple(self._records)

    def settled(self) -> bool:
        """No action waits for its other half and no hook is running."""
        with self._lock:
            return not self._dispatched and not self._early and not self._in_hook and self._owed is None

    def end(self, settle: float = 1.0, sleep: Callable[[float], None] = time.sleep
            ) -> Tuple[Tuple[ActionRecord, ...], Optional[str]]:
        """(records by action id, the abort reason or None) once the dispatch has ended.

        The last action's feedback (or its dispatch message) can arrive just after
        the dispatcher's result: wait up to ``settle`` seconds for it."""
        deadline = self._clock() + settle
        while self._clock() < deadline and not self.settled():
            sleep(0.002)
        with self._lock:
            records = tuple(sorted(self._records, key=lambda r: r.action_id))
            self._hook = None
        return records, self._abort_reason


class PairingInbox:
    """The ROS callbacks' side of an ``ActionPairing``: each message is stamped with its arrival
    time and queued, and one worker thread hands them to the pairing in arrival order.

    The pairing's hook (the controller's maintenance check, a KB query of every maintenance goal)
    runs for each finished action. Run in the subscriber's own callback, as it was, it held up the
    connection: at 1,000 plants (1,000 maintenance goals) the dispatcher outran it, rospy's
    publisher queue (100 messages) dropped feedback, and the 1 s settle at the end cut off what was
    still queued, so a transition's record counted 401 of its 1,002 moves (issue 20's farm
    benchmark). Here a callback only queues, and ``drain`` waits until every queued message has
    been handed over, so nothing is lost however slow the hook.

    The hook reads the knowledge base as it is now, not as it was after a given action, so the
    messages that queued up while it ran are handed over together and the hook runs once, after
    the last success among them (``check=False``, then ``check_owed``): a violated maintenance
    goal is still found after the action that violated it or the next ones, and the check no
    longer runs once per action when the actions come faster than it answers.
    """

    def __init__(self, pairing: ActionPairing, clock: Callable[[], float] = time.monotonic):
        """``clock`` stamps the arrivals (the pairing's times)."""
        import queue

        self.pairing = pairing
        self._clock = clock
        self._queue: "queue.Queue" = queue.Queue()
        self._worker = threading.Thread(target=self._run, name="pairing-inbox", daemon=True)
        self._worker.start()

    def dispatched(self, action_id: int, name: str, args: Sequence[str]) -> None:
        self._queue.put((self.pairing.dispatched, (action_id, name, tuple(args)), self._clock()))

    def finished(self, action_id: int, succeeded: bool, info: Sequence[Tuple[str, str]]) -> None:
        self._queue.put((self.pairing.finished, (action_id, succeeded, tuple(info)), self._clock()))

    def _run(self) -> None:
        import queue

        while True:
            batch = [self._queue.get()]
            while True:                      # and whatever else has come meanwhile
                try:
                    batch.append(self._queue.get_nowait())
                except queue.Empty:
                    break
            try:
                for call, args, at in batch:
                    self._apply(call, args, at)
                self._apply(self.pairing.check_owed)
            finally:
                for _ in batch:
                    self._queue.task_done()

    @staticmethod
    def _apply(call, args=(), at=None) -> None:
        try:
            call(*args, at=at, check=False) if args else call()
        except Exception:          # a hook that raised must not stop the inbox  # noqa: BLE001
            import logging
            logging.getLogger(__name__).exception("pairing: %s%s", getattr(call, "__name__", call), args[:1])

    def drain(self, timeout: float, sleep: Callable[[float], None] = time.sleep) -> bool:
        """Waits until every message queued so far has been handed to the pairing (True), or
        ``timeout`` seconds have passed (False)."""
        deadline = time.monotonic() + timeout
        while self._queue.unfinished_tasks:
            if time.monotonic() >= deadline:
                return False
            sleep(0.005)
        return True
