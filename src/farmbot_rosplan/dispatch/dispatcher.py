"""ROSPlan's simple plan dispatcher, without ROS.

For each action in order: ground its operator, check the positive and
negative preconditions against the KB (on failure publish
ACTION_PRECONDITION_FALSE and stop), publish the action, wait for
ACTION_SUCCEEDED_TO_GOAL_STATE or ACTION_FAILED with the same action and
plan id (a per-action timeout), then call the optional ``after_action`` hook,
which may return a reason to stop the dispatch (status ABORTED). At the end
``goal_achieved`` says whether the KB's goals hold.

The dispatcher node (ros/rosplan_plan_dispatcher.py) sets no hook: the APP
controller checks a transition's maintenance goals in its own process after
each action that succeeded (app.pairing.ActionPairing) and stops a
violating dispatch through the node's ``~cancel_dispatch`` (status CANCELLED).

The ROS node calls ``dispatch`` from a service thread and ``on_feedback``
from the subscriber thread; ``cancel`` may come from any thread.
"""
from __future__ import annotations

import enum
import logging
import threading
import time
from dataclasses import dataclass
from typing import Callable, Dict, Optional, Sequence, Tuple

from farmbot_rosplan.dispatch.actions import INFO_REASON, ActionFeedback, DispatchAction, FeedbackStatus, ground
from farmbot_rosplan.errors import InputError
from farmbot_rosplan.kb.interface import KnowledgeInterface, KnowledgeUnreachable
from farmbot_rosplan.kb.items import ItemKind, KnowledgeItem

log = logging.getLogger(__name__)


class DispatchStatus(enum.Enum):
    COMPLETED = "completed"
    PRECONDITION_FALSE = "precondition-false"
    ACTION_FAILED = "action-failed"
    TIMEOUT = "timeout"
    CANCELLED = "cancelled"
    ABORTED = "aborted"          # the after_action hook stopped the dispatch
    ERROR = "error"              # bad plan or KB unreachable
    BUSY = "busy"


@dataclass(frozen=True)
class DispatchResult:
    success: bool
    goal_achieved: bool
    status: DispatchStatus
    message: str = ""
    completed: Tuple[int, ...] = ()          # action ids that succeeded, in order
    failed_action: Optional[DispatchAction] = None
    plan_id: int = 0


#: after_action(action, feedback) -> None to go on, or a reason (str) to stop the dispatch.
AfterAction = Callable[[DispatchAction, ActionFeedback], Optional[str]]


def literal_items(literals) -> Tuple[list, list]:
    """Preconditions as KB query items; equality literals are returned apart."""
    items, equalities = [], []
    for lit in literals:
        if lit.atom.predicate == "=":
            equalities.append(lit)
        else:
            items.append(KnowledgeItem(ItemKind.FACT, name=lit.atom.predicate,
                                       values=tuple(("", a) for a in lit.atom.args), negated=lit.negated))
    return items, equalities


