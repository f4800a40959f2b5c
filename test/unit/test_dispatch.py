"""Plan parsing, the simple dispatcher and the action-interface base, in-process (no master)."""
import threading

import pytest

from farmbot_rosplan.dispatch import (ActionFeedback, ActionInterface, ActionOutcome, DispatchAction,
                                      DispatchStatus, FeedbackStatus, PlanDomainError, SimpleDispatcher,
                                      SimulatedActionInterface, parse_plan, plan_text)
from farmbot_rosplan.dispatch.actions import INFO_REASON
from farmbot_rosplan.errors import InputError, KnowledgeError
from farmbot_rosplan.kb import UpdateKind, fact
from farmbot_rosplan.pddl.plan import Plan
from testdata import plan_steps

SCENARIO2_PLAN = plan_steps("scenario2-posa-first")


def actions(domain, steps=SCENARIO2_PLAN):
    return parse_plan(Plan.from_steps(steps), domain)


class Harness:
    """A dispatcher whose published actions go straight to a core action interface."""

    def __init__(self, kb, interface, **kwargs):
        self.kb, self.interface = kb, interface
        self.feedback = []
        self.dispatched = []
        self.dispatcher = SimpleDispatcher(kb, self._run, self.feedback.append, **kwargs)

    def _run(self, action):
        self.dispatched.append(action)
        if self.interface is not None and self.interface.serves(action):
            self.interface.handle(action, self.kb, self._feedback)

    def _feedback(self, fb):
        self.feedback.append(fb)
        self.dispatcher.on_feedback(fb)


# -- parsing ----------------------------------------------------------------------

def test_parse_plan_numbers_actions_and_keys_parameters_by_operator_names(domain):
    parsed = actions(domain)
    assert [a.action_id for a in parsed] == list(range(len(SCENARIO2_PLAN)))
    assert parsed[1].name == "put_down_tool"
    assert parsed[1].parameters == (("x", "weederpos"), ("t", "weeder"), ("tr", "weederrack"))
    assert parsed[0].arg("?y") == "weederpos"


def test_parse_plan_refuses_unknown_operators_and_wrong_arity(domain):
    with pytest.raises(PlanDomainError, match=r"plan action 1 \(fly home posa\): unknown operator 'fly'"):
        actions(domain, [("move", "home", "posa"), ("fly", "home", "posa")])
    with pytest.raises(PlanDomainError, match=r"plan action 0 \(move home\): operator move takes 2"):
        actions(domain, [("move", "home")])


def test_plan_text_reads_back_with_the_planners_parser(domain):
    from farmbot_rosplan.planners.parsers import parse_plan_file
    plan = Plan.from_steps(SCENARIO2_PLAN)
    text = plan_text(plan.actions)
    assert text.splitlines()[1] == "1.000: (put_down_tool weederpos weeder weederrack)  [1.000]"
    again = parse_plan_file(text)
    assert [(a.name, a.args) for a in again.actions] == [(a.name, a.args) for a in plan.actions]


# -- the dispatcher -----------------------------------------------------------------

def test_scenario2_plan_succeeds_and_achieves_the_goals(kb, domain):
    sim = SimulatedActionInterface([o.name for o in domain.operators])
    h = Harness(kb, sim)
    result = h.dispatcher.dispatch(actions(domain))
    assert result.success and result.goal_achieved, result.message
    assert result.status == DispatchStatus.COMPLETED
    assert result.completed == tuple(range(12))
    for pos, plant in [("posa", "a"), ("posb", "b"), ("posc", "c"), ("posd", "d")]:
        assert kb.query([fact("watered", pos, plant)]).all_true
    assert kb.query([fact("tool-at", "weederpos", "weeder")]).all_true
    statuses = [f.status for f in h.feedback]
    assert statuses == [FeedbackStatus.ACTION_ENABLED, FeedbackStatus.ACTION_SUCCEEDED_TO_GOAL_STATE] * 12


def test_a_false_precondition_stops_before_dispatching(kb, domain):
    h = Harness(kb, SimulatedActionInterface([o.name for o in domain.operators]))
    plan = actions(domain, [("move", "home", "posa"), ("water_plant", "posa", "a")])  # carries the weeder
    result = h.dispatcher.dispatch(plan)
    assert not result.success and result.status == DispatchStatus.PRECONDITION_FALSE
    assert "(carry-tool wateringnozzle)" in result.message
    assert [a.action_id for a in h.dispatched] == [0]
    assert h.feedback[-1].status == FeedbackStatus.ACTION_PRECONDITION_FALSE
    assert h.feedback[-1].action_id == 1
    assert not result.goal_achieved


def test_negative_and_equality_preconditions_are_checked(kb, domain):
    h = Harness(kb, SimulatedActionInterface(["move"]))
    result = h.dispatcher.dispatch(actions(domain, [("move", "home", "home")]))
    assert result.status == DispatchStatus.PRECONDITION_FALSE
    assert "(not (= home home))" in result.message


