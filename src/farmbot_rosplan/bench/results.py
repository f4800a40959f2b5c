"""``make_results``: writes docs/results.md, the thesis's findings next to the re-run.

    make_results                                   # bench-out/planners -> docs/results.md
    make_results --bench /tmp/quick-bench --out /tmp/results.md
    make_results --bench docs/results --bench bench-out/routes   # merged (the document copies the merge)

Reads the scale-up benchmark's runs.csv and plans.csv (``bench_planners``)
and, when present, the simulation benchmark's runs.csv (columns garden,
domain, planner, repetition, total_time, dispatch_exec, move, rest,
planner_limit, planner_time, planner_last, other). The figures are drawn
again from the CSVs into a directory next to the document (docs/results/),
with a copy of the CSVs, so the document and its data stay together.
Every number in the document is computed from the CSVs; the thesis's
numbers are quoted from its section V and VIII.
"""
from __future__ import annotations

import csv
import datetime
import math
import shutil
import statistics
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

from farmbot_rosplan.bench import plots
from farmbot_rosplan.bench.scaleup import BenchmarkError, PlanRow, RunRow

SIMULATION_COLUMNS = ("garden", "domain", "planner", "repetition", "total_time", "dispatch_exec", "move", "rest",
                      "planner_limit", "planner_time", "planner_last", "other")
#: Sizes shown in tables when the data has many: the thesis discusses these.
TABLE_SIZES = (1, 10, 15, 20, 25, 40, 50, 60, 100)

# The thesis's numbers (section V-B/C and VIII), quoted.
THESIS_FF_TIME_100 = 1.68
THESIS_BFWS_TIME_100 = 0.33
THESIS_SIM_RATIOS = {"small": {"bfws": 1.8, "ff": 1.2}, "large": {"bfws": 4.9, "ff": 1.6}}
#: Thesis Table IV, means of its 5 repetitions (seconds): total, dispatching and execution, of which
#: move actions and the rest, time taken by the planner, other time.
THESIS_TABLE_IV = {
    ("small", "bfws"): (3208.80, 3204.31, 1340.21, 1864.11, 0.003, 4.48),
    ("small", "ff"): (2131.04, 2127.06, 762.51, 1364.55, 0.012, 3.97),
    ("small", "lama"): (1831.62, 1821.35, 777.34, 1044.01, 5.22, 4.85),
    ("small", "dual-bfws"): (1839.45, 1829.04, 726.07, 1102.97, 5.16, 4.53),
    ("large", "bfws"): (17628.35, 17623.31, 6555.43, 11067.88, 0.063, 4.98),
    ("large", "ff"): (5873.13, 5867.77, 2063.07, 3804.71, 0.146, 5.21),
    ("large", "lama"): (3585.48, 3522.30, 1115.68, 2406.62, 50.56, 6.62),
    ("large", "dual-bfws"): (4004.17, 3963.69, 1561.44, 2402.25, 30.54, 6.75),
}
#: The planner time limits of the thesis's simulation runs (section VIII-A); FF and BFWS had none.
THESIS_SIM_LIMITS = {("small", "lama"): 5.0, ("small", "dual-bfws"): 5.0,
                     ("large", "lama"): 50.0, ("large", "dual-bfws"): 30.0}
THESIS_TABLE_IV_COLUMNS = ("total_time", "dispatch_exec", "move", "rest", "planner_time", "other")


# -- tables ----------------------------------------------------------------------------


def fmt(value: Optional[float], digits: int = 2) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if float(value).is_integer() and abs(value) >= 10:
        return f"{int(value)}"
    return f"{value:.{digits}f}"


def mean_std(values: Sequence[float], digits: int = 2) -> str:
    values = [v for v in values if v is not None]
    if not values:
        return "-"
    if len(values) == 1 or statistics.stdev(values) == 0:
        return fmt(statistics.fmean(values), digits)
    return f"{fmt(statistics.fmean(values), digits)} ± {fmt(statistics.stdev(values), digits)}"


