"""FarmBot-side latencies (bench_farmbot).

The command line is ``ros/bench_farmbot.py`` ``main()``: it adds ``--ros`` (the move through the nodes).

1. MQTT round trip of a zero-duration command through mosquitto: a
   ``wait 0 ms`` request (it goes through the device's hardware queue), a
   ``read_status`` (answered at once) and ``ping``/``pong``, each timed from
   publish to reply; p50 and p95.
2. Dispatch-to-feedback latency of ``move`` through FarmbotActionInterface at a
   large time scale: from ``handle()`` (ACTION_ENABLED) to
   ACTION_SUCCEEDED_TO_GOAL_STATE, with the in-process KB applying the effects.
   Device time = the simulated move duration / time scale (the device's own
   motion model); overhead = latency - device time (MQTT, JSON, the KB update,
   the simulator's scheduling).

Everything runs on loopback: a private mosquitto on a free port and the
simulated FarmBot in this process.
"""
from __future__ import annotations

import math
import statistics
import time
from typing import Dict, List, Sequence

from farmbot_rosplan import paths
from farmbot_rosplan.farmbot import celery
from farmbot_rosplan.farmbot.client import BrokerConfig, FarmbotClient
from farmbot_rosplan.sim.broker import MosquittoBroker
from farmbot_rosplan.sim.config import SimConfig
from farmbot_rosplan.sim.device import SimulatedFarmbot
from farmbot_rosplan.stats import percentile_interpolated


def summary(values: Sequence[float]) -> Dict[str, float]:
    ms = [v * 1000.0 for v in values]
    return {"n": len(ms), "p50_ms": percentile_interpolated(ms, 0.5), "p95_ms": percentile_interpolated(ms, 0.95),
            "mean_ms": statistics.fmean(ms) if ms else math.nan, "max_ms": max(ms) if ms else math.nan}


def round_trips(port: int, samples: int) -> Dict[str, Dict[str, float]]:
    sim = SimulatedFarmbot(SimConfig(time_scale=math.inf), port=port).start()
    client = FarmbotClient(BrokerConfig(port=port), request_timeout=30).connect()
    try:
        for _ in range(20):  # warm up connections and caches
            client.request(celery.wait(0))
        out = {}
        for name, call in (("wait_0ms", lambda: client.request(celery.wait(0))),
                           ("read_status", lambda: client.request(celery.read_status())),
                           ("ping", lambda: client.ping())):
            times = []
            for _ in range(samples):
                t0 = time.perf_counter()
                call()
                times.append(time.perf_counter() - t0)
            out[name] = summary(times)
        return out
    finally:
        client.close()
        sim.stop()


def move_latency(port: int, moves: int, time_scale: float) -> Dict[str, object]:
    from farmbot_rosplan.dispatch.actions import DispatchAction
    from farmbot_rosplan.farmbot.action_interface import FarmbotActionInterface
    from farmbot_rosplan.garden import load_garden
    from farmbot_rosplan.kb.knowledge_base import KnowledgeBase
    from farmbot_rosplan.pddl.reader import load_domain, load_problem

    garden = load_garden("scenarios")
    domain = load_domain(paths.domain_path("classical"))
    kb = KnowledgeBase(domain)
    kb.load_problem(load_problem(paths.PDDL_DIR / "problems" / "scenario1.pddl", domain))
    sim = SimulatedFarmbot(SimConfig.from_garden(garden, time_scale=time_scale), port=port).start()
    client = FarmbotClient(BrokerConfig(port=port), request_timeout=60).connect()
    interface = FarmbotActionInterface(client, garden, domain)
    route = ["home", "posa", "posd", "posb", "posc"]
    rows: List[Dict[str, float]] = []
    try:
        here = "home"
        for i in range(moves + 1):
            there = route[(route.index(here) + 1) % len(route)]
            action = DispatchAction(i, 0, "move", (("x", here), ("y", there)))
            events = []
            sim_before = sim.move_seconds
            t0 = time.perf_counter()
            outcome = interface.handle(action, kb, lambda fb: events.append((time.perf_counter(), fb.status)))
            t1 = time.perf_counter()
            if not outcome.success:
                raise RuntimeError(f"move {here} -> {there} failed: {outcome.reason}")
            device = (sim.move_seconds - sim_before) / time_scale
            if i > 0:  # the first move also reads pin 63 once: left out as warm-up
                rows.append({"latency": t1 - t0, "device": device, "overhead": (t1 - t0) - device})
            here = there
    finally:
        client.close()
        sim.stop()
    return {"time_scale": time_scale, "latency": summary([r["latency"] for r in rows]),
            "device": summary([r["device"] for r in rows]), "overhead": summary([r["overhead"] for r in rows])}


def run(samples: int, moves: int, time_scale: float) -> Dict[str, object]:
    """The in-process benchmarks on a private mosquitto: round trips and moves."""
    with MosquittoBroker() as broker:
        rt = round_trips(broker.port, samples)
        mv = move_latency(broker.port, moves, time_scale)
    return {"round_trip": rt, "move": mv}


def print_tables(results: Dict[str, object]) -> None:
    rt = results["round_trip"]
    print("MQTT round trip through mosquitto (loopback), ms")
    print("| command | n | p50 | p95 | mean | max |\n|---|---|---|---|---|---|")
    for name, s in rt.items():
        print(f"| {name} | {s['n']} | {s['p50_ms']:.2f} | {s['p95_ms']:.2f} | {s['mean_ms']:.2f} | {s['max_ms']:.2f} |")
    for label, key in (("in process (handle() to feedback)", "move"), ("through ROS topics", "move_ros")):
        if key not in results:
            continue
        print(f"\nmove {label}, time scale {results[key]['time_scale']:g}, ms")
        print("| part | n | p50 | p95 | mean | max |\n|---|---|---|---|---|---|")
        for name in ("latency", "device", "overhead"):
            s = results[key][name]
            print(f"| {name} | {s['n']} | {s['p50_ms']:.2f} | {s['p95_ms']:.2f} | {s['mean_ms']:.2f} | {s['max_ms']:.2f} |")
