"""The garden as a value: the bed, home, the plant positions and the tool bay.

Coordinates are millimetres from the home corner (0, 0) as FarmBot uses them:
x runs along the 6 m length of the bed, y across its 1.8 m width, z is the
tool-tip height (negative is down). Benchmark grids use grid units instead.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple

from farmbot_rosplan.errors import GardenError, clip
from farmbot_rosplan.pddl.model import PDDL_NAME_RULE, is_pddl_name

METRICS = ("euclidean", "manhattan")

#: How far the z axis travels down from 0 when the bed's z (its depth) is not given:
#: FarmBot Genesis's z travel (mm). FarmBot's z is 0 at the top and negative down.
DEFAULT_Z_TRAVEL = 500.0


def _check_name(name: object, what: str) -> str:
    if not is_pddl_name(name):
        raise GardenError(f"{what}: {clip(name, 80)!r} is not a lower-case PDDL name ({PDDL_NAME_RULE})")
    return name


@dataclass(frozen=True)
class Point:
    x: float
    y: float
    z: float = 0.0

    def __post_init__(self):
        for axis in ("x", "y", "z"):
            v = getattr(self, axis)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise GardenError(f"{axis}: {v!r} is not a finite number")
            object.__setattr__(self, axis, float(v))


@dataclass(frozen=True)
class Location:
    """A PDDL position object and where it is."""

    name: str
    point: Point

    def __post_init__(self):
        _check_name(self.name, "location name")
        if not isinstance(self.point, Point):
            raise GardenError(f"location {self.name}: point must be a Point, got {self.point!r}")


@dataclass(frozen=True)
class Tool:
    """A tool of the bay: its PDDL constant, FarmBot's name, its slot and rack."""

    name: str  # PDDL constant, e.g. "wateringnozzle"
    display_name: str  # FarmBot's tool name, e.g. "Watering Nozzle"
    slot: Location  # its PDDL position, e.g. "wateringnozzlepos"
    rack: str  # its PDDL toolholder, e.g. "wateringnozzlerack"
    #: a watering tool's flow (FarmBot's tool field of that name): the action interface opens the
    #: valve ml / flow seconds (as FarmBot OS's dispense), the simulator meters the open time by it;
    #: None = not measured: farmbot.constants.DEFAULT_FLOW_RATE_ML_PER_S, the thesis's watering
    flow_rate_ml_per_s: Optional[float] = None

    def __post_init__(self):
        _check_name(self.name, "tool name")
        flow = self.flow_rate_ml_per_s
        if flow is not None and (isinstance(flow, bool) or not isinstance(flow, (int, float))
                                 or not math.isfinite(flow) or flow <= 0):
            raise GardenError(f"tool {self.name}: flow_rate_ml_per_s must be a finite number > 0, not {flow!r}")
        _check_name(self.rack, f"tool {self.name} rack")
        if not isinstance(self.display_name, str) or not self.display_name.strip():
            raise GardenError(f"tool {self.name}: display_name must be a non-empty string")
        if not isinstance(self.slot, Location):
            raise GardenError(f"tool {self.name}: slot must be a Location")


