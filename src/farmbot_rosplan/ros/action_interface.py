"""RosActionInterface: puts a core ActionInterface on the dispatcher's topics.

Other engineers' nodes instantiate it with their core interface::

    node = RosActionInterface(FarmbotActionInterface(...))
    if node.setup(timeout=30): rospy.spin()

Subscribes to the dispatcher's action_dispatch, runs the actions it serves
one at a time in a worker thread (so a long action never blocks the
subscriber), publishes action_feedback, and reaches the KB through
KnowledgeServiceClient (kb.KnowledgeInterface over the KB node's services).

Parameters of the ``sim_action_interface`` node (read once):
  ~knowledge_base     default rosplan_knowledge_base
  ~action_dispatch_topic  default rosplan_plan_dispatcher/action_dispatch (relative: in the node's namespace)
  ~action_feedback_topic  default rosplan_plan_dispatcher/action_feedback
  ~action_names       operators served (list or comma-separated; default: every operator of the domain)
  ~duration           seconds each simulated action takes (default 0)
  ~failure_probability  (default 0), ~seed (default 0)
  ~fail_on            actions that fail: "name", "name arg ...", or "#action_id"
"""
from __future__ import annotations

import queue
import threading
from dataclasses import dataclass
from typing import Optional, Tuple

import rospy

from farmbot_rosplan import msg as fm
from farmbot_rosplan.dispatch.action_interface import ActionInterface
from farmbot_rosplan.names import ACTION_DISPATCH, ACTION_FEEDBACK, KNOWLEDGE_BASE_NODE
from farmbot_rosplan.ros import convert
from farmbot_rosplan.ros.common import await_subscriber, param, route_logging_to_rosout
from farmbot_rosplan.ros.knowledge_client import KnowledgeServiceClient

class RosActionInterface:
    """ROS wrapper of a core ActionInterface (see the module docstring)."""

    def __init__(self, core: ActionInterface, knowledge_base: str = "rosplan_knowledge_base",
                 dispatch_topic: str = ACTION_DISPATCH, feedback_topic: str = ACTION_FEEDBACK,
                 kb: Optional[KnowledgeServiceClient] = None):
        self.core = core
        self.kb = kb or KnowledgeServiceClient(knowledge_base)
        self.dispatch_topic, self.feedback_topic = dispatch_topic, feedback_topic
        self._queue: "queue.Queue" = queue.Queue()
        self._worker: Optional[threading.Thread] = None
        self.pub = None

    def setup(self, timeout: Optional[float] = 30.0) -> bool:
        """Wait for the KB, then connect; False if the KB did not come up in time."""
        if not self.kb.wait(timeout):
            rospy.logerr("action interface: knowledge base %s not available", self.kb.prefix)
            return False
        self.pub = rospy.Publisher(self.feedback_topic, fm.ActionFeedback, queue_size=100)
        self._worker = threading.Thread(target=self._work, name="action-interface", daemon=True)
        self._worker.start()
        rospy.Subscriber(self.dispatch_topic, fm.ActionDispatch, self._on_dispatch, queue_size=100, tcp_nodelay=True)
        rospy.loginfo("action interface ready for: %s", ", ".join(sorted(self.core.action_names)))
        return True

    def _on_dispatch(self, msg) -> None:
        action = convert.dispatch_from_msg(msg)
        if self.core.serves(action):
            self._queue.put(action)

    def _publish(self, feedback) -> None:
        # a result published before the dispatcher's subscriber connected would be lost
        await_subscriber(self.pub, 10.0)
        self.pub.publish(convert.feedback_to_msg(feedback))

    def _work(self) -> None:
        while not rospy.is_shutdown():
            try:
                action = self._queue.get(timeout=0.5)
            except queue.Empty:
                continue
            try:
                self.core.handle(action, self.kb, self._publish)
            except Exception as err:  # keep serving the next action
                rospy.logerr("action interface: %s raised %s", action, err)


@dataclass(frozen=True)
class SimActionInterfaceConfig:
    """The sim_action_interface node's parameters (the simulated FarmBot's are ``sim.config.SimConfig``)."""
    knowledge_base: str = KNOWLEDGE_BASE_NODE
    action_dispatch_topic: str = ACTION_DISPATCH
    action_feedback_topic: str = ACTION_FEEDBACK
    action_names: Tuple[str, ...] = ()
    duration: float = 0.0
    failure_probability: float = 0.0
    seed: int = 0
    fail_on: Tuple[str, ...] = ()

    @staticmethod
    def from_params() -> "SimActionInterfaceConfig":
        d = SimActionInterfaceConfig()
        return SimActionInterfaceConfig(param("knowledge_base", d.knowledge_base),
                                        param("action_dispatch_topic", d.action_dispatch_topic),
                                        param("action_feedback_topic", d.action_feedback_topic),
                                        _names(rospy.get_param("~action_names", [])), param("duration", d.duration),
                                        param("failure_probability", d.failure_probability), param("seed", d.seed),
                                        _names(rospy.get_param("~fail_on", []), lower=True))


def _names(value, lower=True) -> Tuple[str, ...]:
    if isinstance(value, str):
        value = value.split(",")
    return tuple(v.strip().lower() if lower else v.strip() for v in value or () if str(v).strip())


def sim_main(argv=None) -> None:
    """The sim_action_interface node: every served action succeeds (or fails as configured)."""
    from farmbot_rosplan.dispatch.sim import SimulatedActionInterface
    rospy.init_node("sim_action_interface", argv=argv)
    route_logging_to_rosout()
    config = SimActionInterfaceConfig.from_params()
    kb = KnowledgeServiceClient(config.knowledge_base)
    if not kb.wait(60.0):
        rospy.logfatal("sim_action_interface: no knowledge base at %s", kb.prefix)
        raise SystemExit(1)
    names = config.action_names or kb.operator_names()
    core = SimulatedActionInterface(names, duration=config.duration, failure_probability=config.failure_probability,
                                    fail_on=config.fail_on, seed=config.seed)
    node = RosActionInterface(core, dispatch_topic=config.action_dispatch_topic,
                              feedback_topic=config.action_feedback_topic, kb=kb)
    if node.setup(timeout=60.0):
        rospy.spin()
