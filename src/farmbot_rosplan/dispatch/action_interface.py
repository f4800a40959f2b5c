"""The action-interface base (ROSPlan's RPActionInterface), without ROS.

``handle`` does what RPActionInterface does for a dispatched action it
serves: publish ACTION_ENABLED, run the concrete ``execute``, and on success
apply the operator's effects to the KB (delete effects, then add effects,
then numeric effects such as ``increase total-cost``, which ROSPlan never
applied), then the sensed ``updates`` the action returned (observations win
over the modelled effects); then ACTION_SUCCEEDED_TO_GOAL_STATE. On failure,
ACTION_FAILED with the reason under the key ``reason`` in ``information``.
"""
from __future__ import annotations

import abc
import logging
from dataclasses import dataclass
from typing import Callable, FrozenSet, Tuple

from farmbot_rosplan.dispatch.actions import INFO_REASON, ActionFeedback, DispatchAction, FeedbackStatus, ground
from farmbot_rosplan.errors import FarmbotRosplanError, InputError
from farmbot_rosplan.kb.interface import KnowledgeInterface
from farmbot_rosplan.kb.items import KnowledgeItem, UpdateKind

log = logging.getLogger(__name__)




@dataclass(frozen=True)
class ActionOutcome:
    success: bool
    reason: str = ""
    updates: Tuple[Tuple[UpdateKind, KnowledgeItem], ...] = ()
    #: reported in the success feedback's ``information`` (e.g. device_seconds, weeds_found)
    info: Tuple[Tuple[str, str], ...] = ()


class ActionInterface(abc.ABC):
    """Serves the operators in ``action_names``; subclasses implement ``execute``."""

    action_names: FrozenSet[str] = frozenset()

    def serves(self, action: DispatchAction) -> bool:
        return action.name.lower() in self.action_names

    @abc.abstractmethod
    def execute(self, action: DispatchAction, kb: KnowledgeInterface) -> ActionOutcome:
        """Run the action (blocking); sensed facts go in ``ActionOutcome.updates``."""

    def handle(self, action: DispatchAction, kb: KnowledgeInterface,
               publish_feedback: Callable[[ActionFeedback], None]) -> ActionOutcome:
        publish_feedback(ActionFeedback(action.action_id, action.plan_id, FeedbackStatus.ACTION_ENABLED))
        try:
            outcome = self.execute(action, kb)
        except FarmbotRosplanError as err:
            outcome = ActionOutcome(False, str(err))
        except Exception as err:  # a bug in a concrete action must still answer the dispatcher
            log.exception("action %s raised", action)
            outcome = ActionOutcome(False, f"{type(err).__name__}: {err}")
        if not outcome.success and outcome.updates:
            # what a failed action observed (an e-stop: where the gantry stopped); no effects
            try:
                kb.update_array([k for k, _ in outcome.updates], [i for _, i in outcome.updates])
            except Exception as err:  # refused or unreachable: the failure still says why it failed
                outcome = ActionOutcome(False, f"{outcome.reason}; the KB did not take what it observed: {err}")
        if outcome.success:
            try:
                kb.apply_effects(ground(action, kb.operator(action.name)))
                if outcome.updates:
                    kb.update_array([k for k, _ in outcome.updates], [i for _, i in outcome.updates])
            except InputError as err:
                outcome = ActionOutcome(False, f"the action succeeded but the KB refused its effects: {err.reason}",
                                        outcome.updates)
            except Exception as err:  # the KB may be unreachable
                outcome = ActionOutcome(False, f"the action succeeded but updating the KB failed: {err}",
                                        outcome.updates)
        if outcome.success:
            log.info("action %s succeeded", action)
            publish_feedback(ActionFeedback(action.action_id, action.plan_id,
                                            FeedbackStatus.ACTION_SUCCEEDED_TO_GOAL_STATE, tuple(outcome.info)))
        else:
            log.warning("action %s failed: %s", action, outcome.reason)
            publish_feedback(ActionFeedback(action.action_id, action.plan_id, FeedbackStatus.ACTION_FAILED,
                                            ((INFO_REASON, outcome.reason or "no reason given"),)))
        return outcome
