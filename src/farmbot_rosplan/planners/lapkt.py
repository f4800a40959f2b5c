"""LAPKT 0.2.1: BFWS (BFWS-f5) and Dual-BFWS (anytime), with action costs restored.

Both run through ``lapkt_launcher.py`` (next to this file), which keeps
the ``(increase (total-cost) ...)`` terms that LAPKT 0.2.1 would drop.
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Sequence, Tuple

from farmbot_rosplan.planners import tools
from farmbot_rosplan.planners.base import COST_REQUIREMENTS, ExternalPlanner, Run
from farmbot_rosplan.planners.results import PlanStatus

LAUNCHER = Path(__file__).with_name("lapkt_launcher.py")
_EXCEPTION_LINE = r"^[A-Za-z_.]+(Error|Exception|Unsolvable)\b|Error"


class LapktPlanner(ExternalPlanner):
    search_type = ""
    anytime_flag = False
    # tarski reads action costs and the launcher keeps them (bfws planned the cost domain's farm run)
    requirements = COST_REQUIREMENTS

    def __init__(self, keep_costs: bool = True):
        # keep_costs=False runs LAPKT as shipped (every action costs 1), for comparison.
        self.keep_costs = keep_costs

    def check_installed(self) -> None:
        tools.lapkt_python()

    def command(self, domain: Path, problem: Path, workdir: Path, time_limit: float) -> Sequence[str]:
        argv = [str(tools.lapkt_python()), str(LAUNCHER)]
        if not self.keep_costs:
            argv.append("--ignore-costs")
        argv += ["BFWS", "-d", str(domain), "-p", str(problem), "--search_type", self.search_type,
                 "--plan_file", str(workdir / "plan.ipc")]
        if self.anytime_flag:
            argv.append("--anytime")
        return argv

    def plan_files(self, workdir: Path) -> List[Path]:
        # The first plan goes to --plan_file; each improvement overwrites <plan_file>.1.
        return [workdir / "plan.ipc", workdir / "plan.ipc.1"]

    def explain_failure(self, run: Run) -> Tuple[PlanStatus, str]:
        out = run.stdout + run.stderr
        if "ReachabilityLPUnsolvable" in out:
            return PlanStatus.UNSOLVABLE, f"{self.name}: the goal is not reachable (tarski's relaxed reachability)"
        if "Plan found with cost: NOTFOUND" in out:
            return PlanStatus.UNSOLVABLE, f"{self.name}: the search ended without finding a plan"
        if "Traceback" in run.stderr:
            return PlanStatus.ERROR, f"{self.name} failed: {run.last_line(_EXCEPTION_LINE)}"
        return super().explain_failure(run)


class BfwsPlanner(LapktPlanner):
    """BFWS(f5): fast, greedy, one plan."""

    name = "bfws"
    search_type = "BFWS-f5"


class DualBfwsPlanner(LapktPlanner):
    """Dual-BFWS, anytime: 1-BFWS first, then cost-bounded search improving on it."""

    name = "dual-bfws"
    search_type = "DUAL-BFWS"
    anytime_flag = True
    anytime = True
    needs_costs = True
