"""The one planning contract (planning.PlanningInterface), as test_kb_interface checks the KB's.

The core InProcessPlanning and the ROS client PlanningServiceClient must both offer the
Protocol's method with the same parameters; the request's time limit is the limit the planner
runs under (in the core, in the planner interface node's ~plan handler, through the client);
NAME+route puts the route optimiser (one decorator, routes.RoutePlanner) after any planner;
the controller's side of an outcome (cost arithmetic, the report's last touches) is app.assembly.
"""
import inspect
import math
import sys

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.app.assembly import after_signal, plan_outcome, total_cost, unknown_planners, with_records
from farmbot_rosplan.app.controller import RunReport
from farmbot_rosplan.errors import RequestError
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.garden.generator import watering_garden_problem
from farmbot_rosplan.kb.items import ItemKind, KnowledgeItem
from farmbot_rosplan.paths import PDDL_DIR
from farmbot_rosplan.pddl.plan import Plan, move_cost
from farmbot_rosplan.pddl.reader import load_domain
from farmbot_rosplan.pddl.writer import format_problem
from farmbot_rosplan.planners import FoundPlan, Planner, PlanResult, PlanStatus, split_route_suffix
from farmbot_rosplan.planners.ff import FFPlanner
from farmbot_rosplan.planning import (InProcessPlanning, PlannerConfig, PlanningInterface, PlanningOutcome,
                                      PlanningRequest, PlanningUnreachable, RouteSummary, with_request)
from farmbot_rosplan.routes import RoutePlanner, routed_planner

#: written out, so that a method dropped from the Protocol fails too
METHODS = ("plan",)
CLASSICAL = str(PDDL_DIR / "domain-classical.pddl")
SCENARIO2 = str(PDDL_DIR / "problems" / "scenario2.pddl")
PRINTS_A_PLAN = f"{sys.executable} -c \"print('(move home weederpos)')\" DOMAIN PROBLEM"
SLEEPS = f"{sys.executable} -c \"import time; time.sleep(30)\" DOMAIN PROBLEM"


def protocol_methods():
    return sorted(name for name, value in vars(PlanningInterface).items()
                  if callable(value) and not name.startswith("_"))


def parameters(function):
    params = list(inspect.signature(function).parameters.values())[1:]
    return [(p.name, p.kind, p.default) for p in params]


def check_implements(cls):
    assert protocol_methods() == sorted(METHODS)
    for name in protocol_methods():
        assert callable(getattr(cls, name, None)), f"{cls.__name__} lacks {name}"
        assert parameters(getattr(cls, name)) == parameters(getattr(PlanningInterface, name)), \
            f"{cls.__name__}.{name} has other parameters than PlanningInterface.{name}"


@pytest.fixture
def config(tmp_path):
    """A node's parameters: a limit of 30 s, two named stub planners, no VAL, no optimiser."""
    return PlannerConfig(planner="lama-first", planner_time_limit=30.0, domain_path=CLASSICAL,
                         problem_path=SCENARIO2, data_path=str(tmp_path) + "/", validate=False,
                         route_optimizer=False,
                         planner_commands=(("printer", PRINTS_A_PLAN), ("sleeper", SLEEPS)))


def test_the_core_implements_the_protocol(config):
    check_implements(InProcessPlanning)
    assert isinstance(InProcessPlanning(config), PlanningInterface)


def test_the_ros_client_implements_the_protocol():
    pytest.importorskip("farmbot_rosplan.srv", reason="needs the catkin build (generated messages)")
    from farmbot_rosplan.ros.planning_client import PlanningServiceClient
    check_implements(PlanningServiceClient)
    assert isinstance(PlanningServiceClient(), PlanningInterface)   # no call is made: no master needed


def test_a_request_is_checked_when_built():
    for bad in (0, -1.0, math.nan, math.inf, "5"):
        with pytest.raises(RequestError, match="planning request time_limit"):
            PlanningRequest("ff", bad)
    assert PlanningRequest("  ff ").planner == "ff"


