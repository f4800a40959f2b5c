"""The mqtt_broker node: a private mosquitto on loopback for one launch.

Parameters (read once):
  ~host   default 127.0.0.1
  ~port   default 0 = a free port, chosen when the broker starts
  ~users_file  optional JSON file {"user": "password"} (outside the repository):
          anonymous logins are then refused, and no ACL applies
  ~per_run_credentials  default true (without ~users_file): anonymous logins refused; one
          generated password per party (constants.BROKER_ROLES) and an ACL (sim/broker.py
          farm_acl: the device alone publishes from_device/status/logs, the client alone
          from_clients, the view reads), served from memory on a private Unix socket whose
          path is ~credentials (the secrets are in no parameter, file of the repository or log)
Sets ~credentials (before ~port) and ~port (private, e.g. /mqtt_broker/port) to the port actually
used, so nodes started with mqtt_port 0 find it (see ``broker_port``) and log in as their party
(``broker_login``). The generated config lives in a temp dir; mosquitto is stopped by its PID on shutdown.
"""
from __future__ import annotations

import json
import time
from typing import Optional, Tuple

import rospy

from farmbot_rosplan.ros.common import StopAfterRun, route_logging_to_rosout
from farmbot_rosplan.ros.params import node_config
from farmbot_rosplan.sim.broker import MosquittoBroker
from farmbot_rosplan.sim.node_params import DEFAULT_PORT_PARAM, MQTT_BROKER, BrokerNodeConfig


def _credentials_param(port_param: str) -> str:
    """The mqtt_broker node's ~credentials beside its ~port ``port_param``."""
    return port_param.rsplit("/", 1)[0] + "/credentials"


def broker_port(port: int, port_param: str = DEFAULT_PORT_PARAM, timeout: float = 60.0) -> int:
    """``port`` itself, or when it is 0 the port the mqtt_broker node published. Published means
    ~credentials is there too: the node sets it ("" for anonymous clients) before ~port, but
    farm.launch sets the node's ~port as its input when given mqtt_port:=N, so ~port alone can be
    there before the node has written the credentials (a simulator then logged in anonymously
    and stayed 'Not authorized')."""
    if port:
        return port
    deadline = time.monotonic() + timeout
    credentials = _credentials_param(port_param)
    while not rospy.is_shutdown() and time.monotonic() < deadline:
        value = rospy.get_param(port_param, 0)
        if value and rospy.has_param(credentials):
            return int(value)
        time.sleep(0.2)
    raise RuntimeError(f"no MQTT broker port: the mqtt_broker node did not publish {port_param} "
                       f"and {credentials} within {timeout:g} s")


def broker_login(role: str, port_param: str = DEFAULT_PORT_PARAM) -> Tuple[Optional[str], Optional[str]]:
    """``(username, password)`` of ``role`` on the mqtt_broker node whose port is ``port_param``
    (its sibling ~credentials), or ``(None, None)`` when that broker admits anonymous clients.
    Call it after broker_port: the node sets ~credentials before ~port."""
    path = rospy.get_param(_credentials_param(port_param), "")
    if not path:
        return None, None
    from farmbot_rosplan.farmbot.account import broker_login as login
    return login(path, role)


def main(argv=None) -> None:
    rospy.init_node("mqtt_broker", argv=argv, disable_signals=True)
    StopAfterRun().install()   # on SIGINT/SIGTERM: up until the APP run has stopped
    route_logging_to_rosout()
    cfg = node_config("mqtt_broker", BrokerNodeConfig, MQTT_BROKER)
    users, acl, secret = None, "", None
    if cfg.users_file:
        with open(cfg.users_file) as f:
            users = json.load(f)
    elif cfg.per_run_credentials:
        from farmbot_rosplan.farmbot.account import SecretSocket
        from farmbot_rosplan.sim.broker import farm_acl, farm_users
        users, acl = farm_users(), farm_acl()
        secret = SecretSocket(json.dumps(users).encode(), "farmbot_broker_").open()
        rospy.on_shutdown(secret.close)
    broker = MosquittoBroker(port=cfg.port, host=cfg.host, users=users, acl=acl)
    try:
        broker.start()
    except Exception as err:
        rospy.logfatal("mqtt_broker: %s", err)
        raise SystemExit(1)
    rospy.on_shutdown(broker.stop)
    rospy.set_param("~credentials", secret.path if secret is not None else "")
    rospy.set_param("~port", broker.port)
    rospy.loginfo("mqtt_broker: mosquitto pid %s on %s:%d (%s)", broker.pid, broker.host, broker.port,
                  "per-run credentials and ACL" if secret else "users from ~users_file" if users else
                  "anonymous clients admitted")
    rospy.spin()
    broker.stop()
    if secret is not None:
        secret.close()
