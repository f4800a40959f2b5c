"""Issue 1's planner measurements: first plan, best cost within 5 s and 30 s, plan length.

For each size (15, 50, 100) of the block layout (thesis section V-A, Fig. 7)
the watering problem is generated for both domains, and each planner runs
once on its domain (FF and BFWS: classical; LAMA, LAMA's first plan,
Dual-BFWS and FD 26.6's LAMA when installed: cost) with the longest limit.
The best cost within a shorter limit is read from the same run: the anytime
planners' plans carry the time they appeared. Every plan is checked by VAL;
costs are VAL's total-cost on the cost domain and the move cost from the
layout's distances on the classical one, so they compare.

    bench_foundation                    # sizes 15 50 100, limits 5 30 (a few minutes)
    bench_foundation --sizes 15 --limits 2 5 --planners ff lama
"""
from __future__ import annotations

import logging
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional, Sequence, Tuple

from farmbot_rosplan import paths
from farmbot_rosplan.errors import PlannerError
from farmbot_rosplan.planners import PlanResult, make_planner

log = logging.getLogger(__name__)

SIZES = (15, 50, 100)
LIMITS = (5.0, 30.0)
#: Each planner with the domain it runs on (the thesis's pairing, plus lama-first and FD 26.6).
PLANNERS: Tuple[Tuple[str, str], ...] = (
    ("ff", "classical"), ("bfws", "classical"), ("lama-first", "cost"),
    ("lama", "cost"), ("dual-bfws", "cost"), ("lama-fd26", "cost"),
)


@dataclass(frozen=True)
class Measurement:
    planner: str
    domain: str
    size: int
    status: str
    exit_code: Optional[int]
    wall_time: float
    n_plans: int
    first_time: Optional[float]
    first_cost: Optional[float]
    best_costs: Tuple[Tuple[float, Optional[float]], ...]  # (limit, best cost within it)
    best_length: Optional[int]  # of the best plan within the longest limit
    all_valid: bool
    message: str


def measure(result: PlanResult, domain: str, size: int, limits: Sequence[float]) -> Measurement:
    first = result.first

    def cost(found):
        if found is None:
            return None
        return found.cost if found.cost is not None else found.move_cost

    best_costs = tuple((limit, cost(result.best_within(limit))) for limit in limits)
    best = result.best_within(max(limits))
    return Measurement(
        planner=result.planner, domain=domain, size=size, status=result.status.value,
        exit_code=result.exit_code, wall_time=round(result.wall_time, 3), n_plans=len(result.plans),
        first_time=None if first is None else round(first.time, 3), first_cost=cost(first),
        best_costs=best_costs, best_length=None if best is None else best.length,
        all_valid=all(p.validation is not None and p.validation.valid for p in result.plans),
        message=result.message,
    )


def run(sizes: Sequence[int], limits: Sequence[float], planners: Sequence[Tuple[str, str]],
        out_dir: Optional[Path] = None) -> List[Measurement]:
    """Generate the problems and run every planner once per size; skips planners not installed."""
    from farmbot_rosplan.garden.generator import watering_problem
    from farmbot_rosplan.garden.layouts import layout
    from farmbot_rosplan.pddl.reader import load_domain
    from farmbot_rosplan.pddl.writer import write_problem

    domains = {kind: load_domain(paths.domain_path(kind)) for kind in ("classical", "cost")}
    measurements: List[Measurement] = []
    with tempfile.TemporaryDirectory(prefix="farmbot_rosplan-foundation-") as tmp:
        where = Path(out_dir) if out_dir else Path(tmp)
        where.mkdir(parents=True, exist_ok=True)
        for size in sizes:
            garden = layout("block", size)
            files = {kind: write_problem(watering_problem(size, "block", domain), domain,
                                         where / f"watering-block-{size}-{kind}.pddl")
                     for kind, domain in domains.items()}
            for name, kind in planners:
                planner = make_planner(name)
                try:
                    planner.check_installed()
                except PlannerError as err:
                    log.warning("skipping %s: %s", name, err)
                    continue
                # Non-anytime planners stop by themselves; the longest limit only bounds them.
                log.info("size %d: %s on the %s domain (limit %g s)", size, name, kind, max(limits))
                result = planner.solve(paths.domain_path(kind), files[kind], max(limits),
                                       distance=garden.distance)
                measurements.append(measure(result, kind, size, limits))
                log.info("  %s", format_row(measurements[-1]))
    return measurements


def _n(value, digits: int = 0) -> str:
    if value is None:
        return "-"
    return f"{value:.{digits}f}" if digits else f"{value:g}"


def format_row(m: Measurement) -> str:
    bests = " | ".join(_n(c) for _, c in m.best_costs)
    return (f"| {m.planner} ({m.domain}) | {m.size} | {m.status} | {_n(m.first_time, 2)} | {_n(m.first_cost)} | "
            f"{bests} | {_n(m.best_length)} | {m.n_plans} | {'yes' if m.all_valid else 'NO'} |")


def format_table(measurements: Sequence[Measurement], limits: Sequence[float]) -> str:
    bests = " | ".join(f"best cost <= {limit:g} s" for limit in limits)
    header = (f"| planner (domain) | N | status | first plan s | first cost | {bests} | "
              f"length (best <= {max(limits):g} s) | plans | all VAL-valid |")
    rule = "|" + "---|" * (header.count("|") - 1)
    rows = [format_row(m) for m in sorted(measurements, key=lambda m: (m.size, _order(m.planner)))]
    return "\n".join([header, rule, *rows])


def _order(name: str) -> int:
    names = [n for n, _ in PLANNERS]
    return names.index(name) if name in names else len(names)
