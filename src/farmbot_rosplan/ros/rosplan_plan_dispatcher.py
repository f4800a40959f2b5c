"""rosplan_plan_dispatcher: ROSPlan's simple plan dispatcher.

Parameters (read once):
  ~knowledge_base   KB node (default rosplan_knowledge_base)
  ~plan_topic       default rosplan_parsing_interface/complete_plan (in the node's namespace)
  ~action_timeout   seconds to wait for each action's result (default 120)

Services: ~dispatch_plan (DispatchService: success, goal_achieved, trailing message),
          ~cancel_dispatch (std_srvs/Empty; as ROSPlan's: no further action is dispatched, the
          current one is waited for and reported)
Actions:  ~dispatch_plan_action (NonBlockingDispatch; cancelling the goal stops the dispatch at once,
          without waiting for the current action)
Topics:   publishes ~action_dispatch (ActionDispatch) and ACTION_PRECONDITION_FALSE on
          ~action_feedback; listens on ~action_feedback (ActionFeedback)

A received plan is dispatched once, as ROSPlan's dispatcher does: parse again to dispatch again.
On SIGINT/SIGTERM it dispatches no further action and stays up while the APP run stops
(ros.common.StopAfterRun), so that the current action's feedback still comes through.
"""
from __future__ import annotations

import threading
from typing import Optional, Tuple

import actionlib
import rospy
from std_srvs.srv import Empty, EmptyResponse

from farmbot_rosplan import msg as fm
from farmbot_rosplan import srv as fs
from farmbot_rosplan.dispatch.actions import DispatchAction
from farmbot_rosplan.dispatch.dispatcher import DispatchResult, DispatchStatus, SimpleDispatcher
from farmbot_rosplan.dispatch.node_params import PLAN_DISPATCHER, DispatcherConfig
from farmbot_rosplan.ros import convert
from farmbot_rosplan.ros.common import StopAfterRun, await_subscriber, guarded, route_logging_to_rosout
from farmbot_rosplan.ros.knowledge_client import KnowledgeServiceClient
from farmbot_rosplan.ros.params import node_config


#: seconds dispatch_plan waits for a plan still on its way from the parsing interface
PLAN_GRACE = 3.0




class PlanDispatcherNode:
    def __init__(self, config: DispatcherConfig, kb: KnowledgeServiceClient):
        self.config, self.kb = config, kb
        self.plan: Optional[Tuple[DispatchAction, ...]] = None
        self.plan_lock = threading.Condition()
        self.dispatcher: Optional[SimpleDispatcher] = None
        self.action_server = None

    def setup(self) -> None:
        self.dispatch_pub = rospy.Publisher("~action_dispatch", fm.ActionDispatch, queue_size=100)
        self.feedback_pub = rospy.Publisher("~action_feedback", fm.ActionFeedback, queue_size=100)
        self.dispatcher = SimpleDispatcher(
            self.kb, self._publish_action,
            lambda fb: self.feedback_pub.publish(convert.feedback_to_msg(fb)),
            action_timeout=self.config.action_timeout)
        rospy.Subscriber("~action_feedback", fm.ActionFeedback, self._on_feedback, queue_size=100, tcp_nodelay=True)
        rospy.Subscriber(self.config.plan_topic, fm.CompletePlan, self._on_plan, queue_size=1)
        rospy.Service("~dispatch_plan", fs.DispatchService, self.dispatch_service)
        rospy.Service("~cancel_dispatch", Empty, self.cancel)
        self.action_server = actionlib.SimpleActionServer("~dispatch_plan_action", fm.NonBlockingDispatchAction,
                                                          execute_cb=self.dispatch_action, auto_start=False)
        self.action_server.register_preempt_callback(self.dispatcher.cancel)
        self.action_server.start()

    def _publish_action(self, action) -> None:
        if self.dispatch_pub.get_num_connections() == 0:
            # nobody listens yet: give action interfaces a moment to connect rather than lose the action
            await_subscriber(self.dispatch_pub, 10.0)
        self.dispatch_pub.publish(convert.dispatch_to_msg(action))

    def _on_plan(self, msg) -> None:
        with self.plan_lock:
            self.plan = tuple(convert.dispatch_from_msg(a) for a in msg.plan)
            self.plan_lock.notify_all()
        rospy.loginfo("plan received: %d actions", len(msg.plan))

    def _on_feedback(self, msg) -> None:
        fb = convert.feedback_from_msg(msg)
        if fb is None:
            rospy.logwarn("ignoring feedback with unknown status %d for action %d", msg.status, msg.action_id)
            return
        self.dispatcher.on_feedback(fb)
        if self.action_server is not None and self.action_server.is_active():
            self.action_server.publish_feedback(fm.NonBlockingDispatchFeedback(msg))

    def run(self) -> DispatchResult:
        with self.plan_lock:
            # parse_plan answers before its latched complete_plan reaches us: give it a moment
            self.plan_lock.wait_for(lambda: self.plan is not None, timeout=PLAN_GRACE)
            plan, self.plan = self.plan, None
        if plan is None:
            return DispatchResult(False, False, DispatchStatus.ERROR,
                                  f"no plan received on {self.config.plan_topic}: call parse_plan first")
        if self.dispatcher.busy:
            with self.plan_lock:
                if self.plan is None:
                    self.plan = plan     # keep it for when the running dispatch ends
            return DispatchResult(False, False, DispatchStatus.BUSY, "a plan is already being dispatched")
        return self.dispatcher.dispatch(plan)

    @guarded(lambda reason: fs.DispatchServiceResponse(False, False, reason))
    def dispatch_service(self, req):
        result = self.run()
        return fs.DispatchServiceResponse(result.success, result.goal_achieved, result.message)

    def dispatch_action(self, goal) -> None:
        try:
            result = self.run()
        except Exception as err:  # the action server must always answer
            result = DispatchResult(False, False, DispatchStatus.ERROR, str(err))
        msg = fm.NonBlockingDispatchResult(success=result.success, goal_achieved=result.goal_achieved,
                                           message=result.message)
        if result.status == DispatchStatus.CANCELLED and self.action_server.is_preempt_requested():
            self.action_server.set_preempted(msg, result.message)
        elif result.success:
            self.action_server.set_succeeded(msg)
        else:
            self.action_server.set_aborted(msg, result.message)

    @guarded(None)
    def cancel(self, req):
        if self.dispatcher.cancel(after_current=True):
            rospy.loginfo("dispatch cancelled: no further action")
        return EmptyResponse()


def main(argv=None) -> None:
    rospy.init_node("rosplan_plan_dispatcher", argv=argv, disable_signals=True)
    route_logging_to_rosout()
    config = node_config("rosplan_plan_dispatcher", DispatcherConfig, PLAN_DISPATCHER)
    node = PlanDispatcherNode(config, KnowledgeServiceClient(config.knowledge_base))
    node.setup()
    StopAfterRun(on_signal=lambda: node.dispatcher.cancel(after_current=True)).install()
    # actionlib's execute thread is not a daemon: a dispatch waiting for an action that never
    # answers kept the process alive until roslaunch's SIGKILL; cancelling wakes it at once
    rospy.on_shutdown(node.dispatcher.cancel)
    rospy.spin()
