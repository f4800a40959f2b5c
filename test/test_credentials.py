"""Issue 12, item 4: with FarmBot secrets in the environment and sim:=false, nothing
the run writes holds a secret. roslaunch logs every node's environment into
ROS_HOME/log; farm_launch hands the secrets over in a private socket and farm.launch blanks
them for every node. A real farm.launch run (its own master) with a fake JWT
whose broker is 127.0.0.1: the action interface must show it got the token (it
names the token's device), and no file under ROS_HOME or the work dir may hold
the token or the password."""
import base64
import json
import os
import signal
import subprocess
import time
import uuid
from pathlib import Path

import pytest

from farmbot_rosplan.procs import free_port, stop_process_group


def _jwt(claims, signature):
    enc = lambda d: base64.urlsafe_b64encode(json.dumps(d).encode()).rstrip(b"=").decode()
    return f"{enc({'alg': 'RS256'})}.{enc(claims)}.{signature}"


def test_no_secret_reaches_any_file_the_run_writes(tmp_path):
    marker = f"H12SECRET{uuid.uuid4().hex}"
    device = f"device_{uuid.uuid4().hex[:8]}"
    token = _jwt({"bot": device, "mqtt": "127.0.0.1", "mqtt_ws": "ws://127.0.0.1"}, marker)
    ros_home, work = tmp_path / "ros_home", tmp_path / "work"
    env = dict(os.environ, ROS_HOME=str(ros_home), ROS_IP="127.0.0.1",
               ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}",
               FARMBOT_TOKEN=token, FARMBOT_EMAIL="me@example.test", FARMBOT_PASSWORD=marker + "pw",
               FARMBOT_MQTT_PASSWORD=marker + "mqtt")
    out = tmp_path / "stdout.log"
    with open(out, "wb") as f:
        proc = subprocess.Popen(["farm_launch", "sim:=false", f"work_dir:={work}", "domain:=classical",
                                 "planner:=ff", "transitions:=1", "shutdown_on_finish:=true",
                                 "view_port:=0"],        # the view on a free port: another run may hold 8080
                                env=env, stdout=f, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.monotonic() + 240
        while device not in out.read_text(errors="replace"):
            assert proc.poll() is None, f"farm_launch ended early:\n{out.read_text()[-3000:]}"
            assert time.monotonic() < deadline, f"the action interface never used the token:\n" \
                                                f"{out.read_text()[-3000:]}"
            time.sleep(0.5)
    finally:
        stop_process_group(proc, signal.SIGINT, timeout=60, kill_timeout=30)
    logs = list(ros_home.rglob("roslaunch-*.log"))
    assert logs and any("FARMBOT_CREDENTIALS" in p.read_text(errors="replace") for p in logs), \
        "roslaunch's environment log was not found: the check below would prove nothing"
    leaked = [str(p) for root in (ros_home, work, tmp_path) for p in root.rglob("*")
              if p.is_file() and marker.encode() in p.read_bytes()]
    assert leaked == [], f"the secret is in {leaked}"