class SimpleDispatcher:
    """Dispatches a plan action by action; see the module docstring."""

    def __init__(self, kb: KnowledgeInterface, publish_action: Callable[[DispatchAction], None],
                 publish_feedback: Optional[Callable[[ActionFeedback], None]] = None,
                 action_timeout: float = 120.0, after_action: Optional[AfterAction] = None,
                 check_preconditions: bool = True):
        if action_timeout <= 0:
            raise InputError(f"action_timeout must be positive, got {action_timeout}")
        self.kb = kb
        self.publish_action = publish_action
        self.publish_feedback = publish_feedback or (lambda fb: None)
        self.action_timeout = float(action_timeout)
        self.after_action = after_action
        self.check_preconditions = check_preconditions
        self._cond = threading.Condition()
        self._feedback: Dict[int, ActionFeedback] = {}   # action_id -> final feedback of this plan
        self._plan_id = -1
        self._busy = False
        self._cancelled = False
        self._abandoned = False          # cancelled without waiting for the current action

    # -------------------------------------------------------------- threads

    def on_feedback(self, feedback: ActionFeedback) -> None:
        """Feedback from an action interface (any thread)."""
        if feedback.status not in (FeedbackStatus.ACTION_SUCCEEDED_TO_GOAL_STATE, FeedbackStatus.ACTION_FAILED):
            return
        with self._cond:
            if feedback.plan_id != self._plan_id:
                return
            self._feedback[feedback.action_id] = feedback
            self._cond.notify_all()

    def cancel(self, after_current: bool = False) -> bool:
        """Stop the running dispatch: no further action is dispatched; False if none runs (or it
        was already cancelled so).

        ``after_current`` (ROSPlan's cancel_dispatch): the action being executed is still waited
        for and reported, within its timeout. Otherwise its result is no longer awaited (a stuck
        action, a shutdown)."""
        with self._cond:
            if not self._busy or (self._cancelled and (after_current or self._abandoned)):
                return False
            self._cancelled = True
            self._abandoned = self._abandoned or not after_current
            self._cond.notify_all()
            return True

    @property
    def busy(self) -> bool:
        return self._busy

    # -------------------------------------------------------------- dispatch

    def dispatch(self, actions: Sequence[DispatchAction], after_action: Optional[AfterAction] = None) -> DispatchResult:
        with self._cond:
            if self._busy:
                return DispatchResult(False, False, DispatchStatus.BUSY, "a plan is already being dispatched")
            self._busy = True
            self._cancelled = self._abandoned = False
            self._plan_id += 1
            self._feedback = {}
            plan_id = self._plan_id
        hook = after_action or self.after_action
        try:
            return self._run([a.with_plan_id(plan_id) for a in actions], plan_id, hook)
        finally:
            with self._cond:
                self._busy = False

    def _run(self, actions, plan_id, hook) -> DispatchResult:
        completed = []

        def stop(status, message, failed=None):
            log.warning("dispatch of plan %d stopped: %s", plan_id, message)
            return DispatchResult(False, self._goal_achieved(), status, message, tuple(completed), failed, plan_id)

        log.info("dispatching plan %d: %d actions", plan_id, len(actions))
        for action in actions:
            if self._cancelled:
                return stop(DispatchStatus.CANCELLED, f"cancelled before action {action}")
            try:
                ground_op = ground(action, self.kb.operator(action.name))
            except InputError as err:
                return stop(DispatchStatus.ERROR, f"action {action}: {err.reason}", action)
            except KnowledgeUnreachable as err:
                return stop(DispatchStatus.ERROR, f"action {action}: {err}", action)
            if self.check_preconditions:
                false = self._false_preconditions(ground_op)
                if false is None:
                    return stop(DispatchStatus.ERROR, f"action {action}: the KB could not be queried", action)
                if false:
                    self.publish_feedback(ActionFeedback(action.action_id, plan_id,
                                                         FeedbackStatus.ACTION_PRECONDITION_FALSE,
                                                         ((INFO_REASON, "false: " + ", ".join(false)),)))
                    return stop(DispatchStatus.PRECONDITION_FALSE,
                                f"preconditions of {action} do not hold: {', '.join(false)}", action)
            log.debug("dispatching %s", action)   # per action: rosout costs more than the dispatch itself
            self.publish_action(action)
            feedback = self._wait(action)
            if feedback is None:
                if self._abandoned:
                    return stop(DispatchStatus.CANCELLED, f"cancelled during action {action}", action)
                return stop(DispatchStatus.TIMEOUT,
                            f"no result for action {action} within {self.action_timeout:g} s", action)
            if feedback.status == FeedbackStatus.ACTION_FAILED:
                reason = feedback.reason or "no reason given"
                return stop(DispatchStatus.ACTION_FAILED, f"action {action} failed: {reason}", action)
            completed.append(action.action_id)
            if hook is not None:
                try:
                    reason = hook(action, feedback)
                except Exception as err:  # a broken hook must not leave the dispatcher stuck
                    log.exception("after_action hook raised")
                    reason = f"after_action hook raised {type(err).__name__}: {err}"
                if reason:
                    return stop(DispatchStatus.ABORTED, f"stopped after action {action}: {reason}")
        achieved = self._goal_achieved()
        message = "" if achieved else "every action succeeded but the KB goals do not all hold"
        log.info("plan %d dispatched: goal achieved %s", plan_id, achieved)
        return DispatchResult(True, achieved, DispatchStatus.COMPLETED, message, tuple(completed), None, plan_id)

    def _wait(self, action: DispatchAction) -> Optional[ActionFeedback]:
        deadline = time.monotonic() + self.action_timeout
        with self._cond:
            while action.action_id not in self._feedback and not self._abandoned:
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                self._cond.wait(left)
            return self._feedback.get(action.action_id)

    def _false_preconditions(self, ground_op):
        items, equalities = literal_items(ground_op.precondition)
        false = []
        for lit in equalities:
            a, b = (x.lower() for x in lit.atom.args)
            if (a == b) == lit.negated:
                false.append(f"(not (= {a} {b}))" if lit.negated else f"(= {a} {b})")
        if items:
            try:
                result = self.kb.query(items)
            except Exception as err:
                log.error("precondition query failed: %s", err)
                return None
            false.extend(str(item) for item in result.false_items)
        return false

    def _goal_achieved(self) -> bool:
        try:
            goals = self.kb.goals()
            if not goals:
                return True
            return self.kb.query(goals).all_true
        except Exception as err:
            log.error("goal check failed: %s", err)
            return False
