"""The APP controller on a calendar (docs/calendar.md): AppController with a Calendar and a
GardenClock over in-memory ports whose fake device advances the garden's clock by each run's
simulated duration, and lets it jump when the controller waits (event time)."""
from datetime import datetime, timedelta
from zoneinfo import ZoneInfo

import pytest

from farmbot_rosplan.app.calendar import (BY_HAND, FOLLOW_UP, PARKING, SCHEDULED, Calendar, CalendarState,
                                          GardenClock, parking)
from farmbot_rosplan.app.controller import (ActionRecord, AppController, ControllerConfig, DispatchOutcome,
                                            PlanOutcome, Progress)
from farmbot_rosplan.app.loader import load_program
from farmbot_rosplan.app.report import to_json
from farmbot_rosplan.app.template import instantiate, load_template
from farmbot_rosplan.errors import InputError
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.paths import APPS_DIR

BERLIN = ZoneInfo("Europe/Berlin")
#: simulated durations of the example's transitions, and of parking
DURATION = {"d0": timedelta(minutes=90), "d1": timedelta(minutes=20), "d2": timedelta(minutes=25),
            "d3": timedelta(minutes=20), "d4": timedelta(minutes=30), PARKING: timedelta(minutes=2)}


def berlin(day, hour, minute=0):
    return datetime(2026, 6, day, hour, minute, tzinfo=BERLIN)


WEEK_START = berlin(1, 5)          # farm.launch start_time:=2026-06-01T05:00:00+02:00
WEEK_RUNS = 1 + 2 * (14 + 4)       # sowing, then each check and look for weeds with its follow-up


def daily_example():
    return load_program(instantiate(load_template(APPS_DIR / "thesis_daily.json"), load_garden("small")))


def expected_dues():
    checks = [("d1", berlin(day, hour)) for day in range(1, 8) for hour in (7, 19)]
    weeds = [("d3", berlin(day, 9)) for day in (1, 3, 5, 7)]
    return sorted(checks + weeds, key=lambda x: x[1])


class Killed(BaseException):
    """The process dies (SIGKILL): nothing in the controller catches it."""


class Garden:
    """KB, planner, dispatcher and device in one. A transition's goals are made false when they are
    set (so each run dispatches, as a check's facts are new each time on the farm) and true by its
    dispatch, which advances the garden's clock by its duration; a wait jumps the clock."""

    def __init__(self, program, start, facts=None, kill_at=None, asks=()):
        self.program = program
        self.t = 0.0
        self.start = start
        self.facts = set(facts) if facts is not None else {str(p) for p in program.transition("d0").guards}
        self.goals = ()
        self.current = None
        self.log = []            # (what, start, end): every dispatch and every wait, in garden time
        self.kill_at = kill_at   # (name, due): die half-way through that run
        self.asks = list(asks)   # (at, name): a hand request that comes while waiting (the ~ask service)
        self.controller = None
        self.saved = None        # the last Progress the store got
        self.clock = GardenClock(start, lambda: self.t, self.wait)

    def now(self):
        return self.clock.now()

    # KnowledgePort
    def false_of(self, props):
        return tuple(p for p in props if str(p) not in self.facts)

    def set_goals(self, props):
        self.goals = tuple(props)
        self.facts -= {str(p) for p in props if p.predicate != "plant-at"}
        names = [t.name for t in self.program.transitions if tuple(t.achievement) == self.goals]
        self.current = names[0] if names else PARKING

    # PlanningPort
    def plan(self, planner, time_limit):
        return PlanOutcome(True, planner, 0.01, length=len(self.goals), cost=1.0)

    # DispatchPort
    def dispatch(self, after_action):
        begin = self.now()
        run = self.controller._run_fields if self.current != PARKING else {}
        if self.kill_at and self.current == self.kill_at[0] and run.get("due") == self.kill_at[1].isoformat():
            self.t += DURATION[self.current].total_seconds() / 2
            raise Killed()
        self.t += DURATION[self.current].total_seconds()
        self.facts |= {str(g) for g in self.goals}
        self.log.append((self.current, begin, self.now()))
        rec = ActionRecord(0, "move", ("a", "b"), 0.01, DURATION[self.current].total_seconds(), True)
        assert after_action(rec) is None
        return DispatchOutcome(True, True, "", (rec,))

    # the GardenClock's wait (event time: the clock jumps; a hand request cuts it short)
    def wait(self, seconds):
        begin = self.now()
        if self.asks and self.asks[0][0] < begin + timedelta(seconds=seconds):
            at, name = self.asks.pop(0)
            self.t += max(0.0, (at - begin).total_seconds())
            self.controller.ask(name)
        else:
            self.t += seconds
        self.log.append(("wait", begin, self.now()))

    # ProgressPort
    def started(self, progress):
        self.saved = progress

    def finished(self, record, progress):
        self.saved = progress


