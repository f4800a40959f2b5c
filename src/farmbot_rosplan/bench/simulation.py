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

import csv
import json
import os
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from ..procs import free_port, stop_process_group

COLUMNS = ("garden", "domain", "planner", "repetition", "seed", "time_scale", "planner_time_limit",
           "transitions", "completed", "stop_reason", "total_time", "dispatch_exec", "move", "rest",
           "planner_limit", "planner_time", "planner_last", "other", "other_per_transition",
           "wall_time", "sequence", "weeds_found", "weeds_removed",
           # issue 21, measured by the simulated device: plant-seconds below threshold, ml dispensed, ml lost
           "stress_plant_s", "water_ml", "runoff_ml")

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
        weeds_found=b.get("weeds_found", ""), weeds_removed=b.get("weeds_removed", ""),
        **{k: round(b[k], 3) if k in b else "" for k in ("stress_plant_s", "water_ml", "runoff_ml")})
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
