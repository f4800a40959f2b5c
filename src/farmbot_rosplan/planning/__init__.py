"""Planning: the one planning contract (``PlanningInterface``: a ``PlanningRequest`` in, one
``PlanningOutcome`` out), its in-process implementation, the run itself as the planner
interface serves it (the planner, the route optimiser after it, plan.pddl), and which
problem or plan to use when a latched message and a file both offer one.

>>> outcome = InProcessPlanning(PlannerConfig(domain_path=d, problem_path=p)).plan(PlanningRequest("lama", 2.0))
>>> outcome.plan_found, outcome.time_limit, outcome.wall_time, outcome.best_plan_time, outcome.cost
"""
from farmbot_rosplan.planning.interface import (PlanningInterface, PlanningOutcome, PlanningRequest,
                                                PlanningUnreachable, RouteSummary)
from farmbot_rosplan.planning.latest import (MAX_PLAN_BYTES, NoProblem, newer_than, plan_from_output,
                                             problem_from_topic, read_plan_file)
from farmbot_rosplan.planning.run import (InProcessPlanning, PlannerConfig, check_planners, named_commands,
                                          request_config, run_planner, with_request)

__all__ = [
    "InProcessPlanning", "MAX_PLAN_BYTES", "NoProblem", "PlannerConfig", "PlanningInterface", "PlanningOutcome",
    "PlanningRequest", "PlanningUnreachable", "RouteSummary", "check_planners", "named_commands", "newer_than",
    "plan_from_output", "problem_from_topic", "read_plan_file", "request_config", "run_planner", "with_request",
]
