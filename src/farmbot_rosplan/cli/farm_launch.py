"""``farm_launch``: ``roslaunch farmbot_rosplan farm.launch`` with the FarmBot
credentials handed over outside the environment.

    FARMBOT_TOKEN=... farm_launch sim:=false
    farm_launch --launch planning_system.launch problem_path:=...

roslaunch writes every process's environment into ROS_HOME/log/*/roslaunch-*.log:
FARMBOT_TOKEN, FARMBOT_EMAIL/FARMBOT_PASSWORD and FARMBOT_MQTT_PASSWORD are
taken out of the environment first and reach the nodes through a private Unix socket named by
FARMBOT_CREDENTIALS (see ``farmbot_rosplan.farmbot.account.CredentialPipe``).
The exit status is roslaunch's.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
from typing import List, Optional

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
    with CredentialPipe(os.environ) as env:
        proc = subprocess.Popen(["roslaunch", "farmbot_rosplan", launch, *args], env=env)
        # Ctrl-C reaches roslaunch through the terminal's process group; this process
        # waits for it to shut its nodes down, then removes the socket.
        previous = signal.signal(signal.SIGINT, lambda *_: None)
        try:
            for _ in range(3):
                try:
                    return proc.wait()
                except KeyboardInterrupt:
                    continue
            return proc.wait()
        finally:
            signal.signal(signal.SIGINT, previous)


if __name__ == "__main__":
    sys.exit(main())
