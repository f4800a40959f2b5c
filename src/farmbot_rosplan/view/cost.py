"""What watching costs the run: farm.launch runs as ``bench_simulation --quick`` does them
(small garden, 21 transitions, event time, one repetition per domain/planner pair), each
pair three ways: without the view, with the view, and with the view and a headless
Chromium watching the page for the whole run. Per run: the APP's other time per
transition and the dispatch wall time per action, from the run's report.

    python -m farmbot_rosplan.view.cost [--pairs classical/ff,cost/lama] [--out DIR]

Needs roslaunch (source tools/env.sh); each run has its own master on a free port.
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
from pathlib import Path
from typing import Dict, List, Optional

from ..procs import free_port, stop_process_group

MODES = ("off", "on", "browser")


def _watch(env: Dict[str, str], proc: subprocess.Popen, profile: str):
    """Opens the run's page in headless Chromium as soon as farm_view says where it is."""
    deadline = time.monotonic() + 120
    url = ""
    while proc.poll() is None and time.monotonic() < deadline and not url:
        r = subprocess.run(["rosparam", "get", "/farm_view/url"], env=env, capture_output=True, text=True)
        url = r.stdout.strip() if r.returncode == 0 else ""
        time.sleep(0.5)
    if not url:
        return None
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                f"--user-data-dir={profile}", "--window-size=1400,1250"):
        options.add_argument(arg)
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    driver.get(url)
    return driver


def run(domain: str, planner: str, mode: str, transitions: int, timeout: float, log_dir: Path) -> Dict:
    work = Path(tempfile.mkdtemp(prefix=f"view-cost-{domain}-{planner}-{mode}-", dir=log_dir))
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
               ROS_HOME=str(work / "ros_home"))
    cmd = ["roslaunch", "--screen", "-p", str(port), "farmbot_rosplan", "farm.launch", "garden:=small",
           f"domain:={domain}", f"planner:={planner}", "planner_time_limit:=5", f"transitions:={transitions}",
           "time_scale:=inf", "seed:=1", f"work_dir:={work}",
           "view:=false" if mode == "off" else "view:=true", "view_port:=0"]
    driver = None
    with open(work / "roslaunch.log", "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        try:
            if mode == "browser":
                driver = _watch(env, proc, str(work / "chromium-profile"))
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            stop_process_group(proc, signal.SIGINT, timeout=30)
        finally:
            if driver is not None:
                driver.quit()
    row = {"domain": domain, "planner": planner, "mode": mode, "work": str(work)}
    try:
        report = json.loads((work / "report.json").read_text())
    except (OSError, ValueError) as err:
        row.update(completed=False, note=f"no report: {err}")
        return row
    b = report["breakdown"]
    actions = sum(sum(t.get("actions", {}).values()) for t in report["transitions"])
    row.update(completed=report["completed"], transitions=len(report["transitions"]),
               other_ms_per_transition=round(1000 * b["other_per_transition"], 2),
               dispatch_wall_s=round(b["dispatch_exec_wall"], 3), actions=actions,
               dispatch_ms_per_action=round(1000 * b["dispatch_exec_wall"] / max(actions, 1), 3),
               browser=driver is not None if mode == "browser" else "")
    return row


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m farmbot_rosplan.view.cost", description=__doc__.split("\n\n")[0])
    parser.add_argument("--pairs", default="classical/ff,cost/lama")
    parser.add_argument("--transitions", type=int, default=21)
    parser.add_argument("--repetitions", type=int, default=1)
    parser.add_argument("--timeout", type=float, default=1200.0)
    parser.add_argument("--out", type=Path, default=Path("bench-out/view-cost"))
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for rep in range(args.repetitions):
        for pair in args.pairs.split(","):
            domain, planner = pair.split("/", 1)
            for mode in MODES:   # interleaved, so that the machine's load falls on all three alike
                row = run(domain, planner, mode, args.transitions, args.timeout, args.out)
                row["repetition"] = rep + 1
                rows.append(row)
                print(json.dumps(row), flush=True)
    with open(args.out / "runs.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=sorted({k for r in rows for k in r}))
        w.writeheader()
        w.writerows(rows)
    print(f"\n{'pair':<16} {'mode':<8} {'other ms/transition':>20} {'dispatch ms/action':>19}")
    for r in rows:
        print(f"{r['domain'] + '/' + r['planner']:<16} {r['mode']:<8} {r.get('other_ms_per_transition', '-'):>20} "
              f"{r.get('dispatch_ms_per_action', '-'):>19}")
    return 0 if all(r.get("completed") for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
