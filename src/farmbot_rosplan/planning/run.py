"""One planning run, as the planner interface serves it: the planner, then the route
optimiser (routes.RoutePlanner), then plan.pddl (no ROS; ros/rosplan_planner_interface.py
wires it to services). ``InProcessPlanning`` is the core ``PlanningInterface`` over it.

``PlanningOutcome`` (planning.interface) is what one run gives; the PlannerStatus
message and the ``~plan`` service's reply carry the same fields (ros/convert.py).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path
from typing import Optional, Tuple

from farmbot_rosplan.dispatch.actions import parse_plan, plan_text
from farmbot_rosplan.errors import FarmbotRosplanError, PlannerError, RequestError, clip
from farmbot_rosplan.fileio import FileWriteError, atomic_write_text
from farmbot_rosplan.names import PROBLEM_INSTANCE
from farmbot_rosplan.params import PLANNER_TIME_LIMIT
from farmbot_rosplan.paths import confine
from farmbot_rosplan.pddl.plan import route_of
from farmbot_rosplan.pddl.reader import load_domain
from farmbot_rosplan.planners import PLANNER_NAMES, ROUTE_SUFFIX, command_planner, make_planner
from farmbot_rosplan.planners.results import PlanStatus
from farmbot_rosplan.planning.interface import PlanningOutcome, PlanningRequest, RouteSummary
from farmbot_rosplan.routes.planning import RoutePlanner
from farmbot_rosplan.routes.optimizer import GardenDistance
from farmbot_rosplan.routes.tasks import at_task_level


@dataclass(frozen=True)
class PlannerConfig:
    """The planner interface's parameters (``~planner`` ...), and one request's (``request_config``)."""

    planner: str = "lama-first"
    planner_command: str = ""
    planner_time_limit: float = PLANNER_TIME_LIMIT     # one default for every node (params)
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


def run_planner(config: PlannerConfig, problem_text: Optional[str]) -> PlanningOutcome:
    """One planning run: write the problem if given, solve (then optimise the route: routes.RoutePlanner),
    check the plan against the domain, write plan.pddl."""
    try:
        planner = command_planner(config.planner_command) if config.planner_command.strip() \
            else make_planner(config.planner)
    except FarmbotRosplanError as err:
        return PlanningOutcome(False, "not-installed", str(err))
    if not config.domain_path:
        return PlanningOutcome(False, "error", "no domain_path is set", planner=planner.name)
    if not config.problem_path:
        return PlanningOutcome(False, "error", "no problem_path is set", planner=planner.name)
    planner = at_task_level(planner, config.domain_path)   # issues 20, 21: the moves are written after it
    if problem_text is not None:
        try:
            Path(config.problem_path).parent.mkdir(parents=True, exist_ok=True)
            atomic_write_text(config.problem_path, problem_text)   # a planner never reads half a problem
        except (FileWriteError, OSError) as err:    # disk full, read-only: said as what it is, not "no plan"
            return _io_error(err, config.problem_path, planner.name, limit=None)
    limit = config.planner_time_limit
    route = None
    if config.route_optimizer:
        routed = RoutePlanner(planner, fallback_distance=_garden_distance(config.route_garden))
        result, report = routed.solve_with_report(config.domain_path, config.problem_path, limit,
                                                  validate=config.validate)
        route = RouteSummary.of(report) if report is not None else None
    else:
        report = None
        result = planner.solve(config.domain_path, config.problem_path, limit, validate=config.validate)
    best = result.best
    if best is None:
        message = result.message or f"{planner.name}: {result.status.value}"
        if result.exit_code is not None and "exit" not in message:
            message += f" (exit status {result.exit_code})"
        return PlanningOutcome(False, result.status.value, message, planner.name, limit, exit_code=result.exit_code,
                               wall_time=result.wall_time)
    try:
        actions = parse_plan(best.plan, load_domain(config.domain_path))   # read again only when changed
    except (FarmbotRosplanError, OSError) as err:   # PlanDomainError: the plan does not fit the domain
        return PlanningOutcome(False, "error", f"the plan of {planner.name} does not fit the domain: {err}",
                               planner.name, limit, exit_code=result.exit_code, wall_time=result.wall_time)
    if config.data_path:
        try:
            Path(config.data_path).mkdir(parents=True, exist_ok=True)
            atomic_write_text(Path(config.data_path) / "plan.pddl", plan_text(best.plan.actions))
        except (FileWriteError, OSError) as err:
            return _io_error(err, Path(config.data_path) / "plan.pddl", planner.name, limit, result)
    # a changed route is the plan the optimiser appended: the planner's own is the best before it
    planned = replace(result, plans=result.plans[:-1]).best if (report is not None and report.changed) else None
    before = route_of(planned.plan) if planned is not None else ()
    return PlanningOutcome(True, "solved", result.message or "", planner.name, limit, best.plan, actions,
                           result.exit_code, result.wall_time, best.cost, result.best_plan_time, len(result.plans),
                           route, before)


def _io_error(err: Exception, path, planner: str, limit, result=None) -> PlanningOutcome:
    """A file the planning needs could not be written: status io-error, said as the disk's fault."""
    message = str(err) if isinstance(err, FileWriteError) else str(FileWriteError(path, err))
    return PlanningOutcome(False, PlanStatus.IO_ERROR.value, message, planner, limit,
                           exit_code=result.exit_code if result else None,
                           wall_time=result.wall_time if result else 0.0)


