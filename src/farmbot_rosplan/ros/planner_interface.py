"""rosplan_planner_interface: runs a planner on the generated problem.

Parameters (read once):
  ~planner             adapter name (farmbot_rosplan.planners.PLANNER_NAMES; default lama-first)
  ~planner_command     ROSPlan's command with DOMAIN and PROBLEM; when set it wins over ~planner
  ~planner_commands    more command lines by name ({name: command}); a request may name them
  ~planner_time_limit  seconds (default 30)
  ~domain_path, ~problem_path, ~data_path (plan.pddl is written there)
  ~use_problem_topic   take the problem from ~problem_topic (default true, as ROSPlan)
  ~problem_topic       default /rosplan_problem_interface/problem_instance
  ~validate            check plans with VAL (default true)
  ~route_optimizer     optimise the plan's route after the planner (farmbot_rosplan.routes; default
                       true): the shorter plan is kept only when it replays, VAL accepts it and it
                       moves less; ~planner_status reports the move cost before and after

Services: ~planning_server (std_srvs/Empty; fails with the reason when no plan),
          ~planning_server_params (PlanningService, with a trailing message). A request's
          planner_command may only name a planner: an adapter (PLANNER_NAMES), a key of
          ~planner_commands, or repeat ~planner_command; command lines come only from
          the node's parameters. Its paths must lie under ~data_path (or be the node's
          own domain/problem files); anything else is refused with the reason.
Actions:  ~start_planning (Plan.action)
Topics:   ~planner_output (std_msgs/String, latched, only when a plan is found: one
          ``t: (action args)  [d]`` line per action), ~planner_status (PlannerStatus,
          latched, after every run: solved / unsolvable / timeout / error / not-installed,
          the exit status and the reason), ~route_before (std_msgs/String, latched, with
          each plan: JSON list of the planner's own route when the optimiser replaced it,
          else null; the live view draws it dashed)
"""
from __future__ import annotations

import json
import math
import os
import threading
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Optional, Tuple

import actionlib
import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from farmbot_rosplan import msg as fm
from farmbot_rosplan import srv as fs
from farmbot_rosplan.dispatch.actions import plan_text
from farmbot_rosplan.pddl.plan import route_of
from farmbot_rosplan.errors import FarmbotRosplanError, PlannerError, RequestError, clip
from farmbot_rosplan.paths import confine
from farmbot_rosplan.planners import PLANNER_NAMES
from farmbot_rosplan.ros.common import guarded, param, route_logging_to_rosout


@dataclass(frozen=True)
class PlannerConfig:
    planner: str = "lama-first"
    planner_command: str = ""
    planner_time_limit: float = 30.0
    domain_path: str = ""
    problem_path: str = ""
    data_path: str = "/tmp/"
    use_problem_topic: bool = True
    problem_topic: str = "/rosplan_problem_interface/problem_instance"
    validate: bool = True
    planner_commands: Tuple[Tuple[str, str], ...] = ()   # (name, command line), from the launch file only
    route_optimizer: bool = True

    @staticmethod
    def from_params() -> "PlannerConfig":
        d = PlannerConfig()
        return PlannerConfig(param("planner", d.planner), param("planner_command", d.planner_command),
                             param("planner_time_limit", d.planner_time_limit), param("domain_path", ""),
                             param("problem_path", ""), param("data_path", d.data_path),
                             param("use_problem_topic", d.use_problem_topic),
                             param("problem_topic", d.problem_topic), param("validate", d.validate),
                             planner_commands=named_commands(param("planner_commands", {})),
                             route_optimizer=bool(param("route_optimizer", d.route_optimizer)))


def named_commands(value) -> Tuple[Tuple[str, str], ...]:
    """~planner_commands ({name: command line}) as sorted pairs; PlannerError when malformed."""
    if value in (None, "", {}):
        return ()
    if not isinstance(value, dict) or not all(isinstance(k, str) and isinstance(v, str) for k, v in value.items()):
        raise PlannerError("~planner_commands must map planner names to command lines (strings)")
    return tuple(sorted(value.items()))


