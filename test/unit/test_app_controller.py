"""Goal reasoning, tie-breaking, realization and the failure paths of the APP
controller, on small hand-made programs and in-memory ports."""
from farmbot_rosplan.app.controller import (
    ActionRecord, AppController, ControllerConfig, DispatchOutcome, PlanOutcome)
from farmbot_rosplan.app.loader import load_program
from farmbot_rosplan.app.model import Proposition
from farmbot_rosplan.app.report import breakdown, progress_line, table, to_json
from farmbot_rosplan.dispatch.actions import INFO_WEEDS_FOUND


def P(pred, *args):
    return Proposition(pred, tuple((f"a{i}", a) for i, a in enumerate(args)))


class World:
    """KB + planner + dispatcher in one: a plan 'achieves' the current goals."""

    def __init__(self, facts=(), fail_actions=0, plan_fails=(), breaks=None):
        self.facts = {str(p) for p in facts}
        self.goals = ()
        self.fail_actions = fail_actions          # how many dispatches fail before one succeeds
        self.plan_fails = set(plan_fails)         # planners that find no plan
        self.breaks = breaks                      # a fact the plan deletes (maintenance violation)
        self.calls = []

    # KnowledgePort
    def false_of(self, props):
        return tuple(p for p in props if str(p) not in self.facts)

    def set_goals(self, props):
        self.goals = tuple(props)

    # PlanningPort
    def plan(self, planner, time_limit):
        self.calls.append(("plan", planner))
        if planner in self.plan_fails:
            return PlanOutcome(False, planner, 0.01, reason="unsolvable")
        return PlanOutcome(True, planner, 0.01, length=len(self.goals) + 1, cost=3.0, best_plan_time=0.005)

    # DispatchPort
    def dispatch(self, after_action):
        self.calls.append(("dispatch",))
        move = ActionRecord(0, "move", ("a", "b"), wall=0.1, device=2.0, succeeded=True)
        if self.fail_actions:
            self.fail_actions -= 1
            return DispatchOutcome(False, False, "action 1 (water_plant) failed: device timeout",
                                   (move, ActionRecord(1, "water_plant", ("a",), 0.1, 1.0, False)))
        if self.breaks:
            self.facts.discard(str(self.breaks))
            reason = after_action(move)
            if reason:
                return DispatchOutcome(False, False, reason, (move,), aborted=True)
        for g in self.goals:
            self.facts.add(str(g))
        rec = ActionRecord(1, "water_plant", ("a",), 0.1, 1.0, True, ((INFO_WEEDS_FOUND, "0"),))
        for r in (move, rec):
            assert after_action(r) is None
        return DispatchOutcome(True, True, "", (move, rec))


FARM = {
    "States": ["p0", "p1", "p2", "p3"],
    "Transitions": [
        {"name": "d0", "StartState": "p0", "EndState": "p1", "Guards": [{"predicate": "empty", "parameters": {"x": "pos1"}}],
         "MaintenanceGoals": [], "AchievementGoals": [{"predicate": "planted", "parameters": {"x": "pos1"}}]},
        {"name": "d1", "StartState": "p1", "EndState": "p2", "Guards": [],
         "MaintenanceGoals": [{"predicate": "planted", "parameters": {"x": "pos1"}}],
         "AchievementGoals": [{"predicate": "checked", "parameters": {"x": "pos1"}}]},
        {"name": "d2", "StartState": "p2", "EndState": "p1", "Guards": [],
         "MaintenanceGoals": [], "AchievementGoals": [{"predicate": "watered", "parameters": {"x": "pos1"}}]},
        {"name": "d3", "StartState": "p1", "EndState": "p3", "Guards": [],
         "MaintenanceGoals": [], "AchievementGoals": [{"predicate": "weeded", "parameters": {"x": "pos1"}}]},
        {"name": "d4", "StartState": "p3", "EndState": "p1", "Guards": [],
         "MaintenanceGoals": [], "AchievementGoals": [{"predicate": "clean", "parameters": {"x": "pos1"}}]},
    ],
}


def empty():
    return Proposition("empty", (("x", "pos1"),))


def test_thesis_alternation_over_21_transitions():
    program = load_program(FARM)
    world = World(facts=[empty()])
    report = AppController(program, world, world, world, ControllerConfig(transitions=21)).run()
    assert report.completed, report.stop_reason
    seq = report.sequence
    assert len(seq) == 21
    assert seq[0] == "d0" and seq.count("d0") == 1
    assert seq[1:] == ("d1", "d2", "d3", "d4") * 5
    assert dict(report.history) == {"d0": 1, "d1": 5, "d2": 5, "d3": 5, "d4": 5}
    assert report.final_state == "p1"


