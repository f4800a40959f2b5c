"""The farm_view node's ``~`` parameters: its table (name, default, parser) and the frozen config
it is read into with ``ros.params.node_config``. The device's broker is read as the action
interface reads it (``farmbot.node_params.MQTT_CLIENT``); the drawing's moisture threshold and
weed radius default to the action interface's (``FarmbotActionConfig``), the garden to
``paths.DEFAULT_GARDEN``."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

from farmbot_rosplan.farmbot.action_interface import FarmbotActionConfig
from farmbot_rosplan.farmbot.node_params import MQTT_CLIENT, MqttClientConfig
from farmbot_rosplan.names import KNOWLEDGE_BASE_NODE
from farmbot_rosplan.params import PORT, POSITIVE_SECONDS, TEXT, Float, Param
from farmbot_rosplan.paths import DEFAULT_GARDEN

_D = FarmbotActionConfig()


@dataclass(frozen=True)
class FarmViewConfig:
    host: str = "127.0.0.1"
    port: int = 8080
    garden: str = DEFAULT_GARDEN
    moisture_threshold: float = _D.moisture_threshold
    weed_match_radius: float = _D.weed_match_radius
    kb_poll_interval: float = 1.0
    knowledge_base: str = KNOWLEDGE_BASE_NODE
    app_state_topic: str = "app_controller/state"
    route_before_topic: str = ""
    device: str = MqttClientConfig.device
    sim: bool = MqttClientConfig.sim
    mqtt_host: str = MqttClientConfig.mqtt_host
    mqtt_port: int = MqttClientConfig.mqtt_port
    broker_port_param: str = MqttClientConfig.broker_port_param
    mqtt_username: str = MqttClientConfig.mqtt_username

    @property
    def mqtt(self) -> MqttClientConfig:
        return MqttClientConfig(self.device, self.sim, self.mqtt_host, self.mqtt_port, self.broker_port_param,
                                self.mqtt_username)


FARM_VIEW: Tuple[Param, ...] = (
    Param("host", FarmViewConfig.host, TEXT, "where the page is served"),
    Param("port", FarmViewConfig.port, PORT, "0 = a free port (a busy one falls back to a free one)"),
    Param("garden", FarmViewConfig.garden, TEXT, "the garden drawn"),
    Param("moisture_threshold", FarmViewConfig.moisture_threshold, Float(minimum=0.0, maximum=100.0), "%"),
    Param("weed_match_radius", FarmViewConfig.weed_match_radius, Float(minimum=0.0), "mm"),
    Param("kb_poll_interval", FarmViewConfig.kb_poll_interval, POSITIVE_SECONDS, "s between KB reads"),
    Param("knowledge_base", FarmViewConfig.knowledge_base, TEXT, "the KB node"),
    Param("app_state_topic", FarmViewConfig.app_state_topic, TEXT, ""),
    Param("route_before_topic", FarmViewConfig.route_before_topic, TEXT, "the plan's route before the optimiser"),
) + MQTT_CLIENT

__all__ = ["FARM_VIEW", "FarmViewConfig"]
