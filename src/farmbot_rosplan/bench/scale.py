"""Gardens of a thousand plants (issue 20): planning time, memory and route against the size.

    python -m farmbot_rosplan.bench.scale --sizes 100,200,500,1000 --repeats 3

For each size n of the thesis's block layout (section V-A; the optimal
watering route is n + 1 grid steps) and each formulation, one problem is
generated and planned ``--repeats`` times, each run in a fresh process:

``thesis``     the cost domain (a ``move-distance`` for every pair of positions),
               ``lama-first`` then the route optimiser: the thesis's best pair as
               ``plan --route`` runs it; only up to the first size it does not solve
               within ``--thesis-limit``
``task``       the task-level domain (pddl/domain-task.pddl): the planner (``--planner``)
               plans one plant of each class of interchangeable plants, the plan is
               repeated for every plant, the moves are written and the optimiser orders
               them (routes/tasks.py), as the planner interface runs ``domain:=task``
``task-all``   the same with every plant planned at once (no classes): the planner's
               own scaling on the linear task (``--all-limit``; stops as ``thesis`` does)
``numeric``    the numeric domain (pddl/domain-numeric.pddl, issue 21) at task level with
               Kairos (``--planner enhsp`` for ENHSP), as ``domain:=numeric`` runs it; watering with plant I's soil at
               20 + I/1000 % (every reading its own, as in a run: no two plants alike, so
               every plant is planned), sowing as ``task`` (one plant per class). Not in the
               default ``--formulations``; ``--time-limit``

Tasks: ``watering`` (every plant needs water, the thesis's benchmark) and
``sowing`` (the APP's first transition: sow every position); ``--tasks``.

Columns: the problem's objects, facts (init and function values) and file
size; seconds from the planner's start to the optimised, VAL-checked plan
(planner + optimiser, reading the problem included; median), in a process
that has planned a 3-plant problem first, as a running planner node has
(imports, the domain file read once, the solvers loaded); the largest
resident memory of the process and of its planner children (max over runs);
the route's move cost over the optimum (n + 1 steps for watering; the worst
run). Problem generation is timed apart (the first run). The machine is
shared: run it when it is quiet, or say the load next to the numbers.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence

FORMULATIONS = ("thesis", "task", "task-all", "numeric")
DEFAULT_FORMULATIONS = ("thesis", "task", "task-all")
#: ``numeric``'s planner unless ``--planner`` names another (ff reads no numbers)
NUMERIC_PLANNER = "kairos"
TASKS = ("watering", "sowing")


def _problem(formulation: str, task: str, n: int):
    from farmbot_rosplan.garden import layout
    from farmbot_rosplan.garden.generator import initial_world_problem, resolve_domain, watering_garden_problem
    from farmbot_rosplan.pddl.model import Atom, Literal

    garden = layout("block", n)
    if formulation == "numeric":
        from farmbot_rosplan.garden.numeric import numeric_domain, numeric_watering_problem

        domain = numeric_domain()
        if task == "watering":
            readings = {p: 20.0 + i / 1000 for i, p in enumerate(garden.position_names, start=1)}
            return garden, domain, numeric_watering_problem(garden, readings, domain=domain)
    else:
        domain = resolve_domain("cost" if formulation == "thesis" else "task")
    if task == "watering":
        return garden, domain, watering_garden_problem(garden, domain)
    world = initial_world_problem(garden, domain)
    goal = tuple(Literal(Atom("plant-at", (p, garden.plant_name(p)))) for p in garden.position_names)
    return garden, domain, world.__class__(world.name, world.domain_name, world.objects, world.init,
                                           world.functions, goal, world.metric)


def run_one(formulation: str, task: str, n: int, planner_name: str, limit: float, workdir: Path,
            warm: bool = True) -> Dict:
    """One run in this process: generate, write, plan + optimise; a JSON-able dict."""
    from farmbot_rosplan import paths
    from farmbot_rosplan.pddl.plan import move_cost
    from farmbot_rosplan.pddl.writer import write_problem
    from farmbot_rosplan.planners import make_planner
    from farmbot_rosplan.routes import RoutePlanner
    from farmbot_rosplan.routes.tasks import TaskLevelPlanner

    started = time.perf_counter()
    garden, domain, problem = _problem(formulation, task, n)
    path = write_problem(problem, domain, workdir / f"{formulation}-{task}-{n}.pddl")
    generated = time.perf_counter() - started
    domain_path = paths.domain_path({"thesis": "cost", "numeric": "numeric"}.get(formulation, "task"))
    if formulation == "thesis":
        planner = RoutePlanner(make_planner("lama-first"))
    elif formulation == "numeric":
        planner = RoutePlanner(TaskLevelPlanner(make_planner(NUMERIC_PLANNER if planner_name == "ff" else planner_name)),
                               fallback_distance=garden.distance)
    else:
        planner = RoutePlanner(TaskLevelPlanner(make_planner(planner_name), symmetry=formulation == "task"),
                               fallback_distance=garden.distance)
    if warm:   # what a running planner node has done before: imports, the domain read, the solvers loaded
        _, small_domain, small = _problem(formulation, task, 3)
        planner.solve(domain_path, write_problem(small, small_domain, workdir / "warm.pddl"), limit)
    t0 = time.perf_counter()
    result = planner.solve(domain_path, path, limit, validate=True)
    seconds = time.perf_counter() - t0
    best = result.best
    row = {"formulation": formulation, "task": task, "n": n, "objects": len(problem.objects),
           "facts": len(problem.init) + len(problem.functions), "bytes": path.stat().st_size,
           "generate_s": generated, "seconds": seconds, "found": best is not None,
           "valid": bool(best and best.validation and best.validation.valid), "message": result.message[-300:],
           "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
           "planner_rss_mb": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024}
    if best is not None:
        row["move_cost"] = move_cost(best.plan, garden.distance)
        row["optimum"] = n + 1 if task == "watering" else None
        row["actions"] = len(best.plan.actions)
    return row


def _child(formulation: str, task: str, n: int, planner: str, limit: float) -> Dict:
    argv = [sys.executable, "-m", "farmbot_rosplan.bench.scale", "--one", formulation, task, str(n),
            "--planner", planner, "--time-limit", str(limit)]
    done = subprocess.run(argv, capture_output=True, text=True, timeout=limit * 3 + 600)
    for line in reversed(done.stdout.splitlines()):
        if line.startswith("{"):
            return json.loads(line)
    return {"formulation": formulation, "task": task, "n": n, "found": False,
            "message": (done.stderr.strip().splitlines() or [f"exit status {done.returncode}"])[-1]}


def measure(sizes: Sequence[int], formulations: Sequence[str], tasks: Sequence[str], repeats: int,
            planner: str, limits: Dict[str, float], progress=print) -> List[Dict]:
    rows = []
    for task in tasks:
        for formulation in formulations:
            if formulation == "thesis" and task != "watering":
                continue                      # the thesis's benchmark is watering
            for n in sizes:
                runs = [_child(formulation, task, n, planner, limits[formulation]) for _ in range(repeats)]
                found = [r for r in runs if r.get("found")]
                row = dict(runs[0])
                row["runs"], row["solved"] = len(runs), len(found)
                if found:
                    row["seconds"] = statistics.median(r["seconds"] for r in found)
                    row["rss_mb"] = max(r["rss_mb"] for r in found)
                    row["planner_rss_mb"] = max(r["planner_rss_mb"] for r in found)
                    row["move_cost"] = max(r["move_cost"] for r in found)
                    row["valid"] = all(r["valid"] for r in found)
                rows.append(row)
                progress(format_row(row), flush=True)
                if not found and formulation not in ("task", "numeric"):
                    break                     # larger sizes will not finish either
    return rows


HEADER = ("| formulation | task | n | objects | facts | problem | plan + route s (median) | resident MB "
          "(python / planner) | move cost / optimum | generate s |\n|---|---|---|---|---|---|---|---|---|---|")


def format_row(row: Dict) -> str:
    size = f"{row.get('bytes', 0) / 1e6:.2f} MB" if row.get("bytes") else "-"
    if not row.get("solved", row.get("found")):
        timing = f"no plan ({row.get('message', '')[-80:]})"
        memory = ratio = "-"
    else:
        timing = f"{row['seconds']:.2f} ({row.get('solved', 1)}/{row.get('runs', 1)}" \
                 f"{', VAL-valid' if row.get('valid') else ', NOT VALID'})"
        memory = f"{row['rss_mb']:.0f} / {row['planner_rss_mb']:.0f}"
        ratio = (f"{row['move_cost']:g} / {row['optimum']:g} = {row['move_cost'] / row['optimum']:.4f}"
                 if row.get("optimum") else f"{row['move_cost']:g}")
    return (f"| {row['formulation']} | {row['task']} | {row['n']} | {row.get('objects', '-')} | "
            f"{row.get('facts', '-')} | {size} | {timing} | {memory} | {ratio} | {row.get('generate_s', 0):.2f} |")


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m farmbot_rosplan.bench.scale",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--sizes", default="100,200,500,1000")
    parser.add_argument("--formulations", default=",".join(DEFAULT_FORMULATIONS),
                        help=f"some of {', '.join(FORMULATIONS)} (default {','.join(DEFAULT_FORMULATIONS)})")
    parser.add_argument("--tasks", default="watering,sowing")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--planner", default="ff", help="the task formulations' planner (default ff)")
    parser.add_argument("--thesis-limit", type=float, default=60.0, help="seconds for lama-first (default 60)")
    parser.add_argument("--all-limit", type=float, default=60.0, help="seconds for task-all (default 60)")
    parser.add_argument("--time-limit", type=float, default=60.0, help="seconds for task (default 60)")
    parser.add_argument("--json", help="also write the rows to this file")
    parser.add_argument("--one", nargs=3, metavar=("FORMULATION", "TASK", "N"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:
        formulation, task, n = args.one
        with tempfile.TemporaryDirectory(prefix="farmbot-scale-") as tmp:
            print(json.dumps(run_one(formulation, task, int(n), args.planner, args.time_limit, Path(tmp))))
        return 0
    try:
        sizes = [int(s) for s in args.sizes.split(",")]
        formulations = [f.strip() for f in args.formulations.split(",") if f.strip()]
        tasks = [t.strip() for t in args.tasks.split(",") if t.strip()]
        unknown = [f for f in formulations if f not in FORMULATIONS] + [t for t in tasks if t not in TASKS]
        if unknown or any(n < 1 for n in sizes):
            raise ValueError(f"unknown {', '.join(unknown)}" if unknown else "sizes must be positive")
    except ValueError as err:
        parser.error(f"{err} (formulations: {', '.join(FORMULATIONS)}; tasks: {', '.join(TASKS)})")
    print(f"load average {os.getloadavg()[0]:.1f} at the start", flush=True)
    print(HEADER, flush=True)
    limits = {"thesis": args.thesis_limit, "task": args.time_limit, "task-all": args.all_limit,
              "numeric": args.time_limit}
    rows = measure(sizes, formulations, tasks, args.repeats, args.planner, limits)
    print(f"load average {os.getloadavg()[0]:.1f} at the end", flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