class InProcessPlanning:
    """``PlanningInterface`` in this process (no ROS): ``config`` holds the defaults a request may
    leave out (the planner, its limit, the route optimiser, the domain and problem files), as the
    planner interface node's parameters do. Request paths are used as given (the node confines them)."""

    def __init__(self, config: PlannerConfig):
        self.config = config

    def plan(self, request: PlanningRequest) -> PlanningOutcome:
        try:
            config = with_request(self.config, request)
        except FarmbotRosplanError as err:
            return PlanningOutcome(False, "error", str(err))
        return run_planner(config, None)


def _garden_distance(garden: str):
    """The garden's distances, for a problem without (move-distance a b) values; loaded at the first
    distance asked (None: no garden given, such a plan is not optimised)."""
    if not garden:
        return None
    return GardenDistance(lambda: _garden(garden))   # whole blocks at once (Garden.distance_matrix)


@lru_cache(maxsize=4)
def _garden(name_or_file: str):
    from farmbot_rosplan.garden import load_garden
    return load_garden(name_or_file)


def _planner_of(c: PlannerConfig, name: str) -> Tuple[str, str, Optional[bool]]:
    """(planner, command, route) for a requested planner name: an adapter, a key of
    ``c.planner_commands`` or ``c.planner_command`` repeated, each optionally NAME+route;
    "" = the node's own. RequestError for anything else (never a new command line)."""
    name = name.strip()
    named = dict(c.planner_commands)
    route: Optional[bool] = None
    base = name
    if name and name not in named and name.lower().endswith(ROUTE_SUFFIX):
        base, route = name[: -len(ROUTE_SUFFIX)].strip(), True
    if not base:
        if route:
            return c.planner, c.planner_command, route
        return c.planner, c.planner_command, None
    if base.lower() in PLANNER_NAMES:
        return base.lower(), "", route
    if base in named:
        return base, named[base], route
    if base == c.planner_command.strip():
        return c.planner, c.planner_command, route
    known = ", ".join(list(PLANNER_NAMES) + sorted(named))
    raise RequestError(f"{clip(name, 80)!r} is not a planner of this node: a request may name one of "
                       f"{known} (each optionally with {ROUTE_SUFFIX}); command lines come only from the node's "
                       f"~planner_command and ~planner_commands parameters", "planning request planner_command")


def with_request(c: PlannerConfig, request: PlanningRequest) -> PlannerConfig:
    """``c`` for one ``PlanningRequest``: its planner, time limit and route flag where given, its
    paths as given ("" = ``c``'s); the problem file is planned (not a topic)."""
    planner, command, routed = _planner_of(c, request.planner)
    route = request.route if request.route is not None else routed
    return replace(c, planner=planner, planner_command=command,
                   planner_time_limit=request.time_limit if request.time_limit is not None else c.planner_time_limit,
                   route_optimizer=route if route is not None else c.route_optimizer,
                   domain_path=request.domain_path or c.domain_path, problem_path=request.problem_path or c.problem_path,
                   use_problem_topic=False)


def request_config(c: PlannerConfig, domain_path: str, problem_path: str, data_path: str,
                   planner_command: str, use_problem_topic: bool, time_limit: Optional[float] = None,
                   route: Optional[bool] = None) -> PlannerConfig:
    """``c`` for one service request (no ROS). planner_command may name an adapter (the APP
    controller's fallback planner), a key of ``c.planner_commands``, or repeat
    ``c.planner_command``, each optionally NAME+route; never a new command line.
    ``time_limit``/``route``: None = the node's own. Paths: "" = the node's own; else
    under ``c.data_path`` or one of the node's own files."""
    planner, command, routed = _planner_of(c, planner_command)
    own = (c.domain_path, c.problem_path)

    def path(value: str, default: str, field: str) -> str:
        return str(confine(value, c.data_path, f"planning request {field}", also=own)) if value else default

    route = route if route is not None else routed
    return replace(c, domain_path=path(domain_path, c.domain_path, "domain_path"),
                   problem_path=path(problem_path, c.problem_path, "problem_path"),
                   data_path=path(data_path, c.data_path, "data_path"), planner=planner,
                   planner_command=command, use_problem_topic=use_problem_topic,
                   planner_time_limit=time_limit if time_limit is not None else c.planner_time_limit,
                   route_optimizer=route if route is not None else c.route_optimizer)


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
