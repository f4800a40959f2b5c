"""Weeding that scales: d4's planning time against d3's on the same garden.

``bench_weeding`` stages a garden after d2 (everything sown and watered), and
after d3 with weeds found the real way: the simulated FarmBot grows ``rounds``
weeds around every plant, and the FarmBot action interface's ``detect_weed``
sees them through plant-detection over a private mosquitto; its KB updates go
into the in-process knowledge base, which writes the d3 and d4 problems. Each
planner solves each problem ``repeats`` times; the table gives the medians and
d4/d3 (pddl/README.md, "Weeds": the d4 problem has d3's objects however many
weeds there are, so the ratio should stay near 1).

    bench_weeding --garden large --rounds 7 --planners ff,lama-first,lama --repeats 5 --out weeding.csv
    make_results ... --weeding weeding.csv
"""
from __future__ import annotations

import math
import sys
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

from farmbot_rosplan import paths
from farmbot_rosplan.dispatch.actions import INFO_WEEDS_FOUND
from farmbot_rosplan.dispatch.actions import DispatchAction
from farmbot_rosplan.errors import FarmbotRosplanError
from farmbot_rosplan.garden import Garden
from farmbot_rosplan.garden.generator import initial_world_problem
from farmbot_rosplan.kb.items import ItemKind, KnowledgeItem, UpdateKind
from farmbot_rosplan.kb.knowledge_base import KnowledgeBase
from farmbot_rosplan.pddl.model import Atom
from farmbot_rosplan.pddl.reader import load_domain
from farmbot_rosplan.pddl.writer import format_problem

#: the d3 and d4 goals of the thesis's APP, per plant position
GOALS = {"d3": "checked-weed-exist", "d4": "weed-removed"}


def _goal(kb: KnowledgeBase, predicate: str, positions: Sequence[str]) -> None:
    goals = [KnowledgeItem(ItemKind.FACT, name=predicate, values=(("x", p),)) for p in positions]
    kb.update_array([UpdateKind.ADD_GOAL] * len(goals), goals)


def staged_kb(garden: Garden, kind: str, stage: str) -> KnowledgeBase:
    """The KB at the start of ``stage`` ("d3" or "d4") of the thesis's APP: every
    plant sown (and watered, for d3); for d4 also checked for weeds (the sensed
    facts are the caller's). The gantry is at the last plant, with the watering
    nozzle before d3 and no tool before d4, as the plans before them leave it."""
    if stage not in GOALS:
        raise FarmbotRosplanError(f"stage must be one of {', '.join(GOALS)}, not {stage!r}")
    domain = load_domain(paths.domain_path(kind))
    world = initial_world_problem(garden, domain)
    names = garden.position_names
    init = {a for a in world.init if a.predicate not in ("no-plant-at", "container-has", "farmbot-at")}
    init |= {Atom("plant-at", (p, garden.plant_name(p))) for p in names}
    init.add(Atom("farmbot-at", (names[-1],)))
    if stage == "d3":
        init |= {Atom("watered", (p, garden.plant_name(p))) for p in names}
        init -= {Atom("tool-mount-free", ()), Atom("tool-at", ("wateringnozzlepos", "wateringnozzle"))}
        init.add(Atom("carry-tool", ("wateringnozzle",)))
    else:
        init |= {Atom("checked-weed-exist", (p,)) for p in names}
    kb = KnowledgeBase(domain)
    kb.load_problem(replace(world, init=frozenset(init)))
    _goal(kb, GOALS[stage], names)
    return kb


def detect_weeds_everywhere(garden: Garden, interface, kb) -> Tuple[List, int]:
    """detect_weed at every plant through ``interface`` (its client's gantry is
    moved there first); the KB updates and how many weeds were new."""
    updates: List = []
    found = 0
    for p in garden.position_names:
        pt = garden.location(p).point
        interface.client.move_absolute(pt.x, pt.y, pt.z)
        outcome = interface.execute(DispatchAction(0, 0, "detect_weed", (("x", p), ("p", garden.plant_name(p)))), kb)
        if not outcome.success:
            raise FarmbotRosplanError(f"detect_weed at {p}: {outcome.reason}")
        updates += outcome.updates
        found += int(dict(outcome.info).get(INFO_WEEDS_FOUND, 0))
    return updates, found


