"""Schedules (app/schedule.py), their loading (app/loader.py) and the calendar (app/calendar.py)."""
from datetime import datetime, timedelta
from zoneinfo import ZoneInfo

import pytest

from farmbot_rosplan.app.calendar import BY_HAND, FOLLOW_UP, SCHEDULED, Calendar, CalendarState
from farmbot_rosplan.app.loader import load_program
from farmbot_rosplan.app.schedule import Schedule, parse_duration
from farmbot_rosplan.app.template import instantiate, load_template
from farmbot_rosplan.errors import AppDefinitionError
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.paths import APPS_DIR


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
    assert p.transitions[1].schedules == ()
    assert "Schedule" not in p.transitions[1].to_json()      # the store's program digest is unchanged


def test_farmbot_fields_load_and_round_trip():
    p = load_program(program(start_time="2026-06-01T07:00:00+02:00", repeat=12, time_unit="hourly",
                             end_time="2026-06-08T07:00:00+02:00", window="PT1H", timezone="Europe/Berlin"))
    (s,) = p.transitions[1].schedules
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


def test_several_schedules_like_several_farm_events_of_one_sequence():
    data = program()
    data["Transitions"][1]["Schedule"] = [
        {"start_time": "2026-03-28T07:00:00", "time_unit": "daily", "timezone": "Europe/Berlin"},
        {"start_time": "2026-03-28T19:00:00", "time_unit": "daily", "timezone": "Europe/Berlin"}]
    p = load_program(data)
    assert len(p.transitions[1].schedules) == 2 and load_program(p.to_json()) == p
    # 07:00 and 19:00 on both sides of the change to summer time (every 12 hours would shift)
    cal = Calendar(p, at("2026-03-28T00:00:00+01:00"))
    assert [cal.show("check", t) for t, _ in cal.upcoming(at("2026-03-28T00:00:00+01:00"), 4)] == [
        "2026-03-28T07:00:00+01:00", "2026-03-28T19:00:00+01:00", "2026-03-29T07:00:00+02:00",
        "2026-03-29T19:00:00+02:00"]
    data["Transitions"][1]["Schedule"][1]["time_unit"] = "nightly"
    assert "$.Transitions[1].Schedule[1].time_unit (transition 'check'): unknown 'nightly'" in \
        error_of_data(data)
    data["Transitions"][1]["Schedule"] = []
    assert "$.Transitions[1].Schedule (transition 'check'): an empty list" in error_of_data(data)


def error_of_data(data) -> str:
    with pytest.raises(AppDefinitionError) as info:
        load_program(data)
    return str(info.value)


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
    with pytest.raises(AppDefinitionError, match="start_time"):
        Schedule(None)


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


# ---------------------------------------------------------------- the calendar

BERLIN = ZoneInfo("Europe/Berlin")
#: simulated durations of the example's transitions (the fake device)
DURATION = {"d0": timedelta(minutes=90), "d1": timedelta(minutes=20), "d2": timedelta(minutes=25),
            "d3": timedelta(minutes=20), "d4": timedelta(minutes=30)}


def daily_example():
    data = instantiate(load_template(APPS_DIR / "thesis_daily.json"), load_garden("small"))
    return load_program(data)


def berlin(day, hour, minute=0):
    return datetime(2026, 6, day, hour, minute, tzinfo=BERLIN)


