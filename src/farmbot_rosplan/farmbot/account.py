"""Logging in to a real FarmBot account (the web API), and where credentials come from.

``fetch_token(email, password)`` POSTs ``{"user": {"email", "password"}}`` to
``<server>/api/tokens`` and returns the broker host, device id and JWT.
Credentials come from the environment, never from a launch file:

- ``FARMBOT_TOKEN``: a JWT from an earlier login (its claims carry bot, mqtt, mqtt_ws);
- ``FARMBOT_EMAIL`` + ``FARMBOT_PASSWORD``;
- ``FARMBOT_CREDENTIALS``: path of a JSON file (outside the repository) with
  ``{"token": …}`` or ``{"email": …, "password": …}``;
- ``FARMBOT_SERVER``: the web app (default https://my.farm.bot).

Secrets never appear in logs, exceptions or ``repr``.
"""
from __future__ import annotations

import base64
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Optional

from farmbot_rosplan.errors import DeviceError

DEFAULT_SERVER = "https://my.farm.bot"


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
            data = json.loads(Path(path).read_text())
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
                       "or FARMBOT_CREDENTIALS (a JSON file)")


def login(credentials: Credentials, timeout: float = 15.0) -> FarmbotToken:
    if credentials.token:
        return token_from_jwt(credentials.token)
    return fetch_token(credentials.email or "", credentials.password or "", credentials.server, timeout)
