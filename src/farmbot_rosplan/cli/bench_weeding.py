"""``bench_weeding``: d4's planning time against d3's with hundreds of weeds (farmbot_rosplan.bench.weeding).

    bench_weeding --garden large --rounds 7 --planners ff,lama-first,lama --repeats 5 --out weeding.csv
    make_results ... --weeding weeding.csv
"""
from __future__ import annotations

import argparse
import csv
import math
import statistics
import sys
from pathlib import Path

from farmbot_rosplan.bench import weeding
from farmbot_rosplan.bench.weeding import GOALS, detected_weeds, domain_kind, solve_stages
from farmbot_rosplan.errors import FarmbotRosplanError
from farmbot_rosplan.garden import load_garden


def main(argv=None) -> int:
    from farmbot_rosplan.planners import PLANNER_NAMES, make_planner

    parser = argparse.ArgumentParser(prog="bench_weeding", description=weeding.__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--garden", default="large", help="small, large or a garden file (default large)")
    parser.add_argument("--rounds", type=int, default=7, help="weeds grown around each plant (default 7)")
    parser.add_argument("--planners", default="ff,lama-first,lama",
                        help=f"comma-separated NAME or NAME:DOMAIN, NAME from {', '.join(PLANNER_NAMES)}; "
                             f"the domain defaults to the thesis's pairing (lama, dual-bfws: cost; others: "
                             f"classical); anytime planners count the time to their first plan")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--out", type=Path, help="CSV of every run")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar (on stderr) over the solves")
    args = parser.parse_args(argv)
    try:
        garden = load_garden(args.garden)
        planners = []
        for spec in (n.strip() for n in args.planners.split(",") if n.strip()):
            name, _, kind = spec.partition(":")
            planner = make_planner(name)
            kind = kind or domain_kind(planner)
            if kind not in ("classical", "cost"):
                raise FarmbotRosplanError(f"--planners {spec!r}: the domain is classical or cost, not {kind!r}")
            planners.append((planner, kind))
        if args.rounds < 0 or args.repeats < 1:
            raise FarmbotRosplanError("--rounds must be >= 0 and --repeats >= 1")
    except FarmbotRosplanError as err:
        print(f"bench_weeding: {err}", file=sys.stderr)
        return 2
    solves = len(planners) * len(GOALS) * args.repeats
    print(f"{garden.name}: growing {args.rounds} weed(s) around each of {len(garden.positions)} plants and "
          f"detecting them through the simulated FarmBot, then {solves} solves (time limit {args.time_limit:g} s)",
          flush=True)
    updates, found = detected_weeds(garden, args.rounds)
    print(f"{garden.name}: {len(garden.positions)} plants, {found} weeds found by detect_weed", flush=True)
    rows = solve_stages(garden, planners, updates, found, args.repeats, args.time_limit,
                        progress=not args.no_progress)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        with args.out.open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    print(f"{'planner':<12} {'domain':<10} {'objects d3/d4':>14} {'d3 median s':>12} {'d4 median s':>12} "
          f"{'d4/d3':>7}  plans valid")
    for planner, kind in planners:
        mine = [r for r in rows if r["planner"] == planner.name and r["domain"] == kind]
        med = {s: statistics.median(r["time"] for r in mine if r["stage"] == s) for s in GOALS}
        ratio = med["d4"] / med["d3"] if med["d3"] > 0 else math.inf
        objs = "/".join(str(next(r["objects"] for r in mine if r["stage"] == s)) for s in GOALS)
        print(f"{planner.name:<12} {mine[0]['domain']:<10} {objs:>14} {med['d3']:12.3f} {med['d4']:12.3f} {ratio:7.2f}  "
              f"{sum(r['valid'] for r in mine)}/{len(mine)}")
    return 0 if all(r["valid"] for r in rows) else 1

