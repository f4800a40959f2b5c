"""Reading the simulated garden over MQTT: ``read_garden(BrokerConfig(...))``.

The simulated FarmBot's status carries only the garden's counts (``sim.plants_count``,
``sim.weeds_count``), as a real FarmBot's status carries no plants at all. Who wants the
plants themselves (a test, a benchmark) asks for them: a message on
``bot/<device>/sim_garden_get/<id>`` is answered on ``bot/<device>/sim_garden/<id>`` with
``{"clock", "plants": [{"id", "x", "y", "moisture", "weeds_count"}, ...], "plants_count",
"weeds_count"}`` (``SimulatedFarmbot.garden_view``).
"""
from __future__ import annotations

import json
import threading
import uuid

import paho.mqtt.client as mqtt

from farmbot_rosplan.errors import DeviceError
from farmbot_rosplan.farmbot.constants import bot_topic
from farmbot_rosplan.sim.device import GARDEN, GARDEN_GET

__all__ = ["read_garden"]


def read_garden(config, timeout: float = 15.0) -> dict:
    """The simulated garden of ``config.device`` (a ``farmbot.client.BrokerConfig``), asked
    for over its own connection. DeviceError when the broker or the device does not answer."""
    topic, token = bot_topic(config.device), uuid.uuid4().hex[:12]
    subscribed, answered, box = threading.Event(), threading.Event(), {}
    client = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2, client_id=f"garden-{token}")
    if config.username is not None:
        client.username_pw_set(config.username, config.password)
    if config.tls:
        client.tls_set()

    def on_connect(c, _u, _f, reason_code, _p=None):
        if not reason_code.is_failure:
            c.subscribe(f"{topic}/{GARDEN}/{token}")

    def on_message(_c, _u, msg):
        box["payload"] = msg.payload
        answered.set()

    client.on_connect = on_connect
    client.on_subscribe = lambda *_a: subscribed.set()
    client.on_message = on_message
    try:
        client.connect(config.host, config.port, keepalive=30)
    except OSError as err:
        raise DeviceError(f"simulated garden of {config.device}: no broker at {config.host}:{config.port}: "
                          f"{err}") from None
    client.loop_start()
    try:
        if not subscribed.wait(timeout):
            raise DeviceError(f"simulated garden of {config.device}: the broker at {config.host}:{config.port} "
                              f"did not subscribe us within {timeout:g} s")
        client.publish(f"{topic}/{GARDEN_GET}/{token}", b"")
        if not answered.wait(timeout):
            raise DeviceError(f"simulated garden of {config.device}: no answer on {topic}/{GARDEN}/{token} "
                              f"within {timeout:g} s (not a simulated FarmBot?)")
    finally:
        client.disconnect()
        client.loop_stop()
    try:
        return json.loads(box["payload"])
    except ValueError as err:
        raise DeviceError(f"simulated garden of {config.device}: not JSON: {err}") from None