def test_three_way_tie_is_broken_by_definition_order_then_history():
    program = load_program({
        "States": ["s"],
        "Transitions": [{"name": n, "StartState": "s", "EndState": "s", "AchievementGoals": []} for n in ("c", "a", "b")],
    })
    world = World()
    report = AppController(program, world, world, world, ControllerConfig(transitions=7)).run()
    assert report.sequence == ("c", "a", "b", "c", "a", "b", "c")


def test_guard_that_fails_removes_a_transition_from_the_choice():
    program = load_program({
        "States": ["s", "t"],
        "Transitions": [
            {"name": "guarded", "StartState": "s", "EndState": "t", "Guards": [{"predicate": "ready", "parameters": {}}]},
            {"name": "free", "StartState": "s", "EndState": "t"},
        ],
    })
    world = World()
    ctl = AppController(program, world, world, world, ControllerConfig(transitions=1))
    assert ctl.select().name == "free"
    world.facts.add("(ready)")
    assert ctl.select().name == "guarded"


def test_no_applicable_transition_stops_cleanly_naming_the_failed_guards():
    program = load_program(FARM)
    world = World(facts=[])                 # d0's guard (empty pos1) is false
    report = AppController(program, world, world, world, ControllerConfig(transitions=21)).run()
    assert not report.completed
    assert report.transitions == ()
    assert "no applicable transition from p0" in report.stop_reason
    assert "d0: (empty pos1)" in report.stop_reason
    assert report.final_state == "p0"


def test_waiting_for_an_applicable_transition_retries_until_the_deadline():
    program = load_program(FARM)
    world = World(facts=[])
    now = [0.0]
    sleeps = []

    def sleep(s):
        sleeps.append(s)
        now[0] += s
        if len(sleeps) == 2:                 # sensing makes the guard true meanwhile
            world.facts.add(str(empty()))

    cfg = ControllerConfig(transitions=1, wait_for_applicable=10.0, retry_interval=1.0)
    report = AppController(program, world, world, world, cfg, clock=lambda: now[0], sleep=sleep).run()
    assert report.completed and report.sequence == ("d0",)
    assert sleeps == [1.0, 1.0]


def test_an_action_failure_is_replanned_from_the_current_state():
    program = load_program(FARM)
    world = World(facts=[empty()], fail_actions=1)
    report = AppController(program, world, world, world, ControllerConfig(transitions=2, max_replans=2)).run()
    assert report.completed, report.stop_reason
    d0 = report.transitions[0]
    assert d0.replans == 1
    assert [c[0] for c in world.calls[:4]] == ["plan", "dispatch", "plan", "dispatch"]


def test_repeated_action_failures_stop_after_the_replan_budget():
    program = load_program(FARM)
    world = World(facts=[empty()], fail_actions=10)
    report = AppController(program, world, world, world, ControllerConfig(transitions=3, max_replans=2)).run()
    assert not report.completed
    assert len(report.transitions) == 1 and not report.transitions[0].succeeded
    assert "after 2 replan(s)" in report.stop_reason
    assert "device timeout" in report.stop_reason
    assert report.final_state == "p0"       # the program state does not move on a failed transition


def test_no_plan_retries_once_with_the_fallback_planner():
    program = load_program(FARM)
    world = World(facts=[empty()], plan_fails={"lama"})
    report = AppController(program, world, world, world,
                           ControllerConfig(transitions=1, planner="lama", fallback_planner="ff")).run()
    assert report.completed
    assert report.transitions[0].planner == "ff"
    assert world.calls[:2] == [("plan", "lama"), ("plan", "ff")]
    # issue 24.1: the record, its line and the report say that the fallback replaced the planner
    assert report.transitions[0].fallback_from == "lama: unsolvable"
    assert "fallback after lama: unsolvable" in progress_line(report.transitions[0])
    assert "fallback planner used in 1 of the 1 listed transition(s): d0 after lama: unsolvable" in table(report)
    assert '"fallback_from": "lama: unsolvable"' in to_json(report)


def test_no_plan_from_either_planner_stops_with_both_reasons():
    program = load_program(FARM)
    world = World(facts=[empty()], plan_fails={"lama", "ff"})
    report = AppController(program, world, world, world,
                           ControllerConfig(transitions=1, planner="lama", fallback_planner="ff")).run()
    assert not report.completed
    assert "lama: unsolvable" in report.stop_reason and "ff: unsolvable" in report.stop_reason
    assert ("dispatch",) not in world.calls


