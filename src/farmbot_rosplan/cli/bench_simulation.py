"""``bench_simulation``: the thesis's simulation experiment (farmbot_rosplan.bench.simulation).

    bench_simulation --quick                        # one small-garden run per planner
    bench_simulation --gardens small,large --repetitions 5 --out bench-out/simulation
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import List, Tuple

from farmbot_rosplan.bench.simulation import PAIRS, append_row, done_keys, plan_runs, read_rows, run_one
from farmbot_rosplan.errors import InputError


def _pairs(text: str) -> List[Tuple[str, str]]:
    pairs = []
    for item in text.split(","):
        if "/" not in item:
            raise InputError(f"--pairs: {item!r} is not DOMAIN/PLANNER (e.g. cost/lama)")
        domain, planner = item.split("/", 1)
        if domain not in ("classical", "cost", "numeric", "processes"):
            raise InputError(f"--pairs: unknown domain {domain!r} in {item!r}")
        pairs.append((domain, planner))
    return pairs


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="bench_simulation", description=(
        "The thesis's simulation experiment: farm.launch headless per garden, domain/planner pair "
        "and repetition; one CSV row per run with Table IV's columns, and Figs 35-36."))
    parser.add_argument("--gardens", default="small,large", help="comma-separated: small, large or garden files")
    parser.add_argument("--pairs", default=",".join(f"{d}/{p}" for d, p in PAIRS),
                        help="comma-separated DOMAIN/PLANNER pairs (default: the thesis's four)")
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--transitions", type=int, default=21)
    parser.add_argument("--time-scale", type=float, default=float("inf"),
                        help="the simulated device's time scale (default inf: event time, see farm.launch)")
    parser.add_argument("--time-limit", type=float, help="one planner time limit for every run "
                        "(default: the thesis's: 5 s small, 30 s Dual-BFWS and 50 s LAMA large)")
    parser.add_argument("--timeout", type=float, default=3600.0, help="wall seconds before a run is stopped")
    parser.add_argument("--out", type=Path, default=Path("bench-out/simulation"))
    parser.add_argument("--quick", action="store_true",
                        help="one small-garden repetition per planner (21 transitions, the thesis's 5 s limits)")
    parser.add_argument("--no-plots", action="store_true")
    parser.add_argument("--plots-only", action="store_true")
    args = parser.parse_args(argv)
    try:
        pairs = _pairs(args.pairs)
    except InputError as err:
        print(f"bench_simulation: {err}", file=sys.stderr)
        return 2
    gardens = [g for g in args.gardens.split(",") if g]
    reps, scale, limit = args.repetitions, args.time_scale, args.time_limit
    if args.quick:
        gardens, reps = ["small"], 1
    args.out.mkdir(parents=True, exist_ok=True)
    csv_path = args.out / "runs.csv"
    if not args.plots_only:
        runs = plan_runs(gardens, pairs, reps, limit)
        done = done_keys(read_rows(csv_path))
        todo = [r for r in runs if r.key not in done]
        print(f"bench_simulation: {len(runs)} run(s), {len(runs) - len(todo)} already in {csv_path}")
        logs = args.out / "logs"
        logs.mkdir(exist_ok=True)
        try:
            from tqdm import tqdm
            progress = tqdm(todo, unit="run")
        except ImportError:
            progress = todo
        for run in progress:
            row = run_one(run, args.transitions, scale, args.timeout, logs)
            append_row(csv_path, row)
            status = "ok" if str(row.get("completed")) == "True" else f"STOPPED: {row.get('stop_reason')}"
            print(f"  {run.garden} {run.domain}/{run.planner} #{run.repetition}: total {row.get('total_time', '-')} s "
                  f"(move {row.get('move', '-')}, planner {row.get('planner_time', '-')}, other "
                  f"{row.get('other', '-')}) wall {row['wall_time']} s  {status}", flush=True)
    if not args.no_plots:
        from farmbot_rosplan.bench.simulation_plots import plot_moisture, plot_simulation
        for path in plot_simulation(csv_path, args.out):
            print(f"  plot: {path}")
        for garden in gardens:   # issue 21: water stress and water per pair (the moisture figure)
            for path in plot_moisture([csv_path], args.out, garden):
                print(f"  plot: {path}")
    return 0
