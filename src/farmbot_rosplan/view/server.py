"""The live view's web server (tornado): the page, ``GET /api/state`` and a WebSocket push.

It runs on its own thread with its own asyncio loop, so nothing a browser
does reaches the feeder. Every ``push_interval`` seconds, when the state's
version has changed, the whole state is serialised once and offered to every
WebSocket client; a client still busy with the previous message skips this
one (it gets the next full state, so nothing is lost but intermediate
frames), and a client stuck for ``stall_timeout`` seconds is closed. So each
client holds at most one message in memory, whatever it does.
"""
from __future__ import annotations

import asyncio
import collections
import json
import logging
import math
import socket
import threading
import time
from pathlib import Path
from typing import Any, Dict, List, Optional

import tornado.httpserver
import tornado.netutil
import tornado.web
import tornado.websocket

from .state import ViewState

LOG = logging.getLogger(__name__)
STATIC_DIR = Path(__file__).parent / "static"
RECENT_VERSIONS = 100


class _Hub:
    """The WebSocket clients and the last serialised state (touched only on the server's loop)."""

    def __init__(self, state: ViewState, stall_timeout: float, max_clients: int):
        self.state = state
        self.stall_timeout = stall_timeout
        self.max_clients = max_clients
        self.clients: Dict["StateSocket", Optional[float]] = {}   # client -> when its pending write began
        self._version = -1
        self._text = ""
        # The last few serialised versions: ``GET /api/state?version=N`` answers with the state
        # a page that shows version N was given (a script can check a page exactly).
        self.recent: "collections.OrderedDict[int, str]" = collections.OrderedDict()
        self.sent = self.skipped = self.dropped = 0
        # The large parts that change seldom, sent to a client only when they changed (_lite)
        self.client_parts: Dict["StateSocket", Dict[str, int]] = {}   # client -> the parts it has
        self._parts: Dict[str, int] = {}
        self._part_values: Dict[str, Any] = {}
        self._part_counter = 0
        self._lite = ""

    def text(self) -> str:
        """The state as JSON, serialised once per version (the whole state: ``/api/state``, a new page)."""
        version = self.state.version
        if version != self._version:
            snap = self.state.snapshot()
            self._parts = self._part_keys(snap)
            snap["parts"] = dict(self._parts)
            self._text = _dumps(snap)
            self._lite = _dumps(_lite(snap))
            self._version = version
            self.recent[version] = self._text
            while len(self.recent) > RECENT_VERSIONS:
                self.recent.popitem(last=False)
        return self._text

    def text_for(self, client: "StateSocket") -> str:
        """What to send this client: the state without the parts it already has (``_lite``), or the
        whole state when one of those has changed since its last message."""
        text = self.text()
        return self._lite if self.client_parts.get(client) == self._parts else text

    def _part_keys(self, snap) -> Dict[str, int]:
        """A number for each large part that changes seldom (LITE_PARTS), new when the part changes."""
        keys = {"actions": snap["plan"]["count"]}      # the plan's own number: its texts change with it
        for name, value in (("garden", snap["garden"]), ("program", snap["program"].get("program"))):
            last = self._part_values.get(name)
            if last is None or not (last[0] is value or last[0] == value):
                self._part_counter += 1
                last = self._part_values[name] = (value, self._part_counter)
            keys[name] = last[1]
        return keys

    def push(self, force: bool = False) -> None:
        if not self.clients:
            return
        self.state.mark_watched()
        before = self._version
        text = self.text()
        if self._version == before and not force:
            return
        now = time.monotonic()
        for client, since in list(self.clients.items()):
            if since is not None:
                if now - since > self.stall_timeout:
                    LOG.warning("farm_view: closing a WebSocket client stuck for %.0f s", now - since)
                    self.dropped += 1
                    self.clients.pop(client, None)
                    client.close(code=1008, reason="too slow")
                else:
                    self.skipped += 1
                continue
            self.send(client, now)

    def send(self, client: "StateSocket", now: float) -> None:
        text = self.text_for(client)
        try:
            future = client.write_message(text)
        except tornado.websocket.WebSocketClosedError:
            self.clients.pop(client, None)
            self.client_parts.pop(client, None)
            return
        self.client_parts[client] = dict(self._parts)
        self.sent += 1
        self.clients[client] = now
        future.add_done_callback(lambda f, c=client: self._written(c, f))

    def _written(self, client: "StateSocket", future) -> None:
        if client in self.clients:
            self.clients[client] = None
        if future.exception() is not None:
            self.clients.pop(client, None)


def _dumps(snap) -> str:
    try:
        return json.dumps(snap, separators=(",", ":"), allow_nan=False, default=_jsonable)
    except ValueError:   # NaN or inf from a bad record: the page's JSON.parse rejects them
        return json.dumps(_finite(snap), separators=(",", ":"), default=_jsonable)