def test_the_outcome_has_the_plan_its_actions_and_the_limit_it_ran_under(config, tmp_path):
    outcome = InProcessPlanning(config).plan(PlanningRequest("printer"))
    assert outcome.plan_found and outcome.status == "solved", outcome.message
    assert outcome.time_limit == 30.0                  # none asked: the node's own
    assert [str(a) for a in outcome.plan] == ["(move home weederpos)"]
    assert [(a.action_id, a.name, a.parameters) for a in outcome.actions] == \
        [(0, "move", (("x", "home"), ("y", "weederpos")))]   # keyed by the operator's parameter names
    assert outcome.length == 1 and outcome.plan_text.startswith("0.000: (move home weederpos)")
    assert (tmp_path / "plan.pddl").read_text() == outcome.plan_text
    assert outcome.route is None and outcome.move_saved is None and outcome.failure() == ""


def test_the_requested_limit_wins_over_the_configured_one(config):
    outcome = InProcessPlanning(config).plan(PlanningRequest("sleeper", 1.0))
    assert (outcome.plan_found, outcome.status, outcome.time_limit) == (False, "timeout", 1.0)
    assert outcome.wall_time < 20, "the planner ran under the configured 30 s, not the request's 1 s"
    assert outcome.failure().startswith("timeout: ")


def test_a_request_the_node_cannot_serve_is_an_outcome_with_the_reason(config):
    outcome = InProcessPlanning(config).plan(PlanningRequest("warp"))
    assert (outcome.plan_found, outcome.status) == (False, "error")
    assert "'warp' is not a planner of this node" in outcome.message and "+route" in outcome.message


def test_name_plus_route_is_parsed_in_one_place(config):
    assert split_route_suffix(" Lama-First+route ") == ("lama-first", True)
    routed = with_request(config, PlanningRequest("lama-first+route", 2.0))
    assert (routed.planner, routed.planner_command, routed.route_optimizer, routed.planner_time_limit) == \
        ("lama-first", "", True, 2.0)
    named = with_request(config, PlanningRequest("printer+route"))
    assert (named.planner, named.planner_command, named.route_optimizer) == ("printer", PRINTS_A_PLAN, True)
    assert with_request(config, PlanningRequest("ff+route", route=False)).route_optimizer is False
    assert with_request(config, PlanningRequest("")).planner == "lama-first"
    with pytest.raises(RequestError):
        with_request(config, PlanningRequest("+route+route"))


class _FixedPlanner(Planner):
    """A planner whose result is given (the decorator's tests need no planner installed)."""

    name = "fixed"

    def __init__(self, result):
        self.result = result
        self.calls = []

    def solve(self, domain, problem, time_limit, *, validate=True, distance=None):
        self.calls.append(time_limit)
        return self.result


def _watering_case(tmp_path):
    domain = load_domain(paths.domain_path("cost"))
    garden = load_garden("small")
    problem_file = tmp_path / "w.pddl"
    problem_file.write_text(format_problem(watering_garden_problem(garden, domain), domain))
    names = list(garden.position_names)
    order = names[1::2] + names[0::2]            # a detour: the optimiser shortens it
    steps = [("move", garden.home.name, "wateringnozzlepos"), ("pick_up_tool", "wateringnozzlepos", "wateringnozzle")]
    here = "wateringnozzlepos"
    for p in order:
        steps += [("move", here, p), ("water_plant", p, garden.plant_name(p))]
        here = p
    plan = Plan.from_steps(steps)
    cost = move_cost(plan, garden.distance)
    return problem_file, PlanResult("fixed", PlanStatus.SOLVED, (FoundPlan(plan, 0.5, None, cost, cost),), 0, 0.6, "")


def test_the_route_optimiser_is_one_decorator_over_any_planner(tmp_path):
    problem_file, result = _watering_case(tmp_path)
    inner = _FixedPlanner(result)
    routed = RoutePlanner(inner)
    assert routed.name == "fixed+route" and routed.anytime == inner.anytime
    out, report = routed.solve_with_report(paths.domain_path("cost"), problem_file, 3.0, validate=False)
    assert inner.calls == [3.0]
    assert report.changed and out.best.plan == report.plan and len(out.plans) == 2
    assert out.best.cost < result.best.cost and "route optimised" in out.message
    summary = RouteSummary.of(report)
    assert summary.saved == report.saved > 0 and summary.summary().startswith("route optimised")
    assert routed.solve(paths.domain_path("cost"), problem_file, 3.0, validate=False).best.plan == report.plan
    nothing = PlanResult("fixed", PlanStatus.TIMEOUT, (), None, 3.0, "time limit")
    assert RoutePlanner(_FixedPlanner(nothing)).solve_with_report(
        paths.domain_path("cost"), problem_file, 3.0) == (nothing, None)


