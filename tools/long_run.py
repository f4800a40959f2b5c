"""Memory and log growth of a farm run without end (README, "Runs without end").

    python tools/long_run.py OUT_DIR 100,500 [SIGINT|SIGTERM] [farm.launch args...]

Starts farm.launch transitions:=0 (small garden, classical domain, FF, event time) with its
own master on a free loopback port, prints one JSON line at each transition count given
(RSS of every process of the launch from /proc, the sizes of ROS_HOME/log, of roslaunch's
output and of the store), then sends the signal to roslaunch and prints how it stopped:
the report's transitions and the store's pending transition. Stops only its own processes
(those with its ROS_MASTER_URI in their environment)."""
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

from farmbot_rosplan.procs import free_port
from farmbot_rosplan.store.db import peek


def main():
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    marks = [int(x) for x in sys.argv[2].split(",")]
    sig = getattr(signal, sys.argv[3]) if len(sys.argv) > 3 else signal.SIGINT
    master = f"http://127.0.0.1:{free_port()}"
    env = dict(os.environ, ROS_MASTER_URI=master, ROS_IP="127.0.0.1", ROS_HOME=str(out / "ros_home"))
    work = out / "work"
    cmd = ["roslaunch", "farmbot_rosplan", "farm.launch", f"work_dir:={work}", "transitions:=0", "garden:=small",
           "domain:=classical", "planner:=ff", "time_scale:=inf", "seed:=1", "view:=false", *sys.argv[4:]]
    with open(out / "roslaunch.log", "wb") as log:
        proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)

    def ours():
        marker = f"ROS_MASTER_URI={master}".encode()
        found = {}
        for e in Path("/proc").iterdir():
            if not e.name.isdigit():
                continue
            try:
                if marker not in (e / "environ").read_bytes().split(b"\0"):
                    continue
                argv = (e / "cmdline").read_bytes().split(b"\0")
                name = next((a.decode().split("__name:=")[1] for a in argv if a.startswith(b"__name:=")),
                            os.path.basename(argv[0].decode()) if argv[0] else "?")
                rss = [l for l in (e / "status").read_text().splitlines() if l.startswith("VmRSS")]
                found[f"{name}[{e.name}]"] = int(rss[0].split()[1]) if rss else 0
            except (OSError, IndexError, ValueError):
                pass
        return found

    def size(paths):
        return sum(f.stat().st_size for p in paths for f in ([p] if p.is_file() else p.rglob("*")) if f.is_file())

    def finished():
        return peek(work / "farm.db")[1]

    t0 = time.monotonic()
    try:
        for mark in marks:
            while finished() < mark:
                if proc.poll() is not None:
                    sys.exit(f"the launch ended early; see {out / 'roslaunch.log'}")
                time.sleep(1)
            rss = ours()
            print(json.dumps({"transitions": finished(), "wall_s": round(time.monotonic() - t0, 1),
                              "rss_total_kb": sum(rss.values()), "rss_kb": rss,
                              "ros_log_bytes": size([out / "ros_home" / "log"]),
                              "roslaunch_output_bytes": size([out / "roslaunch.log"]),
                              "store_bytes": size(list(work.glob("farm.db*")))}), flush=True)
        t1 = time.monotonic()
        os.killpg(proc.pid, sig)
        proc.wait(120)
        print(json.dumps({"signal": sig.name, "exit": proc.returncode, "stop_s": round(time.monotonic() - t1, 1),
                          "left": ours()}), flush=True)
        report = json.loads((work / "report.json").read_text())
        con = sqlite3.connect(f"{work}/farm.db")
        program = json.loads(con.execute("SELECT value FROM state WHERE part = 'program'").fetchone()[0])
        print(json.dumps({"report_transitions": len(report["transitions"]), "stop_reason": report["stop_reason"],
                          "stored_pending": program["pending"], "stored_phase": program["phase"],
                          "stored_records": con.execute("SELECT COUNT(*) FROM transitions").fetchone()[0]}))
    finally:
        for name in ours():
            try:
                os.kill(int(name.rsplit("[", 1)[1][:-1]), signal.SIGKILL)
            except (ProcessLookupError, ValueError):
                pass


if __name__ == "__main__":
    main()