def test_a_violated_maintenance_goal_aborts_the_plan():
    program = load_program(FARM)
    world = World(facts=[empty()])
    ctl = AppController(program, world, world, world, ControllerConfig(transitions=1))
    assert ctl.run().completed
    world.breaks = Proposition("planted", (("x", "pos1"),))
    ctl.config = ControllerConfig(transitions=1)
    report = ctl.run()
    assert not report.completed
    assert "maintenance goal violated" in report.stop_reason and "(planted pos1)" in report.stop_reason


def test_report_breakdown_and_lines():
    program = load_program(FARM)
    world = World(facts=[empty()])
    report = AppController(program, world, world, world, ControllerConfig(transitions=5)).run()
    b = breakdown(report)
    assert b["dispatch_exec_sim"] == 5 * 3.0
    assert b["move_sim"] == 5 * 2.0 and b["rest_sim"] == 5 * 1.0
    assert b["planner_limit"] == 5 * 5.0
    assert "d1 p1 -> p2" in progress_line(report.transitions[1])
    assert "Cost (move actions)" in table(report)
    assert '"sequence"' in to_json(report)


# --- issue 12: replans after a broker or device fault back off ---------------------------------
class FaultyWorld(World):
    """The broker is down for the first ``outage`` dispatches: each fails at once with the client's reason."""

    def __init__(self, outage, reason="action 0 (move) failed: not connected to the FarmBot broker 127.0.0.1:1883; "
                                      "move_absolute not sent", **kw):
        super().__init__(**kw)
        self.outage, self.reason = outage, reason

    def dispatch(self, after_action):
        if self.outage:
            self.outage -= 1
            self.calls.append(("dispatch",))
            return DispatchOutcome(False, False, self.reason, ())
        return super().dispatch(after_action)


class FakeTime:
    def __init__(self):
        self.now, self.sleeps = 0.0, []

    def clock(self):
        return self.now

    def sleep(self, s):
        self.sleeps.append(s)
        self.now += s


def _one_transition():
    return load_program({"States": ["s", "t"], "Transitions": [
        {"name": "go", "StartState": "s", "EndState": "t",
         "AchievementGoals": [{"predicate": "done", "parameters": {}}]}]})


def test_a_30_s_broker_outage_is_survived_with_exponential_back_off():
    world, t = FaultyWorld(outage=5), FakeTime()
    report = AppController(_one_transition(), world, world, world, ControllerConfig(transitions=1, max_replans=2),
                           clock=t.clock, sleep=t.sleep).run()
    assert report.completed, report.stop_reason
    assert t.now == 1 + 2 + 4 + 8 + 16 >= 30                  # waited 1, 2, 4, 8, 16 s
    assert report.transitions[0].replans == 5


def test_the_back_off_is_bounded_and_a_longer_outage_ends_the_run():
    world, t = FaultyWorld(outage=100), FakeTime()
    cfg = ControllerConfig(transitions=1, max_replans=1, backoff_max=4.0, max_fault_replans=4)
    report = AppController(_one_transition(), world, world, world, cfg, clock=t.clock, sleep=t.sleep).run()
    assert not report.completed and "not connected to the FarmBot broker" in report.stop_reason
    assert t.now == 1 + 2 + 4 + 4                               # capped at backoff_max
    assert world.calls.count(("dispatch",)) == 4 + 1 + 1        # fault replans, then max_replans, then stop


def test_an_action_the_device_refuses_is_replanned_without_waiting():
    world, t = FaultyWorld(outage=1, reason="action 1 (water_plant) failed: device refused: no tool"), FakeTime()
    report = AppController(_one_transition(), world, world, world, ControllerConfig(transitions=1),
                           clock=t.clock, sleep=t.sleep).run()
    assert report.completed and t.sleeps == []


def test_a_stop_request_during_the_back_off_ends_it_at_once():
    world, t = FaultyWorld(outage=100), FakeTime()
    ctl = AppController(_one_transition(), world, world, world, ControllerConfig(transitions=1),
                        clock=t.clock, sleep=lambda s: (t.sleep(s), ctl.request_stop()))
    report = ctl.run()
    assert t.now <= 0.5 and not report.completed and "stop" in report.stop_reason


# --- issue 12 item 11: a locked device stops the run at once -----------------------------------
ESTOP = ('action 0 (move home posd) failed: (move home posd): e-stop: device_1 refused move/move_absolute: '
         'Movement failed. "Emergency locked"; the gantry stopped at (647.9, 400.0, 0.0), at no garden '
         'position: farmbot-at stoppos')


def _recorder(saved):
    """A ProgressPort that appends every progress it is given to ``saved``."""
    class Store:
        def started(self, progress):
            saved.append(progress)

        def finished(self, record, progress):
            saved.append(progress)
    return Store

