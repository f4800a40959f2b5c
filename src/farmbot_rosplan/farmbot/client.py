"""FarmbotClient: one long-lived paho-mqtt connection to a FarmBot (real or simulated).

- ONE connection, kept alive; paho reconnects with exponential back-off
  (``reconnect_min`` .. ``reconnect_max`` s) and ``on_connect`` re-subscribes,
  so a broker's login rate limit is never hit by per-command connections.
- Requests carry a uuid4 label; replies on ``bot/<device>/from_device`` are
  matched by label (the topic also carries replies to other clients).
- Every request has a timeout: some failures get no reply at all (unknown
  command kinds, FarmBot OS #1496), so silence becomes a ``DeviceError``.
- A status cache fed by ``bot/<device>/status``; ``read_status()`` asks for a
  fresh one; ``read_pin()`` returns the value from the next status or log.
- The device's health is watched, as FarmBot OS gives it: a ping every
  ``ping_interval`` s (``bot/<device>/ping/<ts>`` -> ``pong/<ts>``, answered even
  during a move) and ``informational_settings.uptime`` in its status. A device that
  answered pings and then answers none for ``silence_limit`` s (hung, frozen, off the
  network), or whose uptime goes back (it rebooted: the requests it had are gone),
  fails the requests in flight at once with the reason, instead of at their timeouts;
  ``reboots`` counts the reboots seen and ``wait_responsive`` waits for it to be back.
- Replies are taken only from the device's own ``from_device`` topic (the farm's
  broker lets only the device publish there: sim/broker.py farm_acl), only for a
  label this client sent and still waits for, and only once.

Two ways to connect: ``BrokerConfig(host, port, device, username, password)``
for a local broker, or ``BrokerConfig.from_token(fetch_token(...))`` for a real
FarmBot account (see ``farmbot_rosplan.farmbot.account``).
"""
from __future__ import annotations

import collections
import json
import logging
import math
import socket
import ssl
import threading
import time
import uuid
from dataclasses import dataclass, field
from typing import Any, Deque, Dict, List, Optional, Tuple

import paho.mqtt.client as mqtt

from farmbot_rosplan.errors import (CONNECTION_LOST, NO_REPLY, NOT_CONNECTED, NOT_PUBLISHED, DeviceError, InputError,
                                    clip)
from farmbot_rosplan.farmbot import celery
from farmbot_rosplan.farmbot.celery import Reply
from farmbot_rosplan.farmbot.constants import MQTT_PORT, MQTT_TLS_PORT, bot_topic

LOG = logging.getLogger(__name__)


@dataclass(frozen=True)
class BrokerConfig:
    """Where the device's broker is and how to log in. The password never
    appears in ``repr`` (or in any message this package writes)."""

    host: str = "127.0.0.1"
    port: int = MQTT_PORT
    device: str = "device_1"
    username: Optional[str] = None
    password: Optional[str] = field(default=None, repr=False)
    tls: bool = False
    keepalive: int = 60

    def __post_init__(self) -> None:
        if not self.device or "/" in self.device or "#" in self.device or "+" in self.device:
            raise InputError(f"bad FarmBot device id {self.device!r}", "BrokerConfig.device")
        if not 0 < int(self.port) < 65536:
            raise InputError(f"bad broker port {self.port!r}", "BrokerConfig.port")

    @classmethod
    def from_token(cls, token) -> "BrokerConfig":
        """A real account: username = device id, password = the JWT; TLS on
        8883 when ``mqtt_ws`` starts with ``wss:``, else plain 1883."""
        tls = str(token.mqtt_ws or "").startswith("wss:")
        return cls(host=token.mqtt, port=MQTT_TLS_PORT if tls else MQTT_PORT, device=token.bot,
                   username=token.bot, password=token.encoded, tls=tls)


@dataclass(frozen=True)
class WeedPoint:
    x: float
    y: float
    radius: float
    id: Optional[int] = None
    pointer_type: str = "Weed"


class _Pending:
    __slots__ = ("label", "kinds", "event", "reply", "sent_at", "lost")

    def __init__(self, label: str, kinds: Tuple[str, ...]):
        self.label, self.kinds = label, kinds
        self.event = threading.Event()
        self.reply: Optional[Reply] = None
        self.sent_at = time.monotonic()
        self.lost = ""          # why the device will never answer it (device health), or ""


