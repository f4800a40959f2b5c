"""Test data that both tiers use (test/unit and test/rostest): the plans in test/data/plans/.

A helper module, not a test. pytest finds it through test/conftest.py (its directory is on
sys.path); the rostest nodes through test/rostest/rostest_base.py.
"""
from pathlib import Path
from typing import List, Optional, Tuple

DATA = Path(__file__).resolve().parent / "data"
PLANS = DATA / "plans"


def plan_lines(name: str, first: Optional[int] = None) -> List[str]:
    """The steps of ``data/plans/NAME.plan``, one ``(op arg ...)`` a line, without the ``;``
    comments; only the first ``first`` of them when given."""
    lines = (line.split(";", 1)[0].strip() for line in (PLANS / f"{name}.plan").read_text().splitlines())
    return [line for line in lines if line][:first]


def plan_text(name: str, first: Optional[int] = None) -> str:
    """The plan as a planner writes it: a step a line, each line ending in a newline."""
    return "".join(f"{line}\n" for line in plan_lines(name, first))


def plan_steps(name: str, first: Optional[int] = None) -> List[Tuple[str, ...]]:
    """The plan as ``(op, arg, ...)`` tuples, for ``Plan.from_steps``."""
    return [tuple(line.strip("()").split()) for line in plan_lines(name, first)]
