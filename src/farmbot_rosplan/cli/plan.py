"""``plan``: solve a PDDL problem with one of the planners and check the plan with VAL.

    plan --planner lama --time-limit 10 DOMAIN PROBLEM
    plan --planner ff --distances pddl/problems/scenario2-cost.pddl pddl/domain-classical.pddl pddl/problems/scenario2.pddl
    plan --planner-command "ff -o DOMAIN -f PROBLEM" DOMAIN PROBLEM
    plan --planner lama-first --route DOMAIN PROBLEM     # then the route optimiser (docs/routes.md)
    plan --planner lama-first+route DOMAIN PROBLEM       # the same: NAME+route, as everywhere
    plan --json ...

A task-level domain (the task and numeric domains, routes.tasks.TASK_DOMAINS) is
planned as the planner interface plans it: the planner is given the domain without
its moves, which are written after it; ``--whole`` gives it the whole domain.

Bad input (a missing file, a PDDL syntax error, an unknown planner, a planner
that is not installed, an unsolvable problem) prints one line to stderr and
exits non-zero; see EXIT_CODES.
"""
from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path
from types import MappingProxyType
from typing import List, Optional, Sequence

from farmbot_rosplan.errors import FarmbotRosplanError, InputError
from farmbot_rosplan.planners import (PLANNER_NAMES, ROUTE_SUFFIX, PlanResult, PlanStatus, command_planner,
                                      make_planner, split_route_suffix)
from farmbot_rosplan.routes.tsp import DEFAULT_SOLVER

PROG = "plan"
EXIT_CODES = MappingProxyType({
    "solved": 0,
    "bad input": 2,  # usage, missing file, PDDL syntax error, unknown planner
    PlanStatus.NOT_INSTALLED: 3,
    PlanStatus.UNSOLVABLE: 4,
    PlanStatus.TIMEOUT: 5,
    PlanStatus.ERROR: 6,
    "invalid plan": 7,  # plans were found but VAL rejected every one
})


class _OneLineParser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line instead of usage + error."""

    def error(self, message):
        self.exit(EXIT_CODES["bad input"], f"{self.prog}: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    codes = ", ".join(f"{code} {name.value if isinstance(name, PlanStatus) else name}" for name, code in EXIT_CODES.items())
    parser = _OneLineParser(
        prog=PROG,
        description="Solve a PDDL problem with a planner; print the plan, its length, cost, VAL verdict and timings.",
        epilog=f"Exit status: {codes}.",
    )
    parser.add_argument("domain", metavar="DOMAIN", type=Path, help="the PDDL domain file")
    # optional here so that one file alone gets the message that both are needed (see run)
    parser.add_argument("problem", metavar="PROBLEM", type=Path, nargs="?", help="the PDDL problem file")
    parser.add_argument("--planner", "-p", default="lama",
                        help=f"one of {', '.join(PLANNER_NAMES)} (default lama); NAME{ROUTE_SUFFIX} adds the "
                             f"route optimiser, as --route does")
    parser.add_argument("--planner-command", metavar="CMD",
                        help="a ROSPlan planner_command with DOMAIN and PROBLEM placeholders (instead of --planner)")
    parser.add_argument("--time-limit", "-t", type=float, default=10.0, metavar="S",
                        help="wall-clock limit in seconds (default 10); anytime planners use all of it")
    parser.add_argument("--distances", type=Path, metavar="COST_PROBLEM",
                        help="a cost problem whose (move-distance a b) values give STRIPS plans a move cost")
    parser.add_argument("--route", action="store_true",
                        help="optimise the route of the plan found (farmbot_rosplan.routes); kept only when "
                             "valid and cheaper; --json reports the move cost before and after")
    parser.add_argument("--route-solver", default=None, metavar="NAME",
                        help=f"the optimiser's solver (default {DEFAULT_SOLVER}; see docs/routes.md); implies --route")
    parser.add_argument("--whole", action="store_true",
                        help="give the planner the whole domain, moves included, also where the planner "
                             "interface plans at task level (the task and numeric domains: docs/scale.md)")
    parser.add_argument("--no-validate", action="store_true", help="do not run VAL")
    parser.add_argument("--no-check", action="store_true",
                        help="do not read the PDDL first (the check gives file:line for syntax errors)")
    parser.add_argument("--all-plans", action="store_true", help="print every plan found, not only the best")
    parser.add_argument("--json", action="store_true", help="machine-readable output on stdout")
    parser.add_argument("--verbose", "-v", action="store_true", help="log what is run, and the planner's output on failure")
    return parser


def _check_inputs(args):
    """The problem as read (None with --no-check); InputError naming the file otherwise."""
    for path in (args.domain, args.problem) + ((args.distances,) if args.distances else ()):
        if not path.is_file():
            raise InputError("no such file" if not path.exists() else "not a file", str(path))
    if args.time_limit <= 0:
        raise InputError(f"--time-limit must be positive, not {args.time_limit:g}")
    if args.no_check:
        return None
    from farmbot_rosplan.pddl.reader import load_domain, load_problem

    return load_problem(args.problem, load_domain(args.domain))


def _distance(args, problem):
    """Move distances from --distances, else from the problem's own (move-distance a b) values."""
    from farmbot_rosplan.planners.distances import MOVE_DISTANCE, distances_of, problem_distances

    if args.distances:
        return problem_distances(args.distances)
    if problem is not None and any(term.name == MOVE_DISTANCE for term, _ in problem.functions):
        return distances_of(problem, str(args.problem))
    return None


def route_to_json(report) -> Optional[dict]:
    if report is None:
        return None
    return {
        "changed": report.changed,
        "move_cost_before": report.cost_before,
        "move_cost_after": report.cost_after,
        "saved": report.saved,
        "seconds": round(report.seconds, 4),
        "solver": report.solver,
        "visits": report.visits,
        "blocks": report.blocks,
        "message": report.message,
    }


