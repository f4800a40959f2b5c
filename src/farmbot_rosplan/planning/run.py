"""One planning run, as the planner interface serves it: the planner, then the route
optimiser, then plan.pddl (no ROS; ros/rosplan_planner_interface.py wires it to services).

``PlanningOutcome`` is what one run gives: ``wall_time`` and ``best_plan_time``
name what ``PlanResult.wall_time`` and ``PlanResult.best_plan_time`` name (the
planner's wall seconds, the optimiser's added; the seconds from the start to the
plan returned). The PlannerStatus message carries the same fields.
"""
from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path
from typing import Optional, Tuple

from farmbot_rosplan.dispatch.actions import plan_text
from farmbot_rosplan.errors import FarmbotRosplanError, PlannerError, RequestError, clip
from farmbot_rosplan.names import PROBLEM_INSTANCE
from farmbot_rosplan.paths import confine
from farmbot_rosplan.pddl.plan import route_of
from farmbot_rosplan.pddl.reader import load_domain, load_problem
from farmbot_rosplan.planners import PLANNER_NAMES, command_planner, make_planner
from farmbot_rosplan.planners.distances import MOVE_DISTANCE
from farmbot_rosplan.routes import optimise_result


@dataclass(frozen=True)
class PlannerConfig:
    """The planner interface's parameters (``~planner`` ...), and one request's (``request_config``)."""

    planner: str = "lama-first"
    planner_command: str = ""
    planner_time_limit: float = 30.0
    domain_path: str = ""
    problem_path: str = ""
    data_path: str = "/tmp/"
    use_problem_topic: bool = True
    problem_topic: str = PROBLEM_INSTANCE
    validate: bool = True
    planner_commands: Tuple[Tuple[str, str], ...] = ()   # (name, command line), from the launch file only
    route_optimizer: bool = True
    # the garden (name or JSON file) whose distances the optimiser uses when the problem has no
    # (move-distance a b) values, as on the classical domain; "" = such a plan is not optimised
    route_garden: str = ""


def named_commands(value) -> Tuple[Tuple[str, str], ...]:
    """~planner_commands ({name: command line}) as sorted pairs; PlannerError when malformed."""
    if value in (None, "", {}):
        return ()
    if not isinstance(value, dict) or not all(isinstance(k, str) and isinstance(v, str) for k, v in value.items()):
        raise PlannerError("~planner_commands must map planner names to command lines (strings)")
    return tuple(sorted(value.items()))


@dataclass(frozen=True)
class PlanningOutcome:
    """One planning run: the plan written to plan.pddl, or why there is none."""

    plan_found: bool
    status: str                      # a PlanStatus value: solved, unsolvable, timeout, error, not-installed
    message: str
    plan_text: str = ""              # ROSPlan's planner output lines (dispatch.actions.plan_text)
    exit_code: Optional[int] = None  # the planner process's (None: it never ran)
    wall_time: float = 0.0           # PlanResult.wall_time: the planner's wall seconds, the optimiser's added
    cost: Optional[float] = None     # the returned plan's (FoundPlan.cost)
    planner: str = ""
    best_plan_time: Optional[float] = None   # PlanResult.best_plan_time: seconds to the plan returned
    plans_found: int = 0
    route: Optional[object] = None   # routes.RouteReport when the route optimiser ran
    route_before: Tuple[str, ...] = ()   # the planner's route (positions), when the optimiser changed it

    @property
    def move_saved(self) -> Optional[float]:
        """The move cost the route optimiser saved (0 when it kept the plan; None when it did not run)."""
        if self.route is None or math.isnan(self.route.cost_before):
            return None
        return self.route.cost_before - self.route.cost_after