@dataclass(frozen=True)
class PlanningOutcome:
    plan_found: bool
    status: str
    message: str
    plan_text: str = ""
    exit_code: Optional[int] = None
    wall_time: float = 0.0
    cost: Optional[float] = None
    planner: str = ""
    best_plan_time: float = math.nan
    plans_found: int = 0
    route: Optional[object] = None   # routes.RouteReport when the route optimiser ran
    route_before: Tuple[str, ...] = ()   # the planner's route (positions), when the optimiser changed it


def run_planner(config: PlannerConfig, problem_text: Optional[str]) -> PlanningOutcome:
    """One planning run (no ROS): write the problem if given, solve, write plan.pddl."""
    from farmbot_rosplan.planners import command_planner, make_planner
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
    result = planner.solve(config.domain_path, config.problem_path, config.planner_time_limit,
                           validate=config.validate)
    route = None
    planned = result.best.plan if result.best is not None else None
    if config.route_optimizer:
        from farmbot_rosplan.routes import optimise_result
        try:
            result, route = optimise_result(result, config.domain_path, config.problem_path,
                                            validate=config.validate)
        except FarmbotRosplanError as err:  # the planner's plan stands; the status says why it was not optimised
            result = replace(result, message="; ".join(m for m in (result.message, f"route not optimised: {err}") if m))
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
                           cost, planner.name, best.time, len(result.plans), route, before)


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


class NoProblem(FarmbotRosplanError):
    """use_problem_topic is set but neither a message nor a newer problem file is there."""


def problem_from_topic(text: Optional[str], since: float, problem_path: str) -> Optional[str]:
    """The topic's problem to plan, or None to plan the file at ``problem_path`` as it is.

    ``since``: when the last message came (when the node started, if none came).
    problem_generation_server writes the file before it answers, but its latched
    message may reach this node after a quick client has already asked for a plan:
    a file newer than the last message is the newer problem (ROSPlan plans the
    stale message then). An older file (say from an earlier session) is never used.
    """
    path = Path(problem_path) if problem_path else None
    if path is not None and path.is_file() and path.stat().st_mtime > since:
        return None
    if text is None:
        raise NoProblem("no problem received on the problem topic yet: call problem_generation_server first, "
                        "or set use_problem_topic false")
    return text


