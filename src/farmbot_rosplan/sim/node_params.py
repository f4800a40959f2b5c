"""The farmbot_sim node's ``~`` parameters: name, default, parser (read with
``ros.params.read_private``; farm.launch's check parses its arguments with the same
parsers, ``launchcheck.FARM_ARGS``). The garden model's defaults are its models'."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

from farmbot_rosplan.names import BROKER_PORT_PARAM as DEFAULT_PORT_PARAM
from farmbot_rosplan.paths import DEFAULT_GARDEN
from farmbot_rosplan.params import BOOL, PORT, POSITIVE_SECONDS, TEXT, TIME_SCALE, Float, Int, Param
from farmbot_rosplan.sim.garden_state import MoistureModel, WeedModel

PERCENT = Float(minimum=0.0, maximum=100.0)
NON_NEGATIVE = Float(minimum=0.0)
PROBABILITY = Float(minimum=0.0, maximum=1.0)

FARMBOT_SIM: Tuple[Param, ...] = (
    Param("garden", DEFAULT_GARDEN, TEXT, "small, large, scenarios or a garden file (\"\" = Genesis defaults)"),
    Param("plants", "none", TEXT, "pre-planted positions: all, none or \"posa,posb\""),
    Param("mounted_tool", "", TEXT, "a tool mounted at start (\"\" = none), e.g. \"Weeder\""),
    Param("device", "device_1", TEXT, "the device id on MQTT"),
    Param("mqtt_host", "127.0.0.1", TEXT, ""),
    Param("mqtt_port", 0, PORT, "0 = the port the mqtt_broker node published (~broker_port_param)"),
    Param("mqtt_username", "", TEXT, "optional; the password comes from env FARMBOT_SIM_MQTT_PASSWORD"),
    Param("broker_port_param", DEFAULT_PORT_PARAM, TEXT, "the parameter the mqtt_broker node publishes its port in"),
    Param("time_scale", 1.0, TIME_SCALE, "1 = real time, 100 = 100x faster, inf = event time"),
    Param("seed", 0, Int(), "random seed (weeds)"),
    Param("moisture_initial", MoistureModel.initial, PERCENT, "% when a plant appears"),
    Param("moisture_loss_per_second", MoistureModel.loss_per_second, NON_NEGATIVE, "% lost per simulated second"),
    Param("moisture_per_watering", MoistureModel.per_watering, NON_NEGATIVE, "% added by one watering"),
    Param("weed_period", WeedModel.period, POSITIVE_SECONDS, "simulated seconds between spawn rounds"),
    Param("weed_spawn_probability", WeedModel.spawn_probability, PROBABILITY, "per plant per round"),
    Param("weed_spawn_radius", WeedModel.spawn_radius, NON_NEGATIVE, "mm around the plant"),
)


@dataclass(frozen=True)
class BrokerNodeConfig:
    """The mqtt_broker node's parameters (ros/mqtt_broker.py)."""
    host: str = "127.0.0.1"
    port: int = 0
    users_file: str = ""
    per_run_credentials: bool = True


MQTT_BROKER: Tuple[Param, ...] = (
    Param("host", BrokerNodeConfig.host, TEXT, "the address mosquitto listens on"),
    Param("port", BrokerNodeConfig.port, PORT, "0 = a free port, published as ~port"),
    Param("users_file", BrokerNodeConfig.users_file, TEXT, "a JSON file {user: password} (\"\" = none)"),
    Param("per_run_credentials", BrokerNodeConfig.per_run_credentials, BOOL, "one generated password per party"),
)

__all__ = ["BrokerNodeConfig", "DEFAULT_PORT_PARAM", "FARMBOT_SIM", "MQTT_BROKER", "PORT"]
