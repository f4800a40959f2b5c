"""The package's exceptions: one base, and errors that say where."""
from __future__ import annotations

from typing import Optional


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


class PlannerError(FarmbotRosplanError):
    """A planner that cannot be run (not installed, bad command)."""


class DeviceError(FarmbotRosplanError):
    """The FarmBot (real or simulated) failed, refused or did not answer."""
