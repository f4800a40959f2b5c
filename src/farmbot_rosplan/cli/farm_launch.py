"""``farm_launch``: ``roslaunch farmbot_rosplan farm.launch`` with the FarmBot
credentials handed over outside the environment.

    FARMBOT_TOKEN=... farm_launch sim:=false
    farm_launch --launch planning_system.launch problem_path:=...

roslaunch writes every process's environment into ROS_HOME/log/*/roslaunch-*.log:
FARMBOT_TOKEN, FARMBOT_EMAIL/FARMBOT_PASSWORD and FARMBOT_MQTT_PASSWORD are
taken out of the environment first and reach the nodes through a private Unix socket named by
FARMBOT_CREDENTIALS (see ``farmbot_rosplan.farmbot.account.CredentialPipe``).

An argument the launch file does not declare (``transitons:=3``) is refused before
roslaunch starts, naming the closest declared one; farm.launch itself refuses a
value no node would accept before any node starts (``farmbot_rosplan.launchcheck``).

Exit status (farm.launch): 0 only when the run did what it was asked, every
transition done, or with ``transitions:=0`` a stop the user asked for (Ctrl-C);
non-zero otherwise (a refused argument: 2; a run that stopped early or wrote no
report in this launch: 1 or roslaunch's status), with the reason as the last line.
roslaunch alone exits 0 when the APP controller (a required node) ends or dies, so
the verdict comes from this launch's report.json (``launchcheck.run_verdict``).
Another launch file (``--launch``): roslaunch's status.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import List, Optional, Tuple

from farmbot_rosplan import launchcheck
from farmbot_rosplan.errors import FarmbotRosplanError
from farmbot_rosplan.farmbot.account import CredentialPipe

USAGE = "usage: farm_launch [--launch FILE] [ARG:=VALUE ...]   (default FILE: farm.launch)"


def main(argv: Optional[List[str]] = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if args[:1] in (["-h"], ["--help"]):
        print(__doc__.strip() + "\n\n" + USAGE)
        return 0
    launch = "farm.launch"
    if args[:1] == ["--launch"]:
        if len(args) < 2:
            print(f"farm_launch: --launch needs a launch file\n{USAGE}", file=sys.stderr)
            return 2
        launch, args = args[1], args[2:]
    launch_file = launchcheck.LAUNCH_DIR / launch
    if launch_file.is_file():
        try:
            refused = launchcheck.undeclared(list(launchcheck.assignments(args)),
                                             launchcheck.declared_args(launch_file), launch)
        except FarmbotRosplanError as err:
            refused = [f"farm_launch: {err}"]
        if refused:
            print("\n".join(refused), file=sys.stderr)
            return 2
    with tempfile.TemporaryDirectory(prefix="farm_launch.") as private:
        info_path = Path(private) / "launch-info.json"
        with CredentialPipe(os.environ) as env:
            env[launchcheck.INFO_ENV] = str(info_path)
            started = time.time()
            code, died = _roslaunch(["roslaunch", "farmbot_rosplan", launch, *args], env)
        if launch != "farm.launch":
            return code
        verdict = _verdict(info_path, started, code, died)
        print(verdict.reason, file=sys.stderr)
        return verdict.code


def _roslaunch(argv: List[str], env) -> Tuple[int, Tuple[str, ...]]:
    """roslaunch's exit status and the required nodes it saw die; its output is passed on line by
    line (unbuffered: PYTHONUNBUFFERED) and read for roslaunch's "REQUIRED process [...] has died"."""
    proc = subprocess.Popen(argv, env=dict(env, PYTHONUNBUFFERED="1"), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT)
    # Ctrl-C reaches roslaunch through the terminal's process group; this process
    # passes its output on until it has shut its nodes down, then removes the socket.
    previous = signal.signal(signal.SIGINT, lambda *_: None)
    seen: List[str] = []
    out = sys.stdout.buffer
    try:
        for raw in iter(proc.stdout.readline, b""):
            out.write(raw)
            out.flush()
            if b"REQUIRED process" in raw:
                seen.append(raw.decode("utf-8", "replace"))
        return proc.wait(), launchcheck.died_nodes(seen)
    finally:
        proc.stdout.close()
        signal.signal(signal.SIGINT, previous)


def _verdict(info_path: Path, started: float, code: int, died=()) -> launchcheck.Verdict:
    """From what farm.launch's check left (the report's path, its refusals) and the report."""
    try:
        info = json.loads(info_path.read_text())
    except (OSError, ValueError):
        return launchcheck.Verdict(code or 1, f"farm_launch: failed: roslaunch exited {code} before farm.launch's "
                                              f"check ran (see the lines above)")
    if info.get("refusals"):
        return launchcheck.Verdict(2, "; ".join(info["refusals"]))
    path = str(info.get("report_path") or "")
    return launchcheck.run_verdict(launchcheck.read_fresh_report(path, started), path, code, died)


if __name__ == "__main__":
    sys.exit(main())