def test_an_estop_stops_the_run_at_once_and_a_resume_replans_the_pending_transition():
    from farmbot_rosplan.app.controller import Progress
    world, t = FaultyWorld(outage=1, reason=ESTOP, facts=[empty()]), FakeTime()
    saved = []

    Store = _recorder(saved)

    cfg = ControllerConfig(transitions=2, max_replans=2)
    report = AppController(load_program(FARM), world, world, world, cfg,
                           clock=t.clock, sleep=t.sleep, progress=Store()).run()
    assert not report.completed
    assert "emergency-stopped" in report.stop_reason and "Emergency locked" in report.stop_reason
    assert "emergency_unlock" in report.stop_reason
    assert world.calls == [("plan", "lama"), ("dispatch",)]       # no replan against the locked device
    assert t.sleeps == [] and report.transitions == ()
    assert saved[-1].pending == "d0"                              # left pending for a resume
    # unlocked (the next dispatch succeeds), a resume realizes d0 again and goes on
    resumed = AppController(load_program(FARM), world, world, world, cfg, clock=t.clock, sleep=t.sleep,
                            resume=Progress(saved[-1].state, saved[-1].history, saved[-1].pending)).run()
    assert resumed.completed, resumed.stop_reason
    assert resumed.sequence == ("d0", "d1") and dict(resumed.history)["d0"] == 1


# --- issue 13 item 3: SIGINT/SIGTERM stops after the action in progress --------------------------
def test_a_stop_during_a_dispatch_keeps_the_transition_pending_and_reports_what_it_did():
    import json
    saved = []

    Store = _recorder(saved)

    class Stopped(World):
        def dispatch(self, after_action):      # the stop came during the move; the dispatcher sent no more
            self.calls.append(("dispatch",))
            ctl.request_stop()
            move = ActionRecord(0, "move", ("a", "b"), wall=3.0, device=3.0, succeeded=True)
            return DispatchOutcome(False, False, "cancelled before action [1] (water_plant a)", (move,))

    world = Stopped(facts=[empty()])
    ctl = AppController(load_program(FARM), world, world, world, ControllerConfig(transitions=3), progress=Store())
    report = ctl.run()
    assert world.calls == [("plan", "lama"), ("dispatch",)]      # no replan, no fallback
    assert report.transitions == () and report.stop_reason == "stop requested" and not report.completed
    assert saved[-1].pending == "d0" and saved[-1].phase == "dispatching"
    assert report.interrupted.name == "d0" and report.interrupted.action_counts == (("move", 1),)
    assert "cancelled before action" in report.interrupted.reason
    data = json.loads(to_json(report))
    assert data["interrupted"]["actions"] == {"move": 1} and data["transitions"] == []
    assert data["breakdown"]["dispatch_exec_wall"] == 0     # the figures hold finished transitions only


def test_a_stop_during_planning_dispatches_nothing():
    class PlanStopped(World):
        def plan(self, planner, time_limit):
            ctl.request_stop()                      # the plan was found as the stop came
            return super().plan(planner, time_limit)

    world = PlanStopped(facts=[empty()])
    ctl = AppController(load_program(FARM), world, world, world, ControllerConfig(transitions=3))
    report = ctl.run()
    assert world.calls == [("plan", "lama")]
    assert report.interrupted.reason == "stopped before dispatching the plan" and report.transitions == ()


# --- issue 22 item 5: a full or read-only disk is said as what it is -----------------------------
def test_a_file_that_cannot_be_written_is_not_no_plan_and_gets_no_fallback():
    class DiskFull(World):
        def plan(self, planner, time_limit):
            self.calls.append(("plan", planner))
            return PlanOutcome(False, planner, 0.01, io_error=True,
                               reason="cannot write /w/problem.pddl: disk full ([Errno 28] No space left on device)")
    world = DiskFull(facts=[empty()])
    report = AppController(load_program(FARM), world, world, world,
                           ControllerConfig(transitions=1, planner="lama", fallback_planner="ff")).run()
    assert not report.completed
    assert "disk full" in report.stop_reason and "no plan found" not in report.stop_reason
    assert world.calls == [("plan", "lama")]          # another planner would meet the same disk


def test_a_store_that_cannot_save_a_transition_stops_the_run_with_the_reason():
    class FullStore:
        def started(self, progress):
            pass

        def finished(self, record, progress):
            raise OSError(28, "No space left on device")
    world = World(facts=[empty()])
    seen = []
    report = AppController(load_program(FARM), world, world, world, ControllerConfig(transitions=3),
                           progress=FullStore(), on_transition=seen.append).run()
    assert not report.completed and len(report.transitions) == 1 and len(seen) == 1
    assert "could not save transition d0" in report.stop_reason and "No space left" in report.stop_reason
