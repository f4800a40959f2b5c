"""The parameters of the nodes that talk to a FarmBot over MQTT: the farmbot_action_interface's
table of ``~`` parameters (name, default, parser) and its frozen config, and the MQTT client's
parameters it shares with the live view (``MQTT_CLIENT``, ``MqttClientConfig``). Read with
``ros.params.node_config``; the device's defaults are ``FarmbotActionConfig``'s, the garden's
``paths.DEFAULT_GARDEN``, the broker's port parameter ``names.BROKER_PORT_PARAM``."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

from farmbot_rosplan.farmbot.action_interface import FarmbotActionConfig
from farmbot_rosplan.names import ACTION_DISPATCH, ACTION_FEEDBACK, BROKER_PORT_PARAM, KNOWLEDGE_BASE_NODE
from farmbot_rosplan.params import BOOL, PORT, POSITIVE_SECONDS, STORE, TEXT, Float, Int, Param
from farmbot_rosplan.paths import DEFAULT_GARDEN

_D = FarmbotActionConfig()


@dataclass(frozen=True)
class MqttClientConfig:
    """Which FarmBot, on which broker: ``sim`` true = a local broker (``mqtt_host:mqtt_port``, 0 =
    the port the mqtt_broker node publishes in ``broker_port_param``; ``mqtt_username`` with the
    password from the environment, else the per-run login); false = a real FarmBot account."""
    device: str = "device_1"
    sim: bool = True
    mqtt_host: str = "127.0.0.1"
    mqtt_port: int = 0
    broker_port_param: str = BROKER_PORT_PARAM
    mqtt_username: str = ""


MQTT_CLIENT: Tuple[Param, ...] = (
    Param("device", MqttClientConfig.device, TEXT, "the device id on MQTT"),
    Param("sim", MqttClientConfig.sim, BOOL, "a local broker (true) or a real FarmBot account (false)"),
    Param("mqtt_host", MqttClientConfig.mqtt_host, TEXT, ""),
    Param("mqtt_port", MqttClientConfig.mqtt_port, PORT, "0 = the port the mqtt_broker node published"),
    Param("broker_port_param", MqttClientConfig.broker_port_param, TEXT, "where the mqtt_broker node publishes it"),
    Param("mqtt_username", MqttClientConfig.mqtt_username, TEXT, "optional; its password from the environment"),
)


@dataclass(frozen=True)
class ActionInterfaceNodeConfig:
    """The farmbot_action_interface node's parameters (ros/farmbot_action_interface.py)."""
    garden: str = DEFAULT_GARDEN
    domain_path: str = ""
    knowledge_base: str = KNOWLEDGE_BASE_NODE
    action_dispatch_topic: str = ACTION_DISPATCH
    action_feedback_topic: str = ACTION_FEEDBACK
    device: str = MqttClientConfig.device
    sim: bool = MqttClientConfig.sim
    mqtt_host: str = MqttClientConfig.mqtt_host
    mqtt_port: int = MqttClientConfig.mqtt_port
    broker_port_param: str = MqttClientConfig.broker_port_param
    mqtt_username: str = MqttClientConfig.mqtt_username
    safe_z: float = _D.safe_z
    moisture_threshold: float = _D.moisture_threshold
    watering_ms: int = _D.watering_ms
    move_timeout: float = _D.move_timeout
    command_timeout: float = _D.command_timeout
    state_db: str = ""
    resume: bool = False

    @property
    def mqtt(self) -> MqttClientConfig:
        return MqttClientConfig(self.device, self.sim, self.mqtt_host, self.mqtt_port, self.broker_port_param,
                                self.mqtt_username)

    @property
    def interface(self) -> FarmbotActionConfig:
        """The device's settings (FarmbotActionConfig; the rest at its defaults)."""
        return FarmbotActionConfig(safe_z=self.safe_z, moisture_threshold=self.moisture_threshold,
                                   watering_ms=self.watering_ms, move_timeout=self.move_timeout,
                                   command_timeout=self.command_timeout)


FARMBOT_ACTION_INTERFACE: Tuple[Param, ...] = (
    Param("garden", ActionInterfaceNodeConfig.garden, TEXT, "small, large, scenarios or a garden file"),
    Param("domain_path", ActionInterfaceNodeConfig.domain_path, TEXT, "the PDDL domain (\"\" = none)"),
    Param("knowledge_base", ActionInterfaceNodeConfig.knowledge_base, TEXT, "the KB node"),
    Param("action_dispatch_topic", ActionInterfaceNodeConfig.action_dispatch_topic, TEXT, ""),
    Param("action_feedback_topic", ActionInterfaceNodeConfig.action_feedback_topic, TEXT, ""),
) + MQTT_CLIENT + (
    Param("safe_z", ActionInterfaceNodeConfig.safe_z, Float(), "mm"),
    Param("moisture_threshold", ActionInterfaceNodeConfig.moisture_threshold, Float(minimum=0.0, maximum=100.0),
          "% below which a plant needs water"),
    Param("watering_ms", ActionInterfaceNodeConfig.watering_ms, Int(minimum=0), "the water pin's on-time"),
    Param("move_timeout", ActionInterfaceNodeConfig.move_timeout, POSITIVE_SECONDS, "s for one move"),
    Param("command_timeout", ActionInterfaceNodeConfig.command_timeout, POSITIVE_SECONDS, "s for any other command"),
) + STORE

__all__ = ["ActionInterfaceNodeConfig", "FARMBOT_ACTION_INTERFACE", "MQTT_CLIENT", "MqttClientConfig"]
