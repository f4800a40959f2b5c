"""The FarmBot Genesis tool bay and the thesis's benchmark layouts (section V-A, Fig. 7)."""
from __future__ import annotations

from typing import Tuple

from farmbot_rosplan.errors import GardenError
from farmbot_rosplan.garden.model import Garden, Location, Point, Tool

#: Genesis tool bay (farmbot-mqtt.md): slots at x = 6 mm, z = -340 mm.
TOOL_BAY_X = 6.0
TOOL_BAY_Z = -340.0
#: (PDDL constant, FarmBot name, slot position constant, rack constant, slot y in mm)
GENESIS_TOOLS = (
    ("seeder", "Seeder", "seederpos", "seederrack", 200.0),
    ("wateringnozzle", "Watering Nozzle", "wateringnozzlepos", "wateringnozzlerack", 600.0),
    ("weeder", "Weeder", "weederpos", "weederrack", 800.0),
    ("soilsensor", "Soil Sensor", "soilsensorpos", "soilsensorrack", 700.0),
)
SEED_TRAY = ("posseedtray", 400.0)
SEED_BIN = ("posseedbin", 300.0)

#: Section V-A: rows of 9; blocks of 9 x 3 (27 positions).
ROW_WIDTH = 9
BLOCK_ROWS = 3
BLOCK_SIZE = ROW_WIDTH * BLOCK_ROWS
#: Section VIII-A: in the benchmark every distance to a tool was 1.
BENCHMARK_SERVICE_DISTANCE = 1
LAYOUTS = ("block", "row")


def genesis_tool_bay() -> Tuple[Tuple[Tool, ...], Location, Location]:
    """The four tools, the seed tray and the seed bin at their Genesis slots."""
    tools = tuple(
        Tool(name, display, Location(slot, Point(TOOL_BAY_X, y, TOOL_BAY_Z)), rack)
        for name, display, slot, rack, y in GENESIS_TOOLS
    )
    tray = Location(SEED_TRAY[0], Point(TOOL_BAY_X, SEED_TRAY[1], TOOL_BAY_Z))
    bin_ = Location(SEED_BIN[0], Point(TOOL_BAY_X, SEED_BIN[1], TOOL_BAY_Z))
    return tools, tray, bin_


def _check_size(n: int) -> int:
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise GardenError(f"layout size must be a positive integer, got {n!r}")
    return n


def row_cell(k: int) -> Tuple[int, int]:
    """(column, row) of the k-th position (0-based): rows of 9, left to right."""
    return k % ROW_WIDTH, k // ROW_WIDTH


def block_cell(k: int) -> Tuple[int, int]:
    """(column, row) of the k-th position (0-based) in 9 x 3 blocks stacked
    downwards; each block filled top-down, then left to right (column by column)."""
    block, inside = divmod(k, BLOCK_SIZE)
    column, row = divmod(inside, BLOCK_ROWS)
    return column, block * BLOCK_ROWS + row


def _grid_garden(name: str, n: int, cell) -> Garden:
    cells = [cell(k) for k in range(_check_size(n))]
    # Grid units; service locations sit at the origin: their distance is fixed.
    positions = tuple(Location(f"position{k + 1}", Point(c, r, 0.0)) for k, (c, r) in enumerate(cells))
    origin = Point(0.0, 0.0, 0.0)
    tools = tuple(Tool(t, d, Location(slot, origin), rack) for t, d, slot, rack, _ in GENESIS_TOOLS)
    width = max(c for c, _ in cells)
    height = max(r for _, r in cells)
    return Garden(
        name=name,
        bed=Point(float(width), float(height), 0.0),
        home=Location("home", origin),
        positions=positions,
        tools=tools,
        seed_tray=Location(SEED_TRAY[0], origin),
        seed_bin=Location(SEED_BIN[0], origin),
        distance_metric="manhattan",
        service_distance=BENCHMARK_SERVICE_DISTANCE,
        description=f"benchmark layout, {n} positions (thesis section V-A, Fig. 7)",
    )


def row_layout(n: int) -> Garden:
    """n positions in rows of 9 (thesis Fig. 7, top); Manhattan grid distances."""
    return _grid_garden(f"row-{n}", n, row_cell)


def block_layout(n: int) -> Garden:
    """n positions in 9 x 3 blocks filled top-down, left-right (Fig. 7, bottom)."""
    return _grid_garden(f"block-{n}", n, block_cell)


def layout(kind: str, n: int) -> Garden:
    """``layout("block", 50)``."""
    if kind == "block":
        return block_layout(n)
    if kind == "row":
        return row_layout(n)
    raise GardenError(f"unknown layout {kind!r}; expected one of {', '.join(LAYOUTS)}")
