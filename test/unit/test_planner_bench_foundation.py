"""bench_foundation: the best cost within each limit read from one anytime run, and a tiny real run."""
import pytest

from farmbot_rosplan.bench import foundation
from farmbot_rosplan.cli import bench_foundation
from farmbot_rosplan.pddl.plan import Plan
from farmbot_rosplan.planners import FoundPlan, PlanResult, PlanStatus, Validation


def found(time, cost, length=3, valid=True):
    plan = Plan.from_steps([("move", "home", f"position{i + 1}") for i in range(length)])
    return FoundPlan(plan, time, Validation(valid, cost if valid else None, "Plan valid" if valid else "bad"), cost, cost)


def test_best_cost_within_each_limit_comes_from_the_plan_times():
    result = PlanResult("lama", PlanStatus.SOLVED,
                        (found(0.5, 10.0, 5), found(2.0, 8.0, 4), found(4.0, 7.0, valid=False), found(6.0, 5.0, 3)),
                        -15, 30.0, "stopped at the time limit")
    m = foundation.measure(result, "cost", 15, (1.0, 5.0, 30.0))
    assert m.first_time == 0.5 and m.first_cost == 10.0
    # The plan VAL rejected (cost 7 at 4 s) never counts.
    assert m.best_costs == ((1.0, 10.0), (5.0, 8.0), (30.0, 5.0))
    assert m.best_length == 3 and m.n_plans == 4 and not m.all_valid
    row = foundation.format_row(m)
    assert row.startswith("| lama (cost) | 15 | solved | 0.50 | 10 | 10 | 8 | 5 | 3 | 4 | NO |")


def test_a_run_without_plans_is_a_row_of_dashes():
    result = PlanResult("ff", PlanStatus.TIMEOUT, (), -15, 5.0, "no plan")
    m = foundation.measure(result, "classical", 100, (5.0, 30.0))
    assert m.first_time is None and m.best_costs == ((5.0, None), (30.0, None)) and m.best_length is None
    assert "| timeout | - | - | - | - | - | 0 |" in foundation.format_row(m)


@pytest.mark.planners
def test_a_tiny_real_run(tmp_path):
    measurements = foundation.run([2], [1.0, 3.0], [("ff", "classical"), ("lama", "cost")], out_dir=tmp_path)
    assert [(m.planner, m.domain, m.status) for m in measurements] == [
        ("ff", "classical", "solved"), ("lama", "cost", "solved")]
    for m in measurements:
        assert m.all_valid and m.first_cost is not None and m.best_length >= 4  # tool, 2 moves, 2 waterings
        assert m.best_costs[-1][1] <= m.first_cost
    assert (tmp_path / "watering-block-2-cost.pddl").is_file()
    table = foundation.format_table(measurements, [1.0, 3.0]).splitlines()
    assert len(table) == 4 and "best cost <= 3 s" in table[0]


def test_bad_arguments_are_one_line(capsys):
    assert bench_foundation.main(["--planners", "popf", "--quiet"]) == 2
    assert capsys.readouterr().err.strip() == "bench_foundation: unknown planner 'popf'"
