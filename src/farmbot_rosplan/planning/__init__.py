"""One planning run as the planner interface serves it, without ROS: the planner,
the route optimiser after it, plan.pddl; and which problem or plan to use when
a latched message and a file both offer one.

>>> outcome = run_planner(PlannerConfig(planner="lama-first", domain_path=d, problem_path=p), None)
>>> outcome.plan_found, outcome.wall_time, outcome.best_plan_time, outcome.cost
"""
from farmbot_rosplan.planning.latest import (MAX_PLAN_BYTES, NoProblem, newer_than, plan_from_output,
                                             problem_from_topic, read_plan_file)
from farmbot_rosplan.planning.run import (PlannerConfig, PlanningOutcome, check_planners, named_commands,
                                          request_config, run_planner)

__all__ = [
    "MAX_PLAN_BYTES", "NoProblem", "PlannerConfig", "PlanningOutcome", "check_planners", "named_commands",
    "newer_than", "plan_from_output", "problem_from_topic", "read_plan_file", "request_config", "run_planner",
]
