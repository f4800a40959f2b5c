"""FarmbotActionInterface: ROSPlan dispatch actions -> FarmBot commands (thesis VI-B, Algorithm 1).

Position objects become (x, y, z) mm through the garden (the thesis's lookup
table). The coordinates of the weeds the camera saw around each plant are kept
here, not in the KB (thesis Appendix B: the KB has ``(weed-at ?x)`` on the
plant's position), so the planning problem does not grow with the weeds. Each
action is one or more blocking requests on the one ``FarmbotClient``; the first
failure (rpc_error, no reply in time, an e-stop, an unknown position) ends the
action with ACTION_FAILED and its reason, and nothing more is sent for it. After an
e-stop (reason "e-stop: ..."; the controller stops the run) the failure carries the KB
updates that put ``farmbot-at`` where the gantry stopped (device_sync.stop_updates); a
stop between positions becomes the position ``stoppos``, whose coordinates are kept here.
After a device fault (it rebooted, went silent, a reply or the connection was lost:
farmbot.client watches its pings and uptime) the action waits up to ``recover_timeout``
for the device to be back and idle, then fails with the reason and the KB updates that
bring the KB into line with the device (position, tool by pin 63), so the replan starts
from the true state; a reboot between actions fails the next one the same way. With a
``motion`` model each request's timeout is derived from its moves (``time_margin`` x the
device's move time + ``command_timeout``, at most ``move_timeout``) instead of one fixed bound.

| action | device commands |
|---|---|
| move ?from ?to | move_absolute; with a tool mounted: up to safe Z, across, down. A tool slot is approached in front of it (x + pull_out) at safe Z: the Lua helpers dock themselves |
| pick_up_tool ?x ?t | lua mount_tool("<display name>"); no error log from it, then read_pin 63 must be 0 |
| put_down_tool ?x ?t ?tr | lua dismount_tool(); no error log from it, then read_pin 63 must be 1 |
| pick_up_seed ?x ?s ?c | vacuum (pin 9) on over the tray, lower by seed_dip, lift |
| place_seed ?x ?s ?p | lower by planting_depth, vacuum off (releases the seed), lift |
| drop_seed ?x ?s | vacuum off over the bin |
| check_need_water ?x ?p | read_pin 59 (analog) -> moisture % = value * 100 / 1023; below the threshold (the position's crop's, else moisture_threshold) adds (need-water ?x ?p), else (not-need-water ?x ?p), removing the other; a domain with (moisture ?p) also gets the reading as (= (moisture ?p) X) |
| water_plant ?x ?p | pin 8 on, wait watering_ms, pin 8 off (one request). The numeric domain: the millilitres the plan dispenses, its (increase (water-used) ML) evaluated in the KB before the action, as FarmBot OS's dispense: pin 8 on, wait ML / flow_rate_ml_per_s (the garden's watering nozzle), off; feedback `planned_ml` |

Each action's feedback also carries what the simulated device measured since the previous action
(its status ``sim.measures``): `stress_plant_s`, `water_ml`, `runoff_ml` (issue 21).
| detect_weed ?x ?p | execute_script plant-detection; the weeds within weed_match_radius of ?x are kept as the plant's weeds: (weed-at ?x), else (no-weed-at ?x); feedback `weeds_found` = weeds not seen before |
| remove_weed ?x | visits each kept weed of ?x in a short order (nearest neighbour, then 2-opt) with the weeder at working height (?x's z): across, down by weeding_depth, up; one request per weed, all queued at once, so each reply says whether that weed was pulled; any failure fails the action with the weeds still standing, which a replan removes; feedback `weeds_removed` |
| fill_plant ?x ?p | the processes domain (issue 21): as water_plant, the ml of its own (increase (water-used) ML) (to the crop's maximum) |
| skip_watering_plant, skip_removing_weed | nothing is sent (thesis VII-B) |
| wait_for_next_visit, next_visit, confirm_watered, confirm_filled | nothing is sent: the processes domain's wait for the plants' next visit, which the transitions after it are |
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

from farmbot_rosplan.dispatch.action_interface import ActionInterface, ActionOutcome
from farmbot_rosplan.dispatch.actions import (INFO_DEVICE_SECONDS, INFO_MEASURES, INFO_MOVE_MM, INFO_PLANNED_ML,
                                              INFO_WALL_SECONDS, INFO_WEEDS_FOUND, INFO_WEEDS_REMOVED)
from farmbot_rosplan.errors import (E_STOP, DeviceError, FarmbotRosplanError, InputError, KnowledgeError, PddlError,
                                    is_fault)
from farmbot_rosplan.farmbot import celery
from farmbot_rosplan.farmbot.client import FarmbotClient, WeedPoint
from farmbot_rosplan.farmbot.constants import (DEFAULT_FLOW_RATE_ML_PER_S, LOCKED_PHRASES, MAX_DISPENSE_ML,
                                              SOIL_PIN, THESIS_WATERING_MS, TOOL_PIN, VACUUM_PIN, WATER_PIN,
                                              analog_to_moisture)
from farmbot_rosplan.farmbot.device_sync import (MOVE_DISTANCE, STOP_POSITION, SyncResult, read_device,
                                                 stop_updates, sync_updates)
from farmbot_rosplan.kb.interface import KnowledgeInterface, KnowledgeUnreachable
from farmbot_rosplan.kb.items import AssignOp, ItemKind, KnowledgeItem, UpdateKind
from farmbot_rosplan.pddl.model import FunctionTerm, evaluate

LOG = logging.getLogger(__name__)
Vec = Tuple[float, float, float]

NO_DEVICE_COMMAND = frozenset({"skip_watering_plant", "skip_removing_weed",
                               # the processes domain's wait for the next visit (issue 21): the
                               # transitions that follow are the wait
                               "wait_for_next_visit", "next_visit", "confirm_watered", "confirm_filled"})
SERVED = frozenset({"move", "pick_up_tool", "put_down_tool", "pick_up_seed", "place_seed", "drop_seed",
                    "check_need_water", "water_plant", "fill_plant", "detect_weed", "remove_weed"}) | NO_DEVICE_COMMAND


class ActionFailed(FarmbotRosplanError):
    """An action that cannot be carried out; the message is the reason."""


@dataclass(frozen=True)
class FarmbotActionConfig:
    safe_z: float = 0.0
    pull_out: float = 100.0            # mm in front of a tool slot (+X) where the gantry waits
    speed: int = 100                   # % of each axis's maximum
    moisture_threshold: float = 50.0   # % (thesis VIII-B3): below it the plant needs water
    watering_ms: int = THESIS_WATERING_MS   # water pin on-time of the thesis's fixed watering
    seed_dip: float = 20.0             # mm lowered into the seed tray to pick a seed
    planting_depth: float = 20.0       # mm lowered to place a seed
    weeding_depth: float = 20.0        # mm the weeder goes into the soil
    weed_match_radius: float = 150.0   # mm: detected weeds this near the plant belong to it
    move_timeout: float = 600.0        # s (real): the most one move or tool change may take to answer
    command_timeout: float = 60.0      # s for everything else
    recover_timeout: float = 120.0     # s to wait for a faulted device to be back before failing the action
    #: the gantry's motion (sim.motion.MotionModel or alike: ``duration(start, end, speed) -> s``);
    #: None = every move gets move_timeout
    motion: Any = None
    time_margin: float = 3.0           # real seconds allowed per second of the motion model's move time

    def __post_init__(self) -> None:
        if not 1 <= self.speed <= 100:
            raise InputError(f"speed must be 1-100 %, not {self.speed}", "FarmbotActionConfig.speed")
        if self.move_timeout <= 0 or self.command_timeout <= 0 or self.recover_timeout <= 0:
            raise InputError(f"timeouts must be positive, not {self.move_timeout}/{self.command_timeout}/"
                             f"{self.recover_timeout}", "FarmbotActionConfig")
        if self.time_margin < 1:
            raise InputError(f"time_margin must be >= 1, not {self.time_margin}", "FarmbotActionConfig.time_margin")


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
        #: plant position -> the weeds the camera saw around it and not yet removed
        self._weeds: Dict[str, Tuple[WeedPoint, ...]] = {}
        self._tool_mounted: Optional[bool] = None
        #: position objects added for where an e-stop left the gantry -> (x, y, z)
        self._stops: Dict[str, Vec] = {}
        self.device_commands = 0   # requests sent, for tests and benchmarks
        #: the simulated device's measures (status sim.measures) at the end of the last action: each
        #: action's feedback carries the change since (None: not read yet; a real FarmBot has none)
        self._measures: Optional[Dict[str, float]] = None
        self._reboots_seen = getattr(client, "reboots", 0)   # the device's reboots the KB has been synced after

    # --- lookup table -------------------------------------------------------------
    def point(self, name: str) -> Vec:
        """(x, y, z) mm of a position object; ActionFailed if it is unknown."""
        if name.lower() in self._stops:
            return self._stops[name.lower()]
        try:
            p = self.garden.location(name.lower()).point
            return (float(p.x), float(p.y), float(p.z))
        except (LookupError, FarmbotRosplanError, AttributeError):
            raise ActionFailed(f"unknown position {name!r}: not in garden "
                               f"{getattr(self.garden, 'name', '?')!r}") from None

    def weeds_at(self, position: str) -> Tuple[WeedPoint, ...]:
        """The weeds detected around the plant at ``position`` and not yet removed."""
        return self._weeds.get(position.lower(), ())

    def kept_state(self) -> dict:
        """What this interface keeps of the world, for the farm store: the weeds per plant
        position, where e-stops left the gantry and the device's last status."""
        return {"weeds": {pos: [[w.x, w.y, w.radius, w.id] for w in weeds] for pos, weeds in self._weeds.items()},
                "stops": {name: list(p) for name, p in self._stops.items()},
                "status": _recorded_status(self.client.status())}

    def restore_kept_state(self, data: dict) -> None:
        """The weeds back from ``kept_state`` (the status is only a record: a resume reads the device)."""
        try:
            weeds = {str(pos).lower(): tuple(WeedPoint(float(x), float(y), float(r), None if i is None else int(i))
                                             for x, y, r, i in points)
                     for pos, points in data.get("weeds", {}).items()}
            stops = {str(name).lower(): (float(x), float(y), float(z))
                     for name, (x, y, z) in (data.get("stops") or {}).items()}
        except (TypeError, ValueError, AttributeError) as err:
            raise InputError(f"malformed kept weeds or stops: {err!r}",
                             "FarmbotActionInterface.restore_kept_state") from None
        self._weeds = {pos: points for pos, points in weeds.items() if points}
        self._stops = stops
        self._tool_mounted = None      # read from pin 63 when next needed

    def sync_with_device(self, kb: KnowledgeInterface) -> SyncResult:
        """Brings the KB into line with the device, before the first plan (every start, and a
        resume): where the gantry is and which tool it carries (pin 63). Raises DeviceError when
        the device does not answer and KnowledgeError when the KB refuses the updates."""
        result = self._device_sync(kb)
        if result.updates:
            kb.update_array([k for k, _ in result.updates], [i for _, i in result.updates])
        return result

    def _device_sync(self, kb: KnowledgeInterface) -> SyncResult:
        """The KB updates that make it agree with the device now (not applied)."""
        reboots = getattr(self.client, "reboots", 0)
        view = read_device(self.client, timeout=self.config.command_timeout)
        facts = [f for name in ("farmbot-at", "carry-tool", "tool-at", "tool-mount-free")
                 for f in kb.propositions(name)]
        result = sync_updates(view, self.garden, facts, keys=self._keys, pull_out=self.config.pull_out,
                              stop=True, distances=self._has_distances())
        if any(i.name == STOP_POSITION for _, i in result.updates):
            self._stops[STOP_POSITION] = view.position
        self._tool_mounted = view.tool_mounted
        self._reboots_seen = reboots
        self._measures = _device_measures(self.client.status())
        return result

    def _after_fault(self, action, err: Exception, kb: KnowledgeInterface) -> ActionOutcome:
        """A device fault: the failure with the KB brought into line with the device once it is back."""
        reason = f"{_show(action)}: {err}"
        self._tool_mounted = None
        try:
            waited = self.client.wait_responsive(self.config.recover_timeout)
            sync = self._device_sync(kb)
        except (DeviceError, KnowledgeError, KnowledgeUnreachable) as why:
            LOG.warning("%s; the KB could not be brought into line with the device: %s", reason, why)
            return ActionOutcome(False, f"{reason}; the KB could not be brought into line with the device: {why}")
        notes = "; ".join(sync.notes) or "the KB agrees with it"
        LOG.warning("%s; the device is back (after %.1f s): %s", reason, waited, notes)
        return ActionOutcome(False, f"{reason}; the device is back (after {waited:.0f} s): {notes}", sync.updates)

    def _has_distances(self) -> bool:
        return self.domain is not None and any(f.name == MOVE_DISTANCE for f in self.domain.functions)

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

    # --- dispatch ---------------------------------------------------------------------
    def execute(self, action, kb: KnowledgeInterface) -> ActionOutcome:
        name = action.name.lower()
        if name not in self.action_names:
            return ActionOutcome(False, f"the FarmBot action interface does not serve {name!r}")
        if name in NO_DEVICE_COMMAND:
            return ActionOutcome(True)
        args = self._typed_args(action, kb)
        if getattr(self.client, "reboots", 0) != self._reboots_seen:
            # it rebooted since the last action (at home, no tool, nothing queued): not the KB's state
            return self._after_fault(action, DeviceError(
                f"{self.client.config.device} {self.client.last_reboot} before this action"), kb)
        wall0, clock0 = time.monotonic(), self._device_clock(fresh=False)
        try:
            done = getattr(self, f"_do_{name}")(args, kb)
            done = done if isinstance(done, _Done) else _Done(tuple(done or ()))
        except (ActionFailed, DeviceError) as err:   # remove_weed's ActionFailed may carry an e-stop
            if any(phrase in str(err) for phrase in LOCKED_PHRASES):
                return self._estopped(action, args, err)
            if is_fault(str(err)):
                return self._after_fault(action, err, kb)
            return ActionOutcome(False, f"{_show(action)}: {err}")
        return ActionOutcome(True, "", done.updates, self._timing(wall0, clock0) + done.info + self._measured())

    def _estopped(self, action, args: "Args", err: Exception) -> ActionOutcome:
        """The failure of an e-stopped action, with the KB updates that record where the gantry
        stopped (the KB still has the action's position: a failed action has no effects)."""
        reason = f"{_show(action)}: {E_STOP} {err}"
        positions = args.of("position")
        try:
            status = self.client.read_status(timeout=self.config.command_timeout)
        except DeviceError:     # answered while locked; if not, the last status sent
            status = self.client.status()
        pos = ((status or {}).get("location_data") or {}).get("position") or {}
        try:
            point = (float(pos["x"]), float(pos["y"]), float(pos["z"]))
        except (KeyError, TypeError, ValueError):
            return ActionOutcome(False, f"{reason}; the device did not say where it stopped: the KB keeps "
                                        f"farmbot-at {positions[0] if positions else '?'}")
        if not positions or not all(math.isfinite(v) for v in point):
            return ActionOutcome(False, reason)
        sync = stop_updates(point, self.garden, [positions[0]], keys=self._keys, pull_out=self.config.pull_out,
                            distances=self._has_distances())
        if any(i.name == STOP_POSITION for _, i in sync.updates):
            self._stops[STOP_POSITION] = point
        LOG.warning("%s: %s", reason, "; ".join(sync.notes))
        return ActionOutcome(False, f"{reason}; {'; '.join(sync.notes)}", sync.updates)

    def _device_clock(self, fresh: bool) -> Optional[float]:
        """The simulated device's clock (status ``sim.clock``); None for a real FarmBot."""
        try:
            status = self.client.read_status() if fresh else self.client.status()
        except DeviceError:
            return None
        clock = ((status or {}).get("sim") or {}).get("clock")
        return float(clock) if clock is not None else None

    def _timing(self, wall0: float, clock0: Optional[float]) -> Tuple[Tuple[str, str], ...]:
        """How long the action took on the device: the simulator's clock, else wall time (a real FarmBot)."""
        wall = time.monotonic() - wall0
        clock1 = self._device_clock(fresh=True) if clock0 is not None else None
        device = clock1 - clock0 if clock1 is not None else wall
        return ((INFO_DEVICE_SECONDS, f"{max(0.0, device):.3f}"), (INFO_WALL_SECONDS, f"{wall:.4f}"))

    def _measured(self) -> Tuple[Tuple[str, str], ...]:
        """What the simulated device measured since the last action (its latest status, which
        ``_timing`` has just read); () for a device that does not say (a real FarmBot)."""
        now = _device_measures(self.client.status())
        if now is None:
            return ()
        before, self._measures = self._measures, now
        return tuple((k, f"{max(0.0, now[k] - (before or {}).get(k, 0.0)):.3f}") for k in INFO_MEASURES)

    def _typed_args(self, action, kb: KnowledgeInterface) -> "Args":
        try:
            op = kb.operator(action.name)
            types = [p.type.lower() for p in op.parameters]
        except (KnowledgeError, KnowledgeUnreachable):  # operator unknown or KB unreachable: the action's own order
            types = [""] * len(action.parameters)
        if len(types) != len(action.parameters):
            types = [""] * len(action.parameters)
        return Args(tuple(action.args), tuple(types))

    def _send(self, *commands, timeout: Optional[float] = None) -> None:
        self.device_commands += 1
        self.client.request(*commands, timeout=timeout or self.config.command_timeout)

    def _move_bound(self, *points: Vec, start: Optional[Vec] = None) -> float:
        """Real seconds a request moving through ``points`` may take: time_margin x the motion
        model's move time from where the gantry is (its last status) + command_timeout, at most
        move_timeout; move_timeout without a motion model or a known position."""
        cfg = self.config
        here = start or self._gantry_xyz()
        if cfg.motion is None or here is None or not points:
            return cfg.move_timeout
        seconds = 0.0
        for p in points:
            seconds += float(cfg.motion.duration(here, p, cfg.speed))
            here = p
        return min(cfg.move_timeout, cfg.time_margin * seconds + cfg.command_timeout)

    def _tool_change_bound(self, tool) -> float:
        """A Lua mount_tool/dismount_tool: above the slot at safe Z, down, out along +X, up."""
        p = tool.slot.point
        x, y, z, cfg = float(p.x), float(p.y), float(p.z), self.config
        return self._move_bound((x + cfg.pull_out, y, cfg.safe_z), (x + cfg.pull_out, y, z), (x, y, z),
                                (x + cfg.pull_out, y, z), (x + cfg.pull_out, y, cfg.safe_z))

    def _gantry_xyz(self) -> Optional[Vec]:
        pos = ((self.client.status() or {}).get("location_data") or {}).get("position") or {}
        try:
            point = (float(pos["x"]), float(pos["y"]), float(pos["z"]))
        except (KeyError, TypeError, ValueError):
            return None
        return point if all(math.isfinite(v) for v in point) else None

    # --- actions ----------------------------------------------------------------------
    def _do_move(self, args: "Args", kb) -> List:
        positions = args.of("position")
        if len(positions) < 2:
            raise ActionFailed(f"move needs two positions, got {args.values}")
        origin, target = positions[0], positions[1]
        x0, y0, _ = self.point(origin)  # an unknown origin is a model error too
        x, y, z = self.point(target)
        # the route's length as the garden's coordinates give it (the report's move_mm; z is not travel)
        done = _Done((), ((INFO_MOVE_MM, f"{math.hypot(x - x0, y - y0):.1f}"),))
        cfg = self.config
        slot = self._slot_of(target)
        if slot is not None:  # wait in front of the slot, high; mount_tool/dismount_tool dock
            x, z = x + cfg.pull_out, cfg.safe_z
        if self._mounted():
            # up first where it stands: a z-only ``move`` needs no (possibly stale) position
            commands = [celery.move(z=cfg.safe_z, speed=cfg.speed),
                        celery.move_absolute(x, y, cfg.safe_z, cfg.speed)]
            here = self._gantry_xyz()
            path = [(here[0], here[1], cfg.safe_z)] if here else []
            path.append((x, y, cfg.safe_z))
            if z < cfg.safe_z:
                commands.append(celery.move_absolute(x, y, z, cfg.speed))
                path.append((x, y, z))
            bound = self._move_bound(*path) if here else cfg.move_timeout
        else:
            commands = [celery.move_absolute(x, y, z, cfg.speed)]
            bound = self._move_bound((x, y, z))
        self._send(*commands, timeout=bound)
        return done

    def _lua_errors(self, since: int) -> List[str]:
        """Error logs since ``since``: a failing Lua tool helper still answers
        rpc_ok and only logs (toasts) its error (farmbot_os #1328)."""
        return [str(e.get("message", "")) for e in self.client.logs_since(since) if e.get("type") == "error"]

    def _do_pick_up_tool(self, args: "Args", kb) -> List:
        tool = self._tool(args.first("tool"))
        seq = self.client.log_seq
        self._send(celery.mount_tool(tool.display_name), timeout=self._tool_change_bound(tool))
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
        self._send(celery.dismount_tool(), timeout=self._tool_change_bound(tool))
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
                   celery.move_absolute(x, y, z, self.config.speed), timeout=self._move_bound((x, y, low), (x, y, z)))
        return []

    def _do_place_seed(self, args: "Args", kb) -> List:
        x, y, z = self.point(args.first("position"))
        low = z - self.config.planting_depth
        self._send(celery.move_absolute(x, y, low, self.config.speed), celery.write_pin(VACUUM_PIN, 0),
                   celery.move_absolute(x, y, z, self.config.speed), timeout=self._move_bound((x, y, low), (x, y, z)))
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
        moisture = analog_to_moisture(value)
        needs = moisture < self._threshold(position)
        LOG.info("soil at %s (%s): pin 59 = %g -> %.1f %% moisture: %s", position, plant, value, moisture,
                 "needs water" if needs else "no water needed")
        sensed, other = ("need-water", "not-need-water") if needs else ("not-need-water", "need-water")
        updates = [(UpdateKind.REMOVE_KNOWLEDGE, self._fact(other, position, plant)),
                   (UpdateKind.ADD_KNOWLEDGE, self._fact(sensed, position, plant))]
        if self._has_function("moisture"):     # the numeric domain: the reading itself (issue 21)
            updates.append((UpdateKind.ADD_KNOWLEDGE, KnowledgeItem(
                ItemKind.FUNCTION, name="moisture", values=tuple(zip(self._function_keys("moisture", 1), (plant,))),
                function_value=round(moisture, 2), assign_op=int(AssignOp.ASSIGN))))
        return updates

    def _threshold(self, position: str) -> float:
        """Below it the plant at ``position`` needs water: its crop's (common/crops.json) where the
        garden names one, else moisture_threshold (the thesis's 50 %)."""
        crop = getattr(self.garden, "crop_of", lambda _p: None)(position)
        if crop is None:
            return self.config.moisture_threshold
        from farmbot_rosplan.garden.crops import load_crops
        return load_crops().crop(crop).threshold

    def _do_water_plant(self, args: "Args", kb, operator: str = "water_plant") -> "_Done":
        position = args.first("position")
        self.point(position)
        ml = self._planned_ml(args, kb, operator)
        if ml is None:         # the thesis's fixed watering
            ms = self.config.watering_ms
            self._send(celery.write_pin(WATER_PIN, 1), celery.wait(ms), celery.write_pin(WATER_PIN, 0),
                       timeout=self.config.command_timeout + ms / 1000.0)
            return _Done()
        commands, seconds = dispense_commands(ml, self.flow_rate())
        LOG.info("%s at %s: %.1f ml at %g ml/s: valve open %.2f s", operator, position, ml, self.flow_rate(), seconds)
        self._send(*commands, timeout=self.config.command_timeout + seconds)
        return _Done((), ((INFO_PLANNED_ML, f"{ml:.3f}"),))

    def _do_fill_plant(self, args: "Args", kb) -> "_Done":
        """The processes domain's watering to the crop's maximum: as water_plant, by its own amount."""
        return self._do_water_plant(args, kb, "fill_plant")

    def flow_rate(self) -> float:
        """ml/s of the garden's watering nozzle (its flow_rate_ml_per_s; DEFAULT_FLOW_RATE_ML_PER_S if none)."""
        for tool in getattr(self.garden, "tools", ()):
            if tool.name == "wateringnozzle" and getattr(tool, "flow_rate_ml_per_s", None):
                return float(tool.flow_rate_ml_per_s)
        return DEFAULT_FLOW_RATE_ML_PER_S

    def _planned_ml(self, args: "Args", kb, operator: str = "water_plant") -> Optional[float]:
        """The millilitres the plan dispenses with this water_plant (or fill_plant): its operator's
        ``(increase (water-used) X)`` evaluated over the KB's function values before the action
        (PDDL 2.1); None for a domain without (water-used) (the thesis's fixed watering)."""
        if self.domain is None:
            return None
        try:
            op = self.domain.operator(operator)
        except PddlError:
            return None
        effects = [e for e in op.ground(args.values).numeric_effects
                   if e.fluent.name == "water-used" and e.op == "increase"]
        if not effects:
            return None
        tables: Dict[str, Dict[Tuple[str, ...], float]] = {}

        def lookup(term: FunctionTerm) -> float:
            if term.name not in tables:
                tables[term.name] = {i.args: i.function_value for i in kb.functions(term.name)}
            try:
                return tables[term.name][term.args]
            except KeyError:
                raise ActionFailed(f"the KB has no value of {term}: the amount to water is unknown") from None
        try:
            ml = evaluate(effects[0].value, lookup)
        except (PddlError, KnowledgeError, KnowledgeUnreachable) as err:
            raise ActionFailed(f"cannot compute the amount to water: {err}") from None
        return ml

    def _has_function(self, name: str) -> bool:
        return self.domain is not None and any(f.name == name for f in self.domain.functions)

    def _function_keys(self, name: str, n: int) -> Sequence[str]:
        try:
            params = self.domain.function(name).parameters
            if len(params) == n:
                return [p.name.lstrip("?").lower() for p in params]
        except (PddlError, AttributeError):
            pass
        return [""] * n

    def _do_detect_weed(self, args: "Args", kb) -> "_Done":
        position, plant = args.first("position"), args.first("plant")
        px, py, _ = self.point(position)
        points = self.client.detect_weeds(timeout=self.config.command_timeout)
        self.device_commands += 1
        mine = tuple(w for w in points if math.hypot(w.x - px, w.y - py) <= self.config.weed_match_radius)
        known = {_weed_key(w) for weeds in self._weeds.values() for w in weeds}
        new = sum(1 for w in mine if _weed_key(w) not in known)
        LOG.info("plant-detection at %s: %d weed(s) around %s (%d not seen before)", position, len(mine), plant, new)
        key = position.lower()
        if mine:
            self._weeds[key] = mine
        else:
            self._weeds.pop(key, None)
        sensed, other = ("weed-at", "no-weed-at") if mine else ("no-weed-at", "weed-at")
        return _Done(((UpdateKind.REMOVE_KNOWLEDGE, self._fact(other, position)),
                      (UpdateKind.ADD_KNOWLEDGE, self._fact(sensed, position))),
                     ((INFO_WEEDS_FOUND, str(new)),))

    def _do_remove_weed(self, args: "Args", kb) -> "_Done":
        position = args.first("position")
        px, py, pz = self.point(position)
        cfg = self.config
        order = weeding_order(self._gantry_xy((px, py)), self.weeds_at(position))
        # One request per weed, all sent at once: the device runs them first in first out and
        # answers each, so a reply says which weed was pulled without a round trip between
        # weeds (at a time scale of 200 a 50 ms round trip is 10 device seconds of garden ageing).
        pending, failures = [], []
        path: List[Vec] = []      # queued first in first out: each reply waits for the weeds before it
        for w in order:
            path += [(w.x, w.y, pz), (w.x, w.y, pz - cfg.weeding_depth), (w.x, w.y, pz)]
            try:
                pending.append((w, self.client.submit(
                    celery.move_absolute(w.x, w.y, pz, cfg.speed),
                    celery.move_absolute(w.x, w.y, pz - cfg.weeding_depth, cfg.speed),
                    celery.move_absolute(w.x, w.y, pz, cfg.speed), timeout=self._move_bound(*path))))
                self.device_commands += 1
            except DeviceError as err:
                failures.append((w, str(err)))
        removed = 0
        for w, request in pending:
            try:
                request.wait()
            except DeviceError as err:
                failures.append((w, str(err)))
                continue
            removed += 1
            self._forget_weed(w)
        if failures:
            w, why = failures[0]
            raise ActionFailed(f"removed {removed} of the {len(order)} weeds around {position}; {len(failures)} "
                               f"still standing, the first at ({w.x:.0f}, {w.y:.0f}): {why}")
        LOG.info("remove_weed at %s: %d weed(s) removed", position, removed)
        return _Done((), ((INFO_WEEDS_REMOVED, str(removed)),))

    def _forget_weed(self, weed: WeedPoint) -> None:
        """A removed weed leaves every plant's list (a weed can be in the camera's view of two plants)."""
        key = _weed_key(weed)
        for position in list(self._weeds):
            rest = tuple(w for w in self._weeds[position] if _weed_key(w) != key)
            if rest:
                self._weeds[position] = rest
            else:
                del self._weeds[position]

    def _gantry_xy(self, default: Tuple[float, float]) -> Tuple[float, float]:
        status = self.client.status() or {}
        pos = (status.get("location_data") or {}).get("position") or {}
        try:
            return (float(pos["x"]), float(pos["y"]))
        except (KeyError, TypeError, ValueError):
            return default

    # --- helpers -------------------------------------------------------------------------
    def _mounted(self) -> bool:
        if self._tool_mounted is None:
            self._tool_mounted = self.client.read_pin(TOOL_PIN, timeout=self.config.command_timeout) == 0
            self.device_commands += 1
        return self._tool_mounted

    def _keys(self, predicate: str, n: int) -> Sequence[str]:
        if self.domain is not None:
            try:
                params = self.domain.predicate(predicate).parameters
                if len(params) == n:
                    return [p.name.lstrip("?").lower() for p in params]
            except PddlError:   # not a predicate of the domain: matching by position
                pass
        return [""] * n

    def _fact(self, predicate: str, *args: str) -> KnowledgeItem:
        return KnowledgeItem(ItemKind.FACT, name=predicate,
                             values=tuple(zip(self._keys(predicate, len(args)), args)))


