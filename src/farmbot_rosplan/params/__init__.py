"""One parser per parameter value: the nodes read their ``~`` parameters with these,
and ``farm.launch``'s check (``farmbot_rosplan.launchcheck``) parses the launch's
arguments with the same ones before any node starts, so a value that one node
would refuse is refused at once, naming the argument.

>>> TIME_SCALE("event"), Int(minimum=0)("3"), BOOL("True")
(inf, 3, True)

A parser takes what roslaunch hands over (a string from the command line, or the
int/float/bool a ``<param value=...>`` became) and returns the typed value, or
raises ParamError naming the parameter and saying what would work. Leaf package:
it imports nothing of farmbot_rosplan but ``errors``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Dict, Optional, Sequence, Tuple

from farmbot_rosplan.errors import InputError, clip

_TRUE = ("1", "true", "yes", "on")
_FALSE = ("0", "false", "no", "off")
#: the words a time scale may be instead of a number: event time (the device's clock
#: advances by each command's duration)
EVENT_TIME_WORDS = ("inf", "infinite", "event")


class ParamError(InputError, ValueError):
    """A parameter value no reader of it accepts; ``str()`` is ``NAME: what is wrong``
    (a ValueError too, so argparse ``type=`` reports it as a bad value)."""

    def __init__(self, name: str, value: Any, expected: str):
        self.name = name
        self.value = value
        self.expected = expected
        shown = repr(clip(value, 80)) if isinstance(value, str) else clip(value, 80)
        super().__init__("not set (it is required)" if value is None else f"{shown} is not {expected}", source=name)


@dataclass(frozen=True)
class Bool:
    """true/false (also yes/no, on/off, 1/0, any case)."""

    expected: str = "a boolean (true or false)"

    def __call__(self, value: Any, name: str = "value") -> bool:
        if isinstance(value, bool):
            return value
        if isinstance(value, int) and value in (0, 1):
            return bool(value)
        text = str(value).strip().lower()
        if text in _TRUE:
            return True
        if text in _FALSE:
            return False
        raise ParamError(name, value, self.expected)


@dataclass(frozen=True)
class Int:
    minimum: Optional[int] = None

    @property
    def expected(self) -> str:
        return "an integer" + (f" >= {self.minimum}" if self.minimum is not None else "")

    def __call__(self, value: Any, name: str = "value") -> int:
        if isinstance(value, bool):
            raise ParamError(name, value, self.expected)
        if isinstance(value, float) and value.is_integer():
            value = int(value)           # roslaunch makes "2.0" a float
        try:
            number = int(str(value).strip()) if not isinstance(value, int) else value
        except ValueError:
            raise ParamError(name, value, self.expected) from None
        if self.minimum is not None and number < self.minimum:
            raise ParamError(name, value, self.expected)
        return number


@dataclass(frozen=True)
class Float:
    """A number, finite unless ``finite`` is false; ``minimum`` inclusive, ``above`` exclusive."""

    minimum: Optional[float] = None
    above: Optional[float] = None
    maximum: Optional[float] = None
    finite: bool = True

    @property
    def expected(self) -> str:
        bound = [f">= {self.minimum:g}" if self.minimum is not None else "",
                 f"> {self.above:g}" if self.above is not None else "",
                 f"<= {self.maximum:g}" if self.maximum is not None else ""]
        return " ".join(["a number"] + [b for b in bound if b])

    def __call__(self, value: Any, name: str = "value") -> float:
        if isinstance(value, bool):
            raise ParamError(name, value, self.expected)
        try:
            number = float(str(value).strip())
        except ValueError:
            raise ParamError(name, value, self.expected) from None
        if math.isnan(number) or (self.finite and math.isinf(number)) \
                or (self.minimum is not None and number < self.minimum) \
                or (self.above is not None and number <= self.above) \
                or (self.maximum is not None and number > self.maximum):
            raise ParamError(name, value, self.expected)
        return number


@dataclass(frozen=True)
class TimeScale:
    """The simulated device's time scale: ``inf``/``event`` = event time, a number > 0 =
    that many times faster than real time (1 = real time)."""

    expected: str = "a time scale (inf or event = event time, or a number > 0)"

    def __call__(self, value: Any, name: str = "time_scale") -> float:
        if str(value).strip().lower() in EVENT_TIME_WORDS:
            return math.inf
        try:
            number = float(str(value).strip())
        except ValueError:
            raise ParamError(name, value, self.expected) from None
        if math.isnan(number) or number <= 0:
            raise ParamError(name, value, self.expected)
        return number


@dataclass(frozen=True)
class Text:
    def __call__(self, value: Any, name: str = "value") -> str:
        return "" if value is None else str(value)


@dataclass(frozen=True)
class Names:
    """A list of names, or one comma-separated string of them, as a tuple (blank ones left out;
    lower-cased when ``lower``): a node's ``~action_names``, ``~fail_on``."""

    lower: bool = True
    expected: str = "a list of names or a comma-separated string"

    def __call__(self, value: Any, name: str = "value") -> tuple:
        if isinstance(value, str):
            value = value.split(",")
        if not isinstance(value, (list, tuple)):
            raise ParamError(name, value, self.expected)
        return tuple(str(v).strip().lower() if self.lower else str(v).strip() for v in value if str(v).strip())