def controller_on(garden, transitions=WEEK_RUNS, calendar_state=None, resume=None, park=True):
    home = load_garden("small").home.name
    calendar = Calendar(garden.program, garden.now(), calendar_state)
    c = AppController(garden.program, garden, garden, garden, ControllerConfig(transitions=transitions),
                      progress=garden, resume=resume, calendar=calendar, garden_clock=garden.clock,
                      park=(lambda state: parking(state, home)) if park else None)
    garden.controller = c
    return c


def at(text):
    return datetime.fromisoformat(text) if text else None


def scheduled(records):
    return [(r.name, at(r.due), at(r.started)) for r in records if r.kind == SCHEDULED]


def test_a_week_on_the_calendar_every_run_at_its_due_time_once_and_never_two_at_once():
    garden = Garden(daily_example(), WEEK_START)
    report = controller_on(garden).run()
    assert report.completed, report.stop_reason
    runs = report.transitions
    assert [(n, due) for n, due, _ in scheduled(runs)] == expected_dues()
    assert all(started == due for _, due, started in scheduled(runs))        # event time: at once
    # sowing first, at once; each check's watering and each look's pulling follow it
    assert (runs[0].name, runs[0].kind, at(runs[0].started)) == ("d0", FOLLOW_UP, WEEK_START)
    for before, after in zip(runs, runs[1:]):
        if before.name in ("d1", "d3"):
            assert (after.name, after.kind, after.due) == ({"d1": "d2", "d3": "d4"}[before.name], FOLLOW_UP, "")
    # nothing overlaps: dispatches and waits follow each other on the garden's clock
    for a, b in zip(garden.log, garden.log[1:]):
        assert b[1] >= a[2]
    # the gantry parks before every wait (tools away, gantry home), and parking is no run of the program
    waits = [i for i, entry in enumerate(garden.log) if entry[0] == "wait"]
    assert waits and all(garden.log[i - 1][0] == PARKING for i in waits)
    assert PARKING not in dict(report.history) and len(runs) == WEEK_RUNS
    # report.json says when each ran, in the garden's timezone
    record = next(r for r in __import__("json").loads(to_json(report))["transitions"] if r["name"] == "d3")
    assert (record["due"], record["started"], record["kind"]) == (
        "2026-06-01T09:00:00+02:00", "2026-06-01T09:00:00+02:00", SCHEDULED)


def test_the_calendar_state_is_saved_with_the_pending_run_before_it_is_realized():
    garden = Garden(daily_example(), WEEK_START, kill_at=("d1", berlin(1, 7)))
    with pytest.raises(Killed):
        controller_on(garden).run()
    saved = garden.saved
    assert (saved.pending, saved.phase, saved.state) == ("d1", "dispatching", "p1")
    state = CalendarState.from_json(saved.calendar["state"])
    assert dict(state.last)["d1"] == berlin(1, 7)          # taken: a resume does not take it again
    assert saved.calendar["run"]["due"] == "2026-06-01T07:00:00+02:00"


def resume_after(saved: Progress, records, down, crashed_at):
    """A new controller ``down`` after ``crashed_at`` from what the store held."""
    garden = Garden(daily_example(), crashed_at + down)
    # what the KB holds after the crash: the farm's facts as the fake had them (sowed, checks done)
    garden.facts = {str(p) for p in daily_example().transition("d0").achievement} | {
        "(tool-mount-free)", f"(farmbot-at {load_garden('small').home.name})"}
    resume = Progress(saved.state, saved.history, saved.pending, saved.phase, tuple(records), 0.0,
                      calendar=saved.calendar)
    c = controller_on(garden, transitions=WEEK_RUNS, resume=resume,
                      calendar_state=CalendarState.from_json(saved.calendar["state"]))
    return garden, c


