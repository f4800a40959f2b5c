"""Move distances for STRIPS plans, so that costs compare across domains (thesis Fig. 13).

A classical plan has no cost of its own; its move cost is the sum of the
``(move-distance a b)`` values that the cost version of the same problem
holds (or of the garden's distances, ``Garden.distance``).
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Dict, Optional, Tuple, Union

from farmbot_rosplan.errors import PddlError

MOVE_DISTANCE = "move-distance"


def distances_of(problem, source: Optional[str] = None) -> Callable[[str, str], float]:
    """``distance(a, b)`` from a ``pddl.model.Problem``'s ``(= (move-distance a b) v)`` values.

    A pair without a value raises PddlError naming the pair and the source.
    """
    table: Dict[Tuple[str, str], float] = {
        (term.args[0], term.args[1]): float(value)
        for term, value in problem.functions if term.name == MOVE_DISTANCE and len(term.args) == 2
    }
    if not table:
        raise PddlError(f"no ({MOVE_DISTANCE} ...) values", source)

    def distance(a: str, b: str) -> float:
        try:
            return table[(a.lower(), b.lower())]
        except KeyError:
            raise PddlError(f"no ({MOVE_DISTANCE} {a} {b}) value", source) from None

    return distance


def problem_distances(problem: Union[str, Path], domain: Union[str, Path, None] = None) -> Callable[[str, str], float]:
    """The move distances of a cost problem file (read with the cost domain by default)."""
    from farmbot_rosplan import paths
    from farmbot_rosplan.pddl.reader import load_domain, load_problem

    domain_model = load_domain(domain or paths.domain_path("cost"))
    return distances_of(load_problem(problem, domain_model), source=str(problem))
