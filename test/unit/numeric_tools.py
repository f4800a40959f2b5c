"""The small garden's first positions with crops, and a watering problem of the numeric domain on
them, for the numeric-domain tests. A helper module of test/unit (not a test)."""
from __future__ import annotations

from farmbot_rosplan.garden import garden_from_dict, garden_to_dict, load_garden
from farmbot_rosplan.garden.numeric import numeric_domain, numeric_watering_problem
from farmbot_rosplan.pddl.writer import write_problem

#: the readings of three plants: two below the default crop's 50 % threshold, one above it
READINGS = {"position1": 20, "position2": 55, "position3": 37.5}


def small_garden(n=3, crops=None):
    """The small garden's first ``n`` positions; ``crops``: {position index: crop}."""
    data = garden_to_dict(load_garden("small"))
    data["positions"] = data["positions"][:n]
    for index, crop in (crops or {}).items():
        data["positions"][index]["crop"] = crop
    return garden_from_dict(data)


def watering_file(path, crops, readings=READINGS):
    """(garden, domain, problem, path): watering the three plants of ``small_garden(3, crops)``
    at ``readings``, written to ``path``."""
    garden, domain = small_garden(3, crops), numeric_domain()
    problem = numeric_watering_problem(garden, readings, domain=domain)
    return garden, domain, problem, write_problem(problem, domain, path)
