"""The planner scale-up benchmark of thesis section V, run through Dask distributed.

One *job* solves one watering problem (section V-A: N plants at N positions,
all to be watered) of one size, on one layout, with one planner on its
domain, once. A job is self-contained: the worker generates the problem
itself (in a temporary directory), so workers need the package installed but
no shared filesystem. The client alone writes the results, as they complete,
into two CSV files in the output directory:

``runs.csv``
    one row per run (``RunRow``): first and last plan, VAL's verdict, ...
``plans.csv``
    one row per plan found (``PlanRow``), for the improvement-over-time plots.

Runs already in ``runs.csv`` are skipped (their key is planner, domain,
layout, size, repetition), so an interrupted benchmark resumes. A worker that
dies loses only the job it was running: the scheduler reschedules it (up to
``distributed.scheduler.allowed-failures`` times) and the client resubmits a
job that still ends in ``KilledWorker``.
"""
from __future__ import annotations

import asyncio
import contextlib
import csv
import dataclasses
import logging
import math
import os
import re
import tempfile
import uuid
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

from farmbot_rosplan.errors import InputError, PlannerError
from farmbot_rosplan.paths import domain_path

log = logging.getLogger(__name__)

#: The domain each planner is benchmarked on (thesis section V-A).
PLANNER_DOMAINS: Mapping[str, str] = {
    "ff": "classical",
    "bfws": "classical",
    "lama": "cost",
    "dual-bfws": "cost",
    "lama-first": "cost",
    "lama-fd26": "cost",
}
#: The thesis's four planners, the default.
THESIS_PLANNERS: Tuple[str, ...] = ("ff", "bfws", "lama", "dual-bfws")
#: The layout generators of section V-A (block is the thesis's "approach two"); "garden": the thesis's
#: real gardens, chosen by size (15: small, 50: large; common/gardens).
LAYOUTS: Tuple[str, ...] = ("block", "row", "garden")
REAL_GARDENS: Tuple[str, ...] = ("small", "large")
#: Seconds the exact optimal route (the yardstick) may take per problem before a bound is used instead.
OPTIMUM_TIME_LIMIT = 60.0
DOMAINS: Tuple[str, ...] = ("classical", "cost")

#: Seconds the embedded cluster has to shut down.
CLOSE_TIMEOUT = 60.0

RUNS_CSV = "runs.csv"
PLANS_CSV = "plans.csv"

Key = Tuple[str, str, str, int, int]  # planner, domain, layout, size, repetition


class BenchmarkError(InputError):
    """A benchmark option or result file that cannot be used."""


# -- values -------------------------------------------------------------------


@dataclass(frozen=True)
class Job:
    """One planner run: ``planner`` on ``domain`` for the ``size``-plant problem of ``layout``."""

    planner: str
    domain: str
    layout: str
    size: int
    repetition: int
    time_limit: float

    def __post_init__(self):
        if self.domain not in DOMAINS:
            raise BenchmarkError(f"job {self.planner}: unknown domain {self.domain!r}; expected one of {DOMAINS}")
        if self.layout not in LAYOUTS:
            raise BenchmarkError(f"job {self.planner}: unknown layout {self.layout!r}; expected one of {LAYOUTS}")
        if self.layout == "garden" and self.size not in real_garden_sizes():
            raise BenchmarkError(f"job {self.planner}: no real garden has {self.size} positions; the "
                                 f"gardens have {', '.join(f'{n} ({g})' for n, g in real_garden_sizes().items())}")
        if self.size < 1:
            raise BenchmarkError(f"job {self.planner}: problem size must be at least 1, not {self.size}")
        if self.repetition < 0:
            raise BenchmarkError(f"job {self.planner}: repetition must be >= 0, not {self.repetition}")
        if not self.time_limit > 0:
            raise BenchmarkError(f"job {self.planner}: time limit must be positive, not {self.time_limit}")

    @property
    def key(self) -> Key:
        return (self.planner, self.domain, self.layout, self.size, self.repetition)

    def label(self) -> str:
        return f"{self.planner}/{self.domain}/{self.layout}/{self.size}/r{self.repetition}"


def real_garden_sizes() -> Dict[int, str]:
    """{positions: garden name} of the real gardens."""
    from farmbot_rosplan.garden import load_garden

    return {len(load_garden(name).position_names): name for name in REAL_GARDENS}


def bench_garden(layout_name: str, size: int):
    """The garden of a job: a benchmark layout of ``size`` positions, or the real garden of that size."""
    from farmbot_rosplan.garden import layout, load_garden

    if layout_name == "garden":
        return load_garden(real_garden_sizes()[size])
    return layout(layout_name, size)


