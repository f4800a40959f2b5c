"""bench_simulation on tiny settings: each run is a real farm.launch (its own
master, broker and simulated FarmBot); checks the CSV columns, that a second
call resumes (runs nothing new), and that the Figs 35/36 plot files are written."""
import csv
import subprocess
import time

from farmbot_rosplan.bench.simulation import COLUMNS
from farmbot_rosplan.cli.bench_simulation import main


def test_tiny_simulation_experiment_resumes_and_plots(tmp_path):
    out = tmp_path / "sim"
    args = ["--gardens", "small", "--pairs", "classical/ff", "--repetitions", "1", "--transitions", "2",
            "--time-scale", "inf", "--time-limit", "10", "--timeout", "600", "--out", str(out)]
    assert main(args) == 0
    with open(out / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0].keys()) == COLUMNS
    assert len(rows) == 1
    row = rows[0]
    assert row["completed"] == "True", row["stop_reason"]
    assert row["sequence"] == "d0 d1"
    assert float(row["total_time"]) > float(row["dispatch_exec"]) > float(row["move"]) > 0
    assert float(row["rest"]) > 0 and float(row["planner_time"]) > 0
    for name in ("fig35_simulation_small.png", "fig35_simulation_small.svg"):
        assert (out / name).stat().st_size > 0

    start = time.monotonic()
    assert main(args) == 0                              # resumes: the run is already in the CSV
    assert time.monotonic() - start < 60
    with open(out / "runs.csv", newline="") as f:
        assert len(list(csv.DictReader(f))) == 1


def test_bad_pairs_are_one_clear_line(tmp_path):
    proc = subprocess.run(["bench_simulation", "--pairs", "cost-lama", "--out", str(tmp_path)],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip() == "bench_simulation: --pairs: 'cost-lama' is not DOMAIN/PLANNER (e.g. cost/lama)"
