"""The one planner adapter: temporary directory, subprocess, time limit, plans.

``ExternalPlanner`` owns everything the planners share: it checks the input
files, runs the planner's argv (no shell) in its own session so that the
whole process group can be killed (Fast Downward's driver leaves
``downward`` running when only the driver is killed), enforces the time
limit (SIGTERM to the group, SIGKILL after a grace period), watches the
plan files while the planner runs so that every plan of an anytime planner
is kept with the time it appeared, reads the plans back, validates each with
VAL and computes its cost. A subclass supplies only its ``command``, the
``plan_files`` it writes and, when no plan was written, what its exit status
and output mean (``explain_failure``).
"""
from __future__ import annotations

import abc
import errno
import logging
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from farmbot_rosplan.errors import FarmbotRosplanError, InputError, PlannerError
from farmbot_rosplan.pddl.plan import Plan, move_cost
from farmbot_rosplan.planners import parsers, tools, val
from farmbot_rosplan.planners.results import FoundPlan, PlanResult, PlanStatus, Validation
from farmbot_rosplan.procs import signal_group, stop_process_group

log = logging.getLogger(__name__)

Distance = Callable[[str, str], float]
PathLike = Union[str, Path]

#: Seconds between looks at the plan files while a planner runs.
POLL_INTERVAL = 0.05
#: Seconds a planner has to exit after SIGTERM before SIGKILL.
KILL_GRACE = 2.0
#: Characters of the planner's output kept in PlanResult.log.
LOG_TAIL = 4000
#: The planner's own limit (enforced by the watchdog, for when this process dies) is the
#: caller's time limit plus the grace period plus this many seconds.
OWN_LIMIT_MARGIN = 5.0
WATCHDOG = Path(__file__).with_name("watchdog.py")


@dataclass(frozen=True)
class Run:
    """How a planner process ended."""

    argv: Tuple[str, ...]
    exit_code: Optional[int]  # negative: killed by that signal
    wall_time: float
    timed_out: bool
    stdout: str
    stderr: str

    @property
    def signal_name(self) -> Optional[str]:
        if self.exit_code is not None and self.exit_code < 0:
            try:
                return signal.Signals(-self.exit_code).name
            except ValueError:
                return f"signal {-self.exit_code}"
        return None

    def last_line(self, pattern: str = r"\S") -> str:
        """The last output line matching ``pattern`` (stderr first), for messages."""
        for text in (self.stderr, self.stdout):
            for line in reversed(text.splitlines()):
                if re.search(pattern, line):
                    return line.strip()
        return ""


@dataclass(frozen=True)
class Snapshot:
    """The content of a plan file as first seen complete, and when."""

    path: Path
    text: str
    time: float


#: The requirements of a plain STRIPS domain with types (domain-classical.pddl's).
STRIPS_REQUIREMENTS = frozenset({":strips", ":typing", ":negative-preconditions", ":equality"})
#: ... and of the action-cost domain (domain-cost.pddl's).
COST_REQUIREMENTS = STRIPS_REQUIREMENTS | {":action-costs"}


class Planner(abc.ABC):
    """A planner: ``solve(domain, problem, time_limit)`` returns a PlanResult.

    ``anytime``: keeps improving after its first plan until the limit.
    ``needs_costs``: only useful on the action-cost domain.
    ``accepts_costs``: accepts a domain with ``:action-costs`` (FF does not).
    ``requirements``: the PDDL requirements it reads; a domain that declares another
    is refused before a run starts (``unread_requirements``, farm.launch's check).
    """

    name: str = ""
    anytime: bool = False
    needs_costs: bool = False
    accepts_costs: bool = True
    requirements: frozenset = COST_REQUIREMENTS

    def unread_requirements(self, declared) -> Tuple[str, ...]:
        """The requirements of ``declared`` (a domain's ``:requirements``) this planner does not read."""
        return tuple(r for r in declared if r.lower() not in self.requirements)

    @abc.abstractmethod
    def solve(self, domain: PathLike, problem: PathLike, time_limit: float, *,
              validate: bool = True, distance: Optional[Distance] = None) -> PlanResult:
        """Plan within ``time_limit`` seconds (wall time, translation included)."""

    def check_installed(self) -> None:
        """Raise PlannerError saying what is missing and how to install it (the default: nothing)."""

    def supports(self, domain_kind: str) -> bool:
        """Whether this planner is meant for the 'classical' or the 'cost' domain."""
        if domain_kind == "cost":
            return self.accepts_costs
        if domain_kind == "classical":
            return not self.needs_costs
        raise InputError(f"unknown domain kind {domain_kind!r}; expected 'classical' or 'cost'")

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name}>"


def problem_has_metric(problem: PathLike) -> bool:
    """Whether the problem file declares a ``:metric`` (then cost = VAL's value)."""
    text = Path(problem).read_text(errors="replace")
    text = re.sub(r";[^\n]*", "", text)
    return re.search(r"\(\s*:metric\b", text, re.IGNORECASE) is not None