def _opt_float(text: str) -> Optional[float]:
    return None if text == "" else float(text)


def _opt_int(text: str) -> Optional[int]:
    return None if text == "" else int(text)


def _opt_bool(text: str) -> Optional[bool]:
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    raise ValueError(f"expected true, false or nothing, not {text!r}")


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(round(value, 6)) if math.isfinite(value) else ""
    return " ".join(str(value).split())  # one line per CSV row


_PARSERS: Mapping[str, Callable[[str], object]] = {
    "str": str, "int": int, "float": float,
    "Optional[float]": _opt_float, "Optional[int]": _opt_int, "Optional[bool]": _opt_bool,
}


class _CsvRow:
    """Conversion of a frozen dataclass row to and from CSV cells."""

    @classmethod
    def columns(cls) -> Tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))

    def to_csv(self) -> Dict[str, str]:
        return {name: _cell(getattr(self, name)) for name in self.columns()}

    @classmethod
    def from_csv(cls, record: Mapping[str, str], source: str = "", line: Optional[int] = None):
        values = {}
        for field in dataclasses.fields(cls):
            text = record.get(field.name)
            if text is None and field.default is not dataclasses.MISSING:
                continue  # a column added later (files written before it read as its default)
            if text is None:
                raise BenchmarkError(f"missing column {field.name!r}", source, line)
            try:
                values[field.name] = _PARSERS[str(field.type)](text)
            except ValueError as err:
                raise BenchmarkError(f"column {field.name!r}: {err}", source, line) from None
        return cls(**values)

    @property
    def key(self) -> Key:
        return (self.planner, self.domain, self.layout, self.size, self.repetition)


@dataclass(frozen=True)
class RunRow(_CsvRow):
    """One row of runs.csv.

    ``*_first`` describe the first plan found, ``*_last`` the last one kept
    (``PlanResult.best``: the cheapest valid plan, the latest among equals,
    which is the anytime planners' last improvement; the last plan found
    when VAL rejected them all). Costs are VAL's value on
    the cost domain and the move cost from the layout's distances on the
    classical domain, so that they compare (thesis Fig. 13). ``val_valid`` is
    VAL's verdict on the last plan (empty: not validated).
    """

    planner: str
    domain: str
    layout: str
    size: int
    repetition: int
    time_limit: float
    status: str
    exit_code: Optional[int]
    time_first: Optional[float]
    time_last: Optional[float]
    n_plans: int
    cost_first: Optional[float]
    cost_last: Optional[float]
    length_first: Optional[int]
    length_last: Optional[int]
    val_valid: Optional[bool]
    wall_time: float
    worker: str
    message: str
    # the yardstick (farmbot_rosplan.routes.yardstick): the optimal move cost of the problem when
    # optimal_exact, else a lower bound of it; cost_ratio = cost_last / optimal_cost
    optimal_cost: Optional[float] = None
    optimal_exact: Optional[bool] = None
    cost_ratio: Optional[float] = None
    # NAME+route runs: the planner's own cost before the route optimiser, and the optimiser's seconds
    route_cost_before: Optional[float] = None
    route_time: Optional[float] = None


@dataclass(frozen=True)
class PlanRow(_CsvRow):
    """One row of plans.csv: plan ``index`` (0 = first) of a run, found ``time`` s after the start."""

    planner: str
    domain: str
    layout: str
    size: int
    repetition: int
    index: int
    time: float
    cost: Optional[float]
    length: int
    valid: Optional[bool]


@dataclass(frozen=True)
class JobOutcome:
    run: RunRow
    plans: Tuple[PlanRow, ...] = ()


# -- one job --------------------------------------------------------------------


def outcome_from_result(job: Job, result, worker: str = "", optimum=None, route=None) -> JobOutcome:
    """The CSV rows of one ``PlanResult`` (farmbot_rosplan.planners); ``optimum``: the problem's
    ``WateringOptimum``; ``route``: the ``RouteReport`` of a NAME+route run."""

    def cost(found) -> Optional[float]:
        if found is None:
            return None
        return found.cost if found.cost is not None else found.move_cost

    first = result.plans[0] if result.plans else None
    last = result.best or (result.plans[-1] if result.plans else None)  # no valid plan: the last, rejected
    verdict = last.validation.valid if last is not None and last.validation is not None else None
    run = RunRow(
        *job.key, job.time_limit, result.status.value, result.exit_code,
        first.time if first else None, last.time if last else None, len(result.plans),
        cost(first), cost(last), first.length if first else None, last.length if last else None,
        verdict, result.wall_time, worker, result.message,
    )
    if optimum is not None:
        ratio = cost(last) / optimum.cost if cost(last) is not None and optimum.cost > 0 else None
        run = dataclasses.replace(run, optimal_cost=optimum.cost if optimum.exact else optimum.bound,
                                  optimal_exact=optimum.exact,
                                  cost_ratio=None if ratio is None or not optimum.exact else ratio)
        if not optimum.exact and cost(last) is not None and optimum.bound > 0:
            run = dataclasses.replace(run, cost_ratio=cost(last) / optimum.bound)  # an upper bound of the ratio
    if route is not None:
        run = dataclasses.replace(run, route_cost_before=route.cost_before, route_time=route.seconds)
    plans = tuple(
        PlanRow(*job.key, i, p.time, cost(p), p.length, p.validation.valid if p.validation is not None else None)
        for i, p in enumerate(result.plans))
    return JobOutcome(run, plans)


