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
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

from farmbot_rosplan.kb.items import ItemKind, KnowledgeItem, UpdateKind

TOOL_PIN = 63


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
                 pull_out: float = 100.0, tolerance: float = 5.0, near: float = 150.0) -> SyncResult:
    """The KB updates that make ``facts`` (the KB's farmbot-at, carry-tool, tool-at and
    tool-mount-free facts) agree with ``view``. ``keys(predicate, n)`` gives parameter names.
    A gantry within ``near`` mm of the KB's position agrees with it (remove_weed ends at the
    plant's last weed, within the weed match radius)."""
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
    if where is None:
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