class Farm:
    """The controller's side of the calendar, with a fake clock that jumps to the next due time
    and a toy KB in which a run makes its achievement goals true."""

    def __init__(self, program, now, calendar_state=None, app_state=None, history=None, facts=None):
        self.program = program
        self.now = now
        self.calendar = Calendar(program, now, calendar_state)
        self.state = app_state or program.initial_state
        self.history = dict(history or {t.name: 0 for t in program.transitions})
        self.facts = set(facts) if facts is not None else {str(p) for p in program.transition("d0").guards}
        self.runs = []         # (name, kind, due, started, ended, missed)
        self.dropped = []

    def false_of(self, props):
        return [p for p in props if str(p) not in self.facts]

    def realize(self, transition, kind, due=None, missed=()):
        started = self.now
        self.now += DURATION[transition.name]
        self.facts |= {str(p) for p in transition.achievement}
        self.state = transition.end
        self.runs.append((transition.name, kind, due, started, self.now, missed))

    def run_until(self, end, crash_in=None):
        """Runs to ``end``; with ``crash_in`` (a transition name and a due time) the process dies
        during that run: returns what the store holds then."""
        while self.now < end:
            d = self.calendar.next(self.now, self.state, self.history, self.false_of)
            self.dropped.extend(d.dropped)
            if d.run is None:
                assert d.wait_until is not None, d.why_not
                self.now = max(self.now, d.wait_until)
                continue
            self.history[d.run.name] += 1
            # what the controller saves before realizing it (Progress.pending + the calendar)
            saved = (CalendarState.from_json(self.calendar.state.to_json()), self.state, dict(self.history),
                     set(self.facts), d.run.name)
            if crash_in == (d.run.name, d.run.due):
                self.now += DURATION[d.run.name] / 2
                return saved
            self.realize(d.run.transition, d.run.kind, d.run.due, d.run.missed)
        return None


def scheduled(runs):
    return [(name, due, started) for name, kind, due, started, _, _ in runs if kind == SCHEDULED]


WEEK_START, WEEK_END = berlin(1, 5), berlin(8, 5)      # farm.launch start_time:=2026-06-01T05:00:00+02:00


def expected_dues():
    checks = [("d1", berlin(day, hour)) for day in range(1, 8) for hour in (7, 19)]
    weeds = [("d3", berlin(day, 9)) for day in (1, 3, 5, 7)]
    return sorted(checks + weeds, key=lambda x: x[1])


def test_a_simulated_week_runs_every_due_run_at_its_time_once_and_never_two_at_once():
    farm = Farm(daily_example(), WEEK_START)
    farm.run_until(WEEK_END)
    runs = farm.runs
    # every scheduled run, at its due time, in time order, each once
    assert [(n, due) for n, due, _ in scheduled(runs)] == expected_dues()
    assert all(started == due for _, due, started in scheduled(runs))
    # none overlapping
    for before, after in zip(runs, runs[1:]):
        assert after[3] >= before[4]
    # watering follows each check at once, pulling weeds each look for them: the program's only ways on
    for i, (name, kind, _, started, ended, _) in enumerate(runs):
        if name in ("d1", "d3"):
            follow = runs[i + 1]
            assert (follow[0], follow[1], follow[3]) == ({"d1": "d2", "d3": "d4"}[name], FOLLOW_UP, ended)
    # sowing (no schedule) went first, at once
    assert (runs[0][0], runs[0][1], runs[0][3]) == ("d0", FOLLOW_UP, WEEK_START)
    assert len(runs) == 1 + 2 * (14 + 4)
    assert farm.dropped == [] and all(not missed for *_, missed in runs)


def week_with_a_crash(crash_in, down):
    program = daily_example()
    farm = Farm(program, WEEK_START)
    saved = farm.run_until(WEEK_END, crash_in)
    assert saved is not None
    calendar_state, app_state, history, facts, pending = saved
    before = farm.runs
    # the resume, ``down`` later: the pending transition is realized again first (the controller's
    # Progress.pending), then the calendar goes on from what the store saved
    resumed = Farm(program, farm.now + down, calendar_state, app_state, history, facts)
    resumed.realize(program.transition(pending), "resumed")
    resumed.run_until(WEEK_END)
    return before, resumed


