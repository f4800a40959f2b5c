"""``make_results``: writes docs/results.md from the benchmarks' CSVs (farmbot_rosplan.bench.results).

    make_results                                   # bench-out/planners -> docs/results.md
    make_results --bench /tmp/quick-bench --out /tmp/results.md
    make_results --bench docs/results --bench bench-out/routes   # merged (the document copies the merge)
"""
from __future__ import annotations

import argparse
import csv
import sys
import tempfile
from pathlib import Path
from typing import Optional, Sequence

from farmbot_rosplan.bench import results
from farmbot_rosplan.bench.results import read_simulation, write_document
from farmbot_rosplan.bench.scaleup import (PLANS_CSV, RUNS_CSV, BenchmarkError, PlanRow, ResultStore, RunRow,
                                           read_plans, read_runs)
from farmbot_rosplan.errors import FarmbotRosplanError
from farmbot_rosplan.paths import PACKAGE_ROOT


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="make_results", description=results.__doc__.splitlines()[0])
    parser.add_argument("--bench", type=Path, action="append",
                        help="directory of the scale-up benchmark's runs.csv and plans.csv (default "
                             f"{PACKAGE_ROOT / 'bench-out' / 'planners'}); repeat it to merge several benchmarks")
    parser.add_argument("--simulation", type=Path, action="append",
                        help="the simulation benchmark's runs.csv; skipped if missing (default "
                             f"{PACKAGE_ROOT / 'bench-out' / 'simulation' / 'runs.csv'}); repeat it to merge")
    parser.add_argument("--routes", type=Path, action="append",
                        help="directory of a bench_planners run with NAME+route planners (issue 10): its runs "
                             "give the optimal-routes section and Fig. 26 (default: none); may repeat")
    parser.add_argument("--weeding", type=Path,
                        help="bench_weeding's CSV (--out): the weeding-at-scale section (default: none)")
    parser.add_argument("--out", type=Path, default=PACKAGE_ROOT / "docs" / "results.md",
                        help="the document to write; figures go to a directory of its stem (default %(default)s)")
    args = parser.parse_args(argv)
    try:
        benches = args.bench or [PACKAGE_ROOT / "bench-out" / "planners"]
        runs, plan_rows = [], []
        for bench in benches:
            if (bench / RUNS_CSV).exists():
                runs += read_runs(bench / RUNS_CSV)
            if (bench / PLANS_CSV).exists():
                plan_rows += read_plans(bench / PLANS_CSV)
        runs_path = benches[0] / RUNS_CSV
        if len(benches) > 1 and runs:  # the document's copy of the data is the merged data
            merged = Path(tempfile.mkdtemp(prefix="make_results-"))
            ResultStore._rewrite(merged / RUNS_CSV, RunRow, runs)
            ResultStore._rewrite(merged / PLANS_CSV, PlanRow, plan_rows)
            benches = [merged]
        runs_path, plans_path = benches[0] / RUNS_CSV, benches[0] / PLANS_CSV
        sim_paths = [p for p in (args.simulation or [PACKAGE_ROOT / "bench-out" / "simulation" / "runs.csv"])
                     if p.exists()]
        simulation = [row for p in sim_paths for row in read_simulation(p)] if sim_paths else None
        sim_copy = sim_paths[0] if sim_paths else Path("-")
        if len(sim_paths) > 1:  # the document's copy is the merge
            sim_copy = Path(tempfile.mkdtemp(prefix="make_results-")) / "simulation-runs.csv"
            with open(sim_copy, "w", newline="") as handle:
                columns = list(dict.fromkeys(k for row in simulation for k in row))
                writer = csv.DictWriter(handle, fieldnames=columns)
                writer.writeheader()
                writer.writerows(simulation)
        route_runs = []
        for routes in args.routes or ():
            if not (routes / RUNS_CSV).exists():
                raise BenchmarkError("no runs.csv here (run bench_planners with NAME+route planners)", str(routes))
            route_runs += read_runs(routes / RUNS_CSV)
        if not runs and simulation is None and not route_runs:
            raise BenchmarkError(f"no results to report: neither {runs_path} nor a simulation runs.csv exists")
        sources = [str(b) for b in (args.bench or benches)] + [str(p) for p in sim_paths]
        figures = sorted(sim_paths[0].parent.glob("fig3[56]*.png")) if sim_paths else []
        copies = {RUNS_CSV: runs_path, PLANS_CSV: plans_path, "simulation-runs.csv": sim_copy}
        for routes in args.routes or ():
            copies[f"routes-{routes.name}.csv"] = routes / RUNS_CSV
            sources.append(str(routes))
        weeding = []
        if args.weeding:
            if not args.weeding.exists():
                raise BenchmarkError("no such file (bench_weeding --out writes it)", str(args.weeding))
            with open(args.weeding, newline="") as handle:
                weeding = list(csv.DictReader(handle))
            missing = {"planner", "domain", "stage", "time", "weeds", "objects", "facts", "valid"} - set(
                weeding[0] if weeding else ())
            if missing:
                raise BenchmarkError(f"not a bench_weeding CSV: missing columns {', '.join(sorted(missing))}",
                                     str(args.weeding), 1)
            copies["weeding.csv"] = args.weeding
            sources.append(str(args.weeding))
        out, report = write_document(runs, plan_rows, args.out, sources=sources, simulation=simulation,
                                     simulation_figures=figures, copy_files=copies, route_runs=route_runs,
                                     weeding=weeding)
    except FarmbotRosplanError as err:
        print(f"make_results: {err}", file=sys.stderr)
        return 2
    print(f"make_results: wrote {out} and {len(report.written)} figure files in {out.parent / out.stem}")
    return 0
