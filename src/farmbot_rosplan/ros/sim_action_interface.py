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

from dataclasses import dataclass
from typing import Tuple

import rospy

from farmbot_rosplan.names import ACTION_DISPATCH, ACTION_FEEDBACK, KNOWLEDGE_BASE_NODE
from farmbot_rosplan.ros.action_interface import RosActionInterface
from farmbot_rosplan.ros.common import StopAfterRun, param, route_logging_to_rosout
from farmbot_rosplan.ros.knowledge_client import KnowledgeServiceClient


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


def main(argv=None) -> None:
    """The sim_action_interface node: every served action succeeds (or fails as configured)."""
    from farmbot_rosplan.dispatch.sim import SimulatedActionInterface
    rospy.init_node("sim_action_interface", argv=argv, disable_signals=True)
    StopAfterRun().install()   # on SIGINT/SIGTERM: up until the APP run has stopped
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
