"""A simulated week of the thesis's program on a daily calendar (issue 23's target; docs/calendar.md).

    python tools/calendar_week.py OUT_DIR [--kill] [farm.launch args...]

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
processes (those with its ROS_MASTER_URI in their environment).

--kill: the launch is killed with SIGKILL (every process of it, at once) while the 3 June 07:00
check is being dispatched, and resumed with resume:=true six simulated hours after that check
began (start_time:=2026-06-03T13:00:00+02:00). The checks then allow what the missed-run policy
does: the check killed is realized again for its due time (its record keeps its start), the 09:00
look for weeds (no window) runs once, late, after the resume; every other run on time, none twice,
the rest of the week as if uninterrupted; and the garden aged over the downtime (the resume's
catch-up: the device waited the gap in event time before any run, and the garden's time at the
device's second 0 is the same after the resume as before the kill). wall_s is the two launches'
wall time together."""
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
from farmbot_rosplan.procs import free_port, kill_launch
from farmbot_rosplan.store.db import peek

START = datetime(2026, 6, 1, 5, 0, tzinfo=ZoneInfo("Europe/Berlin"))
WEEK_RUNS = 1 + 2 * (14 + 4)
#: --kill: the run killed, and the garden's time of the resume
KILLED = ("d1", START.replace(day=3, hour=7).isoformat())
RESUMED_AT = START.replace(day=3, hour=13)
#: --kill: the one run the policy runs late (the 09:00 look for weeds has no window)
LATE_BY_POLICY = ("d3", START.replace(day=3, hour=9).isoformat())


def expected_dues():
    at = [(START.replace(day=d, hour=h), "d1") for d in range(1, 8) for h in (7, 19)]
    at += [(START.replace(day=d, hour=9), "d3") for d in (1, 3, 5, 7)]
    return [(name, t.isoformat()) for t, name in sorted(at)]


def checks(report, resumed_at=None):
    """``resumed_at``: a run due before it and started after it is late by the policy (run once)."""
    records = report["transitions"]
    dues = [(r["name"], r["due"]) for r in records if r["kind"] == "scheduled"]

    def on_time(r):
        started, due = datetime.fromisoformat(r["started"]), datetime.fromisoformat(r["due"])
        if resumed_at is not None and due < resumed_at <= started:
            return started - resumed_at <= timedelta(hours=2)      # after the resume and what it realized again
        return timedelta(0) <= started - due <= timedelta(minutes=1)

    late = [(r["name"], r["due"], r["started"]) for r in records if r["kind"] == "scheduled" and not on_time(r)]
    missed = [(r["name"], r["due"], r["started"]) for r in records if r["kind"] == "scheduled"
              and resumed_at is not None and datetime.fromisoformat(r["due"]) < resumed_at
              <= datetime.fromisoformat(r["started"])]
    overlaps = []
    for a, b in zip(records, records[1:]):
        if datetime.fromisoformat(a["started"]) + timedelta(seconds=a["exec_device"]) > \
                datetime.fromisoformat(b["started"]) + timedelta(seconds=1):
            overlaps.append((a["name"], a["started"], b["name"], b["started"]))
    return {"completed": bool(report["completed"]), "stop_reason": report["stop_reason"],
            "every_due_run": dues == expected_dues(), "none_twice": len(dues) == len(set(dues)),
            "late": late, "run_once_late_after_the_resume": missed, "overlaps": overlaps, "transitions": len(records),
            "failed": [r["name"] for r in records if not r["succeeded"]],
            "last_started": records[-1]["started"] if records else ""}


