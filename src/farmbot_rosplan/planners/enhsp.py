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
#: jar); time is discretised in ENHSP's default 1 s steps.
PDDL_PLUS_SETTING = "sat-hmrph"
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
                "-planner", PDDL_PLUS_SETTING if declares_processes(domain) else SETTING]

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