@dataclass(frozen=True)
class Garden:
    name: str
    bed: Point  # size in mm (grid units for benchmark layouts)
    home: Location
    positions: Tuple[Location, ...]  # plant positions position1..positionN
    tools: Tuple[Tool, ...]
    seed_tray: Location
    seed_bin: Location
    distance_metric: str = "euclidean"
    #: When set, every move to or from home, a tool slot, the seed tray or the
    #: seed bin costs this much (the thesis's benchmark used 1, section VIII-A).
    service_distance: Optional[int] = None
    description: str = field(default="", compare=False)
    #: (plant position, crop) pairs: the crop (FarmBot's OpenFarm slug, a key of
    #: common/crops.json) grown there; a position not named grows the default crop.
    crops: Tuple[Tuple[str, str], ...] = ()

    def __post_init__(self):
        _check_name(self.name, "garden name")
        object.__setattr__(self, "positions", tuple(self.positions))
        object.__setattr__(self, "tools", tuple(self.tools))
        if self.distance_metric not in METRICS:
            raise GardenError(f"distance_metric: {self.distance_metric!r}; expected one of {', '.join(METRICS)}")
        if self.service_distance is not None and (
            isinstance(self.service_distance, bool) or not isinstance(self.service_distance, int)
            or self.service_distance < 0
        ):
            raise GardenError(f"service_distance: {self.service_distance!r} is not a non-negative integer")
        if not self.positions:
            raise GardenError("positions: a garden needs at least one plant position")
        locations: Dict[str, Location] = {}
        for loc in self.service_locations + self.positions:
            if loc.name in locations:
                raise GardenError(f"location {loc.name} appears twice")
            locations[loc.name] = loc
        tool_names = [t.name for t in self.tools]
        if len(set(tool_names)) != len(tool_names):
            raise GardenError("tools: a tool appears twice")
        depth = self.z_travel
        for loc in locations.values():
            p = loc.point
            if not (0 <= p.x <= self.bed.x and 0 <= p.y <= self.bed.y):
                raise GardenError(
                    f"location {loc.name} ({p.x:g}, {p.y:g}) is outside the bed (0..{self.bed.x:g}, 0..{self.bed.y:g})"
                )
            if not -depth <= p.z <= 0:
                raise GardenError(
                    f"location {loc.name} z = {p.z:g} is outside the gantry's reach (z runs from 0 at the top "
                    f"down to -{depth:g}; bed.z sets the depth)"
                )
        object.__setattr__(self, "_locations", locations)
        object.__setattr__(self, "_service", {l.name for l in self.service_locations})
        crops: Dict[str, str] = {}
        plant_positions = set(self.position_names)
        for item in self.crops:
            if not (isinstance(item, tuple) and len(item) == 2):
                raise GardenError(f"crops: {clip(item, 80)!r} is not a (position, crop) pair")
            position, crop = item
            if position not in plant_positions:
                raise GardenError(f"crops: {clip(position, 80)!r} is not a plant position of garden {self.name}")
            if position in crops:
                raise GardenError(f"crops: position {position} is given two crops")
            crops[position] = _check_name(crop, f"location {position} crop")
        order = {name: i for i, name in enumerate(self.position_names)}
        object.__setattr__(self, "crops", tuple(sorted(crops.items(), key=lambda kv: order[kv[0]])))
        object.__setattr__(self, "_crops", crops)

    @property
    def z_travel(self) -> float:
        """How far down the tool can go (mm): bed.z, or DEFAULT_Z_TRAVEL when it is 0."""
        return abs(self.bed.z) or DEFAULT_Z_TRAVEL

    @property
    def service_locations(self) -> Tuple[Location, ...]:
        """Home, the tool slots, the seed tray and the seed bin."""
        return (self.home,) + tuple(t.slot for t in self.tools) + (self.seed_tray, self.seed_bin)

    @property
    def locations(self) -> Tuple[Location, ...]:
        """Every PDDL position object: home, plant positions, then the bay."""
        return (self.home,) + self.positions + tuple(t.slot for t in self.tools) + (self.seed_tray, self.seed_bin)

    @property
    def position_names(self) -> Tuple[str, ...]:
        return tuple(p.name for p in self.positions)

    def location(self, name: str) -> Location:
        """Any PDDL position object of the garden, by name."""
        try:
            return self._locations[name.lower()]
        except KeyError:
            raise GardenError(f"garden {self.name} has no location {name}") from None

    def tool(self, name: str) -> Tool:
        for t in self.tools:
            if t.name == name.lower():
                return t
        raise GardenError(f"garden {self.name} has no tool {name}")

    def distance(self, a: str, b: str) -> int:
        """The ``(move-distance a b)`` value: Euclidean mm in the bed's plane,
        rounded, or Manhattan grid steps; ``service_distance`` when set and
        either end is home or in the tool bay."""
        if a.lower() == b.lower():
            self.location(a)
            return 0
        pa, pb = self.location(a).point, self.location(b).point
        if self.service_distance is not None and (a.lower() in self._service or b.lower() in self._service):
            return self.service_distance
        if self.distance_metric == "manhattan":
            return int(round(abs(pa.x - pb.x) + abs(pa.y - pb.y)))
        # The thesis's d = sqrt((x2-x1)^2 + (y2-y1)^2) (section VIII-A): z is not travel.
        return int(round(math.hypot(pa.x - pb.x, pa.y - pb.y)))

    def distance_matrix(self, names) -> "list":
        """``[[distance(a, b) for b in names] for a in names]``, by the same rule computed at once
        (numpy): a 1,000-visit route needs a million values (issue 20)."""
        import numpy as np

        locs = [self.location(n) for n in names]
        xy = np.array([(l.point.x, l.point.y) for l in locs], dtype=float).reshape(-1, 2)
        dx = xy[:, None, 0] - xy[None, :, 0]
        dy = xy[:, None, 1] - xy[None, :, 1]
        d = np.abs(dx) + np.abs(dy) if self.distance_metric == "manhattan" else np.hypot(dx, dy)
        d = np.round(d)
        if self.service_distance is not None:
            service = np.array([l.name in self._service for l in locs])
            d[service[:, None] | service[None, :]] = self.service_distance
        np.fill_diagonal(d, 0)
        return d.astype(np.int64)

    def crop_of(self, position: str) -> Optional[str]:
        """The crop grown at a plant position (None: the default crop, the thesis's)."""
        self._index(position)
        return self._crops.get(position.lower())

    def plant_name(self, position: str) -> str:
        """The plant grown at a plant position: plantI at positionI."""
        return "plant" + str(self._index(position))

    def seed_name(self, position: str) -> str:
        """The seed for a plant position: seedI for positionI (it grows plantI)."""
        return "seed" + str(self._index(position))

    def _index(self, position: str) -> int:
        for i, p in enumerate(self.positions, 1):
            if p.name == position.lower():
                return i
        raise GardenError(f"garden {self.name} has no plant position {position}")
