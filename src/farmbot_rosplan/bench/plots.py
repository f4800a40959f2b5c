"""The thesis's section V figures, from the benchmark's runs.csv and plans.csv.

One figure per thesis figure that the data supports (a figure needs its
planners in the data), each as PNG and SVG: ``fig11_classical_time.png`` and
so on (``FIGURES`` lists them). Lines are means over the repetitions, with a
band of one standard deviation where there is more than one repetition.
Figures 11-25 use one layout (block, the thesis's choice, when present);
Fig. 8 compares the layouts.

Figures 24 and 25 plot the *improvement still to come* over time: at each
time t, for each run, the cost of the best plan found by t (the first plan's
cost until then) minus the cost of that run's last plan, summed over all
sizes and averaged over repetitions. It starts at the total improvement
(Fig. 15 summed) and falls to zero at the last improvement of any run: the
time after which a longer limit buys nothing.

Plots use matplotlib's object API (``Figure``, rendered by Agg for PNG),
never pyplot's global state.
"""
from __future__ import annotations

import math
import statistics
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, Iterable, List, Optional, Sequence, Tuple

from matplotlib.figure import Figure

from farmbot_rosplan.bench.scaleup import PlanRow, RunRow, is_anytime, PLANNER_DOMAINS

DISPLAY_NAMES = {
    "ff": "FF", "bfws": "BFWS", "lama": "LAMA", "dual-bfws": "Dual-BFWS",
    "lama-first": "LAMA-first", "lama-fd26": "LAMA (FD 26.6)",
}
FORMATS = ("png", "svg")

Series = Tuple[str, str]  # planner, domain


@dataclass(frozen=True)
class Point:
    size: int
    mean: float
    std: float  # 0 with one value
    n: int


@dataclass(frozen=True)
class LineFigure:
    stem: str
    group: str  # "classical", "anytime" or "all"
    value: Callable[[RunRow], Optional[float]]
    ylabel: str
    title: str
    log_y: bool = False


def _diff(a: Optional[float], b: Optional[float]) -> Optional[float]:
    return None if a is None or b is None else a - b


LINE_FIGURES: Tuple[LineFigure, ...] = (
    LineFigure("fig11_classical_time", "classical", lambda r: r.time_first, "time to the plan (s)",
               "Fig. 11: planning time, classical domain"),
    LineFigure("fig12_classical_length", "classical", lambda r: r.length_first, "plan length (actions)",
               "Fig. 12: plan length, classical domain"),
    LineFigure("fig13_classical_cost", "classical", lambda r: r.cost_first, "plan cost (move distance)",
               "Fig. 13: plan cost, classical domain"),
    LineFigure("fig14_anytime_plans", "anytime", lambda r: r.n_plans, "plans found",
               "Fig. 14: number of plans found, anytime planners"),
    LineFigure("fig15_anytime_cost_improvement", "anytime", lambda r: _diff(r.cost_first, r.cost_last),
               "first cost - last cost", "Fig. 15: cost improvement, anytime planners"),
    LineFigure("fig16_anytime_time_difference", "anytime", lambda r: _diff(r.time_last, r.time_first),
               "last time - first time (s)", "Fig. 16: time between first and last plan"),
    LineFigure("fig17_anytime_first_cost", "anytime", lambda r: r.cost_first, "cost of the first plan",
               "Fig. 17: cost of the first plan, anytime planners"),
    LineFigure("fig18_anytime_last_cost", "anytime", lambda r: r.cost_last, "cost of the last plan",
               "Fig. 18: cost of the last plan, anytime planners"),
    LineFigure("fig19_anytime_last_time", "anytime", lambda r: r.time_last, "time to the last plan (s)",
               "Fig. 19: time to the last plan, anytime planners"),
    LineFigure("fig20_anytime_first_time", "anytime", lambda r: r.time_first, "time to the first plan (s)",
               "Fig. 20: time to the first plan, anytime planners"),
    LineFigure("fig21_all_cost", "all", lambda r: r.cost_last, "plan cost (last plan)",
               "Fig. 21: plan cost, all planners"),
    LineFigure("fig22_all_log_cost", "all", lambda r: r.cost_last, "plan cost (last plan, log scale)",
               "Fig. 22: plan cost, all planners, log scale", log_y=True),
    LineFigure("fig23_all_time", "all", lambda r: r.time_last, "time to the last plan (s)",
               "Fig. 23: planning time, all planners"),
)
LAYOUT_FIGURE = "fig08_layouts_lama_cost"
#: Issue 10: each planner's move cost over the optimal route's, one figure per layout.
RATIO_FIGURE = "fig26_cost_ratio"
IMPROVEMENT_FIGURES = ("fig24_improvement_over_time", "fig25_improvement_over_log_time")
#: Every figure stem, in the thesis's order.
FIGURES: Tuple[str, ...] = (LAYOUT_FIGURE,) + tuple(f.stem for f in LINE_FIGURES) + IMPROVEMENT_FIGURES