def failed_outcome(job: Job, message: str, status: str = "error") -> JobOutcome:
    """A run that produced no PlanResult (the job itself failed)."""
    return JobOutcome(RunRow(*job.key, job.time_limit, status, None, None, None, 0, None, None, None, None,
                             None, 0.0, "", message))


def _worker_address() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return ""


def run_job(job: Job) -> JobOutcome:
    """Generate the problem in a temporary directory, solve it, return the rows (runs on a worker)."""
    from farmbot_rosplan.garden.generator import watering_garden_problem
    from farmbot_rosplan.pddl.reader import load_domain
    from farmbot_rosplan.pddl.writer import format_problem
    from farmbot_rosplan.routes import RoutePlanner, routed_planner
    from farmbot_rosplan.routes.yardstick import watering_optimum

    domain_file = domain_path(job.domain)
    domain = load_domain(domain_file)
    garden = bench_garden(job.layout, job.size)  # the same garden gives the problem and the move costs
    problem = watering_garden_problem(garden, domain, name=f"watering-{job.layout}-{job.size}")
    planner = routed_planner(job.planner)      # NAME+route: the route optimiser after the planner
    report = None
    with tempfile.TemporaryDirectory(prefix="farmbot_rosplan-bench-") as tmp:
        problem_file = Path(tmp) / f"watering-{job.layout}-{job.size}-{job.domain}.pddl"
        problem_file.write_text(format_problem(problem, domain))
        if isinstance(planner, RoutePlanner):
            result, report = planner.solve_with_report(domain_file, problem_file, job.time_limit, validate=True,
                                                       distance=garden.distance)
        else:
            result = planner.solve(domain_file, problem_file, job.time_limit, validate=True,
                                   distance=garden.distance)
    optimum = watering_optimum(garden, OPTIMUM_TIME_LIMIT)
    return outcome_from_result(job, result, _worker_address(), optimum, report)


# -- the benchmark's configuration -------------------------------------------------


def parse_sizes(text: str) -> Tuple[int, ...]:
    """'1-100', '15,50,100' or '1-5,10,20-22' -> the sorted sizes (each at least 1)."""
    sizes = set()
    for part in text.split(","):
        part = part.strip()
        match = re.fullmatch(r"(\d+)(?:\s*-\s*(\d+))?", part)
        if not match:
            raise BenchmarkError(f"--sizes {text!r}: {part!r} is not a size or a range like 1-100")
        low = int(match.group(1))
        high = int(match.group(2)) if match.group(2) else low
        if low < 1 or high < low:
            raise BenchmarkError(f"--sizes {text!r}: {part!r} is not a range of sizes >= 1")
        sizes.update(range(low, high + 1))
    return tuple(sorted(sizes))


def parse_planners(text: str) -> Tuple[Tuple[str, str], ...]:
    """'ff,bfws,lama', 'lama-first:classical' or 'ff+route' (the planner, then the route optimiser)
    -> ((planner, domain), ...); the domain defaults per planner."""
    from farmbot_rosplan.planners import PLANNER_NAMES, split_route_suffix

    pairs = []
    for part in text.split(","):
        part = part.strip().lower()
        if not part:
            continue
        name, _, domain = part.partition(":")
        base, _ = split_route_suffix(name)
        if base not in PLANNER_NAMES:
            raise BenchmarkError(f"--planners {text!r}: unknown planner {name!r}; expected one of "
                                 f"{', '.join(PLANNER_NAMES)}, each optionally with +route")
        domain = domain or PLANNER_DOMAINS.get(base, "cost")
        if domain not in DOMAINS:
            raise BenchmarkError(f"--planners {text!r}: unknown domain {domain!r} for {name}; expected "
                                 f"{' or '.join(DOMAINS)}")
        if (name, domain) not in pairs:
            pairs.append((name, domain))
    if not pairs:
        raise BenchmarkError(f"--planners {text!r}: no planner named")
    return tuple(pairs)


