"""Garden files (JSON in common/gardens/) to ``Garden`` values.

Every error is a ``GardenError`` naming the file and the field, e.g.
``common/gardens/small.json: positions[3].x: expected a number, got "a"``.
"""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, Union

from farmbot_rosplan import paths
from farmbot_rosplan.errors import GardenError, clip
from farmbot_rosplan.garden.model import Garden, Location, Point, Tool
from farmbot_rosplan.pddl.model import PDDL_NAME_RULE, is_pddl_name

PathLike = Union[str, "os.PathLike[str]"]
#: The largest garden accepted (issue 20, issue 22 item 6): five times the 1,000 plants planned in
#: seconds on the task-level domain, refused at start with these numbers rather than found out by
#: a run that fills the memory. A 1,000-plant garden file is about 0.2 MB.
MAX_POSITIONS = 5000
MAX_GARDEN_BYTES = 10_000_000


def garden_path(path_or_name: PathLike) -> Path:
    """``"small"`` -> common/gardens/small.json; anything else is a path."""
    text = str(path_or_name)
    if os.sep not in text and "/" not in text and not text.endswith(".json"):
        return paths.GARDENS_DIR / f"{text}.json"
    return Path(text)


def garden_names() -> tuple:
    """The gardens shipped in common/gardens/."""
    return tuple(sorted(p.stem for p in paths.GARDENS_DIR.glob("*.json")))