@dataclass(frozen=True)
class PlotReport:
    written: Tuple[Path, ...]
    skipped: Tuple[Tuple[str, str], ...]  # (figure stem, why)


# -- selecting and aggregating ----------------------------------------------------------


def _base(planner: str) -> Tuple[str, bool]:
    from farmbot_rosplan.routes import split_route_suffix

    return split_route_suffix(planner)


def label(series: Series, all_series: Iterable[Series] = ()) -> str:
    planner, domain = series
    base, route = _base(planner)
    name = DISPLAY_NAMES.get(base, base) + (" + route" if route else "")
    if PLANNER_DOMAINS.get(base) != domain or sum(1 for s in all_series if s[0] == planner) > 1:
        name += f" ({domain})"
    return name


def primary_layout(runs: Sequence[RunRow]) -> Optional[str]:
    """The layout of Figs 11-25: block (the thesis's choice) when present."""
    layouts = sorted({r.layout for r in runs})
    if not layouts:
        return None
    return "block" if "block" in layouts else layouts[0]


def in_group(series: Series, group: str) -> bool:
    planner, domain = series
    if group == "classical":
        return domain == "classical"
    if group == "anytime":
        return domain == "cost" and is_anytime(planner)
    return True


def series_of(runs: Sequence[RunRow], group: str, layout: Optional[str]) -> List[Series]:
    def order(s: Series):
        base, route = _base(s[0])
        return (list(DISPLAY_NAMES).index(base) if base in DISPLAY_NAMES else 99, route, s)

    found = sorted({(r.planner, r.domain) for r in runs if layout is None or r.layout == layout}, key=order)
    return [s for s in found if in_group(s, group)]


def aggregate(runs: Iterable[RunRow], value: Callable[[RunRow], Optional[float]]) -> List[Point]:
    """Mean and sample standard deviation of ``value`` by size, over the runs that have it."""
    by_size: Dict[int, List[float]] = defaultdict(list)
    for run in runs:
        v = value(run)
        if v is not None and math.isfinite(v):
            by_size[run.size].append(float(v))
    points = []
    for size in sorted(by_size):
        values = by_size[size]
        std = statistics.stdev(values) if len(values) > 1 else 0.0
        points.append(Point(size, statistics.fmean(values), std, len(values)))
    return points


def select(runs: Iterable[RunRow], series: Series, layout: Optional[str]) -> List[RunRow]:
    return [r for r in runs if (r.planner, r.domain) == series and (layout is None or r.layout == layout)]


