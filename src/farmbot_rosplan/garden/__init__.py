"""Gardens: the Garden value, garden files, benchmark layouts, problem generator."""
from farmbot_rosplan.garden.layouts import block_layout, genesis_tool_bay, layout, row_layout
from farmbot_rosplan.garden.loader import garden_from_dict, garden_to_dict, load_garden
from farmbot_rosplan.garden.model import Garden, Location, Point, Tool

__all__ = [
    "Garden",
    "Location",
    "Point",
    "Tool",
    "load_garden",
    "garden_from_dict",
    "garden_to_dict",
    "row_layout",
    "block_layout",
    "layout",
    "genesis_tool_bay",
]