def test_a_crash_during_a_run_and_a_resume_six_hours_later():
    whole = Farm(daily_example(), WEEK_START)
    whole.run_until(WEEK_END)
    # the process dies during the 3 June 07:00 check and is back six hours later, at 13:10
    before, resumed = week_with_a_crash(("d1", berlin(3, 7)), timedelta(hours=6))
    assert before[-1][:2] == ("d2", FOLLOW_UP)        # after the 2 June 19:00 check
    # the check it died in is realized again (the controller's pending transition), not taken
    # again from the calendar; watering follows; the 09:00 look for weeds (no window) runs once, late
    assert [(r[0], r[1], r[3]) for r in resumed.runs[:4]] == [
        ("d1", "resumed", berlin(3, 13, 10)), ("d2", FOLLOW_UP, berlin(3, 13, 30)),
        ("d3", SCHEDULED, berlin(3, 13, 55)), ("d4", FOLLOW_UP, berlin(3, 14, 15))]
    assert resumed.runs[2][2] == berlin(3, 9) and resumed.dropped == []
    # the rest of the week as if uninterrupted, and no due time taken twice
    assert scheduled(resumed.runs)[1:] == [r for r in scheduled(whole.runs) if r[2] > berlin(3, 13)]
    dues = [(n, due) for n, due, _ in scheduled(before + resumed.runs)]
    assert len(dues) == len(set(dues))
    # every one once: the 07:00 check by its realization on resume
    assert sorted(dues + [("d1", berlin(3, 7))], key=lambda x: x[1]) == expected_dues()


def test_a_run_missed_while_down_is_run_once_late_a_windowed_one_is_dropped():
    whole = Farm(daily_example(), WEEK_START)
    whole.run_until(WEEK_END)
    # dies (idle) just before the 3 June 07:00 check and is back six hours later, at 13:00: the
    # 07:00 check (window 1 h) is dropped, the 09:00 look for weeds (no window) runs once at 13:00
    program = daily_example()
    farm = Farm(program, WEEK_START)
    farm.run_until(berlin(3, 6, 59))
    state = CalendarState.from_json(farm.calendar.state.to_json())
    back = Farm(program, berlin(3, 13), state, farm.state, farm.history, farm.facts)
    back.run_until(WEEK_END)
    assert [(d.transition, d.due) for d in back.dropped] == [("d1", berlin(3, 7))]
    assert "window" in back.dropped[0].reason and "2026-06-03T07:00:00+02:00" in back.dropped[0].reason
    first = back.runs[0]
    assert (first[0], first[1], first[2], first[3]) == ("d3", SCHEDULED, berlin(3, 9), berlin(3, 13))
    assert back.runs[1][0] == "d4"
    # the rest of the week as if uninterrupted; no due time twice over both parts
    assert scheduled(back.runs)[1:] == [r for r in scheduled(whole.runs) if r[2] > berlin(3, 13)]
    dues = [(n, due) for n, due, _ in scheduled(farm.runs + back.runs)]
    assert len(dues) == len(set(dues))


def test_several_missed_due_times_are_run_once_and_listed():
    program = daily_example()
    farm = Farm(program, WEEK_START)
    farm.run_until(berlin(1, 12))
    back = Farm(program, berlin(6, 8, 30), CalendarState.from_json(farm.calendar.state.to_json()),
                farm.state, farm.history, farm.facts)
    d = back.calendar.next(back.now, back.state, back.history, back.false_of)
    # the looks for weeds of 3 and 5 June: one run, for the latest; the 3 June one listed as missed
    assert (d.run.name, d.run.due, d.run.missed, d.run.missed_count) == ("d3", berlin(5, 9), (berlin(3, 9),), 1)
    # every check from 1 June 19:00 to 6 June 07:00 was dropped (window 1 h), each with its due time
    assert [x.due for x in d.dropped] == [berlin(day, h) for day in range(1, 7) for h in (7, 19)
                                          if berlin(1, 19) <= berlin(day, h) <= berlin(6, 7)]