def improvement_curve(plans: Iterable[PlanRow]) -> Tuple[Tuple[float, ...], Tuple[float, ...]]:
    """Times and the improvement still to come at each (a step function, holding from each time on).

    For each run: the best cost found by t (the first plan's cost before any
    plan) minus the run's final best cost; summed over runs, divided by the
    number of repetitions. Plans without a cost or rejected by VAL do not count.
    """
    by_run: Dict[tuple, List[PlanRow]] = defaultdict(list)
    for plan in plans:
        if plan.cost is not None and plan.valid is not False:
            by_run[plan.key].append(plan)
    repetitions = len({key[4] for key in by_run}) or 1
    start = 0.0
    events: Dict[float, float] = defaultdict(float)
    for run_plans in by_run.values():
        run_plans.sort(key=lambda p: (p.time, p.index))
        best = run_plans[0].cost
        start += best - min(p.cost for p in run_plans)
        for plan in run_plans[1:]:
            if plan.cost < best:
                events[plan.time] -= best - plan.cost
                best = plan.cost
    times, excess, total = [0.0], [start / repetitions], start
    for t in sorted(events):
        total += events[t]
        value = total / repetitions
        if t == 0.0:
            excess[0] = value
        else:
            times.append(t)
            excess.append(value)
    # Float sums of the deltas may leave a residue where the true value is 0.
    excess = [0.0 if abs(e) < 1e-9 else e for e in excess]
    return tuple(times), tuple(excess)


def milestones(times: Sequence[float], excess: Sequence[float], fractions=(0.1, 0.01, 0.0)) -> Dict[float, Optional[float]]:
    """For each fraction f: the first time after which the excess stays at or below f x its peak."""
    peak = max(excess, default=0.0)
    result: Dict[float, Optional[float]] = {}
    for f in fractions:
        when = None
        for t, e in zip(times, excess):
            if e <= f * peak + 1e-9:
                if when is None:
                    when = t
            else:
                when = None
        result[f] = when
    return result


# -- drawing ----------------------------------------------------------------------------------


def _save(fig: Figure, out: Path, stem: str, written: List[Path], formats: Sequence[str]) -> None:
    for fmt in formats:
        path = out / f"{stem}.{fmt}"
        fig.savefig(path, format=fmt, dpi=110, bbox_inches="tight")
        written.append(path)


def _new_figure(title: str, xlabel: str, ylabel: str):
    fig = Figure(figsize=(7, 4.2))
    ax = fig.add_subplot()
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    return fig, ax


def _draw_line(ax, points: Sequence[Point], name: str, log_y: bool = False) -> None:
    xs = [p.size for p in points]
    means = [p.mean for p in points]
    marker = "o" if len(points) <= 30 else None
    line, = ax.plot(xs, means, label=name, marker=marker, markersize=3)
    if any(p.n > 1 for p in points):
        low = [max(p.mean - p.std, 1e-9) if log_y else p.mean - p.std for p in points]
        high = [p.mean + p.std for p in points]
        ax.fill_between(xs, low, high, color=line.get_color(), alpha=0.25, linewidth=0)


def plot_all(runs: Sequence[RunRow], plans: Sequence[PlanRow], out: Path,
             formats: Sequence[str] = FORMATS) -> PlotReport:
    """Write every figure the data supports into ``out``, in each of ``formats``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written: List[Path] = []
    skipped: List[Tuple[str, str]] = []
    layout = primary_layout(runs)
    if layout is None:
        return PlotReport((), tuple((stem, "no runs") for stem in FIGURES))

    _plot_layouts(runs, out, written, skipped, formats)
    for spec in LINE_FIGURES:
        chosen = series_of(runs, spec.group, layout)
        drawn = 0
        fig, ax = _new_figure(f"{spec.title} ({layout} layout)", "problem size (plants)", spec.ylabel)
        for s in chosen:
            points = aggregate(select(runs, s, layout), spec.value)
            if spec.log_y:
                points = [p for p in points if p.mean > 0]
            if points:
                _draw_line(ax, points, label(s, chosen), spec.log_y)
                drawn += 1
        if not drawn:
            skipped.append((spec.stem, f"no {spec.group} planner with values in the data"))
            continue
        if spec.log_y:
            ax.set_yscale("log")
        ax.legend()
        _save(fig, out, spec.stem, written, formats)
    _plot_improvement(runs, plans, layout, out, written, skipped, formats)
    _plot_ratios(runs, out, written, skipped, formats)
    return PlotReport(tuple(written), tuple(skipped))


def plot_ratios(runs: Sequence[RunRow], out: Path, formats: Sequence[str] = FORMATS) -> PlotReport:
    """Only Fig. 26 (a route benchmark's runs, kept apart from the thesis's figures)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written: List[Path] = []
    skipped: List[Tuple[str, str]] = []
    _plot_ratios(runs, out, written, skipped, formats)
    return PlotReport(tuple(written), tuple(skipped))


