"""Problems for the numeric domain (pddl/domain-numeric.pddl, issue 21).

The watering problem of the cost domain with each plant's soil moisture as a
number: ``(= (moisture plantI) M)`` from the soil check, and from the plant's
crop (common/crops.json) ``(target plantI)``, ``(maximum plantI)`` and
``(ml-per-percent plantI)``. A plant below its crop's threshold needs water,
the others not (what the soil check's sensing writes); the goal is the APP's
``(watered positionI plantI)`` for every plant, and the metric the move cost
plus ``(water-weight)`` per millilitre.
"""
from __future__ import annotations

import math
from dataclasses import replace
from typing import Mapping, Optional, Sequence, Tuple

from farmbot_rosplan import paths
from farmbot_rosplan.errors import GardenError
from farmbot_rosplan.garden.crops import Crop, CropTable, load_crops
from farmbot_rosplan.garden.generator import watering_garden_problem
from farmbot_rosplan.garden.model import Garden
from farmbot_rosplan.pddl.model import Atom, Domain, FunctionTerm, Problem

NUMERIC_DOMAIN = paths.PDDL_DIR / "domain-numeric.pddl"
#: The metric's cost of one millilitre, next to one millimetre of travel.
WATER_WEIGHT = 1.0


def numeric_domain() -> Domain:
    from farmbot_rosplan.pddl.reader import load_domain

    return load_domain(NUMERIC_DOMAIN)


def plant_crops(garden: Garden, table: Optional[CropTable] = None) -> Mapping[str, Crop]:
    """{plantI: its Crop} for every plant position (no crop named: the default, the thesis's)."""
    table = table or load_crops()
    return {garden.plant_name(p): table.crop(garden.crop_of(p)) for p in garden.position_names}


#: A crop's values as the domains' functions of a plant: (function, Crop field). The processes
#: domain (pddl/domain-processes.pddl) also has the threshold and the drying rate.
_CROP_VALUES = (("target", "target"), ("maximum", "maximum"), ("ml-per-percent", "ml_per_percent"),
                ("threshold", "threshold"), ("loss-per-second", "loss_per_second"))
#: (horizon) before the controller has measured the program's cycle: the seconds the default
#: crop's target lasts ((target - threshold) / loss-per-second: 500 s, the thesis's model), so that
#: the processes domain waters to the target, as the numeric domain does, until it knows more.
DEFAULT_HORIZON_S = 500.0


def crop_functions(garden: Garden, table: Optional[CropTable] = None,
                   names: Sequence[str] = ("target", "maximum", "ml-per-percent")) -> Tuple[Tuple[FunctionTerm, float], ...]:
    """The crop values ``names`` (default ``(target p)``, ``(maximum p)``, ``(ml-per-percent p)``)
    of every plant."""
    fields = dict(_CROP_VALUES)
    values = []
    for plant, crop in plant_crops(garden, table).items():
        values += [(FunctionTerm(name, (plant,)), getattr(crop, fields[name])) for name in names]
    return tuple(values)


#: The functions ``with_crops`` writes (a problem's own values of them are replaced).
CROP_FUNCTIONS = tuple(n for n, _ in _CROP_VALUES) + ("water-used", "water-weight", "horizon", "waited")


def with_crops(problem: Problem, garden: Garden, table: Optional[CropTable] = None,
               water_weight: float = WATER_WEIGHT, domain: Optional[Domain] = None) -> Problem:
    """``problem`` for the numeric domain: each plant object's crop values (``crop_functions``),
    ``(= (water-used) 0)`` and ``(= (water-weight) W)``; the generator calls it for every
    problem of a domain with ``(moisture ?p)``. For ``domain`` with more of the crop's values
    (the processes domain: threshold, loss-per-second) those too, and ``(= (horizon)
    DEFAULT_HORIZON_S)``, ``(= (waited) 0)``."""
    if not (isinstance(water_weight, (int, float)) and math.isfinite(water_weight) and water_weight >= 0):
        raise GardenError(f"water_weight {water_weight!r} is not a finite number >= 0")
    declared = {f.name for f in domain.functions} if domain is not None else {"target", "maximum", "ml-per-percent"}
    plants = {o.name for o in problem.objects if o.type == "plant"}
    kept = tuple(f for f in problem.functions if f[0].name not in CROP_FUNCTIONS)
    names = tuple(n for n, _ in _CROP_VALUES if n in declared)
    crops = tuple(f for f in crop_functions(garden, table, names) if f[0].args[0] in plants)
    counters = ((FunctionTerm("water-used", ()), 0.0), (FunctionTerm("water-weight", ()), float(water_weight)))
    if "horizon" in declared:
        counters += ((FunctionTerm("horizon", ()), DEFAULT_HORIZON_S), (FunctionTerm("waited", ()), 0.0))
    return replace(problem, functions=kept + crops + counters)


def numeric_watering_problem(garden: Garden, moisture: Mapping[str, float], *, table: Optional[CropTable] = None,
                             domain: Optional[Domain] = None, water_weight: float = WATER_WEIGHT,
                             name: Optional[str] = None) -> Problem:
    """The d2 watering problem with ``moisture`` {position: %} as read by the soil check."""
    domain = domain or numeric_domain()
    crops = plant_crops(garden, table)
    unknown = sorted(set(moisture) - set(garden.position_names))
    if unknown:
        raise GardenError(f"moisture given for {', '.join(unknown)}, not plant positions of garden {garden.name}")
    base = watering_garden_problem(garden, domain, name=name or f"numeric-watering-{garden.name}")
    init = set(base.init)
    values = []
    for p in garden.position_names:
        plant = garden.plant_name(p)
        if p not in moisture:
            raise GardenError(f"no moisture reading for {p} ({plant})")
        value = moisture[p]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value <= 100:
            raise GardenError(f"moisture of {p}: {value!r} is not a % in [0, 100]")
        values.append((FunctionTerm("moisture", (plant,)), float(value)))
        init.add(Atom("checked-moisture", (p, plant)))    # what the soil check leaves, with its reading
        if value >= crops[plant].threshold:
            init.discard(Atom("need-water", (p, plant)))
            init.add(Atom("not-need-water", (p, plant)))
    problem = with_crops(base, garden, table, water_weight, domain=domain)
    problem = replace(problem, init=frozenset(init), functions=problem.functions + tuple(values))
    problem.check(domain)
    return problem


__all__ = ["CROP_FUNCTIONS", "DEFAULT_HORIZON_S", "NUMERIC_DOMAIN", "WATER_WEIGHT", "crop_functions", "numeric_domain",
           "numeric_watering_problem", "plant_crops", "with_crops"]
