"""docs/results.md from the CSVs: the numbers, the verdicts against the thesis, the optional simulation."""
import csv

from farmbot_rosplan.bench import results
from farmbot_rosplan.bench.scaleup import PlanRow, ResultStore, RunRow, JobOutcome
from farmbot_rosplan.cli import make_results

THESIS_SERIES = (("ff", "classical"), ("bfws", "classical"), ("lama", "cost"), ("dual-bfws", "cost"))


def run_row(planner, domain, layout, size, rep, **kw):
    values = dict(time_limit=90.0, status="solved", exit_code=0, time_first=0.5, time_last=0.5, n_plans=1,
                  cost_first=100.0, cost_last=100.0, length_first=50, length_last=50, val_valid=True,
                  wall_time=1.0, worker="", message="")
    values.update(kw)
    return RunRow(planner, domain, layout, size, rep, **values)


def write_bench(directory, ff_time=1.5, bfws_time=0.4, costs=None, sizes=(50, 100), layouts=("block",),
                anytime_limit=90.0):
    """A benchmark directory whose size-100 block runs have the given times and last costs."""
    costs = costs or {"ff": 200.0, "bfws": 600.0, "lama": 120.0, "dual-bfws": 130.0}
    store = ResultStore(directory)
    for planner, domain in THESIS_SERIES:
        anytime = domain == "cost"
        for layout in layouts:
            for size in sizes:
                for rep in (0, 1):
                    time_first = {"ff": ff_time, "bfws": bfws_time}.get(planner, 1.0) + 0.02 * rep
                    last = costs[planner] * size / 100
                    first = last * (2 if planner == "dual-bfws" else 1.5) if anytime else last
                    run = run_row(planner, domain, layout, size, rep, time_first=time_first,
                                  time_last=time_first + (8.0 if anytime else 0.0), n_plans=2 if anytime else 1,
                                  cost_first=first, cost_last=last, time_limit=anytime_limit if anytime else 30.0)
                    plan_rows = [PlanRow(*run.key, 0, time_first, first, 50, True)]
                    if anytime:
                        plan_rows.append(PlanRow(*run.key, 1, run.time_last, last, 50, True))
                    store.append(JobOutcome(run, tuple(plan_rows)))
    return store


def write_simulation(path, columns=results.SIMULATION_COLUMNS):
    totals = {("small", "lama"): 100.0, ("small", "bfws"): 180.0, ("small", "ff"): 300.0,
              ("large", "lama"): 200.0, ("large", "bfws"): 980.0}
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns)
        writer.writeheader()
        for (garden, planner), total in totals.items():
            domain = "cost" if planner == "lama" else "classical"
            for rep in range(2):
                row = dict(garden=garden, domain=domain, planner=planner, repetition=rep, total_time=total,
                           dispatch_exec=total / 2, move=total / 4, rest=total / 4, planner_limit=5,
                           planner_time=4, planner_last=3, other=1)
                writer.writerow({c: row.get(c, "") for c in columns})


def document(tmp_path, out, simulation=None):
    """make_results.main over tmp_path/bench (no simulation CSV unless given) into ``out``: its text."""
    simulation = simulation or tmp_path / "none.csv"
    assert make_results.main(["--bench", str(tmp_path / "bench"), "--simulation", str(simulation),
                              "--out", str(out)]) == 0
    return out.read_text()


