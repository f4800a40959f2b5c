"""The farm on a garden of a thousand plants (issue 20 items 3 and 5): farm.launch as a user starts it,
timed from outside, with the resident memory of all its processes together.

    python -m farmbot_rosplan.bench.scale_farm --plants 1000 --transitions 5 --weed-spawn-probability 0.001
    python -m farmbot_rosplan.bench.scale_farm --plants 1000 --transitions 1 --seconds 180    # dispatch rate only
    python -m farmbot_rosplan.bench.scale_farm --garden large --transitions 5 -- planner:=lama-first

The garden is ``--plants`` positions in a grid of ``--columns`` in the large garden's bed (its tool
bay), as test/test_scale_launch.py makes it, or ``--garden NAME|FILE``. farm.launch runs in event
time with no live view, under its own master on a free loopback port and its own ROS_HOME; words
after ``--`` are more farm.launch arguments. ``--seconds`` stops the run (SIGINT, as Ctrl-C) after
that many seconds, to measure the dispatch rate without waiting for the end.

Printed: the wall time of the whole launch; the largest sum, over the samples taken every
``--interval`` s, of the resident memory of roslaunch and every process under it (the nodes, the
master, mosquitto, planners), and the largest process; per transition from report.json: plan
length, planning seconds, dispatch and execution wall seconds, actions per second of that, the
route in mm; and the actions the action interface finished, counted in its log, with their rate
between the first and the last. The machine is shared: say its load next to the numbers (printed
at the start and the end).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from datetime import datetime
from pathlib import Path
from typing import Dict, List, Optional, Sequence


def grid_garden(n: int, path: Path, columns: int = 40) -> Path:
    """n plants in a grid in the large garden's bed (6 x 1.8 m), with its tool bay (as
    test/test_scale_launch.py's gardens)."""
    from farmbot_rosplan import paths
    data = json.loads((paths.GARDENS_DIR / "large.json").read_text())
    z = data["positions"][0].get("z", 0)
    dx = (data["bed"]["x"] - 400) // columns
    dy = max(1, (data["bed"]["y"] - 200) // max(1, (n + columns - 1) // columns))
    data["name"] = f"grid{n}"
    data["positions"] = [{"name": f"position{k + 1}", "x": 200 + (k % columns) * dx,
                          "y": 100 + (k // columns) * dy, "z": z} for k in range(n)]
    path.write_text(json.dumps(data))
    return path


class MemorySampler:
    """The resident memory of a process and all its descendants, summed, sampled while it runs."""

    def __init__(self, pid: int):
        import psutil
        self._psutil = psutil
        self.root = psutil.Process(pid)
        self.peak_total = 0
        self.peak_process = (0, "")
        self.samples = 0

    def sample(self) -> None:
        psutil = self._psutil
        try:
            procs = [self.root] + self.root.children(recursive=True)
        except psutil.Error:
            return
        total = 0
        for p in procs:
            try:
                rss = p.memory_info().rss
                name = " ".join(p.cmdline()[:2])[-80:]
            except psutil.Error:
                continue
            total += rss
            if rss > self.peak_process[0]:
                self.peak_process = (rss, name)
        self.samples += 1
        self.peak_total = max(self.peak_total, total)


_DONE = re.compile(r"(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d+): farmbot_rosplan\.dispatch\.action_interface: "
                   r"action \[(\d+)\] .* succeeded")


def action_rate(ros_home: Path) -> Dict:
    """Actions the action interface finished (its log) and their rate from the first to the last."""
    times: List[datetime] = []
    # each file once: log/latest is a link to the run's directory
    for log in sorted({p.resolve() for p in ros_home.glob("log/*/farmbot_action_interface-*.log")}):
        for line in log.read_text(errors="replace").splitlines():
            m = _DONE.search(line)
            if m:
                times.append(datetime.strptime(m.group(1), "%Y-%m-%d %H:%M:%S,%f"))
    out = {"actions": len(times)}
    if len(times) > 1:
        span = (max(times) - min(times)).total_seconds()
        out.update(span_s=span, per_s=(len(times) - 1) / span if span > 0 else None)
    return out


def run(garden: str, transitions: int, seconds: Optional[float], extra: Sequence[str], workdir: Path,
        interval: float = 0.5, weed_spawn_probability: Optional[float] = None, timeout: float = 7200) -> Dict:
    from farmbot_rosplan.paths import PACKAGE_ROOT
    from farmbot_rosplan.procs import free_port, stop_process_group
    ros_home = workdir / "ros_home"
    ros_home.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, ROS_HOME=str(ros_home), ROS_IP="127.0.0.1",
               ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}")
    # by path: the farm.launch of this package's tree, wherever it is
    args = ["roslaunch", str(PACKAGE_ROOT / "launch" / "farm.launch"), f"garden:={garden}", f"transitions:={transitions}",
            "view:=false", f"work_dir:={workdir / 'work'}"]
    if weed_spawn_probability is not None:
        args.append(f"weed_spawn_probability:={weed_spawn_probability}")
    args += list(extra)
    log = (workdir / "launch.log").open("w")
    t0 = time.monotonic()
    proc = subprocess.Popen(args, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    sampler = MemorySampler(proc.pid)
    stopped = False
    try:
        while proc.poll() is None:
            sampler.sample()
            elapsed = time.monotonic() - t0
            if (seconds is not None and elapsed > seconds and not stopped) or elapsed > timeout:
                os.killpg(proc.pid, signal.SIGINT)     # our own launch's session, as Ctrl-C
                stopped = True
            time.sleep(interval)
    finally:
        stop_process_group(proc, signal.SIGINT, timeout=60)    # as Ctrl-C; SIGKILL after 60 s
        log.close()
    wall = time.monotonic() - t0
    report_path = workdir / "work" / "report.json"
    report = json.loads(report_path.read_text()) if report_path.exists() else None
    text = (workdir / "launch.log").read_text(errors="replace")
    picked = next((line for line in text.splitlines() if "domain:=auto picked" in line), "")
    return {"garden": garden, "transitions": transitions, "wall_s": wall, "exit": proc.returncode,
            "stopped_after_s": seconds if stopped else None, "peak_rss_total_mb": sampler.peak_total / 1e6,
            "peak_rss_process_mb": sampler.peak_process[0] / 1e6, "peak_process": sampler.peak_process[1],
            "samples": sampler.samples, "dispatch": action_rate(ros_home), "picked": picked,
            "completed": report.get("completed") if report else None,
            "stop_reason": report.get("stop_reason") if report else None,
            "records": [_record(r) for r in (report or {}).get("transitions", [])]}


def _record(r: Dict) -> Dict:
    n, wall = r.get("plan_length", 0), r.get("exec_wall") or 0.0
    return {"name": r.get("name"), "succeeded": r.get("succeeded"), "planner": r.get("planner"),
            "plan_length": n, "planning_s": r.get("planning_time"), "exec_wall_s": wall,
            "actions_per_s": n / wall if wall else None, "move_mm": r.get("move_mm"), "reason": r.get("reason", "")}


def format_result(res: Dict) -> str:
    lines = [f"garden {res['garden']}, transitions:={res['transitions']}: wall {res['wall_s']:.1f} s "
             f"(exit {res['exit']}{', stopped after %g s' % res['stopped_after_s'] if res['stopped_after_s'] else ''}); "
             f"resident memory of all processes together at most {res['peak_rss_total_mb']:.0f} MB "
             f"({res['samples']} samples), the largest process {res['peak_rss_process_mb']:.0f} MB "
             f"({res['peak_process']})"]
    if res["picked"]:
        lines.append(res["picked"])
    d = res["dispatch"]
    if d.get("per_s"):
        lines.append(f"action interface: {d['actions']} actions finished, {d['per_s']:.2f} a second "
                     f"over {d['span_s']:.0f} s")
    if res["records"]:
        lines.append("| transition | ok | planner | actions | planning s | dispatch + execution wall s | actions/s "
                     "| route mm |\n|---|---|---|---|---|---|---|---|")
        for r in res["records"]:
            rate = f"{r['actions_per_s']:.2f}" if r["actions_per_s"] else "-"
            mm = f"{r['move_mm']:.0f}" if r["move_mm"] is not None else "-"
            lines.append(f"| {r['name']} | {'yes' if r['succeeded'] else 'no: ' + r['reason'][:80]} | {r['planner']} | "
                         f"{r['plan_length']} | {r['planning_s']:.2f} | {r['exec_wall_s']:.1f} | {rate} | {mm} |")
    lines.append(f"completed: {res['completed']}; stop reason: {res['stop_reason'] or '-'}")
    return "\n".join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    extra: List[str] = []
    if "--" in argv:
        extra, argv = argv[argv.index("--") + 1:], argv[:argv.index("--")]
    parser = argparse.ArgumentParser(prog="python -m farmbot_rosplan.bench.scale_farm",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--plants", type=int, default=1000, help="a grid garden of this many plants")
    parser.add_argument("--columns", type=int, default=40)
    parser.add_argument("--garden", help="a garden name or file instead of a grid")
    parser.add_argument("--transitions", type=int, default=5)
    parser.add_argument("--weed-spawn-probability", type=float, default=None)
    parser.add_argument("--seconds", type=float, help="stop the run (SIGINT) after this many seconds")
    parser.add_argument("--interval", type=float, default=0.5, help="seconds between memory samples")
    parser.add_argument("--dir", type=Path, help="where to keep the run's files (default: a temporary directory)")
    parser.add_argument("--json", type=Path, help="also write the result to this file")
    args = parser.parse_args(argv)
    workdir = args.dir or Path(tempfile.mkdtemp(prefix="scale_farm."))
    workdir.mkdir(parents=True, exist_ok=True)
    garden = args.garden or str(grid_garden(args.plants, workdir / f"grid{args.plants}.json", args.columns))
    print(f"load average {os.getloadavg()[0]:.1f} at the start; files in {workdir}", flush=True)
    res = run(garden, args.transitions, args.seconds, extra, workdir, args.interval, args.weed_spawn_probability)
    res["load_end"] = os.getloadavg()[0]
    print(format_result(res))
    print(f"load average {res['load_end']:.1f} at the end")
    if args.json:
        args.json.write_text(json.dumps(res, indent=1))
    return 0 if res["exit"] == 0 or res["stopped_after_s"] else 1


if __name__ == "__main__":
    sys.exit(main())