def test_routed_planner_builds_from_a_name():
    plain = routed_planner("ff")
    assert isinstance(plain, FFPlanner)
    routed = routed_planner("FF+route")
    assert isinstance(routed, RoutePlanner) and isinstance(routed.planner, FFPlanner)
    assert isinstance(routed_planner("ff", route=True), RoutePlanner)


# ---------------------------------------------------------------- the controller's side (app.assembly)

def test_the_controllers_view_of_an_outcome():
    found = PlanningOutcome(True, "solved", "", "lama", 2.0, Plan.from_steps([("move", "a", "b")]), cost=130.0,
                            best_plan_time=0.4, wall_time=1.9, route=RouteSummary(True, 50.0, 30.0, 0.1))
    out = plan_outcome(found, "lama+route", 2.05, base_cost=100.0)
    assert (out.found, out.planner, out.wall_time, out.length, out.cost, out.best_plan_time, out.move_saved,
            out.time_limit) == (True, "lama+route", 2.05, 1, 30.0, 0.4, 20.0, 2.0)
    failed = plan_outcome(PlanningOutcome(False, "timeout", "no plan in 2 s", "lama", 2.0), "lama", 2.1)
    assert (failed.found, failed.reason, failed.time_limit) == (False, "timeout: no plan in 2 s", 2.0)
    fn = KnowledgeItem(ItemKind.FUNCTION, name="total-cost", function_value=42.0)
    assert total_cost([fn]) == 42.0 and total_cost([]) == 0.0


def test_the_controller_refuses_planner_names_the_planner_interface_does_not_know():
    known = ("lama", "lama-first", "ff", "Mine")
    assert unknown_planners(("lama", "lama-first+route", "FF", None, "", "Mine"), known) is None
    reason = unknown_planners(("warp", "lama", "warp+route"), known)
    assert reason.startswith("unknown planner 'warp', 'warp+route'; the known planners are lama, lama-first, ff")


def test_the_reports_last_touches():
    stopped = RunReport((), False, "stop requested", "s", 1.0, ())
    assert after_signal(stopped, "SIGTERM", False).stop_reason == \
        "stopped by a shutdown (SIGTERM) before the run ended"
    assert after_signal(stopped, None, True).stop_reason.startswith("stopped by a shutdown (SIGINT)")
    assert after_signal(stopped, None, False) is stopped
    report, why = with_records(stopped, ["r1"])
    assert report is stopped and "store has 1 transition records, the run 0" in why
    assert with_records(stopped, []) == (stopped, "")


# ---------------------------------------------------------------- over ROS (no master: a fake service)

def _ros():
    pytest.importorskip("farmbot_rosplan.srv", reason="needs the catkin build (generated messages)")
    from farmbot_rosplan.ros import convert
    from farmbot_rosplan.ros.planning_client import PlanningServiceClient
    return convert, PlanningServiceClient


def test_the_client_gets_the_cores_outcome_through_the_service_types(config):
    convert, PlanningServiceClient = _ros()
    core = InProcessPlanning(config)
    asked = []

    def service(req):          # what the node's ~plan does, without the node
        asked.append(req)
        return convert.outcome_to_response(core.plan(convert.request_from_msg(req)))

    client = PlanningServiceClient()
    client._plan = service
    outcome = client.plan(PlanningRequest("printer", 4.0, route=False))
    assert (asked[0].planner, asked[0].time_limit, asked[0].route) == ("printer", 4.0, asked[0].ROUTE_OFF)
    direct = core.plan(PlanningRequest("printer", 4.0, route=False))
    assert (outcome.plan_found, outcome.status, outcome.planner, outcome.time_limit, outcome.plan,
            outcome.actions, outcome.cost, outcome.route, outcome.exit_code) == \
        (direct.plan_found, direct.status, direct.planner, 4.0, direct.plan, direct.actions, None, None, 0)
    # the message's NaN-for-none fields come back as None
    assert outcome.best_plan_time is not None and outcome.cost is None and outcome.move_saved is None
    timeout = client.plan(PlanningRequest("sleeper", 1.0))
    assert (timeout.plan_found, timeout.status, timeout.time_limit) == (False, "timeout", 1.0)


def test_a_route_summary_and_a_missing_exit_status_cross_the_message():
    convert, _ = _ros()
    outcome = PlanningOutcome(True, "solved", "ok", "lama", 5.0, Plan.from_steps([("move", "a", "b")]),
                              cost=12.0, route=RouteSummary(False, None, None, 0.2), route_before=("a", "b"))
    back = convert.outcome_from_response(convert.outcome_to_response(outcome))
    assert (back.route, back.exit_code, back.cost, back.route_before, back.time_limit) == \
        (RouteSummary(False, None, None, 0.2), None, 12.0, ("a", "b"), 5.0)


