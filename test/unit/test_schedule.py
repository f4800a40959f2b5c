"""Schedules (app/schedule.py), their loading (app/loader.py) and the calendar (app/calendar.py)."""
from datetime import datetime, timedelta

import pytest

from farmbot_rosplan.app.loader import load_program
from farmbot_rosplan.app.schedule import Schedule, parse_duration
from farmbot_rosplan.errors import AppDefinitionError


def at(text: str) -> datetime:
    return datetime.fromisoformat(text)


def program(**schedule):
    t = {"name": "check", "StartState": "p0", "EndState": "p0", "AchievementGoals": []}
    if schedule:
        t["Schedule"] = schedule
    return {"States": ["p0"], "Transitions": [{"name": "other", "StartState": "p0", "EndState": "p0"}, t]}


def error_of(**schedule) -> str:
    with pytest.raises(AppDefinitionError) as info:
        load_program(program(**schedule))
    return str(info.value)


# ---------------------------------------------------------------- the fields, checked when loaded

def test_a_transition_without_a_schedule_loads_as_before():
    p = load_program(program())
    assert p.transitions[1].schedule is None
    assert "Schedule" not in p.transitions[1].to_json()      # the store's program digest is unchanged


def test_farmbot_fields_load_and_round_trip():
    p = load_program(program(start_time="2026-06-01T07:00:00+02:00", repeat=12, time_unit="hourly",
                             end_time="2026-06-08T07:00:00+02:00", window="PT1H", timezone="Europe/Berlin"))
    s = p.transitions[1].schedule
    assert (s.repeat, s.time_unit, s.window, s.timezone) == (12, "hourly", timedelta(hours=1), "Europe/Berlin")
    assert s.start_time == at("2026-06-01T05:00:00+00:00")
    assert load_program(p.to_json()) == p


@pytest.mark.parametrize("fields, wrong", [
    ({"start_time": "2026-06-01T07:00:00+02:00", "time_unit": "fortnightly"}, "time_unit (transition 'check'): unknown 'fortnightly'"),
    ({"start_time": "2026-06-01T07:00:00+02:00", "time_unit": "daily", "end_time": "2026-05-31T07:00:00+02:00"},
     "end_time (transition 'check'): 2026-05-31T07:00:00+02:00 is before start_time"),
    ({"start_time": "2026-06-01T07:00:00", "timezone": "Europe/Atlantis"}, "timezone (transition 'check'): unknown timezone 'Europe/Atlantis'"),
    ({"start_time": "2026-06-01T07:00:00+02:00", "time_unit": "daily", "repeat": 0}, "repeat (transition 'check'): must be a whole number >= 1, not 0"),
    ({"start_time": "2026-06-01T07:00:00+02:00", "time_unit": "daily", "repeat": -3}, "repeat (transition 'check'): must be a whole number >= 1"),
    ({"start_time": "2026-06-01T07:00:00+02:00", "time_unit": "daily", "repeat": 1.5}, "repeat (transition 'check'): must be a whole number"),
    ({"start_time": "1 June 2026, 7 am"}, "start_time (transition 'check'): not an ISO 8601 time"),
    ({"start_time": "2026-06-01T07:00:00"}, "start_time (transition 'check'): '2026-06-01T07:00:00' has no offset"),
    ({"start_time": 1780290000}, "start_time (transition 'check'): must be ISO 8601 text"),
    ({"time_unit": "daily"}, "start_time (transition 'check'): required"),
    ({"start_time": "2026-06-01T07:00:00+02:00", "window": "P1M"}, "window (transition 'check'): not an ISO 8601 duration"),
    ({"start_time": "2026-06-01T07:00:00+02:00", "window": "PT0S"}, "window (transition 'check'): must be longer than zero"),
    ({"start_time": "2026-06-01T07:00:00+02:00", "every": 3}, "Schedule (transition 'check'): unknown key(s) 'every'"),
])
def test_a_wrong_field_is_refused_with_the_transition_and_the_field(fields, wrong):
    msg = error_of(**fields)
    assert "$.Transitions[1].Schedule." in msg or "$.Transitions[1].Schedule (" in msg
    assert wrong in msg
    assert "transition 'check'" in msg


def test_every_wrong_field_is_reported_at_once():
    msg = error_of(start_time="2026-06-01T07:00:00+02:00", time_unit="hourlyy", repeat=0,
                   end_time="2026-05-01T00:00:00+02:00", timezone="Mars/Olympus")
    assert "4 error(s)" in msg
    for field in ("time_unit", "repeat", "end_time", "timezone"):
        assert f"$.Transitions[1].Schedule.{field} (transition 'check')" in msg


def test_a_schedule_that_is_not_an_object():
    data = program()
    data["Transitions"][1]["Schedule"] = "daily"
    with pytest.raises(AppDefinitionError, match=r"Schedule \(transition 'check'\): must be an object"):
        load_program(data)


