"""ENHSP (the jar of the up-enhsp wheel, run by Java 17): numeric planning, PDDL 2.1.

Run as ``java -jar enhsp.jar -o DOMAIN -f PROBLEM -sp PLAN -gro naive -planner
sat-hmrphj`` (``sat-hmrph`` for a PDDL+ domain: ``PDDL_PLUS_SETTING``): the naive grounder, because ENHSP's internal one took 33 s where
it takes 1.5 s on the small garden's numeric problem (issue 21); sat-hmrphj
(greedy search on the MRP heuristic with helpful actions and transitions),
the fastest of ENHSP's satisficing settings there. ENHSP exits 0 whatever
happens: a parse error is a Java exception on stderr and "Unsolvable Problem"
on stdout, so the output is read, not the exit status.
"""
from __future__ import annotations

import re
from pathlib import Path
from typing import List, Sequence, Tuple

from farmbot_rosplan.pddl.reader import declares_processes
from farmbot_rosplan.planners import tools
from farmbot_rosplan.planners.base import COST_REQUIREMENTS, ExternalPlanner, Run
from farmbot_rosplan.planners.results import PlanStatus

#: One GC thread and the quick JIT only: a planner run is seconds long, and on two shared cores
#: the parallel collector's and the optimising compiler's threads cost more than they save
#: (50-position garden: 6.3 s of CPU instead of 9.6, wall 0.42x, medians of 3, machine loaded).
JVM_OPTIONS = ("-XX:+UseSerialGC", "-XX:TieredStopAtLevel=1")
#: The satisficing setting: greedy search on MRP with helpful actions and transitions.
SETTING = "sat-hmrphj"
#: For a PDDL+ domain (processes): the same without helpful transitions, whose plan extraction
#: fails on a plan that waits (ClassCastException ImmutablePair -> TransitionGround, ENHSP 0.1.1's
#: jar). Time is discretised in steps of the problem's ``(horizon)`` when it has one (``time_step``):
#: the processes domain waits once, that long, and its processes are linear, so one step is exact;
#: in ENHSP's default 1 s steps a day's wait took 12.5 s (86,433 steps) instead of 1.2 s.
PDDL_PLUS_SETTING = "sat-hmrph"
_HORIZON = re.compile(r"\(\s*=\s*\(\s*horizon\s*\)\s*([0-9]+(?:\.[0-9]*)?(?:[eE][-+]?[0-9]+)?)\s*\)", re.IGNORECASE)
_EXCEPTION = re.compile(r"^(?:Exception in thread \S+ )?((?:[a-z]\w*\.)+\w*(?:Exception|Error)\b.*)$", re.MULTILINE)


class EnhspPlanner(ExternalPlanner):
    name = "enhsp"
    requirements = COST_REQUIREMENTS | {":numeric-fluents", ":fluents", ":time"}   # :time: PDDL+ processes

    def check_installed(self) -> None:
        tools.enhsp_jar()
        tools.java_binary()

    def supports(self, domain_kind: str) -> bool:
        return domain_kind in ("numeric", "processes", "cost", "classical")

    def command(self, domain: Path, problem: Path, workdir: Path, time_limit: float) -> Sequence[str]:
        return [str(tools.java_binary()), *JVM_OPTIONS, "-jar", str(tools.enhsp_jar()), "-o", str(domain),
                "-f", str(problem), "-sp", str(workdir / "plan"), "-gro", "naive",
                *self._setting(domain, problem)]

    @staticmethod
    def _setting(domain: Path, problem: Path) -> Sequence[str]:
        if not declares_processes(domain):
            return ("-planner", SETTING)
        step = time_step(problem)
        return ("-planner", PDDL_PLUS_SETTING) + (("-delta", f"{step:g}") if step else ())

    def plan_files(self, workdir: Path) -> List[Path]:
        return [workdir / "plan"]

    def explain_failure(self, run: Run) -> Tuple[PlanStatus, str]:
        if "UnsupportedClassVersionError" in run.stderr:
            return PlanStatus.NOT_INSTALLED, (
                "enhsp: this Java is older than the Java 17 ENHSP needs; tools/setup.sh installs Debian's "
                "default-jre-headless (tools/apt-packages.txt)")
        exception = _EXCEPTION.search(run.stderr)
        if exception:
            return PlanStatus.ERROR, f"enhsp: {exception.group(1).strip()}"
        if re.search(r"unsolvable", run.stdout, re.IGNORECASE):
            reason = run.last_line(r"(?i)unsolvable")
            return PlanStatus.UNSOLVABLE, f"enhsp: {reason}"
        return super().explain_failure(run)


def time_step(problem: Path) -> float:
    """The problem's ``(= (horizon) H)`` when it is a positive number (0 when there is none)."""
    try:
        text = Path(problem).read_text(encoding="utf-8", errors="replace")
    except OSError:
        return 0.0
    match = _HORIZON.search(text)
    return float(match.group(1)) if match and float(match.group(1)) > 0 else 0.0
