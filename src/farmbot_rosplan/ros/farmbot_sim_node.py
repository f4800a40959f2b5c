"""The farmbot_sim node: a SimulatedFarmbot on the MQTT broker while the node runs.

Parameters (read once):
  ~garden        small (default), large, scenarios or a garden file ("" = Genesis defaults)
  ~plants        pre-planted positions: all, none (default) or "posa,posb"
  ~mounted_tool  a tool mounted at start ("" = none), e.g. "Weeder"
  ~device        default device_1
  ~mqtt_host     default 127.0.0.1
  ~mqtt_port     default 0 = the port the mqtt_broker node published (~broker_port_param)
  ~broker_port_param  default /mqtt_broker/port
  ~mqtt_username optional; the password comes from env FARMBOT_SIM_MQTT_PASSWORD; without it the
                 device's per-run login on the mqtt_broker node (its ~credentials socket)
  ~time_scale    1 = real time, 100 = 100x faster, "inf" = event time
  ~seed          random seed (weeds)
  ~moisture_initial, ~moisture_loss_per_second, ~moisture_per_watering
  ~weed_period, ~weed_spawn_probability, ~weed_spawn_radius
  ~state_db, ~resume  the farm store: the device and its garden saved after every request and
                 restored on resume (ros/farm_store.py)
The device publishes its simulated clock on MQTT (status ``sim.clock`` and
``bot/<device>/sim_clock``); nothing is published on ROS topics.
"""
from __future__ import annotations

import os

import rospy

from farmbot_rosplan.params import STORE
from farmbot_rosplan.ros.common import StopAfterRun, route_logging_to_rosout
from farmbot_rosplan.ros.farm_store import StoreConfig, attach_sim_store
from farmbot_rosplan.farmbot.constants import DEVICE_ROLE
from farmbot_rosplan.ros.mqtt_broker import broker_login, broker_port
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.ros.params import read_private
from farmbot_rosplan.sim.config import build_config
from farmbot_rosplan.sim.node_params import FARMBOT_SIM
from farmbot_rosplan.sim.device import SimulatedFarmbot
from farmbot_rosplan.sim.garden_state import MoistureModel, WeedModel


def config_from_params(v=None):
    """The device's garden (None = Genesis defaults), loaded once, and SimConfig from the node's
    parameters (``v``: read_private(FARMBOT_SIM); sim/node_params.py: defaults and parsers)."""
    v = read_private(FARMBOT_SIM) if v is None else v
    garden = load_garden(v["garden"]) if v["garden"] else None
    return garden, build_config(
        garden or "", v["plants"], device=v["device"], mounted_tool=v["mounted_tool"] or None,
        time_scale=v["time_scale"], seed=v["seed"],
        moisture=MoistureModel(initial=v["moisture_initial"], loss_per_second=v["moisture_loss_per_second"],
                               per_watering=v["moisture_per_watering"]),
        weeds=WeedModel(period=v["weed_period"], spawn_probability=v["weed_spawn_probability"],
                        spawn_radius=v["weed_spawn_radius"]))


def main(argv=None) -> None:
    rospy.init_node("farmbot_sim", argv=argv, disable_signals=True)
    StopAfterRun().install()   # on SIGINT/SIGTERM: up until the APP run has stopped
    route_logging_to_rosout()
    try:
        v = read_private(FARMBOT_SIM + STORE)   # every parameter once, with its one parser
        garden, config = config_from_params(v)
        host, port_param = v["mqtt_host"], v["broker_port_param"]
        port = broker_port(v["mqtt_port"], port_param)
        username = v["mqtt_username"] or None
        password = os.environ.get("FARMBOT_SIM_MQTT_PASSWORD")
        if not username:        # the device's per-run login on the farm's broker (None: anonymous)
            username, password = broker_login(DEVICE_ROLE, port_param)
        sim = SimulatedFarmbot(config, host, port, username, password)
        attach_sim_store(StoreConfig.of(v), sim, garden)   # ~state_db, ~resume: the same garden again
        sim.start(timeout=60)
    except Exception as err:
        rospy.logfatal("farmbot_sim: %s", err)
        raise SystemExit(1)
    rospy.on_shutdown(sim.stop)
    rospy.loginfo("farmbot_sim: %s on %s:%d, time scale %g, %d plants", config.device, host, port,
                  config.time_scale, len(config.plants))
    rospy.spin()