def run_planner(config: PlannerConfig, problem_text: Optional[str]) -> PlanningOutcome:
    """One planning run: write the problem if given, solve, optimise the route, write plan.pddl."""
    try:
        planner = command_planner(config.planner_command) if config.planner_command.strip() \
            else make_planner(config.planner)
    except FarmbotRosplanError as err:
        return PlanningOutcome(False, "not-installed", str(err))
    if not config.domain_path:
        return PlanningOutcome(False, "error", "no domain_path is set", planner=planner.name)
    if not config.problem_path:
        return PlanningOutcome(False, "error", "no problem_path is set", planner=planner.name)
    if problem_text is not None:
        Path(config.problem_path).parent.mkdir(parents=True, exist_ok=True)
        Path(config.problem_path).write_text(problem_text)
    reader = ThreadPoolExecutor(max_workers=1)
    try:
        # The optimiser needs the problem as a model: read it (tarski; 0.2 s at 50 positions, 0.7 s at
        # 100) while the planner runs in its own process, not after it.
        models = reader.submit(_read_models, config.domain_path, config.problem_path) \
            if config.route_optimizer else None
        result = planner.solve(config.domain_path, config.problem_path, config.planner_time_limit,
                               validate=config.validate)
        route = None
        planned = result.best.plan if result.best is not None else None
        if models is not None and planned is not None:
            try:
                domain, problem = models.result()
                result, route = optimise_result(result, config.domain_path, config.problem_path,
                                                _route_distance(config.route_garden, problem),
                                                validate=config.validate, domain=domain, problem=problem)
            except FarmbotRosplanError as err:  # the planner's plan stands; the status says why it was not optimised
                result = replace(result, message="; ".join(
                    m for m in (result.message, f"route not optimised: {err}") if m))
    finally:
        reader.shutdown(wait=False)   # no plan: the read is not waited for
    best = result.best
    if best is None:
        message = result.message or f"{planner.name}: {result.status.value}"
        if result.exit_code is not None and "exit" not in message:
            message += f" (exit status {result.exit_code})"
        return PlanningOutcome(False, result.status.value, message, exit_code=result.exit_code,
                               wall_time=result.wall_time, planner=planner.name)
    text = plan_text(best.plan.actions)
    if config.data_path:
        Path(config.data_path).mkdir(parents=True, exist_ok=True)
        (Path(config.data_path) / "plan.pddl").write_text(text)
    cost = best.cost
    before = route_of(planned) if (route is not None and route.changed and planned is not None) else ()
    return PlanningOutcome(True, "solved", result.message or "", text, result.exit_code, result.wall_time,
                           cost, planner.name, result.best_plan_time, len(result.plans), route, before)


def _route_distance(garden: str, problem):
    """The garden's distances for a problem without (move-distance a b) values (None: the problem's own,
    or no garden given)."""
    if not garden or any(term.name == MOVE_DISTANCE for term, _ in problem.functions):
        return None
    return _garden(garden).distance


@lru_cache(maxsize=4)
def _garden(name_or_file: str):
    from farmbot_rosplan.garden import load_garden
    return load_garden(name_or_file)


def _read_models(domain_path: str, problem_path: str):
    domain = load_domain(domain_path)
    return domain, load_problem(problem_path, domain)


def request_config(c: PlannerConfig, domain_path: str, problem_path: str, data_path: str,
                   planner_command: str, use_problem_topic: bool) -> PlannerConfig:
    """``c`` for one request (no ROS). planner_command may name an adapter (the APP
    controller's fallback planner), a key of ``c.planner_commands``, or repeat
    ``c.planner_command``; never a new command line. Paths: "" = the node's own;
    else under ``c.data_path`` or one of the node's own files."""
    name = planner_command.strip()
    planner, command = c.planner, c.planner_command
    named = dict(c.planner_commands)
    if name in PLANNER_NAMES:
        planner, command = name, ""
    elif name in named:
        planner, command = name, named[name]
    elif name and name != c.planner_command.strip():
        known = ", ".join(list(PLANNER_NAMES) + sorted(named))
        raise RequestError(f"{clip(name, 80)!r} is not a planner of this node: a request may name one of "
                           f"{known}; command lines come only from the node's ~planner_command and "
                           f"~planner_commands parameters", "planning request planner_command")
    own = (c.domain_path, c.problem_path)

    def path(value: str, default: str, field: str) -> str:
        return str(confine(value, c.data_path, f"planning request {field}", also=own)) if value else default

    return replace(c, domain_path=path(domain_path, c.domain_path, "domain_path"),
                   problem_path=path(problem_path, c.problem_path, "problem_path"),
                   data_path=path(data_path, c.data_path, "data_path"), planner=planner,
                   planner_command=command, use_problem_topic=use_problem_topic)


def check_planners(config: PlannerConfig) -> None:
    """Refuse at start what no request could fix: an unknown ~planner (an unknown name
    used to run every plan on the caller's fallback), a bad command line."""
    if not config.planner_command.strip() and config.planner.strip().lower() not in PLANNER_NAMES:
        raise PlannerError(f"unknown planner {clip(config.planner, 60)!r}; the known planners are "
                           f"{', '.join(PLANNER_NAMES)}")
    for name, command in config.planner_commands + ((("~planner_command", config.planner_command),)
                                                    if config.planner_command.strip() else ()):
        if name in PLANNER_NAMES:
            raise PlannerError(f"~planner_commands: {name!r} is the name of a planner adapter")
        try:
            command_planner(command)
        except PlannerError as err:
            raise PlannerError(f"{name}: {err}") from None