def test_document_puts_the_rerun_next_to_the_thesis(tmp_path):
    write_bench(tmp_path / "bench")
    out = tmp_path / "docs" / "results.md"
    text = document(tmp_path, out)
    assert "1.68 s" in text and "0.33 s" in text
    assert "at size 100: FF 1.51 s, BFWS 0.41 s (FF/BFWS = 3.68; thesis 5.09)" in text
    assert "**FF vs BFWS planning time** - agrees" in text
    assert "LAMA 120 < Dual-BFWS 130 < FF 200 < BFWS 600" in text
    assert "**Ranking of plan costs** - agrees" in text
    assert "Dual-BFWS 260" in text and "LAMA 180" in text  # first plans
    assert "the last improvement at 9.02 s" in text  # 1.0 + 0.02 + 8 in repetition 1
    assert "No simulation results were found" in text
    assert "nowhere the data can check" in text
    figures = tmp_path / "docs" / "results"
    for stem in ("fig11_classical_time", "fig21_all_cost", "fig24_improvement_over_time"):
        assert f"![{stem}](results/{stem}.png)" in text
        assert (figures / f"{stem}.png").stat().st_size > 0
    assert (figures / "runs.csv").read_text() == (tmp_path / "bench" / "runs.csv").read_text()


def test_disagreements_are_listed(tmp_path):
    write_bench(tmp_path / "bench", ff_time=0.2, bfws_time=0.9,
                costs={"ff": 200.0, "bfws": 600.0, "lama": 275.0, "dual-bfws": 150.0})
    out = tmp_path / "results.md"
    text = document(tmp_path, out)
    assert "**FF vs BFWS planning time** - **disagrees**" in text
    assert "**Ranking of plan costs** - **disagrees**" in text
    assert "Does not hold: LAMA (cost domain) is cheaper than FF (classical)" in text
    section = text.split("### Where the re-run disagrees with the thesis")[1].split("###")[0]
    assert "- FF vs BFWS planning time:" in section and "- Ranking of plan costs:" in section
    assert "LAMA improved its first plan in 2 of 2 run(s) at size 100 (mean 2.0 plans, first cost 412)" in section


def test_a_short_anytime_limit_is_named_as_a_cause(tmp_path):
    write_bench(tmp_path / "bench", costs={"ff": 200.0, "bfws": 600.0, "lama": 275.0, "dual-bfws": 150.0},
                anytime_limit=15.0)
    out = tmp_path / "results.md"
    text = document(tmp_path, out)
    assert "The anytime limit here was 15 s, not the thesis's 90 s" in text
    assert "- time limits: BFWS 30 s, Dual-BFWS 15 s, FF 30 s, LAMA 15 s" in text
    assert "**How soon the anytime planners stop improving** - cannot tell" in text


def test_simulation_section_when_its_csv_exists(tmp_path):
    write_bench(tmp_path / "bench")
    sim = tmp_path / "sim" / "runs.csv"
    sim.parent.mkdir()
    write_simulation(sim)
    out = tmp_path / "results.md"
    text = document(tmp_path, out, simulation=sim)
    assert "## The simulation (thesis section VIII" in text
    assert "- small: BFWS total / LAMA total = 1.80 (thesis: about 1.8x) - agrees" in text
    assert "- small: FF total / LAMA total = 3.00 (thesis: about 1.2x) - **disagrees**" in text
    assert "- large: BFWS total / LAMA total = 4.90 (thesis: about 4.9x) - agrees" in text
    assert (tmp_path / "results" / "simulation-runs.csv").exists()


def test_simulation_runs_without_a_total_are_left_out_and_named(tmp_path):
    sim = tmp_path / "runs.csv"
    write_simulation(sim)
    with open(sim, "a", newline="") as handle:
        csv.writer(handle).writerow(["small", "classical", "ff", "7"] + [""] * 8)
    lines = results.simulation_section(results.read_simulation(sim))
    text = "\n".join(lines)
    assert "1 run(s) have no total time" in text and "small ff #7" in text
    assert "- small: FF total / LAMA total = 3.00" in text  # the unfinished run does not count


def test_simulation_csv_without_its_columns_is_refused_naming_the_file(tmp_path, capsys):
    write_bench(tmp_path / "bench")
    sim = tmp_path / "sim.csv"
    write_simulation(sim, columns=results.SIMULATION_COLUMNS[:5])
    assert make_results.main(["--bench", str(tmp_path / "bench"), "--simulation", str(sim),
                              "--out", str(tmp_path / "r.md")]) == 2
    err = capsys.readouterr().err
    assert str(sim) in err and "dispatch_exec" in err