def test_due_times_before_the_calendar_began_are_not_missed_runs():
    program = daily_example()
    cal = Calendar(program, berlin(4, 12))
    assert cal.due(berlin(4, 12)) == ()
    assert cal.upcoming(berlin(4, 12), 3) == ((berlin(4, 19), "d1"), (berlin(5, 7), "d1"), (berlin(5, 9), "d3"))
    d = cal.next(berlin(4, 12), "p1", {}, lambda props: ())
    assert d.run is None and d.wait_until == berlin(4, 19)
    assert "nothing due in state p1" in d.why_not and "next due: d1 at 2026-06-04T19:00:00+02:00" in d.why_not


def guarded(**schedule):
    """One scheduled transition with a guard, out of p0 and back."""
    return load_program({"States": ["p0"], "Transitions": [{
        "name": "water", "StartState": "p0", "EndState": "p0",
        "Guards": [{"predicate": "dry", "parameters": {"x": "position1"}}], "Schedule": schedule}]})


def test_a_guard_that_is_false_says_why_and_the_run_waits():
    cal = Calendar(guarded(start_time="2026-06-01T07:00:00+02:00", time_unit="daily"), berlin(1, 0))
    d = cal.next(berlin(1, 7), "p0", {}, lambda props: props)        # the guard is false
    assert d.run is None and "no applicable transition from p0: water: (dry position1)" in d.why_not
    assert d.wait_until == berlin(2, 7)
    assert cal.due(berlin(1, 8)) == ((berlin(1, 7), "water"),)        # still due: not handled
    d = cal.next(berlin(1, 8), "p0", {}, lambda props: ())             # it holds now: the run goes, late
    assert (d.run.name, d.run.due) == ("water", berlin(1, 7))


def test_a_state_from_which_nothing_is_ever_due_again_stops_the_run():
    cal = Calendar(guarded(start_time="2026-06-01T07:00:00+02:00", time_unit="daily",
                           end_time="2026-06-02T07:00:00+02:00"), berlin(1, 0))
    d = cal.next(berlin(3, 0), "p0", {}, lambda props: ())
    assert (d.run.name, d.run.due) == ("water", berlin(2, 7))         # the last one, missed, run once
    d = cal.next(berlin(3, 1), "p0", {"water": 1}, lambda props: ())
    assert d.run is None and d.wait_until is None and "no transition from p0 is ever due again" in d.why_not
    # the program's other states do not wake a program waiting in this one
    d = Calendar(daily_example(), berlin(1, 0)).next(berlin(1, 5), "p0", {}, lambda props: props)
    assert d.run is None and d.wait_until is None and "no applicable transition from p0: d0:" in d.why_not


def test_a_run_asked_by_hand_goes_after_the_running_one():
    program = daily_example()
    farm = Farm(program, WEEK_START)
    farm.run_until(berlin(2, 7, 1))            # the 07:00 check has been taken and runs now
    assert farm.runs[-1][0] == "d1" and farm.state == "p2"
    farm.calendar.ask("d3", farm.now)          # look for weeds now, please
    with pytest.raises(Exception, match="no transition 'd9'"):
        farm.calendar.ask("d9", farm.now)
    farm.run_until(berlin(2, 9))
    names = [(r[0], r[1]) for r in farm.runs[-3:]]
    # the check's follow-up (watering) brings the program back to p1, then the one asked by hand
    assert names == [("d2", FOLLOW_UP), ("d3", BY_HAND), ("d4", FOLLOW_UP)]
    assert farm.calendar.queued == ()


def test_a_run_asked_by_hand_whose_guards_are_false_is_refused_with_the_reason():
    program = daily_example()
    cal = Calendar(program, berlin(1, 0))
    cal.ask("d0", berlin(1, 1))
    d = cal.next(berlin(1, 1), "p0", {}, lambda props: props)
    assert [x.transition for x in d.dropped] == ["d0"] and "not taken: no applicable transition" in d.dropped[0].reason
    assert cal.queued == ()


