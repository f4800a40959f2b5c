"""FarmbotActionInterface: ROSPlan dispatch actions -> FarmBot commands (thesis VI-B, Algorithm 1).

Position objects become (x, y, z) mm through the garden (the thesis's lookup
table); weed positions found by ``detect_weed`` are added to that table. Each
action is one or more blocking requests on the one ``FarmbotClient``; the first
failure (rpc_error, no reply in time, an e-stop, an unknown position) ends the
action with ACTION_FAILED and its reason, and nothing more is sent for it.

| action | device commands |
|---|---|
| move ?from ?to | move_absolute; with a tool mounted: up to safe Z, across, down. A tool slot is approached in front of it (x + pull_out) at safe Z: the Lua helpers dock themselves |
| pick_up_tool ?x ?t | lua mount_tool("<display name>"); no error log from it, then read_pin 63 must be 0 |
| put_down_tool ?x ?t ?tr | lua dismount_tool(); no error log from it, then read_pin 63 must be 1 |
| pick_up_seed ?x ?s ?c | vacuum (pin 9) on over the tray, lower by seed_dip, lift |
| place_seed ?x ?s ?p | lower by planting_depth, vacuum off (releases the seed), lift |
| drop_seed ?x ?s | vacuum off over the bin |
| check_need_water ?x ?p | read_pin 59 (analog) -> moisture % = value * 100 / 1023; below moisture_threshold adds (need-water ?x ?p), else (not-need-water ?x ?p), removing the other |
| water_plant ?x ?p | pin 8 on, wait watering_ms, pin 8 off (one request) |
| detect_weed ?x ?p | execute_script plant-detection; weeds within weed_match_radius of ?x become weed objects `weed<id>` with position objects `weedpos<id>_x<X>_y<Y>` at the weed, (weed-at weedpos… weed<id> ?p), (weeds-left ?p weedsK) (+ move-distance in the cost domain); none: (no-weed-at ?x); dead weed positions of earlier detections are removed |
| remove_weed ?x ?w ... | the weeder (already over the weed) goes down by weeding_depth and back up; the weed object is removed from the KB |
| skip_watering_plant, skip_removing_weed, finish_removing_weeds | nothing is sent (thesis VII-B) |
"""
from __future__ import annotations

import logging
import math
import re
import time
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

from farmbot_rosplan.dispatch.action_interface import ActionInterface, ActionOutcome
from farmbot_rosplan.errors import DeviceError, FarmbotRosplanError, InputError
from farmbot_rosplan.farmbot import celery
from farmbot_rosplan.farmbot.client import FarmbotClient, WeedPoint
from farmbot_rosplan.kb.items import ItemKind, KnowledgeItem, UpdateKind

LOG = logging.getLogger(__name__)
Vec = Tuple[float, float, float]

WATER_PIN, VACUUM_PIN, SOIL_PIN, TOOL_PIN = 8, 9, 59, 63
ANALOG_MAX = 1023.0
NO_DEVICE_COMMAND = frozenset({"skip_watering_plant", "skip_removing_weed", "finish_removing_weeds"})
SERVED = frozenset({"move", "pick_up_tool", "put_down_tool", "pick_up_seed", "place_seed", "drop_seed",
                    "check_need_water", "water_plant", "detect_weed", "remove_weed"}) | NO_DEVICE_COMMAND
_WEEDPOS = re.compile(r"^weedpos\w*?_x(-?\d+)_y(-?\d+)$")


class ActionFailed(FarmbotRosplanError):
    """An action that cannot be carried out; the message is the reason."""


@dataclass(frozen=True)
class FarmbotActionConfig:
    safe_z: float = 0.0
    pull_out: float = 100.0            # mm in front of a tool slot (+X) where the gantry waits
    speed: int = 100                   # % of each axis's maximum
    moisture_threshold: float = 50.0   # % (thesis VIII-B3): below it the plant needs water
    watering_ms: int = 2000            # water pin on-time
    seed_dip: float = 20.0             # mm lowered into the seed tray to pick a seed
    planting_depth: float = 20.0       # mm lowered to place a seed
    weeding_depth: float = 20.0        # mm the weeder goes into the soil
    weed_match_radius: float = 150.0   # mm: detected weeds this near the plant belong to it
    move_timeout: float = 600.0        # s (real) for one move or tool change to answer
    command_timeout: float = 60.0      # s for everything else
    max_weed_count: int = 50

    def __post_init__(self) -> None:
        if not 1 <= self.speed <= 100:
            raise InputError(f"speed must be 1-100 %, not {self.speed}", "FarmbotActionConfig.speed")
        if self.move_timeout <= 0 or self.command_timeout <= 0:
            raise InputError(f"timeouts must be positive, not {self.move_timeout}/{self.command_timeout}",
                             "FarmbotActionConfig")


