"""The thesis's simulation experiment (section VIII, Table IV, Figs 35–36), re-runnable.

Each run is ``roslaunch farmbot_rosplan farm.launch`` headless, with its own
ROS master on a free loopback port, its own work directory and MQTT broker,
for one (garden, domain, planner, repetition); the run's JSON report becomes
one CSV row with Table IV's columns. Runs already in the CSV are skipped, so
an interrupted experiment resumes.

Times: execution in simulated (device) seconds; planner and other time in
wall seconds (a faster device does not make them faster); see app/report.py.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from ..errors import InputError
from ..procs import free_port, stop_process_group

COLUMNS = ("garden", "domain", "planner", "repetition", "seed", "time_scale", "planner_time_limit",
           "transitions", "completed", "stop_reason", "total_time", "dispatch_exec", "move", "rest",
           "planner_limit", "planner_time", "planner_last", "other", "other_per_transition",
           "wall_time", "sequence", "weeds_found", "weeds_removed")

#: The thesis's four domain/planner pairs and their time limits (section VIII-A).
PAIRS = (("classical", "bfws"), ("classical", "ff"), ("cost", "lama"), ("cost", "dual-bfws"))
THESIS_LIMITS = {("small", "lama"): 5.0, ("small", "dual-bfws"): 5.0,
                 ("large", "lama"): 50.0, ("large", "dual-bfws"): 30.0}


@dataclass(frozen=True)
class SimRun:
    garden: str
    domain: str
    planner: str
    repetition: int
    time_limit: float
    seed: int

    @property
    def key(self) -> Tuple[str, str, str, int]:
        return (self.garden, self.domain, self.planner, self.repetition)


def plan_runs(gardens: Sequence[str], pairs: Sequence[Tuple[str, str]], repetitions: int,
              limit_override: Optional[float] = None, classical_limit: float = 60.0) -> List[SimRun]:
    runs = []
    for garden in gardens:
        for domain, planner in pairs:
            limit = limit_override or THESIS_LIMITS.get((garden, planner), classical_limit)
            for rep in range(1, repetitions + 1):
                runs.append(SimRun(garden, domain, planner, rep, limit, seed=rep))
    return runs


def run_one(run: SimRun, transitions: int, time_scale: float, timeout: float, log_dir: Path) -> Dict:
    """Runs farm.launch for one configuration; returns the CSV row."""
    work = Path(tempfile.mkdtemp(prefix=f"sim-{run.garden}-{run.planner}-{run.repetition}-", dir=log_dir))
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
               ROS_HOME=str(work / "ros_home"))
    from ..routes import split_route_suffix

    planner, route = split_route_suffix(run.planner)  # NAME+route: the route optimiser on (issue 10)
    cmd = ["roslaunch", "--screen", "farmbot_rosplan", "farm.launch",
           f"garden:={run.garden}", f"domain:={run.domain}", f"planner:={planner}",
           f"route:={'true' if route else 'false'}",
           f"planner_time_limit:={run.time_limit:g}", f"transitions:={transitions}",
           f"time_scale:={time_scale:g}", f"seed:={run.seed}", f"work_dir:={work}"]
    start = time.monotonic()
    with open(work / "roslaunch.log", "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            stop_process_group(proc, signal.SIGINT, timeout=30)  # SIGINT: roslaunch shuts its nodes down
    wall = time.monotonic() - start
    row = {"garden": run.garden, "domain": run.domain, "planner": run.planner, "repetition": run.repetition,
           "seed": run.seed, "time_scale": time_scale, "planner_time_limit": run.time_limit,
           "transitions": transitions, "wall_time": round(wall, 3)}
    report_path = work / "report.json"
    if not report_path.exists():
        row.update(completed=False, stop_reason=f"no report (roslaunch exit {proc.returncode}; log {work}/roslaunch.log)")
        return row
    report = json.loads(report_path.read_text())
    b = report["breakdown"]
    row.update(
        completed=report["completed"], stop_reason=report.get("stop_reason", ""),
        total_time=round(b["total_sim"], 3), dispatch_exec=round(b["dispatch_exec_sim"], 3),
        move=round(b["move_sim"], 3), rest=round(b["rest_sim"], 3),
        planner_limit=round(b["planner_limit"], 3), planner_time=round(b["planner_time"], 3),
        planner_last=round(b["planner_last_plan"], 3), other=round(b["other_wall"], 3),
        other_per_transition=round(b["other_per_transition"], 4),
        sequence=" ".join(report.get("sequence", [])),
        weeds_found=b.get("weeds_found", ""), weeds_removed=b.get("weeds_removed", ""))
    return row


def read_rows(path: Path) -> List[Dict]:
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def done_keys(rows: Iterable[Dict]) -> set:
    return {(r["garden"], r["domain"], r["planner"], int(r["repetition"])) for r in rows}


def append_row(path: Path, row: Dict) -> None:
    new = not path.exists()
    if not new:
        with open(path, newline="") as f:
            header = next(csv.reader(f), [])
        if tuple(header) != COLUMNS:  # a CSV from before a column was added: rewrite it with the new header
            rows = read_rows(path)
            with open(path, "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=COLUMNS, extrasaction="ignore")
                w.writeheader()
                w.writerows(rows)
    with open(path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS, extrasaction="ignore")
        if new:
            w.writeheader()
        w.writerow(row)


def _pairs(text: str) -> List[Tuple[str, str]]:
    pairs = []
    for item in text.split(","):
        if "/" not in item:
            raise InputError(f"--pairs: {item!r} is not DOMAIN/PLANNER (e.g. cost/lama)")
        domain, planner = item.split("/", 1)
        if domain not in ("classical", "cost"):
            raise InputError(f"--pairs: unknown domain {domain!r} in {item!r}")
        pairs.append((domain, planner))
    return pairs


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="bench_simulation", description=(
        "The thesis's simulation experiment: farm.launch headless per garden, domain/planner pair "
        "and repetition; one CSV row per run with Table IV's columns, and Figs 35-36."))
    parser.add_argument("--gardens", default="small,large", help="comma-separated: small, large or garden files")
    parser.add_argument("--pairs", default=",".join(f"{d}/{p}" for d, p in PAIRS),
                        help="comma-separated DOMAIN/PLANNER pairs (default: the thesis's four)")
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--transitions", type=int, default=21)
    parser.add_argument("--time-scale", type=float, default=float("inf"),
                        help="the simulated device's time scale (default inf: event time, see farm.launch)")
    parser.add_argument("--time-limit", type=float, help="one planner time limit for every run "
                        "(default: the thesis's: 5 s small, 30 s Dual-BFWS and 50 s LAMA large)")
    parser.add_argument("--timeout", type=float, default=3600.0, help="wall seconds before a run is stopped")
    parser.add_argument("--out", type=Path, default=Path("bench-out/simulation"))
    parser.add_argument("--quick", action="store_true",
                        help="one small-garden repetition per planner (21 transitions, the thesis's 5 s limits)")
    parser.add_argument("--no-plots", action="store_true")
    parser.add_argument("--plots-only", action="store_true")
    args = parser.parse_args(argv)
    try:
        pairs = _pairs(args.pairs)
    except InputError as err:
        print(f"bench_simulation: {err}", file=sys.stderr)
        return 2
    gardens = [g for g in args.gardens.split(",") if g]
    reps, scale, limit = args.repetitions, args.time_scale, args.time_limit
    if args.quick:
        gardens, reps = ["small"], 1
    args.out.mkdir(parents=True, exist_ok=True)
    csv_path = args.out / "runs.csv"
    if not args.plots_only:
        runs = plan_runs(gardens, pairs, reps, limit)
        done = done_keys(read_rows(csv_path))
        todo = [r for r in runs if r.key not in done]
        print(f"bench_simulation: {len(runs)} run(s), {len(runs) - len(todo)} already in {csv_path}")
        logs = args.out / "logs"
        logs.mkdir(exist_ok=True)
        try:
            from tqdm import tqdm
            progress = tqdm(todo, unit="run")
        except ImportError:
            progress = todo
        for run in progress:
            row = run_one(run, args.transitions, scale, args.timeout, logs)
            append_row(csv_path, row)
            status = "ok" if str(row.get("completed")) == "True" else f"STOPPED: {row.get('stop_reason')}"
            print(f"  {run.garden} {run.domain}/{run.planner} #{run.repetition}: total {row.get('total_time', '-')} s "
                  f"(move {row.get('move', '-')}, planner {row.get('planner_time', '-')}, other "
                  f"{row.get('other', '-')}) wall {row['wall_time']} s  {status}", flush=True)
    if not args.no_plots:
        from .simulation_plots import plot_simulation
        for path in plot_simulation(csv_path, args.out):
            print(f"  plot: {path}")
    return 0
