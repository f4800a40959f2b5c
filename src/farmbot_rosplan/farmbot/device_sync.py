"""Bringing the KB into line with the device: where the gantry is and which tool it carries.

After a restart an action may have been in flight when the process died: its
effects may or may not have reached the KB, and the device may or may not have
done it. Nothing is assumed: the device's position (its status) and its tool
(pin 63, 0 = mounted; the simulator's status also names the tool) are read, and
the KB's ``farmbot-at``, ``carry-tool``, ``tool-mount-free`` and ``tool-at``
facts are corrected to them. The next transition is then planned from there.

A gantry at no position of the garden (stopped mid-move) keeps the KB's
position: the next ``move`` goes to absolute coordinates, so it arrives right,
and only its cost is counted from the KB's origin. A mounted tool the device
does not name (a real FarmBot's pin 63 says only "a tool") is taken to be the
one the KB says it carries; if the KB says none, that is reported, not guessed.

The same sync runs at every start (the device may carry a tool or stand away from home
when the run begins), and after an e-stop ``stop_updates`` records where the gantry
really stopped: the garden position it stands at (within ``tolerance``), else the
position object ``STOP_POSITION`` added for that point (pddl/README.md).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

from farmbot_rosplan.farmbot.constants import TOOL_PIN
from farmbot_rosplan.kb.items import ItemKind, KnowledgeItem, UpdateKind

#: the position object for a gantry stopped between the garden's positions (an e-stop mid-move)
STOP_POSITION = "stoppos"
MOVE_DISTANCE = "move-distance"


@dataclass(frozen=True)
class DeviceView:
    """What the device says now."""

    position: Optional[Tuple[float, float, float]]
    tool_mounted: bool
    tool_name: Optional[str] = None        # display or PDDL name, when the device says it


@dataclass(frozen=True)
class SyncResult:
    updates: Tuple[Tuple[UpdateKind, KnowledgeItem], ...]
    notes: Tuple[str, ...]                 # what was corrected, and what could not be


def read_device(client, timeout: float = 30.0) -> DeviceView:
    """Reads the status and pin 63 (raises DeviceError when the device does not answer)."""
    status = client.read_status(timeout=timeout) or {}
    pos = (status.get("location_data") or {}).get("position") or {}
    try:
        position = (float(pos["x"]), float(pos["y"]), float(pos["z"]))
    except (KeyError, TypeError, ValueError):
        position = None
    mounted = client.read_pin(TOOL_PIN, timeout=timeout) == 0
    return DeviceView(position, mounted, (status.get("sim") or {}).get("mounted_tool"))


def _position_of(view: DeviceView, garden, pull_out: float, tolerance: float) -> Optional[str]:
    """The garden position the gantry stands at (x and y; in front of a tool slot counts as the slot)."""
    if view.position is None:
        return None
    x, y, _ = view.position
    slots = {t.slot.name for t in garden.tools}
    best = None
    locations = list(garden.positions) + [garden.home, garden.seed_tray, garden.seed_bin] + [t.slot for t in garden.tools]
    for loc in locations:
        candidates = [(loc.point.x, loc.point.y)]
        if loc.name in slots:
            candidates.append((loc.point.x + pull_out, loc.point.y))
        for cx, cy in candidates:
            d = math.hypot(cx - x, cy - y)
            if d <= tolerance and (best is None or d < best[0]):
                best = (d, loc.name)
    return best[1] if best else None


def sync_updates(view: DeviceView, garden, facts: Sequence[KnowledgeItem], keys=None,
                 pull_out: float = 100.0, tolerance: float = 5.0, near: float = 150.0,
                 stop: bool = False, distances: bool = False) -> SyncResult:
    """The KB updates that make ``facts`` (the KB's farmbot-at, carry-tool, tool-at and
    tool-mount-free facts) agree with ``view``. ``keys(predicate, n)`` gives parameter names.
    A gantry within ``near`` mm of the KB's position agrees with it (remove_weed ends at the
    plant's last weed, within the weed match radius). Elsewhere, off every position, the KB
    keeps its position, or with ``stop`` gets ``STOP_POSITION`` there (as ``stop_updates``;
    the caller keeps its coordinates)."""
    keys = keys or (lambda predicate, n: [""] * n)

    def item(predicate: str, *args: str) -> KnowledgeItem:
        return KnowledgeItem(ItemKind.FACT, name=predicate, values=tuple(zip(keys(predicate, len(args)), args)))

    def args_of(predicate: str) -> List[Tuple[str, ...]]:
        return [tuple(v for _, v in f.values) for f in facts if f.name == predicate and not f.negated]

    updates: List[Tuple[UpdateKind, KnowledgeItem]] = []
    notes: List[str] = []
    add, remove = UpdateKind.ADD_KNOWLEDGE, UpdateKind.REMOVE_KNOWLEDGE

    at = [a[0] for a in args_of("farmbot-at")]
    where = _position_of(view, garden, pull_out, tolerance)
    if where is None and len(at) == 1 and view.position is not None:
        try:
            p = garden.location(at[0]).point
            if math.hypot(p.x - view.position[0], p.y - view.position[1]) <= near:
                where = at[0]
        except Exception:   # not a position of this garden
            pass
    if where is None and stop and view.position is not None:
        moved = stop_updates(view.position, garden, at, keys, pull_out, tolerance, distances)
        updates += moved.updates
        notes += moved.notes
    elif where is None:
        notes.append(f"the gantry is at {view.position}, at no position of the garden; the KB keeps "
                     f"farmbot-at {', '.join(at) or 'nothing'}")
    elif at != [where]:
        updates += [(remove, item("farmbot-at", a)) for a in at] + [(add, item("farmbot-at", where))]
        notes.append(f"gantry at {where} (the KB said {', '.join(at) or 'nowhere'})")

    slot = {t.name: t.slot.name for t in garden.tools}
    carried = [a[0] for a in args_of("carry-tool")]
    mounted = None
    if view.tool_mounted:
        named = next((t.name for t in garden.tools if view.tool_name and view.tool_name.strip().lower()
                      in (t.name.lower(), t.display_name.lower())), None)
        if named is not None:
            mounted = named
        elif len(carried) == 1:
            mounted = carried[0]
        else:
            notes.append("pin 63 says a tool is mounted, the device does not say which, and the KB says "
                         f"{'none' if not carried else ', '.join(carried)}: left as it is")
            return SyncResult(tuple(updates), tuple(notes))
    if carried != ([mounted] if mounted else []):
        for t in carried:
            if t != mounted:
                updates += [(remove, item("carry-tool", t)), (add, item("tool-at", slot.get(t, ""), t))]
        if mounted and mounted not in carried:
            updates += [(remove, item("tool-at", slot.get(mounted, ""), mounted)), (add, item("carry-tool", mounted))]
        updates.append((remove if mounted else add, item("tool-mount-free")))
        notes.append(f"tool {mounted or 'none'} mounted (the KB said {', '.join(carried) or 'none'})")
    updates = [(k, i) for k, i in updates if all(v for _, v in i.values)]   # a tool without a slot: no tool-at
    return SyncResult(tuple(updates), tuple(notes))


def garden_with_stop(garden, point: Tuple[float, float, float]):
    """``garden`` with ``STOP_POSITION`` at ``point`` (for its distance rule and lookups)."""
    from farmbot_rosplan.garden.model import Location, Point
    others = tuple(p for p in garden.positions if p.name != STOP_POSITION)
    return dataclasses.replace(garden, positions=others + (Location(STOP_POSITION, Point(*point)),))


def stop_updates(position: Tuple[float, float, float], garden, at: Sequence[str], keys=None,
                 pull_out: float = 100.0, tolerance: float = 5.0, distances: bool = False) -> SyncResult:
    """The KB updates that move ``farmbot-at`` from ``at`` (what the KB says) to where the
    gantry stopped: the garden position within ``tolerance`` mm (x, y), else ``STOP_POSITION``,
    added as a position at ``position``, with its ``move-distance`` to and from every garden
    location when ``distances`` (the cost domain), by the garden's own distance rule."""
    keys = keys or (lambda predicate, n: [""] * n)

    def item(predicate: str, *args: str) -> KnowledgeItem:
        return KnowledgeItem(ItemKind.FACT, name=predicate, values=tuple(zip(keys(predicate, len(args)), args)))

    add, remove = UpdateKind.ADD_KNOWLEDGE, UpdateKind.REMOVE_KNOWLEDGE
    where = _position_of(DeviceView(position, False), garden, pull_out, tolerance)
    updates: List[Tuple[UpdateKind, KnowledgeItem]] = []
    x, y, z = position
    if where is None:
        where = STOP_POSITION
        updates.append((add, KnowledgeItem(ItemKind.INSTANCE, name=STOP_POSITION, type="position")))
        if distances:
            extended = garden_with_stop(garden, position)
            for loc in garden.locations:
                for a, b in ((STOP_POSITION, loc.name), (loc.name, STOP_POSITION)):
                    updates.append((add, KnowledgeItem(ItemKind.FUNCTION, name=MOVE_DISTANCE,
                                                       values=tuple(zip(keys(MOVE_DISTANCE, 2), (a, b))),
                                                       function_value=float(extended.distance(a, b)))))
        note = f"the gantry stopped at ({x:.1f}, {y:.1f}, {z:.1f}), at no garden position: farmbot-at {where}"
    else:
        note = f"the gantry stopped at {where} ({x:.1f}, {y:.1f}, {z:.1f})"
    if list(at) != [where]:
        updates += [(remove, item("farmbot-at", a)) for a in at if a != where] + [(add, item("farmbot-at", where))]
    return SyncResult(tuple(updates), (note,))
