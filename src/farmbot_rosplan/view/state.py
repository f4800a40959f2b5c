"""What the live view shows, aggregated from plain values.

Every ``on_*`` method takes what one source says (the device's status dict,
the KB's facts, the APP controller's state message, a plan, a dispatched
action, an action's feedback), updates the model under one lock and bumps
``version``; none does I/O, so the callers (ROS callbacks, the MQTT thread)
are never held up. ``snapshot()`` returns the whole view as JSON-able values:
the server sends it as it is, to ``GET /api/state`` and to every WebSocket.

Bad input (a malformed status, an unknown position) is skipped and counted in
``errors``, never raised: a view must not take its feeder down.
"""
from __future__ import annotations

import json
import math
import threading
import time
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

from ..farmbot.action_interface import FarmbotActionConfig
from ..farmbot.constants import SOIL_PIN, analog_to_moisture
from ..farmbot.client import _weed_points
from ..garden.crops import DEFAULT_CROP, load_crops

Fact = Tuple[str, Tuple[str, ...]]

#: ROSPlan's feedback statuses (msg/ActionFeedback.msg), the two that end an action.
SUCCEEDED, FAILED = 2, 10
#: Plan actions and route points kept at most: a view of a runaway plan stays small.
MAX_PLAN_ACTIONS = 2000
#: Per-transition figures kept (the Table IV sums come from the APP and cover the whole run).
MAX_FIGURE_RECORDS = 500


def garden_layout(garden) -> Dict[str, Any]:
    """The static part of the bed, from a ``garden.Garden``: what the page draws to scale."""
    def loc(location) -> Dict[str, Any]:
        return {"name": location.name, "x": float(location.point.x), "y": float(location.point.y)}

    return {
        "name": garden.name,
        "bed": {"x": float(garden.bed.x), "y": float(garden.bed.y)},
        "home": loc(garden.home),
        "positions": [loc(p) for p in garden.positions],
        "tools": [{"name": t.name, "display_name": t.display_name, "rack": t.rack, "slot": t.slot.name,
                   "x": float(t.slot.point.x), "y": float(t.slot.point.y)} for t in garden.tools],
        "seed_tray": loc(garden.seed_tray),
        "seed_bin": loc(garden.seed_bin),
    }


def _position_crops(garden, positions: Sequence[str], threshold: float) -> Dict[str, Tuple[str, float]]:
    """position -> (its crop, the moisture % below which it needs water). A position whose garden
    names no crop grows the default crop at ``threshold``, the garden-wide one the soil check
    uses for it (farmbot.action_interface: the thesis's 50 %, the default crop's)."""
    named = dict(getattr(garden, "crops", ()))
    table = load_crops() if named else None     # the thesis's gardens name none: no file read
    return {p: (named[p], table.crop(named[p]).threshold) if p in named else (DEFAULT_CROP, threshold)
            for p in positions}


def action_text(name: str, args: Sequence[str]) -> str:
    """An action as the plan writes it: ``(move home position1)``."""
    return "(" + " ".join([name, *args]) + ")"


def _action(action_id, name, args) -> Dict[str, Any]:
    name, args = str(name).lower(), [str(a).lower() for a in args]
    # the text once here, not in every snapshot (taken under the lock, 5 times a second)
    return {"id": int(action_id), "name": name, "args": args, "text": action_text(name, args), "status": "pending"}