def test_the_dataclass_checks_itself_when_built_in_code():
    with pytest.raises(AppDefinitionError, match="time_unit"):
        Schedule(at("2026-06-01T07:00:00+02:00"), "sometimes")
    with pytest.raises(AppDefinitionError, match="repeat"):
        Schedule(at("2026-06-01T07:00:00+02:00"), "daily", 0)
    with pytest.raises(AppDefinitionError, match="end_time"):
        Schedule(at("2026-06-01T07:00:00+02:00"), "daily", 1, at("2026-06-01T06:59:00+02:00"))
    with pytest.raises(AppDefinitionError, match="start_time"):
        Schedule(datetime(2026, 6, 1, 7))
    with pytest.raises(AppDefinitionError, match="timezone"):
        Schedule(at("2026-06-01T07:00:00+02:00"), timezone="Nowhere/Else")


def test_durations():
    assert parse_duration("PT30M") == timedelta(minutes=30)
    assert parse_duration("P1DT2H") == timedelta(days=1, hours=2)
    assert parse_duration("P2W") == timedelta(weeks=2)
    for bad in ("PT", "P", "30m", "P1Y", "PT1H30"):
        with pytest.raises(ValueError):
            parse_duration(bad)


# ---------------------------------------------------------------- the repeats

def local_times(schedule, n):
    return [schedule.local(schedule.occurrence(k)).isoformat() for k in range(n)]


def test_monthly_follows_the_calendar_and_clamps_to_the_month_end():
    s = Schedule(at("2026-01-31T07:00:00+01:00"), "monthly", timezone="Europe/Berlin")
    # counted from the start, not step by step: Feb 28, then Mar 31 again (FarmBot OS adds 30 days)
    assert local_times(s, 4) == ["2026-01-31T07:00:00+01:00", "2026-02-28T07:00:00+01:00",
                                 "2026-03-31T07:00:00+02:00", "2026-04-30T07:00:00+02:00"]
    leap = Schedule(at("2028-02-29T07:00:00+01:00"), "yearly", timezone="Europe/Berlin")
    assert local_times(leap, 2) == ["2028-02-29T07:00:00+01:00", "2029-02-28T07:00:00+01:00"]


def test_daily_keeps_the_time_of_day_across_dst_hourly_counts_elapsed_time():
    daily = Schedule(at("2026-03-28T07:00:00+01:00"), "daily", timezone="Europe/Berlin")
    assert local_times(daily, 3) == ["2026-03-28T07:00:00+01:00", "2026-03-29T07:00:00+02:00",
                                     "2026-03-30T07:00:00+02:00"]
    hourly = Schedule(at("2026-03-28T19:00:00+01:00"), "hourly", 12, timezone="Europe/Berlin")
    assert local_times(hourly, 3) == ["2026-03-28T19:00:00+01:00", "2026-03-29T08:00:00+02:00",
                                      "2026-03-29T20:00:00+02:00"]
    # a time of day the DST change skips is taken an hour later, that day only
    gap = Schedule(at("2026-03-28T02:30:00+01:00"), "daily", timezone="Europe/Berlin")
    assert local_times(gap, 3) == ["2026-03-28T02:30:00+01:00", "2026-03-29T03:30:00+02:00",
                                   "2026-03-30T02:30:00+02:00"]


def test_a_fixed_offset_has_no_dst():
    s = Schedule(at("2026-03-28T07:00:00+01:00"), "daily")
    assert local_times(s, 2) == ["2026-03-28T07:00:00+01:00", "2026-03-29T07:00:00+01:00"]


def test_lookups_around_the_end_and_a_one_off():
    s = Schedule(at("2026-06-01T07:00:00+02:00"), "hourly", 12, end_time=at("2026-06-02T07:00:00+02:00"))
    assert s.at_or_before(at("2026-06-01T06:59:59+02:00")) is None
    assert s.at_or_before(at("2026-06-01T19:00:00+02:00")) == at("2026-06-01T19:00:00+02:00")
    assert s.after(at("2026-06-01T19:00:00+02:00")) == at("2026-06-02T07:00:00+02:00")   # the end is inclusive
    assert s.after(at("2026-06-02T07:00:00+02:00")) is None
    assert s.at_or_before(at("2030-01-01T00:00:00+00:00")) == at("2026-06-02T07:00:00+02:00")
    assert list(s.between(at("2026-06-01T07:00:00+02:00"), at("2027-01-01T00:00:00+00:00"))) == \
        [at("2026-06-01T19:00:00+02:00"), at("2026-06-02T07:00:00+02:00")]
    once = Schedule(at("2026-06-01T05:00:00+02:00"))
    assert once.occurrence(1) is None and once.after(at("2026-06-01T05:00:00+02:00")) is None
    assert once.at_or_before(at("2027-01-01T00:00:00+00:00")) == at("2026-06-01T05:00:00+02:00")


def test_a_lookup_far_from_the_start_is_exact():
    s = Schedule(at("2026-01-31T07:00:00+01:00"), "minutely", 7)
    t = at("2031-05-17T13:45:12+00:00")
    k = s.index_at_or_before(t)
    assert s.occurrence(k) <= t < s.occurrence(k + 1)
    m = Schedule(at("2026-01-31T07:00:00+01:00"), "monthly", 5, timezone="Europe/Berlin")
    k = m.index_at_or_before(t)
    assert m.occurrence(k) <= t < m.occurrence(k + 1)
