"""``bench_planners``: the planner scale-up benchmark of thesis section V, with CSV results and plots.

    bench_planners                                  # the thesis's profile (hours: see docs/results.md)
    bench_planners --quick --out bench-out/planners # a few sizes, 2 repetitions, short limits
    bench_planners --sizes 15,50,100 --planners ff,lama --repetitions 3 --time-limit 30
    bench_planners --scheduler tcp://10.0.0.5:8786  # on a cluster of `dask scheduler` / `dask worker`
    bench_planners --plots-only --out bench-out/planners
    bench_planners --layout block,garden --sizes 15,50,100 --planners ff,ff+route,lama-first+route

Each run solves the watering problem of section V-A (N plants, all to be
watered) with one planner on its domain: FF and BFWS on the classical
domain, LAMA and Dual-BFWS on the action-cost domain (``name:domain``
overrides, e.g. ``lama-first:classical``; ``NAME+route`` adds the route
optimiser after the planner, docs/routes.md). Every run is compared with
the problem's optimal route (``optimal_cost``, ``cost_ratio`` in runs.csv).
Layout ``garden`` runs the thesis's real gardens (sizes 15 and 50 only; other
sizes are left out for it). Results go to OUT/runs.csv and
OUT/plans.csv as they complete; runs already there are skipped, so an
interrupted benchmark resumes where it stopped. Jobs run on Dask: an
embedded cluster of --workers processes (one planner per core) unless
--scheduler names one.
"""
from __future__ import annotations

import argparse
import logging
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence, Tuple

from farmbot_rosplan.bench import plots, results
from farmbot_rosplan.bench.scaleup import (LAYOUTS, THESIS_PLANNERS, BenchConfig, BenchmarkError, BenchSummary,
                                           ResultStore, dask_client, parse_planners, parse_sizes, run_benchmark)
from farmbot_rosplan.errors import FarmbotRosplanError, PlannerError
from farmbot_rosplan.paths import PACKAGE_ROOT


@dataclass(frozen=True)
class Profile:
    sizes: str
    repetitions: int
    time_limit: float
    classical_time_limit: float


#: Thesis section V-A: sizes 1-100, 10 repetitions, 90 s for the anytime planners.
FULL = Profile(sizes="1-100", repetitions=10, time_limit=90.0, classical_time_limit=90.0)
#: A few sizes up to the thesis's 100, 2 repetitions, 30 s (past the 20 s after which the thesis saw
#: almost no improvement; 15 s was too short for LAMA to improve at 100 plants): about 7 minutes on 2 cores.
QUICK = Profile(sizes="1,10,25,50,100", repetitions=2, time_limit=30.0, classical_time_limit=30.0)


#: "both": the thesis's two layout generators.
THESIS_LAYOUTS: Tuple[str, ...] = ("block", "row")


def _layouts(text: str) -> Tuple[str, ...]:
    names = []
    for part in text.split(","):
        part = part.strip().lower()
        for name in (THESIS_LAYOUTS if part == "both" else (part,)):
            if name not in LAYOUTS:
                raise argparse.ArgumentTypeError(f"unknown layout {name!r}; expected {', '.join(LAYOUTS)} or both")
            if name not in names:
                names.append(name)
    if not names:
        raise argparse.ArgumentTypeError("no layout named")
    return tuple(names)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bench_planners", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog="Defaults are the thesis's (section V); --quick changes those not given.")
    parser.add_argument("--sizes", help=f"problem sizes, e.g. 1-100 or 15,50,100 (default {FULL.sizes}; "
                                         f"quick {QUICK.sizes})")
    parser.add_argument("--planners", default=",".join(THESIS_PLANNERS),
                        help="planners, each NAME or NAME:DOMAIN, NAME+route for the planner then the route "
                             "optimiser (default %(default)s; also lama-first, lama-fd26)")
    parser.add_argument("--repetitions", type=int, help=f"runs of each setting (default {FULL.repetitions}; "
                                                          f"quick {QUICK.repetitions})")
    parser.add_argument("--time-limit", type=float, help=f"seconds for each anytime planner run "
                                                           f"(default {FULL.time_limit:g}; quick {QUICK.time_limit:g})")
    parser.add_argument("--classical-time-limit", type=float,
                        help=f"seconds for each run of the other planners (default {FULL.classical_time_limit:g}; "
                             f"quick {QUICK.classical_time_limit:g})")
    parser.add_argument("--layout", type=_layouts, default=THESIS_LAYOUTS,
                        help=f"garden layouts, comma-separated, of {', '.join(LAYOUTS)}, or both "
                             f"(= {','.join(THESIS_LAYOUTS)}, the default); garden = the real gardens (15, 50)")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                        help="processes of the embedded Dask cluster (default: one per core, %(default)s)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                        help="use this Dask scheduler (started with `dask scheduler`) instead of an embedded cluster")
    parser.add_argument("--out", type=Path, default=PACKAGE_ROOT / "bench-out" / "planners",
                        help="directory for runs.csv, plans.csv and the plots (default %(default)s)")
    parser.add_argument("--quick", action="store_true", help="the quick profile (a few sizes, 2 repetitions, "
                                                              "short limits; minutes, not days)")
    parser.add_argument("--retry-errors", action="store_true",
                        help="run again the runs recorded with status error or not-installed")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--no-plots", action="store_true", help="write the CSVs only")
    group.add_argument("--plots-only", action="store_true", help="plot the CSVs in --out; run nothing")
    return parser


