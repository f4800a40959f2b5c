"""Progress lines and the run report, with the thesis's Table IV breakdown.

Two clocks: wall seconds as measured here, and "simulated" seconds, where the
execution of actions is counted in the device's own time (the simulated
FarmBot runs faster than real time) while planning and the APP/ROS overhead
stay in wall seconds, because a faster device does not make them faster.
On a real FarmBot (time scale 1) both agree.
"""
from __future__ import annotations

import json
from typing import Dict, Optional

from ..errors import clip
from .controller import STOPS, RunReport, TransitionRecord
from .totals import RunTotals

_RECORD_FIELDS = tuple(TransitionRecord.__dataclass_fields__)
#: the route optimiser's savings the table lists one by one (the most recent)
SHOWN_SAVINGS = 100


def progress_line(r: TransitionRecord) -> str:
    cost = "-" if r.plan_cost is None else f"{r.plan_cost:g}"
    status = "ok" if r.succeeded else f"FAILED: {r.reason}"
    extras = []
    if r.count("water_plant") or r.count("skip_watering_plant"):
        extras.append(f"watered {r.count('water_plant')} skipped {r.count('skip_watering_plant')}")
    if r.count("detect_weed"):
        extras.append(f"weeds found {r.weeds_found}")
    if r.count("remove_weed") or r.count("skip_removing_weed"):
        extras.append(f"weeds removed {r.weeds_removed} at {r.count('remove_weed')} plant(s)")
    if r.move_mm:
        extras.append(f"route {r.move_mm:.0f} mm")
    if r.move_saved:
        extras.append(f"route saved {r.move_saved:g}")
    if r.water_ml is not None:     # measured by the simulated device (issue 21)
        extras.append(f"water {r.water_ml:.0f} ml (runoff {r.runoff_ml or 0:.0f}) stress {r.stress_plant_s or 0:.0f} plant-s")
    if r.replans:
        extras.append(f"replans {r.replans}")
    if r.fallback_from:
        extras.append(f"fallback after {clip(r.fallback_from, 160)}")
    return (f"[{r.index + 1:>3}] {r.name} {r.start} -> {r.end}  planner {r.planner} "
            f"{r.planning_time:.2f}s  plan {r.plan_length} actions cost {cost}  "
            f"exec {r.exec_device:.1f}s sim ({r.exec_wall:.2f}s wall)"
            + (("  " + ", ".join(extras)) if extras else "") + f"  {status}")


def totals_of(report: RunReport) -> RunTotals:
    """The report's running sums; a report built without them sums its records."""
    return report.totals if report.totals is not None else RunTotals.of(report.transitions)


def breakdown(report: RunReport) -> Dict[str, float]:
    """Table IV columns, summed over the run (every transition, listed or not)."""
    return totals_of(report).breakdown(report.total_wall)


def to_json(report: RunReport, config: Dict = None) -> str:
    totals = totals_of(report)
    return json.dumps({
        "config": config or {},
        "completed": report.completed,
        "stop_reason": report.stop_reason,
        "final_state": report.final_state,
        "sequence": list(report.sequence),
        "history": dict(report.history),
        "breakdown": totals.breakdown(report.total_wall),
        "totals": totals.to_json(),
        # every finished transition, unless a run without end kept only its last ones (the store has all)
        "transition_count": totals.count,
        "transitions": [_record(r) for r in report.transitions],
        # not in the figures above: the transition stays pending and a resume realizes it again
        "interrupted": _record(report.interrupted) if report.interrupted else None,
    }, indent=2)


def _record(r: TransitionRecord) -> Dict:
    return {**{k: getattr(r, k) for k in r.__dataclass_fields__ if k != "action_counts"},
            "actions": dict(r.action_counts), "other_wall": r.other_wall}