class PlannerInterfaceNode:
    def __init__(self, config: PlannerConfig):
        self.config = config
        self.lock = threading.Lock()
        self.problem_text: Optional[str] = None
        self.problem_received = time.time()   # no message yet: only a file written after this start counts
        self.output_pub = self.status_pub = None
        self.action_server = None

    def setup(self) -> None:
        self.output_pub = rospy.Publisher("~planner_output", String, queue_size=1, latch=True)
        self.status_pub = rospy.Publisher("~planner_status", fm.PlannerStatus, queue_size=1, latch=True)
        # the planner's own route (JSON list of positions) when the route optimiser replaced it, else null
        self.route_before_pub = rospy.Publisher("~route_before", String, queue_size=1, latch=True)
        rospy.Subscriber(self.config.problem_topic, String, self._on_problem, queue_size=1)
        rospy.Service("~planning_server", Empty, self.plan_default)
        rospy.Service("~planning_server_params", fs.PlanningService, self.plan_params)
        self.action_server = actionlib.SimpleActionServer("~start_planning", fm.PlanAction,
                                                          execute_cb=self.plan_action, auto_start=False)
        self.action_server.start()
        rospy.loginfo("planner interface ready: %s, time limit %g s",
                      self.config.planner_command or self.config.planner, self.config.planner_time_limit)

    def _on_problem(self, msg: String) -> None:
        self.problem_text, self.problem_received = msg.data, time.time()

    def plan(self, config: PlannerConfig) -> PlanningOutcome:
        with self.lock:
            problem_text = None
            if config.use_problem_topic:
                try:
                    problem_text = problem_from_topic(self.problem_text, self.problem_received, config.problem_path)
                except NoProblem as err:
                    outcome = PlanningOutcome(False, "error", f"{err} ({config.problem_topic})")
                    self._publish_status(outcome)
                    return outcome
            start = time.monotonic()
            try:
                outcome = run_planner(config, problem_text)
            except (FarmbotRosplanError, OSError, ValueError) as err:
                outcome = PlanningOutcome(False, "error", str(err))
            if outcome.plan_found:
                self.route_before_pub.publish(String(json.dumps(list(outcome.route_before) or None)))
                self.output_pub.publish(String(outcome.plan_text))
                rospy.loginfo("plan found by %s in %.2f s (%d actions)", outcome.planner,
                              time.monotonic() - start, outcome.plan_text.count("\n"))
                if outcome.route is not None:
                    rospy.loginfo("%s", outcome.route.summary())
            else:
                rospy.logwarn("no plan: %s: %s", outcome.status, outcome.message)
            self._publish_status(outcome)
            return outcome

    def _publish_status(self, o: PlanningOutcome) -> None:
        self.status_pub.publish(fm.PlannerStatus(
            planner=o.planner, status=o.status, plan_found=o.plan_found, has_exit_code=o.exit_code is not None,
            exit_code=o.exit_code if o.exit_code is not None else 0, wall_time=o.wall_time,
            plan_cost=o.cost if o.cost is not None else math.nan, message=o.message,
            best_plan_time=o.best_plan_time, plans_found=o.plans_found,
            route_optimized=o.route is not None, route_changed=bool(o.route is not None and o.route.changed),
            move_cost_before=o.route.cost_before if o.route is not None else math.nan,
            move_cost_after=o.route.cost_after if o.route is not None else math.nan,
            route_time=o.route.seconds if o.route is not None else 0.0))

    def _request_config(self, req) -> PlannerConfig:
        """The config for one request; RequestError when it names a command line
        or a path outside data_path (any ROS client can call this service)."""
        return request_config(self.config, req.domain_path, req.problem_path, req.data_path,
                              req.planner_command, bool(req.use_problem_topic))

    @guarded(None)
    def plan_default(self, req):
        outcome = self.plan(self.config)
        if not outcome.plan_found:
            raise rospy.ServiceException(f"no plan ({outcome.status}): {outcome.message}")
        return EmptyResponse()

    @guarded(lambda reason: fs.PlanningServiceResponse(False, reason))
    def plan_params(self, req):
        outcome = self.plan(self._request_config(req))
        return fs.PlanningServiceResponse(outcome.plan_found, "" if outcome.plan_found else
                                          f"{outcome.status}: {outcome.message}")

    def plan_action(self, goal) -> None:
        try:
            self.action_server.publish_feedback(fm.PlanFeedback("planning", "running", 0))
            outcome = self.plan(self._request_config(goal))
        except Exception as err:  # the action server must always answer
            outcome = PlanningOutcome(False, "error", str(err))
        result = fm.PlanResult(result_status=outcome.status, plan_found=outcome.plan_found, message=outcome.message)
        if outcome.plan_found:
            self.action_server.set_succeeded(result)
        else:
            self.action_server.set_aborted(result, outcome.message)


def main(argv=None) -> None:
    rospy.init_node("rosplan_planner_interface", argv=argv)
    route_logging_to_rosout()
    try:
        config = PlannerConfig.from_params()
        check_planners(config)
    except (FarmbotRosplanError, TypeError, ValueError) as err:
        rospy.logfatal("cannot start the planner interface: %s", err)
        raise SystemExit(1)
    PlannerInterfaceNode(config).setup()
    rospy.spin()


def check_planners(config: PlannerConfig) -> None:
    """Refuse at start what no request could fix: an unknown ~planner (an unknown name
    used to run every plan on the caller's fallback), a bad command line."""
    from farmbot_rosplan.planners import command_planner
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
