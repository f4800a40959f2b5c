"""Shared by the planning rostest nodes: their base class (PlanningCase), the `rosservice` CLI as
a user runs it, and KB reads.

Not a test itself; the test_planning_*.py nodes import it (their directory is on sys.path).
"""
import subprocess

import rospy
import yaml

from rostest_base import TIMEOUT as SERVICE_TIMEOUT, RostestCase, kb_attributes

PLANNING_SERVICES = [
    "/rosplan_knowledge_base/update_array", "/rosplan_knowledge_base/state/propositions",
    "/rosplan_problem_interface/problem_generation_server", "/rosplan_planner_interface/planning_server",
    "/rosplan_parsing_interface/parse_plan", "/rosplan_plan_dispatcher/dispatch_plan",
]


def rosservice(service, args=None, timeout=SERVICE_TIMEOUT):
    """`rosservice call SERVICE ARGS` -> (exit code, parsed YAML answer or the error text)."""
    argv = ["rosservice", "call", "--wait", service]
    if args is not None:
        argv.append(args)
    proc = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout)
    if proc.returncode != 0:
        return proc.returncode, proc.stdout
    return 0, yaml.safe_load(proc.stdout) if proc.stdout.strip() else {}


def fact_yaml(name, *pairs, negated=False):
    values = ", ".join(f"{{key: '{k}', value: '{v}'}}" for k, v in pairs)
    neg = "true" if negated else "false"
    return f"{{knowledge_type: 1, attribute_name: '{name}', is_negative: {neg}, values: [{values}]}}"


def update_array_yaml(kinds, items):
    return f"{{update_type: [{', '.join(str(k) for k in kinds)}], knowledge: [{', '.join(items)}]}}"


def propositions(name=""):
    code, out = rosservice("/rosplan_knowledge_base/state/propositions", f"predicate_name: '{name}'")
    assert code == 0, out
    return sorted((a["attribute_name"], tuple(v["value"] for v in a["values"]), a["is_negative"])
                  for a in out["attributes"] or [])


def state():
    """Everything the KB holds, for 'nothing changed' checks (through rospy proxies: faster than the CLI)."""
    from farmbot_rosplan import srv as fs
    out = {what: sorted(str(a) for a in kb_attributes(what)) for what in ("propositions", "functions", "goals")}
    proxy = rospy.ServiceProxy("/rosplan_knowledge_base/state/instances", fs.GetInstanceService)
    out["instances"] = sorted(proxy("", True, True).instances)
    out["metric"] = str(rospy.ServiceProxy("/rosplan_knowledge_base/state/metric", fs.GetMetricService)().metric)
    return out


def functions(name):
    """The KB's function ``name``: its arguments -> its value."""
    return {tuple(kv.value for kv in a.values): a.function_value for a in kb_attributes("functions", name)}


def complete_plan(timeout=60):
    """The parsing interface's latched plan (its ActionDispatch messages)."""
    from farmbot_rosplan.msg import CompletePlan
    return rospy.wait_for_message("/rosplan_parsing_interface/complete_plan", CompletePlan, timeout=timeout).plan


WATERED_GOALS = [("watered", ("x", "posa"), ("p", "a")), ("watered", ("x", "posb"), ("p", "b")),
                 ("watered", ("x", "posc"), ("p", "c")), ("watered", ("x", "posd"), ("p", "d"))]


class PlanningCase(RostestCase):
    """A planning_*.test node: the ROSPlan nodes' services up and the simulated action interface ready."""
    node_name = "planning_test"
    services = PLANNING_SERVICES
    action_interface = "sim_action"

    def generate_plan_parse(self):
        """problem_generation_server, planning_server and parse_plan through the CLI, each answering."""
        for service in ("/rosplan_problem_interface/problem_generation_server",
                        "/rosplan_planner_interface/planning_server", "/rosplan_parsing_interface/parse_plan"):
            code, out = rosservice(service)
            self.assertEqual(code, 0, f"{service}: {out}")

    def parse_and_dispatch(self):
        """parse_plan, then dispatch_plan to the goal (rospy proxies); the plan's moves as (from, to)."""
        from std_srvs.srv import Empty
        from farmbot_rosplan import srv as fs
        rospy.ServiceProxy("/rosplan_parsing_interface/parse_plan", Empty)()
        plan = complete_plan()
        rospy.sleep(1.0)   # the dispatcher stores the latched plan from its subscriber thread
        res = rospy.ServiceProxy("/rosplan_plan_dispatcher/dispatch_plan", fs.DispatchService)()
        self.assertTrue(res.success and res.goal_achieved, res.message)
        return [tuple(kv.value for kv in a.parameters) for a in plan if a.name == "move"]