def test_killed_during_a_check_and_resumed_six_hours_later():
    whole = controller_on(Garden(daily_example(), WEEK_START)).run().transitions
    garden = Garden(daily_example(), WEEK_START, kill_at=("d1", berlin(3, 7)))
    c = controller_on(garden)
    finished = []
    c._on_transition = finished.append
    with pytest.raises(Killed):
        c.run()
    crashed_at = garden.now()
    assert crashed_at == berlin(3, 7, 10)
    resumed_garden, resumed = resume_after(garden.saved, finished, timedelta(hours=6), crashed_at)
    report = resumed.run()
    assert report.completed, report.stop_reason
    after = report.transitions[len(finished):]
    # the check it died in is realized again, for its own due time; watering follows; the 09:00
    # look for weeds (no window) runs once, late; the 07:00 check is not taken a second time
    assert [(r.name, r.kind, at(r.due), at(r.started)) for r in after[:3]] == [
        ("d1", SCHEDULED, berlin(3, 7), berlin(3, 7)), ("d2", FOLLOW_UP, None, berlin(3, 13, 30)),
        ("d3", SCHEDULED, berlin(3, 9), berlin(3, 13, 55))]
    dues = [(n, due) for n, due, _ in scheduled(report.transitions)]
    assert sorted(dues, key=lambda x: x[1]) == expected_dues()                # each once
    # the rest of the week as if uninterrupted
    assert scheduled(report.transitions)[-8:] == scheduled(whole)[-8:]
    assert [r for r in scheduled(report.transitions) if r[2] > berlin(3, 15)] == \
        [r for r in scheduled(whole) if r[2] > berlin(3, 15)]
    assert len(report.transitions) == WEEK_RUNS


def test_an_idle_crash_resumed_six_hours_later_drops_a_windowed_check_and_runs_the_look_once():
    garden = Garden(daily_example(), WEEK_START)
    c = controller_on(garden, transitions=1 + 2 * 4 + 2 * 1)   # up to the 2 June 19:00 check, watered
    finished = []
    c._on_transition = finished.append
    assert c.run().completed
    assert garden.now() == berlin(2, 19, 45)
    # down from 2 June 19:45 to 3 June 13:00 (the 07:00 check's window of 1 h passed, the 09:00 look has none)
    resumed_garden, resumed = resume_after(garden.saved, finished, berlin(3, 13) - garden.now(), garden.now())
    resumed.config = ControllerConfig(transitions=len(finished) + 2)
    report = resumed.run()
    assert [(r.name, r.kind, at(r.due), at(r.started)) for r in report.transitions[len(finished):]] == [
        ("d3", SCHEDULED, berlin(3, 9), berlin(3, 13)), ("d4", FOLLOW_UP, None, berlin(3, 13, 20))]
    assert [(d.transition, d.due) for d in resumed.dropped] == [("d1", berlin(3, 7))]
    assert "not started within its window (PT1H)" in resumed.dropped[0].reason


def test_a_run_asked_by_hand_while_waiting_goes_next_an_unknown_name_is_refused():
    garden = Garden(daily_example(), WEEK_START, asks=[(berlin(1, 12), "d3")])
    c = controller_on(garden, transitions=8)
    with pytest.raises(InputError, match=r"no transition 'water now' in the program; it has d0, d1, d2, d3, d4"):
        c.ask("water now")
    report = c.run()
    runs = [(r.name, r.kind, r.started) for r in report.transitions]
    # sowing, 07:00's check, 09:00's look; then the look asked at 12:00 by hand, at 12:00, and its
    # follow-up; then 19:00's check
    assert runs[5:] == [("d3", BY_HAND, "2026-06-01T12:00:00+02:00"),
                        ("d4", FOLLOW_UP, "2026-06-01T12:20:00+02:00"),
                        ("d1", SCHEDULED, "2026-06-01T19:00:00+02:00")]