def dispense_commands(ml: float, flow_rate_ml_per_s: float) -> Tuple[Tuple[dict, ...], float]:
    """``ml`` millilitres as FarmBot OS's ``dispense`` gives them (priv/lua/dispense.lua): the water
    valve (pin 8, digital) on, wait ``ml / flow_rate`` seconds, off. Returns the CeleryScript and the
    seconds the valve is open. ActionFailed for an amount that is not finite, negative, or over the
    10 L one dispense allows, and for a flow that is not > 0."""
    if isinstance(ml, bool) or not isinstance(ml, (int, float)) or not math.isfinite(ml) or ml < 0:
        raise ActionFailed(f"cannot dispense {ml!r} ml: not a finite amount >= 0")
    if ml > MAX_DISPENSE_ML:
        raise ActionFailed(f"cannot dispense {ml:g} ml: FarmBot's dispense gives at most {MAX_DISPENSE_ML:g} ml "
                           f"in one call")
    if isinstance(flow_rate_ml_per_s, bool) or not isinstance(flow_rate_ml_per_s, (int, float)) \
            or not math.isfinite(flow_rate_ml_per_s) or flow_rate_ml_per_s <= 0:
        raise ActionFailed(f"flow_rate_ml_per_s {flow_rate_ml_per_s!r} is not a flow > 0")
    ms = int(round(ml / flow_rate_ml_per_s * 1000.0))
    return ((celery.write_pin(WATER_PIN, 1, celery.DIGITAL), celery.wait(ms),
             celery.write_pin(WATER_PIN, 0, celery.DIGITAL)), ms / 1000.0)


