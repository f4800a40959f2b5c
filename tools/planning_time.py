"""Wall time of one planner-interface run (planner, VAL, route optimiser, plan.pddl), as the
rosplan_planner_interface node makes it, without ROS (farmbot_rosplan.planning.run_planner).

    python tools/planning_time.py [--planner lama-first] [--no-route] [--repeats 5] [--time-limit 10]
                                  GARDEN_OR_LAYOUT...

GARDEN_OR_LAYOUT: small, large, a garden file, or block:N / row:N (a benchmark layout of N
positions): the problem is `generate_problem --task watering --domain cost`'s; or sowing:GARDEN,
the first transition of the thesis's program on the garden (d0: the initial world, every plant
sown), which the APP plans first. Prints one line per
problem: the median and every run's seconds, the optimiser's median and worst seconds (replay and
VAL included), and what the optimiser did on the last run.
"""
import argparse
import statistics
import tempfile
import time
from pathlib import Path

from farmbot_rosplan import paths
from farmbot_rosplan.garden.generator import watering_garden_problem, watering_problem
from farmbot_rosplan.garden.loader import load_garden
from farmbot_rosplan.pddl.reader import load_domain
from farmbot_rosplan.pddl.writer import format_problem
from farmbot_rosplan.planning.run import PlannerConfig, run_planner


def problem_text(spec: str, domain) -> str:
    if spec.startswith("sowing:"):
        from dataclasses import replace

        from farmbot_rosplan.cli.generate_app import DEFAULT_TEMPLATE, build
        from farmbot_rosplan.garden.generator import initial_world_problem
        from farmbot_rosplan.pddl.model import Atom, Literal

        garden = spec.split(":", 1)[1]
        d0 = build(garden, DEFAULT_TEMPLATE, "cost")["Transitions"][0]
        goal = tuple(Literal(Atom(g["predicate"], tuple(g["parameters"].values())), False)
                     for g in d0["AchievementGoals"])
        return format_problem(replace(initial_world_problem(load_garden(garden), domain), goal=goal), domain)
    if ":" in spec and spec.split(":")[0] in ("block", "row"):
        layout, size = spec.split(":")
        return format_problem(watering_problem(int(size), layout=layout, domain="cost"), domain)
    return format_problem(watering_garden_problem(load_garden(spec), "cost"), domain)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("problems", nargs="+", metavar="GARDEN_OR_LAYOUT")
    parser.add_argument("--planner", default="lama-first")
    parser.add_argument("--no-route", action="store_true")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--time-limit", type=float, default=10.0)
    args = parser.parse_args()
    domain_path = str(paths.domain_path("cost"))
    domain = load_domain(domain_path)
    for spec in args.problems:
        text = problem_text(spec, domain)
        seconds, optimiser, outcome = [], [], None
        for _ in range(args.repeats):
            with tempfile.TemporaryDirectory() as work:
                config = PlannerConfig(planner=args.planner, planner_time_limit=args.time_limit,
                                       domain_path=domain_path, problem_path=str(Path(work) / "problem.pddl"),
                                       data_path=work, route_optimizer=not args.no_route)
                start = time.perf_counter()
                outcome = run_planner(config, text)
                seconds.append(time.perf_counter() - start)
                if outcome.route is not None:
                    optimiser.append(outcome.route.seconds)
        route = outcome.route.summary() if outcome and outcome.route else "no route optimiser"
        print(f"{spec} ({'sowing' if spec.startswith('sowing:') else 'watering'}, {args.planner}{'' if args.no_route else '+route'}): "
              f"median {statistics.median(seconds):.3f} s over {len(seconds)} runs "
              f"[{', '.join(f'{s:.2f}' for s in seconds)}]; optimiser median "
              f"{statistics.median(optimiser) if optimiser else float('nan'):.3f} s "
              f"(max {max(optimiser) if optimiser else float('nan'):.3f}); plan found: {outcome.plan_found}; last: {route}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