def test_nothing_ever_due_again_stops_the_run_and_says_why():
    data = {"States": ["p0", "p1"], "Transitions": [
        {"name": "d0", "StartState": "p0", "EndState": "p1", "Guards": [], "MaintenanceGoals": [],
         "AchievementGoals": [{"predicate": "planted", "parameters": {"x": "pos1"}}],
         "Schedule": {"start_time": "2026-06-01T06:00:00+02:00"}}]}
    program = load_program(data)
    garden = Garden(program, WEEK_START, facts=set())
    garden.program = program
    c = AppController(program, garden, garden, garden, ControllerConfig(transitions=0),
                      calendar=Calendar(program, WEEK_START), garden_clock=garden.clock)
    garden.controller = c
    DURATION.setdefault("d0", timedelta(minutes=90))
    report = c.run()
    assert [(r.name, r.due) for r in report.transitions] == [("d0", "2026-06-01T06:00:00+02:00")]
    assert not report.completed and "no transition from p1 is ever due again" in report.stop_reason
    # waited from 05:00 to 06:00 without parking (none given)
    assert garden.log[0] == ("wait", berlin(1, 5), berlin(1, 6))


def test_a_stop_while_waiting_ends_the_wait_and_the_run():
    garden = Garden(daily_example(), WEEK_START)
    c = controller_on(garden, transitions=0)
    waited = garden.wait

    def wait_then_stop(seconds):
        waited(seconds)
        c.request_stop()
    garden.clock._wait = wait_then_stop
    report = c.run()
    assert report.stop_reason == "stop requested" and [r.name for r in report.transitions] == ["d0"]


def test_the_calendar_and_the_pending_run_round_trip_through_the_store(tmp_path):
    from farmbot_rosplan.store import fresh_store, identity_of
    from farmbot_rosplan.store.parts import StoreProgress, load_progress
    program = daily_example()
    garden = Garden(program, WEEK_START, kill_at=("d1", berlin(1, 7)))
    with fresh_store(tmp_path / "farm.db", identity_of(program=program)) as store:
        c = controller_on(garden)
        port = StoreProgress(store)
        c._progress = port
        with pytest.raises(Killed):
            c.run()
        back = load_progress(store)
    assert back.pending == "d1" and back.calendar == c.progress("dispatching").calendar
    assert back.calendar["run"]["due"] == "2026-06-01T07:00:00+02:00"


def test_a_calendar_needs_its_clock():
    program = daily_example()
    with pytest.raises(InputError, match="a calendar needs a garden clock"):
        AppController(program, None, None, None, calendar=Calendar(program, WEEK_START))


def test_the_view_shows_the_next_due_runs_the_last_ones_and_what_it_waits_for():
    from farmbot_rosplan.view.app_state import AppStateTracker
    garden = Garden(daily_example(), WEEK_START)
    c = controller_on(garden, transitions=3)          # sowing, the 07:00 check, its watering
    seen = []
    tracker = AppStateTracker(garden.program, seen.append)
    c._on_wait = lambda why, until: tracker.on_wait()
    tracker.attach(c)
    c.run()
    waiting = [m["calendar"] for m in seen if m["calendar"] and m["calendar"]["waiting"]]
    assert waiting[0]["waiting"].startswith("until 2026-06-01T07:00:00+02:00: nothing due in state p1")
    view = c.calendar_view(limit=3)
    assert view["next"] == [{"name": "d3", "due": "2026-06-01T09:00:00+02:00"},
                            {"name": "d1", "due": "2026-06-01T19:00:00+02:00"},
                            {"name": "d1", "due": "2026-06-02T07:00:00+02:00"}]
    assert [(r["name"], r["kind"], r["due"], r["started"]) for r in view["last"]] == [
        ("d0", FOLLOW_UP, "", "2026-06-01T05:00:00+02:00"),
        ("d1", SCHEDULED, "2026-06-01T07:00:00+02:00", "2026-06-01T07:00:00+02:00"),
        ("d2", FOLLOW_UP, "", "2026-06-01T07:20:00+02:00")]
    assert view["asked"] == [] and view["dropped"] == []
    # a program without a calendar has none in the view
    assert AppController(garden.program, garden, garden, garden).calendar_view() is None