class PendingRequest:
    """A request in flight; ``wait()`` returns the reply or raises DeviceError."""

    def __init__(self, client: "FarmbotClient", pending: _Pending, timeout: float):
        self._client, self._pending, self.timeout = client, pending, timeout

    @property
    def label(self) -> str:
        return self._pending.label

    def done(self) -> bool:
        return self._pending.event.is_set()

    def wait(self, timeout: Optional[float] = None) -> Reply:
        return self._client._await(self._pending, self.timeout if timeout is None else timeout)


class FarmbotClient:
    """Client of one FarmBot device. ``connect()`` once, use, ``close()``."""

    def __init__(self, config: BrokerConfig, request_timeout: float = 30.0,
                 reconnect_min: float = 1.0, reconnect_max: float = 60.0, client_id: Optional[str] = None,
                 ping_interval: float = 2.0, silence_limit: float = 10.0):
        self.config = config
        self.request_timeout = float(request_timeout)
        self.ping_interval, self.silence_limit = float(ping_interval), float(silence_limit)
        self._last_pong: Optional[float] = None     # monotonic time of the last pong (None: never answered)
        self._uptime: Optional[float] = None        # the device's informational_settings.uptime, last seen
        self.reboots = 0                            # reboots seen (uptime went back)
        self.last_reboot = ""                       # what the last one looked like
        self._watch: Optional[threading.Thread] = None
        self._cond = threading.Condition()
        self._pending: Dict[str, _Pending] = {}
        self._status: Optional[dict] = None
        self._status_seq = 0
        self._logs: Deque[Tuple[int, dict]] = collections.deque(maxlen=500)
        self._log_seq = 0
        self._pongs: Dict[str, float] = {}
        self._connected = False
        self._connect_error = ""
        self._closed = False
        self._dropped = DropLog(LOG)
        self._client = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2,
                                   client_id=client_id or f"farmbot-rosplan-{uuid.uuid4().hex[:12]}")
        if config.username is not None:
            self._client.username_pw_set(config.username, config.password)
        if config.tls:
            self._client.tls_set(cert_reqs=ssl.CERT_REQUIRED)
        self._client.reconnect_delay_set(min_delay=max(1, int(reconnect_min)), max_delay=int(reconnect_max))
        self._client.on_connect = self._on_connect
        self._client.on_disconnect = self._on_disconnect
        self._client.on_message = self._on_message
        self._client.on_socket_open = no_delay

    def __repr__(self) -> str:
        return f"FarmbotClient({self.config!r}, connected={self._connected})"

    @property
    def topic(self) -> str:
        return bot_topic(self.config.device)

    @property
    def connected(self) -> bool:
        return self._connected

    # --- connection ---------------------------------------------------------------
    def connect(self, timeout: float = 15.0) -> "FarmbotClient":
        """Open the one connection (paho keeps it and reconnects); raises
        DeviceError when the broker does not accept it within ``timeout``.
        Calling it again on a connected client does nothing."""
        if self._connected:
            return self
        self._client.connect_async(self.config.host, self.config.port, keepalive=self.config.keepalive)
        self._client.loop_start()
        if self.ping_interval > 0 and self._watch is None:
            self._watch = threading.Thread(target=self._watch_health, name=f"{self.config.device}-health",
                                           daemon=True)
            self._watch.start()
        deadline = time.monotonic() + timeout
        with self._cond:
            while not self._connected and time.monotonic() < deadline:
                self._cond.wait(min(0.5, max(0.0, deadline - time.monotonic())))
            if not self._connected:
                reason = self._connect_error or "no answer"
        if not self._connected:
            self.close()
            raise DeviceError(f"could not connect to the FarmBot broker {self.config.host}:{self.config.port} "
                              f"as {self.config.device} within {timeout:g} s: {reason}")
        return self

    def close(self) -> None:
        self._closed = True
        with self._cond:
            self._cond.notify_all()     # the health watch ends
        try:
            self._client.disconnect()
        finally:
            self._client.loop_stop()
        with self._cond:
            self._fail_pending("client closed")

    def __enter__(self) -> "FarmbotClient":
        return self.connect()

    def __exit__(self, *exc) -> None:
        self.close()

    def _on_connect(self, client, _userdata, _flags, reason_code, _props=None) -> None:
        if reason_code.is_failure:
            with self._cond:
                self._connect_error = f"broker refused the login ({reason_code})"
                self._cond.notify_all()
            LOG.error("FarmBot broker refused the connection: %s", reason_code)
            return
        t = self.topic
        client.subscribe([(f"{t}/from_device", 0), (f"{t}/status", 0), (f"{t}/logs", 0), (f"{t}/pong/#", 0)])
        with self._cond:
            self._connected = True
            if self._last_pong is not None:     # our own outage is not the device's silence
                self._last_pong = time.monotonic()
            self._cond.notify_all()
        LOG.info("connected to the FarmBot broker %s:%d as %s", self.config.host, self.config.port,
                 self.config.device)

    def _on_disconnect(self, _client, _userdata, _flags, reason_code, _props=None) -> None:
        with self._cond:
            self._connected = False
            # QoS 0: replies sent while we are away are lost, so fail now
            # rather than waiting for the timeout.
            self._fail_pending(f"{CONNECTION_LOST} ({reason_code})")
        if not self._closed:
            LOG.warning("FarmBot broker connection lost (%s); reconnecting with back-off", reason_code)

    def _fail_pending(self, why: str) -> None:
        for p in self._pending.values():
            if not p.event.is_set():
                p.reply = Reply(p.label, False, why)
                p.event.set()
        self._pending.clear()
        self._cond.notify_all()

    def _on_message(self, _client, _userdata, msg) -> None:
        # paho's network thread runs this: an exception here kills the thread
        # and the client goes deaf for good, so a message of any shape on any
        # topic is dropped (and logged, rate-limited), never raised.
        try:
            self._handle_message(msg)
        except Exception as err:  # noqa: BLE001 - see above
            self._dropped.note(msg.topic, f"{type(err).__name__}: {clip(err)}")

    def _handle_message(self, msg) -> None:
        t = self.topic
        if msg.topic == f"{t}/from_device":
            reply = celery.parse_reply(msg.payload)
            if reply is None:
                if not _is_other_traffic(msg.payload):
                    self._dropped.note(msg.topic, "not a well-formed rpc_ok/rpc_error")
                return
            with self._cond:
                p = self._pending.pop(reply.label, None)
                if p is not None:   # else: a reply to another client
                    p.reply = reply
                    p.event.set()
                    self._cond.notify_all()
        elif msg.topic == f"{t}/status":
            tree = _json(msg.payload)
            if not isinstance(tree, dict):
                self._dropped.note(msg.topic, "not a JSON object")
                return
            with self._cond:
                self._status = tree
                self._status_seq += 1
                self._note_uptime(tree)
                self._cond.notify_all()
        elif msg.topic == f"{t}/logs":
            entry = _json(msg.payload)
            if not isinstance(entry, dict):
                self._dropped.note(msg.topic, "not a JSON object")
                return
            with self._cond:
                self._log_seq += 1
                self._logs.append((self._log_seq, entry))
                self._cond.notify_all()
        elif msg.topic.startswith(f"{t}/pong/"):
            with self._cond:
                self._last_pong = time.monotonic()
                self._pongs[msg.topic.rsplit("/", 1)[1][:64]] = time.monotonic()
                while len(self._pongs) > 100:   # pongs nobody waits for must not pile up
                    self._pongs.pop(next(iter(self._pongs)))
                self._cond.notify_all()

    # --- device health ---------------------------------------------------------------
    def _note_uptime(self, tree: dict) -> None:
        """A status's uptime that went back: the device rebooted, and every request it had is gone
        (FarmBot OS keeps no queue over a reboot). Called with ``_cond`` held."""
        try:
            uptime = _finite(_dict(tree.get("informational_settings"))["uptime"])
        except (KeyError, TypeError, ValueError):
            return
        before, self._uptime = self._uptime, uptime
        if before is not None and uptime < before - 1.0:     # it only grows while the device runs
            self.reboots += 1
            self.last_reboot = f"it rebooted (uptime {before:.0f} s -> {uptime:.0f} s)"
            LOG.warning("%s %s", self.config.device, self.last_reboot)
            self._lose_pending(f"{self.last_reboot} and lost the request")

    def _lose_pending(self, why: str) -> None:
        """Every request in flight fails now with ``why`` (the device will not answer it)."""
        for p in self._pending.values():
            if not p.event.is_set():
                p.lost = why
                p.event.set()
        self._pending.clear()
        self._cond.notify_all()

    def _watch_health(self) -> None:
        """A ping every ping_interval s; requests in flight fail once a device that answered
        pings has answered none for silence_limit s."""
        n = 0
        while not self._closed:
            if self._connected:
                n += 1
                self._client.publish(f"{self.topic}/ping/hb{n}-{uuid.uuid4().hex[:6]}", "", qos=0)
            with self._cond:
                self._cond.wait(self.ping_interval)
                if self._closed:
                    return
                self._pongs = {k: v for k, v in self._pongs.items() if not k.startswith("hb")}
                silent = time.monotonic() - self._last_pong if self._last_pong is not None else 0.0
                if self._connected and self._pending and silent > self.silence_limit:
                    LOG.warning("%s has answered no ping for %.0f s: failing %d request(s) in flight",
                                self.config.device, silent, len(self._pending))
                    self._lose_pending(f"it has answered no ping for {silent:.0f} s (hung, frozen or off "
                                       f"the network)")

    @property
    def silent_for(self) -> Optional[float]:
        """Seconds since the device last answered a ping (None: it never has)."""
        with self._cond:
            return time.monotonic() - self._last_pong if self._last_pong is not None else None

    def wait_responsive(self, timeout: float) -> float:
        """Waits until the device answers a ping and reports itself idle (not busy with work it had
        before); returns the seconds waited. DeviceError when it is not back within ``timeout``."""
        start = time.monotonic()
        deadline = start + timeout
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise DeviceError(f"{self.config.device} {NO_REPLY} ping or read_status: not back within "
                                  f"{timeout:g} s")
            try:
                if self._connected:
                    self.ping(timeout=min(2.0, left))
                    status = self.read_status(timeout=min(5.0, max(0.5, left)))
                    if not _dict(status.get("informational_settings")).get("busy"):
                        return time.monotonic() - start
            except DeviceError:
                pass
            time.sleep(min(0.5, max(0.0, deadline - time.monotonic())))

    # --- requests ------------------------------------------------------------------
    def submit(self, *commands: Dict[str, Any], timeout: Optional[float] = None,
               priority: int = celery.NORMAL_PRIORITY) -> PendingRequest:
        """Send one rpc_request (its body runs in order on the device) without waiting."""
        request = celery.rpc_request(*commands, priority=priority)
        label = request["args"]["label"]
        pending = _Pending(label, celery.command_kinds(request))
        with self._cond:
            if not self._connected:
                raise DeviceError(f"{NOT_CONNECTED} {self.config.host}:{self.config.port}; "
                                  f"{'/'.join(pending.kinds)} not sent")
            self._pending[label] = pending
        info = self._client.publish(f"{self.topic}/from_clients", json.dumps(request), qos=0)
        if info.rc != mqtt.MQTT_ERR_SUCCESS:
            with self._cond:
                self._pending.pop(label, None)
            raise DeviceError(f"{NOT_PUBLISHED} {'/'.join(pending.kinds)} to {self.config.device}: "
                              f"{mqtt.error_string(info.rc)}")
        return PendingRequest(self, pending, self.request_timeout if timeout is None else timeout)

    def request(self, *commands: Dict[str, Any], timeout: Optional[float] = None,
                priority: int = celery.NORMAL_PRIORITY) -> Reply:
        """Send and wait for ``rpc_ok``; ``rpc_error``, silence for ``timeout``
        seconds or a lost connection raise DeviceError with the reason."""
        return self.submit(*commands, timeout=timeout, priority=priority).wait()

    def _await(self, pending: _Pending, timeout: float) -> Reply:
        what = "/".join(pending.kinds)
        if not pending.event.wait(timeout):
            with self._cond:
                self._pending.pop(pending.label, None)
            raise DeviceError(f"{self.config.device} {NO_REPLY} {what} within {timeout:g} s "
                              f"(label {pending.label})")
        if pending.lost:
            raise DeviceError(f"{self.config.device} {NO_REPLY} {what}: {pending.lost} (label {pending.label})")
        reply = pending.reply
        assert reply is not None
        if not reply.ok:
            raise DeviceError(f"{self.config.device} refused {what}: {reply.message}")
        return reply

    # --- state -----------------------------------------------------------------------
    def status(self) -> Optional[dict]:
        """The last state tree received (None before the first)."""
        with self._cond:
            return json.loads(json.dumps(self._status)) if self._status is not None else None

    def read_status(self, timeout: Optional[float] = None) -> dict:
        """Ask for the state tree and return the first one that arrives after asking."""
        timeout = self.request_timeout if timeout is None else timeout
        with self._cond:
            seq = self._status_seq
        self.request(celery.read_status(), timeout=timeout)
        return self._wait_status_after(seq, timeout)

    def _wait_status_after(self, seq: int, timeout: float) -> dict:
        deadline = time.monotonic() + timeout
        with self._cond:
            while self._status_seq <= seq:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise DeviceError(f"{self.config.device} sent no status within {timeout:g} s")
                self._cond.wait(left)
            return json.loads(json.dumps(self._status))

    def position(self, timeout: Optional[float] = None) -> Tuple[float, float, float]:
        """Where the gantry is now (asks: a cached status may predate the last rpc_ok)."""
        tree = self.read_status(timeout)
        p = _dict(_dict(tree.get("location_data")).get("position"))
        try:
            return (_finite(p["x"]), _finite(p["y"]), _finite(p["z"]))
        except (KeyError, TypeError, ValueError):
            raise DeviceError(f"{self.config.device} sent a status without a valid location_data.position: "
                              f"{clip(json.dumps(p))}") from None

    def pin_value(self, pin: int) -> Optional[float]:
        """The cached value of ``pin`` (stale until a read_pin: use read_pin)."""
        tree = self.status()
        try:
            return _finite(tree["pins"][str(pin)]["value"]) if tree else None
        except (KeyError, TypeError, ValueError):
            return None

    # --- commands --------------------------------------------------------------------
    def move_absolute(self, x: float, y: float, z: float, speed: int = 100, timeout: Optional[float] = None) -> None:
        self.request(celery.move_absolute(x, y, z, speed), timeout=timeout)

    def find_home(self, axis: str = "all", speed: int = 100, timeout: Optional[float] = None) -> None:
        self.request(celery.find_home(axis, speed), timeout=timeout)

    def write_pin(self, pin: int, value: float, mode: int = celery.DIGITAL, timeout: Optional[float] = None) -> None:
        self.request(celery.write_pin(pin, value, mode), timeout=timeout)

    def read_pin(self, pin: int, mode: int = celery.DIGITAL, timeout: Optional[float] = None) -> float:
        """Read a pin on the device: the value from the "Pin N is V" log line
        or, failing that, from a status that arrives after the rpc_ok (status
        and rpc_ok may come in either order; cached values are stale)."""
        timeout = self.request_timeout if timeout is None else timeout
        with self._cond:
            log_seq = self._log_seq
        self.request(celery.read_pin(pin, mode), timeout=timeout)
        with self._cond:
            status_seq = self._status_seq
        deadline = time.monotonic() + timeout
        prefix = f"Pin {pin} is "
        with self._cond:
            while True:
                for seq, entry in self._logs:
                    if seq > log_seq and str(entry.get("message", "")).startswith(prefix):
                        meta = _dict(entry.get("meta"))
                        words = str(entry["message"])[len(prefix):].split()
                        try:
                            return _finite(meta["pin_value"] if "pin_value" in meta else words[0])
                        except (IndexError, TypeError, ValueError):
                            pass        # a malformed log line: the status may still carry the value
                if self._status_seq > status_seq:
                    try:
                        return _finite(self._status["pins"][str(pin)]["value"])
                    except (KeyError, TypeError, ValueError):
                        pass
                left = deadline - time.monotonic()
                if left <= 0:
                    raise DeviceError(f"{self.config.device} acknowledged read_pin {pin} but sent no value "
                                      f"within {timeout:g} s")
                self._cond.wait(left)

    def wait(self, milliseconds: float, timeout: Optional[float] = None) -> None:
        self.request(celery.wait(milliseconds), timeout=timeout)

    def mount_tool(self, display_name: str, timeout: Optional[float] = None) -> None:
        self.request(celery.mount_tool(display_name), timeout=timeout)

    def dismount_tool(self, timeout: Optional[float] = None) -> None:
        self.request(celery.dismount_tool(), timeout=timeout)

    def take_photo(self, timeout: Optional[float] = None) -> None:
        self.request(celery.take_photo(), timeout=timeout)

    def detect_weeds(self, timeout: Optional[float] = None) -> Tuple[WeedPoint, ...]:
        """Run plant-detection at the gantry's position; the weed points come
        from the detector's log line (or the status's ``sim.detected_weeds``)."""
        timeout = self.request_timeout if timeout is None else timeout
        with self._cond:
            log_seq = self._log_seq
        self.request(celery.plant_detection(), timeout=timeout)
        with self._cond:
            status_seq = self._status_seq
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                for seq, entry in self._logs:
                    meta = _dict(entry.get("meta"))
                    if seq > log_seq and isinstance(meta.get("weeds"), list):
                        return _weed_points(meta["weeds"])
                if self._status_seq > status_seq:
                    weeds = _dict(_dict(self._status).get("sim")).get("detected_weeds")
                    if isinstance(weeds, list):
                        return _weed_points(weeds)
                left = deadline - time.monotonic()
                if left <= 0:
                    raise DeviceError(f"{self.config.device} ran plant-detection but reported no weed points "
                                      f"within {timeout:g} s")
                self._cond.wait(left)

    def emergency_lock(self, timeout: Optional[float] = None) -> None:
        self.request(celery.emergency_lock(), timeout=timeout, priority=celery.EMERGENCY_PRIORITY)

    def emergency_unlock(self, timeout: Optional[float] = None) -> None:
        self.request(celery.emergency_unlock(), timeout=timeout, priority=celery.EMERGENCY_PRIORITY)

    def send_message(self, message: str, message_type: str = "info", timeout: Optional[float] = None) -> None:
        self.request(celery.send_message(message, message_type), timeout=timeout)

    def ping(self, timeout: float = 5.0) -> float:
        """Round trip (s) of ping/<ts> -> pong/<ts>."""
        ts = str(int(time.time() * 1000)) + uuid.uuid4().hex[:6]
        start = time.monotonic()
        self._client.publish(f"{self.topic}/ping/{ts}", ts, qos=0)
        deadline = start + timeout
        with self._cond:
            while ts not in self._pongs:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise DeviceError(f"{self.config.device} did not answer ping within {timeout:g} s")
                self._cond.wait(left)
            return self._pongs.pop(ts) - start

    def logs_since(self, seq: int = 0) -> List[dict]:
        with self._cond:
            return [e for s, e in self._logs if s > seq]

    @property
    def log_seq(self) -> int:
        with self._cond:
            return self._log_seq


