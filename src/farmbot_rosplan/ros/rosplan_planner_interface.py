"""rosplan_planner_interface: runs a planner on the generated problem.

The run itself (planner, route optimiser, plan.pddl, request checks, which
problem is the newest) is farmbot_rosplan.planning; this node wires it to ROS.

Parameters (read once):
  ~planner             adapter name (farmbot_rosplan.planners.PLANNER_NAMES; default lama-first)
  ~planner_command     ROSPlan's command with DOMAIN and PROBLEM; when set it wins over ~planner
  ~planner_commands    more command lines by name ({name: command}); a request may name them
  ~planner_time_limit  seconds (default params.PLANNER_TIME_LIMIT, 5, as every node's)
  ~domain_path, ~problem_path, ~data_path (plan.pddl is written there)
  ~use_problem_topic   take the problem from ~problem_topic (default true, as ROSPlan)
  ~problem_topic       default rosplan_problem_interface/problem_instance (in the node's namespace)
  ~validate            check plans with VAL (default true)
  ~route_optimizer     optimise the plan's route after the planner (farmbot_rosplan.routes; default
                       true): the shorter plan is kept only when it replays, VAL accepts it and it
                       moves less; ~planner_status reports the move cost before and after
  ~route_garden        the garden (small, large or a JSON file) whose distances the optimiser uses
                       when a problem has no (move-distance a b) values (the classical domain);
                       default "": such a plan is kept as the planner made it ("not optimised")

Services: ~plan (PlanningOutcomeService): the one planning contract (planning.PlanningInterface;
          ros.planning_client is its client): the request names the planner (NAME+route for
          the route optimiser), the time limit it runs under and the route flag ("" / 0 /
          ROUTE_DEFAULT: this node's parameter); the reply is the whole outcome (the status
          fields, the limit used, the plan's actions, the route before). It plans the problem
          file, never the topic. The topics below are published after it as after the others.
          ROSPlan's: ~planning_server (std_srvs/Empty; fails with the reason when no plan),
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
import threading
import time
from typing import Optional

import actionlib
import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from farmbot_rosplan import msg as fm
from farmbot_rosplan import srv as fs
from farmbot_rosplan.errors import FarmbotRosplanError
from farmbot_rosplan.planning import (NoProblem, PlannerConfig, PlanningOutcome, check_planners, problem_from_topic,
                                      request_config, run_planner)
from farmbot_rosplan.planning.node_params import PLANNER_INTERFACE
from farmbot_rosplan.ros import convert
from farmbot_rosplan.ros.common import guarded, route_logging_to_rosout
from farmbot_rosplan.ros.params import read_private_config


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
        rospy.Service("~plan", fs.PlanningOutcomeService, self.plan_outcome)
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
                rospy.loginfo("plan found by %s in %.2f s (%d actions, limit %g s)", outcome.planner,
                              time.monotonic() - start, len(outcome.actions), config.planner_time_limit)
                if outcome.route is not None:
                    rospy.loginfo("%s", outcome.route.summary())
            else:
                rospy.logwarn("no plan: %s: %s", outcome.status, outcome.message)
            self._publish_status(outcome)
            return outcome

    def _publish_status(self, o: PlanningOutcome) -> None:
        self.status_pub.publish(convert.status_to_msg(o))

    def _request_config(self, req) -> PlannerConfig:
        """The config for one request; RequestError when it names a command line
        or a path outside data_path (any ROS client can call this service)."""
        return request_config(self.config, req.domain_path, req.problem_path, req.data_path,
                              req.planner_command, bool(req.use_problem_topic))

    @guarded(lambda reason: convert.outcome_to_response(PlanningOutcome(False, "error", reason)))
    def plan_outcome(self, req):
        """~plan: the request's planner, limit and route flag win over this node's parameters."""
        request = convert.request_from_msg(req)
        config = request_config(self.config, request.domain_path, request.problem_path, "", request.planner,
                                False, request.time_limit, request.route)
        return convert.outcome_to_response(self.plan(config))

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
        config = read_private_config(PlannerConfig, PLANNER_INTERFACE)
        check_planners(config)
    except (FarmbotRosplanError, TypeError, ValueError) as err:
        rospy.logfatal("cannot start the planner interface: %s", err)
        raise SystemExit(1)
    PlannerInterfaceNode(config).setup()
    rospy.spin()