def table(report: RunReport, limit: Optional[int] = None) -> str:
    """Table IV's breakdown, then the run's totals; the last line says how it ended (``ending``)."""
    b = breakdown(report)
    rows = [
        ("Total time", b["total_sim"], b["total_wall"]),
        ("Time for plan dispatching and execution", b["dispatch_exec_sim"], b["dispatch_exec_wall"]),
        ("  Cost (move actions)", b["move_sim"], b["move_wall"]),
        ("  Rest (excl. cost)", b["rest_sim"], b["dispatch_exec_wall"] - b["move_wall"]),
        ("Time taken by planner (limit)", b["planner_limit"], b["planner_limit"]),
        ("Time taken by planner (actual)", b["planner_time"], b["planner_time"]),
        ("  of which to the last plan", b["planner_last_plan"], b["planner_last_plan"]),
        ("Other time (APP, ROS)", b["other_wall"], b["other_wall"]),
    ]
    width = max(len(r[0]) for r in rows)
    lines = [f"{'':{width}}  {'simulated s':>12}  {'wall s':>10}"]
    lines += [f"{name:{width}}  {sim:12.2f}  {wall:10.2f}" for name, sim, wall in rows]
    n = totals_of(report).count
    listed = "" if n == len(report.transitions) else f" (the last {len(report.transitions)} listed)"
    lines.append(f"{n} transition(s){listed}: {' '.join(report.sequence)}; other time per transition "
                 f"{1000 * b['other_per_transition']:.1f} ms")
    lines.append(f"weeds: {b['weeds_found']:g} found, {b['weeds_removed']:g} removed")
    if any(r.water_ml is not None for r in report.transitions) or b["water_ml"] or b["stress_plant_s"]:
        lines.append(f"water stress: {b['stress_plant_s']:.0f} plant-s below threshold; water: {b['water_ml']:.0f} ml "
                     f"dispensed, {b['runoff_ml']:.0f} ml of it ran off (measured by the simulated device)")
    if b["route_optimised_plans"]:
        saved = [r for r in report.transitions if r.move_saved is not None][-SHOWN_SAVINGS:]
        plans = b["route_optimised_plans"]
        lines.append(f"route optimiser: move cost saved {b['move_cost_saved']:g} in {plans:g} plan(s), "
                     f"{b['move_cost_saved'] / plans:.0f} per transition; by transition"
                     + ("" if len(saved) == plans else f" (the last {len(saved)})") + ": "
                     + " ".join(f"{r.name} {r.move_saved:g}" for r in saved))
    fallbacks = [r for r in report.transitions if r.fallback_from]
    if fallbacks:      # the planner column then names the fallback: say whose plans they replaced
        lines.append(f"fallback planner used in {len(fallbacks)} of the {len(report.transitions)} listed "
                     f"transition(s): " + "; ".join(f"{r.name} after {clip(r.fallback_from, 120)}"
                                                     for r in fallbacks[-5:]))
    lines.append(ending(report, limit))
    return "\n".join(lines)


#: how the stop reasons of a stop (not a failure) begin: the controller's stop request, the node's
#: shutdown (ros/app_controller.py) and the device's emergency stop (app/controller.py)


def ending(report: RunReport, limit: Optional[int] = None) -> str:
    """One line: how the run ended (completed N of N / stopped by ... / failed: reason) and what a
    stop interrupted. ``limit``: the transitions asked for (0: until stopped; None: not known)."""
    n = totals_of(report).count
    of = f"{n} of {limit}" if limit else f"{n}"
    without_end = " (a run without end)" if limit == 0 else ""
    if report.completed and not report.stop_reason:
        return f"completed {of} transition(s)"
    stopped = report.interrupted is not None or report.stop_reason.startswith(STOPS)
    # a failed transition is recorded (and counted): the run failed in it, not after it
    failed_in = not stopped and report.transitions and not report.transitions[-1].succeeded
    line = (f"{'stopped' if stopped else 'failed'} {'in transition' if failed_in else 'after'} {of}"
            f"{'' if failed_in else ' transition(s)'}{without_end}: {report.stop_reason or 'no reason given'}")
    r = report.interrupted
    if r is not None:
        done = ", ".join(f"{a} {k}" for a, k in r.action_counts)
        line += (f"; interrupted: {r.name} ({r.start} -> {r.end}) after {sum(k for _, k in r.action_counts)} "
                 f"action(s){f' ({done})' if done else ''}: {r.reason or 'no reason given'}; "
                 f"it stays pending, and a resume replans it")
    return line


def from_json(text: str) -> RunReport:
    """The RunReport back from ``to_json`` (for printing a finished run's report)."""
    data = json.loads(text)
    records = tuple(_record_of(t) for t in data.get("transitions", []))
    totals = RunTotals.from_json(data["totals"]) if "totals" in data else None
    interrupted = _record_of(data["interrupted"]) if data.get("interrupted") else None
    return RunReport(records, bool(data.get("completed")), data.get("stop_reason", ""),
                     data.get("final_state", ""), float(data.get("breakdown", {}).get("total_wall", 0.0)),
                     tuple(data.get("history", {}).items()), interrupted=interrupted, totals=totals)


def _record_of(t: Dict) -> TransitionRecord:
    return TransitionRecord(**{k: v for k, v in t.items() if k in _RECORD_FIELDS and k != "action_counts"},
                            action_counts=tuple(sorted(t.get("actions", {}).items())))