def staged_garden(garden: Garden, rounds: int, seed: int = 11):
    """A running broker, simulated FarmBot, client and action interface on
    ``garden`` with ``rounds`` weeds grown around each plant; the caller stops
    them (``close_staged``)."""
    from farmbot_rosplan.farmbot.action_interface import FarmbotActionInterface
    from farmbot_rosplan.farmbot.client import BrokerConfig, FarmbotClient
    from farmbot_rosplan.sim.broker import MosquittoBroker
    from farmbot_rosplan.sim.config import SimConfig
    from farmbot_rosplan.sim.device import SimulatedFarmbot
    from farmbot_rosplan.sim.garden_state import WeedModel

    broker = MosquittoBroker().start()
    cfg = SimConfig.from_garden(garden, plants=garden.position_names, time_scale=math.inf,
                                weeds=WeedModel(spawn_probability=0.0), seed=seed)
    sim = SimulatedFarmbot(cfg, port=broker.port).start()
    sim.grow_weeds(rounds)
    client = FarmbotClient(BrokerConfig(port=broker.port, device=cfg.device), request_timeout=60).connect()
    interface = FarmbotActionInterface(client, garden, load_domain(paths.domain_path("classical")))
    return broker, sim, client, interface


def close_staged(staged) -> None:
    broker, sim, client, _ = staged
    client.close()
    sim.stop()
    broker.stop()


def problems(garden: Garden, kind: str, updates) -> Dict[str, Tuple[int, int, str]]:
    """The d3 and d4 problems of ``kind``'s domain (d4 with the sensing
    ``updates``): stage -> (objects, facts, PDDL text)."""
    d3, d4 = staged_kb(garden, kind, "d3"), staged_kb(garden, kind, "d4")
    d4.update_array([k for k, _ in updates], [i for _, i in updates])
    out = {}
    for stage, kb in (("d3", d3), ("d4", d4)):
        problem = kb.to_problem(stage)
        out[stage] = (len(problem.objects), len(problem.init), format_problem(problem, kb.domain))
    return out


def domain_kind(planner) -> str:
    """The thesis's pairing (section VIII-A): LAMA and Dual-BFWS on the cost domain, the others classical."""
    return "cost" if planner.needs_costs or planner.name == "lama" else "classical"


def detected_weeds(garden: Garden, rounds: int) -> Tuple[List, int]:
    """Stage the garden with ``rounds`` weeds around every plant and run detect_weed at each:
    (the KB updates it sent, the number of weeds found)."""
    staged = staged_garden(garden, rounds)
    try:
        kb = staged_kb(garden, "classical", "d4")
        return detect_weeds_everywhere(garden, staged[3], kb)
    finally:
        close_staged(staged)


def solve_stages(garden: Garden, planners, updates, found: int, repeats: int, time_limit: float,
                 progress: bool = False) -> List[Dict]:
    """Solve d3 and d4 (with the detected weeds' ``updates``) with each (planner, domain kind)
    ``repeats`` times: one row per solve. ``progress``: a tqdm bar on stderr, one step per solve."""
    from tqdm import tqdm

    from farmbot_rosplan.planners import PlanStatus

    rows = []
    bar = tqdm(total=len(planners) * len(GOALS) * repeats, desc="bench_weeding", unit="solve",
               disable=not progress, file=sys.stderr)
    with bar, tempfile.TemporaryDirectory(prefix="bench_weeding-") as tmp:
        for planner, kind in planners:
            texts = problems(garden, kind, updates)
            for stage, (n_objects, n_facts, text) in texts.items():
                path = Path(tmp) / f"{stage}-{kind}.pddl"
                path.write_text(text)
                for rep in range(1, repeats + 1):
                    bar.set_postfix_str(f"{planner.name} {kind} {stage} #{rep}")
                    result = planner.solve(paths.domain_path(kind), path, time_limit, validate=True)
                    bar.update()
                    first = result.plans[0] if result.plans else None
                    t = first.time if (planner.anytime and first) else result.wall_time
                    valid = bool(first and first.validation and first.validation.valid)
                    rows.append({"planner": planner.name, "domain": kind, "stage": stage, "repeat": rep,
                                 "weeds": found if stage == "d4" else 0, "objects": n_objects,
                                 "facts": n_facts, "status": result.status.value,
                                 "valid": valid, "time": round(t, 4), "wall_time": round(result.wall_time, 4),
                                 "length": len(first.plan.actions) if first else 0})
                    if result.status is not PlanStatus.SOLVED:
                        bar.write(f"  {planner.name} {stage}: {result.status.value}: {result.message}", file=sys.stderr)
    return rows
