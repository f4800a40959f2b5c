"""Crops: the soil moisture each crop wants, from ``common/crops.json``.

A garden position may name its crop by FarmBot's OpenFarm slug
(``"crop": "carrot"``); a position without one grows the table's ``default``
crop, the thesis's model (threshold 50 %, -0.02 %/s). The planner's numeric
domain, the soil check and the simulator's soil read a plant's threshold,
target and water need from here.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Optional, Tuple, Union

from farmbot_rosplan import paths
from farmbot_rosplan.errors import GardenError, clip
from farmbot_rosplan.pddl.model import PDDL_NAME_RULE, is_pddl_name

PathLike = Union[str, "os.PathLike[str]"]

CROPS_FILE = paths.COMMON_DIR / "crops.json"
#: The crop of a position that names none: the thesis's model.
DEFAULT_CROP = "default"
_FIELDS = ("threshold", "target", "maximum", "ml_per_percent", "loss_per_second")


@dataclass(frozen=True)
class Crop:
    """What one crop wants of its soil (moisture in %, 0 dry .. 100 saturated).

    ``threshold``: below it the plant is under water stress; ``target``: what a
    watering brings it to; ``maximum``: above it water runs off; ``ml_per_percent``:
    millilitres that raise the soil around one plant by 1 %; ``loss_per_second``:
    % the soil dries per second.
    """

    name: str
    threshold: float
    target: float
    maximum: float
    ml_per_percent: float
    loss_per_second: float

    def __post_init__(self):
        if not is_pddl_name(self.name):
            raise GardenError(f"crop {clip(self.name, 80)!r} is not a lower-case PDDL name ({PDDL_NAME_RULE})")
        for f in _FIELDS:
            v = getattr(self, f)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise GardenError(f"crop {self.name}: {f} {v!r} is not a finite number >= 0")
            object.__setattr__(self, f, float(v))
        if not 0 <= self.threshold <= self.target <= self.maximum <= 100:
            raise GardenError(f"crop {self.name}: needs 0 <= threshold <= target <= maximum <= 100, got "
                              f"{self.threshold:g}, {self.target:g}, {self.maximum:g}")
        if self.ml_per_percent <= 0:
            raise GardenError(f"crop {self.name}: ml_per_percent must be > 0, got {self.ml_per_percent:g}")

    def water_ml(self, moisture: float) -> float:
        """Millilitres that bring soil at ``moisture`` % to the target (0 when it is there)."""
        return max(0.0, self.target - moisture) * self.ml_per_percent


@dataclass(frozen=True)
class CropTable:
    """The crops by name; ``crop(None)`` is the default crop."""

    crops: Tuple[Crop, ...]
    source: str = ""

    def __post_init__(self):
        object.__setattr__(self, "crops", tuple(self.crops))
        by_name: Dict[str, Crop] = {}
        for c in self.crops:
            if c.name in by_name:
                raise GardenError(f"crop {c.name} appears twice", self.source or None)
            by_name[c.name] = c
        if DEFAULT_CROP not in by_name:
            raise GardenError(f"the crop table has no {DEFAULT_CROP!r} crop (the thesis's model)", self.source or None)
        object.__setattr__(self, "_by_name", by_name)

    @property
    def names(self) -> Tuple[str, ...]:
        return tuple(c.name for c in self.crops)

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    def crop(self, name: Optional[str]) -> Crop:
        """The crop called ``name`` (None: the default); GardenError naming the known ones."""
        key = DEFAULT_CROP if name is None else str(name).lower()
        try:
            return self._by_name[key]
        except KeyError:
            where = f" ({self.source})" if self.source else ""
            raise GardenError(f"crop {clip(key, 80)!r} is not in the crop table{where}; known crops: "
                              f"{', '.join(n for n in self.names if n != DEFAULT_CROP)}") from None


def crops_from_dict(data: Any, source: str = "") -> CropTable:
    """The table from ``{"crops": {"carrot": {"threshold": ..., ...}, ...}}``."""
    if not isinstance(data, dict) or not isinstance(data.get("crops"), dict):
        raise GardenError('expected an object with "crops": {name: {...}}', source or None)
    crops = []
    for name, values in data["crops"].items():
        if not isinstance(values, dict):
            raise GardenError(f"crops.{name}: expected an object, got {json.dumps(values)}", source or None)
        missing = [f for f in _FIELDS if f not in values]
        unknown = sorted(set(values) - set(_FIELDS))
        if missing or unknown:
            what = "; ".join(filter(None, (missing and f"missing {', '.join(missing)}",
                                           unknown and f"unknown {', '.join(unknown)}")))
            raise GardenError(f"crops.{name}: {what}", source or None)
        try:
            crops.append(Crop(str(name).lower(), **{f: values[f] for f in _FIELDS}))
        except GardenError as exc:
            raise GardenError(f"crops.{name}: {exc.reason}", source or None) from None
    return CropTable(tuple(crops), source)


def load_crops(path: PathLike = CROPS_FILE) -> CropTable:
    """Read a crop table (default: common/crops.json); GardenError naming the file."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise GardenError("no such crop table", str(path)) from None
    except json.JSONDecodeError as exc:
        raise GardenError(f"invalid JSON: {exc.msg}", str(path), exc.lineno) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise GardenError(f"cannot read: {exc}", str(path)) from None
    return crops_from_dict(data, str(path))


__all__ = ["CROPS_FILE", "DEFAULT_CROP", "Crop", "CropTable", "crops_from_dict", "load_crops"]