class _Fields:
    """Reads one JSON object, naming the field path in every error."""

    def __init__(self, data: Any, where: str):
        if not isinstance(data, dict):
            raise GardenError(f"{where or 'top level'}: expected an object, got {type(data).__name__}")
        self.data = data
        self.where = where

    def _field(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def get(self, key: str, kind, default=None, required=True):
        if key not in self.data:
            if required:
                raise GardenError(f"{self._field(key)}: missing")
            return default
        value = self.data[key]
        if kind is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise GardenError(f"{self._field(key)}: expected a number, got {json.dumps(value)}")
            return float(value)
        if kind is int:
            if isinstance(value, bool) or not isinstance(value, int):
                raise GardenError(f"{self._field(key)}: expected an integer, got {json.dumps(value)}")
            return value
        if not isinstance(value, kind):
            raise GardenError(f"{self._field(key)}: expected {kind.__name__}, got {json.dumps(value)}")
        return value

    def name(self, key: str) -> str:
        """A PDDL name (lower-cased): garden names become objects and constants of the problem."""
        value = self.get(key, str).lower()
        if not is_pddl_name(value):
            raise GardenError(f"{self._field(key)}: {clip(json.dumps(value), 80)} is not a lower-case PDDL name "
                              f"({PDDL_NAME_RULE})")
        return value

    def sub(self, key: str) -> "_Fields":
        return _Fields(self.get(key, dict), self._field(key))

    def point(self, default_z: float = 0.0) -> Point:
        try:
            return Point(self.get("x", float), self.get("y", float), self.get("z", float, default_z, required=False))
        except GardenError as exc:
            if exc.reason.startswith(self.where):
                raise
            raise GardenError(f"{self.where}: {exc.reason}") from None

    def location(self) -> Location:
        try:
            return Location(self.name("name"), self.point())
        except GardenError as exc:
            if exc.reason.startswith(self.where):
                raise
            raise GardenError(f"{self.where}: {exc.reason}") from None


def garden_from_dict(data: Dict[str, Any], crops=None) -> Garden:
    """Build a ``Garden`` from the JSON structure (errors name the field).

    A position's ``"crop"`` must be in ``crops`` (a ``CropTable``; by default
    common/crops.json, read only when a position names a crop)."""
    top = _Fields(data, "")
    positions = top.get("positions", list)
    tools = top.get("tools", list)
    # where each location is in the file, for the garden's own checks (bounds, duplicates)
    where = {"home": "home", "seed_tray": "seed_tray", "seed_bin": "seed_bin"}
    where = {_raw_name(data.get(k)): v for k, v in where.items()}
    where.update({_raw_name(p): f"positions[{i}]" for i, p in enumerate(positions)})
    where.update({_raw_name(t.get("slot") if isinstance(t, dict) else None): f"tools[{i}].slot"
                  for i, t in enumerate(tools)})
    try:
        garden = _garden(top, positions, tools, _crops(positions, crops))
    except GardenError as exc:
        for name, path in where.items():
            if name and exc.reason.startswith(f"location {name} "):
                raise GardenError(f"{path}: {exc.reason}") from None
        raise
    if not garden.tools:   # else the first domain constant looked up says only "has no location seederpos"
        raise GardenError("tools: empty; the domains need the tool bay: seeder, wateringnozzle, weeder and "
                          "soilsensor, each with its slot (as in common/gardens/small.json)")
    return garden


def _raw_name(obj: Any) -> str:
    name = obj.get("name") if isinstance(obj, dict) else None
    return name.lower() if isinstance(name, str) else ""


def _crops(positions: list, table) -> tuple:
    """(position, crop) for each position that names a crop; a crop not in the table is
    refused naming the position and the crop."""
    named = []
    for i, p in enumerate(positions):
        fields = _Fields(p, f"positions[{i}]")
        if fields.data.get("crop") is None:
            continue
        crop = fields.name("crop")
        if table is None:
            from farmbot_rosplan.garden.crops import load_crops

            try:
                table = load_crops()
            except GardenError as exc:  # the table's own file and line, not the garden's
                raise GardenError(f"positions[{i}]: cannot read the crop table: {exc}") from None
        if crop not in table:
            known = ", ".join(n for n in table.names if n != "default")
            source = f" {table.source}" if table.source else ""
            raise GardenError(f"positions[{i}] ({_raw_name(p) or '?'}): crop {crop!r} is not in the crop "
                              f"table{source} (known crops: {known})")
        named.append((_raw_name(p), crop))
    return tuple(named)


def _garden(top: _Fields, positions: list, tools: list, crops: tuple = ()) -> Garden:
    return Garden(
        name=top.name("name"),
        bed=top.sub("bed").point(),
        home=top.sub("home").location(),
        positions=tuple(_Fields(p, f"positions[{i}]").location() for i, p in enumerate(positions)),
        tools=tuple(_tool(_Fields(t, f"tools[{i}]")) for i, t in enumerate(tools)),
        seed_tray=top.sub("seed_tray").location(),
        seed_bin=top.sub("seed_bin").location(),
        distance_metric=top.get("distance_metric", str, "euclidean", required=False),
        service_distance=top.get("service_distance", int, None, required=False),
        description=top.get("description", str, "", required=False),
        crops=crops,
    )


def _tool(fields: _Fields) -> Tool:
    try:
        return Tool(
            name=fields.name("name"),
            display_name=fields.get("display_name", str),
            slot=fields.sub("slot").location(),
            rack=fields.name("rack"),
            flow_rate_ml_per_s=fields.get("flow_rate_ml_per_s", float, None, required=False),
        )
    except GardenError as exc:
        if exc.reason.startswith(fields.where):
            raise
        raise GardenError(f"{fields.where}: {exc.reason}") from None


def garden_to_dict(garden: Garden) -> Dict[str, Any]:
    """The JSON structure of a garden (``garden_from_dict`` reads it back equal)."""

    def point(p: Point) -> Dict[str, float]:
        return {"x": _num(p.x), "y": _num(p.y), "z": _num(p.z)}

    def loc(l: Location) -> Dict[str, Any]:
        return {"name": l.name, **point(l.point)}

    out: Dict[str, Any] = {"name": garden.name}
    if garden.description:
        out["description"] = garden.description
    out["distance_metric"] = garden.distance_metric
    if garden.service_distance is not None:
        out["service_distance"] = garden.service_distance
    out["bed"] = point(garden.bed)
    out["home"] = loc(garden.home)
    out["tools"] = [
        dict({"name": t.name, "display_name": t.display_name, "rack": t.rack, "slot": loc(t.slot)},
             **({"flow_rate_ml_per_s": _num(t.flow_rate_ml_per_s)}
                if t.flow_rate_ml_per_s is not None else {}))
        for t in garden.tools
    ]
    out["seed_tray"] = loc(garden.seed_tray)
    out["seed_bin"] = loc(garden.seed_bin)
    out["positions"] = [dict(loc(p), **({"crop": garden.crop_of(p.name)} if garden.crop_of(p.name) else {}))
                        for p in garden.positions]
    return out


def _num(v: float):
    return int(v) if float(v).is_integer() else v


def load_garden(path_or_name: PathLike) -> Garden:
    """Load ``"small"``, ``"large"`` (common/gardens/) or a garden JSON file."""
    path = garden_path(path_or_name)
    source = str(path)
    if not path.is_file():
        known = ", ".join(garden_names())
        raise GardenError(f"no such garden file (shipped gardens: {known})", source)
    size = path.stat().st_size
    if size > MAX_GARDEN_BYTES:   # refused before it is read: a 50 MB file used to be read until memory ran out
        raise GardenError(f"{size / 1e6:.1f} MB is larger than a garden this machine can plan: at most "
                          f"{MAX_GARDEN_BYTES / 1e6:g} MB and {MAX_POSITIONS} positions", source)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise GardenError(f"invalid JSON: {exc.msg}", source, exc.lineno) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise GardenError(f"cannot read: {exc}", source) from None
    count = len(data["positions"]) if isinstance(data, dict) and isinstance(data.get("positions"), list) else 0
    if count > MAX_POSITIONS:
        raise GardenError(f"positions: {count} positions, more than this machine can plan: at most "
                          f"{MAX_POSITIONS} (domain:=task plans 1,000 in seconds; the thesis's domains "
                          f"grow with the square of the positions)", source)
    try:
        return garden_from_dict(data)
    except GardenError as exc:
        raise GardenError(exc.reason, source) from None