class ExternalPlanner(Planner):
    """A planner run as a subprocess; see the module docstring."""

    @abc.abstractmethod
    def command(self, domain: Path, problem: Path, workdir: Path, time_limit: float) -> Sequence[str]:
        """The argv that runs the planner in ``workdir``."""

    def environment(self) -> Optional[Mapping[str, str]]:
        """The child's environment (None: this process's)."""
        return None

    def plan_files(self, workdir: Path) -> List[Path]:
        """The plan files the planner writes, in the order it writes them."""
        return []

    def read_plans(self, snapshots: Sequence[Snapshot], run: Run) -> List[Tuple[Plan, float]]:
        """Plans (with the time each appeared) from the plan files seen; errors are logged and skipped."""
        plans = []
        for shot in snapshots:
            try:
                plans.append((parsers.parse_plan_file(shot.text, str(shot.path.name)), shot.time))
            except parsers.PlanParseError as err:
                log.warning("%s: ignoring unreadable plan file: %s", self.name, err)
        return plans

    def explain_failure(self, run: Run) -> Tuple[PlanStatus, str]:
        """Status and reason when the planner wrote no plan and was not stopped by the limit."""
        detail = run.last_line()
        if run.signal_name:
            return PlanStatus.ERROR, f"{self.name} was killed by {run.signal_name}" + (f": {detail}" if detail else "")
        return PlanStatus.ERROR, f"{self.name} exited {run.exit_code} without a plan" + (f": {detail}" if detail else "")

    # -- the shared machinery -------------------------------------------------

    def solve(self, domain: PathLike, problem: PathLike, time_limit: float, *,
              validate: bool = True, distance: Optional[Distance] = None) -> PlanResult:
        domain, problem = Path(domain).absolute(), Path(problem).absolute()
        if time_limit <= 0:
            raise InputError(f"time_limit must be positive, not {time_limit}")
        for path in (domain, problem):
            if not path.is_file():
                return self._result(PlanStatus.ERROR, message=f"{path}: no such file")
        try:
            self.check_installed()
        except PlannerError as err:
            return self._result(PlanStatus.NOT_INSTALLED, message=str(err))
        with tempfile.TemporaryDirectory(prefix=f"farmbot_rosplan-{self.name}-") as tmp:
            workdir = Path(tmp)
            try:
                argv = [str(a) for a in self.command(domain, problem, workdir, time_limit)]
            except PlannerError as err:
                return self._result(PlanStatus.NOT_INSTALLED, message=str(err))
            try:
                run, snapshots = self._run(argv, workdir, time_limit)
            except OSError as err:
                return self._result(PlanStatus.NOT_INSTALLED, message=f"{self.name}: cannot run {argv[0]}: {err}")
            plans = self.read_plans(snapshots, run)
        return self._finish(run, plans, domain, problem, time_limit, validate, distance)

    def _result(self, status: PlanStatus, *, plans=(), exit_code=None, wall_time=0.0, message="", log_text="") -> PlanResult:
        return PlanResult(self.name, status, tuple(plans), exit_code, wall_time, message, log_text)

    def _run(self, argv: Sequence[str], workdir: Path, time_limit: float) -> Tuple[Run, List[Snapshot]]:
        out_path, err_path = workdir / "planner.stdout", workdir / "planner.stderr"
        watcher = _PlanFileWatcher(lambda: self.plan_files(workdir))
        log.debug("%s: running %s", self.name, " ".join(argv))
        with open(out_path, "wb") as out, open(err_path, "wb") as err:
            start = time.monotonic()
            watcher.start(time.time())
            _check_runnable(argv[0])
            # the watchdog leads the group: it stops the planner and removes workdir if this process dies
            kept = [sys.executable, "-S", str(WATCHDOG), str(os.getpid()),
                    f"{time_limit + KILL_GRACE + OWN_LIMIT_MARGIN:.3f}", str(KILL_GRACE), str(workdir), "--", *argv]
            proc = subprocess.Popen(kept, cwd=workdir, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                    start_new_session=True, env=self.environment())
            timed_out = False
            try:
                while True:
                    elapsed = time.monotonic() - start
                    if elapsed >= time_limit:
                        timed_out = True
                        stop_process_group(proc, signal.SIGTERM, KILL_GRACE)
                        break
                    try:
                        proc.wait(timeout=min(POLL_INTERVAL, time_limit - elapsed))
                        break
                    except subprocess.TimeoutExpired:
                        watcher.poll(elapsed)
            finally:
                wall_time = time.monotonic() - start
                _kill_group(proc)  # children left behind (or all of it, on an exception)
        watcher.poll(wall_time, final=True)
        run = Run(tuple(argv), proc.returncode, wall_time, timed_out,
                  _read(out_path), _read(err_path))
        return run, watcher.snapshots

    def _finish(self, run: Run, plans: List[Tuple[Plan, float]], domain: Path, problem: Path,
                time_limit: float, validate: bool, distance: Optional[Distance]) -> PlanResult:
        log_text = _tail(run.stdout + ("\n" + run.stderr if run.stderr else ""))
        if not plans:
            if run.timed_out:
                return self._result(PlanStatus.TIMEOUT, exit_code=run.exit_code, wall_time=run.wall_time,
                                    message=f"{self.name}: no plan within the time limit of {time_limit:g} s",
                                    log_text=log_text)
            status, message = self.explain_failure(run)
            return self._result(status, exit_code=run.exit_code, wall_time=run.wall_time, message=message,
                                log_text=log_text)
        metric = problem_has_metric(problem)
        found, notes = [], []
        val_binary = None
        if validate:
            try:
                val_binary = tools.val_binary()
            except PlannerError as err:
                notes.append(f"plans not validated: {err}")
        for plan, when in plans:
            validation: Optional[Validation] = None
            if val_binary is not None:
                try:
                    validation = val.validate(domain, problem, plan, val=val_binary)
                except PlannerError as err:
                    notes.append(str(err))
            moves = None
            if distance is not None:
                try:
                    moves = move_cost(plan, distance)
                except (FarmbotRosplanError, KeyError, ValueError) as err:
                    notes.append(f"no move cost: {err}")
            if metric and validation is not None:
                cost = validation.value if validation.valid else None
            else:  # no metric, or not validated: the move cost (total-cost is the move cost in our domain)
                cost = moves
            found.append(FoundPlan(plan, when, validation, cost, moves))
        if run.timed_out:
            notes.insert(0, f"stopped at the time limit of {time_limit:g} s after {len(found)} plan(s)")
        elif run.signal_name:
            notes.insert(0, f"{self.name} died of {run.signal_name} after writing {len(found)} plan(s); they are kept")
        elif run.exit_code not in (0, None):
            notes.insert(0, f"{self.name} exited {run.exit_code} after writing {len(found)} plan(s)")
        invalid = [p for p in found if p.validation is not None and not p.validation.valid]
        if invalid:
            notes.append(f"VAL rejected {len(invalid)} of {len(found)} plan(s): {invalid[0].validation.message}")
        return self._result(PlanStatus.SOLVED, plans=found, exit_code=run.exit_code, wall_time=run.wall_time,
                            message="; ".join(notes), log_text=log_text)


