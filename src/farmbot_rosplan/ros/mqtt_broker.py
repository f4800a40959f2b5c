"""The mqtt_broker node: a private mosquitto on loopback for one launch.

Parameters (read once):
  ~host   default 127.0.0.1
  ~port   default 0 = a free port, chosen when the broker starts
  ~users_file  optional JSON file {"user": "password"} (outside the repository):
          anonymous logins are then refused
Sets ~port (private, e.g. /mqtt_broker/port) to the port actually used, so
nodes started with mqtt_port 0 find it (see ``broker_port``). The generated
config lives in a temp dir; mosquitto is stopped by its PID on shutdown.
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass

import rospy

from farmbot_rosplan.ros.common import StopAfterRun, param, route_logging_to_rosout
from farmbot_rosplan.sim.broker import MosquittoBroker

DEFAULT_PORT_PARAM = "/mqtt_broker/port"


@dataclass(frozen=True)
class BrokerNodeConfig:
    host: str = "127.0.0.1"
    port: int = 0
    users_file: str = ""

    @staticmethod
    def from_params() -> "BrokerNodeConfig":
        d = BrokerNodeConfig()
        return BrokerNodeConfig(param("host", d.host), param("port", d.port), param("users_file", d.users_file))


def broker_port(port: int, port_param: str = DEFAULT_PORT_PARAM, timeout: float = 60.0) -> int:
    """``port`` itself, or when it is 0 the port the mqtt_broker node published."""
    if port:
        return port
    deadline = time.monotonic() + timeout
    while not rospy.is_shutdown() and time.monotonic() < deadline:
        value = rospy.get_param(port_param, 0)
        if value:
            return int(value)
        time.sleep(0.2)
    raise RuntimeError(f"no MQTT broker port: {port_param} was not set within {timeout:g} s")


def main(argv=None) -> None:
    rospy.init_node("mqtt_broker", argv=argv, disable_signals=True)
    StopAfterRun().install()   # on SIGINT/SIGTERM: up until the APP run has stopped
    route_logging_to_rosout()
    cfg = BrokerNodeConfig.from_params()
    users = None
    if cfg.users_file:
        with open(cfg.users_file) as f:
            users = json.load(f)
    broker = MosquittoBroker(port=cfg.port, host=cfg.host, users=users)
    try:
        broker.start()
    except Exception as err:
        rospy.logfatal("mqtt_broker: %s", err)
        raise SystemExit(1)
    rospy.on_shutdown(broker.stop)
    rospy.set_param("~port", broker.port)
    rospy.loginfo("mqtt_broker: mosquitto pid %s on %s:%d", broker.pid, broker.host, broker.port)
    rospy.spin()
    broker.stop()
