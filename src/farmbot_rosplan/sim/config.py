"""Configuration of the simulated FarmBot (a frozen value, validated when built)."""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Iterable, Optional, Tuple

from farmbot_rosplan.errors import FarmbotRosplanError, InputError
from farmbot_rosplan.farmbot.constants import THESIS_WATERING_MS
from farmbot_rosplan.params import parse_time_scale as _parse_time_scale
from farmbot_rosplan.sim.garden_state import MoistureModel, Soil, WeedModel
from farmbot_rosplan.sim.motion import MotionModel

Vec = Tuple[float, float, float]

#: FarmBot Genesis tool bay (farmbot-mqtt.md): slots at x = 6, z = -340.
GENESIS_TOOLS = (
    ("Seeder", "seeder", (6.0, 200.0, -340.0)),
    ("Watering Nozzle", "wateringnozzle", (6.0, 600.0, -340.0)),
    ("Soil Sensor", "soilsensor", (6.0, 700.0, -340.0)),
    ("Weeder", "weeder", (6.0, 800.0, -340.0)),
)


class SimConfigError(InputError):
    """A simulated-device setting that cannot work."""


@dataclass(frozen=True)
class SimTool:
    display_name: str       # what Lua mount_tool("…") names, e.g. "Watering Nozzle"
    name: str               # PDDL constant, e.g. "wateringnozzle"; also accepted by mount_tool
    slot: Vec
    #: a watering tool's flow as the garden gives it (None: SimConfig.flow_rate's default)
    flow_rate_ml_per_s: Optional[float] = None

    def matches(self, text: str) -> bool:
        t = text.strip().lower()
        return t in (self.display_name.lower(), self.name.lower())


