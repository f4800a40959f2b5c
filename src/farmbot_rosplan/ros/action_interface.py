"""RosActionInterface: puts a core ActionInterface on the dispatcher's topics.

Other engineers' nodes instantiate it with their core interface::

    node = RosActionInterface(FarmbotActionInterface(...))
    if node.setup(timeout=30): rospy.spin()

Subscribes to the dispatcher's action_dispatch, runs the actions it serves
one at a time in a worker thread (so a long action never blocks the
subscriber), publishes action_feedback, and reaches the KB through
KnowledgeServiceClient (kb.KnowledgeInterface over the KB node's services).
The nodes that use it: ros.sim_action_interface, ros.farmbot_action_interface.
"""
from __future__ import annotations

import queue
import threading
from typing import Optional

import rospy

from farmbot_rosplan import msg as fm
from farmbot_rosplan.dispatch.action_interface import ActionInterface
from farmbot_rosplan.names import ACTION_DISPATCH, ACTION_FEEDBACK, KNOWLEDGE_BASE_NODE
from farmbot_rosplan.ros import convert
from farmbot_rosplan.ros.common import await_subscriber
from farmbot_rosplan.ros.knowledge_client import KnowledgeServiceClient

class RosActionInterface:
    """ROS wrapper of a core ActionInterface (see the module docstring)."""

    def __init__(self, core: ActionInterface, knowledge_base: str = KNOWLEDGE_BASE_NODE,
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
