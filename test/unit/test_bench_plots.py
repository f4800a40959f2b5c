"""The section V figures from CSV rows: which files are written, and the numbers behind them."""
import math

import pytest

from farmbot_rosplan.bench import plots
from farmbot_rosplan.bench.scaleup import PlanRow, RunRow

PLANNERS = (("ff", "classical"), ("bfws", "classical"), ("lama", "cost"), ("dual-bfws", "cost"))


def run_row(planner, domain, layout, size, rep, **kw):
    values = dict(time_limit=10.0, status="solved", exit_code=0, time_first=0.1 * size, time_last=0.2 * size,
                  n_plans=1, cost_first=3.0 * size, cost_last=2.0 * size, length_first=2 * size + 3,
                  length_last=2 * size + 3, val_valid=True, wall_time=0.3 * size, worker="", message="")
    values.update(kw)
    return RunRow(planner, domain, layout, size, rep, **values)


def synthetic(sizes=(1, 2, 3), reps=(0, 1), layouts=("block", "row"), planners=PLANNERS):
    """Runs of every planner, with two improving plans for the anytime ones."""
    runs, plan_rows = [], []
    for planner, domain in planners:
        anytime = planner in ("lama", "dual-bfws")
        for layout in layouts:
            for size in sizes:
                for rep in reps:
                    run = run_row(planner, domain, layout, size, rep, n_plans=2 if anytime else 1,
                                  time_first=0.1 * size + 0.01 * rep)
                    runs.append(run)
                    key = run.key
                    plan_rows.append(PlanRow(*key, 0, run.time_first, run.cost_first, run.length_first, True))
                    if anytime:
                        plan_rows.append(PlanRow(*key, 1, run.time_last, run.cost_last, run.length_last, True))
    return runs, plan_rows


def test_every_figure_is_written_as_png_and_svg(tmp_path):
    runs, plan_rows = synthetic()
    report = plots.plot_all(runs, plan_rows, tmp_path)
    assert report.skipped == ()
    expected = {f"{stem}.{fmt}" for stem in plots.FIGURES for fmt in ("png", "svg")}
    assert {p.name for p in report.written} == expected
    assert len(plots.FIGURES) == 16  # Fig. 8 and Figs 11-25
    for path in report.written:
        data = path.read_bytes()
        assert data.startswith(b"\x89PNG") if path.suffix == ".png" else b"<svg" in data[:2000]


def test_figures_without_their_planners_are_skipped_with_a_reason(tmp_path):
    runs, plan_rows = synthetic(planners=PLANNERS[:2], layouts=("row",))
    report = plots.plot_all(runs, plan_rows, tmp_path)
    names = {p.stem for p in report.written}
    assert {"fig11_classical_time", "fig12_classical_length", "fig13_classical_cost", "fig21_all_cost"} <= names
    skipped = dict(report.skipped)
    assert "fig14_anytime_plans" in skipped and "anytime" in skipped["fig14_anytime_plans"]
    assert "both layouts" in skipped[plots.LAYOUT_FIGURE]
    assert set(skipped) | names == set(plots.FIGURES)


def test_no_runs_draws_nothing(tmp_path):
    report = plots.plot_all([], [], tmp_path)
    assert report.written == () and len(report.skipped) == len(plots.FIGURES)


def test_aggregate_is_mean_and_sample_std_by_size_ignoring_missing_values():
    runs = [run_row("ff", "classical", "block", 5, 0, time_first=1.0),
            run_row("ff", "classical", "block", 5, 1, time_first=3.0),
            run_row("ff", "classical", "block", 5, 2, time_first=None),
            run_row("ff", "classical", "block", 7, 0, time_first=2.0)]
    points = plots.aggregate(runs, lambda r: r.time_first)
    assert [(p.size, p.mean, p.n) for p in points] == [(5, 2.0, 2), (7, 2.0, 1)]
    assert math.isclose(points[0].std, math.sqrt(2.0)) and points[1].std == 0.0


def test_primary_layout_prefers_block():
    assert plots.primary_layout([run_row("ff", "classical", "row", 1, 0)]) == "row"
    assert plots.primary_layout([run_row("ff", "classical", "row", 1, 0),
                                 run_row("ff", "classical", "block", 1, 0)]) == "block"
    assert plots.primary_layout([]) is None


def plan(size, rep, index, time, cost, valid=True):
    return PlanRow("lama", "cost", "block", size, rep, index, time, cost, 10, valid)


def test_improvement_curve_sums_what_is_left_to_improve():
    rows = [plan(3, 0, 0, 1.0, 10.0), plan(3, 0, 1, 3.0, 7.0), plan(3, 0, 2, 5.0, 6.0),
            plan(4, 0, 0, 2.0, 5.0),  # one plan: nothing to improve
            plan(5, 0, 0, 0.5, 9.0, valid=False), plan(5, 0, 1, 4.0, 8.0),  # the rejected plan is ignored
            plan(6, 0, 0, 0.5, 4.0), plan(6, 0, 1, 2.0, 4.0)]  # an equal plan is no improvement
    times, excess = plots.improvement_curve(rows)
    assert times == (0.0, 3.0, 5.0)
    assert excess == (4.0, 1.0, 0.0)
    marks = plots.milestones(times, excess)
    assert marks == {0.1: 5.0, 0.01: 5.0, 0.0: 5.0}


def test_improvement_curve_averages_over_repetitions():
    rows = [plan(3, 0, 0, 1.0, 10.0), plan(3, 0, 1, 2.0, 6.0),
            plan(3, 1, 0, 1.5, 10.0), plan(3, 1, 1, 2.5, 6.0), plan(3, 1, 2, 4.0, 5.0)]
    times, excess = plots.improvement_curve(rows)
    assert times == (0.0, 2.0, 2.5, 4.0)
    assert excess == (4.5, 2.5, 0.5, 0.0)


def test_milestones_wait_until_the_excess_stays_low():
    times, excess = (0.0, 1.0, 2.0, 3.0, 4.0), (0.0, 10.0, 0.5, 0.5, 0.0)
    assert plots.milestones(times, excess) == {0.1: 2.0, 0.01: 4.0, 0.0: 4.0}
    # the excess at time 0 is 0 before any plan: it does not count as "stopped improving"
    assert plots.milestones((0.0,), (0.0,)) == {0.1: 0.0, 0.01: 0.0, 0.0: 0.0}


@pytest.mark.parametrize("series, expected", [
    (("ff", "classical"), "FF"), (("lama-first", "classical"), "LAMA-first (classical)"),
    (("dual-bfws", "cost"), "Dual-BFWS")])
def test_labels_name_the_domain_only_when_it_is_not_the_usual_one(series, expected):
    assert plots.label(series) == expected
