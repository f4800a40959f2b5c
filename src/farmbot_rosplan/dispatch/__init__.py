"""Plan parsing to dispatch actions, the simple dispatcher, the action-interface base."""
from farmbot_rosplan.dispatch.action_interface import ActionInterface, ActionOutcome
from farmbot_rosplan.dispatch.actions import (ActionFeedback, DispatchAction, FeedbackStatus, PlanDomainError,
                                              ground, parse_plan, plan_text)
from farmbot_rosplan.dispatch.dispatcher import DispatchResult, DispatchStatus, SimpleDispatcher
from farmbot_rosplan.dispatch.sim import SimulatedActionInterface

__all__ = ["ActionInterface", "ActionOutcome", "ActionFeedback", "DispatchAction",
           "FeedbackStatus", "PlanDomainError", "ground", "parse_plan", "plan_text",
           "DispatchResult", "DispatchStatus", "SimpleDispatcher", "SimulatedActionInterface"]