def test_a_failing_action_stops_and_keeps_only_the_earlier_effects(kb, domain):
    sim = SimulatedActionInterface([o.name for o in domain.operators], fail_on=["water_plant posb b"])
    h = Harness(kb, sim)
    result = h.dispatcher.dispatch(actions(domain))
    assert not result.success and result.status == DispatchStatus.ACTION_FAILED
    assert "simulated failure of (water_plant posb b)" in result.message
    assert result.completed == tuple(range(7))
    assert kb.query([fact("watered", "posa", "a")]).all_true
    assert not kb.query([fact("watered", "posb", "b")]).all_true
    assert kb.query([fact("farmbot-at", "posb")]).all_true
    assert h.feedback[-1].status == FeedbackStatus.ACTION_FAILED
    assert "simulated failure" in h.feedback[-1].reason


def test_no_answer_times_out(kb, domain):
    h = Harness(kb, None, action_timeout=0.05)
    result = h.dispatcher.dispatch(actions(domain)[:1])
    assert result.status == DispatchStatus.TIMEOUT and "within 0.05 s" in result.message


def test_cancel_during_an_action(kb, domain):
    h = Harness(kb, None, action_timeout=600)
    h.interface = None
    original = h._run

    def run_and_cancel(action):
        original(action)
        assert h.dispatcher.cancel()
    h.dispatcher.publish_action = run_and_cancel
    result = h.dispatcher.dispatch(actions(domain))
    assert result.status == DispatchStatus.CANCELLED and not result.success
    assert not h.dispatcher.busy and not h.dispatcher.cancel()


def test_after_action_hook_can_stop_the_dispatch(kb, domain):
    seen = []

    def hook(action, feedback):
        seen.append(action.action_id)
        return "maintenance goal violated" if action.action_id == 2 else None
    h = Harness(kb, SimulatedActionInterface([o.name for o in domain.operators]), after_action=hook)
    result = h.dispatcher.dispatch(actions(domain))
    assert result.status == DispatchStatus.ABORTED and "maintenance goal violated" in result.message
    assert seen == [0, 1, 2] and result.completed == (0, 1, 2)


def test_a_raising_hook_stops_the_dispatch_with_the_reason(kb, domain):
    def hook(action, feedback):
        raise RuntimeError("boom")
    h = Harness(kb, SimulatedActionInterface([o.name for o in domain.operators]))
    result = h.dispatcher.dispatch(actions(domain), after_action=hook)
    assert result.status == DispatchStatus.ABORTED and "RuntimeError: boom" in result.message


def test_feedback_of_another_plan_or_action_is_ignored(kb, domain):
    h = Harness(kb, None, action_timeout=0.05)
    d = h.dispatcher

    def answer_wrongly(action):
        d.on_feedback(ActionFeedback(action.action_id, action.plan_id + 1, FeedbackStatus.ACTION_SUCCEEDED_TO_GOAL_STATE))
        d.on_feedback(ActionFeedback(action.action_id + 1, action.plan_id, FeedbackStatus.ACTION_SUCCEEDED_TO_GOAL_STATE))
        d.on_feedback(ActionFeedback(action.action_id, action.plan_id, FeedbackStatus.ACTION_ENABLED))
    d.publish_action = answer_wrongly
    assert d.dispatch(actions(domain)[:1]).status == DispatchStatus.TIMEOUT


def test_feedback_from_another_thread(kb, domain):
    """The ROS shape: the action interface answers from its own thread."""
    sim = SimulatedActionInterface([o.name for o in domain.operators])
    d = None

    def publish(action):
        threading.Thread(target=sim.handle, args=(action, kb, d.on_feedback)).start()
    d = SimpleDispatcher(kb, publish, action_timeout=120)
    result = d.dispatch(actions(domain))
    assert result.success and result.goal_achieved


def test_a_second_dispatch_while_busy_is_refused(kb, domain):
    inner = []
    d = None

    def publish(action):
        inner.append(d.dispatch(actions(domain)[:1]))
        d.on_feedback(ActionFeedback(action.action_id, action.plan_id, FeedbackStatus.ACTION_SUCCEEDED_TO_GOAL_STATE))
    d = SimpleDispatcher(kb, publish, check_preconditions=False)
    d.dispatch(actions(domain)[:1])
    assert inner[0].status == DispatchStatus.BUSY


def test_an_empty_plan_succeeds_only_if_the_goals_hold(kb):
    d = SimpleDispatcher(kb, lambda a: None)
    result = d.dispatch(())
    assert result.success and not result.goal_achieved
    kb.update(UpdateKind.REMOVE_GOAL, fact("watered", "", ""))
    assert d.dispatch(()).goal_achieved


# -- the action-interface base ----------------------------------------------------

class Sensing(ActionInterface):
    action_names = frozenset({"check_need_water"})

    def __init__(self, wet):
        self.wet = wet

    def execute(self, action, kb):
        x, p = action.arg("x"), action.arg("p")
        if self.wet:
            return ActionOutcome(True, updates=((UpdateKind.REMOVE_KNOWLEDGE, fact("need-water", x, p)),
                                                (UpdateKind.ADD_KNOWLEDGE, fact("not-need-water", x, p))))
        return ActionOutcome(True)


