"""The farmbot_action_interface node: FarmbotActionInterface on the dispatcher's topics.

Parameters (read once):
  ~garden        small, large, scenarios or a garden file (the position lookup table)
  ~domain_path   the PDDL domain (for predicate parameter names and move-distance); optional
  ~device        default device_1
  ~sim           true (default): a local broker at ~mqtt_host:~mqtt_port, optional
                 ~mqtt_username with the password from env FARMBOT_MQTT_PASSWORD
                 (or farm_launch's FARMBOT_CREDENTIALS socket); without it the client's
                 per-run login on the mqtt_broker node (its ~credentials socket);
                 false: a real FarmBot account, credentials from the environment
                 (FARMBOT_TOKEN, or FARMBOT_EMAIL + FARMBOT_PASSWORD, or FARMBOT_CREDENTIALS)
  ~mqtt_host     default 127.0.0.1; ~mqtt_port default 0 = the mqtt_broker node's port
  ~broker_port_param  default /mqtt_broker/port
  ~knowledge_base, ~action_dispatch_topic, ~action_feedback_topic  (as sim_action_interface)
  ~safe_z, ~moisture_threshold, ~watering_ms, ~move_timeout, ~command_timeout
  ~state_db, ~resume  the farm store (ros/farm_store.py)
Topics: subscribes to ~action_dispatch_topic (ActionDispatch), publishes ~action_feedback_topic (ActionFeedback).
Sets ~synced to /run_id once the KB agrees with the device (position, mounted tool) at start.
Credentials are never read from parameters and never logged; start with farm_launch,
which hands them over without the environment (roslaunch logs every node's environment).
"""
from __future__ import annotations

import rospy

from farmbot_rosplan.farmbot.action_interface import FarmbotActionInterface
from farmbot_rosplan.farmbot.client import BrokerConfig, FarmbotClient
from farmbot_rosplan.farmbot.constants import CLIENT_ROLE
from farmbot_rosplan.farmbot.node_params import FARMBOT_ACTION_INTERFACE, ActionInterfaceNodeConfig, MqttClientConfig
from farmbot_rosplan.ros.action_interface import RosActionInterface
from farmbot_rosplan.ros.common import StopAfterRun, route_logging_to_rosout
from farmbot_rosplan.ros.farm_store import StoreConfig, stored_action_interface, sync_at_start
from farmbot_rosplan.ros.mqtt_broker import broker_login, broker_port
from farmbot_rosplan.ros.knowledge_client import KnowledgeServiceClient
from farmbot_rosplan.ros.params import node_config


def broker_config(mqtt: MqttClientConfig, role: str = CLIENT_ROLE) -> BrokerConfig:
    """The device's broker: ``mqtt_username`` (password from the environment), else ``role``'s
    per-run login on the farm's mqtt_broker (``broker_login``), else anonymous; ``sim`` false:
    a real FarmBot account's, credentials from the environment."""
    if mqtt.sim:
        port = broker_port(mqtt.mqtt_port, mqtt.broker_port_param)
        username = mqtt.mqtt_username or None
        if username:
            from farmbot_rosplan.farmbot.account import mqtt_password_from_env
            password = mqtt_password_from_env()
        else:
            username, password = broker_login(role, mqtt.broker_port_param)
        return BrokerConfig(host=mqtt.mqtt_host, port=port, device=mqtt.device, username=username,
                            password=password)
    from farmbot_rosplan.farmbot.account import credentials_from_env, login
    return BrokerConfig.from_token(login(credentials_from_env()))


def main(argv=None) -> None:
    rospy.init_node("farmbot_action_interface", argv=argv, disable_signals=True)
    StopAfterRun().install()   # on SIGINT/SIGTERM: up until the APP run has stopped
    route_logging_to_rosout()
    cfg = node_config("farmbot_action_interface", ActionInterfaceNodeConfig, FARMBOT_ACTION_INTERFACE)
    try:
        from farmbot_rosplan.garden import load_garden
        garden = load_garden(cfg.garden)
        domain = None
        if cfg.domain_path:
            from farmbot_rosplan.pddl.reader import load_domain
            domain = load_domain(cfg.domain_path)
        # per-command timeouts from the gantry's motion (Genesis defaults: the simulator's and a stock kit's)
        from dataclasses import replace
        from farmbot_rosplan.sim.motion import MotionModel
        config = replace(cfg.interface, motion=MotionModel())
        client = FarmbotClient(broker_config(cfg.mqtt), request_timeout=config.command_timeout).connect(timeout=60)
    except Exception as err:
        rospy.logfatal("farmbot_action_interface: %s", err)
        raise SystemExit(1)
    rospy.on_shutdown(client.close)
    device = FarmbotActionInterface(client, garden, domain, config)
    kb = KnowledgeServiceClient(cfg.knowledge_base)
    try:   # the farm store (~state_db, ~resume): kept weeds saved, and back on resume
        core = stored_action_interface(StoreConfig.of(cfg), device, kb, garden, domain,
                                      device=client.config.device)
    except Exception as err:
        rospy.logfatal("farmbot_action_interface: farm store: %s", err)
        raise SystemExit(1)
    try:   # the KB brought into line with the device before the first plan
        sync_at_start(device, kb)
    except Exception as err:
        rospy.logfatal("farmbot_action_interface: %s", err)
        raise SystemExit(1)
    node = RosActionInterface(core, dispatch_topic=cfg.action_dispatch_topic,
                              feedback_topic=cfg.action_feedback_topic, kb=kb)
    if not node.setup(timeout=60.0):
        rospy.logfatal("farmbot_action_interface: no knowledge base")
        raise SystemExit(1)
    rospy.loginfo("farmbot_action_interface: garden %s, device %s", garden.name, client.config.device)
    rospy.spin()
