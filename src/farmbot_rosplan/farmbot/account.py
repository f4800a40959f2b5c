"""Logging in to a real FarmBot account (the web API), and where credentials come from.

``fetch_token(email, password)`` POSTs ``{"user": {"email", "password"}}`` to
``<server>/api/tokens`` and returns the broker host, device id and JWT.
Credentials come from the environment, never from a launch file:

- ``FARMBOT_TOKEN``: a JWT from an earlier login (its claims carry bot, mqtt, mqtt_ws);
- ``FARMBOT_EMAIL`` + ``FARMBOT_PASSWORD``;
- ``FARMBOT_CREDENTIALS``: path of a JSON file (outside the repository) with
  ``{"token": …}`` or ``{"email": …, "password": …}``;
- ``FARMBOT_SERVER``: the web app (default https://my.farm.bot).

Secrets never appear in logs, exceptions or ``repr``. roslaunch writes every
process's whole environment into its log: ``farm_launch`` (``CredentialPipe``)
takes the secret variables out of the environment before roslaunch starts and
hands them to the node through a private Unix socket named by
``FARMBOT_CREDENTIALS`` (memory only: nothing of the secret is written to any
file); farm.launch
blanks the secret variables for every node.
"""
from __future__ import annotations

import base64
import json
import os
import shutil
import socket
import stat
import tempfile
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Mapping, Optional, Tuple

from farmbot_rosplan.errors import DeviceError

DEFAULT_SERVER = "https://my.farm.bot"
#: The environment variables that carry secrets (farm.launch blanks each for every node).
SECRET_VARIABLES = ("FARMBOT_TOKEN", "FARMBOT_EMAIL", "FARMBOT_PASSWORD", "FARMBOT_MQTT_PASSWORD")


class AccountError(DeviceError):
    """The FarmBot web API refused or could not be reached; or no credentials."""


@dataclass(frozen=True)
class FarmbotToken:
    bot: str                                   # device id, e.g. device_456
    mqtt: str                                  # broker host
    mqtt_ws: str = ""
    expires: Optional[int] = None
    encoded: str = field(default="", repr=False)


@dataclass(frozen=True)
class Credentials:
    email: Optional[str] = None
    password: Optional[str] = field(default=None, repr=False)
    token: Optional[str] = field(default=None, repr=False)
    server: str = DEFAULT_SERVER


def fetch_token(email: str, password: str, server: str = DEFAULT_SERVER, timeout: float = 15.0) -> FarmbotToken:
    import requests  # only a real-account login needs it

    url = server.rstrip("/") + "/api/tokens"
    try:
        r = requests.post(url, json={"user": {"email": email, "password": password}}, timeout=timeout)
    except requests.RequestException as err:
        raise AccountError(f"{url}: cannot reach the FarmBot web API ({type(err).__name__})") from None
    if r.status_code == 422:
        raise AccountError(f"{url}: the FarmBot web API refused the login (HTTP 422: bad email or password)")
    if r.status_code >= 400:
        raise AccountError(f"{url}: the FarmBot web API answered HTTP {r.status_code}")
    try:
        tok = r.json()["token"]
        return _token(tok["unencoded"], tok["encoded"])
    except (ValueError, KeyError, TypeError):
        raise AccountError(f"{url}: unexpected reply (no token.unencoded.bot/mqtt or token.encoded)") from None


def token_from_jwt(encoded: str) -> FarmbotToken:
    """Read bot/mqtt/mqtt_ws from a JWT's claims (not verified: the broker does that)."""
    try:
        payload = encoded.split(".")[1]
        claims = json.loads(base64.urlsafe_b64decode(payload + "=" * (-len(payload) % 4)))
        return _token(claims, encoded)
    except (IndexError, ValueError, KeyError, TypeError):
        raise AccountError("FARMBOT_TOKEN is not a FarmBot JWT (no bot/mqtt claims)") from None


