"""Runs LAPKT 0.2.1 (``lapkt_cmd.py``) with the problem's action costs kept.

LAPKT 0.2.1 looks for ``(increase (total-cost) ...)`` among an action's
effects, but tarski 0.9.1 has already moved that effect into
``action.cost`` (an ``AdditiveActionCost``); LAPKT then overwrites
``action.cost`` with 1 and searches with unit costs. This launcher wraps
LAPKT's ``process_problem`` in this process only: after LAPKT's own
preprocessing it puts each action's cost term (for example
``(move-distance ?x ?y)``) back, so the grounder gives every ground action
its real cost. Nothing installed is edited.

Usage (the same arguments as ``lapkt_cmd.py``)::

    python .../farmbot_rosplan/planners/lapkt_launcher.py BFWS -d D -p P \
        --search_type DUAL-BFWS --anytime --plan_file F

It runs as a script, not with ``-m``, so that starting it does not import
this package (and the PDDL tools) in the child.

``--ignore-costs`` (first argument) runs LAPKT unpatched, to compare.
"""
from __future__ import annotations

import os
import sys
from typing import Callable, Sequence

# Run as a script, sys.path[0] is this directory, whose lapkt.py would hide the real lapkt.
_HERE = os.path.dirname(os.path.realpath(__file__))
sys.path[:] = [p for p in sys.path if os.path.realpath(p or ".") != _HERE]


def keep_action_costs(process_problem: Callable) -> Callable:
    """Wrap LAPKT's ``process_problem`` so that tarski's action costs survive it."""
    from tarski.fstrips.action import AdditiveActionCost

    def process_problem_keeping_costs(problem, *args, **kwargs):
        costs = {name: action.cost for name, action in problem.actions.items()}
        result = process_problem(problem, *args, **kwargs)
        if problem.plan_metric:  # without a metric every action costs 1, as LAPKT does
            for name, action in problem.actions.items():
                cost = costs.get(name)
                if isinstance(cost, AdditiveActionCost):
                    action.cost = cost.addend
        return result

    return process_problem_keeping_costs


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    patch = True
    if args and args[0] == "--ignore-costs":
        patch = False
        args = args[1:]
    from lapkt.pddl.tarski import tarski_util
    from lapkt.load_planner import Planner
    from lapkt.parseargs import process_arguments

    if patch:
        # ground_generate_task looks process_problem up in its module at call time.
        tarski_util.process_problem = keep_action_costs(tarski_util.process_problem)
    sys.argv = ["lapkt_cmd.py", *args]
    config = process_arguments()
    planner = Planner(config)
    status = planner.solve()
    print("PLANNER_EXIT_CODE:", status, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