def test_the_client_says_when_the_service_cannot_be_reached():
    _, PlanningServiceClient = _ros()
    import rospy

    def lost(req):
        raise rospy.ServiceException("unable to connect to service: connection refused")

    def refused(req):
        raise rospy.ServiceException("service [/rosplan_planner_interface/plan] responded with an error: boom")

    client = PlanningServiceClient()
    client._plan = lost
    with pytest.raises(PlanningUnreachable, match="connection refused"):
        client.plan(PlanningRequest())
    client._plan = refused
    failed = client.plan(PlanningRequest())
    assert (failed.plan_found, failed.status) == (False, "error") and "boom" in failed.message


def test_the_nodes_plan_service_runs_the_planner_under_the_requests_limit(config):
    """The planner interface's ~plan handler: its ~planner_time_limit is 30 s, the request asks 1 s."""
    convert, _ = _ros()
    pytest.importorskip("actionlib", reason="needs ROS (actionlib)")
    from farmbot_rosplan import srv as fs
    from farmbot_rosplan.ros.rosplan_planner_interface import PlannerInterfaceNode

    class Pub:
        def __init__(self):
            self.sent = []

        def publish(self, msg):
            self.sent.append(msg)

    node = PlannerInterfaceNode(config)
    node.output_pub, node.status_pub, node.route_before_pub = Pub(), Pub(), Pub()
    resp = node.plan_outcome(fs.PlanningOutcomeServiceRequest(planner="sleeper", time_limit=1.0))
    assert (resp.time_limit, resp.status.status, resp.status.plan_found) == (1.0, "timeout", False)
    assert resp.status.wall_time < 20
    assert node.status_pub.sent[-1].status == "timeout"     # ~planner_status still published, as a side effect
    default = node.plan_outcome(fs.PlanningOutcomeServiceRequest(planner="printer"))
    assert (default.time_limit, default.status.plan_found, len(default.actions)) == (30.0, True, 1)
    assert node.output_pub.sent[-1].data.startswith("0.000: (move home weederpos)")
    refused = node.plan_outcome(fs.PlanningOutcomeServiceRequest(planner="printer", time_limit=-2.0))
    assert refused.status.status == "error" and "time_limit" in refused.status.message


def test_the_controllers_planning_port_asks_with_its_limit_and_reads_nothing_back(config):
    """ros/app_controller.RosPlanning: problem, one ~plan request carrying the controller's limit, then
    parse_plan (only with a plan); the outcome is the reply's, no topic is waited for."""
    _ros()
    pytest.importorskip("actionlib", reason="needs ROS (actionlib)")
    from farmbot_rosplan.ros.app_controller import RosPlanning

    class Kb:
        def functions(self, name=""):
            return (KnowledgeItem(ItemKind.FUNCTION, name="total-cost", function_value=100.0),)

    class Planner:
        def __init__(self, outcome):
            self.outcome, self.asked = outcome, []

        def plan(self, request):
            self.asked.append(request)
            if isinstance(self.outcome, Exception):
                raise self.outcome
            return self.outcome

    calls = []
    found = PlanningOutcome(True, "solved", "", "lama", 2.0, Plan.from_steps([("move", "a", "b")]), cost=130.0)
    planner = Planner(found)
    port = RosPlanning(Kb(), planner)
    port._problem, port._parse = (lambda: calls.append("problem")), (lambda: calls.append("parse"))
    out = port.plan("lama", 2.0)
    assert [(r.planner, r.time_limit) for r in planner.asked] == [("lama", 2.0)]
    assert calls == ["problem", "parse"]
    assert (out.found, out.length, out.cost, out.time_limit) == (True, 1, 30.0, 2.0)
    calls.clear()
    port._planner = Planner(PlanningOutcome(False, "timeout", "no plan within 2 s", "lama", 2.0))
    assert port.plan("lama", 2.0).reason == "timeout: no plan within 2 s" and calls == ["problem"]
    port._planner = Planner(PlanningUnreachable("/rosplan_planner_interface/plan: connection refused"))
    assert port.plan("lama", 2.0).reason.startswith("service call failed: /rosplan_planner_interface/plan")
