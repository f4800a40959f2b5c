"""Routes: the route optimiser after every planner, and the optimal tour as a yardstick (docs/routes.md).

>>> report = RouteOptimizer().optimise(domain, problem, plan, distance, validate)
>>> report.changed, report.cost_before, report.cost_after, report.seconds
"""
from farmbot_rosplan.routes.optimizer import GardenDistance, RouteOptimizer, RouteReport
from farmbot_rosplan.routes.planning import (ROUTE_SUFFIX, RoutePlanner, optimise_result, routed_planner,
                                             split_route_suffix)
from farmbot_rosplan.routes.tsp import (DEFAULT_SOLVER, SOLVERS, Optimum, PathSolution, RouteError, optimal_path,
                                        path_cost, solve_path)
from farmbot_rosplan.routes.visits import blocks, cut_plan, replay

__all__ = [
    "DEFAULT_SOLVER", "GardenDistance", "Optimum",
    "PathSolution", "ROUTE_SUFFIX", "RouteError", "RouteOptimizer", "RoutePlanner",
    "RouteReport", "SOLVERS", "blocks", "cut_plan", "optimal_path", "optimise_result", "path_cost", "replay",
    "routed_planner", "solve_path", "split_route_suffix",
]
