"""Measure the route solvers: quality against the exact optimum, and time (docs/routes.md).

    python -m farmbot_rosplan.routes.measure --sizes 15,50,100,200 --repeats 3

The instances are the watering routes of the benchmark: from the watering
nozzle's slot through every plant, open end. 15 and 50 positions are the
thesis's real gardens (``small``, ``large``: Euclidean mm); every size is also
run on the block layout (Manhattan grid steps) and on uniformly random
positions in the large garden's bed (seed 0, Euclidean mm). The optimum comes
from ``tsp.optimal_path`` (MILP with subtour cuts; when it does not converge
within ``--exact-limit`` the table gives the bound and says so). Times are
medians over ``--repeats`` runs, measured in this process.
"""
from __future__ import annotations

import argparse
import random
import statistics
import sys
import time
from typing import List, Optional, Sequence, Tuple

from farmbot_rosplan.routes import tsp

WATER_SLOT = "wateringnozzlepos"


def garden_matrix(garden) -> List[List[float]]:
    from farmbot_rosplan.routes.yardstick import watering_matrix

    return watering_matrix(garden)


def random_matrix(n: int, seed: int = 0) -> List[List[float]]:
    from farmbot_rosplan.garden import load_garden

    large = load_garden("large")
    rng = random.Random(seed)
    slot = large.location(WATER_SLOT).point
    points = [(slot.x, slot.y)] + [(rng.uniform(0, large.bed.x), rng.uniform(0, large.bed.y)) for _ in range(n)]
    return [[float(round(((ax - bx) ** 2 + (ay - by) ** 2) ** 0.5)) for bx, by in points] for ax, ay in points]


def instances(sizes: Sequence[int]) -> List[Tuple[str, List[List[float]]]]:
    from farmbot_rosplan.garden import layout, load_garden

    out = []
    real = {len(g.position_names): g for g in (load_garden("small"), load_garden("large"))}
    for n in sizes:
        if n in real:
            out.append((f"{real[n].name} garden", garden_matrix(real[n])))
        out.append(("block layout", garden_matrix(layout("block", n))))
        out.append(("random, large bed", random_matrix(n)))
    return out


def measure(matrix, solver: str, repeats: int, time_limit: float) -> Tuple[float, float]:
    """(cost of the first run, median seconds)."""
    costs, times = [], []
    for _ in range(repeats):
        started = time.perf_counter()
        solution = tsp.solve_path(matrix, None, solver, time_limit)
        times.append(time.perf_counter() - started)
        costs.append(solution.cost)
    return max(costs), statistics.median(times)


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m farmbot_rosplan.routes.measure", description=__doc__.split("\n")[0])
    parser.add_argument("--sizes", default="15,50,100,200")
    parser.add_argument("--solvers", default="elkai,fast-tsp,ortools")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--time-limit", type=float, default=1.0, help="seconds for fast-tsp and ortools (default 1)")
    parser.add_argument("--exact-limit", type=float, default=120.0, help="seconds for the MILP yardstick (default 120)")
    args = parser.parse_args(argv)
    try:
        sizes = [int(s) for s in args.sizes.split(",")]
    except ValueError:
        parser.error(f"--sizes: comma-separated numbers, not {args.sizes!r}")
    solvers = [s.strip() for s in args.solvers.split(",") if s.strip()]
    for solver in solvers:
        missing = tsp.unavailable(solver)
        if missing:     # one line, before minutes of measuring (issue 25 item 5)
            print(f"measure: {missing}; measure the others with --solvers "
                  f"{','.join(s for s in solvers if s != solver and not tsp.unavailable(s)) or 'fast-tsp'}",
                  file=sys.stderr)
            return 2
    print("| instance | n | optimum (method) | " + " | ".join(f"{s}: ratio, median s" for s in solvers) + " |")
    print("|---|---|---|" + "---|" * len(solvers))
    for name, matrix in instances(sizes):
        n = len(matrix) - 1
        optimum = tsp.optimal_path(matrix, None, time_limit=args.exact_limit)
        yard = optimum.cost if optimum.exact else optimum.bound
        label = (f"{optimum.cost:g} (exact, {optimum.seconds:.1f} s)" if optimum.exact else
                 f"bound {optimum.bound:g}, best {optimum.cost:g} ({optimum.method})")
        cells = []
        for solver in solvers:
            try:
                cost, seconds = measure(matrix, solver, args.repeats, args.time_limit)
            except tsp.RouteError as err:   # this instance is not one the solver takes: said in its cell
                cells.append(f"- ({err})")
                continue
            cells.append(f"{cost / yard:.4f}, {seconds:.3f}")
        print(f"| {name} | {n} | {label} | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