def is_anytime(planner: str) -> bool:
    from farmbot_rosplan.planners import make_planner, split_route_suffix

    try:
        return make_planner(split_route_suffix(planner)[0]).anytime
    except PlannerError:
        return False


@dataclass(frozen=True)
class BenchConfig:
    """What to run: every planner on every layout, size and repetition.

    ``time_limit`` is for anytime planners, ``classical_time_limit`` for the others.
    """

    planners: Tuple[Tuple[str, str], ...]
    sizes: Tuple[int, ...]
    layouts: Tuple[str, ...]
    repetitions: int
    time_limit: float
    classical_time_limit: float

    def __post_init__(self):
        if self.repetitions < 1:
            raise BenchmarkError(f"--repetitions must be at least 1, not {self.repetitions}")
        for limit in (self.time_limit, self.classical_time_limit):
            if not limit > 0:
                raise BenchmarkError(f"time limits must be positive, not {limit}")
        if not self.sizes or not self.planners or not self.layouts:
            raise BenchmarkError("nothing to run: no sizes, planners or layouts")

    def jobs(self) -> List[Job]:
        """Repetition by repetition, so that an interrupted run has whole repetitions."""
        limits = {name: (self.time_limit if is_anytime(name) else self.classical_time_limit)
                  for name, _ in self.planners}
        real = real_garden_sizes() if "garden" in self.layouts else {}
        return [Job(name, domain, layout, size, rep, limits[name])
                for rep in range(self.repetitions)
                for size in self.sizes
                for layout in self.layouts if layout != "garden" or size in real  # the gardens have 15, 50
                for name, domain in self.planners]


# -- the CSV files ------------------------------------------------------------------


def _read_rows(path: Path, row_type) -> List:
    if not path.exists() or path.stat().st_size == 0:
        return []
    rows = []
    with open(path, newline="") as handle:
        reader = csv.DictReader(handle)
        required = [f.name for f in dataclasses.fields(row_type) if f.default is dataclasses.MISSING]
        missing = [c for c in required if c not in (reader.fieldnames or ())]
        if missing:
            raise BenchmarkError(f"not a {row_type.__name__} file: missing columns {', '.join(missing)}", str(path), 1)
        for record in reader:
            rows.append(row_type.from_csv(record, str(path), reader.line_num))
    return rows


def read_runs(path: Path) -> List[RunRow]:
    """The runs of a runs.csv, the last row of each key winning (a rerun supersedes)."""
    latest: Dict[Key, RunRow] = {}
    for row in _read_rows(Path(path), RunRow):
        latest.pop(row.key, None)
        latest[row.key] = row
    return list(latest.values())


def read_plans(path: Path) -> List[PlanRow]:
    return _read_rows(Path(path), PlanRow)