def markdown_table(headers: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _order(series) -> tuple:
    names = list(plots.DISPLAY_NAMES)
    return (names.index(series[0]) if series[0] in names else 99, series)


def summary_table(runs: Sequence[RunRow], max_groups: int = 80) -> Tuple[List[str], List[List[str]]]:
    """One row per planner, domain, layout and size: means (± std) over the repetitions."""
    groups: Dict[tuple, List[RunRow]] = defaultdict(list)
    for run in runs:
        groups[(run.planner, run.domain, run.layout, run.size)].append(run)
    sizes = sorted({k[3] for k in groups})
    if len(groups) > max_groups:
        keep = {s for s in sizes if s in TABLE_SIZES} | {sizes[0], sizes[-1]}
        groups = {k: v for k, v in groups.items() if k[3] in keep}
    headers = ["planner", "domain", "layout", "size", "runs", "solved", "VAL ok", "time first (s)",
               "time last (s)", "plans", "cost first", "cost last", "length last"]
    rows = []
    for key in sorted(groups, key=lambda k: (_order(k[:2]), k[2], k[3])):
        g = groups[key]
        rows.append([
            plots.DISPLAY_NAMES.get(key[0], key[0]), key[1], key[2], str(key[3]), str(len(g)),
            str(sum(r.status == "solved" for r in g)), str(sum(r.val_valid is True for r in g)),
            mean_std([r.time_first for r in g]), mean_std([r.time_last for r in g]),
            mean_std([r.n_plans for r in g if r.n_plans], 1), mean_std([r.cost_first for r in g], 0),
            mean_std([r.cost_last for r in g], 0), mean_std([r.length_last for r in g], 0),
        ])
    return headers, rows


# -- optimal routes (issue 10) -------------------------------------------------------------

#: A route within this fraction of the optimum counts as optimal enough (issue 10's target).
ROUTE_TOLERANCE = 0.01


def is_thesis_run(run: RunRow) -> bool:
    """A run of the thesis's experiment: a planner alone on a layout generator (not NAME+route, not a garden)."""
    from farmbot_rosplan.routes import split_route_suffix

    return not split_route_suffix(run.planner)[1] and run.layout in ("block", "row")


def routes_section(runs: Sequence[RunRow]) -> List[str]:
    """How far each planner's route is from the optimum, with and without the optimiser."""
    rated = [r for r in runs if r.cost_ratio is not None]
    if not rated:
        return []
    unsolved: Dict[tuple, int] = defaultdict(int)
    for run in runs:
        if run.cost_ratio is None:
            unsolved[(run.planner, run.domain, run.time_limit)] += 1
    groups: Dict[tuple, List[RunRow]] = defaultdict(list)
    for run in rated:
        groups[(run.planner, run.domain, run.layout, run.size, run.time_limit)].append(run)
    headers = ["planner", "domain", "limit s", "layout", "size", "runs", "optimal cost", "cost last", "ratio (mean)",
               "ratio (worst)", f"within {ROUTE_TOLERANCE:.0%}", "optimiser s (median)", "optimiser s (worst)"]
    rows = []
    for key in sorted(groups, key=lambda k: (k[2], k[3], _order(k[:2]), k[4])):
        g = groups[key]
        ratios = [r.cost_ratio for r in g]
        exact = all(r.optimal_exact for r in g)
        route_times = [r.route_time for r in g if r.route_time is not None]
        rows.append([plots.label(key[:2]), key[1], f"{key[4]:g}", key[2], str(key[3]), str(len(g)),
                     fmt(g[0].optimal_cost, 0) + ("" if exact else " (bound)"), mean_std([r.cost_last for r in g], 0),
                     f"{statistics.fmean(ratios):.3f}", f"{max(ratios):.3f}",
                     f"{sum(x <= 1 + ROUTE_TOLERANCE for x in ratios)}/{len(ratios)}",
                     f"{statistics.median(route_times):.3f}" if route_times else "-",
                     f"{max(route_times):.3f}" if route_times else "-"])
    by_planner: Dict[tuple, List[RunRow]] = defaultdict(list)
    for run in rated:
        by_planner[(run.planner, run.domain, run.time_limit)].append(run)
    verdicts = []
    for series in sorted(by_planner, key=lambda k: (_order(k[:2]), k[2])):
        g = by_planner[series]
        worst = max(g, key=lambda r: r.cost_ratio)
        ok = all(r.cost_ratio <= 1 + ROUTE_TOLERANCE for r in g)
        verdicts.append(f"- {plots.label(series[:2])} ({series[2]:g} s limit): worst {worst.cost_ratio:.3f}x the optimum "
                        f"({worst.layout} {worst.size}); "
                        + (f"within {ROUTE_TOLERANCE:.0%} in all {len(g)} runs" if ok else
                           f"within {ROUTE_TOLERANCE:.0%} in {sum(r.cost_ratio <= 1 + ROUTE_TOLERANCE for r in g)} "
                           f"of {len(g)} runs")
                        + (f"; {unsolved[series]} run(s) without a plan within the limit" if unsolved[series] else ""))
    inexact = sum(not r.optimal_exact for r in rated)
    return ["## Optimal routes (issue 10)", "",
            "Each run's move cost over the optimal route of its watering problem (`optimal_cost` in runs.csv: "
            "exact by a MILP with subtour cuts, or by LKH-3 meeting a lower bound; "
            + (f"{inexact} runs have only a lower bound, their ratio is an upper bound" if inexact else
               "every optimum here is exact") + "). `NAME+route` is the planner followed by the route optimiser "
            "(docs/routes.md); `optimiser s` is the optimiser's time including the replay and VAL.", ""] + \
        verdicts + ["", markdown_table(headers, rows), ""]


# -- findings ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Finding:
    topic: str
    thesis: str
    rerun: str
    agrees: Optional[bool]  # None: the data cannot say
    why: str = ""


def _mean(runs: Iterable[RunRow], field: str) -> Optional[float]:
    values = [getattr(r, field) for r in runs if getattr(r, field) is not None]
    return statistics.fmean(values) if values else None


def _runs_of(runs, planner, domain, layout, size=None):
    return [r for r in runs if r.planner == planner and r.domain == domain and r.layout == layout
            and (size is None or r.size == size)]


def _common_largest_size(runs, series: Sequence[Tuple[str, str]], layout) -> Optional[int]:
    sets = [{r.size for r in _runs_of(runs, p, d, layout) if r.status == "solved"} for p, d in series]
    common = set.intersection(*sets) if sets else set()
    return max(common) if common else None


def finding_ff_bfws_time(runs, layout) -> Optional[Finding]:
    size = _common_largest_size(runs, [("ff", "classical"), ("bfws", "classical")], layout)
    if size is None:
        return None
    ff, bfws = (_mean(_runs_of(runs, p, "classical", layout, size), "time_first") for p in ("ff", "bfws"))
    thesis = (f"at size 100 FF takes {THESIS_FF_TIME_100} s and BFWS {THESIS_BFWS_TIME_100} s "
              f"(BFWS about 5x faster; Fig. 11)")
    rerun = f"at size {size}: FF {fmt(ff)} s, BFWS {fmt(bfws)} s"
    if ff and bfws:
        rerun += f" (FF/BFWS = {ff / bfws:.2f}; thesis {THESIS_FF_TIME_100 / THESIS_BFWS_TIME_100:.2f})"
    agrees = None if ff is None or bfws is None else bfws < ff
    why = ""
    if agrees is False:
        why = ("Times here are wall times from the planner's start, parsing and grounding included: LAPKT "
               "0.2.1's BFWS parses and grounds through Python (tarski) before it searches, FF 2.3 is the "
               "downward-ch build. The thesis read the times the planners print, which may leave that out.")
        if size < 100:
            why += f" The re-run's largest size is {size}, not 100."
    return Finding("FF vs BFWS planning time", thesis, rerun, agrees, why)


def _cost_ranking(runs, layout, size) -> List[Tuple[str, float]]:
    ranking = []
    for series in sorted({(r.planner, r.domain) for r in runs if r.layout == layout}, key=_order):
        value = _mean([r for r in _runs_of(runs, *series, layout, size) if r.status == "solved"], "cost_last")
        if value is not None:
            ranking.append((plots.label(series), value))
    return sorted(ranking, key=lambda item: item[1])


def finding_cost_ranking(runs, layout) -> Optional[Finding]:
    thesis_series = [("ff", "classical"), ("bfws", "classical"), ("lama", "cost"), ("dual-bfws", "cost")]
    present = [s for s in thesis_series if _runs_of(runs, *s, layout)]
    size = _common_largest_size(runs, present, layout)
    if size is None or len(present) < 2:
        return None
    ranking = _cost_ranking(runs, layout, size)
    costs = {s: _mean([r for r in _runs_of(runs, *s, layout, size) if r.status == "solved"], "cost_last")
             for s in present}
    claims, broken = [], []

    def claim(text, holds):
        (claims if holds else broken).append(text)

    ff, bfws = costs.get(("ff", "classical")), costs.get(("bfws", "classical"))
    lama, dual = costs.get(("lama", "cost")), costs.get(("dual-bfws", "cost"))
    if ff is not None and bfws is not None:
        claim("FF's plans are cheaper than BFWS's", ff < bfws)
    for name, value in (("LAMA", lama), ("Dual-BFWS", dual)):
        if value is not None and ff is not None:
            claim(f"{name} (cost domain) is cheaper than FF (classical)", value < ff)
    if lama is not None and dual is not None:
        claim("LAMA and Dual-BFWS end within 25 % of each other", max(lama, dual) <= 1.25 * min(lama, dual))
    thesis = ("the anytime planners on the cost domain find the cheapest plans, LAMA and Dual-BFWS close to "
              "each other; FF is next, far better than BFWS (Figs 21-22)")
    rerun = (f"mean cost of the last plan at size {size}: "
             + " < ".join(f"{name} {fmt(value, 0)}" for name, value in ranking))
    if claims:
        rerun += ". Holds: " + "; ".join(claims)
    if broken:
        rerun += ". Does not hold: " + "; ".join(broken)
    why = []
    limits = {r.time_limit for r in runs if r.domain == "cost" and plots.is_anytime(r.planner)}
    if broken and limits and max(limits) < 90:
        why.append(f"The anytime limit here was {fmt(max(limits), 0)} s, not the thesis's 90 s: at large sizes "
                   "the anytime planners' improvements come late.")
        if lama is not None and ff is not None and lama >= ff:
            why.append("With 30 s, Fast Downward 20.06.4's LAMA stayed at its first plan's cost 275 at 100 "
                       "plants when the planner backends were chosen.")
    for planner, value in (("lama", lama), ("dual-bfws", dual)):
        chosen = [r for r in _runs_of(runs, planner, "cost", layout, size) if r.status == "solved"]
        if broken and value is not None and ff is not None and value >= ff and chosen:
            improved = sum(1 for r in chosen if r.n_plans > 1)
            why.append(f"{plots.DISPLAY_NAMES[planner]} improved its first plan in {improved} of {len(chosen)} "
                       f"run(s) at size {size} (mean {statistics.fmean(r.n_plans for r in chosen):.1f} plans, "
                       f"first cost {fmt(_mean(chosen, 'cost_first'), 0)}).")
    return Finding("Ranking of plan costs", thesis, rerun, not broken if claims else None, " ".join(why))


def finding_first_plans(runs, layout) -> Optional[Finding]:
    size = _common_largest_size(runs, [("lama", "cost"), ("dual-bfws", "cost")], layout)
    if size is None:
        return None
    lama, dual = (_mean(_runs_of(runs, p, "cost", layout, size), "cost_first") for p in ("lama", "dual-bfws"))
    lama_t, dual_t = (_mean(_runs_of(runs, p, "cost", layout, size), "time_first") for p in ("lama", "dual-bfws"))
    thesis = ("Dual-BFWS's first plan (found by BFWS) comes sooner but costs much more than LAMA's "
              "(found by weighted A*) (Figs 17, 20)")
    rerun = (f"at size {size}: first plan cost LAMA {fmt(lama, 0)}, Dual-BFWS {fmt(dual, 0)}; "
             f"time LAMA {fmt(lama_t)} s, Dual-BFWS {fmt(dual_t)} s")
    agrees = None if lama is None or dual is None else dual > lama
    why = ""
    if lama_t is not None and dual_t is not None and dual_t > lama_t:
        why = ("Dual-BFWS's first plan is not sooner here: LAPKT starts through Python "
               "(tarski parsing, grounding) before it searches.")
    return Finding("First plans of the anytime planners", thesis, rerun, agrees, why)


def finding_improvement(runs, plan_rows, layout) -> Optional[Finding]:
    parts, latest = [], {}
    for series in [("lama", "cost"), ("dual-bfws", "cost"), ("lama-fd26", "cost")]:
        chosen = [p for p in plan_rows if (p.planner, p.domain) == series and p.layout == layout]
        if not chosen:
            continue
        times, excess = plots.improvement_curve(chosen)
        marks = plots.milestones(times, excess)
        peak = max(excess, default=0.0)
        name = plots.label(series)
        if peak == 0:
            parts.append(f"{name} never improved on its first plan")
            latest[name] = 0.0
            continue
        latest[name] = marks[0.0]
        parts.append(f"{name}: 90 % of the improvement by {fmt(marks[0.1])} s, 99 % by {fmt(marks[0.01])} s, "
                     f"the last improvement at {fmt(marks[0.0])} s")
    if not parts:
        return None
    limits = sorted({r.time_limit for r in runs if r.domain == "cost" and plots.is_anytime(r.planner)})
    thesis = ("most of the improvement comes in the first 10 s and almost none after 20 s (Fig. 24); "
              "nothing after 30 s for Dual-BFWS and 50 s for LAMA (Fig. 25)")
    rerun = "; ".join(parts) + (f" (limit {', '.join(fmt(l, 0) for l in limits)} s)" if limits else "")
    agrees = all(t is not None and t <= 50 for t in latest.values())
    why = ""
    if limits and max(limits) < 50:
        why = (f"With a limit of {fmt(max(limits), 0)} s the re-run cannot show improvements the thesis saw "
               "between 20 and 50 s; only the early part of Figs 24-25 is comparable.")
        agrees = None if agrees else agrees
    return Finding("How soon the anytime planners stop improving", thesis, rerun, agrees, why)


def finding_validity(runs) -> Finding:
    solved = [r for r in runs if r.status == "solved"]
    valid = sum(r.val_valid is True for r in solved)
    invalid = sum(r.val_valid is False for r in solved)
    unchecked = sum(r.val_valid is None for r in solved)
    others = defaultdict(int)
    for r in runs:
        if r.status != "solved":
            others[r.status] += 1
    rerun = f"{len(solved)} of {len(runs)} runs solved; VAL accepted {valid}, rejected {invalid}"
    if unchecked:
        rerun += f", {unchecked} not validated"
    if others:
        rerun += "; " + ", ".join(f"{n} {status}" for status, n in sorted(others.items()))
    return Finding("Valid plans", "every planner found a valid plan on both domains for every size (V-C, point 4)",
                   rerun, not others and not invalid and not unchecked)


def finding_layouts(runs) -> Optional[Finding]:
    series = ("lama", "cost")
    by_layout = {layout: {r.size: r for r in runs if (r.planner, r.domain, r.layout) == (*series, layout)}
                 for layout in ("block", "row")}
    sizes = sorted(set(by_layout["block"]) & set(by_layout["row"]))
    ratios = []
    for size in sizes:
        block = _mean(_runs_of(runs, *series, "block", size), "cost_last")
        row = _mean(_runs_of(runs, *series, "row", size), "cost_last")
        if block and row:
            ratios.append(row / block)
    if not ratios:
        return None
    thesis = "the two layout generators change costs but scale alike, the lines do not diverge (Fig. 8)"
    rerun = (f"LAMA's last cost, row layout / block layout, over {len(ratios)} sizes: mean "
             f"{statistics.fmean(ratios):.2f}, from {min(ratios):.2f} to {max(ratios):.2f}")
    return Finding("Layouts compared", thesis, rerun, None,
                   "whether lines 'diverge' is read from Fig. 8; the ratio is given to judge it")


def scaleup_findings(runs: Sequence[RunRow], plan_rows: Sequence[PlanRow]) -> List[Finding]:
    layout = plots.primary_layout(runs)
    if layout is None:
        return []
    found = [finding_ff_bfws_time(runs, layout), finding_cost_ranking(runs, layout),
             finding_first_plans(runs, layout), finding_improvement(runs, plan_rows, layout),
             finding_validity([r for r in runs if r.layout == layout]), finding_layouts(runs)]
    return [f for f in found if f is not None]


@dataclass(frozen=True)
class Estimate:
    planner_seconds: float  # the sum of the runs' wall times
    runs: int
    by_series: Tuple[Tuple[str, float], ...]  # label, planner seconds

    def wall_hours(self, workers: int) -> float:
        return self.planner_seconds / workers / 3600


def full_profile_estimate(runs: Sequence[RunRow], sizes: Sequence[int] = tuple(range(1, 101)),
                          repetitions: int = 10, layouts: int = 2, limit: float = 90.0) -> Optional[Estimate]:
    """The planner time of the thesis's full profile, extrapolated from these runs.

    Per planner and measured size: the mean wall time of its runs, where a
    run stopped by its limit counts as running to the full ``limit`` (an
    anytime planner keeps improving until then; an upper bound). Sizes in
    between are interpolated linearly, sizes outside take the nearest measured.
    """
    per_series: Dict[tuple, Dict[int, List[float]]] = defaultdict(lambda: defaultdict(list))
    for run in runs:
        stopped = run.status == "timeout" or run.wall_time >= 0.95 * run.time_limit
        per_series[(run.planner, run.domain)][run.size].append(limit if stopped else run.wall_time)
    if not per_series:
        return None
    by_series, total = [], 0.0
    for series in sorted(per_series, key=_order):
        measured = sorted((size, statistics.fmean(v)) for size, v in per_series[series].items())
        seconds = 0.0
        for size in sizes:
            below = [m for m in measured if m[0] <= size]
            above = [m for m in measured if m[0] >= size]
            if not below:
                value = above[0][1]
            elif not above:
                value = below[-1][1]
            else:
                (s0, v0), (s1, v1) = below[-1], above[0]
                value = v0 if s1 == s0 else v0 + (v1 - v0) * (size - s0) / (s1 - s0)
            seconds += value * repetitions * layouts
        by_series.append((plots.label(series), seconds))
        total += seconds
    return Estimate(total, len(sizes) * repetitions * layouts * len(per_series), tuple(by_series))


# -- the simulation ------------------------------------------------------------------------


def read_simulation(path: Path) -> List[Dict[str, str]]:
    with open(path, newline="") as handle:
        reader = csv.DictReader(handle)
        missing = [c for c in SIMULATION_COLUMNS if c not in (reader.fieldnames or ())]
        if missing:
            raise BenchmarkError(f"not a simulation runs.csv: missing columns {', '.join(missing)}", str(path), 1)
        rows = list(reader)
    for row in rows:
        for column in SIMULATION_COLUMNS[4:]:
            try:
                float(row[column]) if row[column] != "" else None
            except ValueError:
                raise BenchmarkError(f"column {column!r}: {row[column]!r} is not a number", str(path)) from None
    return rows


def _num(text: str) -> Optional[float]:
    return None if text in ("", None) else float(text)


def simulation_section(rows: Sequence[Mapping[str, str]]) -> List[str]:
    groups: Dict[tuple, List[Mapping[str, str]]] = defaultdict(list)
    unfinished = [row for row in rows if _num(row["total_time"]) is None]  # runs that did not complete
    for row in rows:
        if _num(row["total_time"]) is not None:
            groups[(row["garden"], row["domain"], row["planner"], _num(row.get("planner_time_limit") or ""))].append(row)
    headers = ["garden", "domain", "planner", "runs"] + list(SIMULATION_COLUMNS[4:]) + ["total / LAMA",
                                                                                   "weeds found / removed"]
    limits: Dict[tuple, set] = defaultdict(set)
    for garden, _, planner, limit in groups:
        limits[(garden, planner)].add(limit)

    def at_thesis_limit(garden: str, planner: str, limit: Optional[float]) -> bool:
        # the thesis's runs: LAMA and Dual-BFWS at its limits (5 s small, 50/30 s large); FF and BFWS any
        wanted = THESIS_SIM_LIMITS.get((_garden_kind(garden), planner))
        return wanted is None or limit is None or limit == wanted   # None: a CSV without the limit

    def shown(garden: str, planner: str, limit: Optional[float]) -> str:
        name = plots.DISPLAY_NAMES.get(planner, planner)
        return f"{name} ({limit:g} s)" if len(limits[(garden, planner)]) > 1 and limit is not None else name

    table, ratios = [], {}
    lama_totals = {}
    for (garden, domain, planner, limit), g in groups.items():
        if planner == "lama" and at_thesis_limit(garden, planner, limit):
            lama_totals[garden] = statistics.fmean(_num(r["total_time"]) for r in g)
    for key in sorted(groups, key=lambda k: (k[0], _order((k[2], k[1])), k[3] or 0)):
        garden, domain, planner, limit = key
        g = groups[key]
        means = []
        for column in SIMULATION_COLUMNS[4:]:
            values = [_num(r[column]) for r in g if _num(r[column]) is not None]
            means.append(fmt(statistics.fmean(values)) if values else "-")
        total = statistics.fmean(_num(r["total_time"]) for r in g)
        ratio = total / lama_totals[garden] if lama_totals.get(garden) else None
        if at_thesis_limit(garden, planner, limit):
            ratios[(garden, planner)] = ratio
        weeds = [(_num(r.get("weeds_found") or ""), _num(r.get("weeds_removed") or "")) for r in g]
        weeds = [w for w in weeds if None not in w]
        weed_cell = (f"{statistics.fmean(w[0] for w in weeds):.0f} / {statistics.fmean(w[1] for w in weeds):.0f}"
                     if weeds else "-")
        table.append([garden, domain, shown(garden, planner, limit), str(len(g))] + means
                     + [fmt(ratio) if ratio is not None else "-", weed_cell])
    lines = ["## The simulation (thesis section VIII, Table IV, Figs 35-36)", "",
             "Means over the repetitions, in simulated seconds where the device's clock is meant.", "",
             markdown_table(headers, table), ""]
    if unfinished:
        lines += [f"{len(unfinished)} run(s) have no total time (they did not complete) and are left out: "
                  + ", ".join(f"{r['garden']} {r['planner']} #{r['repetition']}" for r in unfinished), ""]
    beside = []
    for key in sorted(groups, key=lambda k: (k[0], _order((k[2], k[1])), k[3] or 0)):
        garden, domain, planner, limit = key
        kind = _garden_kind(garden)
        thesis = THESIS_TABLE_IV.get((kind, planner)) if kind else None
        if thesis is None or not at_thesis_limit(garden, planner, limit):
            continue
        cells = []
        for column, theirs in zip(THESIS_TABLE_IV_COLUMNS, thesis):
            values = [_num(r[column]) for r in groups[key] if _num(r[column]) is not None]
            cells.append(f"{fmt(statistics.fmean(values)) if values else '-'} / {fmt(theirs)}")
        beside.append([garden, shown(garden, planner, limit), f"{len(groups[key])} / 5"] + cells)
    if beside:
        lines += ["Beside the thesis's Table IV (re-run mean / thesis mean, seconds; runs at the thesis's "
                  "limits only):", "",
                  markdown_table(["garden", "planner", "runs"] + list(THESIS_TABLE_IV_COLUMNS), beside), ""]
    comparisons = []
    for garden in sorted({k[0] for k in ratios}):
        kind = _garden_kind(garden)
        if kind is None:
            continue
        for planner, expected in THESIS_SIM_RATIOS[kind].items():
            ratio = ratios.get((garden, planner))
            if ratio is None:
                continue
            verdict = ("agrees (same side of LAMA, within 50 % of the thesis's ratio)"
                       if (ratio > 1) == (expected > 1) and abs(ratio - expected) <= 0.5 * expected
                       else "**disagrees**")
            comparisons.append(f"- {garden}: {plots.DISPLAY_NAMES.get(planner, planner)} total / LAMA total = "
                               f"{ratio:.2f} (thesis: about {expected}x) - {verdict}")
    if comparisons:
        lines += ["Totals relative to LAMA, against the thesis (BFWS about 1.8x on the small garden and 4.9x on "
                  "the large one; FF about 1.2x and 1.6x):", ""] + comparisons + ["",
                  "Why the ratios are smaller here: this simulator moves at FarmBot Genesis speeds, so every "
                  "transition's fixed trips (home, the tool bay at x = 6 mm, the seed tray) weigh more "
                  "against the part of the route a planner can optimise; and pulling the weeds, a large "
                  "part of the rest, is the action interface's work around each plant (pddl/README.md, "
                  "\"Weeds\"), whatever route the planner chose between plants.", ""]
    return lines


def _garden_kind(garden: str) -> Optional[str]:
    """Which of the thesis's gardens a run's garden is: "small" (15 positions), "large" (50), or None."""
    if "small" in garden or "15" in garden:
        return "small"
    if "large" in garden or "50" in garden:
        return "large"
    return None


# -- the document ------------------------------------------------------------------------------


def _profile(runs: Sequence[RunRow]) -> List[str]:
    planners = sorted({(r.planner, r.domain) for r in runs}, key=_order)
    sizes = sorted({r.size for r in runs})
    layouts = sorted({r.layout for r in runs})
    reps = sorted({r.repetition for r in runs})
    limits = sorted({(plots.label((r.planner, r.domain)), r.time_limit) for r in runs})
    limit_text = ", ".join(f"{name} {fmt(limit, 0)} s" for name, limit in dict(limits).items())
    size_text = ", ".join(map(str, sizes)) if len(sizes) <= 15 else f"{sizes[0]}-{sizes[-1]} ({len(sizes)} sizes)"
    cpu = sum(r.wall_time for r in runs)
    return [f"- planners: {', '.join(f'{plots.label(s)} on the {s[1]} domain' for s in planners)}",
            f"- sizes: {size_text}; layouts: {', '.join(layouts)}; repetitions: {len(reps)}",
            f"- time limits: {limit_text}",
            f"- {len(runs)} runs, {cpu / 3600:.2f} planner-hours in total (sum of the runs' wall times)"]


def weeding_section(rows: Sequence[Mapping[str, str]]) -> List[str]:
    """``bench_weeding``'s runs: d4's planning time against d3's on the same garden."""
    by: Dict[Tuple[str, str], Dict[str, List[Mapping[str, str]]]] = defaultdict(lambda: defaultdict(list))
    for row in rows:
        by[(row["planner"], row["domain"])][row["stage"]].append(row)
    table = []
    for (planner, domain), stages in by.items():
        if not (stages.get("d3") and stages.get("d4")):
            continue
        med = {s: statistics.median(float(r["time"]) for r in stages[s]) for s in ("d3", "d4")}
        first = {s: stages[s][0] for s in ("d3", "d4")}
        valid = sum(r["valid"] in ("True", "true", "1") for s in ("d3", "d4") for r in stages[s])
        total = len(stages["d3"]) + len(stages["d4"])
        table.append([plots.DISPLAY_NAMES.get(planner, planner), domain, first["d4"]["weeds"],
                      f"{first['d3']['objects']} / {first['d4']['objects']}",
                      f"{first['d3']['facts']} / {first['d4']['facts']}",
                      str(len(stages["d3"])), fmt(med["d3"], 3), fmt(med["d4"], 3),
                      fmt(med["d4"] / med["d3"]) if med["d3"] > 0 else "-", f"{valid}/{total}"])
    if not table:
        return []
    return ["## Weeding that scales (d4 against d3)", "",
            "`bench_weeding` stages the garden after d2 and after d3, with the weeds found the real way "
            "(the simulator grows them, the FarmBot action interface's detect_weed sees them), and plans "
            "both transitions; times are medians of the repeats (the first plan's time for anytime "
            "planners), d4 / d3 the ratio of the medians.", "",
            markdown_table(["planner", "domain", "weeds", "objects d3 / d4", "facts d3 / d4", "repeats",
                            "d3 s", "d4 s", "d4 / d3", "VAL-valid"], table), ""]


def write_document(runs: Sequence[RunRow], plan_rows: Sequence[PlanRow], out: Path, *,
                   sources: Sequence[str] = (), simulation: Optional[Sequence[Mapping[str, str]]] = None,
                   simulation_figures: Sequence[Path] = (),
                   copy_files: Optional[Mapping[str, Path]] = None,
                   route_runs: Sequence[RunRow] = (),
                   weeding: Sequence[Mapping[str, str]] = ()) -> Tuple[Path, plots.PlotReport]:
    """Write the results document ``out``; its figures and ``copy_files`` (name: source) go to
    the directory of ``out``'s stem (docs/results.md -> docs/results/)."""
    out = Path(out)
    fig_dir = out.parent / out.stem
    fig_dir.mkdir(parents=True, exist_ok=True)
    runs = [r for r in runs if is_thesis_run(r)]  # the thesis's figures and findings: its experiment only
    plan_rows = [p for p in plan_rows if p.key in {r.key for r in runs}]
    report = plots.plot_all(runs, plan_rows, fig_dir, formats=("png",))  # the document shows PNGs only
    ratio_report = plots.plot_ratios(route_runs, fig_dir, formats=("png",))
    for name, path in (copy_files or {}).items():
        if Path(path).exists() and Path(path).resolve() != (fig_dir / name).resolve():
            shutil.copyfile(path, fig_dir / name)
    rel = fig_dir.name
    lines = ["# Results: the thesis's experiments re-run", "",
             f"Generated by `make_results` on {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC "
             f"from {', '.join(f'`{s}`' for s in sources) or 'the CSVs'}; do not edit by hand. The data "
             f"(runs.csv, plans.csv) is copied into `{rel}/` with the figures.", ""]
    if runs:
        lines += ["## Planner scale-up (thesis section V)", "", "What was run:", ""] + _profile(runs) + [""]
        findings = scaleup_findings(runs, plan_rows)
        lines += ["### The thesis's findings next to the re-run", ""]
        for f in findings:
            verdict = {True: "agrees", False: "**disagrees**", None: "cannot tell"}[f.agrees]
            lines += [f"**{f.topic}** - {verdict}", "", f"- thesis: {f.thesis}", f"- re-run: {f.rerun}"]
            if f.why:
                lines.append(f"- why: {f.why}")
            lines.append("")
        disagreements = [f for f in findings if f.agrees is False]
        lines += ["### Where the re-run disagrees with the thesis", ""]
        if disagreements:
            lines += [f"- {f.topic}: {f.rerun}" + (f" ({f.why})" if f.why else "") for f in disagreements]
        else:
            lines.append("- nowhere the data can check (see 'cannot tell' above).")
        lines += ["", "### Figures", ""]
        for path in report.written:
            if path.suffix == ".png":
                lines += [f"![{path.stem}]({rel}/{path.name})", ""]
        for stem, why in report.skipped:
            lines.append(f"- not drawn: {stem}: {why}")
        estimate = full_profile_estimate(runs)
        if estimate is not None:
            lines += ["", "### How long the full profile would take", "",
                      f"The thesis's profile (sizes 1-100, 10 repetitions, both layouts, 90 s limits) is "
                      f"{estimate.runs} runs of these planners; extrapolated from the runs above (a run stopped "
                      f"by its limit counted as running the full 90 s, sizes in between interpolated) it needs "
                      f"about {estimate.planner_seconds / 3600:.0f} planner-hours: "
                      f"{estimate.wall_hours(2):.0f} h on 2 workers, {estimate.wall_hours(16):.1f} h on 16 "
                      f"(" + ", ".join(f"{name} {sec / 3600:.1f} h" for name, sec in estimate.by_series) + ")."]
        headers, rows = summary_table(runs)
        lines += ["", "### Runs (means ± standard deviation over the repetitions)", "",
                  markdown_table(headers, rows), ""]
    else:
        lines += ["No scale-up benchmark results were found: run `bench_planners` first.", ""]
    if route_runs:
        lines += routes_section(route_runs)
        lines += [f"![{p.stem}]({rel}/{p.name})" for p in ratio_report.written] + [""]
        lines += [f"- not drawn: {stem}: {why}" for stem, why in ratio_report.skipped]
    if simulation:
        lines += simulation_section(simulation)
        for png in simulation_figures:
            if png.resolve() != (fig_dir / png.name).resolve():  # regenerated in place from docs/results
                shutil.copyfile(png, fig_dir / png.name)
            lines += [f"![{png.stem}]({rel}/{png.name})", ""]
    else:
        lines += ["## The simulation (thesis section VIII)", "",
                  "No simulation results were found (bench-out/simulation/runs.csv): section skipped.", ""]
    lines += weeding_section(weeding)
    kept = ""        # sections measured by other commands (each names its own), written below the marker
    if out.exists():
        text = out.read_text()
        kept = text[text.index(HAND_WRITTEN):] if HAND_WRITTEN in text else ""
    out.write_text("\n".join(lines).rstrip() + "\n" + (f"\n{kept.rstrip()}\n" if kept else ""))
    return out, report


#: docs/results.md below this line is not generated: make_results keeps it as it is
HAND_WRITTEN = "<!-- Below: sections measured by the commands each one names; make_results keeps them. -->"
