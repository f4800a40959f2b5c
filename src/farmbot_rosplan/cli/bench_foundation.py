"""``bench_foundation``: issue 1's planner measurements (farmbot_rosplan.bench.foundation).

    bench_foundation                    # sizes 15 50 100, limits 5 30 (a few minutes)
    bench_foundation --sizes 15 --limits 2 5 --planners ff lama
"""
from __future__ import annotations

import argparse
import json
import logging
import sys
from dataclasses import asdict
from pathlib import Path
from typing import Optional, Sequence

from farmbot_rosplan.bench import foundation
from farmbot_rosplan.bench.foundation import LIMITS, PLANNERS, SIZES, format_table, run
from farmbot_rosplan.errors import FarmbotRosplanError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bench_foundation", description=foundation.__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES), metavar="N")
    parser.add_argument("--limits", type=float, nargs="+", default=list(LIMITS), metavar="S",
                        help="time limits in seconds; every planner runs once with the longest")
    parser.add_argument("--planners", nargs="+", default=[n for n, _ in PLANNERS], metavar="NAME",
                        help=f"from {', '.join(n for n, _ in PLANNERS)}")
    parser.add_argument("--out", type=Path, help="keep the generated problems here")
    parser.add_argument("--json", type=Path, help="also write the measurements as JSON to this file")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.WARNING if args.quiet else logging.INFO,
                        format="bench_foundation: %(message)s", stream=sys.stderr)
    pairs = dict(PLANNERS)
    unknown = [n for n in args.planners if n not in pairs]
    if unknown or any(n < 1 for n in args.sizes) or any(s <= 0 for s in args.limits):
        what = f"unknown planner {unknown[0]!r}" if unknown else "sizes and limits must be positive"
        print(f"bench_foundation: {what}", file=sys.stderr)
        return 2
    try:
        measurements = run(args.sizes, sorted(args.limits), [(n, pairs[n]) for n in args.planners], args.out)
    except FarmbotRosplanError as err:
        print(f"bench_foundation: {err}", file=sys.stderr)
        return 1
    print(format_table(measurements, sorted(args.limits)))
    if args.json:
        args.json.write_text(json.dumps([asdict(m) for m in measurements], indent=2))
    return 0

