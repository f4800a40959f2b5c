"""Small helpers the planning-system nodes share: logging to rosout, guarded
service handlers (a node never dies on a bad request), reading ~params, the
persistent service proxy."""
from __future__ import annotations

import functools
import logging
import threading
import time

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


def param(name: str, default):
    """A ~private parameter, converted to the type of ``default``."""
    value = rospy.get_param("~" + name, default)
    if isinstance(default, bool):
        if isinstance(value, str):
            return value.strip().lower() in ("1", "true", "yes", "on")
        return bool(value)
    if isinstance(default, float):
        return float(value)
    if isinstance(default, int):
        return int(value)
    if isinstance(default, str):
        return "" if value is None else str(value)
    return value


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
                except (rospy.ROSException, OSError) as err:   # ServiceException is a ROSException
                    self._proxy.close()
                    self._proxy = None
                    if attempt or not self.repeat or handler_failed(err) or rospy.is_shutdown():
                        raise
