"""Issue 20 item 4: each transition's record says how long the route it executed was, in mm
(``move_mm``): the FarmBot action interface gives each executed move's length from the garden's
coordinates in its feedback, the controller sums them, and report.json and the store keep it."""
import json
import math

import pytest

from farmbot_rosplan.app.controller import ActionRecord, AppController, ControllerConfig, DispatchOutcome, PlanOutcome
from farmbot_rosplan.app.loader import load_program
from farmbot_rosplan.app.report import from_json, progress_line, to_json
from farmbot_rosplan.dispatch.actions import INFO_MOVE_MM, DispatchAction
from farmbot_rosplan.farmbot.action_interface import FarmbotActionInterface
from farmbot_rosplan import paths
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.kb.knowledge_base import KnowledgeBase
from farmbot_rosplan.pddl.reader import load_domain
from farmbot_rosplan.store.codec import record_from_json, record_to_json

PROGRAM = {"States": ["p0", "p1"], "Transitions": [
    {"name": "d0", "StartState": "p0", "EndState": "p1", "Guards": [],
     "MaintenanceGoals": [], "AchievementGoals": [{"predicate": "done", "parameters": {}}]}]}


class World:
    """KB, planner and dispatcher in one; the dispatch executes ``actions``."""

    def __init__(self, actions, success=True):
        self.actions = tuple(actions)
        self.success = success
        self.done = False

    def false_of(self, props):
        return () if self.done else tuple(props)

    def set_goals(self, props):
        pass

    def plan(self, planner, time_limit):
        return PlanOutcome(True, planner, 0.01, length=len(self.actions), cost=1.0)

    def dispatch(self, after_action):
        self.done = self.success
        return DispatchOutcome(self.success, self.success, "" if self.success else "action failed", self.actions)


def move(i, mm=None, succeeded=True):
    info = () if mm is None else ((INFO_MOVE_MM, f"{mm:.1f}"),)
    return ActionRecord(i, "move", (f"a{i}", f"b{i}"), 0.1, 1.0, succeeded, info)


def run(world, **cfg):
    report = AppController(load_program(PROGRAM), world, world, world,
                           ControllerConfig(transitions=1, max_replans=0, **cfg)).run()
    (record,) = report.transitions
    return report, record


def test_the_record_sums_the_executed_moves_lengths():
    water = ActionRecord(2, "water_plant", ("b1",), 0.1, 1.0, True)
    report, record = run(World([move(0, 300.0), move(1, 412.5), water]))
    assert record.move_mm == pytest.approx(712.5)
    assert "route 712 mm" in progress_line(record) or "route 713 mm" in progress_line(record)
    data = json.loads(to_json(report))
    assert data["transitions"][0]["move_mm"] == pytest.approx(712.5)
    assert from_json(to_json(report)).transitions[0].move_mm == pytest.approx(712.5)
    assert record_from_json(json.loads(json.dumps(record_to_json(record)))).move_mm == pytest.approx(712.5)


def test_a_failed_move_is_not_counted_and_a_move_without_a_length_gives_none():
    _, record = run(World([move(0, 300.0), move(1, 500.0, succeeded=False)], success=False))
    assert record.move_mm == pytest.approx(300.0)
    _, record = run(World([move(0, 300.0), move(1)]))       # an interface that does not know the garden
    assert record.move_mm is None
    assert "route" not in progress_line(record)


def test_no_moves_is_zero_and_goals_that_already_hold_too():
    _, record = run(World([ActionRecord(0, "water_plant", ("a",), 0.1, 1.0, True)]))
    assert record.move_mm == 0.0
    world = World([])
    world.done = True
    _, record = run(world)
    assert record.planner == "none" and record.move_mm == 0.0


def test_an_old_record_without_move_mm_still_reads():
    _, record = run(World([move(0, 10.0)]))
    data = record_to_json(record)
    del data["move_mm"]
    assert record_from_json(data).move_mm is None


class _Client:
    """Takes every request; the action interface's move needs nothing else of a device here."""
    reboots = 0

    def status(self):
        return {}


def test_the_farmbot_interface_reports_each_moves_length_from_the_garden(monkeypatch):
    garden = load_garden("scenarios")
    interface = FarmbotActionInterface(_Client(), garden)
    monkeypatch.setattr(interface, "_send", lambda *commands, timeout=None: None)
    monkeypatch.setattr(interface, "_mounted", lambda: False)
    monkeypatch.setattr(interface, "_device_clock", lambda fresh: None)
    a, b = garden.location("posa").point, garden.location("posc").point
    action = DispatchAction(0, 0, "move", (("from", "posa"), ("to", "posc")))
    outcome = interface.execute(action, KnowledgeBase(load_domain(paths.domain_path("classical"))))
    assert outcome.success, outcome.reason
    assert float(dict(outcome.info)[INFO_MOVE_MM]) == pytest.approx(math.hypot(a.x - b.x, a.y - b.y), abs=0.05)
