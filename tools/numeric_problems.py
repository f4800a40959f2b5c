#!/usr/bin/env python3
"""The thesis's APP transitions d0-d4 as problems of the numeric domain on a garden, for timing a
numeric planner transition by transition (docs/results.md, "Moisture as a number"):

    python tools/numeric_problems.py large OUT_DIR      # OUT_DIR/d0.pddl ... d4.pddl
    python tools/numeric_problems.py large OUT_DIR --varied   # every plant's reading its own
    plan --planner enhsp -t 600 pddl/domain-numeric.pddl OUT_DIR/d2.pddl

d0 sows every position from the initial world; d1-d4 start from every plant sown at the thesis's
20 % moisture (the soil check's reading): d1 checks the soil, d2 waters every plant (all below the
threshold), d3 looks for weeds, d4 removes weeds at every plant. Goals are the APP's achievement goals.
With ``--varied`` plant I reads 20 + I/10 % instead (the readings of a run differ from plant to
plant): no two plants are then interchangeable, and the planner plans every one of them (the task
level plans one plant per class of plants with the same facts and numbers).
"""
import json
import subprocess
import sys
import tempfile
from pathlib import Path

from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.garden.generator import initial_world_problem
from farmbot_rosplan.garden.numeric import numeric_domain, numeric_watering_problem
from farmbot_rosplan.kb.items import UpdateKind, fact
from farmbot_rosplan.kb.knowledge_base import KnowledgeBase

ROOT = Path(__file__).resolve().parents[1]


def main(argv):
    varied = "--varied" in argv
    argv = [a for a in argv if a != "--varied"]
    if len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    garden, out = load_garden(argv[0]), Path(argv[1])
    out.mkdir(parents=True, exist_ok=True)
    domain = numeric_domain()
    with tempfile.TemporaryDirectory() as tmp:
        app_path = Path(tmp) / "app.json"
        subprocess.run([str(ROOT / "scripts" / "prepare_world"), "--what", "app", "--garden", argv[0], "--domain",
                        "numeric", "--app=", "-o", str(app_path)], check=True, stdout=subprocess.DEVNULL)
        app = json.loads(app_path.read_text())
    sown = numeric_watering_problem(garden, {p: 20.0 + (i / 10 if varied else 0.0)
                                             for i, p in enumerate(garden.position_names, start=1)},
                                    domain=domain)
    for t in app["Transitions"]:
        kb = KnowledgeBase(domain)
        kb.load_problem(initial_world_problem(garden, domain) if t["name"] == "d0" else sown)
        for item in kb.goals():
            kb.update(UpdateKind.REMOVE_GOAL, item)
        if t["name"] != "d2":        # the sensed need-water facts belong to the watering only
            for item in kb.propositions("need-water"):
                kb.update(UpdateKind.REMOVE_KNOWLEDGE, item)
        if t["name"] == "d4":
            for p in garden.position_names:
                kb.update(UpdateKind.ADD_KNOWLEDGE, fact("weed-at", p))
        for goal in t["AchievementGoals"]:
            kb.update(UpdateKind.ADD_GOAL, fact(goal["predicate"], *goal["parameters"].values()))
        (out / f"{t['name']}.pddl").write_text(kb.problem_text(f"{t['name']}-{garden.name}"))
        print(out / f"{t['name']}.pddl")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