class FarmbotActionInterface(ActionInterface):
    """The FarmBot action interface (core, no ROS). ``domain`` (optional)
    gives predicate parameter names for the KB items and tells whether the
    domain has move-distance costs; without it items are matched by position."""

    def __init__(self, client: FarmbotClient, garden, domain=None,
                 config: FarmbotActionConfig = FarmbotActionConfig()):
        self.client = client
        self.garden = garden
        self.domain = domain
        self.config = config
        self.action_names = frozenset(SERVED)
        self._extra_positions: Dict[str, Vec] = {}
        self._weed_points: Dict[str, WeedPoint] = {}
        self._tool_mounted: Optional[bool] = None
        self.device_commands = 0   # requests sent, for tests and benchmarks

    # --- lookup table -------------------------------------------------------------
    def point(self, name: str) -> Vec:
        """(x, y, z) mm of a position object; ActionFailed if it is unknown."""
        key = name.lower()
        if key in self._extra_positions:
            return self._extra_positions[key]
        m = _WEEDPOS.match(key)
        try:
            p = self.garden.location(key).point
            return (float(p.x), float(p.y), float(p.z))
        except (LookupError, FarmbotRosplanError, AttributeError):
            if m:  # a weed position from an earlier run: its coordinates are in its name
                return (float(m.group(1)), float(m.group(2)), self._soil_z())
            raise ActionFailed(f"unknown position {name!r}: not in garden {getattr(self.garden, 'name', '?')!r} "
                               f"and not a detected weed") from None

    def _tool(self, name: str):
        for tool in self.garden.tools:
            if tool.name.lower() == name.lower():
                return tool
        raise ActionFailed(f"unknown tool {name!r}: the garden has {[t.name for t in self.garden.tools]}")

    def _slot_of(self, position: str):
        for tool in self.garden.tools:
            if tool.slot.name.lower() == position.lower():
                return tool
        return None

    def _soil_z(self) -> float:
        zs = sorted(float(loc.point.z) for loc in self.garden.positions)
        return zs[len(zs) // 2] if zs else 0.0

    # --- dispatch ---------------------------------------------------------------------
    def execute(self, action, kb) -> ActionOutcome:
        name = action.name.lower()
        if name not in self.action_names:
            return ActionOutcome(False, f"the FarmBot action interface does not serve {name!r}")
        if name in NO_DEVICE_COMMAND:
            return ActionOutcome(True)
        args = self._typed_args(action, kb)
        wall0, clock0 = time.monotonic(), self._device_clock(fresh=False)
        try:
            updates = getattr(self, f"_do_{name}")(args, kb) or ()
        except ActionFailed as err:
            return ActionOutcome(False, f"{_show(action)}: {err}")
        except DeviceError as err:
            if "Emergency locked" in str(err) or "Device is locked" in str(err):
                return ActionOutcome(False, f"{_show(action)}: e-stop: {err}")
            return ActionOutcome(False, f"{_show(action)}: {err}")
        return ActionOutcome(True, "", tuple(updates), self._timing(name, wall0, clock0, updates))

    def _device_clock(self, fresh: bool) -> Optional[float]:
        """The simulated device's clock (status ``sim.clock``); None for a real FarmBot."""
        try:
            status = self.client.read_status() if fresh else self.client.status()
        except DeviceError:
            return None
        clock = ((status or {}).get("sim") or {}).get("clock")
        return float(clock) if clock is not None else None

    def _timing(self, name: str, wall0: float, clock0: Optional[float], updates) -> Tuple[Tuple[str, str], ...]:
        """How long the action took on the device: the simulator's clock, else wall time (a real FarmBot)."""
        wall = time.monotonic() - wall0
        clock1 = self._device_clock(fresh=True) if clock0 is not None else None
        device = clock1 - clock0 if clock1 is not None else wall
        info = [("device_seconds", f"{max(0.0, device):.3f}"), ("wall_seconds", f"{wall:.4f}")]
        if name == "detect_weed":
            found = sum(1 for kind, item in updates
                        if kind == UpdateKind.ADD_KNOWLEDGE and item.name == "weed-at")
            info.append(("weeds_found", str(found)))
        return tuple(info)

    def _typed_args(self, action, kb) -> "Args":
        try:
            op = kb.operator(action.name)
            types = [p.type.lower() for p in op.parameters]
        except Exception:  # KB unreachable or operator unknown: the action's own order
            types = [""] * len(action.parameters)
        if len(types) != len(action.parameters):
            types = [""] * len(action.parameters)
        return Args(tuple(action.args), tuple(types))

    def _send(self, *commands, timeout: Optional[float] = None) -> None:
        self.device_commands += 1
        self.client.request(*commands, timeout=timeout or self.config.command_timeout)

    # --- actions ----------------------------------------------------------------------
    def _do_move(self, args: "Args", kb) -> List:
        positions = args.of("position")
        if len(positions) < 2:
            raise ActionFailed(f"move needs two positions, got {args.values}")
        origin, target = positions[0], positions[1]
        self.point(origin)  # an unknown origin is a model error too
        x, y, z = self.point(target)
        cfg = self.config
        slot = self._slot_of(target)
        if slot is not None:  # wait in front of the slot, high; mount_tool/dismount_tool dock
            x, z = x + cfg.pull_out, cfg.safe_z
        if self._mounted():
            # up first where it stands: a z-only ``move`` needs no (possibly stale) position
            commands = [celery.move(z=cfg.safe_z, speed=cfg.speed),
                        celery.move_absolute(x, y, cfg.safe_z, cfg.speed)]
            if z < cfg.safe_z:
                commands.append(celery.move_absolute(x, y, z, cfg.speed))
        else:
            commands = [celery.move_absolute(x, y, z, cfg.speed)]
        self._send(*commands, timeout=cfg.move_timeout)
        return []

    def _lua_errors(self, since: int) -> List[str]:
        """Error logs since ``since``: a failing Lua tool helper still answers
        rpc_ok and only logs (toasts) its error (farmbot_os #1328)."""
        return [str(e.get("message", "")) for e in self.client.logs_since(since) if e.get("type") == "error"]

    def _do_pick_up_tool(self, args: "Args", kb) -> List:
        tool = self._tool(args.first("tool"))
        seq = self.client.log_seq
        self._send(celery.mount_tool(tool.display_name), timeout=self.config.move_timeout)
        errors = self._lua_errors(seq)
        if errors:
            self._tool_mounted = None
            raise ActionFailed(f'mount_tool("{tool.display_name}") failed: {"; ".join(errors)}')
        value = self.client.read_pin(TOOL_PIN, timeout=self.config.command_timeout)
        self.device_commands += 1
        self._tool_mounted = value == 0
        if value != 0:
            raise ActionFailed(f'mount_tool("{tool.display_name}") did not mount it: pin 63 reads {value:g} '
                               f"(0 = mounted)")
        return []

    def _do_put_down_tool(self, args: "Args", kb) -> List:
        tool = self._tool(args.first("tool"))
        seq = self.client.log_seq
        self._send(celery.dismount_tool(), timeout=self.config.move_timeout)
        errors = self._lua_errors(seq)
        if errors:
            self._tool_mounted = None
            raise ActionFailed(f"dismount_tool() failed: {'; '.join(errors)}")
        value = self.client.read_pin(TOOL_PIN, timeout=self.config.command_timeout)
        self.device_commands += 1
        self._tool_mounted = value == 0
        if value != 1:
            raise ActionFailed(f"dismount_tool() left the {tool.display_name} mounted: pin 63 reads {value:g} "
                               f"(1 = none)")
        return []

    def _do_pick_up_seed(self, args: "Args", kb) -> List:
        x, y, z = self.point(args.first("position"))
        low = z - self.config.seed_dip
        self._send(celery.write_pin(VACUUM_PIN, 1), celery.move_absolute(x, y, low, self.config.speed),
                   celery.move_absolute(x, y, z, self.config.speed), timeout=self.config.move_timeout)
        return []

    def _do_place_seed(self, args: "Args", kb) -> List:
        x, y, z = self.point(args.first("position"))
        low = z - self.config.planting_depth
        self._send(celery.move_absolute(x, y, low, self.config.speed), celery.write_pin(VACUUM_PIN, 0),
                   celery.move_absolute(x, y, z, self.config.speed), timeout=self.config.move_timeout)
        return []

    def _do_drop_seed(self, args: "Args", kb) -> List:
        self.point(args.first("position"))
        self._send(celery.write_pin(VACUUM_PIN, 0))
        return []

    def _do_check_need_water(self, args: "Args", kb) -> List:
        position, plant = args.first("position"), args.first("plant")
        self.point(position)
        value = self.client.read_pin(SOIL_PIN, celery.ANALOG, timeout=self.config.command_timeout)
        self.device_commands += 1
        moisture = value * 100.0 / ANALOG_MAX
        needs = moisture < self.config.moisture_threshold
        LOG.info("soil at %s (%s): pin 59 = %g -> %.1f %% moisture: %s", position, plant, value, moisture,
                 "needs water" if needs else "no water needed")
        sensed, other = ("need-water", "not-need-water") if needs else ("not-need-water", "need-water")
        return [(UpdateKind.REMOVE_KNOWLEDGE, self._fact(other, position, plant)),
                (UpdateKind.ADD_KNOWLEDGE, self._fact(sensed, position, plant))]

    def _do_water_plant(self, args: "Args", kb) -> List:
        self.point(args.first("position"))
        ms = self.config.watering_ms
        self._send(celery.write_pin(WATER_PIN, 1), celery.wait(ms), celery.write_pin(WATER_PIN, 0),
                   timeout=self.config.command_timeout + ms / 1000.0)
        return []

    def _do_detect_weed(self, args: "Args", kb) -> List:
        position, plant = args.first("position"), args.first("plant")
        px, py, pz = self.point(position)
        points = self.client.detect_weeds(timeout=self.config.command_timeout)
        self.device_commands += 1
        mine = [w for w in points if math.hypot(w.x - px, w.y - py) <= self.config.weed_match_radius]
        LOG.info("plant-detection at %s: %d weed(s) near %s", position, len(mine), plant)
        cleanup = self._dead_weed_positions(kb)
        if not mine:
            return cleanup + [(UpdateKind.REMOVE_KNOWLEDGE, self._fact("weeds-left", plant, "")),
                              (UpdateKind.ADD_KNOWLEDGE, self._fact("no-weed-at", position))]
        if len(mine) > self.config.max_weed_count:
            raise ActionFailed(f"{len(mine)} weeds near {position}: more than max_weed_count "
                               f"{self.config.max_weed_count}")
        updates = cleanup + [(UpdateKind.REMOVE_KNOWLEDGE, self._fact("no-weed-at", position))]
        new_positions = []
        for i, w in enumerate(mine):
            ident = w.id if w.id is not None else f"{int(round(w.x))}{int(round(w.y))}"
            weed = f"weed{ident}"
            wpos = f"weedpos{ident}_x{int(round(w.x))}_y{int(round(w.y))}"
            self._extra_positions[wpos] = (w.x, w.y, pz)
            self._weed_points[weed] = w
            new_positions.append(wpos)
            updates += [(UpdateKind.ADD_KNOWLEDGE, _instance(weed, "weed")),
                        (UpdateKind.ADD_KNOWLEDGE, _instance(wpos, "position")),
                        (UpdateKind.ADD_KNOWLEDGE, self._fact("weed-at", wpos, weed, plant))]
        if self._has_predicate("weeds-left"):
            k = len(mine)
            for n in range(1, k + 1):
                updates.append((UpdateKind.ADD_KNOWLEDGE, _instance(f"weeds{n}", "weedcount")))
                updates.append((UpdateKind.ADD_KNOWLEDGE, self._fact("one-less", f"weeds{n}", f"weeds{n - 1}")))
            updates += [(UpdateKind.REMOVE_KNOWLEDGE, self._fact("weeds-left", plant, "")),
                        (UpdateKind.ADD_KNOWLEDGE, self._fact("weeds-left", plant, f"weeds{k}"))]
        # positions removed by the cleanup above get no distances
        updates += self._distances(new_positions, kb, exclude={item.name for _, item in cleanup})
        return updates

    def _do_remove_weed(self, args: "Args", kb) -> List:
        positions = args.of("position")
        if not positions:
            raise ActionFailed(f"remove_weed needs the weed's position, got {args.values}")
        x, y, z = self.point(positions[0])
        self._send(celery.move_absolute(x, y, z - self.config.weeding_depth, self.config.speed),
                   celery.move_absolute(x, y, z, self.config.speed), timeout=self.config.move_timeout)
        weeds = args.of("weed")
        # the pulled weed is gone: drop its object (its position may still be where the gantry is;
        # detect_weed drops dead weed positions later)
        return [(UpdateKind.REMOVE_KNOWLEDGE, _instance(weeds[0], "weed"))] if weeds else []

    def _dead_weed_positions(self, kb) -> List:
        """Weed positions this interface made whose weeds are gone and where
        the gantry is not: removed so later problems stay small."""
        try:
            alive = {i.args[0] for i in kb.propositions("weed-at")} | {i.args[0] for i in kb.propositions("farmbot-at")}
            mine = [n for n in kb.instances("position") if _WEEDPOS.match(n)]
        except Exception:  # a KB client without these reads: keep everything
            return []
        return [(UpdateKind.REMOVE_KNOWLEDGE, _instance(n, "position")) for n in mine if n not in alive]

    # --- helpers -------------------------------------------------------------------------
    def _mounted(self) -> bool:
        if self._tool_mounted is None:
            self._tool_mounted = self.client.read_pin(TOOL_PIN, timeout=self.config.command_timeout) == 0
            self.device_commands += 1
        return self._tool_mounted

    def _has_predicate(self, name: str) -> bool:
        if self.domain is None:
            return True
        try:
            self.domain.predicate(name)
            return True
        except Exception:
            return False

    def _keys(self, predicate: str, n: int) -> Sequence[str]:
        if self.domain is not None:
            try:
                params = self.domain.predicate(predicate).parameters
                if len(params) == n:
                    return [p.name.lstrip("?").lower() for p in params]
            except Exception:
                pass
        return [""] * n

    def _fact(self, predicate: str, *args: str) -> KnowledgeItem:
        return KnowledgeItem(ItemKind.FACT, name=predicate,
                             values=tuple(zip(self._keys(predicate, len(args)), args)))

    def _distances(self, new_positions: Sequence[str], kb, exclude=frozenset()) -> List:
        """(move-distance a b) both ways between each new weed position and
        every position of the KB, when the domain has that function."""
        if not new_positions or not self._has_function("move-distance", kb):
            return []
        try:
            known = [i.name if hasattr(i, "name") else str(i)
                     for i in kb.instances("position", include_constants=True)]
        except TypeError:
            known = list(kb.instances("position"))
        known = sorted((set(known) - set(exclude)) | set(new_positions))
        metric = getattr(self.garden, "distance_metric", "euclidean")
        keys = self._function_keys("move-distance")
        out = []
        for a in new_positions:
            for b in known:
                if a == b:
                    continue
                try:
                    d = _distance(self.point(a), self.point(b), metric)
                except ActionFailed:
                    continue  # a KB position the garden does not place: no distance to give
                for u, v in ((a, b), (b, a)):
                    out.append((UpdateKind.ADD_KNOWLEDGE, KnowledgeItem(
                        ItemKind.FUNCTION, name="move-distance", values=tuple(zip(keys, (u, v))), function_value=d)))
        return out

    def _has_function(self, name: str, kb) -> bool:
        if self.domain is not None:
            return any(f.name.lower() == name for f in getattr(self.domain, "functions", ()))
        try:
            return bool(kb.functions(name))
        except Exception:
            return False

    def _function_keys(self, name: str) -> Sequence[str]:
        if self.domain is not None:
            for f in getattr(self.domain, "functions", ()):
                if f.name.lower() == name:
                    return [p.name.lstrip("?").lower() for p in f.parameters]
        return ["", ""]


@dataclass(frozen=True)
class Args:
    """An action's objects with the operator's parameter types."""

    values: Tuple[str, ...]
    types: Tuple[str, ...]

    def of(self, type_name: str) -> List[str]:
        typed = [v for v, t in zip(self.values, self.types) if t == type_name]
        return typed

    def first(self, type_name: str) -> str:
        found = self.of(type_name)
        if not found:
            raise ActionFailed(f"no {type_name} among the action's objects {self.values}")
        return found[0]


def _instance(name: str, type_name: str) -> KnowledgeItem:
    return KnowledgeItem(ItemKind.INSTANCE, name=name, type=type_name)


def _distance(a: Vec, b: Vec, metric: str) -> float:
    if metric == "manhattan":
        return float(round(abs(a[0] - b[0]) + abs(a[1] - b[1])))
    return float(round(math.hypot(a[0] - b[0], a[1] - b[1])))


def _show(action) -> str:
    return f"({' '.join([action.name, *action.args])})"
