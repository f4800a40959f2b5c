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

    def begin(self, after_action: Optional[AfterAction]) -> None:
        """A new dispatch: forget the last one's actions; ``after_action`` runs after each success."""
        with self._lock:
            self._records = []
            self._dispatched = {}
            self._early = {}
            self._hook = after_action
            self._abort_reason = None

    def dispatched(self, action_id: int, name: str, args: Sequence[str], at: Optional[float] = None) -> None:
        """The dispatcher sent action ``action_id``."""
        now = self._clock() if at is None else at
        with self._lock:
            early = self._early.pop(action_id, None)
            if early is None:
                self._dispatched[action_id] = (name, tuple(args), now)
                return
        # The feedback overtook its dispatch message (separate connections): complete it now.
        self._complete(action_id, name, tuple(args), now, *early)

    def finished(self, action_id: int, succeeded: bool, info: Sequence[Tuple[str, str]],
                 at: Optional[float] = None) -> None:
        """The final feedback (succeeded or failed) of action ``action_id``, with its information pairs."""
        now = self._clock() if at is None else at
        info = tuple(info)
        with self._lock:
            entry = self._dispatched.pop(action_id, None)
            if entry is None:
                self._early[action_id] = (succeeded, info, now)
                return
        self._complete(action_id, entry[0], entry[1], entry[2], succeeded, info, now)

    def _complete(self, action_id: int, name: str, args: Tuple[str, ...], t0: float,
                  succeeded: bool, pairs: Tuple[Tuple[str, str], ...], t1: float) -> None:
        wall = max(0.0, t1 - t0)
        info = dict(pairs)
        try:
            device = float(info[INFO_DEVICE_SECONDS])
        except (KeyError, ValueError):
            device = wall * self._time_scale if math.isfinite(self._time_scale) else wall
        rec = ActionRecord(action_id, name, args, wall, device, succeeded, tuple(sorted(info.items())))
        with self._lock:
            self._records.append(rec)
            hook = self._hook
            self._in_hook += 1
        try:
            if rec.succeeded and hook is not None and self._abort_reason is None:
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
            return not self._dispatched and not self._early and not self._in_hook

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