def _plot_ratios(runs, out, written, skipped, formats) -> None:
    """Fig. 26 (issue 10): cost_ratio by size for every planner, one figure per layout (none for a
    runs.csv written before the optimum was computed: it has no cost_ratio column)."""
    if all(r.cost_ratio is None for r in runs):
        return
    for layout in sorted({r.layout for r in runs}):
        chosen = series_of(runs, "all", layout)
        fig, ax = _new_figure(f"Fig. 26: move cost / optimal move cost ({layout} layout)", "problem size (plants)",
                              "cost ratio (1 = optimal)")
        drawn = 0
        for s in chosen:
            points = aggregate(select(runs, s, layout), lambda r: r.cost_ratio)
            if points:
                _draw_line(ax, points, label(s, chosen))
                drawn += 1
        if not drawn:
            skipped.append((f"{RATIO_FIGURE}_{layout}", f"no run on the {layout} layout has an optimal cost"))
            continue
        ax.axhline(1.0, color="grey", linewidth=0.8, linestyle=":")
        ax.legend()
        _save(fig, out, f"{RATIO_FIGURE}_{layout}", written, formats)


def _plot_layouts(runs, out, written, skipped, formats) -> None:
    """Fig. 8: cost of LAMA's last plan by size, one line per layout."""
    layouts = sorted({r.layout for r in runs} & {"block", "row"})  # the generators; gardens are in mm
    candidates = [s for s in series_of(runs, "anytime", None)]
    preferred = [s for s in candidates if s == ("lama", "cost")] or candidates
    if len(layouts) < 2 or not preferred:
        skipped.append((LAYOUT_FIGURE, "needs an anytime planner run on both layouts"))
        return
    series = preferred[0]
    fig, ax = _new_figure(f"Fig. 8: {label(series)} last plan cost by layout", "problem size (plants)",
                          "cost of the last plan")
    drawn = 0
    for layout in layouts:
        points = aggregate(select(runs, series, layout), lambda r: r.cost_last)
        if points:
            _draw_line(ax, points, f"{layout} layout")
            drawn += 1
    if drawn < 2:
        skipped.append((LAYOUT_FIGURE, f"{label(series)} has costs on fewer than two layouts"))
        return
    ax.legend()
    _save(fig, out, LAYOUT_FIGURE, written, formats)


def _plot_improvement(runs, plans, layout, out, written, skipped, formats) -> None:
    chosen = series_of(runs, "anytime", layout)
    curves = []
    for s in chosen:
        times, excess = improvement_curve(p for p in plans if (p.planner, p.domain) == s and p.layout == layout)
        if len(times) > 1 or any(excess):
            curves.append((s, times, excess))
    if not curves:
        for stem in IMPROVEMENT_FIGURES:
            skipped.append((stem, "no anytime planner with plans in plans.csv"))
        return
    limit = max((r.time_limit for r in runs if (r.planner, r.domain) in chosen), default=None)
    for stem, log_x in zip(IMPROVEMENT_FIGURES, (False, True)):
        fig, ax = _new_figure(f"Fig. {24 + log_x}: improvement still to come ({layout} layout)",
                              "time since the planner started (s" + (", log scale)" if log_x else ")"),
                              "summed cost above the last plans")
        for s, times, excess in curves:
            xs, ys = list(times), list(excess)
            if limit is not None and xs[-1] < limit:
                xs.append(limit)
                ys.append(ys[-1])
            if log_x:  # time 0 cannot be shown: start every curve at the earliest plan of any
                xs[0] = min([x for _, times, _ in curves for x in times if x > 0] + [limit or 1.0])
            ax.step(xs, ys, where="post", label=label(s, chosen))
        if log_x:
            ax.set_xscale("log")
        ax.legend()
        _save(fig, out, stem, written, formats)
