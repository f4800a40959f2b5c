"""FF 2.3 (the binary of the downward-ch wheel): STRIPS domains only."""
from __future__ import annotations

from pathlib import Path
from typing import List, Sequence, Tuple

from farmbot_rosplan.pddl.plan import Plan
from farmbot_rosplan.planners import parsers, tools
from farmbot_rosplan.planners.base import STRIPS_REQUIREMENTS, ExternalPlanner, Run, Snapshot
from farmbot_rosplan.planners.results import PlanStatus


class FFPlanner(ExternalPlanner):
    name = "ff"
    accepts_costs = False
    # FF 2.3 stops at ':action-costs' ("domain definition expected")
    requirements = STRIPS_REQUIREMENTS

    def check_installed(self) -> None:
        tools.ff_binary()

    def command(self, domain: Path, problem: Path, workdir: Path, time_limit: float) -> Sequence[str]:
        # Without -P this build segfaults while printing the plan.
        return [str(tools.ff_binary()), "-o", str(domain), "-f", str(problem), "-P", str(workdir / "plan")]

    def plan_files(self, workdir: Path) -> List[Path]:
        return [workdir / "plan"]

    def read_plans(self, snapshots: Sequence[Snapshot], run: Run) -> List[Tuple[Plan, float]]:
        plans = super().read_plans(snapshots, run)
        if not plans and "found legal plan as follows" in run.stdout:
            plans = [(parsers.parse_ff_output(run.stdout, "ff stdout"), run.wall_time)]
        return plans

    def explain_failure(self, run: Run) -> Tuple[PlanStatus, str]:
        out = run.stdout + run.stderr
        if "problem proven unsolvable" in out:
            return PlanStatus.UNSOLVABLE, "ff: search space empty, problem proven unsolvable"
        if "goal can be simplified to FALSE" in out:
            return PlanStatus.UNSOLVABLE, "ff: goal can be simplified to FALSE (unreachable)"
        syntax = run.last_line(r"syntax error|undeclared|unknown|not defined|not supported|error")
        if syntax:
            follow = ""
            lines = out.splitlines()
            for i, line in enumerate(lines):
                if line.strip() == syntax and i + 1 < len(lines) and lines[i + 1].strip():
                    follow = " " + lines[i + 1].strip()
                    break
            return PlanStatus.ERROR, f"ff: {syntax}{follow}"
        return super().explain_failure(run)