def _device_measures(status) -> Optional[Dict[str, float]]:
    """The simulated device's measures in its status (``sim.measures``); None when it gives none."""
    measures = ((status or {}).get("sim") or {}).get("measures")
    try:
        return {k: float(measures[k]) for k in INFO_MEASURES} if measures else None
    except (KeyError, TypeError, ValueError):
        return None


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


@dataclass(frozen=True)
class _Done:
    """What an action did: KB updates and feedback information."""

    updates: Tuple = ()
    info: Tuple[Tuple[str, str], ...] = ()


def _recorded_status(status):
    """The status as the store records it, without the simulated garden's plants: they are the
    simulator's to save (its own part), and at 1,000 plants writing them after every action was a
    fifth of this interface's time per action (issue 20)."""
    sim = status.get("sim") if isinstance(status, dict) else None
    if isinstance(sim, dict) and "plants" in sim:
        return dict(status, sim={k: v for k, v in sim.items() if k != "plants"})
    return status


def _weed_key(w: WeedPoint):
    return ("id", w.id) if w.id is not None else ("xy", round(w.x), round(w.y))


def weeding_order(start: Tuple[float, float], weeds: Sequence[WeedPoint]) -> Tuple[WeedPoint, ...]:
    """A short open path from ``start`` through ``weeds``: nearest neighbour,
    then 2-opt until no reversal shortens it (a plant has a few dozen weeds at
    most, so the quadratic passes take microseconds)."""
    left = list(weeds)
    path: List[WeedPoint] = []
    x, y = start
    while left:
        nxt = min(left, key=lambda w: (math.hypot(w.x - x, w.y - y), w.x, w.y))
        left.remove(nxt)
        path.append(nxt)
        x, y = nxt.x, nxt.y
    pts = [start] + [(w.x, w.y) for w in path]

    def d(i: int, j: int) -> float:
        return math.hypot(pts[i][0] - pts[j][0], pts[i][1] - pts[j][1])

    improved = True
    while improved:
        improved = False
        n = len(pts)
        for i in range(0, n - 2):
            for j in range(i + 2, n):
                # reverse pts[i+1..j]; the path is open, so the edge after j exists only if j < n-1
                before = d(i, i + 1) + (d(j, j + 1) if j + 1 < n else 0.0)
                after = d(i, j) + (d(i + 1, j + 1) if j + 1 < n else 0.0)
                if after < before - 1e-9:
                    pts[i + 1:j + 1] = reversed(pts[i + 1:j + 1])
                    path[i:j] = reversed(path[i:j])
                    improved = True
    return tuple(path)


def _show(action) -> str:
    return f"({' '.join([action.name, *action.args])})"