def no_delay(_client, _userdata, sock) -> None:
    """paho's ``on_socket_open``: turn Nagle off. paho leaves it on, which delays back-to-back small
    messages (a request after a request, a reply after a status) by a delayed ACK (~40 ms)."""
    try:
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    except (OSError, AttributeError):
        pass


def _weed_points(items) -> Tuple[WeedPoint, ...]:
    out = []
    for item in items:
        if isinstance(item, dict) and item.get("pointer_type", "Weed") == "Weed":
            try:
                out.append(WeedPoint(_finite(item["x"]), _finite(item["y"]), _finite(item.get("radius", 0.0)),
                                     int(item["id"]) if item.get("id") is not None else None))
            except (KeyError, TypeError, ValueError, OverflowError):
                LOG.warning("ignored a malformed weed point %s", clip(item))
    return tuple(out)


def _json(payload: bytes) -> Any:
    """The JSON value in ``payload``, or None when it is not JSON (any payload, never raises)."""
    try:
        return json.loads(payload)
    except (ValueError, UnicodeDecodeError, RecursionError, TypeError):
        return None


def _is_other_traffic(payload: bytes) -> bool:
    """True for well-formed messages that are not replies (sync, other kinds) on from_device."""
    msg = _json(payload)
    return isinstance(msg, dict) and msg.get("kind") not in ("rpc_ok", "rpc_error")