class ResultStore:
    """runs.csv and plans.csv in ``directory``, appended to by the client only."""

    def __init__(self, directory: Path):
        self.directory = Path(directory)
        self.runs_path = self.directory / RUNS_CSV
        self.plans_path = self.directory / PLANS_CSV

    def runs(self) -> List[RunRow]:
        return read_runs(self.runs_path)

    def plans(self) -> List[PlanRow]:
        return read_plans(self.plans_path)

    def prepare(self, rerun: Iterable[Key] = ()) -> Dict[Key, RunRow]:
        """Drop the rows of ``rerun`` and the plans of runs never recorded; the runs kept, by key.

        A plan row without its run row is left by an interruption between
        the two writes: the run will be redone, so its plans are dropped.
        """
        self.directory.mkdir(parents=True, exist_ok=True)
        rerun = set(rerun)
        runs = [r for r in self.runs() if r.key not in rerun]
        kept = {r.key: r for r in runs}
        plans = self.plans()
        plans_kept = [p for p in plans if p.key in kept]
        if rerun or len(plans_kept) != len(plans) or len(runs) != len(_read_rows(self.runs_path, RunRow)):
            self._rewrite(self.runs_path, RunRow, runs)
            self._rewrite(self.plans_path, PlanRow, plans_kept)
        return kept

    def append(self, outcome: JobOutcome) -> None:
        """Plans first, then the run: a run row means its plans are all written."""
        self.directory.mkdir(parents=True, exist_ok=True)
        self._append(self.plans_path, PlanRow, outcome.plans)
        self._append(self.runs_path, RunRow, (outcome.run,))

    @staticmethod
    def _rewrite(path: Path, row_type, rows: Sequence) -> None:
        tmp = path.with_suffix(".csv.tmp")
        with open(tmp, "w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=row_type.columns())
            writer.writeheader()
            writer.writerows(r.to_csv() for r in rows)
        os.replace(tmp, path)

    @staticmethod
    def _append(path: Path, row_type, rows: Sequence) -> None:
        new = not path.exists() or path.stat().st_size == 0
        with open(path, "a", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=row_type.columns())
            if new:
                writer.writeheader()
            writer.writerows(r.to_csv() for r in rows)
            handle.flush()


# -- running the jobs through Dask ---------------------------------------------------


@dataclass(frozen=True)
class BenchSummary:
    total: int  # jobs asked for
    skipped: int  # already in runs.csv
    ran: int  # completed now (a row was written)
    failed: int  # of those, jobs that raised or whose workers kept dying
    resubmitted: int  # jobs resubmitted after KilledWorker


def run_benchmark(jobs: Sequence[Job], store: ResultStore, client, *,
                  job_fn: Callable[[Job], JobOutcome] = run_job,
                  rerun: Iterable[Key] = (), retries: int = 2, resubmits: int = 2,
                  progress: bool = True) -> BenchSummary:
    """Run the ``jobs`` not yet in ``store`` on the Dask ``client``, writing each result as it completes.

    ``retries`` is Dask's per-task retry count for jobs that raise;
    ``resubmits`` is how often a job whose worker keeps dying
    (``KilledWorker``) is submitted again before it is recorded as failed.
    """
    from distributed import as_completed
    from distributed.scheduler import KilledWorker
    from tqdm import tqdm

    done = store.prepare(rerun)
    todo = deque(job for job in jobs if job.key not in done)
    skipped = len(jobs) - len(todo)
    pending: Dict[object, Tuple[Job, int]] = {}
    completed = as_completed()

    def submit(job: Job, attempt: int) -> None:
        key = f"bench-{job.label().replace('/', '-')}-{uuid.uuid4().hex[:8]}"
        future = client.submit(job_fn, job, key=key, retries=retries, pure=False)
        pending[future] = (job, attempt)
        completed.add(future)

    def fill() -> None:
        # No more jobs in flight than worker threads: a job is handed to a worker only when the
        # worker can start it, so a worker that dies loses only the job it was running (Dask
        # would otherwise assign small groups of tasks to workers ahead of time).
        capacity = max(1, sum(client.nthreads().values()))
        while todo and len(pending) < capacity:
            submit(todo.popleft(), 0)

    ran = failed = resubmitted = 0
    bar = tqdm(total=len(todo), desc="bench_planners", unit="run", disable=not progress or not todo,
               dynamic_ncols=True)
    try:
        fill()
        for future in completed:
            job, attempt = pending.pop(future)
            if future.status == "finished":
                outcome = future.result()
            else:
                error = future.exception()
                if isinstance(error, KilledWorker) and attempt < resubmits:
                    log.warning("%s: its worker died; resubmitting (attempt %d)", job.label(), attempt + 2)
                    future.release()
                    submit(job, attempt + 1)
                    resubmitted += 1
                    continue
                failed += 1
                outcome = failed_outcome(job, f"job failed: {type(error).__name__}: {error}")
                log.error("%s: %s", job.label(), outcome.run.message)
            future.release()
            store.append(outcome)
            ran += 1
            bar.set_postfix_str(f"{job.label()} {outcome.run.status}", refresh=False)
            bar.update(1)
            fill()
    except BaseException:
        client.cancel(list(pending))
        raise
    finally:
        bar.close()
    return BenchSummary(len(jobs), skipped, ran, failed, resubmitted)


@contextlib.contextmanager
def dask_client(scheduler: Optional[str] = None, workers: int = 2):
    """A Dask client: on the scheduler at ``tcp://HOST:PORT``, else on an embedded LocalCluster
    of ``workers`` processes with one thread each (one planner per core), bound to loopback."""
    from distributed import Client, LocalCluster

    if scheduler:
        with Client(scheduler, timeout="30s") as client:
            yield client
        return
    if workers < 1:
        raise BenchmarkError(f"--workers must be at least 1, not {workers}")
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR)
    try:
        with Client(cluster) as client:
            yield client
    finally:
        # Bounded: closing while a nanny restarts a dead worker can otherwise wait forever.
        try:
            cluster.close(timeout=CLOSE_TIMEOUT)
        except (TimeoutError, asyncio.TimeoutError):
            log.warning("the local Dask cluster did not close within %g s; its processes end with this one",
                        CLOSE_TIMEOUT)
