"""The package's exceptions: one base, and errors that say where."""
from __future__ import annotations

from typing import Optional


#: The most characters of client or device text that an error or a log line echoes.
CLIP_LIMIT = 200


def clip(text: object, limit: int = CLIP_LIMIT) -> str:
    """``str(text)`` cut to ``limit`` characters, with the full
    length said: names and messages from clients and devices are echoed in
    replies and logs, and a 1 MB name must not become a 1 MB reply."""
    text = str(text)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


class FarmbotRosplanError(Exception):
    """Base of every error this package raises on purpose."""


class InputError(FarmbotRosplanError):
    """Bad input from a user or a client: a file, a request, a message.

    ``str(err)`` reads ``file:line: reason`` (or ``file: reason``) so a CLI can
    print it as one line.
    """

    def __init__(self, reason: str, source: Optional[str] = None, line: Optional[int] = None):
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


class DeviceError(FarmbotRosplanError):
    """The FarmBot (real or simulated) failed, refused or did not answer."""
