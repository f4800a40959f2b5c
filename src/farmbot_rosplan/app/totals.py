"""Table IV's sums over a run, kept as each transition ends.

A run without end (``transitions:=0``) cannot keep every TransitionRecord in memory;
it keeps these sums, a count, and only its most recent records. ``RunTotals`` is a frozen
value: ``plus(record)`` gives the next one, so a report holds a snapshot, never a view
that a running controller still changes.
"""
from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Dict, Iterable, Mapping, Optional, Sequence

from farmbot_rosplan.dispatch.actions import INFO_MEASURES

#: how many of its most recent records a run without end keeps for its report (the store has them all)
KEPT_RECORDS = 100


@dataclass(frozen=True)
class RunTotals:
    count: int = 0                 # finished transitions (succeeded or not)
    planning: float = 0.0          # TransitionRecord.planning_time, summed
    exec_wall: float = 0.0
    exec_device: float = 0.0
    move_device: float = 0.0
    move_wall: float = 0.0
    planner_limit: float = 0.0
    last_plan: float = 0.0
    weeds_found: int = 0
    weeds_removed: int = 0
    move_saved: float = 0.0        # over the plans the route optimiser ran on
    route_optimised: int = 0       # how many those were
    # issue 21, as the simulated device measured them (0 for a device that does not say): plant-seconds
    # below their threshold, millilitres dispensed and of them run off
    stress_plant_s: float = 0.0
    water_ml: float = 0.0
    runoff_ml: float = 0.0

    def plus(self, r) -> "RunTotals":
        """These totals with the TransitionRecord ``r`` added."""
        return RunTotals(
            count=self.count + 1, planning=self.planning + r.planning_time,
            exec_wall=self.exec_wall + r.exec_wall, exec_device=self.exec_device + r.exec_device,
            move_device=self.move_device + r.move_device, move_wall=self.move_wall + r.move_wall,
            planner_limit=self.planner_limit + r.planner_limit, last_plan=self.last_plan + r.last_plan_time,
            weeds_found=self.weeds_found + r.weeds_found, weeds_removed=self.weeds_removed + r.weeds_removed,
            move_saved=self.move_saved + (r.move_saved or 0.0),
            route_optimised=self.route_optimised + (r.move_saved is not None),
            stress_plant_s=self.stress_plant_s + (getattr(r, "stress_plant_s", None) or 0.0),
            water_ml=self.water_ml + (getattr(r, "water_ml", None) or 0.0),
            runoff_ml=self.runoff_ml + (getattr(r, "runoff_ml", None) or 0.0))

    @classmethod
    def of(cls, records: Iterable) -> "RunTotals":
        totals = cls()
        for r in records:
            totals = totals.plus(r)
        return totals

    def to_json(self) -> Dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_json(cls, data: Mapping) -> "RunTotals":
        """KeyError/TypeError/ValueError on a malformed value (the caller says where)."""
        zero = cls()
        return replace(zero, **{f.name: type(getattr(zero, f.name))(data[f.name])
                                for f in fields(cls) if f.name in data})

    def breakdown(self, total_wall: float) -> Dict[str, float]:
        """Table IV's columns, for a run of ``total_wall`` wall seconds."""
        other_wall = max(0.0, total_wall - self.planning - self.exec_wall)
        return {
            "total_wall": total_wall,
            "total_sim": self.exec_device + self.planning + other_wall,
            "dispatch_exec_sim": self.exec_device,
            "dispatch_exec_wall": self.exec_wall,
            "move_sim": self.move_device,
            "move_wall": self.move_wall,
            "rest_sim": self.exec_device - self.move_device,
            "planner_limit": self.planner_limit,
            "planner_time": self.planning,
            "planner_last_plan": self.last_plan,
            "other_wall": other_wall,
            "other_per_transition": other_wall / self.count if self.count else 0.0,
            "weeds_found": self.weeds_found,
            "weeds_removed": self.weeds_removed,
            # the route optimiser: move cost (move-distance units, mm) saved, over the plans it optimised
            "move_cost_saved": self.move_saved,
            "route_optimised_plans": self.route_optimised,
            "stress_plant_s": self.stress_plant_s,
            "water_ml": self.water_ml,
            "runoff_ml": self.runoff_ml,
        }


def measured(actions: Sequence) -> Dict[str, Optional[float]]:
    """A transition's stress_plant_s, water_ml and runoff_ml: the sums of what its actions' feedback
    says the device measured (INFO_MEASURES); each None when no action said (a real FarmBot)."""
    out: Dict[str, Optional[float]] = {}
    for key in INFO_MEASURES:
        values = [dict(a.info).get(key) for a in actions]
        try:
            said = [float(v) for v in values if v is not None]
        except (TypeError, ValueError):
            said = []
        out[key] = sum(said) if said else None
    return out
