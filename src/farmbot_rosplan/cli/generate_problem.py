"""``generate_problem``: a garden and a task to a PDDL problem.

    generate_problem --garden small --task initial --domain cost -o initial.pddl
    generate_problem --layout block --size 50 --task watering --domain classical
    generate_problem --garden my_garden.json --task watering

``--task initial`` is the APP's initial world state (empty bed, seeds in the
tray, tools in the bay, no goal); ``--task watering`` puts a plant that needs
water at every position, goal all watered (the thesis's scale-up problem).
Bad input prints one line to stderr and exits 2.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Optional, Sequence

from farmbot_rosplan.errors import FarmbotRosplanError

PROG = "generate_problem"
BAD_INPUT = 2


class _OneLineParser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line."""

    def error(self, message):
        self.exit(BAD_INPUT, f"{self.prog}: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    from farmbot_rosplan.garden.generator import TASKS
    from farmbot_rosplan.paths import DOMAIN_FILES
    from farmbot_rosplan.garden.layouts import LAYOUTS

    parser = _OneLineParser(prog=PROG, description="Write a FarmBot PDDL problem for a garden and a task.")
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--garden", metavar="NAME|FILE",
                       help="a garden of common/gardens (small, large, scenarios) or a garden JSON file")
    where.add_argument("--layout", choices=LAYOUTS, help="a benchmark layout (thesis section V-A); needs --size")
    parser.add_argument("--size", type=int, metavar="N", help="number of positions of the --layout")
    parser.add_argument("--task", choices=TASKS, default="initial", help="default: initial")
    parser.add_argument("--domain", choices=sorted(DOMAIN_FILES), default="cost", help="default: cost")
    parser.add_argument("--name", help="problem name (default: from the task and garden)")
    parser.add_argument("-o", "--output", type=Path, metavar="FILE", help="write here instead of stdout")
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.layout and args.size is None:
        parser.error("--layout needs --size N")
    if args.garden and args.size is not None:
        parser.error("--size goes with --layout, not --garden")
    if args.size is not None and args.size < 1:
        parser.error(f"--size must be at least 1, got {args.size}")
    try:
        text = _generate(args)
        if args.output:
            from farmbot_rosplan.errors import InputError

            try:
                args.output.write_text(text, encoding="utf-8")
            except OSError as exc:
                raise InputError(f"cannot write: {exc.strerror}", str(args.output)) from None
        else:
            sys.stdout.write(text)
    except FarmbotRosplanError as exc:
        sys.stderr.write(f"{PROG}: {exc}\n")
        return BAD_INPUT
    return 0


def _generate(args) -> str:
    from dataclasses import replace

    from farmbot_rosplan.garden import layout, load_garden
    from farmbot_rosplan.garden.generator import problem_for, resolve_domain, watering_problem
    from farmbot_rosplan.pddl.writer import format_problem

    domain = resolve_domain(args.domain)
    if args.layout and args.task == "watering":
        problem = watering_problem(args.size, args.layout, domain)
    else:
        garden = layout(args.layout, args.size) if args.layout else load_garden(args.garden)
        problem = problem_for(args.task, garden, domain)
    if args.name:
        problem = replace(problem, name=args.name.lower())
    return format_problem(problem, domain)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
