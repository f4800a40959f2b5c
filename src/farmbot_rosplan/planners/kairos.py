"""Kairos (the ``kairos`` command of the kairos-planner wheel, PlanSys2's planner): numeric,
temporal and PDDL+ planning.

Run as ``kairos solve DOMAIN PROBLEM --timeout S --no-anytime --threads 1 --output PLAN``: the
first plan (its search minimises the number of actions, not the metric, so more search buys
nothing the route optimiser does not do after it), one thread (two shared cores; reproducible).
Its plan is the IPC format with times (``0.000: (action) [0.000]``, ``@PlanEND``); Kairos
plans processes in steps of time to where a condition changes and validates every plan in
continuous time before it writes it. Exit status: 0 solved, 10 unsolvable (proved), 11 timeout,
12 memory, 13 unsupported, 14 no plan found (nothing proves there is none), 2 invalid input.
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Sequence, Tuple

from farmbot_rosplan.planners import tools
from farmbot_rosplan.planners.base import COST_REQUIREMENTS, ExternalPlanner, Run
from farmbot_rosplan.planners.results import PlanStatus

#: Kairos's exit status when it wrote no plan: (status, what it means)
_EXITS = {
    10: (PlanStatus.UNSOLVABLE, "unsolvable (proved)"),
    11: (PlanStatus.TIMEOUT, "no plan within its time limit"),
    12: (PlanStatus.ERROR, "out of memory"),
    13: (PlanStatus.ERROR, "a PDDL feature it does not plan with"),
    14: (PlanStatus.UNSOLVABLE, "no plan found (no engine that applies could prove there is none)"),
    2: (PlanStatus.ERROR, "invalid input"),
}


class KairosPlanner(ExternalPlanner):
    name = "kairos"
    requirements = COST_REQUIREMENTS | {":numeric-fluents", ":fluents", ":time", ":durative-actions"}

    def check_installed(self) -> None:
        tools.kairos_binary()

    def supports(self, domain_kind: str) -> bool:
        return domain_kind in ("numeric", "processes", "cost", "classical")

    def command(self, domain: Path, problem: Path, workdir: Path, time_limit: float) -> Sequence[str]:
        return [str(tools.kairos_binary()), "solve", str(domain), str(problem), "--timeout", f"{time_limit:g}",
                "--no-anytime", "--threads", "1", "--output", str(workdir / "plan")]

    def plan_files(self, workdir: Path) -> List[Path]:
        return [workdir / "plan"]

    def explain_failure(self, run: Run) -> Tuple[PlanStatus, str]:
        if run.exit_code in _EXITS:
            status, meaning = _EXITS[run.exit_code]
            detail = run.last_line(r"(?i)error|unsupported|not supported|unsolvable|no plan")
            return status, f"kairos: {meaning}" + (f": {detail}" if detail else "")
        return super().explain_failure(run)
