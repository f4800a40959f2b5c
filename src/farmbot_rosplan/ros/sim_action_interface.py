"""sim_action_interface: a simulated action interface node (every served action succeeds, or fails as set).

Serves the dispatcher's actions through ros.action_interface.RosActionInterface
with the core dispatch.sim.SimulatedActionInterface.

Parameters (read once):
  ~knowledge_base     default rosplan_knowledge_base
  ~action_dispatch_topic  default rosplan_plan_dispatcher/action_dispatch (relative: in the node's namespace)
  ~action_feedback_topic  default rosplan_plan_dispatcher/action_feedback
  ~action_names       operators served (list or comma-separated; default: every operator of the domain)
  ~duration           seconds each simulated action takes (default 0)
  ~failure_probability  (default 0), ~seed (default 0)
  ~fail_on            actions that fail: "name", "name arg ...", or "#action_id"

Topics: subscribes to ~action_dispatch_topic (ActionDispatch), publishes
~action_feedback_topic (ActionFeedback); uses the KB's services through
ros.knowledge_client.
"""
from __future__ import annotations

import rospy

from farmbot_rosplan.dispatch.node_params import SIM_ACTION_INTERFACE, SimActionInterfaceConfig
from farmbot_rosplan.ros.action_interface import RosActionInterface
from farmbot_rosplan.ros.common import StopAfterRun, route_logging_to_rosout
from farmbot_rosplan.ros.knowledge_client import KnowledgeServiceClient
from farmbot_rosplan.ros.params import node_config


def main(argv=None) -> None:
    """The sim_action_interface node: every served action succeeds (or fails as configured)."""
    from farmbot_rosplan.dispatch.sim import SimulatedActionInterface
    rospy.init_node("sim_action_interface", argv=argv, disable_signals=True)
    StopAfterRun().install()   # on SIGINT/SIGTERM: up until the APP run has stopped
    route_logging_to_rosout()
    config = node_config("sim_action_interface", SimActionInterfaceConfig, SIM_ACTION_INTERFACE)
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