def _lite(snap) -> Dict[str, Any]:
    """The state without the large parts that change seldom (the garden's layout, the program's
    definition, the plan's action texts), which a page keeps from the last whole state it was sent
    (``parts`` says which): at 1,000 plants they were 0.7 of the 1 MB pushed five times a second
    (tools/view_scale.py). The plan's statuses go as runs, ``[["done", 1200], ["current", 1], ...]``."""
    out = dict(snap, lite=True)
    del out["garden"]
    out["program"] = {k: v for k, v in snap["program"].items() if k != "program"}
    plan = dict(snap["plan"])
    runs: List[List[Any]] = []
    for a in plan.pop("actions"):
        if runs and runs[-1][0] == a["status"]:
            runs[-1][1] += 1
        else:
            runs.append([a["status"], 1])
    plan["statuses"] = runs
    out["plan"] = plan
    return out


def _finite(value):
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def _jsonable(value):
    if isinstance(value, (set, frozenset, tuple)):
        return list(value)
    return str(value)


class StateSocket(tornado.websocket.WebSocketHandler):
    """``/ws``: the state, pushed as one JSON text message per change."""

    def initialize(self, hub: _Hub):
        self.hub = hub

    def open(self):
        if len(self.hub.clients) >= self.hub.max_clients:
            self.close(code=1013, reason="too many viewers")
            return
        self.hub.clients[self] = None
        self.hub.send(self, time.monotonic())

    def on_message(self, message):
        pass   # the page only listens

    def on_close(self):
        self.hub.clients.pop(self, None)
        self.hub.client_parts.pop(self, None)


class StateHandler(tornado.web.RequestHandler):
    """``GET /api/state``: the same state as the WebSocket carries; ``?version=N``: one of the
    last RECENT_VERSIONS states sent (404 when older)."""

    def initialize(self, hub: _Hub):
        self.hub = hub

    def get(self):
        self.set_header("Content-Type", "application/json")
        self.set_header("Cache-Control", "no-store")
        self.hub.state.mark_watched()
        text = self.hub.text()
        version = self.get_query_argument("version", None)
        if version is not None:
            try:
                text = self.hub.recent[int(version)]
            except (KeyError, ValueError):
                raise tornado.web.HTTPError(404, reason="that version is no longer kept")
        self.write(text)


class PageHandler(tornado.web.RequestHandler):
    def get(self):
        self.set_header("Content-Type", "text/html; charset=utf-8")
        self.set_header("Cache-Control", "no-store")
        self.write((STATIC_DIR / "index.html").read_bytes())


class ViewServer:
    """Serves a ViewState on ``host:port`` (0 = a free port) from a thread of its own.

    ``start()`` binds in the caller's thread (so a busy port fails there, with
    the reason) and returns the URL; ``stop()`` closes everything.
    """

    def __init__(self, state: ViewState, host: str = "127.0.0.1", port: int = 8080,
                 push_interval: float = 0.2, stall_timeout: float = 10.0, max_clients: int = 32):
        self.state = state
        self.host = host
        self.port = port
        self.push_interval = push_interval
        self.hub = _Hub(state, stall_timeout, max_clients)
        self._sockets: List[socket.socket] = []
        self._thread: Optional[threading.Thread] = None
        self._loop: Optional[asyncio.AbstractEventLoop] = None
        self._stop: Optional[asyncio.Event] = None
        self._ready = threading.Event()

    @property
    def url(self) -> str:
        host = self.host if self.host not in ("", "0.0.0.0", "::") else "127.0.0.1"
        if ":" in host:
            host = f"[{host}]"
        return f"http://{host}:{self.port}/"

    def start(self) -> str:
        self._sockets = tornado.netutil.bind_sockets(self.port, address=self.host or None)
        self.port = self._sockets[0].getsockname()[1]
        self._thread = threading.Thread(target=self._run, name="farm_view_server", daemon=True)
        self._thread.start()
        if not self._ready.wait(10.0):
            raise RuntimeError("the view's server thread did not start")
        return self.url

    def stop(self) -> None:
        loop, stop = self._loop, self._stop
        if loop is not None and stop is not None and not loop.is_closed():
            try:
                loop.call_soon_threadsafe(stop.set)
            except RuntimeError:
                pass
        if self._thread is not None:
            self._thread.join(5.0)

    def _run(self) -> None:
        try:
            asyncio.run(self._main())
        except Exception:  # the view may fail; the run it watches must not notice
            LOG.exception("farm_view: the web server stopped")
        finally:
            self._ready.set()

    def _application(self) -> tornado.web.Application:
        return tornado.web.Application([
            (r"/", PageHandler),
            (r"/api/state", StateHandler, {"hub": self.hub}),
            (r"/ws", StateSocket, {"hub": self.hub}),
            (r"/static/(.*)", tornado.web.StaticFileHandler, {"path": str(STATIC_DIR)}),
        ], websocket_ping_interval=5.0, websocket_ping_timeout=15.0)

    async def _main(self) -> None:
        self._loop = asyncio.get_running_loop()
        self._stop = asyncio.Event()
        server = tornado.httpserver.HTTPServer(self._application(), idle_connection_timeout=30.0,
                                               body_timeout=10.0)
        server.add_sockets(self._sockets)
        self._ready.set()
        try:
            while not self._stop.is_set():
                try:
                    await asyncio.wait_for(self._stop.wait(), self.push_interval)
                except asyncio.TimeoutError:
                    pass
                try:
                    self.hub.push()
                except Exception:  # a bad snapshot must not end the server
                    LOG.exception("farm_view: push failed")
        finally:
            server.stop()
            for client in list(self.hub.clients):
                client.close()
            await server.close_all_connections()
