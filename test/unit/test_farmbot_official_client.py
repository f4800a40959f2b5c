"""The official FarmBot Python client (PyPI ``farmbot`` 2.x, on paho) drives the
simulated device exactly as it drives a real one: move, write_pin, read_pin,
e_stop, unlock.

Pointing it at a local broker without the web API: ``set_token`` takes the
token dict the web API would return (only ``unencoded.bot``, ``unencoded.mqtt``
and ``encoded`` are used by the broker code). farmbot 2.2.0's
``BrokerConnect.connect()`` hard-codes port 1883 and every component
(movements, peripherals, info, ...) owns its own ``BrokerConnect`` that
connects lazily ``if self.client is None``. So each of those gets a paho client
made the way ``connect()`` makes it (same class, same login) but connected to
our broker's free port; everything else -- message wrapping, labels,
listening, reply matching -- is the library's own code, unchanged.
"""
import math
import warnings

import paho.mqtt.client as mqtt
import pytest

import farmbot
from farmbot.functions.broker import BrokerConnect

from farmbot_rosplan.sim.broker import MosquittoBroker  # noqa: E402
from farmbot_rosplan.sim.config import SimConfig  # noqa: E402
from farmbot_rosplan.sim.device import SimulatedFarmbot  # noqa: E402

DEVICE = "device_42"


def broker_connections(obj, seen=None):
    """Every BrokerConnect reachable from the Farmbot object."""
    seen = set() if seen is None else seen
    if id(obj) in seen:
        return []
    seen.add(id(obj))
    if isinstance(obj, BrokerConnect):
        return [obj]
    found = []
    for value in getattr(obj, "__dict__", {}).values():
        if type(value).__module__.startswith("farmbot"):
            found += broker_connections(value, seen)
    return found


@pytest.fixture
def bot():
    with MosquittoBroker() as broker:
        sim = SimulatedFarmbot(SimConfig(device=DEVICE, time_scale=math.inf), port=broker.port).start()
        fb = farmbot.Farmbot()
        fb.set_verbosity(0)
        token = {"token": {"unencoded": {"bot": DEVICE, "mqtt": "127.0.0.1", "mqtt_ws": "ws://127.0.0.1/ws"},
                           "encoded": "local-test-token"}}
        fb.set_token(token)
        clients = []
        for conn in broker_connections(fb):
            with warnings.catch_warnings():  # paho's default (v1) callback API, as the library uses
                warnings.simplefilter("ignore", DeprecationWarning)
                c = mqtt.Client()            # as BrokerConnect.connect() builds it
            c.username_pw_set(username=DEVICE, password=token["token"]["encoded"])
            c.connect("127.0.0.1", port=broker.port, keepalive=60)
            conn.client = c
            clients.append(c)
        assert len(clients) >= 4
        try:
            yield fb, sim
        finally:
            for c in clients:
                c.loop_stop()
                c.disconnect()
            sim.stop()


@pytest.mark.filterwarnings("ignore:Callback API version 1 is deprecated")
def test_official_client_move_pins_estop_unlock(bot):
    fb, sim = bot
    fb.move(100, 200, -50)
    assert fb.state.error is None
    assert sim.position == (100.0, 200.0, -50.0)

    fb.write_pin(7, 1)
    assert fb.state.error is None
    assert sim.pin(7) == 1.0

    fb.read_pin(63)
    assert fb.state.error is None
    status = fb.read_status()
    assert status["pins"]["63"]["value"] == 1.0          # no tool mounted
    assert status["location_data"]["position"] == {"x": 100.0, "y": 200.0, "z": -50.0}

    fb.e_stop()
    assert fb.state.error is None
    assert sim.locked
    assert fb.read_status()["informational_settings"]["locked"] is True
    fb.move(300, 300, 0)
    assert fb.state.error == "RPC error response received."
    assert sim.position == (100.0, 200.0, -50.0)

    fb.unlock()
    assert fb.state.error is None
    assert not sim.locked
    fb.move(300, 300, 0)
    assert fb.state.error is None
    assert sim.position == (300.0, 300.0, 0.0)
