"""The package's exceptions: one base, and errors that say where."""
from __future__ import annotations

import re
from typing import Optional


#: The most characters of client or device text that an error or a log line echoes.
CLIP_LIMIT = 200


def clip(text: object, limit: int = CLIP_LIMIT) -> str:
    """``str(text)`` cut to ``limit`` characters, with the full
    length said: names and messages from clients and devices are echoed in
    replies and logs, and a 1 MB name must not become a 1 MB reply."""
    text = str(text)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


#: Error reasons are built from client input (names, values): no token of a reason is
#: longer than TOKEN_LIMIT and no reason longer than REASON_LIMIT characters.
TOKEN_LIMIT = 300
REASON_LIMIT = 20000
_LONG_TOKEN = re.compile(r"\S{%d,}" % (TOKEN_LIMIT + 1))


def shorten(reason: str) -> str:
    """``reason`` with each over-long token and the whole cut short (see clip)."""
    # the cut token stays under TOKEN_LIMIT, so shortening a shortened reason changes nothing
    reason = _LONG_TOKEN.sub(lambda m: clip(m.group(0), TOKEN_LIMIT - 20), str(reason))
    return clip(reason, REASON_LIMIT)


class FarmbotRosplanError(Exception):
    """Base of every error this package raises on purpose."""


class InputError(FarmbotRosplanError):
    """Bad input from a user or a client: a file, a request, a message.

    ``str(err)`` reads ``file:line: reason`` (or ``file: reason``) so a CLI can
    print it as one line.
    """

    def __init__(self, reason: str, source: Optional[str] = None, line: Optional[int] = None):
        # a 1 MB name in a request must not become a 1 MB reply and megabytes of log
        reason = shorten(reason)
        self.reason = reason
        self.source = source
        self.line = line
        where = ""
        if source:
            where = f"{source}:{line}: " if line else f"{source}: "
        super().__init__(f"{where}{reason}")


class PddlError(InputError):
    """A PDDL file or formula that cannot be read or does not fit its domain."""


class GardenError(InputError):
    """A garden file that is missing, malformed or inconsistent."""


class AppDefinitionError(InputError):
    """An Agent Planning Program definition that does not validate."""


class KnowledgeError(InputError):
    """A knowledge-base update or query that the KB refuses."""


class RequestError(InputError):
    """A service request that a node refuses (a path outside its data_path, a command line)."""


class PlannerError(FarmbotRosplanError):
    """A planner that cannot be run (not installed, bad command)."""


# The reasons of a broker or device fault (farmbot.client's DeviceError messages use them),
# as opposed to a refusal by the device: a replan after one of these first waits (backs off)
# for the broker or the device to come back.
NOT_CONNECTED = "not connected to the FarmBot broker"
CONNECTION_LOST = "connection to the broker lost"
NO_REPLY = "sent no reply to"
NOT_PUBLISHED = "could not publish"
FAULT_PHRASES = (NOT_CONNECTED, CONNECTION_LOST, NO_REPLY, NOT_PUBLISHED)


#: in an action's failure reason: the device was emergency-stopped (locked); the run stops
E_STOP = "e-stop:"


def is_estop(reason: str) -> bool:
    """Whether ``reason`` (an action's failure) says the device is emergency-stopped."""
    return E_STOP in reason


def is_fault(reason: str) -> bool:
    """Whether ``reason`` (an action's failure) is a broker or device fault."""
    return any(phrase in reason for phrase in FAULT_PHRASES)


class DeviceError(FarmbotRosplanError):
    """The FarmBot (real or simulated) failed, refused or did not answer."""