def _token(unencoded: Mapping, encoded: str) -> FarmbotToken:
    return FarmbotToken(bot=str(unencoded["bot"]), mqtt=str(unencoded["mqtt"]),
                        mqtt_ws=str(unencoded.get("mqtt_ws", "")), expires=unencoded.get("exp"),
                        encoded=str(encoded))


def credentials_from_env(environ: Optional[Mapping[str, str]] = None) -> Credentials:
    env = os.environ if environ is None else environ
    server = env.get("FARMBOT_SERVER", DEFAULT_SERVER)
    if env.get("FARMBOT_TOKEN"):
        return Credentials(token=env["FARMBOT_TOKEN"], server=server)
    if env.get("FARMBOT_EMAIL") and env.get("FARMBOT_PASSWORD"):
        return Credentials(email=env["FARMBOT_EMAIL"], password=env["FARMBOT_PASSWORD"], server=server)
    path = env.get("FARMBOT_CREDENTIALS")
    if path:
        from farmbot_rosplan.paths import PACKAGE_ROOT
        resolved = Path(path).expanduser().resolve()
        if resolved == PACKAGE_ROOT.resolve() or PACKAGE_ROOT.resolve() in resolved.parents:
            raise AccountError(f"{path}: FarmBot credentials must live outside the repository")
        try:
            data = json.loads(_read_credentials(path))   # a file, or CredentialPipe's socket
        except (OSError, ValueError) as err:
            raise AccountError(f"{path}: cannot read FarmBot credentials ({type(err).__name__})") from None
        if not isinstance(data, dict):
            raise AccountError(f"{path}: expected a JSON object with token or email and password")
        server = str(data.get("server", server))
        if data.get("token"):
            return Credentials(token=str(data["token"]), server=server)
        if data.get("email") and data.get("password"):
            return Credentials(email=str(data["email"]), password=str(data["password"]), server=server)
        raise AccountError(f"{path}: expected a JSON object with token or email and password")
    raise AccountError("no FarmBot credentials: set FARMBOT_TOKEN, or FARMBOT_EMAIL and FARMBOT_PASSWORD, "
                       "and start with farm_launch (roslaunch would log them; farm.launch blanks them), "
                       "or set FARMBOT_CREDENTIALS (a JSON file outside the repository)")


def login(credentials: Credentials, timeout: float = 15.0) -> FarmbotToken:
    if credentials.token:
        return token_from_jwt(credentials.token)
    return fetch_token(credentials.email or "", credentials.password or "", credentials.server, timeout)


class CredentialPipe:
    """Secrets out of the environment, into a private socket, for the processes roslaunch starts.

    ``with CredentialPipe(os.environ) as env: subprocess.run(argv, env=env)``:
    ``env`` has no SECRET_VARIABLES; when the environment had credentials,
    ``FARMBOT_CREDENTIALS`` names a Unix socket in a private (0700) temp dir, and
    a thread sends the credentials' JSON to each process that connects (socket
    data stays in memory: nothing reaches a disk). The directory goes when the
    block ends. ``FARMBOT_MQTT_PASSWORD`` goes the same way, as ``mqtt_password``.
    """

    def __init__(self, environ: Mapping[str, str]):
        self._environ = dict(environ)
        self._socket: Optional["SecretSocket"] = None

    def __enter__(self) -> Dict[str, str]:
        env = {k: v for k, v in self._environ.items() if k not in SECRET_VARIABLES}
        secrets = {}
        if self._environ.get("FARMBOT_TOKEN"):
            secrets["token"] = self._environ["FARMBOT_TOKEN"]
        elif self._environ.get("FARMBOT_EMAIL") and self._environ.get("FARMBOT_PASSWORD"):
            secrets.update(email=self._environ["FARMBOT_EMAIL"], password=self._environ["FARMBOT_PASSWORD"])
        if self._environ.get("FARMBOT_MQTT_PASSWORD"):
            secrets["mqtt_password"] = self._environ["FARMBOT_MQTT_PASSWORD"]
        if not secrets:
            return env
        if self._environ.get("FARMBOT_SERVER"):
            secrets["server"] = self._environ["FARMBOT_SERVER"]
        self._socket = SecretSocket(json.dumps(secrets).encode(), "farmbot_credentials_").open()
        env["FARMBOT_CREDENTIALS"] = self._socket.path
        return env

    def __exit__(self, *exc) -> None:
        if self._socket is not None:
            self._socket.close()
            self._socket = None