def test_a_program_without_schedules_runs_back_to_back_as_before():
    p = load_program({"States": ["a", "b"], "Transitions": [
        {"name": "x", "StartState": "a", "EndState": "b"}, {"name": "y", "StartState": "b", "EndState": "a"},
        {"name": "z", "StartState": "b", "EndState": "a"}]})
    cal = Calendar(p, berlin(1, 0))
    history = {"x": 0, "y": 1, "z": 0}
    d = cal.next(berlin(1, 0), "b", history, lambda props: ())
    assert (d.run.name, d.run.kind) == ("z", FOLLOW_UP)                # the APP's rule: fewest runs
    d = cal.next(berlin(1, 0), "b", {"x": 0, "y": 0, "z": 0}, lambda props: ())
    assert d.run.name == "y"                                          # ties: definition order
    d = cal.next(berlin(1, 0), "c", history, lambda props: ())
    assert d.run is None and d.wait_until is None and "no transition starts in state c" in d.why_not


def test_the_calendar_state_round_trips_and_is_refused_when_unreadable():
    program = daily_example()
    farm = Farm(program, WEEK_START)
    farm.run_until(berlin(2, 12))
    farm.calendar.ask("d3", farm.now)
    state = farm.calendar.state
    assert CalendarState.from_json(state.to_json()) == state
    assert dict(state.last) == {"d1": berlin(2, 7), "d3": berlin(1, 9)}
    assert state.queued == (("d3", farm.now),)
    with pytest.raises(Exception, match="calendar state: unreadable"):
        CalendarState.from_json({"since": "yesterday"})


def test_the_garden_clock_goes_from_start_time_by_the_clock_it_is_given():
    from farmbot_rosplan.app.calendar import GardenClock
    sim = {"t": 500.0}                 # a simulator's clock, seconds; in event time ``wait`` jumps it

    def wait(seconds):
        sim["t"] += seconds

    clock = GardenClock(berlin(1, 0), lambda: sim["t"], wait)
    assert clock.now() == berlin(1, 0)
    sim["t"] += 90 * 60                # the device worked 90 min
    assert clock.now() == berlin(1, 1, 30)
    clock.wait_until(berlin(1, 7))
    assert clock.now() == berlin(1, 7)
    clock.wait_until(berlin(1, 6))     # in the past: no wait
    assert clock.now() == berlin(1, 7)


@pytest.mark.parametrize("garden, domain", [("small", "classical"), ("small", "cost"), ("large", "cost")])
def test_the_example_passes_farm_launch_s_check_with_its_schedules(garden, domain, tmp_path, capsys):
    """app:=common/apps/thesis_daily.json: prepare_world checks it against the domain and the
    garden before any node starts, and the program it writes keeps the schedules."""
    pytest.importorskip("tarski")
    from farmbot_rosplan.cli.prepare_world import main as prepare_world
    out = tmp_path / "app.json"
    assert prepare_world(["--what", "app", "--garden", garden, "--domain", domain,
                          f"--app={APPS_DIR / 'thesis_daily.json'}", "-o", str(out)]) == 0
    written = load_program(str(out))
    assert {t.name: t.schedules for t in written.transitions} == \
        {t.name: t.schedules for t in daily_example().transitions}
    assert [t.name for t in written.transitions if t.schedules] == ["d1", "d3"]


def test_a_month_down_under_a_minutely_schedule_is_one_run_its_misses_listed_in_part_and_counted():
    p = load_program({"States": ["a"], "Transitions": [{"name": "tick", "StartState": "a", "EndState": "a",
                      "Schedule": {"start_time": "2026-06-01T00:00:00Z", "time_unit": "minutely"}}]})
    cal = Calendar(p, at("2026-06-01T00:00:00Z"))
    back = at("2026-07-01T00:00:30Z")
    d = cal.next(back, "a", {}, lambda props: ())
    assert (d.run.kind, d.run.due, d.run.missed_count) == (SCHEDULED, at("2026-07-01T00:00:00Z"), 30 * 24 * 60)
    assert len(d.run.missed) == 100 and d.run.missed[0] == at("2026-06-01T00:00:00Z")
    d = cal.next(back, "a", {"tick": 1}, lambda props: ())
    assert d.run is None and d.wait_until == at("2026-07-01T00:01:00Z")