def launch(out, name, work, args, kill_when=None):
    """One farm.launch with its own master; ``kill_when(program part)``: SIGKILL it all when true.
    Returns (roslaunch's exit status, or "killed", wall seconds)."""
    master = f"http://127.0.0.1:{free_port()}"
    env = dict(os.environ, ROS_MASTER_URI=master, ROS_IP="127.0.0.1", ROS_HOME=str(out / f"ros_home_{name}"))
    cmd = ["roslaunch", "farmbot_rosplan", "farm.launch", f"work_dir:={work}", *args]
    begin = time.monotonic()
    status = None
    with open(out / f"roslaunch_{name}.log", "wb") as log:
        proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        deadline = begin + 1800
        while proc.poll() is None and time.monotonic() < deadline:
            if kill_when is not None and (work / "farm.db").exists():
                try:
                    program = peek(work / "farm.db")[0]
                except Exception:          # the store being written: look again  # noqa: BLE001
                    program = None
                if program and kill_when(program):
                    kill_launch(master)
                    status = "killed"
                    break
            time.sleep(0.02 if kill_when else 0.5)
        if proc.poll() is None and status is None:
            os.killpg(proc.pid, signal.SIGINT)
            proc.wait(60)
        proc.wait(30)
    kill_launch(master)               # anything of this launch left behind
    return status if status is not None else proc.returncode, time.monotonic() - begin


def downtime(log, db, killed):
    """--kill: did the garden age over the downtime? The catch-up's log line (the gap the device
    waited in event time before any run) and the garden's time at the device's second 0 (the
    store's calendar epoch) the same after the resume as before the kill: the device's clock then
    counts the whole week, downtime included."""
    try:
        said = [line.split("app_controller: ", 1)[1].strip() for line in Path(log).read_text(errors="replace")
                .splitlines() if "so that the garden ages over the downtime" in line]
        program, _ = peek(db)
        before, after = (killed.get("calendar") or {}).get("epoch"), (program.get("calendar") or {}).get("epoch")
        shift = (datetime.fromisoformat(after) - datetime.fromisoformat(before)).total_seconds()
    except (OSError, TypeError, ValueError, AttributeError, IndexError) as err:
        return {"downtime_made_up": False, "downtime": f"unreadable: {err}"}
    return {"downtime_made_up": bool(said) and abs(shift) < 60, "catch_up": said[-1] if said else "",
            "epoch_shift_s": round(shift, 1)}


def main():
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    kill = "--kill" in sys.argv[2:]
    extra = [a for a in sys.argv[2:] if a != "--kill"]
    work = out / "work"
    args = ["garden:=small", "time_scale:=inf", f"app:={APPS_DIR / 'thesis_daily.json'}",
            f"transitions:={WEEK_RUNS}", "seed:=1", "view:=false", "weed_period:=3600",
            # lama-first plans in about 2 s; at load average 20 it once ran out of the default 5 s
            "planner_time_limit:=30"]
    load_before = os.getloadavg()
    result = {}
    if kill:
        killed_program = {}

        def during_the_check(program):
            run = (program.get("calendar") or {}).get("run") or {}
            if (program.get("pending"), run.get("due")) == KILLED and program.get("phase") == "dispatching":
                killed_program.update(program)
                return True
            return False
        first, wall1 = launch(out, "part1", work, args + [f"start_time:={START.isoformat()}", *extra],
                              during_the_check)
        status, wall2 = launch(out, "part2", work, args + ["resume:=true", f"start_time:={RESUMED_AT.isoformat()}",
                                                           *extra])
        result.update(part1=first, part1_wall_s=round(wall1, 1), part2_wall_s=round(wall2, 1))
        result.update(downtime(out / "roslaunch_part2.log", work / "farm.db", killed_program))
        wall = wall1 + wall2
    else:
        status, wall = launch(out, "week", work, args + [f"start_time:={START.isoformat()}", *extra])
    result = {"wall_s": round(wall, 1), "load_before": [round(x, 1) for x in load_before],
              "load_after": [round(x, 1) for x in os.getloadavg()], "roslaunch_exit": status, **result}
    try:
        result.update(checks(json.loads((work / "report.json").read_text()), RESUMED_AT if kill else None))
    except (OSError, ValueError, KeyError) as err:
        result["report"] = f"unreadable: {err}"
    print(json.dumps(result))
    ok = result.get("completed") and result.get("every_due_run") and result.get("none_twice") \
        and not result.get("late") and not result.get("overlaps") and not result.get("failed") \
        and (not kill or (result.get("part1") == "killed" and [
            tuple(m[:2]) for m in result["run_once_late_after_the_resume"]] == [LATE_BY_POLICY]
            and result.get("downtime_made_up")))
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