def test_start_time_is_iso_8601_with_an_offset_or_empty_for_now():
    from farmbot_rosplan.app.schedule import START_TIME, StartTime
    from farmbot_rosplan.launchcheck import FARM_ARGS
    from farmbot_rosplan.params import ParamError
    assert START_TIME("2026-06-01T05:00:00+02:00", "start_time") == "2026-06-01T05:00:00+02:00"
    assert StartTime.at(START_TIME("2026-06-01T03:00:00Z", "s"), None) == berlin(1, 5)
    assert StartTime.at(START_TIME("", "s"), lambda: berlin(2, 8)) == berlin(2, 8)
    for bad, why in (("2026-06-01T05:00", "no offset"), ("tomorrow", "ISO 8601")):
        with pytest.raises(ParamError, match=f"start_time: '{bad}' is not .*{why}"):
            FARM_ARGS["start_time"](bad, "start_time")


def test_garden_clock_catch_up_lets_the_device_time_pass_that_the_farm_was_down():
    device = {"t": 7200.0}                       # the device's clock, s: 07:00 for a start at 05:00
    waited = []

    def wait(seconds):
        waited.append(seconds)
        device["t"] += seconds
    before = GardenClock(WEEK_START, lambda: device["t"], wait)      # made at device second 7200
    assert before.now() == WEEK_START and before.epoch == WEEK_START - timedelta(seconds=7200)
    device["t"] += 600                            # ran to 05:10 on the garden, then the farm went down
    epoch = before.epoch
    # resumed six hours later: the device goes on from its stored clock, the garden's is start_time
    after = GardenClock(berlin(1, 11, 10), lambda: device["t"], wait)
    assert after.behind(epoch) == 6 * 3600
    assert after.catch_up(epoch) == 6 * 3600 and waited == [6 * 3600]
    assert device["t"] == 7800 + 6 * 3600         # the device (and its garden) aged over the downtime
    assert after.now() == berlin(1, 11, 10)       # the garden's clock did not move: that time had passed
    assert after.behind(epoch) == 0 and after.epoch == epoch
    assert after.catch_up(epoch) == 0 and len(waited) == 1          # once caught up, nothing more
    # a garden's clock set before the device's is not turned back
    assert GardenClock(berlin(1, 5), lambda: device["t"], wait).catch_up(epoch) == 0 and len(waited) == 1


def test_the_saved_epoch_makes_up_a_kill_s_downtime_and_the_resumed_week_goes_on_as_before():
    garden = Garden(daily_example(), WEEK_START, kill_at=("d1", berlin(3, 7)))
    c = controller_on(garden)
    finished = []
    c._on_transition = finished.append
    with pytest.raises(Killed):
        c.run()
    crashed_at, device_clock = garden.now(), garden.t
    assert garden.saved.calendar["epoch"] == WEEK_START.astimezone(ZoneInfo("UTC")).isoformat()
    resumed_garden, resumed = resume_after(garden.saved, finished, timedelta(hours=6), crashed_at)
    resumed_garden.t = device_clock               # the simulator restored from its stored clock
    resumed_garden.clock = GardenClock(crashed_at + timedelta(hours=6), lambda: resumed_garden.t,
                                       resumed_garden.wait)
    resumed.garden_clock = resumed_garden.clock
    epoch = datetime.fromisoformat(garden.saved.calendar["epoch"])
    assert resumed_garden.clock.catch_up(epoch) == 6 * 3600
    assert resumed_garden.log[-1] == ("wait", crashed_at + timedelta(hours=6), crashed_at + timedelta(hours=12))
    assert resumed_garden.t == device_clock + 6 * 3600 and resumed_garden.now() == crashed_at + timedelta(hours=6)
    report = resumed.run()
    assert report.completed, report.stop_reason
    after = report.transitions[len(finished):]
    assert [(r.name, r.kind, at(r.due), at(r.started)) for r in after[:3]] == [
        ("d1", SCHEDULED, berlin(3, 7), berlin(3, 7)), ("d2", FOLLOW_UP, None, berlin(3, 13, 30)),
        ("d3", SCHEDULED, berlin(3, 9), berlin(3, 13, 55))]
    # the epoch saved after the resume is the same: a second kill is made up the same way
    assert resumed_garden.saved.calendar["epoch"] == garden.saved.calendar["epoch"]