#: The planner's time limit (seconds) when none is given, for every node and launch file
#: (the thesis's limit on the small garden); the launch files leave it to the nodes.
PLANNER_TIME_LIMIT = 5.0
#: farm.launch's limit, when none is given, on a domain whose planner needs more: the numeric domains
#: (ENHSP's JVM start and grounding took 2-6 s per transition of the small garden at the whole
#: domain, up to 14 s at a load average over 7; at task level a watering of the large garden on the
#: processes domain took Kairos and ENHSP up to 20 s; issue 21)
DOMAIN_TIME_LIMITS = {"numeric": 30.0, "processes": 30.0}

BOOL = Bool()
TIME_SCALE = TimeScale()
TEXT = Text()
#: a count of transitions, replans, ...: 0 and up
COUNT = Int(minimum=0)
#: a TCP port; 0 = a free one, or (a client) the port the mqtt_broker node published
PORT = Int(minimum=0)
#: seconds that may be zero (a grace, a wait)
SECONDS = Float(minimum=0.0)
#: seconds that must be more than zero (a planner's time limit, a timeout)
POSITIVE_SECONDS = Float(above=0.0)


@dataclass(frozen=True)
class Param:
    """One parameter of a node: its name (without ``~``), default, parser and meaning.
    ``default`` None = required."""

    name: str
    default: Any
    parse: Callable[[Any, str], Any]
    doc: str = ""


#: the farm store's parameters, in every node that keeps part of the farm in it (the KB, the
#: simulator, the action interface, the APP controller): "" = no store; resume: go on from it
STORE: Tuple[Param, ...] = (Param("state_db", "", TEXT, "the farm store (\"\" = none)"),
                            Param("resume", False, BOOL, "go on from the stored state"))


def read_params(specs: Sequence[Param], get: Callable[[str, Any], Any]) -> Dict[str, Any]:
    """Every parameter of ``specs`` read with ``get(name, default)`` and parsed; ParamError
    names the first bad one (a required one that is unset included)."""
    values = {}
    for spec in specs:
        raw = get(spec.name, spec.default)
        if raw is None:
            if spec.default is not None:
                values[spec.name] = spec.default
                continue
            raise ParamError(spec.name, None, "set")
        values[spec.name] = spec.parse(raw, spec.name)
    return values


def read_config(cls: Callable[..., Any], specs: Sequence[Param], get: Callable[[str, Any], Any], **extra: Any) -> Any:
    """A node's frozen config: ``cls(**values, **extra)`` of ``read_params(specs, get)``, so the
    table's names are the config's fields (``extra``: fields that are not parameters)."""
    return cls(**read_params(specs, get), **extra)


def parse_time_scale(text: Any) -> float:
    """``TIME_SCALE`` as a plain function (argparse ``type=``)."""
    return TIME_SCALE(text)


__all__ = ["BOOL", "Bool", "COUNT", "DOMAIN_TIME_LIMITS", "EVENT_TIME_WORDS", "Float", "Int", "Names", "PLANNER_TIME_LIMIT",
           "PORT", "POSITIVE_SECONDS", "Param", "ParamError", "SECONDS", "STORE", "TEXT", "TIME_SCALE", "Text", "TimeScale",
           "parse_time_scale", "read_config", "read_params"]
