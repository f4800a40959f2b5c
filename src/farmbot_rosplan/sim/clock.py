"""The simulated clock. ``time_scale`` 1 runs in real time, 100 a hundred times
faster; ``math.inf`` is a discrete-event clock: simulated time advances only
by the duration of the device's own work (instantly), which makes tests
independent of the machine's load."""
from __future__ import annotations

import math
import threading
import time

from farmbot_rosplan.errors import InputError


class SimClock:
    def __init__(self, time_scale: float = 1.0, start: float = 0.0):
        if not time_scale > 0:
            raise InputError(f"time scale must be positive (inf for event time), not {time_scale}")
        self.time_scale = float(time_scale)
        self.virtual = math.isinf(self.time_scale)
        self._lock = threading.Lock()
        self._t0 = time.monotonic()
        self._start = float(start)     # simulated seconds at creation: a restored device goes on from there
        self._virtual_now = float(start)

    def now(self) -> float:
        """Simulated seconds since the clock started (``start`` at its creation)."""
        if self.virtual:
            with self._lock:
                return self._virtual_now
        return self._start + (time.monotonic() - self._t0) * self.time_scale

    def set(self, now: float) -> None:
        """Go on from ``now`` simulated seconds (a device restored from the farm store)."""
        with self._lock:
            self._start = self._virtual_now = float(now)
            self._t0 = time.monotonic()

    def sleep(self, seconds: float, abort: threading.Event, max_real: float = math.inf) -> float:
        """Let ``seconds`` of simulated time pass unless ``abort`` is set;
        returns the simulated seconds that did pass (at most ``seconds``).
        A real-time clock returns early after ``max_real`` wall seconds so a
        caller can report progress (it then calls again for the rest)."""
        if seconds <= 0 or abort.is_set():
            return 0.0
        if self.virtual:
            with self._lock:
                self._virtual_now += seconds
            return seconds
        start = self.now()
        real = min(seconds / self.time_scale, max_real)
        abort.wait(real)
        return min(seconds, self.now() - start)

    def real_seconds(self, sim_seconds: float) -> float:
        return 0.0 if self.virtual else sim_seconds / self.time_scale