@dataclass(frozen=True)
class SimConfig:
    """Pins: water 8, vacuum 9, soil sensor 59 (analog), tool verification 63.

    ``reach`` is how near (mm, in x/y) the tool tip must be to a plant, the seed
    tray or the seed bin for the soil sensor, the nozzle and the seeder to
    act on it; ``detection_radius`` is the camera's view for plant-detection;
    the weeder pulls the one weed nearest its tip when a move ends within
    ``weeder_reach`` of the weed's circle with the tip in the soil: at or below
    ``soil_z`` (None: z = 0) minus half of ``weeder_depth``. Moving across at
    working height pulls nothing.
    """

    device: str = "device_1"
    bed: Vec = (3000.0, 6000.0, 500.0)     # travel in x, y and depth of z (z runs 0 .. -bed[2])
    home: Vec = (0.0, 0.0, 0.0)
    start_position: Optional[Vec] = None   # None: home
    safe_z: float = 0.0
    motion: MotionModel = MotionModel()
    tools: Tuple[SimTool, ...] = tuple(SimTool(d, n, s) for d, n, s in GENESIS_TOOLS)
    mounted_tool: Optional[str] = None     # display or PDDL name of a tool mounted at start
    seed_tray: Vec = (6.0, 400.0, -340.0)
    seed_bin: Vec = (6.0, 300.0, -340.0)
    plants: Tuple[Tuple[float, float], ...] = ()
    moisture: MoistureModel = MoistureModel()
    #: ((x, y), Soil) where the garden names a crop (from_garden); elsewhere moisture's default soil
    soils: Tuple[Tuple[Tuple[float, float], Soil], ...] = ()
    weeds: WeedModel = WeedModel()
    time_scale: float = 1.0
    seed: int = 0
    reach: float = 50.0
    detection_radius: float = 150.0
    weeder_reach: float = 20.0
    weeder_depth: float = 20.0
    soil_z: Optional[float] = None
    photo_seconds: float = 2.0
    pull_out: float = 100.0                # mm along +X when leaving a slot
    tool_speed: int = 50                   # % speed for sliding in/out of a slot
    status_interval: float = 0.5           # real s between status messages during long work
    clock_interval: float = 1.0            # real s between sim_clock messages
    controller_version: str = "15.4.11"

    def __post_init__(self) -> None:
        if not self.device.startswith("device_"):
            raise SimConfigError(f"device id must look like device_<n>, not {self.device!r}", "SimConfig.device")
        if min(self.bed) <= 0:
            raise SimConfigError(f"bed size must be positive, not {self.bed}", "SimConfig.bed")
        if not self.time_scale > 0:
            raise SimConfigError(f"time scale must be > 0 (inf = event time), not {self.time_scale}",
                                 "SimConfig.time_scale")
        for what, p in (("home", self.home), ("start_position", self.start_position or self.home)):
            if not self.in_bed(p):
                raise SimConfigError(f"{what} {p} is outside the bed {self.bed}", f"SimConfig.{what}")
        if self.mounted_tool is not None and self.tool(self.mounted_tool) is None:
            raise SimConfigError(f"mounted tool {self.mounted_tool!r} is not one of "
                                 f"{[t.display_name for t in self.tools]}", "SimConfig.mounted_tool")

    def in_bed(self, p: Vec, eps: float = 1e-6) -> bool:
        x, y, z = p
        return (-eps <= x <= self.bed[0] + eps and -eps <= y <= self.bed[1] + eps
                and -self.bed[2] - eps <= z <= eps)

    def tool(self, name: str) -> Optional[SimTool]:
        return next((t for t in self.tools if t.matches(name)), None)

    @property
    def flow_rate(self) -> float:
        """ml/s the open water valve lets out: the watering nozzle's flow_rate_ml_per_s, else the
        thesis's watering (``moisture.watering_ml`` in THESIS_WATERING_MS; 100 ml in 2 s = 50 ml/s,
        so moisture_per_watering keeps its meaning for a garden that names no flow)."""
        nozzle = self.tool("wateringnozzle")
        if nozzle is not None and nozzle.flow_rate_ml_per_s:
            return float(nozzle.flow_rate_ml_per_s)
        return self.moisture.watering_ml / (THESIS_WATERING_MS / 1000.0)

    def with_(self, **changes) -> "SimConfig":
        return replace(self, **changes)

    @classmethod
    def from_garden(cls, garden, plants: Iterable[str] = (), **overrides) -> "SimConfig":
        """A device for a ``farmbot_rosplan.garden.Garden``: its bed, home, tool
        slots, seed tray and bin; ``plants`` names the positions pre-planted."""
        def pt(p) -> Vec:
            return (float(p.x), float(p.y), float(p.z))

        bed = pt(garden.bed)
        depth = abs(bed[2]) or 500.0
        lowest = min([pt(t.slot.point)[2] for t in garden.tools] + [pt(loc.point)[2] for loc in garden.positions]
                     + [0.0])
        bed = (bed[0], bed[1], max(depth, -lowest))
        planted = tuple(pt(garden.location(name).point)[:2] for name in plants)
        zs = sorted(pt(loc.point)[2] for loc in garden.positions)
        soils = ()
        if garden.crops:  # each named crop's soil (common/crops.json)
            from farmbot_rosplan.garden.crops import load_crops
            table = load_crops()
            soils = tuple((pt(garden.location(p).point)[:2], Soil.of(table.crop(c))) for p, c in garden.crops)
        values = dict(
            bed=bed, home=pt(garden.home.point),
            tools=tuple(SimTool(t.display_name, t.name, pt(t.slot.point), t.flow_rate_ml_per_s) for t in garden.tools),
            seed_tray=pt(garden.seed_tray.point), seed_bin=pt(garden.seed_bin.point), plants=planted,
            soil_z=(zs[len(zs) // 2] if zs else None), soils=soils,
        )
        values.update(overrides)
        return cls(**values)


# the one parser of a time scale (the node, the CLI and farm.launch's check use it): params
parse_time_scale = _parse_time_scale


def build_config(garden="", plants: str = "none", **settings) -> SimConfig:
    """A SimConfig from a garden name or file ("" = Genesis defaults), or a loaded
    ``Garden``, and a plant selection: "all", "none" or comma-separated position
    names (the farmbot_sim CLI and node both build their device with it)."""
    settings = {k: v for k, v in settings.items() if v is not None}
    if not garden:
        if plants not in ("", "none"):
            raise FarmbotRosplanError("--plants needs --garden (positions are named by the garden)")
        return SimConfig(**settings)
    from farmbot_rosplan.garden import load_garden
    g = load_garden(garden) if isinstance(garden, str) else garden
    if plants == "all":
        names = g.position_names
    elif plants in ("", "none"):
        names = ()
    else:
        names = tuple(n.strip().lower() for n in plants.split(",") if n.strip())
    return SimConfig.from_garden(g, plants=names, **settings)


__all__ = ["SimConfig", "SimTool", "SimConfigError", "GENESIS_TOOLS", "build_config", "parse_time_scale"]
