"""A simulated FarmBot that speaks the real device's MQTT protocol.

``SimulatedFarmbot(config, host, port).start()`` connects to the broker as
``config.device`` and serves ``bot/<device>/from_clients`` the way FarmBot OS
v15 does (farmbot-mqtt.md):

- ``rpc_ok`` only after the whole body has finished; hardware work runs on one
  worker thread, first in first out;
- ``emergency_lock`` skips the queue, fails the running move with
  ``Movement failed. "Emergency locked"``, turns the water and vacuum pins off
  and locks; while locked, moves and pin writes fail at once with
  ``Movement failed. "Device is locked."``; ``emergency_unlock`` unlocks;
- no reply at all to invalid JSON, a missing label or an unknown command kind;
- a target outside the bed answers ``rpc_error``;
- a Lua ``mount_tool`` that cannot mount still answers ``rpc_ok`` and only
  logs an error: pin 63 (0 = mounted, 1 = none) tells the truth.

Topics published: ``from_device`` (replies), ``status`` (the state tree, on
every change; ``sim`` holds the simulated clock, the mounted tool, the last
detected weeds and the garden's counts, ``plants_count`` and ``weeds_count``),
``logs``, ``pong/<ts>``, ``sim_clock`` and ``sim_garden/<id>``: the garden's
plants (id, x, y, moisture, weeds_count) and the clock, sent only when asked
on ``sim_garden_get/<id>`` (``sim.garden_topic.read_garden``). A real
FarmBot's status has no plant list; at 1,000 plants one was 74 KB, encoded
after every request and decoded by every subscriber (issue 20).
"""
from __future__ import annotations

import collections
import json
import logging
import math
import queue
import re
import threading
import time
import uuid
from dataclasses import dataclass
from typing import Any, Callable, Deque, Dict, List, Optional, Tuple

import paho.mqtt.client as mqtt

from farmbot_rosplan.errors import DeviceError, FarmbotRosplanError, InputError
from farmbot_rosplan.farmbot import celery
from farmbot_rosplan.farmbot.client import no_delay
from farmbot_rosplan.farmbot.constants import (DEVICE_LOCKED, EMERGENCY_LOCKED, MQTT_PORT, SOIL_PIN, TOOL_PIN,
                                              VACUUM_PIN, WATER_PIN, bot_topic, moisture_to_analog)
from farmbot_rosplan.sim.clock import SimClock
from farmbot_rosplan.sim.config import SimConfig, SimTool, Vec
from farmbot_rosplan.sim.garden_state import GardenState, join_parts

LOG = logging.getLogger(__name__)


#: handled in the MQTT thread, never queued behind hardware work
IMMEDIATE = frozenset({"emergency_lock", "emergency_unlock", "read_status", "send_message"})
#: refused at once while locked
LOCKED_OUT = frozenset({"move_absolute", "move", "find_home", "home", "write_pin", "toggle_pin", "lua"})
HARDWARE = frozenset({"move_absolute", "move", "find_home", "home", "write_pin", "read_pin", "toggle_pin",
                      "wait", "lua", "execute_script", "take_photo"})
KNOWN = IMMEDIATE | HARDWARE

#: ``bot/<device>/GARDEN_GET/<id>`` asks for the garden, answered on ``bot/<device>/GARDEN/<id>``
GARDEN_GET, GARDEN = "sim_garden_get", "sim_garden"
#: the farm store's parts: the device (and the garden's small state), the garden's chunks
SIM_PART, SIM_GARDEN = "sim", "sim/garden/"

_MOUNT = re.compile(r'^\s*mount_tool\(\s*"((?:[^"\\]|\\.)*)"\s*\)\s*$')
_DISMOUNT = re.compile(r"^\s*dismount_tool\(\s*\)\s*$")


class CommandFailed(Exception):
    """A command that answers rpc_error with this explanation."""


@dataclass(frozen=True)
class _Job:
    label: str
    body: Tuple[Dict[str, Any], ...]