class _PlanFileWatcher:
    """Remembers each distinct content of each plan file and when it appeared.

    A file read while being written is recognised when a later read extends
    it; the completed text then replaces the partial one (keeping its time).
    Text that does not end in a newline is treated as still being written
    until the planner has exited.
    """

    def __init__(self, list_files: Callable[[], List[Path]]):
        self._list_files = list_files
        self._start_wall = 0.0
        self._seen: Dict[Path, Tuple[int, int]] = {}
        self.snapshots: List[Snapshot] = []

    def start(self, wall_clock: float) -> None:
        self._start_wall = wall_clock

    def poll(self, elapsed: float, final: bool = False) -> None:
        try:
            files = self._list_files()
        except OSError:
            return
        for path in files:
            try:
                stat = path.stat()
            except OSError:
                continue
            signature = (stat.st_mtime_ns, stat.st_size)
            if self._seen.get(path) == signature:
                continue
            try:
                text = path.read_text(errors="replace")
            except OSError:
                continue
            if not text.strip() or (not final and not text.endswith("\n")):
                continue  # empty, or still being written
            self._seen[path] = signature
            # mtime places the plan more precisely than the poll did.
            when = min(elapsed, max(0.0, stat.st_mtime_ns / 1e9 - self._start_wall))
            previous = next((s for s in reversed(self.snapshots) if s.path == path), None)
            if previous is not None and previous.text == text:
                continue
            if previous is not None and text.startswith(previous.text):
                self.snapshots[self.snapshots.index(previous)] = Snapshot(path, text, previous.time)
            else:
                self.snapshots.append(Snapshot(path, text, when))


def _check_runnable(program: str) -> None:
    """OSError when ``program`` cannot be run (the watchdog would only say "exit 127")."""
    if os.sep in program:
        if not (os.path.isfile(program) and os.access(program, os.X_OK)):
            raise FileNotFoundError(errno.ENOENT, "no such executable file", program)
    elif shutil.which(program) is None:
        raise FileNotFoundError(errno.ENOENT, "not found on PATH", program)


def _kill_group(proc: subprocess.Popen) -> None:
    """SIGKILL to the whole group even when the leader has exited: its children may not have."""
    signal_group(proc, signal.SIGKILL)
    if proc.returncode is None:
        proc.wait()


def _read(path: Path) -> str:
    try:
        return path.read_text(errors="replace")
    except OSError:
        return ""


def _tail(text: str) -> str:
    return text[-LOG_TAIL:]


__all__ = ["Distance", "ExternalPlanner", "Planner", "Run", "Snapshot", "problem_has_metric"]
