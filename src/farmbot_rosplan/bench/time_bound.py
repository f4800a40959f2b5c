"""The least move time any plan can take for the thesis's program on a garden (docs/routes.md,
"Targets": issue 10's 40 % target measured against it).

    python -m farmbot_rosplan.bench.time_bound [--garden large] [REPORT.json ...]

Move time is the simulated FarmBot's (sim.motion.MotionModel, three axes at once, trapezoidal
speed), for the commands the action interface sends for a ``move``
(farmbot.action_interface: with a tool mounted, up to safe Z, across, down to the target's Z).
Every plant sits at the safe Z, so a move between plants is one XY move; the seed tray is 340 mm
lower, so a move to it or away from it also moves Z that far.

A lower bound for each transition, from the visits its goals force on any plan:

- sowing (d0): every plant is visited once, each right after a visit to the seed tray (the seeder
  holds one seed). Whatever the order, the moves are tray -> plant for every plant and
  plant -> tray for all but the last, plus the Z moves at the tray: at least
  2 * sum T(tray, p) - max T(tray, p) + 2 * plants * T_z(340), tool pick-up left out;
- a moisture check, a watering of every plant, a weed detection or a weeding (d1 to d4): every
  plant is visited at least once, so the moves take at least the shortest path through all
  plants in move time, from any plant to any plant (exact: tsp.optimal_path, a MILP, on
  durations in whole milliseconds rounded down), tool trips left out.

Leaving visits out and rounding down only lower the bound (move times obey the triangle
inequality). With REPORT.json files (farm.launch's run reports) it compares each run's
simulated move time with the bound over the same transitions, counting a watering transition's
bound only when it watered every plant (else it is left out, which lowers the bound).
"""
from __future__ import annotations

import argparse
import json
import sys
from typing import Dict

from farmbot_rosplan.errors import FarmbotRosplanError, InputError
from farmbot_rosplan.farmbot.action_interface import FarmbotActionConfig
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.routes import tsp
from farmbot_rosplan.sim.config import SimConfig

SOWING, VISIT_ALL = "d0", ("d1", "d2", "d3", "d4")


def bounds(garden_name: str) -> Dict[str, float]:
    garden = load_garden(garden_name)
    motion, safe_z = SimConfig().motion, FarmbotActionConfig().safe_z   # as the simulator and the action interface
    plants = [garden.location(n).point for n in garden.position_names]
    tray = garden.seed_tray.point

    def xy(a, b) -> float:
        return motion.duration((a.x, a.y, safe_z), (b.x, b.y, safe_z))

    z_tray = motion.duration((tray.x, tray.y, safe_z), (tray.x, tray.y, tray.z))
    to_tray = [xy(tray, p) for p in plants]
    sowing = 2 * sum(to_tray) - max(to_tray) + 2 * len(plants) * z_tray
    # a dummy start (node 0, nothing to reach any plant from it): the shortest path with free ends
    ms = [[0] * (len(plants) + 1)] + [[0] + [int(xy(a, b) * 1000) for b in plants] for a in plants]
    optimum = tsp.optimal_path(ms, None, time_limit=300.0)
    all_plants = (optimum.cost if optimum.exact else optimum.bound) / 1000.0
    return {"plants": len(plants), "z_tray": z_tray, SOWING: sowing, "visit_all": all_plants,
            "exact": optimum.exact, "method": optimum.method,
            "program_21": sowing + 20 * all_plants}


def read_report(path: str) -> Dict:
    """A run report's JSON (farm.launch's report.json), or an InputError naming the path."""
    try:
        with open(path, encoding="utf-8") as fh:
            report = json.load(fh)
    except FileNotFoundError:
        raise InputError("no such report file", path) from None
    except json.JSONDecodeError as err:
        raise InputError(f"not a run report: invalid JSON: {err.msg}", path, err.lineno) from None
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(f"cannot read: {err}", path) from None
    if not isinstance(report, dict) or not isinstance(report.get("transitions"), list):
        raise InputError("not a run report: no list of transitions", path)
    return report


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m farmbot_rosplan.bench.time_bound",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--garden", default="large", help="small, large or a garden file (default large)")
    parser.add_argument("reports", nargs="*", metavar="REPORT.json", help="farm.launch run reports to compare")
    args = parser.parse_args(argv)
    try:
        # every report read before the bound, which can take minutes (an exact MILP)
        reports = [(path, read_report(path)) for path in args.reports]
        load_garden(args.garden)
    except FarmbotRosplanError as err:
        print(f"time_bound: {err}", file=sys.stderr)
        return 2
    b = bounds(args.garden)
    print(f"garden {args.garden}, {b['plants']} plants: Z to the seed tray {b['z_tray']:.2f} s")
    print(f"  sowing (d0) at least {b[SOWING]:.1f} s of moves")
    print(f"  visiting every plant (d1-d4) at least {b['visit_all']:.1f} s ({b['method']}"
          f"{'' if b['exact'] else ', a bound'})")
    print(f"  the thesis's 21 transitions (d0, then d1-d4 five times) at least {b['program_21']:.1f} s")
    for path, report in reports:
        moved, bound, left = 0.0, 0.0, []
        for t in report["transitions"]:
            moved += t.get("move_device", 0.0)
            actions = t.get("actions", {})
            name = t.get("name", "?")
            if name == SOWING:
                bound += b[SOWING]
            elif name in VISIT_ALL and (name != "d2" or actions.get("water_plant", 0) == b["plants"]):
                bound += b["visit_all"]
            else:
                left.append(name)
        ratio = f"{moved / bound:.2f}x" if bound > 0 else "no transition it bounds"
        print(f"{path}: {len(report['transitions'])} transitions, move {moved:.1f} s, bound {bound:.1f} s "
              f"({ratio}); 60 % of its move time is {0.6 * moved:.1f} s"
              + (f"; left out: {' '.join(left)}" if left else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
