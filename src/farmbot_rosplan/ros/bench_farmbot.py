"""bench_farmbot: the FarmBot-side benchmarks (bench/farmbot.py) and, with --ros, the
dispatch-to-feedback latency of ``move`` through the ROS nodes.

rospy is imported only for --ros, so the in-process benchmarks run without a workspace.

Starts its own master (a free loopback port, a temp ROS_HOME) with mqtt_broker,
farmbot_sim, the knowledge base (scenario 1) and farmbot_action_interface;
publishes ActionDispatch ``move`` messages and times each until its
ACTION_SUCCEEDED_TO_GOAL_STATE ActionFeedback. Device time comes from the
simulator's motion model (the same one the device runs), divided by the time scale.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import tempfile
import threading
import time
from typing import Dict, List, Optional, Sequence

from farmbot_rosplan import paths
from farmbot_rosplan.bench import farmbot as bench
from farmbot_rosplan.names import ACTION_DISPATCH, ACTION_FEEDBACK
from farmbot_rosplan.procs import free_port, stop_process_group

LAUNCH = """<launch>
  <include file="$(find farmbot_rosplan)/launch/includes/mqtt_broker.launch" />
  <include file="$(find farmbot_rosplan)/launch/includes/farmbot_sim.launch">
    <arg name="garden" value="scenarios" />
    <arg name="time_scale" value="{time_scale}" />
  </include>
  <include file="$(find farmbot_rosplan)/launch/includes/rosplan_knowledge_base.launch">
    <arg name="domain_path" value="{domain}" />
    <arg name="problem_path" value="{problem}" />
  </include>
  <include file="$(find farmbot_rosplan)/launch/includes/farmbot_action_interface.launch">
    <arg name="garden" value="scenarios" />
    <arg name="domain_path" value="{domain}" />
  </include>
</launch>
"""


def ros_move_latency(moves: int, time_scale: float, timeout: float = 180.0) -> Dict[str, object]:
    from farmbot_rosplan.garden import load_garden
    from farmbot_rosplan.sim.config import SimConfig

    tmp = tempfile.mkdtemp(prefix="farmbot_bench_ros_")
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1", ROS_HOME=tmp)
    launch = os.path.join(tmp, "bench.launch")
    with open(launch, "w") as f:
        f.write(LAUNCH.format(time_scale=time_scale, domain=paths.domain_path("classical"),
                              problem=paths.PDDL_DIR / "problems" / "scenario1.pddl"))
    log = open(os.path.join(tmp, "roslaunch.log"), "w")
    proc = subprocess.Popen(["roslaunch", "-p", str(port), launch], env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    os.environ.update(ROS_MASTER_URI=env["ROS_MASTER_URI"], ROS_IP="127.0.0.1", ROS_HOME=tmp)
    ok = False
    try:
        import rosgraph
        import rospy
        from diagnostic_msgs.msg import KeyValue
        from farmbot_rosplan import msg as fm

        deadline = time.monotonic() + timeout
        while not rosgraph.is_master_online():
            if time.monotonic() > deadline or proc.poll() is not None:
                raise RuntimeError(f"no ROS master on port {port}; see {log.name}")
            time.sleep(0.2)
        rospy.init_node("farmbot_bench", anonymous=True, disable_signals=True)
        done: Dict[int, float] = {}
        cond = threading.Condition()

        def on_feedback(msg):
            if msg.status in (fm.ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE, fm.ActionFeedback.ACTION_FAILED):
                with cond:
                    done[msg.action_id] = (time.perf_counter(), msg.status, msg.information)
                    cond.notify_all()

        rospy.Subscriber(ACTION_FEEDBACK, fm.ActionFeedback, on_feedback, queue_size=100)
        pub = rospy.Publisher(ACTION_DISPATCH, fm.ActionDispatch, queue_size=100)
        master = rosgraph.Master("/farmbot_bench")
        while True:
            _, subs, _ = master.getSystemState()
            if any(t == rospy.resolve_name(ACTION_DISPATCH) and any("farmbot_action" in n for n in nodes) for t, nodes in subs) \
                    and pub.get_num_connections() > 0:
                break
            if time.monotonic() > deadline:
                raise RuntimeError(f"farmbot_action_interface never subscribed; see {log.name}")
            time.sleep(0.2)
        time.sleep(1.0)  # the interface's feedback publisher must reach our subscriber too

        garden = load_garden("scenarios")
        motion = SimConfig.from_garden(garden).motion
        route = ["home", "posa", "posd", "posb", "posc"]
        here = "home"
        rows: List[Dict[str, float]] = []
        for i in range(moves + 1):
            there = route[(route.index(here) + 1) % len(route)]
            a, b = garden.location(here).point, garden.location(there).point
            device = motion.duration((a.x, a.y, a.z), (b.x, b.y, b.z)) / time_scale
            t0 = time.perf_counter()
            pub.publish(fm.ActionDispatch(action_id=i, plan_id=0, name="move",
                                          parameters=[KeyValue("x", here), KeyValue("y", there)]))
            with cond:
                if not cond.wait_for(lambda: i in done, timeout=timeout):
                    raise RuntimeError(f"no feedback for move {here} {there}; see {log.name}")
                t1, status, info = done[i]
            if status != fm.ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE:
                raise RuntimeError(f"move {here} {there} failed: {[(k.key, k.value) for k in info]}")
            if i > 0:  # the first move also reads pin 63 once: warm-up
                rows.append({"latency": t1 - t0, "device": device, "overhead": (t1 - t0) - device})
            here = there
        rospy.signal_shutdown("bench done")
        ok = True
        return {"time_scale": time_scale, "latency": bench.summary([r["latency"] for r in rows]),
                "device": bench.summary([r["device"] for r in rows]),
                "overhead": bench.summary([r["overhead"] for r in rows])}
    finally:
        stop_process_group(proc, signal.SIGINT, timeout=30, kill_timeout=10)
        log.close()
        if ok:  # on failure the launch log stays for reading
            shutil.rmtree(tmp, ignore_errors=True)


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="bench_farmbot", description=bench.__doc__.splitlines()[0])
    p.add_argument("--samples", type=int, default=300, help="round trips per command")
    p.add_argument("--moves", type=int, default=40, help="moves through the action interface")
    p.add_argument("--time-scale", type=float, default=1000.0)
    p.add_argument("--ros", action="store_true",
                   help="also time the move through the ROS nodes (own master, ActionDispatch -> ActionFeedback)")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    results = bench.run(args.samples, args.moves, args.time_scale)
    if args.ros:
        results["move_ros"] = ros_move_latency(args.moves, args.time_scale)
    if args.json:
        print(json.dumps(results, indent=2))
        return 0
    bench.print_tables(results)
    return 0
