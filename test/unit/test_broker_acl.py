"""The farm's broker admits only the farm's parties (issue 22 item 3): per-run passwords and an
ACL in the spirit of FarmBot's broker. Anonymous and wrong logins are refused; a party cannot
publish on another's topics, so a forged rpc_ok (even one with the label of a request in flight)
never reaches the client, and an outside move_absolute never reaches the device."""
import json
import threading
import time

import paho.mqtt.client as mqtt
import pytest

from farmbot_rosplan.errors import DeviceError
from farmbot_rosplan.farmbot import celery
from farmbot_rosplan.farmbot.account import AccountError, SecretSocket, broker_login
from farmbot_rosplan.farmbot.client import BrokerConfig, FarmbotClient
from farmbot_rosplan.farmbot.constants import CLIENT_ROLE, DEVICE_ROLE, VIEW_ROLE
from farmbot_rosplan.sim.broker import MosquittoBroker, farm_acl, farm_users
from farmbot_rosplan.sim.config import SimConfig
from farmbot_rosplan.sim.device import SimulatedFarmbot
from farmbot_rosplan.sim.garden_topic import read_garden


@pytest.fixture(scope="module")
def farm():
    users = farm_users()
    broker = MosquittoBroker(users=users, acl=farm_acl()).start()
    sim = SimulatedFarmbot(SimConfig(device="device_3", time_scale=1.0), "127.0.0.1", broker.port,
                           DEVICE_ROLE, users[DEVICE_ROLE]).start()
    client = FarmbotClient(BrokerConfig(port=broker.port, device="device_3", username=CLIENT_ROLE,
                                        password=users[CLIENT_ROLE]), request_timeout=30).connect(timeout=30)
    yield broker, users, sim, client
    client.close()
    sim.stop()
    broker.stop()


def _paho(broker, username=None, password=None):
    """A raw client; returns (client, connect result code)."""
    c = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2)
    result = {}
    done = threading.Event()

    def on_connect(_c, _u, _f, rc, _p=None):
        result["rc"] = rc
        done.set()
    c.on_connect = on_connect
    if username is not None:
        c.username_pw_set(username, password)
    c.connect("127.0.0.1", broker.port)
    c.loop_start()
    assert done.wait(10)
    return c, result["rc"]


def test_anonymous_and_wrong_logins_are_refused(farm):
    broker, users, _, _ = farm
    for login in ((None, None), (CLIENT_ROLE, "guess"), ("device_3", users[DEVICE_ROLE])):
        c, rc = _paho(broker, *login)
        c.loop_stop()
        assert rc.is_failure, login
    with pytest.raises(DeviceError, match="refused the login"):
        FarmbotClient(BrokerConfig(port=broker.port, device="device_3")).connect(timeout=5)


def test_a_forged_rpc_ok_with_the_label_of_a_request_in_flight_is_ignored(farm):
    broker, users, sim, client = farm
    # the strongest outsider the ACL leaves: a logged-in party that is not the device
    forgers = [_paho(broker, role, users[role])[0] for role in (CLIENT_ROLE, VIEW_ROLE)]
    try:
        pending = client.submit(celery.wait(1500), timeout=10)
        time.sleep(0.1)
        for f in forgers:
            f.publish("bot/device_3/from_device", json.dumps(celery.rpc_ok(pending.label)))
        time.sleep(0.6)
        assert not pending.done()                        # not taken: only the device publishes there
        assert pending.wait().ok                         # the device's own reply, after the wait
    finally:
        for f in forgers:
            f.loop_stop()
            f.disconnect()


def test_an_outside_command_does_not_reach_the_device(farm):
    broker, users, sim, client = farm
    before = client.position()
    viewer, _ = _paho(broker, VIEW_ROLE, users[VIEW_ROLE])
    try:
        viewer.publish("bot/device_3/from_clients", json.dumps(celery.rpc_request(celery.move_absolute(300, 90, 0))))
        time.sleep(1.0)
    finally:
        viewer.loop_stop()
        viewer.disconnect()
    assert client.position() == before
    client.move_absolute(10, 20, 0)                      # the client's own command is carried out
    assert client.position() == (10.0, 20.0, 0.0)


def test_the_client_may_ask_for_the_simulated_garden_and_the_view_may_not(farm):
    broker, users, sim, client = farm
    config = BrokerConfig(port=broker.port, device="device_3", username=CLIENT_ROLE, password=users[CLIENT_ROLE])
    assert read_garden(config)["plants"] == []
    viewer = BrokerConfig(port=broker.port, device="device_3", username=VIEW_ROLE, password=users[VIEW_ROLE])
    with pytest.raises(DeviceError):
        read_garden(viewer, timeout=1.0)


def test_the_roles_passwords_are_read_from_the_secret_socket_only():
    users = farm_users()
    assert set(users) == {DEVICE_ROLE, CLIENT_ROLE, VIEW_ROLE} and len(set(users.values())) == 3
    with SecretSocket(json.dumps(users).encode()) as secret:
        assert broker_login(secret.path, CLIENT_ROLE) == (CLIENT_ROLE, users[CLIENT_ROLE])
        with pytest.raises(AccountError) as err:
            broker_login(secret.path, "nobody")
        assert all(p not in str(err.value) for p in users.values())
        assert all(p not in repr(secret) for p in users.values())
    with pytest.raises(AccountError, match="cannot read the broker's credentials"):
        broker_login(secret.path, CLIENT_ROLE)            # closed: gone with the run
