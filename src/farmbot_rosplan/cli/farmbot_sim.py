"""farmbot_sim: run a simulated FarmBot against an MQTT broker until Ctrl-C.

    farmbot_sim --port 1883 --garden small --plants all --time-scale 100 --seed 1

A password for a broker that requires one is read from --password or the
environment variable FARMBOT_SIM_MQTT_PASSWORD (keeps it out of ``ps``).
"""
from __future__ import annotations

import argparse
import logging
import os
import signal
import sys
import threading
from typing import Optional, Sequence

from farmbot_rosplan.errors import FarmbotRosplanError
from farmbot_rosplan.farmbot.constants import MQTT_PORT
from farmbot_rosplan.sim.config import build_config, parse_time_scale  # build_config: also the node's
from farmbot_rosplan.sim.device import SimulatedFarmbot
from farmbot_rosplan.sim.garden_state import MoistureModel, WeedModel


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="farmbot_sim", description="A simulated FarmBot on an MQTT broker.")
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=MQTT_PORT)
    p.add_argument("--device", default="device_1", help="device id, device_<n> (default device_1)")
    p.add_argument("--garden", default="", help="small, large, scenarios or a garden JSON file")
    p.add_argument("--plants", default="none", help="pre-planted positions: all, none or name,name,...")
    p.add_argument("--mounted-tool", default=None, help='a tool mounted at start, e.g. "Weeder"')
    p.add_argument("--time-scale", type=parse_time_scale, default=1.0,
                   help="1 = real time, 100 = 100x faster, inf = event time (default 1)")
    p.add_argument("--seed", type=int, default=0, help="random seed of the weed model")
    p.add_argument("--username", default=None)
    p.add_argument("--password", default=None)
    p.add_argument("--moisture-initial", type=float, default=MoistureModel.initial)
    p.add_argument("--moisture-loss", type=float, default=MoistureModel.loss_per_second,
                   help="%% lost per simulated second")
    p.add_argument("--moisture-per-watering", type=float, default=MoistureModel.per_watering)
    p.add_argument("--weed-period", type=float, default=WeedModel.period, help="simulated s between spawn rounds")
    p.add_argument("--weed-probability", type=float, default=WeedModel.spawn_probability)
    p.add_argument("--weed-radius", type=float, default=WeedModel.spawn_radius, help="mm around a plant")
    p.add_argument("-v", "--verbose", action="store_true")
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(asctime)s %(name)s: %(message)s")
    password = args.password or os.environ.get("FARMBOT_SIM_MQTT_PASSWORD")
    try:
        config = build_config(
            args.garden, args.plants, device=args.device, mounted_tool=args.mounted_tool,
            time_scale=args.time_scale, seed=args.seed,
            moisture=MoistureModel(initial=args.moisture_initial, loss_per_second=args.moisture_loss,
                                   per_watering=args.moisture_per_watering),
            weeds=WeedModel(period=args.weed_period, spawn_probability=args.weed_probability,
                            spawn_radius=args.weed_radius))
        sim = SimulatedFarmbot(config, args.host, args.port, args.username, password).start()
    except (FarmbotRosplanError, ValueError) as err:
        print(f"farmbot_sim: {err}", file=sys.stderr)
        return 2
    done = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: done.set())
    print(f"farmbot_sim: {config.device} on {args.host}:{args.port}, time scale {config.time_scale:g}, "
          f"{len(config.plants)} plants, seed {config.seed}", flush=True)
    done.wait()
    sim.stop()
    return 0
