"""Fast Downward: LAMA (anytime, seq-sat-lama-2011) and LAMA's first plan (lama-first)."""
from __future__ import annotations

import ast
import re
import sys
from pathlib import Path
from types import MappingProxyType
from typing import List, Sequence, Tuple

from farmbot_rosplan.planners import tools
from farmbot_rosplan.planners.base import COST_REQUIREMENTS, ExternalPlanner, Run
from farmbot_rosplan.planners.results import PlanStatus

#: Fast Downward's exit codes (driver/returncodes.py) when no plan was written.
_UNSOLVABLE = MappingProxyType({10: "the translator proved the task unsolvable",
                                11: "the search proved the task unsolvable",
                                12: "the search ended without finding a plan"})
_LIMITS = MappingProxyType({20: "translator out of memory", 21: "translator out of time",
                            22: "search out of memory", 23: "search out of time",
                            24: "search out of memory and time"})
_ERRORS = MappingProxyType({30: "translator critical error", 31: "translator input error",
                            32: "search critical error", 33: "search input error", 34: "unsupported by the search",
                            35: "driver critical error", 36: "driver input error", 37: "unsupported by the driver"})


def _clean(line: str) -> str:
    """The driver prints a child's stderr as a bytes literal (b"Error: ...\\n")."""
    line = line.strip()
    if re.match(r"^b(['\"]).*\1$", line):
        try:
            line = ast.literal_eval(line).decode("utf-8", "replace")
        except (ValueError, SyntaxError):
            pass
    return " ".join(line.split())


class FastDownwardPlanner(ExternalPlanner):
    """Fast Downward 20.06.4 through its driver with one alias."""

    alias = ""
    requirements = COST_REQUIREMENTS   # the translator reads action costs (and more ADL than the domains use)
    plan_name = "plan"  # --plan-file; an anytime alias writes plan.1, plan.2, ...

    def launcher(self) -> Path:
        return tools.fast_downward_launcher()

    def check_installed(self) -> None:
        self.launcher()

    def command(self, domain: Path, problem: Path, workdir: Path, time_limit: float) -> Sequence[str]:
        # The driver starts the translator with its own interpreter; it needs only the stdlib.
        return [sys.executable, str(self.launcher()), "--alias", self.alias,
                "--plan-file", str(workdir / self.plan_name), str(domain), str(problem)]

    def plan_files(self, workdir: Path) -> List[Path]:
        numbered = []
        for path in workdir.glob(self.plan_name + ".*"):
            suffix = path.name[len(self.plan_name) + 1:]
            if suffix.isdigit():
                numbered.append((int(suffix), path))
        return [workdir / self.plan_name] + [path for _, path in sorted(numbered)]

    def explain_failure(self, run: Run) -> Tuple[PlanStatus, str]:
        code = run.exit_code
        if code in _UNSOLVABLE:
            return PlanStatus.UNSOLVABLE, f"{self.name}: {_UNSOLVABLE[code]} (exit {code})"
        if code in (21, 23, 24):
            return PlanStatus.TIMEOUT, f"{self.name}: {_LIMITS[code]} (exit {code})"
        if code in _LIMITS:
            return PlanStatus.ERROR, f"{self.name}: {_LIMITS[code]} (exit {code})"
        if code in _ERRORS:
            detail = _clean(run.last_line(r"Error|error|Reason|Traceback|\w"))
            reason = self._input_error(run) or detail
            return PlanStatus.ERROR, f"{self.name}: {_ERRORS[code]} (exit {code})" + (f": {reason}" if reason else "")
        return super().explain_failure(run)

    @staticmethod
    def _input_error(run: Run) -> str:
        """'Could not parse domain file: F Reason: Missing ')'' from the translator's stderr."""
        text = "\n".join(_clean(line) for line in run.stderr.splitlines())
        match = re.search(r"(Error: .*?)(?:\n|$)(.*)", text, re.DOTALL)
        if match:
            rest = " ".join(match.group(2).split())
            return f"{match.group(1).strip()}" + (f" {rest}" if rest and len(rest) < 300 else "")
        return ""


class LamaPlanner(FastDownwardPlanner):
    """LAMA 2011, anytime: every improving plan is written (plan.1, plan.2, ...)."""

    name = "lama"
    alias = "seq-sat-lama-2011"
    anytime = True


class LamaFirstPlanner(FastDownwardPlanner):
    """LAMA's first plan only (greedy search, no improvement)."""

    name = "lama-first"
    alias = "lama-first"


class LamaFd26Planner(FastDownwardPlanner):
    """LAMA 2011 (anytime) on the prebuilt Fast Downward 26.6 of the up-fast-downward wheel."""

    name = "lama-fd26"
    alias = "seq-sat-lama-2011"
    anytime = True

    def launcher(self) -> Path:
        return tools.fd26_launcher()
