"""The parameters of the planning nodes (rosplan_planner_interface, rosplan_parsing_interface):
each node's table of ``~`` parameters (name, default, parser) and the frozen config it is read
into with ``ros.params.node_config``. The planner interface's defaults are ``PlannerConfig``'s
(its limit ``params.PLANNER_TIME_LIMIT``, every node's); the parsing interface's are here."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Tuple

from farmbot_rosplan.errors import FarmbotRosplanError
from farmbot_rosplan.names import KNOWLEDGE_BASE_NODE, PLANNER_OUTPUT
from farmbot_rosplan.params import BOOL, POSITIVE_SECONDS, TEXT, Param, ParamError
from farmbot_rosplan.paths import request_root
from farmbot_rosplan.planning.run import PlannerConfig, named_commands


def _commands(value: Any, name: str = "planner_commands") -> Tuple[Tuple[str, str], ...]:
    """``{name: command line}`` (a dict, as ``<rosparam>`` makes it) as sorted pairs."""
    if value == ():
        return ()                        # the default: none
    try:
        return named_commands(value)
    except FarmbotRosplanError:
        raise ParamError(name, value, "a map of planner names to command lines ({name: \"cmd DOMAIN PROBLEM\"})") from None


PLANNER_INTERFACE: Tuple[Param, ...] = (
    Param("planner", PlannerConfig.planner, TEXT, "an adapter name (planners.PLANNER_NAMES), NAME+route"),
    Param("planner_command", PlannerConfig.planner_command, TEXT, "ROSPlan's command with DOMAIN and PROBLEM; wins"),
    Param("planner_time_limit", PlannerConfig.planner_time_limit, POSITIVE_SECONDS, "seconds"),
    Param("domain_path", PlannerConfig.domain_path, TEXT, ""),
    Param("problem_path", PlannerConfig.problem_path, TEXT, ""),
    Param("data_path", PlannerConfig.data_path, TEXT, "plan.pddl is written there; requests' paths lie under it"),
    Param("use_problem_topic", PlannerConfig.use_problem_topic, BOOL, "take the problem from ~problem_topic"),
    Param("problem_topic", PlannerConfig.problem_topic, TEXT, ""),
    Param("validate", PlannerConfig.validate, BOOL, "check plans with VAL"),
    Param("planner_commands", PlannerConfig.planner_commands, _commands, "more command lines by name"),
    Param("route_optimizer", PlannerConfig.route_optimizer, BOOL, "optimise the route after the planner"),
    Param("route_garden", PlannerConfig.route_garden, TEXT, "the garden whose distances it uses on a classical problem"),
)


@dataclass(frozen=True)
class ParsingConfig:
    knowledge_base: str = KNOWLEDGE_BASE_NODE
    planner_topic: str = PLANNER_OUTPUT
    plan_path: str = ""
    data_path: str = ""

    @property
    def plan_root(self) -> str:
        """Where parse_plan_from_file may read: data_path, else plan_path's directory."""
        return request_root(self.data_path, self.plan_path)


PARSING_INTERFACE: Tuple[Param, ...] = (
    Param("knowledge_base", ParsingConfig.knowledge_base, TEXT, "the KB node (operator parameter names)"),
    Param("planner_topic", ParsingConfig.planner_topic, TEXT, "the planner's output"),
    Param("plan_path", ParsingConfig.plan_path, TEXT, "the plan file the planner interface writes (\"\" = none)"),
    Param("data_path", ParsingConfig.data_path, TEXT, "parse_plan_from_file reads only under it"),
)

__all__ = ["PARSING_INTERFACE", "PLANNER_INTERFACE", "ParsingConfig"]
