"""A simulated week of the thesis's program on a daily calendar (issue 23's target; docs/calendar.md).

    python tools/calendar_week.py OUT_DIR [farm.launch args...]

Runs farm.launch with common/apps/thesis_daily.json on the small garden in event time, the
garden's clock at start_time:=2026-06-01T05:00:00+02:00, for the week's 37 transitions (sowing,
then 14 checks and 4 looks for weeds, each with its follow-up), with its own master on a free
loopback port. Weeds grow at a gardener's pace, weed_period:=3600 (a spawn round per simulated
hour, probability 0.1 per plant: about 2.4 weeds a plant a day): at the thesis's 20 s, made for
runs of minutes, two days grow some 800 weeds around each plant, and pulling them one request
each takes longer than the week's target. Later farm.launch arguments override these. Then checks report.json: every due run of the week ran, each within 1 simulated
minute of its due time (or its guard said why not: the report's stop reason), none twice, none
overlapping; and prints one JSON line: the wall seconds of the launch, the load average before
and after, and each check's result. Exit status 1 when a check fails. Stops only its own
processes (those with its ROS_MASTER_URI in their environment)."""
import json
import os
import signal
import subprocess
import sys
import time
from datetime import datetime, timedelta
from pathlib import Path
from zoneinfo import ZoneInfo

from farmbot_rosplan.paths import APPS_DIR
from farmbot_rosplan.procs import free_port

START = datetime(2026, 6, 1, 5, 0, tzinfo=ZoneInfo("Europe/Berlin"))
WEEK_RUNS = 1 + 2 * (14 + 4)


def expected_dues():
    at = [(START.replace(day=d, hour=h), "d1") for d in range(1, 8) for h in (7, 19)]
    at += [(START.replace(day=d, hour=9), "d3") for d in (1, 3, 5, 7)]
    return [(name, t.isoformat()) for t, name in sorted(at)]


def checks(report):
    records = report["transitions"]
    dues = [(r["name"], r["due"]) for r in records if r["kind"] == "scheduled"]
    late = [(r["name"], r["due"], r["started"]) for r in records if r["kind"] == "scheduled"
            and not timedelta(0) <= datetime.fromisoformat(r["started"]) - datetime.fromisoformat(r["due"])
            <= timedelta(minutes=1)]
    overlaps = []
    for a, b in zip(records, records[1:]):
        if datetime.fromisoformat(a["started"]) + timedelta(seconds=a["exec_device"]) > \
                datetime.fromisoformat(b["started"]) + timedelta(seconds=1):
            overlaps.append((a["name"], a["started"], b["name"], b["started"]))
    return {"completed": bool(report["completed"]), "stop_reason": report["stop_reason"],
            "every_due_run": dues == expected_dues(), "none_twice": len(dues) == len(set(dues)),
            "late": late, "overlaps": overlaps, "transitions": len(records),
            "failed": [r["name"] for r in records if not r["succeeded"]],
            "last_started": records[-1]["started"] if records else ""}


def ours(master):
    marker = f"ROS_MASTER_URI={master}".encode()
    found = []
    for e in Path("/proc").iterdir():
        if e.name.isdigit() and int(e.name) != os.getpid():
            try:
                if marker in (e / "environ").read_bytes().split(b"\0"):
                    found.append(int(e.name))
            except OSError:
                pass
    return found


def main():
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    master = f"http://127.0.0.1:{free_port()}"
    env = dict(os.environ, ROS_MASTER_URI=master, ROS_IP="127.0.0.1", ROS_HOME=str(out / "ros_home"))
    work = out / "work"
    cmd = ["roslaunch", "farmbot_rosplan", "farm.launch", f"work_dir:={work}", "garden:=small", "time_scale:=inf",
           f"app:={APPS_DIR / 'thesis_daily.json'}", f"start_time:={START.isoformat()}",
           f"transitions:={WEEK_RUNS}", "seed:=1", "view:=false", "weed_period:=3600",
           # lama-first plans in about 2 s; at load average 20 it once ran out of the default 5 s
           "planner_time_limit:=30", *sys.argv[2:]]
    load_before = os.getloadavg()
    begin = time.monotonic()
    with open(out / "roslaunch.log", "wb") as log:
        proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            proc.wait(1800)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGINT)
            proc.wait(60)
    wall = time.monotonic() - begin
    for pid in ours(master):       # anything of this launch left behind
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    result = {"wall_s": round(wall, 1), "load_before": [round(x, 1) for x in load_before],
              "load_after": [round(x, 1) for x in os.getloadavg()], "roslaunch_exit": proc.returncode}
    try:
        result.update(checks(json.loads((work / "report.json").read_text())))
    except (OSError, ValueError, KeyError) as err:
        result["report"] = f"unreadable: {err}"
    print(json.dumps(result))
    ok = result.get("completed") and result.get("every_due_run") and result.get("none_twice") \
        and not result.get("late") and not result.get("overlaps") and not result.get("failed")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
