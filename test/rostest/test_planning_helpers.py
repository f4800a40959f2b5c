"""Shared by the planning rostest nodes: the `rosservice` CLI as a user runs it, and KB reads.

Not a test itself; the test_planning_*.py nodes import it (their directory is on sys.path).
"""
import subprocess
import time

import rospy
import yaml

SERVICE_TIMEOUT = 120.0   # generous: the machine is shared and slow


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
    out = {}
    for what in ("propositions", "functions", "goals"):
        proxy = rospy.ServiceProxy(f"/rosplan_knowledge_base/state/{what}", fs.GetAttributeService)
        out[what] = sorted(str(a) for a in proxy("").attributes)
    proxy = rospy.ServiceProxy("/rosplan_knowledge_base/state/instances", fs.GetInstanceService)
    out["instances"] = sorted(proxy("", True, True).instances)
    out["metric"] = str(rospy.ServiceProxy("/rosplan_knowledge_base/state/metric", fs.GetMetricService)().metric)
    return out


def wait_for_services(names, timeout=SERVICE_TIMEOUT):
    deadline = time.monotonic() + timeout
    for name in names:
        rospy.wait_for_service(name, timeout=max(1.0, deadline - time.monotonic()))


ALL_SERVICES = [
    "/rosplan_knowledge_base/update_array", "/rosplan_knowledge_base/state/propositions",
    "/rosplan_problem_interface/problem_generation_server", "/rosplan_planner_interface/planning_server",
    "/rosplan_parsing_interface/parse_plan", "/rosplan_plan_dispatcher/dispatch_plan",
]

WATERED_GOALS = [("watered", ("x", "posa"), ("p", "a")), ("watered", ("x", "posb"), ("p", "b")),
                 ("watered", ("x", "posc"), ("p", "c")), ("watered", ("x", "posd"), ("p", "d"))]


def sim_ready(timeout=SERVICE_TIMEOUT):
    """The sim action interface subscribes to action_dispatch once it has the KB."""
    import rosgraph
    deadline = time.monotonic() + timeout
    master = rosgraph.Master("/planning_test")
    while time.monotonic() < deadline:
        _, subs, _ = master.getSystemState()
        for topic, nodes in subs:
            if topic == "/rosplan_plan_dispatcher/action_dispatch" and any("sim_action" in n for n in nodes):
                return True
        time.sleep(0.5)
    return False