def result_to_json(result: PlanResult, route=None) -> dict:
    best = result.best
    return {
        "planner": result.planner,
        "status": result.status.value,
        "exit_code": result.exit_code,
        "wall_time": round(result.wall_time, 4),
        "message": result.message,
        "best": None if best is None else result.plans.index(best),
        "plans": [
            {
                "time": round(found.time, 4),
                "length": found.length,
                "cost": found.cost,
                "move_cost": found.move_cost,
                "valid": None if found.validation is None else found.validation.valid,
                "val_value": None if found.validation is None else found.validation.value,
                "val_message": None if found.validation is None else found.validation.message,
                "actions": found.plan.to_text().splitlines(),
            }
            for found in result.plans
        ],
        "route": route_to_json(route),
    }


def _number(value: Optional[float]) -> str:
    if value is None:
        return "-"
    return f"{value:g}"


def format_result(result: PlanResult, all_plans: bool = False) -> str:
    lines: List[str] = []
    best = result.best
    lines.append(f"planner: {result.planner}   status: {result.status.value}   exit code: {result.exit_code}   "
                 f"wall time: {result.wall_time:.2f} s")
    if result.message:
        lines.append(f"note: {result.message}")
    shown = list(enumerate(result.plans, 1)) if all_plans else (
        [(result.plans.index(best) + 1, best)] if best else [])
    for number, found in shown:
        verdict = "not validated" if found.validation is None else (
            "valid" if found.validation.valid else f"INVALID ({found.validation.message})")
        lines.append("")
        lines.append(f"plan {number} of {len(result.plans)}{' (best)' if found is best else ''}: "
                     f"found at {found.time:.2f} s, length {found.length}, cost {_number(found.cost)}"
                     + (f", move cost {_number(found.move_cost)}" if found.move_cost is not None else "")
                     + f", VAL: {verdict}")
        for step, action in enumerate(found.plan.to_text().splitlines()):
            lines.append(f"  {step:3d}: {action}")
    if len(result.plans) > 1:
        lines.append("")
        lines.append("plans found:  #   time s  length    cost  VAL")
        for number, found in enumerate(result.plans, 1):
            valid = "-" if found.validation is None else ("valid" if found.validation.valid else "invalid")
            lines.append(f"             {number:<3d} {found.time:6.2f}  {found.length:6d}  {_number(found.cost):>6}  {valid}")
    return "\n".join(lines)


def _failure_line(result: PlanResult, args) -> Optional[str]:
    where = f"{args.problem}"
    if result.status is PlanStatus.SOLVED:
        if result.best is None:
            first = next(p for p in result.plans if p.validation is not None)
            return f"{where}: VAL rejected every plan of {result.planner}: {first.validation.message}"
        return None
    reason = result.message or result.status.value
    if result.status is PlanStatus.UNSOLVABLE:
        return f"{where}: unsolvable: {reason}"
    if result.status is PlanStatus.TIMEOUT:
        return f"{where}: {reason}"
    return reason if str(args.problem) in reason or str(args.domain) in reason else f"{where}: {reason}"


def _exit_code(result: PlanResult) -> int:
    if result.status is PlanStatus.SOLVED:
        return EXIT_CODES["solved"] if result.best is not None else EXIT_CODES["invalid plan"]
    return EXIT_CODES[result.status]


def run(argv: Optional[Sequence[str]] = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.problem is None:
        parser.error(f"the following arguments are required: PROBLEM: {PROG} needs a DOMAIN and a PROBLEM file, "
                     f"in that order; got only {args.domain}")
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.WARNING,
                        format=f"{PROG}: %(levelname)s: %(message)s")
    name, suffixed = split_route_suffix(args.planner)
    planner = command_planner(args.planner_command) if args.planner_command else make_planner(name)
    problem = _check_inputs(args)
    if not args.whole:
        from farmbot_rosplan.routes.tasks import at_task_level

        planner = at_task_level(planner, args.domain)   # as the planner interface plans it
    distance = _distance(args, problem)
    route = None
    if args.route or args.route_solver or suffixed:
        from farmbot_rosplan.routes import RouteOptimizer, RoutePlanner

        routed = RoutePlanner(planner, RouteOptimizer(args.route_solver or DEFAULT_SOLVER))
        result, route = routed.solve_with_report(args.domain, args.problem, args.time_limit,
                                                 validate=not args.no_validate, distance=distance)
    else:
        result = planner.solve(args.domain, args.problem, args.time_limit, validate=not args.no_validate,
                               distance=distance)
    if args.json:
        print(json.dumps(result_to_json(result, route), indent=2))
    elif result.plans:
        print(format_result(result, args.all_plans))
        if route is not None:
            print("")
            print(route.summary())
    failure = _failure_line(result, args)
    if failure:
        print(f"{PROG}: {failure}", file=sys.stderr)
        if args.verbose and result.log:
            print(result.log, file=sys.stderr)
    return _exit_code(result)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of scripts/plan; never lets a traceback through."""
    try:
        return run(argv)
    except InputError as err:
        print(f"{PROG}: {err}", file=sys.stderr)
        return EXIT_CODES["bad input"]
    except FarmbotRosplanError as err:  # PlannerError: unknown planner, bad planner command
        print(f"{PROG}: {err}", file=sys.stderr)
        return EXIT_CODES["bad input"]
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except Exception as err:  # a bug: still one line, with what and where
        print(f"{PROG}: internal error: {type(err).__name__}: {err}", file=sys.stderr)
        return 70


if __name__ == "__main__":
    sys.exit(main())
