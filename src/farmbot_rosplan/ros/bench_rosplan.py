"""Benchmarks of the ROSPlan-compatible planning system (issue [2 of 5]).

Measured through real nodes and a real master (started here on a free port,
stopped by PID):

1. a KB holding ``--facts`` facts: ``query_state`` latency (p50, p95) for 1 and
   100 items through a persistent rospy ServiceProxy; ``update_array`` of 1,000 items;
2. problem generation (``problem_generation_server``) for the 50-position
   cost garden (common/gardens/large.json: every ``move-distance`` value);
3. dispatch overhead per action with the instant simulated action interface
   (the interval between consecutive ``action_dispatch`` messages: precondition
   query, dispatch, effects applied through the KB, feedback);
4. planner-interface overhead over the bare planner: ``planning_server_params``
   wall time minus ``Planner.solve`` wall time on the same problem.

Run: ``bench_rosplan [--facts 10000] [--out results.json]`` in tools/env.sh's environment.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Dict, List, Sequence

from farmbot_rosplan import paths
from farmbot_rosplan.names import (ACTION_DISPATCH, COMPLETE_PLAN, KNOWLEDGE_BASE_NODE, PLAN_DISPATCHER,
                                   PLANNER_INTERFACE, PLANNER_STATUS, PROBLEM_INTERFACE)
from farmbot_rosplan.procs import free_port, stop_process_group
from farmbot_rosplan.stats import percentile_nearest_rank

SCRIPTS = paths.PACKAGE_ROOT / "scripts"


def summary_ms(values: Sequence[float]) -> Dict[str, float]:
    ms = [v * 1000.0 for v in values]
    return {"n": len(ms), "p50_ms": round(percentile_nearest_rank(ms, 0.50), 3),
            "p95_ms": round(percentile_nearest_rank(ms, 0.95), 3),
            "mean_ms": round(statistics.fmean(ms), 3) if ms else float("nan")}


class Processes:
    """Child processes in their own process groups, stopped by PID."""

    def __init__(self, env: Dict[str, str], log_dir: Path):
        self.env, self.log_dir = env, log_dir
        self.procs: List[subprocess.Popen] = []

    def start(self, name: str, argv: Sequence[str]) -> subprocess.Popen:
        log = open(self.log_dir / f"{name}.log", "w")
        proc = subprocess.Popen(list(argv), env=self.env, stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True)
        self.procs.append(proc)
        return proc

    def node(self, script: str, name: str, **params) -> subprocess.Popen:
        argv = [sys.executable, str(SCRIPTS / script), f"__name:={name}"]
        argv += [f"_{k}:={v}" for k, v in params.items()]
        return self.start(name, argv)

    def stop(self, proc: subprocess.Popen) -> None:
        stop_process_group(proc, signal.SIGINT, timeout=15)

    def stop_all(self) -> None:
        for proc in reversed(self.procs):
            self.stop(proc)
        self.procs = []


def _wait_services(names, timeout=120.0):
    import rospy
    for name in names:
        rospy.wait_for_service(name, timeout=timeout)


def _fact_msgs(items):
    from farmbot_rosplan.ros import convert
    return [convert.item_to_msg(i) for i in items]


def bench_kb(procs: Processes, facts: int, samples: int, workdir: Path) -> Dict[str, object]:
    """KB with ``facts`` facts over the cost domain (4 facts per position/plant pair)."""
    import rospy
    from farmbot_rosplan import srv as fs
    from farmbot_rosplan.kb import UpdateKind, fact, instance

    n = max(1, facts // 4)
    kb = procs.node("rosplan_knowledge_base", "rosplan_knowledge_base", domain_path=paths.domain_path("cost"))
    _wait_services([f"{KNOWLEDGE_BASE_NODE}/update_array", f"{KNOWLEDGE_BASE_NODE}/query_state"])
    update = rospy.ServiceProxy(f"{KNOWLEDGE_BASE_NODE}/update_array", fs.KnowledgeUpdateServiceArray,
                                persistent=True)
    query = rospy.ServiceProxy(f"{KNOWLEDGE_BASE_NODE}/query_state", fs.KnowledgeQueryService, persistent=True)

    def push(kinds, items):
        res = update(list(kinds), _fact_msgs(items))
        if not res.success:
            raise RuntimeError(res.message)

    objects = [instance(f"p{i}", "position") for i in range(n)] + [instance(f"plant{i}", "plant") for i in range(n)]
    for start in range(0, len(objects), 1000):
        chunk = objects[start:start + 1000]
        push([UpdateKind.ADD_KNOWLEDGE] * len(chunk), chunk)
    all_facts = []
    for i in range(n):
        all_facts += [fact("plant-at", f"p{i}", f"plant{i}"), fact("need-water", f"p{i}", f"plant{i}"),
                      fact("no-weed-at", f"p{i}"), fact("checked-weed-exist", f"p{i}")]
    fill_times = []
    for start in range(0, len(all_facts), 1000):
        chunk = all_facts[start:start + 1000]
        t = time.perf_counter()
        push([UpdateKind.ADD_KNOWLEDGE] * len(chunk), chunk)
        fill_times.append(time.perf_counter() - t)

    one = _fact_msgs([fact("plant-at", f"p{n // 2}", f"plant{n // 2}")])
    hundred = _fact_msgs([all_facts[(i * 97) % len(all_facts)] for i in range(100)])
    results = {}
    for label, items in (("query_state_1_item", one), ("query_state_100_items", hundred)):
        for _ in range(10):
            query(items)   # warm up the connection
        times = []
        for _ in range(samples):
            t = time.perf_counter()
            res = query(items)
            times.append(time.perf_counter() - t)
            assert res.all_true
        results[label] = summary_ms(times)

    # update_array of 1,000 new facts (watered), then removed again: both timed
    extra = [fact("watered", f"p{i}", f"plant{i}") for i in range(min(1000, n))]
    add_t, remove_t = [], []
    for _ in range(5):
        t = time.perf_counter()
        push([UpdateKind.ADD_KNOWLEDGE] * len(extra), extra)
        add_t.append(time.perf_counter() - t)
        t = time.perf_counter()
        push([UpdateKind.REMOVE_KNOWLEDGE] * len(extra), extra)
        remove_t.append(time.perf_counter() - t)
    results["update_array_1000_add"] = summary_ms(add_t)
    results["update_array_1000_remove"] = summary_ms(remove_t)
    results["update_array_1000_while_filling"] = summary_ms(fill_times)
    counts = rospy.ServiceProxy(f"{KNOWLEDGE_BASE_NODE}/state/propositions", fs.GetAttributeService)("")
    results["kb_facts"] = len(counts.attributes)
    update.close()
    query.close()
    procs.stop(kb)
    return results


def bench_problem_generation(procs: Processes, samples: int, workdir: Path) -> Dict[str, object]:
    import rospy
    from std_srvs.srv import Empty
    from farmbot_rosplan.garden.generator import initial_world_problem
    from farmbot_rosplan.garden.loader import load_garden
    from farmbot_rosplan.pddl.reader import load_domain
    from farmbot_rosplan.pddl.writer import format_problem

    domain = load_domain(paths.domain_path("cost"))
    problem = initial_world_problem(load_garden("large"), domain)
    source = workdir / "large-initial.pddl"
    source.write_text(format_problem(problem, domain))
    out = workdir / "generated.pddl"
    kb = procs.node("rosplan_knowledge_base", "rosplan_knowledge_base", domain_path=paths.domain_path("cost"),
                    problem_path=source)
    pi = procs.node("rosplan_problem_interface", "rosplan_problem_interface", domain_path=paths.domain_path("cost"),
                    problem_path=out)
    _wait_services([f"{KNOWLEDGE_BASE_NODE}/state/functions", f"{PROBLEM_INTERFACE}/problem_generation_server"])
    generate = rospy.ServiceProxy(f"{PROBLEM_INTERFACE}/problem_generation_server", Empty)
    times = []
    for _ in range(samples):
        t = time.perf_counter()
        generate()
        times.append(time.perf_counter() - t)
    text = out.read_text()
    result = summary_ms(times)
    result.update({"move_distance_values": text.count("(move-distance"), "objects": len(problem.objects),
                   "init_facts": len(problem.init), "bytes": len(text)})
    procs.stop(pi)
    procs.stop(kb)
    return result


def bench_dispatch(procs: Processes, actions: int, workdir: Path) -> Dict[str, object]:
    """A plan of ``actions`` moves across the large garden, with the instant sim interface."""
    import rospy
    from farmbot_rosplan import msg as fm
    from farmbot_rosplan import srv as fs
    from farmbot_rosplan.dispatch.actions import DispatchAction
    from farmbot_rosplan.garden.generator import initial_world_problem
    from farmbot_rosplan.garden.loader import load_garden
    from farmbot_rosplan.pddl.reader import load_domain
    from farmbot_rosplan.pddl.writer import format_problem
    from farmbot_rosplan.ros import convert

    garden = load_garden("large")
    domain = load_domain(paths.domain_path("cost"))
    problem = initial_world_problem(garden, domain)
    source = workdir / "large-dispatch.pddl"
    source.write_text(format_problem(problem, domain))
    start = next(a.args[0] for a in problem.init if a.predicate == "farmbot-at")
    positions = [p.name for p in garden.positions]
    steps, here = [], start
    for i in range(actions):
        there = positions[i % len(positions)]
        if there == here:
            there = positions[(i + 1) % len(positions)]
        steps.append((here, there))
        here = there
    plan = [DispatchAction(i, 0, "move", (("x", a), ("y", b))) for i, (a, b) in enumerate(steps)]

    kb = procs.node("rosplan_knowledge_base", "rosplan_knowledge_base", domain_path=paths.domain_path("cost"),
                    problem_path=source)
    disp = procs.node("rosplan_plan_dispatcher", "rosplan_plan_dispatcher", action_timeout=60.0)
    sim = procs.node("sim_action_interface", "sim_action_interface")
    _wait_services([f"{KNOWLEDGE_BASE_NODE}/apply_effects", f"{PLAN_DISPATCHER}/dispatch_plan"])

    received: List[float] = []
    rospy.Subscriber(ACTION_DISPATCH, fm.ActionDispatch,
                     lambda m: received.append(time.perf_counter()), queue_size=1000, tcp_nodelay=True)
    pub = rospy.Publisher(COMPLETE_PLAN, fm.CompletePlan, queue_size=1, latch=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if pub.get_num_connections() > 0 and _subscribed(ACTION_DISPATCH, "sim_action"):
            break
        time.sleep(0.2)
    pub.publish(fm.CompletePlan([convert.dispatch_to_msg(a) for a in plan]))
    time.sleep(1.0)   # the dispatcher stores the plan from its subscriber thread
    dispatch = rospy.ServiceProxy(f"{PLAN_DISPATCHER}/dispatch_plan", fs.DispatchService)
    t = time.perf_counter()
    res = dispatch()
    total = time.perf_counter() - t
    cost = [m for m in rospy.ServiceProxy(f"{KNOWLEDGE_BASE_NODE}/state/functions", fs.GetAttributeService)(
        "total-cost").attributes]
    intervals = [b - a for a, b in zip(received, received[1:])]
    result = summary_ms(intervals)
    result.update({"actions": len(plan), "success": res.success, "message": res.message,
                   "total_s": round(total, 3), "per_action_mean_ms": round(total / len(plan) * 1000, 3),
                   "total_cost_after": cost[0].function_value if cost else None})
    for proc in (sim, disp, kb):
        procs.stop(proc)
    return result


def _subscribed(topic: str, node_part: str) -> bool:
    import rosgraph
    import rospy
    _, subs, _ = rosgraph.Master("/bench_rosplan").getSystemState()
    topic = rospy.resolve_name(topic)   # names.py's are relative; the master's are absolute
    return any(t == topic and any(node_part in n for n in nodes) for t, nodes in subs)


def bench_planner_interface(procs: Processes, samples: int, planner: str, workdir: Path) -> Dict[str, object]:
    import rospy
    from farmbot_rosplan import srv as fs
    from farmbot_rosplan.planners import make_planner

    domain = paths.domain_path("classical")
    problem = paths.PDDL_DIR / "problems" / "scenario2.pddl"
    node = procs.node("rosplan_planner_interface", "rosplan_planner_interface", planner=planner,
                      planner_time_limit=60.0, domain_path=domain, problem_path=problem,
                      data_path=str(workdir) + "/", use_problem_topic=False)
    _wait_services([f"{PLANNER_INTERFACE}/planning_server_params"])
    from farmbot_rosplan import msg as fm
    call = rospy.ServiceProxy(f"{PLANNER_INTERFACE}/planning_server_params", fs.PlanningService)
    statuses = []
    rospy.Subscriber(PLANNER_STATUS, fm.PlannerStatus, statuses.append)
    bare_planner = make_planner(planner)
    bare, bare_process, through, node_process = [], [], [], []
    bare_planner.solve(domain, problem, 60.0)   # warm the file cache for both
    for _ in range(samples):
        t = time.perf_counter()
        result = bare_planner.solve(domain, problem, 60.0)
        bare.append(time.perf_counter() - t)
        bare_process.append(result.wall_time)
        assert result.plan is not None, result.message
        seen = len(statuses)
        t = time.perf_counter()
        res = call(str(domain), str(problem), str(workdir) + "/", "", False)
        through.append(time.perf_counter() - t)
        assert res.plan_found, res.message
        deadline = time.monotonic() + 10
        while len(statuses) == seen and time.monotonic() < deadline:
            time.sleep(0.01)
        node_process.append(statuses[-1].wall_time)
    procs.stop(node)
    per_call = [a - b for a, b in zip(through, node_process)]
    bare_overhead = [a - b for a, b in zip(bare, bare_process)]
    out = {"bare_solve": summary_ms(bare), "planning_server_params": summary_ms(through),
           # the same run's planner-process wall time (PlannerStatus.wall_time) taken off the service time:
           # ROS call, problem/plan files, VAL validation, adapter
           "overhead_over_process_per_call": summary_ms(per_call),
           # the adapter alone (solve() minus its process wall time), for comparison
           "adapter_overhead_over_process": summary_ms(bare_overhead),
           "service_minus_bare_solve_p50_ms": round((statistics.median(through) - statistics.median(bare)) * 1000, 1),
           "planner": planner, "problem": problem.name}
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--facts", type=int, default=10000)
    parser.add_argument("--samples", type=int, default=200, help="query_state samples per case")
    parser.add_argument("--actions", type=int, default=200, help="actions in the dispatch benchmark")
    parser.add_argument("--planner", default="lama-first")
    parser.add_argument("--planner-samples", type=int, default=5)
    parser.add_argument("--out", type=Path, help="write the results as JSON here")
    parser.add_argument("--only", choices=("kb", "problem", "dispatch", "planner"), action="append")
    parser.add_argument("--keep", action="store_true", help="keep the work directory (node logs, problems)")
    args = parser.parse_args(argv)

    port = free_port()
    workdir = Path(tempfile.mkdtemp(prefix="bench_rosplan-"))
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
               ROS_HOME=str(workdir / "ros_home"))
    os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME")})
    procs = Processes(env, workdir)
    procs.start("roscore", ["roscore", "-p", str(port)])
    results: Dict[str, object] = {"port": port, "workdir": str(workdir)}
    try:
        import rosgraph
        deadline = time.monotonic() + 60
        while not rosgraph.is_master_online():
            if time.monotonic() > deadline:
                raise RuntimeError("roscore did not come up")
            time.sleep(0.3)
        import rospy
        rospy.init_node("bench_rosplan", anonymous=True, disable_signals=True)
        only = set(args.only or ("kb", "problem", "dispatch", "planner"))
        if "kb" in only:
            results["kb"] = bench_kb(procs, args.facts, args.samples, workdir)
            print(json.dumps({"kb": results["kb"]}, indent=1), flush=True)
        if "problem" in only:
            results["problem_generation_large_cost_garden"] = bench_problem_generation(procs, 5, workdir)
            print(json.dumps({"problem": results["problem_generation_large_cost_garden"]}, indent=1), flush=True)
        if "dispatch" in only:
            results["dispatch"] = bench_dispatch(procs, args.actions, workdir)
            print(json.dumps({"dispatch": results["dispatch"]}, indent=1), flush=True)
        if "planner" in only:
            results["planner_interface"] = bench_planner_interface(procs, args.planner_samples, args.planner, workdir)
            print(json.dumps({"planner": results["planner_interface"]}, indent=1), flush=True)
    finally:
        procs.stop_all()
        if not args.keep:
            shutil.rmtree(workdir, ignore_errors=True)
    text = json.dumps(results, indent=2)
    if args.out:
        args.out.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
