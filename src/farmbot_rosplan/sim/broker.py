"""A private mosquitto broker on loopback: generated config in a temp dir,
started and stopped by PID. Used by tests, benchmarks and the mqtt_broker node."""
from __future__ import annotations

import logging
import os
import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Optional

from farmbot_rosplan.errors import DeviceError

LOG = logging.getLogger(__name__)
MOSQUITTO = "/usr/sbin/mosquitto"


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port nobody listens on right now (the kernel's pick)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return s.getsockname()[1]


def port_open(host: str, port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.settimeout(0.5)
        return s.connect_ex((host, port)) == 0


class MosquittoBroker:
    """``start()`` runs mosquitto on ``host:port`` (port 0 = a free one) and
    waits until it accepts connections; ``stop()`` terminates that PID.

    With ``users`` ({name: password}) anonymous logins are refused and a
    password file is generated with ``mosquitto_passwd``.
    """

    def __init__(self, port: int = 0, host: str = "127.0.0.1", users: Optional[dict] = None,
                 executable: str = MOSQUITTO):
        self.host = host
        self.port = port
        self._users = dict(users or {})
        self._executable = executable
        self._proc: Optional[subprocess.Popen] = None
        self._tmp: Optional[tempfile.TemporaryDirectory] = None

    def __repr__(self) -> str:  # never show the users' passwords
        return f"MosquittoBroker(host={self.host!r}, port={self.port}, users={sorted(self._users)})"

    @property
    def pid(self) -> Optional[int]:
        return self._proc.pid if self._proc else None

    def start(self, timeout: float = 20.0) -> "MosquittoBroker":
        if self._proc is not None:
            return self
        if not Path(self._executable).exists():
            raise DeviceError(f"mosquitto not found at {self._executable} (apt package mosquitto)")
        self._tmp = tempfile.TemporaryDirectory(prefix="farmbot_mosquitto_")
        tmp = Path(self._tmp.name)
        for attempt in range(5):
            port = self.port or free_port(self.host)
            conf = tmp / "mosquitto.conf"
            lines = [f"listener {port} {self.host}", "persistence false", "log_dest stderr",
                     "log_type error", "log_type warning", "max_queued_messages 10000",
                     # without it Nagle + delayed ACKs add ~40 ms when a device sends status then reply
                     "set_tcp_nodelay true"]
            if os.geteuid() == 0:  # else mosquitto drops to user "mosquitto", who cannot read our temp dir
                lines.append("user root")
            if self._users:
                pw = tmp / "passwd"
                pw.write_text("")
                for name, password in self._users.items():
                    subprocess.run(["mosquitto_passwd", "-b", str(pw), name, password], check=True,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                lines += ["allow_anonymous false", f"password_file {pw}"]
            else:
                lines.append("allow_anonymous true")
            conf.write_text("\n".join(lines) + "\n")
            log = open(tmp / "mosquitto.log", "wb")
            self._proc = subprocess.Popen([self._executable, "-c", str(conf)], stdout=log,
                                          stderr=subprocess.STDOUT, start_new_session=True)
            log.close()
            deadline = time.monotonic() + timeout
            while time.monotonic() < deadline and self._proc.poll() is None:
                if port_open(self.host, port):
                    self.port = port
                    LOG.info("mosquitto pid %d listening on %s:%d", self._proc.pid, self.host, port)
                    return self
                time.sleep(0.05)
            err = (tmp / "mosquitto.log").read_text(errors="replace")[-500:]
            self._kill()
            if self.port:  # a fixed port that does not come up is not retried
                break
            LOG.warning("mosquitto did not start on port %d (attempt %d): %s", port, attempt + 1, err)
        self._cleanup()
        raise DeviceError(f"mosquitto did not start on {self.host}:{self.port or 'a free port'}: {err.strip()}")

    def stop(self) -> None:
        self._kill()
        self._cleanup()

    def _kill(self) -> None:
        proc, self._proc = self._proc, None
        if proc is None or proc.poll() is not None:
            return
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)

    def _cleanup(self) -> None:
        if self._tmp is not None:
            shutil.rmtree(self._tmp.name, ignore_errors=True)
            self._tmp = None

    def __enter__(self) -> "MosquittoBroker":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()