def _dict(value: Any) -> dict:
    return value if isinstance(value, dict) else {}


def _finite(value: Any) -> float:
    """A device number: bools, NaN and infinities are refused with ValueError."""
    if isinstance(value, bool):
        raise ValueError(f"not a number: {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"not a finite number: {value!r}")
    return number


class DropLog:
    """Rate-limited warnings about dropped messages: the first on a topic at
    once, then at most one line per ``interval`` s with the count dropped
    since (10,000 garbage messages must not become 10,000 log lines)."""

    def __init__(self, log: logging.Logger, interval: float = 10.0):
        self._log, self._interval = log, interval
        self._lock = threading.Lock()
        self._last: Dict[str, float] = {}
        self._count: Dict[str, int] = {}
        self.total = 0

    def note(self, topic: str, why: str) -> None:
        topic = clip(topic, 120)
        now = time.monotonic()
        with self._lock:
            self.total += 1
            self._count[topic] = self._count.get(topic, 0) + 1
            last = self._last.get(topic)
            if last is not None and now - last < self._interval:
                return
            if len(self._last) > 1000:       # topics are client-chosen: bound the table
                self._last.clear()
                self._count.clear()
            count = self._count.pop(topic, 1)
            self._last[topic] = now
        self._log.warning("dropped %d malformed message(s) on %s (last: %s)", count, topic, why)
