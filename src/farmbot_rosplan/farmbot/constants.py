"""Facts about the FarmBot that the client side and the simulator share.

Written once here: the action interface, the device sync, the farm view and the
simulated FarmBot all import them, so the two ends cannot drift apart.
"""
from __future__ import annotations

#: digital pins: the water valve and the vacuum pump (1 = on)
WATER_PIN, VACUUM_PIN = 8, 9
#: analog pin of the soil moisture sensor (0 .. ANALOG_MAX)
SOIL_PIN = 59
#: the tool verification pin: 0 = a tool is mounted, 1 = none
TOOL_PIN = 63
#: full scale of an analog reading
ANALOG_MAX = 1023
#: the thesis's watering (the cost and classical domains' water_plant): the valve open this long
THESIS_WATERING_MS = 2000
#: a watering nozzle's flow when the garden's tool names no flow_rate_ml_per_s: the thesis's watering,
#: 2 s for 100 ml (+10 % of the default soil at 10 ml per %; sim MoistureModel), is 50 ml/s
DEFAULT_FLOW_RATE_ML_PER_S = 50.0
#: FarmBot OS's dispense refuses more than this in one call (priv/lua/dispense.lua: 10 L)
MAX_DISPENSE_ML = 10_000.0
#: the broker's MQTT ports: plain, and TLS (a FarmBot account's broker)
MQTT_PORT, MQTT_TLS_PORT = 1883, 8883

#: FarmBot OS's refusals while emergency-stopped: the move that the lock interrupts, and
#: any later move or pin write (the simulator answers with the same texts)
EMERGENCY_LOCKED = 'Movement failed. "Emergency locked"'
DEVICE_LOCKED = 'Movement failed. "Device is locked."'
#: the phrases that mark a reply as one of the two refusals above
LOCKED_PHRASES = ("Emergency locked", "Device is locked")


def bot_topic(device: str) -> str:
    """A device's MQTT topic prefix, ``bot/<device>``: under it ``from_clients`` (requests),
    ``from_device`` (replies), ``status``, ``logs`` and ``ping/<ts>`` / ``pong/<ts>``."""
    return f"bot/{device}"


def moisture_to_analog(moisture: float) -> int:
    """Soil moisture in % (clamped to 0-100) as the sensor reads it: ``round(moisture / 100 * ANALOG_MAX)``."""
    return int(round(max(0.0, min(100.0, moisture)) / 100.0 * ANALOG_MAX))


def analog_to_moisture(value: float) -> float:
    """A soil sensor reading back in % (the inverse of ``moisture_to_analog``)."""
    return float(value) * 100.0 / ANALOG_MAX


#: The private broker's parties (sim/broker.py farm_acl): the simulated FarmBot alone publishes
#: from_device, status and logs; the action interface (and a test acting as the user) alone
#: publishes from_clients; the farm view only reads.
DEVICE_ROLE, CLIENT_ROLE, VIEW_ROLE = "farmbot_device", "farmbot_client", "farmbot_view"
BROKER_ROLES = (DEVICE_ROLE, CLIENT_ROLE, VIEW_ROLE)