def config_from(args: argparse.Namespace) -> BenchConfig:
    profile = QUICK if args.quick else FULL
    pick = lambda value, default: default if value is None else value  # noqa: E731
    return BenchConfig(
        planners=parse_planners(args.planners),
        sizes=parse_sizes(pick(args.sizes, profile.sizes)),
        layouts=args.layout,
        repetitions=pick(args.repetitions, profile.repetitions),
        time_limit=pick(args.time_limit, profile.time_limit),
        classical_time_limit=pick(args.classical_time_limit, profile.classical_time_limit),
    )


def installed_planners(config: BenchConfig) -> Tuple[Tuple[Tuple[str, str], ...], Tuple[str, ...]]:
    """The planner/domain pairs whose planner is installed here, and a note for each that is not."""
    from farmbot_rosplan.planners import make_planner

    keep, notes = [], []
    from farmbot_rosplan.routes import split_route_suffix

    for name, domain in config.planners:
        planner = make_planner(split_route_suffix(name)[0])
        try:
            getattr(planner, "check_installed", lambda: None)()
        except PlannerError as err:
            notes.append(f"skipping {name}: {err}")
            continue
        if not planner.supports(domain):
            notes.append(f"skipping {name} on the {domain} domain: it does not accept that domain")
            continue
        keep.append((name, domain))
    return tuple(keep), tuple(notes)


def print_plots(report: plots.PlotReport, out=None) -> None:
    out = out or sys.stdout  # looked up now, not when this module was imported
    pngs = [p for p in report.written if p.suffix == ".png"]
    if pngs:
        print(f"plots ({len(report.written)} files, PNG and SVG) in {pngs[0].parent}:", file=out)
        for path in pngs:
            print(f"  {path.name} {path.with_suffix('.svg').name}", file=out)
    for stem, why in report.skipped:
        print(f"  not drawn: {stem}: {why}", file=out)


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    import distributed  # noqa: F401  (importing it sets its loggers' levels: quieten them after)

    logging.getLogger("distributed").setLevel(logging.WARNING)  # its INFO lines would bury the progress bar
    store = ResultStore(args.out)
    try:
        if args.plots_only:
            report = plots.plot_all(store.runs(), store.plans(), args.out)
            print_plots(report)
            return 0 if report.written else 1
        config = config_from(args)
        if args.scheduler:
            notes = ()  # the workers decide: a planner missing there is recorded as not-installed
        else:
            planners, notes = installed_planners(config)
            if not planners:
                raise BenchmarkError("none of the planners asked for is installed: " + "; ".join(notes))
            config = BenchConfig(planners, config.sizes, config.layouts, config.repetitions,
                                 config.time_limit, config.classical_time_limit)
        for note in notes:
            print(f"bench_planners: {note}", file=sys.stderr)
        jobs = config.jobs()
        rerun = ()
        if args.retry_errors:
            wanted = {job.key for job in jobs}
            rerun = [r.key for r in store.runs() if r.key in wanted and r.status in ("error", "not-installed")]
        where = args.scheduler or f"a local Dask cluster of {args.workers} worker(s)"
        print(f"bench_planners: {len(jobs)} runs ({', '.join(f'{p}:{d}' for p, d in config.planners)}; "
              f"{len(config.sizes)} sizes {config.sizes[0]}-{config.sizes[-1]}; {', '.join(config.layouts)} layout; "
              f"{config.repetitions} repetition(s); limits {config.time_limit:g} s anytime, "
              f"{config.classical_time_limit:g} s others) on {where}; results in {args.out}")
        started = time.monotonic()
        recorded = {r.key for r in store.runs()} - set(rerun)
        if all(job.key in recorded for job in jobs):
            summary = BenchSummary(len(jobs), len(jobs), 0, 0, 0)  # nothing to run: no cluster needed
        else:
            try:
                with dask_client(args.scheduler, args.workers) as client:
                    summary = run_benchmark(jobs, store, client, rerun=rerun, progress=not args.no_progress)
            except OSError as err:
                raise BenchmarkError(f"cannot reach the Dask scheduler: {err}", args.scheduler) from None
        elapsed = time.monotonic() - started
        print(f"bench_planners: ran {summary.ran}, skipped {summary.skipped} already in {store.runs_path.name}, "
              f"{summary.failed} failed, {summary.resubmitted} resubmitted after a worker died; "
              f"{elapsed:.1f} s wall time")
        wanted = {job.key for job in jobs}
        runs = [r for r in store.runs() if r.key in wanted]
        print(results.markdown_table(*results.summary_table(runs)))
        if not args.no_plots:
            print_plots(plots.plot_all(store.runs(), store.plans(), args.out))
        return 1 if summary.failed else 0
    except FarmbotRosplanError as err:
        print(f"bench_planners: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"bench_planners: interrupted; the runs finished so far are in {store.runs_path} "
              "(run the same command again to resume)", file=sys.stderr)
        return 130