class SecretSocket:
    """A secret served, from memory, to every process that connects to a Unix socket in a
    private (0700) temp dir, socket 0600: only this user (and root) can read it, and nothing
    of it reaches a disk, a command line, a parameter or a log. ``path`` names it (what
    FARMBOT_CREDENTIALS or the broker's ``~credentials`` parameter carry); ``_read_credentials`` reads it."""

    def __init__(self, payload: bytes, prefix: str = "farmbot_secret_"):
        self._payload, self._prefix = payload, prefix
        self._dir: Optional[str] = None
        self._server: Optional[socket.socket] = None
        self.path = ""

    def __repr__(self) -> str:
        return f"SecretSocket({self.path!r})"

    def open(self) -> "SecretSocket":
        self._dir = tempfile.mkdtemp(prefix=self._prefix)      # 0700
        self.path = os.path.join(self._dir, "credentials.sock")
        self._server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._server.bind(self.path)
        os.chmod(self.path, 0o600)
        self._server.listen(8)
        threading.Thread(target=self._serve, args=(self._server, self._payload),
                         name="farmbot-credentials", daemon=True).start()
        return self

    @staticmethod
    def _serve(server: socket.socket, payload: bytes) -> None:
        while True:
            try:
                conn, _ = server.accept()
            except OSError:          # closed by close()
                return
            try:
                with conn:
                    conn.sendall(payload)
            except OSError:
                pass                 # that reader went away; the next one is served

    def close(self) -> None:
        if self._server is not None:
            try:
                self._server.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            self._server.close()
            self._server = None
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None

    def __enter__(self) -> "SecretSocket":
        return self.open()

    def __exit__(self, *exc) -> None:
        self.close()


def broker_login(path: str, role: str) -> Tuple[str, str]:
    """``(username, password)`` of ``role`` (constants.BROKER_ROLES) from the private broker's
    per-run credentials at ``path`` (the mqtt_broker node's SecretSocket); AccountError
    without the role's secret (never the secret itself in the message)."""
    try:
        data = json.loads(_read_credentials(path))
    except (OSError, ValueError) as err:
        raise AccountError(f"{path}: cannot read the broker's credentials ({type(err).__name__})") from None
    password = data.get(role) if isinstance(data, dict) else None
    if not isinstance(password, str) or not password:
        raise AccountError(f"{path}: the broker's credentials have no password for {role!r}")
    return role, password


def _read_credentials(path: str) -> str:
    """The text at FARMBOT_CREDENTIALS: a JSON file, or CredentialPipe's socket."""
    if stat.S_ISSOCK(os.stat(path).st_mode):
        with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as conn:
            conn.settimeout(10.0)
            conn.connect(path)
            chunks = []
            while True:
                chunk = conn.recv(65536)
                if not chunk:
                    return b"".join(chunks).decode()
                chunks.append(chunk)
    return Path(path).read_text()


def mqtt_password_from_env(environ: Optional[Mapping[str, str]] = None) -> Optional[str]:
    """The local broker's password: FARMBOT_MQTT_PASSWORD, or ``mqtt_password`` in the
    FARMBOT_CREDENTIALS file or socket (how farm_launch hands it over)."""
    env = os.environ if environ is None else environ
    if env.get("FARMBOT_MQTT_PASSWORD"):
        return env["FARMBOT_MQTT_PASSWORD"]
    path = env.get("FARMBOT_CREDENTIALS")
    if not path:
        return None
    try:
        data = json.loads(_read_credentials(path))
    except (OSError, ValueError) as err:
        raise AccountError(f"{path}: cannot read FarmBot credentials ({type(err).__name__})") from None
    value = data.get("mqtt_password") if isinstance(data, dict) else None
    return str(value) if value else None
