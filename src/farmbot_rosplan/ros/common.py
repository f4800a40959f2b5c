"""Small helpers the planning-system nodes share: logging to rosout, guarded
service handlers (a node never dies on a bad request), the
persistent service proxy, and stopping after the APP run on SIGINT/SIGTERM."""
from __future__ import annotations

import functools
import logging
import signal
import threading
import time
from typing import Callable, Optional

import rospy

from farmbot_rosplan.errors import shorten


class RosoutHandler(logging.Handler):
    """Routes the core's ``logging`` records to rosout."""

    def emit(self, record):
        try:
            text = self.format(record)
            if record.levelno >= logging.ERROR:
                rospy.logerr(text)
            elif record.levelno >= logging.WARNING:
                rospy.logwarn(text)
            elif record.levelno >= logging.INFO:
                rospy.loginfo(text)
            else:
                rospy.logdebug(text)
        except Exception:  # logging must never take a node down
            pass


def route_logging_to_rosout(level=logging.INFO) -> None:
    logger = logging.getLogger("farmbot_rosplan")
    if not any(isinstance(h, RosoutHandler) for h in logger.handlers):
        handler = RosoutHandler()
        handler.setFormatter(logging.Formatter("%(name)s: %(message)s"))
        logger.addHandler(handler)
    logger.setLevel(level)
    logger.propagate = False


def guarded(failure):
    """Decorate a service handler: any exception is logged and answered by
    ``failure(reason)`` (a response with success false and the reason), or,
    when ``failure`` is None, by a ServiceException carrying the reason (the
    only way an Empty service can fail)."""
    def wrap(handler):
        @functools.wraps(handler)
        def run(*args, **kwargs):
            try:
                return handler(*args, **kwargs)
            except rospy.ServiceException:
                raise
            except Exception as err:  # the node must answer and stay up
                reason = shorten(str(err) or type(err).__name__)   # it may echo a huge client value
                rospy.logerr("%s: %s", handler.__name__, reason)
                if failure is None:
                    raise rospy.ServiceException(reason)
                return failure(reason)
        return run
    return wrap


def caller_of(request) -> str:
    header = getattr(request, "_connection_header", None) or {}
    return header.get("callerid", "")


def await_subscriber(pub, timeout: float) -> bool:
    """Wait until ``pub`` has a subscriber connected (False after ``timeout`` s)."""
    deadline = time.monotonic() + timeout
    while pub.get_num_connections() == 0:
        if time.monotonic() >= deadline or rospy.is_shutdown():
            return False
        time.sleep(0.01)
    return True


def handler_failed(err: Exception) -> bool:
    """Whether a failed service call was answered by its handler with an error (a reason),
    as opposed to a lost connection."""
    return isinstance(err, rospy.ServiceException) and "responded with an error" in str(err)


class PersistentService:
    """A persistent service proxy (one TCP connection), serialised by a lock so that threads
    may share it: a new connection per call costs milliseconds.

    One rule for every client: a call its handler failed is final; any other failure (the
    connection dropped, the node restarted) closes the connection and the next call opens a new
    one. With ``repeat`` such a call is made once more at once (the KB's calls; not a planning
    call, which may have taken effect and takes long)."""

    def __init__(self, name: str, srv_type, repeat: bool = True):
        self.name, self.srv_type, self.repeat = name, srv_type, repeat
        self._lock = threading.Lock()
        self._proxy = None

    def __call__(self, *args, **kwargs):
        with self._lock:
            for attempt in (0, 1):
                if self._proxy is None:
                    self._proxy = rospy.ServiceProxy(self.name, self.srv_type, persistent=True)
                try:
                    return self._proxy(*args, **kwargs)
                # rospy.ServiceException is no ROSException: a dropped connection raises it too
                except (rospy.ROSException, rospy.ServiceException, OSError) as err:
                    self._proxy.close()
                    self._proxy = None
                    if attempt or not self.repeat or handler_failed(err) or rospy.is_shutdown():
                        raise


#: Set by the APP controller while its run goes on, to its stop grace in seconds; deleted once the
#: run has stopped and its report is written. Relative: the controller's ``~running`` in this namespace.
RUN_PARAM = "app_controller/running"
#: seconds a node waits beyond the controller's grace (cancelling, saving, writing the report); the
#: default grace plus this stays below roslaunch's 15 s between SIGINT and SIGTERM
STOP_MARGIN = 4.0


class StopAfterRun:
    """SIGINT/SIGTERM for a node the APP run needs until it has stopped (the KB, the dispatcher,
    the action interfaces, the simulated FarmBot, the MQTT broker, the controller itself).

    Install it from the main thread after ``rospy.init_node(..., disable_signals=True)``. On the
    first signal, in a thread: ``on_signal()``, then wait while ``busy()`` holds, at most
    ``limit()`` seconds, then ``rospy.signal_shutdown``. By default ``busy`` is "the APP
    controller's RUN_PARAM is set" and ``limit`` its value plus STOP_MARGIN: a node that no run
    needs (no controller, or it has stopped) shuts down at once. A second signal shuts down at once.
    """

    def __init__(self, on_signal: Optional[Callable[[], None]] = None, busy: Optional[Callable[[], bool]] = None,
                 limit: Optional[Callable[[], float]] = None):
        self._on_signal = on_signal
        self._busy = busy or (lambda: rospy.get_param(RUN_PARAM, None) is not None)
        self._limit = limit or (lambda: float(rospy.get_param(RUN_PARAM, 0.0) or 0.0) + STOP_MARGIN)
        self.signal_name: Optional[str] = None      # "SIGINT" or "SIGTERM" once one arrived

    def install(self) -> "StopAfterRun":
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._handle)
        return self

    def _handle(self, signum, _frame) -> None:
        # a signal handler runs in the main thread between two bytecodes: no master calls here
        if self.signal_name is not None:
            rospy.signal_shutdown(f"second {signal.Signals(signum).name}")
            return
        self.signal_name = signal.Signals(signum).name
        threading.Thread(target=self._stop, name="stop-after-run", daemon=True).start()

    def _stop(self) -> None:
        reason = self.signal_name
        try:
            if self._on_signal is not None:
                self._on_signal()
            if self._busy():
                deadline = time.monotonic() + self._limit()
                rospy.loginfo("%s: %s; waiting for the APP run to stop", rospy.get_name(), reason)
                while self._busy() and not rospy.is_shutdown():
                    if time.monotonic() >= deadline:
                        reason += ", the APP run did not stop in time"
                        break
                    time.sleep(0.1)
                else:
                    reason += " after the APP run stopped"
        except Exception as err:  # the master may be gone: shut down all the same  # noqa: BLE001
            reason += f" ({err})"
        rospy.signal_shutdown(reason)
