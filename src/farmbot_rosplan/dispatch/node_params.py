"""The parameters of the dispatch nodes (rosplan_plan_dispatcher, sim_action_interface): each
node's table of ``~`` parameters (name, default, parser) and the frozen config it is read
into with ``ros.params.read_private_config``; the defaults are written here once."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

from farmbot_rosplan.names import ACTION_DISPATCH, ACTION_FEEDBACK, COMPLETE_PLAN, KNOWLEDGE_BASE_NODE
from farmbot_rosplan.params import POSITIVE_SECONDS, SECONDS, TEXT, Float, Int, Names, Param


@dataclass(frozen=True)
class DispatcherConfig:
    knowledge_base: str = KNOWLEDGE_BASE_NODE
    plan_topic: str = COMPLETE_PLAN
    action_timeout: float = 120.0


PLAN_DISPATCHER: Tuple[Param, ...] = (
    Param("knowledge_base", DispatcherConfig.knowledge_base, TEXT, "the KB node"),
    Param("plan_topic", DispatcherConfig.plan_topic, TEXT, "the CompletePlan topic (in the node's namespace)"),
    Param("action_timeout", DispatcherConfig.action_timeout, POSITIVE_SECONDS, "seconds to wait for each action's result"),
)


@dataclass(frozen=True)
class SimActionInterfaceConfig:
    """The sim_action_interface node's parameters (the simulated FarmBot's are ``sim.node_params``)."""
    knowledge_base: str = KNOWLEDGE_BASE_NODE
    action_dispatch_topic: str = ACTION_DISPATCH
    action_feedback_topic: str = ACTION_FEEDBACK
    action_names: Tuple[str, ...] = ()
    duration: float = 0.0
    failure_probability: float = 0.0
    seed: int = 0
    fail_on: Tuple[str, ...] = ()


SIM_ACTION_INTERFACE: Tuple[Param, ...] = (
    Param("knowledge_base", SimActionInterfaceConfig.knowledge_base, TEXT, "the KB node"),
    Param("action_dispatch_topic", SimActionInterfaceConfig.action_dispatch_topic, TEXT, ""),
    Param("action_feedback_topic", SimActionInterfaceConfig.action_feedback_topic, TEXT, ""),
    Param("action_names", SimActionInterfaceConfig.action_names, Names(),
          "operators served (a list or comma-separated; () = every operator of the domain)"),
    Param("duration", SimActionInterfaceConfig.duration, SECONDS, "seconds each simulated action takes"),
    Param("failure_probability", SimActionInterfaceConfig.failure_probability, Float(minimum=0.0, maximum=1.0), ""),
    Param("seed", SimActionInterfaceConfig.seed, Int(), ""),
    Param("fail_on", SimActionInterfaceConfig.fail_on, Names(),
          "actions that fail: \"name\", \"name arg ...\", or \"#action_id\""),
)

__all__ = ["DispatcherConfig", "PLAN_DISPATCHER", "SIM_ACTION_INTERFACE", "SimActionInterfaceConfig"]