class ViewState:
    """The live view's model; thread-safe. See the module docstring."""

    def __init__(self, garden, moisture_threshold: float = FarmbotActionConfig().moisture_threshold,
                 weed_match_radius: float = FarmbotActionConfig().weed_match_radius,
                 clock=time.time):
        self._lock = threading.Lock()
        self._clock = clock
        self.layout = garden_layout(garden)
        self.threshold = float(moisture_threshold)
        self.weed_radius = float(weed_match_radius)
        self._points: Dict[str, Tuple[float, float]] = {}
        for item in [self.layout["home"], self.layout["seed_tray"], self.layout["seed_bin"],
                     *self.layout["positions"]]:
            self._points[item["name"]] = (item["x"], item["y"])
        for tool in self.layout["tools"]:
            self._points[tool["slot"]] = (tool["x"], tool["y"])
        self._plant_positions = [p["name"] for p in self.layout["positions"]]
        # Each position's crop and the threshold its soil check uses (the action interface's rule:
        # the crop's from common/crops.json where the garden names one, else moisture_threshold)
        self._crops = _position_crops(garden, self._plant_positions, self.threshold)
        self._tool_names = {t["name"]: t["display_name"] for t in self.layout["tools"]}
        self.version = 0
        self.errors = 0
        self.last_error = ""
        # device
        self._device: Dict[str, Any] = {"connected": False, "x": None, "y": None, "z": None, "tool": None,
                                        "busy": None, "locked": None, "clock": None, "updated": None}
        self._soil_raw: Optional[float] = None
        self._raw_status: Optional[Tuple[bytes, float]] = None
        self._watched_at: Optional[float] = None
        self._last_detected: Optional[list] = None
        # KB
        self._facts: Dict[str, List[Tuple[str, ...]]] = {}
        self._kb_updated: Optional[float] = None
        self._kb_error = ""
        self._moisture: Dict[str, Dict[str, float]] = {}   # position -> {"value": %, "at": wall time}
        # plant position -> the weed points the camera saw around it last (the KB only
        # says whether weeds stand there: (weed-at ?x); where they are, the device says)
        self._weeds: Dict[str, List[Dict[str, Any]]] = {}
        # APP
        self._app: Dict[str, Any] = {}
        # plan
        self._plan: List[Dict[str, Any]] = []
        self._plan_index: Dict[int, int] = {}
        self._plan_count = 0
        self._current: Optional[int] = None
        self._route_before: Optional[List[Dict[str, Any]]] = None
        self._route_report: Optional[Dict[str, Any]] = None

    # ----------------------------------------------------------------- helpers
    def _changed(self) -> None:
        self.version += 1

    def _bad(self, what: str) -> None:
        self.errors += 1
        self.last_error = what[:300]
        self._changed()

    def point(self, name: str) -> Optional[Tuple[float, float]]:
        """(x, y) mm of one of the garden's position objects, None for any other."""
        return self._points.get((name or "").lower())

    def _nearest_plant_position(self, x: float, y: float, reach: float) -> Optional[str]:
        best, best_d = None, reach
        for name in self._plant_positions:
            px, py = self._points[name]
            d = math.hypot(px - x, py - y)
            if d <= best_d:
                best, best_d = name, d
        return best

    # ----------------------------------------------------------------- device
    def on_status(self, status: Mapping[str, Any]) -> None:
        """A FarmBot status tree (``bot/<device>/status``): the gantry, the soil pin, the sim's tool."""
        with self._lock:
            self._apply_status(status)

    def on_status_payload(self, payload: bytes) -> None:
        """A status as it came (JSON bytes), kept to be parsed only when it is needed: for a
        snapshot, or when an action that reads the device ends. A device sends several a second,
        each with the whole simulated garden; parsing them all would cost CPU the run shares."""
        with self._lock:
            self._raw_status = (payload, self._clock())
            self._changed()

    def _refresh(self) -> None:
        """Apply the status kept by on_status_payload, if any (lock held)."""
        kept, self._raw_status = self._raw_status, None
        if kept is None:
            return
        raw, at = kept
        try:
            status = json.loads(raw)
        except ValueError as err:
            self._bad(f"device status: not JSON: {err}")
            return
        if not isinstance(status, Mapping):
            self._bad(f"device status: not an object: {type(status).__name__}")
            return
        self._apply_status(status, at)

    def _apply_status(self, status: Mapping[str, Any], at: Optional[float] = None) -> None:
        """(lock held) ``at``: when the status arrived (default now)."""
        try:
            pos = status["location_data"]["position"]
            x, y, z = (None if pos.get(a) is None else float(pos[a]) for a in ("x", "y", "z"))
            info = status.get("informational_settings") or {}
            pins = status.get("pins") or {}
            soil = (pins.get(str(SOIL_PIN)) or {}).get("value")
            sim = status.get("sim") or {}
        except (KeyError, TypeError, ValueError, AttributeError) as err:
            self._bad(f"device status: {type(err).__name__}: {err}")
            return
        d = self._device
        d.update(connected=True, x=x, y=y, z=z, busy=info.get("busy"), locked=info.get("locked"),
                 updated=self._clock() if at is None else at)
        if isinstance(sim, Mapping):
            d["clock"] = sim.get("clock")
            if "mounted_tool" in sim:
                d["tool"] = sim.get("mounted_tool")
        detected = sim.get("detected_weeds") if isinstance(sim, Mapping) else None
        if isinstance(detected, list) and x is not None and y is not None:
            # The simulator's last detection, less the weeds pulled since: a change (or a
            # detect_weed running now) is news for the plant under the camera.
            cur = self._current_action()
            if detected != self._last_detected or (cur is not None and cur["name"] == "detect_weed"):
                self._last_detected = detected
                self._detection(detected, (x, y))
        if isinstance(soil, (int, float)) and not isinstance(soil, bool):
            self._soil_raw = float(soil)
            # A status sent while check_need_water runs carries that reading (FarmBot
            # updates pins.59 on read_pin); the feedback path below covers the other order.
            cur = self._current_action()
            if cur is not None and cur["name"] == "check_need_water":
                self._record_moisture(cur["args"])
        self._changed()

    def on_log(self, entry: Mapping[str, Any]) -> None:
        """A device log entry (``bot/<device>/logs``): plant-detection's carries the weed points."""
        try:
            weeds = (entry.get("meta") or {}).get("weeds")
            camera = (float(entry["x"]), float(entry["y"])) if entry.get("x") is not None else None
        except (AttributeError, KeyError, TypeError, ValueError) as err:
            with self._lock:
                self._bad(f"device log: {type(err).__name__}: {err}")
            return
        if isinstance(weeds, list):
            with self._lock:
                self._detection(weeds, camera)

    def _detection(self, weeds: Sequence[Any], camera: Optional[Tuple[float, float]]) -> None:
        """A plant-detection's weed points (FarmBot's point dicts: x, y, radius, id) become the
        weeds of the plant whose ``detect_weed`` is running, else of the plant position nearest
        the camera. Called with the lock held."""
        points = _weed_points(weeds)
        position = None
        cur = self._current_action()
        if cur is not None and cur["name"] == "detect_weed":
            position = next((a for a in cur["args"] if a in self._plant_positions), None)
        if position is None and camera is not None:
            position = self._nearest_plant_position(camera[0], camera[1], self.weed_radius)
        if position is None:
            return
        px, py = self._points[position]
        mine = [{"x": w.x, "y": w.y, "radius": w.radius, "id": w.id} for w in points
                if math.hypot(w.x - px, w.y - py) <= self.weed_radius]
        if mine != self._weeds.get(position):
            self._weeds[position] = mine
            self._changed()

    def on_device_connection(self, connected: bool) -> None:
        with self._lock:
            self._device["connected"] = bool(connected)
            self._changed()

    def _record_moisture(self, args: Sequence[str]) -> None:
        if self._soil_raw is None:
            return
        for a in args:
            if a in self._plant_positions:
                self._moisture[a] = {"value": round(analog_to_moisture(self._soil_raw), 2), "at": self._clock()}
                return

    # ----------------------------------------------------------------- KB
    def on_facts(self, facts: Iterable[Fact]) -> None:
        """The KB's current (positive) facts, as (predicate, args)."""
        table: Dict[str, List[Tuple[str, ...]]] = {}
        for pred, args in facts:
            table.setdefault(str(pred).lower(), []).append(tuple(str(a).lower() for a in args))
        with self._lock:
            if table != self._facts or self._kb_error:
                self._facts = table
                self._changed()
            self._kb_updated = self._clock()
            self._kb_error = ""

    def on_kb_error(self, reason: str) -> None:
        with self._lock:
            if reason != self._kb_error:
                self._kb_error = reason[:300]
                self._changed()

    # ----------------------------------------------------------------- APP
    def on_app(self, app: Mapping[str, Any]) -> None:
        """The APP controller's state message (JSON object): program, state, history, current, records."""
        if not isinstance(app, Mapping):
            with self._lock:
                self._bad(f"APP state: not an object: {type(app).__name__}")
            return
        with self._lock:
            self._app = dict(app)
            self._changed()

    # ----------------------------------------------------------------- plan and dispatch
    def on_plan(self, actions: Sequence[Tuple[int, str, Sequence[str]]]) -> None:
        """A parsed plan (``complete_plan``): (action_id, name, args) in dispatch order."""
        with self._lock:
            self._plan = [_action(i, n, args) for i, n, args in list(actions)[:MAX_PLAN_ACTIONS]]
            self._plan_index = {a["id"]: k for k, a in enumerate(self._plan)}
            self._plan_count += 1
            self._current = None
            self._changed()

    def on_route_before(self, positions: Optional[Sequence[str]]) -> None:
        """The plan's route before the route optimiser (position names), when it ran; None clears it."""
        with self._lock:
            self._route_before = None if positions is None else self._route_points(list(positions))
            self._changed()

    def on_route_report(self, optimized: bool, changed: bool = False, cost_before: Optional[float] = None,
                        cost_after: Optional[float] = None, seconds: Optional[float] = None) -> None:
        """What the route optimiser (issue 10) said about the last plan: whether it ran and changed
        the route, and the plan's move cost before and after it."""
        def number(v):
            return float(v) if isinstance(v, (int, float)) and math.isfinite(v) else None

        report = ({"optimized": True, "changed": bool(changed), "cost_before": number(cost_before),
                   "cost_after": number(cost_after), "seconds": number(seconds)} if optimized else None)
        with self._lock:
            if report != self._route_report:
                self._route_report = report
                self._changed()

    def on_dispatch(self, action_id: int, name: str, args: Sequence[str]) -> None:
        with self._lock:
            k = self._plan_index.get(int(action_id))
            if k is None:
                # Dispatched without a plan seen (the view started mid-plan): show it alone.
                self._plan.append(_action(action_id, name, args))
                k = len(self._plan) - 1
                self._plan_index[int(action_id)] = k
            if self._plan[k]["status"] == "pending":
                self._plan[k]["status"] = "current"
            self._current = int(action_id)
            self._changed()

    def on_feedback(self, action_id: int, status: int) -> None:
        if status not in (SUCCEEDED, FAILED):
            return
        with self._lock:
            k = self._plan_index.get(int(action_id))
            if k is None:
                return
            a = self._plan[k]
            if a["name"] in ("check_need_water", "detect_weed"):
                self._refresh()   # the device's last status carries what the action read
            a["status"] = "done" if status == SUCCEEDED else "failed"
            if status == SUCCEEDED and a["name"] == "check_need_water":
                self._record_moisture(a["args"])
            if status == SUCCEEDED and a["name"] == "remove_weed":
                for arg in a["args"]:
                    self._weeds.pop(arg, None)
            self._changed()

    def _current_action(self) -> Optional[Dict[str, Any]]:
        if self._current is None:
            return None
        k = self._plan_index.get(self._current)
        return self._plan[k] if k is not None else None

    def _route_points(self, names: Sequence[str]) -> List[Dict[str, Any]]:
        out = []
        for n in names:
            p = self.point(n)
            if p is not None:
                out.append({"name": n, "x": p[0], "y": p[1]})
        return out

    def _route(self) -> List[Dict[str, Any]]:
        """The plan's route: where each move starts, then where each goes."""
        names: List[str] = []
        for a in self._plan:
            if a["name"] == "move" and len(a["args"]) >= 2:
                if not names:
                    names.append(a["args"][0])
                names.append(a["args"][-1])
        return self._route_points(names)

    # ----------------------------------------------------------------- snapshot
    def mark_watched(self) -> None:
        """Someone looks (a browser connected, a state request): the server says so."""
        self._watched_at = time.monotonic()

    def watched(self, within: float = 10.0) -> bool:
        at = self._watched_at
        return at is not None and time.monotonic() - at <= within

    def snapshot(self) -> Dict[str, Any]:
        with self._lock:
            self._refresh()
            facts = self._facts
            return {
                "version": self.version,
                "time": self._clock(),
                "garden": self.layout,
                "moisture_threshold": self.threshold,
                "device": dict(self._device),
                "kb": self._kb_view(facts),
                "plants": self._plants(facts),
                "program": self._program(),
                "plan": self._plan_view(),
                "figures": self._figures(),
                "errors": {"count": self.errors, "last": self.last_error},
            }

    def _kb_view(self, facts) -> Dict[str, Any]:
        at = [a[0] for a in facts.get("farmbot-at", []) if a]
        carried = [a[0] for a in facts.get("carry-tool", []) if a]
        in_slots = {}
        for args in facts.get("tool-at", []):
            if len(args) >= 2:
                in_slots[args[1]] = args[0]
        return {"updated": self._kb_updated, "error": self._kb_error,
                "position": at[0] if at else None,
                "tool": carried[0] if carried else None,
                "tool_display": self._tool_names.get(carried[0]) if carried else None,
                "tools_in_slots": in_slots,
                "fact_count": sum(len(v) for v in facts.values())}

    def _plants(self, facts) -> List[Dict[str, Any]]:
        def by_position(pred: str) -> Dict[str, Tuple[str, ...]]:
            return {a[0]: a for a in facts.get(pred, []) if a}

        planted = by_position("plant-at")
        need = by_position("need-water")
        enough = by_position("not-need-water")
        watered = by_position("watered")
        no_weed = by_position("no-weed-at")
        checked_weeds = by_position("checked-weed-exist")
        weedy = by_position("weed-at")
        out = []
        for p in self.layout["positions"]:
            name = p["name"]
            plant = planted.get(name)
            m = self._moisture.get(name)
            crop, threshold = self._crops[name]
            out.append({
                "position": name, "x": p["x"], "y": p["y"],
                "sown": plant is not None, "plant": plant[1] if plant and len(plant) > 1 else None,
                "moisture": m["value"] if m else None,
                "crop": crop, "threshold": threshold,
                "needs_water": True if name in need else (False if name in enough else None),
                "watered": name in watered,
                "weeds_checked": name in no_weed or name in checked_weeds,
                # Standing weeds: where the KB says (weed-at ?x), at the points the camera saw.
                "weeds_standing": name in weedy,
                "weeds": list(self._weeds.get(name, ())) if name in weedy else [],
            })
        return out

    def _program(self) -> Dict[str, Any]:
        app = self._app
        return {key: app.get(key) for key in ("program", "state", "history", "current", "running",
                                              "transition_count", "stop_reason", "calendar")}

    def _plan_view(self) -> Dict[str, Any]:
        cur = self._current_action()
        done = sum(1 for a in self._plan if a["status"] == "done")
        return {
            "count": self._plan_count,
            "actions": [dict(a) for a in self._plan],
            "current": dict(cur) if cur else None,
            "done": done,
            "route": self._route(),
            "route_before": self._route_before,
            "route_optimiser": self._route_report,
        }

    def _figures(self) -> Dict[str, Any]:
        app = self._app
        records = app.get("records") or []
        bars = []
        for r in list(records)[-MAX_FIGURE_RECORDS:]:
            if not isinstance(r, Mapping):
                continue
            bars.append({"index": r.get("index"), "name": r.get("name"), "succeeded": r.get("succeeded"),
                         "move": r.get("move_device"), "other": r.get("other_wall"),
                         "planning": r.get("planning_time"), "exec": r.get("exec_device")})
        return {"breakdown": app.get("breakdown"), "transitions": bars}