def test_nothing_to_report_is_an_error(tmp_path, capsys):
    assert make_results.main(["--bench", str(tmp_path), "--simulation", str(tmp_path / "x.csv"),
                              "--out", str(tmp_path / "r.md")]) == 2
    assert "no results to report" in capsys.readouterr().err


def test_summary_table_shows_mean_and_spread():
    runs = [run_row("ff", "classical", "block", 10, 0, time_first=1.0),
            run_row("ff", "classical", "block", 10, 1, time_first=2.0, val_valid=False)]
    headers, rows = results.summary_table(runs)
    row = dict(zip(headers, rows[0]))
    assert row["planner"] == "FF" and row["runs"] == "2" and row["VAL ok"] == "1"
    assert row["time first (s)"] == "1.50 ± 0.71"
    assert row["cost last"] == "100"


def test_full_profile_estimate_interpolates_and_counts_stopped_runs_as_the_full_limit():
    runs = [run_row("lama", "cost", "block", 10, 0, wall_time=4.0, time_limit=15.0),
            run_row("lama", "cost", "block", 20, 0, wall_time=15.0, time_limit=15.0),  # stopped by the limit
            run_row("ff", "classical", "block", 10, 0, wall_time=1.0, time_limit=30.0),
            run_row("ff", "classical", "block", 20, 1, wall_time=3.0, time_limit=30.0)]
    estimate = results.full_profile_estimate(runs, sizes=(5, 10, 15, 20, 30), repetitions=2, layouts=1)
    # lama: 4 (size 5: nearest) + 4 + 47 (halfway to 90) + 90 + 90 (nearest); ff: 1 + 1 + 2 + 3 + 3
    assert dict(estimate.by_series) == {"LAMA": 2 * 235.0, "FF": 2 * 10.0}
    assert estimate.planner_seconds == 490.0 and estimate.runs == 20
    assert estimate.wall_hours(2) == 490.0 / 2 / 3600


def test_simulation_runs_at_other_limits_are_shown_apart_and_not_set_beside_the_thesis(tmp_path):
    columns = results.SIMULATION_COLUMNS + ("planner_time_limit",)
    rows = []
    for limit, total in ((50.0, 4000.0), (30.0, 9000.0)):
        rows.append(dict(garden="large", domain="cost", planner="lama", repetition=1, total_time=total,
                         dispatch_exec=total, move=1, rest=1, planner_limit=limit * 21, planner_time=limit * 21,
                         planner_last=1, other=1, planner_time_limit=limit))
    rows.append(dict(garden="large", domain="classical", planner="ff", repetition=1, total_time=8000.0,
                     dispatch_exec=1, move=1, rest=1, planner_limit=1, planner_time=1, planner_last=1, other=1,
                     planner_time_limit=60.0))
    text = "\n".join(results.simulation_section([{c: str(r.get(c, "")) for c in columns} for r in rows]))
    assert "| large | cost | LAMA (30 s) |" in text and "| large | cost | LAMA (50 s) |" in text
    assert "FF total / LAMA total = 2.00" in text            # against LAMA at the thesis's 50 s
    beside = text.split("Beside the thesis's Table IV")[1].split("Totals relative")[0]
    assert "LAMA (50 s)" in beside and "LAMA (30 s)" not in beside


def test_the_sections_below_the_marker_are_kept_when_the_document_is_made_again(tmp_path):
    write_bench(tmp_path / "bench")
    out = tmp_path / "docs" / "results.md"
    document(tmp_path, out)
    out.write_text(out.read_text() + f"\n{results.HAND_WRITTEN}\n\n## Moisture as a number\n\n| a | b |\n")
    text = document(tmp_path, out)
    assert text.count(results.HAND_WRITTEN) == 1 and text.rstrip().endswith("## Moisture as a number\n\n| a | b |")
    assert "## Planner scale-up" in text