def test_windows_per_schedule_decide_each_due_time_and_a_drop_is_reported_once():
    data = program()
    data["Transitions"][1]["Schedule"] = [
        {"start_time": "2026-06-01T06:00:00+02:00", "time_unit": "daily"},                  # no window
        {"start_time": "2026-06-01T07:00:00+02:00", "time_unit": "daily", "window": "PT5M"}]
    cal = Calendar(load_program(data), berlin(1, 0))
    no_guards = lambda props: ()            # noqa: E731
    d = cal.next(berlin(1, 8), "elsewhere", {}, no_guards)     # the program is not in p0: it waits
    assert d.run is None and [x.due for x in d.dropped] == [berlin(1, 7)]
    d = cal.next(berlin(1, 8, 30), "elsewhere", {}, no_guards)
    assert d.dropped == ()                                  # not twice
    d = cal.next(berlin(1, 9), "p0", {"other": 5}, lambda props: ())
    assert (d.run.name, d.run.due, d.run.missed) == ("check", berlin(1, 6), ())
    assert cal.last_due("check") == berlin(1, 7)            # both handled
    data["Transitions"][1]["Schedule"][0]["window"] = "PT3H"
    data["Transitions"][1]["Schedule"][1]["window"] = "PT3H"
    cal = Calendar(load_program(data), berlin(1, 0))
    d = cal.next(berlin(1, 8), "p0", {"other": 5}, lambda props: ())
    # both within their windows: one run, for the latest, standing for the other
    assert (d.run.due, d.run.missed, d.run.missed_count, d.dropped) == (berlin(1, 7), (berlin(1, 6),), 1, ())


def test_a_record_s_times_are_iso_8601_in_the_garden_s_timezone():
    program = daily_example()
    cal = Calendar(program, berlin(2, 9), CalendarState(berlin(1, 0), (("d1", berlin(1, 7)),)))  # a resume
    d = cal.next(berlin(2, 9, 30), "p1", {"d1": 1, "d3": 0}, lambda props: ())
    assert cal.fields(d.run, berlin(2, 9, 30)) == {
        "due": "2026-06-01T09:00:00+02:00", "started": "2026-06-02T09:30:00+02:00", "kind": SCHEDULED,
        "missed": [], "missed_count": 0}
    assert cal.fields(Calendar(program, berlin(1, 0)).next(berlin(1, 0), "p2", {}, lambda props: ()).run,
                      berlin(1, 0))["due"] == ""               # a follow-up has no due time


def test_parking_is_the_tools_away_and_the_gantry_home_in_the_domain_s_words():
    pytest.importorskip("tarski")
    from farmbot_rosplan.app.calendar import PARKING, parking
    from farmbot_rosplan.app.loader import vocabulary_from
    from farmbot_rosplan.garden.generator import initial_world_problem
    from farmbot_rosplan.paths import domain_path
    from farmbot_rosplan.pddl.reader import load_domain
    garden = load_garden("small")
    t = parking("p1", garden.home.name)
    assert (t.name, t.start, t.end, t.guards) == (PARKING, "p1", "p1", ())
    assert [str(p) for p in t.achievement] == ["(tool-mount-free)", "(farmbot-at home)"]
    for domain in ("classical", "cost"):       # the goals pass the loader's checks against each domain
        dom = load_domain(domain_path(domain))
        data = {"States": ["p1"], "Transitions": [t.to_json()]}
        assert load_program(data, vocabulary_from(dom, initial_world_problem(garden, dom))).transitions == (t,)