class SimulatedFarmbot:
    """The simulated device; a library class (``start()`` / ``stop()``)."""

    def __init__(self, config: SimConfig = SimConfig(), host: str = "127.0.0.1", port: int = MQTT_PORT,
                 username: Optional[str] = None, password: Optional[str] = None):
        self.config = config
        self.host, self.port = host, port
        self._username, self._password = username, password
        self.clock = SimClock(config.time_scale)
        self._booted = time.monotonic()     # informational_settings.uptime counts from here, as FarmBot OS's
        self._lock = threading.RLock()
        self._abort = threading.Event()
        self._stopping = threading.Event()
        self._jobs: "queue.Queue[Optional[_Job]]" = queue.Queue()
        self._connected = threading.Event()
        self._threads: List[threading.Thread] = []
        self._client: Optional[mqtt.Client] = None
        self.garden = GardenState(config.moisture, config.weeds, seed=config.seed, bed=config.bed[:2])
        for x, y in config.plants:
            self.garden.add_plant(x, y)
        # device state (guarded by _lock)
        self._position: Vec = tuple(config.start_position or config.home)  # type: ignore[assignment]
        self._mounted: Optional[SimTool] = config.tool(config.mounted_tool) if config.mounted_tool else None
        self._pins: Dict[int, Dict[str, float]] = {p: {"mode": 0, "value": 0.0} for p in (7, WATER_PIN, VACUUM_PIN)}
        self._pins[SOIL_PIN] = {"mode": 1, "value": 0.0}
        #: while the water valve is open with the nozzle mounted: (clock when it opened, x, y); the
        #: millilitres it let out (open seconds x the nozzle's flow) reach the soil when it closes
        self._valve: Optional[Tuple[float, float, float]] = None
        self._locked = False
        self._busy = False
        self._holding_seed = False
        self._detected: List[dict] = []
        self._seeds_dropped = 0
        self._faults: Deque[List] = collections.deque()   # [kind, moves or requests to let through]
        self.trajectory: Deque[Vec] = collections.deque(maxlen=1000)  # ends of completed moves
        self.moves = 0           # counters for tests and benchmarks
        self.move_seconds = 0.0  # simulated seconds spent moving
        #: called with ``saved_parts()`` (what changed) after every hardware request and weed
        #: spawn (the farm store)
        self.on_change: Optional[Callable[[Dict[str, dict]], None]] = None

    # --- lifecycle -------------------------------------------------------------
    @property
    def topic(self) -> str:
        return bot_topic(self.config.device)

    def start(self, timeout: float = 15.0) -> "SimulatedFarmbot":
        client = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2,
                             client_id=f"{self.config.device}-sim-{uuid.uuid4().hex[:8]}")
        if self._username is not None:
            client.username_pw_set(self._username, self._password)
        client.on_connect = self._on_connect
        client.on_disconnect = self._on_disconnect
        client.on_message = self._on_message
        client.on_socket_open = no_delay
        client.reconnect_delay_set(min_delay=1, max_delay=30)
        self._client = client
        client.connect_async(self.host, self.port, keepalive=30)
        client.loop_start()
        if not self._connected.wait(timeout):
            self.stop()
            raise DeviceError(f"simulated FarmBot {self.config.device} could not connect to the broker at "
                              f"{self.host}:{self.port} within {timeout:g} s")
        for target, name in ((self._work, "worker"), (self._tick, "ticker")):
            t = threading.Thread(target=target, name=f"{self.config.device}-{name}", daemon=True)
            t.start()
            self._threads.append(t)
        self._publish_status()
        self._log(f"Simulated FarmBot {self.config.device} online (time scale {self.clock.time_scale:g})", "info")
        return self

    def stop(self) -> None:
        self._stopping.set()
        self._abort.set()
        self._jobs.put(None)
        for t in self._threads:
            t.join(timeout=10)
        self._threads = []
        if self._client is not None:
            self._client.disconnect()
            self._client.loop_stop()
            self._client = None

    def __enter__(self) -> "SimulatedFarmbot":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    # --- what tests and nodes may look at ---------------------------------------
    def sim_time(self) -> float:
        return self.clock.now()

    @property
    def position(self) -> Vec:
        with self._lock:
            return self._position

    @property
    def mounted_tool(self) -> Optional[str]:
        with self._lock:
            return self._mounted.display_name if self._mounted else None

    @property
    def locked(self) -> bool:
        with self._lock:
            return self._locked

    def pin(self, number: int) -> float:
        with self._lock:
            return self._pin_value(number)

    def state_tree(self) -> dict:
        with self._lock:
            self._advance()
            return self._state_tree()

    def add_plant(self, x: float, y: float) -> int:
        with self._lock:
            self._advance()
            plant = self.garden.add_plant(x, y)
        self._publish_status()
        return plant.id

    def inject_fault(self, kind: str, after: int = 0) -> None:
        """Make the device misbehave once, as real ones do: ``"stall"`` fails a
        move with ``Movement error. See logs for details.``; ``"silent"`` runs a
        queued request but never answers it (FarmBot OS #1496). ``after``: how
        many moves (stall) or requests (silent) go through normally first."""
        if kind not in ("stall", "silent"):
            raise InputError(f"fault kind must be 'stall' or 'silent', not {kind!r}")
        if not isinstance(after, int) or after < 0:
            raise InputError(f"after must be a whole number >= 0, not {after!r}")
        with self._lock:
            self._faults.append([kind, after])

    def _take_fault(self, kind: str) -> bool:
        with self._lock:
            if self._faults and self._faults[0][0] == kind:
                if self._faults[0][1] > 0:
                    self._faults[0][1] -= 1
                    return False
                self._faults.popleft()
                return True
            return False

    def grow_weeds(self, rounds: int, probability: float = 1.0) -> int:
        """Run ``rounds`` weed spawn rounds now (staging a garden for a test or a
        benchmark); returns how many weeds grew."""
        with self._lock:
            self._advance()
            grown = self.garden.spawn_rounds(rounds, probability)
        self._publish_status()
        return grown

    def set_moisture(self, x: float, y: float, moisture: float) -> None:
        """Set the soil moisture (%) of the plant at (x, y), e.g. to stage a test."""
        with self._lock:
            self._advance()
            plant = self.garden.plant_near(x, y, self.config.reach)
            if plant is None:
                raise DeviceError(f"simulated garden has no plant within {self.config.reach:g} mm of ({x:g}, {y:g})")
            plant.moisture = float(moisture)
        self._publish_status()

    def plant_moisture(self) -> Dict[Tuple[float, float], float]:
        """{(x, y): moisture %} of every plant, now."""
        with self._lock:
            self._advance()
            return {(p.x, p.y): p.moisture for p in self.garden.plants.values()}

    def garden_view(self) -> dict:
        """What ``sim_garden/<id>`` answers: the clock, every plant (id, x, y, moisture,
        weeds_count) and the counts."""
        with self._lock:
            self._advance()
            return {"clock": round(self.clock.now(), 3), **self.garden.snapshot(weeds=False)}

    def snapshot(self) -> dict:
        """The device and its garden, enough for ``restore`` to go on as if never stopped.
        ``valve`` is the water valve (issue 21): ``open`` (water flowing through the mounted
        nozzle; pin 8 on without it lets nothing out), ``opened_at`` (event-clock s) and ``at``
        ([x, y] where it opened), null when closed; ``ml_so_far``, what it let out since it
        opened at the nozzle's flow (0 when closed; it reaches the soil when the valve closes);
        ``ml_total``, all the valve let out in this run (the garden's ``water_ml`` + ml_so_far)."""
        with self._lock:
            self._advance()
            return dict(self._device_state(), garden=self.garden.to_json())

    def saved_parts(self, everything: bool = False) -> Dict[str, dict]:
        """``snapshot`` as the farm store keeps it (issue 20): part ``sim``, the device and the
        garden's small state with every plant's moisture and stress packed, and the garden's
        chunks of plants and weeds (``SIM_GARDEN + name``) changed since the last call, all of
        them with ``everything``. ``snapshot_of(parts)`` is the snapshot again."""
        with self._lock:
            self._advance()
            main, chunks = self.garden.to_parts(everything)
            return {SIM_PART: dict(self._device_state(), garden=main),
                    **{SIM_GARDEN + name: chunk for name, chunk in chunks.items()}}

    def _device_state(self) -> dict:
        return {"clock": self.clock.now(), "position": list(self._position),
                "mounted_tool": self._mounted.name if self._mounted else None,
                "pins": {str(p): dict(v) for p, v in self._pins.items()}, "holding_seed": self._holding_seed,
                "detected": list(self._detected), "seeds_dropped": self._seeds_dropped, "moves": self.moves,
                "move_seconds": self.move_seconds, "valve": self._valve_state()}

    def _valve_state(self) -> dict:
        """The water valve in ``snapshot`` (lock held); ml_so_far and ml_total are derived, not restored."""
        so_far = 0.0
        if self._valve is not None:
            so_far = max(0.0, self.clock.now() - self._valve[0]) * self.config.flow_rate
        return {"open": self._valve is not None,
                "opened_at": self._valve[0] if self._valve is not None else None,
                "at": list(self._valve[1:]) if self._valve is not None else None,
                "ml_so_far": round(so_far, 3), "ml_total": round(self.garden.water_ml + so_far, 3)}

    def restore(self, data: dict) -> None:
        """Back to a ``snapshot`` (before ``start``): position, tool, pins, valve, clock and garden.
        DeviceError on a malformed snapshot, and the device is unchanged."""
        try:
            position = tuple(float(v) for v in data["position"])
            tool = self.config.tool(data["mounted_tool"]) if data.get("mounted_tool") else None
            if data.get("mounted_tool") and tool is None:
                raise ValueError(f"unknown tool {data['mounted_tool']!r}")
            pins = {int(p): {"mode": int(v["mode"]), "value": float(v["value"])} for p, v in data["pins"].items()}
            clock = float(data["clock"])
            rest = (bool(data["holding_seed"]), list(data["detected"]), int(data["seeds_dropped"]),
                    int(data["moves"]), float(data["move_seconds"]))
            valve = data.get("valve") or {}     # a snapshot from before issue 21 has none: closed
            valve = (float(valve["opened_at"]), *(float(v) for v in valve["at"])) if valve.get("open") else None
            if valve is not None and len(valve) != 3:
                raise ValueError(f"valve opened at {valve[1:]}")
            if len(position) != 3:
                raise ValueError(f"position {position}")
        except (KeyError, TypeError, ValueError, AttributeError) as err:
            raise DeviceError(f"malformed simulated device state: {err!r}") from None
        with self._lock:
            self.garden.restore(data["garden"])
            self.clock.set(clock)
            self._position, self._mounted, self._pins, self._valve = position, tool, pins, valve
            (self._holding_seed, self._detected, self._seeds_dropped, self.moves, self.move_seconds) = rest

    def _changed(self) -> None:
        if self.on_change is not None:
            try:
                self.on_change(self.saved_parts())
            except FarmbotRosplanError as err:   # a full or read-only disk: said in one line, not a traceback
                LOG.error("sim %s: saving the state failed: %s", self.config.device, err)
            except Exception:  # a failing store must not stop the device
                LOG.exception("sim %s: saving the state failed", self.config.device)

    # --- MQTT callbacks --------------------------------------------------------
    def _on_connect(self, client, _userdata, _flags, reason_code, _props=None) -> None:
        if reason_code.is_failure:
            LOG.error("sim %s: broker refused the connection: %s", self.config.device, reason_code)
            return
        client.subscribe([(f"{self.topic}/from_clients", 0), (f"{self.topic}/ping/#", 0),
                          (f"{self.topic}/{GARDEN_GET}/#", 0)])
        self._connected.set()

    def _on_disconnect(self, _client, _userdata, _flags, reason_code, _props=None) -> None:
        if not self._stopping.is_set():
            LOG.warning("sim %s: disconnected (%s); paho reconnects", self.config.device, reason_code)

    def _on_message(self, _client, _userdata, msg) -> None:
        try:
            if msg.topic.startswith(f"{self.topic}/ping/"):
                self._publish(self.topic + "/pong/" + msg.topic.rsplit("/", 1)[1], msg.payload)
            elif msg.topic.startswith(f"{self.topic}/{GARDEN_GET}/"):
                self._publish(f"{self.topic}/{GARDEN}/" + msg.topic.rsplit("/", 1)[1], json.dumps(self.garden_view()))
            elif msg.topic == f"{self.topic}/from_clients":
                self._on_request(msg.payload)
        except Exception:  # a device never dies on a bad message
            LOG.exception("sim %s: error handling %s", self.config.device, msg.topic)

    def _on_request(self, payload: bytes) -> None:
        try:
            request = json.loads(payload)
        except (ValueError, UnicodeDecodeError):
            LOG.info("sim: invalid JSON on from_clients: no reply (as FarmBot OS)")
            return
        if not isinstance(request, dict) or request.get("kind") != "rpc_request":
            return
        label = (request.get("args") or {}).get("label") if isinstance(request.get("args"), dict) else None
        body = request.get("body")
        if not isinstance(label, str) or not label or not isinstance(body, list) or not body:
            LOG.info("sim: rpc_request without label or body: no reply (as FarmBot OS)")
            return
        if any(not isinstance(c, dict) or c.get("kind") not in KNOWN for c in body):
            LOG.info("sim: unknown command kind in %s: no reply (as FarmBot OS)", celery.command_kinds(request))
            return
        kinds = {c["kind"] for c in body}
        if kinds <= IMMEDIATE:
            self._run(_Job(label, tuple(body)), hardware=False)
            return
        with self._lock:
            locked = self._locked
        if locked and kinds & LOCKED_OUT:
            self._reply(celery.rpc_error(label, DEVICE_LOCKED))
            return
        self._jobs.put(_Job(label, tuple(body)))

    # --- threads -----------------------------------------------------------------
    def _work(self) -> None:
        while True:
            job = self._jobs.get()
            if job is None or self._stopping.is_set():
                return
            self._run(job)

    def _tick(self) -> None:
        interval = self.config.clock_interval
        while not self._stopping.wait(interval):
            with self._lock:
                spawned = self._advance()
            self._publish(f"{self.topic}/sim_clock", json.dumps(
                {"sim_time": round(self.clock.now(), 3), "time_scale": self.clock.time_scale,
                 "wall_time": time.time()}))
            if spawned:
                self._publish_status()
                self._changed()

    def _run(self, job: _Job, hardware: bool = True) -> None:
        silent = hardware and self._take_fault("silent")
        try:
            for command in job.body:
                self._execute(command)
        except CommandFailed as err:
            self._log(str(err), "error")
            reply = celery.rpc_error(job.label, str(err))
        except Exception as err:  # a bug in the simulator must still answer
            LOG.exception("sim: command failed unexpectedly")
            reply = celery.rpc_error(job.label, f"Simulator error: {err}")
        else:
            reply = celery.rpc_ok(job.label)
        if hardware:  # the state after the work, then the reply (clients must accept either order)
            with self._lock:
                self._busy = False
            self._publish_status()
            self._changed()
        if silent:
            LOG.info("sim: injected fault: no reply to %s", job.label)
            return
        self._reply(reply)

    # --- commands ------------------------------------------------------------------
    def _execute(self, command: Dict[str, Any]) -> None:
        kind = command["kind"]
        args = command.get("args") or {}
        with self._lock:
            self._advance()
            if self._locked and kind in LOCKED_OUT:
                raise CommandFailed(DEVICE_LOCKED)
        handler: Callable[[Dict[str, Any], Dict[str, Any]], None] = getattr(self, f"_do_{kind}")
        handler(args, command)

    def _do_emergency_lock(self, _args, _cmd) -> None:
        with self._lock:
            self._locked = True
            self._abort.set()
            for pin in (WATER_PIN, VACUUM_PIN):
                self._pins[pin]["value"] = 0.0
            self._close_valve()
        self._log("Emergency locked", "error")
        self._publish_status()

    def _do_emergency_unlock(self, _args, _cmd) -> None:
        with self._lock:
            self._locked = False
            self._abort.clear()
        self._log("Emergency unlocked", "success")
        self._publish_status()

    def _do_read_status(self, _args, _cmd) -> None:
        self._publish_status()

    def _do_send_message(self, args, cmd) -> None:
        channels = [c.get("args", {}).get("channel_name") for c in cmd.get("body") or [] if isinstance(c, dict)]
        self._log(str(args.get("message", "")), str(args.get("message_type", "info")), channels=channels)

    def _do_move_absolute(self, args, _cmd) -> None:
        loc = _coordinate(args.get("location"), "location")
        off = _coordinate(args.get("offset") or {"args": {"x": 0, "y": 0, "z": 0}}, "offset")
        target = tuple(a + b for a, b in zip(loc, off))
        self._move(target, _number(args.get("speed", 100), "speed"))

    def _do_move(self, _args, cmd) -> None:
        with self._lock:
            target = list(self._position)
        speeds = [100.0, 100.0, 100.0]
        safe_z = False
        for item in cmd.get("body") or []:
            kind, a = item.get("kind"), item.get("args") or {}
            if kind == "safe_z":
                safe_z = True
                continue
            axes = "xyz" if a.get("axis") == "all" else str(a.get("axis", ""))
            if kind == "speed_overwrite":
                value = _operand(a.get("speed_setting"))
            elif kind in ("axis_overwrite", "axis_addition"):
                value = _operand(a.get("axis_operand"))
            else:
                raise CommandFailed(f"Movement failed. \"unsupported move item {kind}\"")
            for axis in axes:
                if axis not in "xyz" or not axis:
                    raise CommandFailed(f"Movement failed. \"bad axis {a.get('axis')!r}\"")
                i = "xyz".index(axis)
                if kind == "speed_overwrite":
                    speeds[i] = value
                elif kind == "axis_overwrite":
                    target[i] = value
                else:
                    target[i] += value
        if safe_z:
            x, y, z = self.position
            self._move((x, y, self.config.safe_z), 100)
            self._move((target[0], target[1], self.config.safe_z), tuple(speeds))
        self._move(tuple(target), tuple(speeds))

    def _do_find_home(self, args, _cmd) -> None:
        axis = args.get("axis", "all")
        if axis not in ("x", "y", "z", "all"):
            raise CommandFailed(f'Movement failed. "bad axis {axis!r}"')
        target = list(self.position)
        for i, a in enumerate("xyz"):
            if axis in (a, "all"):
                target[i] = self.config.home[i]
        self._move(tuple(target), _number(args.get("speed", 100), "speed"))

    _do_home = _do_find_home

    def _do_write_pin(self, args, _cmd) -> None:
        pin = args.get("pin_number")
        if not isinstance(pin, int):
            raise CommandFailed(f"write_pin: pin_number must be a number, not {pin!r}")
        self._set_pin(pin, _number(args.get("pin_value", 0), "pin_value"), int(args.get("pin_mode", 0) or 0))

    def _do_toggle_pin(self, args, _cmd) -> None:
        pin = args.get("pin_number")
        if not isinstance(pin, int):
            raise CommandFailed(f"toggle_pin: pin_number must be a number, not {pin!r}")
        self._set_pin(pin, 0.0 if self.pin(pin) else 1.0, 0)

    def _do_read_pin(self, args, _cmd) -> None:
        pin = args.get("pin_number")
        if not isinstance(pin, int):
            raise CommandFailed(f"read_pin: pin_number {pin!r} is not supported by the simulator")
        mode = int(args.get("pin_mode", 0) or 0)
        with self._lock:
            value = self._pin_value(pin) if pin != SOIL_PIN else self._soil_reading()
            if pin not in (TOOL_PIN,):
                self._pins[pin] = {"mode": mode, "value": float(value)}
        self._publish_status()
        self._log(f"Pin {pin} is {int(value)} ({'analog' if mode else 'digital'})", "info",
                  meta={"pin_number": pin, "pin_value": value, "pin_mode": mode})

    def _do_wait(self, args, _cmd) -> None:
        ms = _number(args.get("milliseconds", 0), "milliseconds")
        self._sleep(ms / 1000.0)

    def _do_take_photo(self, _args, _cmd) -> None:
        self._sleep(self.config.photo_seconds)
        x, y, z = self.position
        self._log("Took a photo", "success", meta={"x": x, "y": y, "z": z})

    def _do_execute_script(self, args, _cmd) -> None:
        label = args.get("label")
        if label not in ("plant-detection", "plant_detection", "weed-detector"):
            raise CommandFailed(f"Farmware {label!r} is not installed")
        self._sleep(self.config.photo_seconds)
        with self._lock:
            self._advance()
            x, y, _ = self._position
            found = [w.point() for w in self.garden.weeds_near(x, y, self.config.detection_radius)]
            self._detected = found
        self._publish_status()
        self._log(f"plant-detection: {len(found)} weed{'s' if len(found) != 1 else ''} detected at "
                  f"({x:.0f}, {y:.0f})", "success", meta={"script": "plant-detection", "weeds": found})

    def _do_lua(self, args, _cmd) -> None:
        code = str(args.get("lua", ""))
        m = _MOUNT.match(code)
        if m:
            self._mount(json.loads(f'"{m.group(1)}"'))
        elif _DISMOUNT.match(code):
            self._dismount()
        else:
            raise CommandFailed(f"Lua error: the simulator only runs mount_tool(\"…\") and dismount_tool(), "
                                f"not {code[:80]!r}")

    # --- hardware ---------------------------------------------------------------
    def _move(self, target, speed) -> None:
        cfg = self.config
        target = tuple(float(v) for v in target)
        if not all(math.isfinite(v) for v in target):
            raise CommandFailed(f'Movement failed. "target {target} is not a number"')
        if not cfg.in_bed(target):
            raise CommandFailed(
                f'Movement failed. "target ({target[0]:g}, {target[1]:g}, {target[2]:g}) is outside the bed: '
                f'x 0..{cfg.bed[0]:g}, y 0..{cfg.bed[1]:g}, z {-cfg.bed[2]:g}..0"')
        speeds = speed if isinstance(speed, tuple) else (float(speed),) * 3
        if any(not 1 <= s <= 100 for s in speeds):
            raise CommandFailed(f'Movement failed. "speed {speed} outside 1..100 %"')
        if self._take_fault("stall"):
            self._log("Stall detected on the X axis", "error")
            raise CommandFailed("Movement error. See logs for details.")
        with self._lock:
            start = self._position
            self._busy = True
        duration = cfg.motion.duration(start, target, speeds)
        self._publish_status()
        elapsed = 0.0
        while elapsed < duration:
            step = self.clock.sleep(duration - elapsed, self._abort, max_real=cfg.status_interval)
            elapsed += step
            with self._lock:
                self._position = cfg.motion.position(start, target, min(elapsed, duration), speeds)
                self.move_seconds += step
                aborted = self._abort.is_set()
            if aborted:
                self._publish_status()
                raise CommandFailed(EMERGENCY_LOCKED)
            if elapsed < duration:
                self._publish_status()
        with self._lock:
            self._position = target
            self.trajectory.append(target)
            self.moves += 1
            self._after_move()

    def _sleep(self, seconds: float) -> None:
        elapsed = 0.0
        while elapsed < seconds:
            elapsed += self.clock.sleep(seconds - elapsed, self._abort, max_real=self.config.status_interval)
            if self._abort.is_set():
                raise CommandFailed(EMERGENCY_LOCKED)

    def _after_move(self) -> None:
        """Tools act when the tip arrives: the seeder picks a seed from the
        tray while the vacuum is on; the weeder, pushed into the soil (at least half
        its depth below ``soil_z``), pulls the one weed nearest its tip."""
        x, y, z = self._position
        if self._is_mounted("seeder") and self._pins[VACUUM_PIN]["value"] and not self._holding_seed \
                and _near(self._position, self.config.seed_tray, self.config.reach):
            self._holding_seed = True
            self._log_locked("Seed picked up from the seed tray", "info")
        soil = self.config.soil_z if self.config.soil_z is not None else 0.0
        if self._is_mounted("weeder") and z <= soil - self.config.weeder_depth / 2:
            weed = self.garden.remove_weed_near(x, y, self.config.weeder_reach)
            if weed is not None:
                self._detected = [w for w in self._detected if w["id"] != weed.id]
                self._log_locked(f"Weed {weed.id} removed at ({weed.x:.0f}, {weed.y:.0f})", "success",
                                 meta={"weed_removed": weed.point()})

    def _set_pin(self, pin: int, value: float, mode: int) -> None:
        with self._lock:
            old = self._pins.get(pin, {"value": 0.0})["value"]
            self._pins[pin] = {"mode": mode, "value": float(value)}
            x, y, z = self._position
            if pin == WATER_PIN and value and not old:
                if self._is_mounted("wateringnozzle"):
                    self._valve = (self.clock.now(), x, y)
                else:
                    self._log_locked("Water on without the watering nozzle mounted", "warn")
            elif pin == WATER_PIN and not value:
                self._close_valve()
            if pin == VACUUM_PIN:
                if value and self._is_mounted("seeder") and not self._holding_seed \
                        and _near(self._position, self.config.seed_tray, self.config.reach):
                    self._holding_seed = True
                    self._log_locked("Seed picked up from the seed tray", "info")
                elif not value and old and self._holding_seed:
                    self._holding_seed = False
                    if _near(self._position, self.config.seed_bin, self.config.reach):
                        self._seeds_dropped += 1
                        self._log_locked("Seed dropped into the seed bin", "info")
                    else:
                        plant = self.garden.add_plant(x, y)
                        self._log_locked(f"Seed planted at ({x:.0f}, {y:.0f}): plant {plant.id}", "success")
        self._publish_status()

    def _close_valve(self) -> None:
        """The water of the valve's open time (the nozzle's flow, SimConfig.flow_rate) into the
        soil where it opened: the plant there takes what its soil holds, the rest runs off (lock held)."""
        if self._valve is None:
            return
        opened, x, y = self._valve
        self._valve = None
        self._advance()
        ml = max(0.0, self.clock.now() - opened) * self.config.flow_rate
        plant = self.garden.water_ml_at(x, y, self.config.reach, ml)
        if plant is not None:
            self._log_locked(f"Watered plant {plant.id}: {ml:.0f} ml, moisture {plant.moisture:.1f} %", "info",
                             meta={"water_ml": round(ml, 3)})
        else:
            self._log_locked(f"Water dispensed where no plant is: {ml:.0f} ml ran off", "warn",
                             meta={"water_ml": round(ml, 3)})

    def _mount(self, name: str) -> None:
        cfg = self.config
        tool = cfg.tool(name)
        with self._lock:
            mounted = self._mounted
        if tool is None:
            self._log(f"Lua mount_tool: no tool named {name!r}", "error", toast=True)
            return
        if mounted is not None:
            self._log(f"Lua mount_tool: {mounted.display_name} is already mounted", "error", toast=True)
            return
        sx, sy, sz = tool.slot
        self._to_safe_z()
        self._move((sx, sy, cfg.safe_z), 100)
        self._move((sx, sy, sz), 100)
        with self._lock:
            self._mounted = tool
        self._move((min(sx + cfg.pull_out, cfg.bed[0]), sy, sz), cfg.tool_speed)
        self._log(f"Mounted the {tool.display_name}", "success")

    def _dismount(self) -> None:
        cfg = self.config
        with self._lock:
            tool = self._mounted
        if tool is None:
            self._log("Lua dismount_tool: no tool is mounted", "error", toast=True)
            return
        sx, sy, sz = tool.slot
        out = min(sx + cfg.pull_out, cfg.bed[0])
        self._to_safe_z()
        self._move((out, sy, cfg.safe_z), 100)
        self._move((out, sy, sz), 100)
        self._move((sx, sy, sz), cfg.tool_speed)
        with self._lock:
            self._mounted = None
            self._holding_seed = False
        self._move((sx, sy, cfg.safe_z), 100)
        self._log(f"Dismounted the {tool.display_name}", "success")

    def _to_safe_z(self) -> None:
        x, y, z = self.position
        if z < self.config.safe_z:
            self._move((x, y, self.config.safe_z), 100)

    # --- state --------------------------------------------------------------------
    def _is_mounted(self, name: str) -> bool:
        return self._mounted is not None and self._mounted.matches(name)

    def _pin_value(self, pin: int) -> float:
        if pin == TOOL_PIN:
            return 0.0 if self._mounted is not None else 1.0
        return self._pins.get(pin, {"value": 0.0})["value"]

    def _soil_reading(self) -> int:
        if not self._is_mounted("soilsensor"):
            return 0
        x, y, _ = self._position
        plant = self.garden.plant_near(x, y, self.config.reach)
        return moisture_to_analog(plant.moisture) if plant is not None else 0

    def _advance(self) -> bool:
        return self.garden.advance_to(self.clock.now())

    def _state_tree(self, full: bool = True) -> dict:
        """The state tree; ``full`` adds every plant and every standing weed to ``sim``.
        The published status leaves both out (it carries ``sim.plants_count`` and
        ``sim.weeds_count``; the plants are on ``sim_garden``): the status goes out
        several times a request, and a list of 1,000 plants or thousands of weeds in it
        cost each request milliseconds on both ends (issue 20)."""
        x, y, z = self._position
        pins = {str(p): {"mode": v["mode"], "value": v["value"]} for p, v in self._pins.items()}
        pins[str(TOOL_PIN)] = {"mode": 0, "value": self._pin_value(TOOL_PIN)}
        pos = {"x": round(x, 2), "y": round(y, 2), "z": round(z, 2)}
        return {
            "location_data": {"position": pos, "scaled_encoders": dict(pos), "raw_encoders": dict(pos)},
            "pins": pins,
            "informational_settings": {"busy": self._busy, "locked": self._locked,
                                       "controller_version": self.config.controller_version,
                                       "sync_status": "synced", "idle": not self._busy,
                                       "uptime": round(time.monotonic() - self._booted, 1)},
            "jobs": {},
            "configuration": {"safe_height": self.config.safe_z},
            "user_env": {},
            "process_info": {"farmwares": {"plant-detection": {"name": "plant-detection"}}},
            "sim": {"clock": round(self.clock.now(), 3), "time_scale": self.clock.time_scale,
                    "mounted_tool": self._mounted.display_name if self._mounted else None,
                    "holding_seed": self._holding_seed, "detected_weeds": list(self._detected),
                    "seeds_in_bin": self._seeds_dropped,
                    **(self.garden.snapshot() if full else self.garden.counts()),
                    # issue 21: the run's water stress and water so far (stress_plant_s, water_ml, runoff_ml)
                    "measures": {k: round(v, 3) for k, v in self.garden.measures().items()}},
        }

    # --- publishing ----------------------------------------------------------------
    def _publish(self, topic: str, payload) -> None:
        client = self._client
        if client is not None:
            client.publish(topic, payload, qos=0, retain=False)

    def _reply(self, reply: dict) -> None:
        self._publish(f"{self.topic}/from_device", json.dumps(reply))

    def _publish_status(self) -> None:
        with self._lock:
            self._advance()
            payload = json.dumps(self._state_tree(full=False))
        self._publish(f"{self.topic}/status", payload)

    def _log_locked(self, message: str, kind: str, meta: Optional[dict] = None) -> None:
        self._log(message, kind, meta=meta)

    def _log(self, message: str, kind: str, meta: Optional[dict] = None, channels=(), toast: bool = False) -> None:
        with self._lock:
            x, y, z = self._position
        major, minor, patch = (self.config.controller_version.split(".") + ["0", "0"])[:3]
        entry = {"message": message, "type": kind, "verbosity": 1,
                 "channels": list(channels) + (["toast"] if toast else []), "meta": dict(meta or {}),
                 "x": x, "y": y, "z": z, "created_at": int(time.time()),
                 "major_version": major, "minor_version": minor, "patch_version": patch}
        self._publish(f"{self.topic}/logs", json.dumps(entry))


