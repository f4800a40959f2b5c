"""Logging in to a farm.launch's private broker from a test (issue 22 item 3): the broker admits
only the farm's parties, with per-run passwords served on the socket named by its
``/mqtt_broker/credentials`` parameter. A test that commands the device logs in as the client.

A helper module, not a test (test/conftest.py puts this directory on sys.path)."""
import time
import xmlrpc.client

from farmbot_rosplan.farmbot.account import broker_login
from farmbot_rosplan.farmbot.client import BrokerConfig
from farmbot_rosplan.farmbot.constants import CLIENT_ROLE


def credentials_path(master_uri: str, timeout: float = 60.0) -> str:
    """The broker's ~credentials (set before its ~port), read from the master over XML-RPC."""
    master = xmlrpc.client.ServerProxy(master_uri)
    deadline = time.monotonic() + timeout
    while True:
        try:
            code, _, value = master.getParam("/farm_broker_test", "/mqtt_broker/credentials")
            if code == 1 and value:
                return value
        except OSError:
            pass
        assert time.monotonic() < deadline, f"no /mqtt_broker/credentials on {master_uri} within {timeout:g} s"
        time.sleep(0.2)


def client_config(master_uri: str, port: int, device: str = "device_1", role: str = CLIENT_ROLE) -> BrokerConfig:
    username, password = broker_login(credentials_path(master_uri), role)
    return BrokerConfig(port=port, device=device, username=username, password=password)
