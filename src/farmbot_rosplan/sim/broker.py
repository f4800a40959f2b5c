"""A private mosquitto broker on loopback: generated config in a temp dir,
started and stopped by PID. Used by tests, benchmarks and the mqtt_broker node."""
from __future__ import annotations

import logging
import os
import pwd
import secrets
import shutil
import signal
import socket
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Optional, Tuple

from farmbot_rosplan.errors import DeviceError
from farmbot_rosplan.farmbot.constants import CLIENT_ROLE, DEVICE_ROLE, VIEW_ROLE
from farmbot_rosplan.procs import free_port, stop_process_group

LOG = logging.getLogger(__name__)
MOSQUITTO = "/usr/sbin/mosquitto"


def port_open(host: str, port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.settimeout(0.5)
        return s.connect_ex((host, port)) == 0


class MosquittoBroker:
    """``start()`` runs mosquitto on ``host:port`` (port 0 = a free one) and
    waits until it accepts connections; ``stop()`` terminates that PID.

    With ``users`` ({name: password}) anonymous logins are refused and a
    password file is generated with ``mosquitto_passwd -U`` (it hashes a
    plain-text file: no password is ever in a command line, which ``ps``
    shows to every user). Started as root, mosquitto drops to ``run_as``
    (its own user): the temp dir is handed to that user, not run as root.
    ``acl``: the text of a mosquitto ACL file (with ``users``; ``farm_acl()``).
    """

    def __init__(self, port: int = 0, host: str = "127.0.0.1", users: Optional[dict] = None,
                 executable: str = MOSQUITTO, run_as: str = "mosquitto", acl: str = ""):
        self.host = host
        self._run_as = run_as
        self.port = port
        self._users = dict(users or {})
        self._acl = acl
        if acl and not self._users:
            raise DeviceError("a broker ACL needs users (anonymous clients would bypass it)")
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
            owner = _unprivileged(self._run_as)
            if owner is not None:
                lines.append(f"user {self._run_as}")   # mosquitto drops root after binding
            if self._users:
                pw = tmp / "passwd"
                _write_private(pw, "".join(f"{_user_name(n)}:{_password(p)}\n" for n, p in self._users.items()))
                done = subprocess.run(["mosquitto_passwd", "-U", str(pw)], stdout=subprocess.DEVNULL,
                                      stderr=subprocess.PIPE, text=True)
                if done.returncode != 0:
                    self._cleanup()
                    raise DeviceError(f"mosquitto_passwd -U failed: {done.stderr.strip()[-300:]}")
                os.chmod(pw, 0o600)
                lines += ["allow_anonymous false", f"password_file {pw}"]
                if self._acl:
                    acl = tmp / "acl"
                    _write_private(acl, self._acl)
                    lines.append(f"acl_file {acl}")
            else:
                lines.append("allow_anonymous true")
            conf.write_text("\n".join(lines) + "\n")
            if owner is not None:      # the dropped user reads the password file after the drop
                for path in (tmp, *tmp.iterdir()):
                    os.chown(path, *owner)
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
        if proc is not None:
            stop_process_group(proc, signal.SIGTERM, timeout=10, kill_timeout=10)

    def _cleanup(self) -> None:
        if self._tmp is not None:
            shutil.rmtree(self._tmp.name, ignore_errors=True)
            self._tmp = None

    def __enter__(self) -> "MosquittoBroker":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()


def farm_users() -> dict:
    """Per-run passwords for the farm's three parties (constants.BROKER_ROLES), 32 random bytes each."""
    return {role: secrets.token_urlsafe(32) for role in (DEVICE_ROLE, CLIENT_ROLE, VIEW_ROLE)}


def farm_acl() -> str:
    """Topic rights in the spirit of FarmBot's broker: the device alone answers and reports
    (from_device, status, logs, pong), the client alone commands (from_clients, ping), the view
    reads. Any device id (``+``): several FarmBots may share one broker (docs/multi_farmbot.md)."""
    device = ["from_device", "status", "logs", "pong/#", "sim_clock", "sim_garden/#"]
    client = ["from_clients", "ping/#", "sim_garden_get/#"]
    rules = {DEVICE_ROLE: [("write", t) for t in device] + [("read", t) for t in client],
             CLIENT_ROLE: [("write", t) for t in client] + [("read", t) for t in device],
             VIEW_ROLE: [("read", t) for t in ("status", "logs", "from_device", "sim_clock")]}
    lines = []
    for user, rights in rules.items():
        lines.append(f"user {user}")
        lines += [f"topic {how} bot/+/{topic}" for how, topic in rights]
        lines.append("")
    return "\n".join(lines)


def _unprivileged(user: str) -> Optional[Tuple[int, int]]:
    """(uid, gid) of ``user`` when this process is root (mosquitto must drop to it); None otherwise."""
    if os.geteuid() != 0:
        return None        # mosquitto runs as this (unprivileged) user and reads our temp dir
    try:
        entry = pwd.getpwnam(user)
    except KeyError:
        raise DeviceError(f"no system user {user!r} for mosquitto to drop root to "
                          "(the Debian package mosquitto creates it)") from None
    return entry.pw_uid, entry.pw_gid


def _write_private(path: Path, text: str) -> None:
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write(text)


def _user_name(name: object) -> str:
    if not isinstance(name, str) or not name or any(c in name for c in ":\n\r"):
        raise DeviceError("a broker user name must be a non-empty string without ':' or line breaks")
    return name


def _password(password: object) -> str:
    if not isinstance(password, str) or not password or any(c in password for c in "\n\r"):
        raise DeviceError("a broker password must be a non-empty string on one line")
    return password
