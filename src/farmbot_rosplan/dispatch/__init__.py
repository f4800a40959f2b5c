"""Plan parsing to dispatch actions, the simple dispatcher, the action-interface base."""
from farmbot_rosplan.dispatch.action_interface import ActionInterface, ActionOutcome, KnowledgeClient
from farmbot_rosplan.dispatch.actions import (ActionFeedback, DispatchAction, FeedbackStatus, PlanDomainError,
                                              ground, parse_plan, plan_text)
from farmbot_rosplan.dispatch.dispatcher import (DispatcherKnowledge, DispatchResult, DispatchStatus,
                                                 SimpleDispatcher)
from farmbot_rosplan.dispatch.sim import SimulatedActionInterface

__all__ = ["ActionInterface", "ActionOutcome", "KnowledgeClient", "ActionFeedback", "DispatchAction",
           "FeedbackStatus", "PlanDomainError", "ground", "parse_plan", "plan_text", "DispatcherKnowledge",
           "DispatchResult", "DispatchStatus", "SimpleDispatcher", "SimulatedActionInterface"]