def snapshot_of(parts: Dict[str, dict]) -> Optional[dict]:
    """The ``snapshot`` kept as ``saved_parts`` (or, in a store written before them, whole in
    part ``sim``); None when there is none. DeviceError when the parts do not fit together."""
    data = parts.get(SIM_PART)
    if not data:
        return None
    garden = data.get("garden") if isinstance(data, dict) else None
    if not isinstance(garden, dict) or "plants" in garden:
        return data
    chunks = {name[len(SIM_GARDEN):]: part for name, part in parts.items() if name.startswith(SIM_GARDEN)}
    try:
        return dict(data, garden=join_parts(garden, chunks))
    except InputError as err:
        raise DeviceError(f"malformed simulated device state: {err}") from None


def _near(p: Vec, q: Vec, reach: float) -> bool:
    return math.hypot(p[0] - q[0], p[1] - q[1]) <= reach


def _number(value, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise CommandFailed(f"{what} must be a number, not {value!r}")
    return float(value)


def _coordinate(node, what: str) -> Vec:
    if not isinstance(node, dict) or node.get("kind") != "coordinate":
        raise CommandFailed(f"Movement failed. \"{what} must be a coordinate\"")
    a = node.get("args") or {}
    return tuple(_number(a.get(k), f"{what}.{k}") for k in "xyz")  # type: ignore[return-value]


def _operand(node) -> float:
    if isinstance(node, dict) and node.get("kind") == "numeric":
        return _number((node.get("args") or {}).get("number"), "numeric")
    raise CommandFailed(f"Movement failed. \"unsupported operand {node!r:.60}\"")
