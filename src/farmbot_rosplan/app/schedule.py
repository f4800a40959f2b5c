"""A transition's schedule, in FarmBot's farm-event fields (docs/calendar.md).

    "Schedule": {"start_time": "2026-06-01T07:00:00+02:00", "repeat": 12, "time_unit": "hourly",
                 "end_time": "2026-06-08T07:00:00+02:00", "window": "PT1H", "timezone": "Europe/Berlin"}

``start_time``, ``end_time``, ``repeat`` and ``time_unit`` are FarmBot's (``time_unit`` one of
never, minutely, hourly, daily, weekly, monthly, yearly); ``window`` (an ISO 8601 duration) is how
late a run may still start, after which a missed run is dropped; ``timezone`` (an IANA name) is the
garden's, in which daily and longer repeats keep their time of day.

How the repeats are counted (FarmBot OS adds a fixed number of seconds: a month is 30 days, a
year 365, a day 86,400 s, so 07:00 becomes 06:00 after a DST change):

- minutely and hourly add elapsed time (every 12 hours is every 43,200 s, across DST too);
- daily and weekly keep the wall-clock time of day in the zone (07:00 stays 07:00); a time that
  does not exist on a day (the hour skipped by DST) is taken at the offset before the change,
  i.e. an hour later; an ambiguous one (the hour repeated) is its first occurrence;
- monthly and yearly are dateutil's ``relativedelta`` from the start (not step by step), so
  Jan 31 + 1 month is Feb 28 (29), + 2 months Mar 31: the day is clamped to the month's end.

Every occurrence is counted from ``start_time`` (the k-th is ``start + k * repeat units``), so
nothing drifts; ``end_time`` is inclusive. All values are aware datetimes; comparisons are in UTC.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from datetime import datetime, timedelta, timezone as _tz
from typing import Callable, Iterator, List, Mapping, Optional
from zoneinfo import ZoneInfo, ZoneInfoNotFoundError

from dateutil.relativedelta import relativedelta

from ..errors import AppDefinitionError, InputError, clip
from ..params import ParamError

#: FarmBot's units (Farmbot-Web-App FarmEvent::UNITS_OF_TIME), in its order
TIME_UNITS = ("never", "minutely", "hourly", "daily", "weekly", "monthly", "yearly")
SCHEDULE_KEYS = ("start_time", "end_time", "repeat", "time_unit", "window", "timezone")

_ELAPSED = {"minutely": timedelta(minutes=1), "hourly": timedelta(hours=1)}
_DAYS = {"daily": 1, "weekly": 7}
_MONTHS = {"monthly": 1, "yearly": 12}
#: mean unit lengths, seconds: only to guess an occurrence's index before stepping to it exactly
_MEAN_SECONDS = {"minutely": 60, "hourly": 3600, "daily": 86400, "weekly": 7 * 86400,
                 "monthly": 30.436875 * 86400, "yearly": 365.2425 * 86400}
_DURATION = re.compile(r"P(?:(?P<w>\d+)W)?(?:(?P<d>\d+)D)?"
                       r"(?:T(?=\d)(?:(?P<h>\d+)H)?(?:(?P<m>\d+)M)?(?:(?P<s>\d+(?:\.\d+)?)S)?)?")


def utc(dt: datetime) -> datetime:
    """An aware datetime in UTC (the one frame occurrences are compared in)."""
    if not isinstance(dt, datetime) or dt.utcoffset() is None:
        raise InputError(f"not a time with a timezone offset: {clip(repr(dt), 80)}")
    return dt.astimezone(_tz.utc)


def parse_duration(text: str) -> timedelta:
    """An ISO 8601 duration of weeks, days, hours, minutes and seconds (``PT30M``, ``P1DT2H``);
    months and years are refused (their length depends on the date)."""
    m = _DURATION.fullmatch(text.strip().upper()) if isinstance(text, str) else None
    if m is None or not any(m.groupdict().values()):
        raise ValueError(f"not an ISO 8601 duration like PT30M, PT2H or P1D: {clip(repr(text), 60)}")
    g = {k: float(v) if v else 0.0 for k, v in m.groupdict().items()}
    return timedelta(weeks=g["w"], days=g["d"], hours=g["h"], minutes=g["m"], seconds=g["s"])


def format_duration(d: timedelta) -> str:
    """The ISO 8601 text of a duration (the inverse of parse_duration)."""
    seconds = d.total_seconds()
    days, rest = divmod(seconds, 86400)
    hours, rest = divmod(rest, 3600)
    minutes, secs = divmod(rest, 60)
    out = "P" + (f"{int(days)}D" if days else "")
    clock = (f"{int(hours)}H" if hours else "") + (f"{int(minutes)}M" if minutes else "") + \
        (f"{secs:g}S" if secs else "")
    return out + ("T" + clock if clock else "") if (days or clock) else "PT0S"


def zone_of(name: str):
    """The ZoneInfo of an IANA name; ValueError naming it when this machine does not know it."""
    try:
        return ZoneInfo(name)
    except (ZoneInfoNotFoundError, ValueError, TypeError):
        raise ValueError(f"unknown timezone {clip(repr(name), 60)} (this machine's tz database "
                         f"has no such zone; e.g. Europe/Berlin, UTC)") from None


@dataclass(frozen=True)
class StartTime:
    """The garden's clock at start (farm.launch ``start_time:=``): ISO 8601 with an offset
    (``2026-06-01T05:00:00+02:00``, ``...Z``); "" = now. Parses to the text itself (or "")."""

    expected: str = "ISO 8601 with an offset, e.g. 2026-06-01T05:00:00+02:00 (\"\" = now)"

    def __call__(self, value, name: str = "value") -> str:
        text = "" if value is None else str(value).strip()
        if text == "":
            return ""
        try:
            at = datetime.fromisoformat(text[:-1] + "+00:00" if text.endswith(("Z", "z")) else text)
        except ValueError:
            raise ParamError(name, value, self.expected) from None
        if at.utcoffset() is None:
            raise ParamError(name, value, self.expected + "; this one has no offset")
        return text

    @staticmethod
    def at(text: str, now: Callable[[], datetime]) -> datetime:
        """The aware datetime of a parsed value ("" = ``now()``)."""
        if not text:
            return now()
        return datetime.fromisoformat(text[:-1] + "+00:00" if text.endswith(("Z", "z")) else text)


START_TIME = StartTime()


@dataclass(frozen=True)
class Schedule:
    """When a transition is due: FarmBot's farm-event fields, checked when built.

    ``start_time``/``end_time`` are aware datetimes; ``timezone`` "" means the start time's own
    offset (fixed, no DST). ``window`` None: a missed run is run once, late; else it is dropped
    once it is later than this."""

    start_time: datetime
    time_unit: str = "never"
    repeat: int = 1
    end_time: Optional[datetime] = None
    window: Optional[timedelta] = None
    timezone: str = ""

    def __post_init__(self):
        if self.time_unit not in TIME_UNITS:
            raise AppDefinitionError(f"time_unit: unknown {clip(repr(self.time_unit), 40)}; FarmBot's are "
                                     f"{', '.join(TIME_UNITS)}")
        if isinstance(self.repeat, bool) or not isinstance(self.repeat, int) or self.repeat < 1:
            raise AppDefinitionError(f"repeat: must be a whole number >= 1, not {clip(repr(self.repeat), 40)}")
        for field in ("start_time", "end_time"):
            value = getattr(self, field)
            if (value is not None or field == "start_time") and \
                    (not isinstance(value, datetime) or value.utcoffset() is None):
                raise AppDefinitionError(f"{field}: needs a timezone offset or a timezone name")
        if self.end_time is not None and utc(self.end_time) < utc(self.start_time):
            raise AppDefinitionError(f"end_time: {self.end_time.isoformat()} is before start_time "
                                     f"{self.start_time.isoformat()}")
        if self.window is not None and self.window <= timedelta(0):
            raise AppDefinitionError("window: must be longer than zero")
        if self.timezone:
            try:
                zone_of(self.timezone)
            except ValueError as err:
                raise AppDefinitionError(f"timezone: {err}") from None

    # ------------------------------------------------------------ reading and writing

    @classmethod
    def from_json(cls, data, where: str, errors: List[str], transition: str = "") -> Optional["Schedule"]:
        """The schedule of a transition's ``"Schedule"`` object, or None after adding one error per
        wrong field to ``errors``, each naming its JSON path (``where`` + the field) and the transition."""
        named = f" (transition {clip(repr(transition), 80)})" if transition else ""

        def bad(field: str, reason: str) -> None:
            errors.append(f"{where}{'.' + field if field else ''}{named}: {reason}")

        if not isinstance(data, Mapping):
            bad("", "must be an object with start_time, repeat, time_unit (FarmBot's fields)")
            return None
        before = len(errors)
        unknown = sorted(set(map(str, data)) - set(SCHEDULE_KEYS))
        if unknown:
            bad("", f"unknown key(s) {clip(', '.join(map(repr, unknown)), 200)}; "
                    f"expected {', '.join(SCHEDULE_KEYS)}")
        zone = None
        tzname = data.get("timezone", "")
        if not isinstance(tzname, str):
            bad("timezone", "must be an IANA timezone name (a string)")
            tzname = ""
        elif tzname:
            try:
                zone = zone_of(tzname)
            except ValueError as err:
                bad("timezone", str(err))
        times = {}
        for key in ("start_time", "end_time"):
            text = data.get(key)
            if text is None:
                if key == "start_time":
                    bad("start_time", "required (ISO 8601, e.g. 2026-06-01T07:00:00+02:00)")
                continue
            times[key] = _parse_time(text, zone, bool(tzname), lambda reason, key=key: bad(key, reason))
        unit = data.get("time_unit", "never")
        if unit not in TIME_UNITS:
            bad("time_unit", f"unknown {clip(repr(unit), 40)}; FarmBot's are {', '.join(TIME_UNITS)}")
        repeat = data.get("repeat", 1)
        if isinstance(repeat, bool) or not isinstance(repeat, int) or repeat < 1:
            bad("repeat", f"must be a whole number >= 1, not {json_text(repeat)}")
        window = None
        if data.get("window") is not None:
            try:
                window = parse_duration(data["window"])
                if window <= timedelta(0):
                    bad("window", "must be longer than zero")
            except ValueError as err:
                bad("window", str(err))
        start, end = times.get("start_time"), times.get("end_time")
        if start is not None and end is not None and end < start:
            bad("end_time", f"{data['end_time']} is before start_time {data['start_time']}")
        if len(errors) > before:
            return None
        return cls(start, unit, repeat, end, window, tzname)

    def to_json(self) -> dict:
        out = {"start_time": self.local(self.start_time).isoformat(), "repeat": self.repeat,
               "time_unit": self.time_unit}
        if self.end_time is not None:
            out["end_time"] = self.local(self.end_time).isoformat()
        if self.window is not None:
            out["window"] = format_duration(self.window)
        if self.timezone:
            out["timezone"] = self.timezone
        return out

    # ------------------------------------------------------------ the calendar

    @property
    def zone(self):
        """The timezone daily and longer repeats keep their time of day in."""
        return zone_of(self.timezone) if self.timezone else self.start_time.tzinfo

    def local(self, dt: datetime) -> datetime:
        """``dt`` in the schedule's timezone (for logs, records and the view)."""
        return dt.astimezone(self.zone)

    @property
    def repeats(self) -> bool:
        return self.time_unit != "never"

    def occurrence(self, k: int) -> Optional[datetime]:
        """The k-th due time (k >= 0), in UTC; None past the end (or k > 0 for a one-off)."""
        if k < 0 or (k > 0 and not self.repeats):
            return None
        n = k * self.repeat
        unit = self.time_unit
        if k == 0 or unit in _ELAPSED:
            at = utc(self.start_time) + n * _ELAPSED.get(unit, timedelta(0))
        else:
            wall = self.local(self.start_time).replace(tzinfo=None)
            step = timedelta(days=n * _DAYS[unit]) if unit in _DAYS else relativedelta(months=n * _MONTHS[unit])
            wall = wall + step
            # fold=0: a skipped wall time maps to the offset before the change (an hour later)
            at = utc(wall.replace(tzinfo=self.zone, fold=0))
        if self.end_time is not None and at > utc(self.end_time):
            return None
        return at

    def index_at_or_before(self, t: datetime) -> Optional[int]:
        """The index of the last occurrence at or before ``t``; None if there is none."""
        t = utc(t)
        start = utc(self.start_time)
        if t < start:
            return None
        if not self.repeats:
            return 0
        if self.end_time is not None and t > utc(self.end_time):
            t = utc(self.end_time)
        k = max(0, int((t - start).total_seconds() // (_MEAN_SECONDS[self.time_unit] * self.repeat)))
        while k > 0 and (self.occurrence(k) is None or self.occurrence(k) > t):
            k -= 1
        while True:
            nxt = self.occurrence(k + 1)
            if nxt is None or nxt > t:
                return k
            k += 1

    def at_or_before(self, t: datetime) -> Optional[datetime]:
        k = self.index_at_or_before(t)
        return None if k is None else self.occurrence(k)

    def after(self, t: datetime) -> Optional[datetime]:
        """The first due time strictly after ``t``; None when there is no more."""
        k = self.index_at_or_before(t)
        return self.occurrence(0 if k is None else k + 1)

    def between(self, lo: datetime, hi: datetime) -> Iterator[datetime]:
        """The due times in (lo, hi], in order."""
        k = self.index_at_or_before(lo)
        k = 0 if k is None else k + 1
        hi = utc(hi)
        while True:
            at = self.occurrence(k)
            if at is None or at > hi:
                return
            yield at
            k += 1

    def from_(self, t: datetime) -> Iterator[datetime]:
        """The due times strictly after ``t``, in order, without end for an endless repeat."""
        k = self.index_at_or_before(t)
        k = 0 if k is None else k + 1
        while True:
            at = self.occurrence(k)
            if at is None:
                return
            yield at
            k += 1


def _parse_time(text, zone, named: bool, bad: Callable[[str], None]) -> Optional[datetime]:
    if not isinstance(text, str):
        bad(f"must be ISO 8601 text (e.g. 2026-06-01T07:00:00+02:00), not {json_text(text)}")
        return None
    try:
        # 3.11's fromisoformat reads ISO 8601 (a trailing Z too)
        value = datetime.fromisoformat(text.strip())
    except ValueError:
        bad(f"not an ISO 8601 time: {clip(repr(text), 60)} (e.g. 2026-06-01T07:00:00+02:00)")
        return None
    if value.tzinfo is None:
        if zone is None:
            if not named:     # a bad timezone name was reported already
                bad(f"{clip(repr(text), 60)} has no offset: add one (+02:00) or a 'timezone'")
            return None
        return value.replace(tzinfo=zone)
    return value.astimezone(zone) if zone is not None else value


def json_text(value) -> str:
    return clip(repr(value), 60)

