"""ROSPlan's ``planner_command``: any planner given as a command line.

The command holds the placeholders ``DOMAIN`` and ``PROBLEM`` (ROSPlan's
convention), is split with ``shlex`` and run without a shell; the plan (or
plans) are read from its standard output in any format of ``parsers``.
ROSPlan's own time limit, a ``timeout N`` prefix, works too (exit 124).
"""
from __future__ import annotations

import shlex
import shutil
from pathlib import Path
from typing import List, Sequence, Tuple

from farmbot_rosplan.errors import PlannerError
from farmbot_rosplan.pddl.plan import Plan
from farmbot_rosplan.planners import parsers
from farmbot_rosplan.planners.base import ExternalPlanner, Run, Snapshot
from farmbot_rosplan.planners.results import PlanStatus

_UNSOLVABLE_PHRASES = ("proven unsolvable", "no plan will solve it", "problem unsolvable", "no solution")


class CommandPlanner(ExternalPlanner):
    def __init__(self, command: str, name: str = "command"):
        try:
            argv = tuple(shlex.split(command))
        except ValueError as err:
            raise PlannerError(f"planner command {command!r}: {err}") from None
        if not argv:
            raise PlannerError("planner command is empty")
        joined = " ".join(argv)
        for placeholder in ("DOMAIN", "PROBLEM"):
            if placeholder not in joined:
                raise PlannerError(f"planner command {command!r} has no {placeholder} placeholder")
        self.argv_template = argv
        self.name = name

    def check_installed(self) -> None:
        program = self.argv_template[0]
        if shutil.which(program) is None:
            raise PlannerError(f"planner command: {program!r} is not an executable file or on PATH")

    def command(self, domain: Path, problem: Path, workdir: Path, time_limit: float) -> Sequence[str]:
        return [arg.replace("DOMAIN", str(domain)).replace("PROBLEM", str(problem)) for arg in self.argv_template]

    def read_plans(self, snapshots: Sequence[Snapshot], run: Run) -> List[Tuple[Plan, float]]:
        try:
            return [(plan, run.wall_time) for plan in parsers.split_plans(run.stdout, "planner stdout")]
        except parsers.PlanParseError:
            return []

    def explain_failure(self, run: Run) -> Tuple[PlanStatus, str]:
        if run.exit_code == 124 and self.argv_template[0] == "timeout":
            return PlanStatus.TIMEOUT, f"{self.name}: stopped by its own timeout (exit 124) without a plan"
        text = (run.stdout + run.stderr).lower()
        if any(phrase in text for phrase in _UNSOLVABLE_PHRASES):
            return PlanStatus.UNSOLVABLE, f"{self.name}: the planner reports no solution: {run.last_line(r'(?i)unsolvable|no plan|no solution')}"
        if run.exit_code == 0:
            return PlanStatus.ERROR, f"{self.name}: exited 0 but printed no plan" + (
                f"; last line: {run.last_line()!r}" if run.last_line() else "")
        return super().explain_failure(run)