def test_handle_applies_effects_then_sensed_updates(kb):
    kb.update_array([UpdateKind.REMOVE_KNOWLEDGE, UpdateKind.ADD_KNOWLEDGE, UpdateKind.REMOVE_KNOWLEDGE,
                     UpdateKind.ADD_KNOWLEDGE],
                    [fact("farmbot-at", "home"), fact("farmbot-at", "posa"), fact("carry-tool", "weeder"),
                     fact("carry-tool", "soilsensor")])
    action = DispatchAction(0, 0, "check_need_water", (("x", "posa"), ("p", "a")))
    feedback = []
    outcome = Sensing(wet=True).handle(action, kb, feedback.append)
    assert outcome.success
    assert kb.query([fact("checked-moisture", "posa", "a"), fact("not-need-water", "posa", "a"),
                     fact("need-water", "posa", "a", negated=True)]).all_true
    assert [f.status for f in feedback] == [FeedbackStatus.ACTION_ENABLED, FeedbackStatus.ACTION_SUCCEEDED_TO_GOAL_STATE]


class Raising(ActionInterface):
    action_names = frozenset({"move"})

    def execute(self, action, kb):
        raise ValueError("motor stalled")


def test_an_exception_in_execute_is_an_action_failed_with_the_reason(kb):
    feedback = []
    outcome = Raising().handle(DispatchAction(3, 1, "move", (("x", "home"), ("y", "posa"))), kb, feedback.append)
    assert not outcome.success
    assert feedback[-1] == ActionFeedback(3, 1, FeedbackStatus.ACTION_FAILED,
                                          ((INFO_REASON, "ValueError: motor stalled"),))
    assert kb.query([fact("farmbot-at", "home")]).all_true


class RefusedUpdate(ActionInterface):
    action_names = frozenset({"move"})

    def execute(self, action, kb):
        return ActionOutcome(True, updates=((UpdateKind.ADD_KNOWLEDGE, fact("farmbot-at", "mars")),))


def test_a_refused_sensed_update_fails_the_action(kb):
    feedback = []
    outcome = RefusedUpdate().handle(DispatchAction(0, 0, "move", (("x", "home"), ("y", "posa"))), kb, feedback.append)
    assert not outcome.success and "unknown object 'mars'" in outcome.reason
    assert feedback[-1].status == FeedbackStatus.ACTION_FAILED


def test_simulated_interface_fail_on_by_name_ground_action_or_id_and_probability(kb):
    a = DispatchAction(4, 0, "move", (("x", "home"), ("y", "posa")))
    assert not SimulatedActionInterface(["move"], fail_on=["move"]).execute(a, kb).success
    assert not SimulatedActionInterface(["move"], fail_on=["MOVE  home posa"]).execute(a, kb).success
    assert not SimulatedActionInterface(["move"], fail_on=["#4"]).execute(a, kb).success
    assert SimulatedActionInterface(["move"], fail_on=["#5", "move home posb"]).execute(a, kb).success
    assert not SimulatedActionInterface(["move"], failure_probability=1.0).execute(a, kb).success
    assert SimulatedActionInterface(["move"], failure_probability=0.0).execute(a, kb).success
    slept = []
    SimulatedActionInterface(["move"], duration=2.5, sleep=slept.append).execute(a, kb)
    assert slept == [2.5]
    with pytest.raises(InputError):
        SimulatedActionInterface(["move"], failure_probability=1.5)


def test_seeded_random_failures_repeat(kb):
    a = DispatchAction(0, 0, "move", (("x", "home"), ("y", "posa")))

    def run():
        sim = SimulatedActionInterface(["move"], failure_probability=0.5, seed=7)
        return [sim.execute(a, kb).success for _ in range(20)]
    first = run()
    assert first == run() and True in first and False in first


def test_kb_refusals_are_knowledge_errors(kb):
    with pytest.raises(KnowledgeError):
        kb.update(UpdateKind.ADD_KNOWLEDGE, fact("farmbot-at", "mars"))


def test_cancel_after_current_waits_for_the_action_and_dispatches_no_other(kb, domain):
    """ROSPlan's cancel_dispatch (a SIGINT's stop): the action being executed finishes and is
    reported; the next one is not dispatched."""
    h = Harness(kb, SimulatedActionInterface([o.name for o in domain.operators]), action_timeout=600)
    original = h._run

    def cancel_then_run(action):
        assert h.dispatcher.cancel(after_current=True)     # while the first action runs
        original(action)
    h.dispatcher.publish_action = cancel_then_run
    result = h.dispatcher.dispatch(actions(domain))
    assert result.status == DispatchStatus.CANCELLED and "cancelled before action [1]" in result.message
    assert result.completed == (0,) and [a.action_id for a in h.dispatched] == [0]
    assert [fb.status for fb in h.feedback][-1] == FeedbackStatus.ACTION_SUCCEEDED_TO_GOAL_STATE
    assert kb.query([fact("farmbot-at", "weederpos")]).all_true     # its effects are in the KB
