"""The optimal route of a watering problem: the yardstick of the scale-up benchmark.

Every plan of ``watering_garden_problem(garden, ...)`` goes from home to the
watering nozzle's slot, picks it up and visits every plant; with distances
that obey the triangle inequality no plan moves less than
``d(home, slot)`` plus the shortest path from the slot through all plants
(open end: the goal does not ask for the nozzle back).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import List

from farmbot_rosplan.routes.tsp import Optimum, optimal_path

WATERING_TOOL = "wateringnozzle"


@dataclass(frozen=True)
class WateringOptimum:
    """``cost``: the optimal move cost when ``exact``, else the best known, with ``bound`` below the optimum."""

    cost: float
    bound: float
    exact: bool
    method: str
    seconds: float


def watering_matrix(garden) -> List[List[float]]:
    """Node 0: the watering nozzle's slot; then the garden's plant positions, in order."""
    names = [garden.tool(WATERING_TOOL).slot.name] + list(garden.position_names)
    return [[float(garden.distance(a, b)) for b in names] for a in names]


def watering_optimum(garden, time_limit: float = 60.0) -> WateringOptimum:
    slot = garden.tool(WATERING_TOOL).slot.name
    path: Optimum = optimal_path(watering_matrix(garden), None, time_limit=time_limit)
    approach = float(garden.distance(garden.home.name, slot))
    return WateringOptimum(approach + path.cost, approach + path.bound, path.exact, path.method, path.seconds)
