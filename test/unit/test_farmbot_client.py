"""FarmbotClient and CeleryScript encoding: envelopes, label matching amid
replies to other clients, timeouts on a silent device, read_pin from the log,
login refused, and the web-API token login against a local HTTP server."""
import base64
import http.server
import json
import threading
import time
import uuid

import paho.mqtt.client as mqtt
import pytest

from farmbot_rosplan.errors import DeviceError, InputError
from farmbot_rosplan.farmbot import celery
from farmbot_rosplan.farmbot.account import (AccountError, Credentials, credentials_from_env, fetch_token, login,
                                             token_from_jwt)
from farmbot_rosplan.farmbot.client import BrokerConfig, FarmbotClient
from farmbot_rosplan.sim.broker import MosquittoBroker


# --- encoding ----------------------------------------------------------------------
def test_rpc_request_envelope():
    req = celery.rpc_request(celery.move_absolute(100, 200, -50))
    assert req["kind"] == "rpc_request"
    assert req["args"]["priority"] == 600
    assert uuid.UUID(req["args"]["label"]).version == 4
    assert req["body"] == [{"kind": "move_absolute", "args": {
        "location": {"kind": "coordinate", "args": {"x": 100.0, "y": 200.0, "z": -50.0}},
        "offset": {"kind": "coordinate", "args": {"x": 0.0, "y": 0.0, "z": 0.0}}, "speed": 100}}]
    assert json.loads(json.dumps(req)) == req
    assert celery.rpc_request(celery.wait(1), label="x")["args"]["label"] == "x"
    with pytest.raises(ValueError):
        celery.rpc_request()


def test_command_builders_match_the_reference_wire_format():
    assert celery.write_pin(8, 1) == {"kind": "write_pin", "args": {"pin_number": 8, "pin_value": 1, "pin_mode": 0}}
    assert celery.read_pin(59, celery.ANALOG, "soil") == {
        "kind": "read_pin", "args": {"pin_number": 59, "label": "soil", "pin_mode": 1}}
    assert celery.find_home() == {"kind": "find_home", "args": {"axis": "all", "speed": 100}}
    assert celery.wait(1000) == {"kind": "wait", "args": {"milliseconds": 1000}}
    assert celery.mount_tool("Watering Nozzle") == {"kind": "lua", "args": {"lua": 'mount_tool("Watering Nozzle")'}}
    assert celery.dismount_tool() == {"kind": "lua", "args": {"lua": "dismount_tool()"}}
    assert celery.plant_detection() == {"kind": "execute_script", "args": {"label": "plant-detection"}}
    assert celery.take_photo() == {"kind": "take_photo", "args": {}}
    assert celery.read_status() == {"kind": "read_status", "args": {}}
    assert celery.emergency_lock() == {"kind": "emergency_lock", "args": {}}
    assert celery.emergency_unlock() == {"kind": "emergency_unlock", "args": {}}
    m = celery.move(x=1, dz=-2, speed=50, safe_z=True)
    kinds = [i["kind"] for i in m["body"]]
    assert kinds == ["axis_overwrite", "axis_addition"] + ["speed_overwrite"] * 3 + ["safe_z"]
    with pytest.raises(InputError):
        celery.move_absolute(0, 0, 0, speed=0)


def test_parse_reply():
    assert celery.parse_reply(json.dumps(celery.rpc_ok("a")).encode()) == celery.Reply("a", True)
    err = celery.parse_reply(json.dumps(celery.rpc_error("b", 'Movement failed. "Device is locked."')).encode())
    assert err == celery.Reply("b", False, 'Movement failed. "Device is locked."')
    assert celery.parse_reply(b"{bad") is None
    assert celery.parse_reply(json.dumps({"kind": "sync", "args": {}}).encode()) is None
    assert celery.parse_reply(json.dumps({"kind": "rpc_ok", "args": {}}).encode()) is None


# --- a scripted device on a real broker ------------------------------------------------
@pytest.fixture(scope="module")
def broker():
    b = MosquittoBroker().start()
    yield b
    b.stop()


class ScriptedDevice:
    """Answers each request with ``script(request) -> list of (topic suffix, payload)``."""

    def __init__(self, broker, script, device="device_7"):
        self.requests = []
        self.script = script
        self.device = device
        self.c = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2)
        ready = threading.Event()
        self.c.on_connect = lambda c, *a: (c.subscribe(f"bot/{device}/from_clients"), ready.set())
        self.c.on_message = self._on_message
        self.c.connect("127.0.0.1", broker.port)
        self.c.loop_start()
        assert ready.wait(30)
        time.sleep(0.2)

    def _on_message(self, _c, _u, msg):
        req = json.loads(msg.payload)
        self.requests.append(req)
        for suffix, payload in self.script(req):
            self.c.publish(f"bot/{self.device}/{suffix}", json.dumps(payload))

    def close(self):
        self.c.loop_stop()
        self.c.disconnect()


def connect(broker, device="device_7", timeout=30.0):
    return FarmbotClient(BrokerConfig(port=broker.port, device=device), request_timeout=timeout).connect()


def test_label_matching_amid_replies_to_other_clients(broker):
    def script(req):
        label = req["args"]["label"]
        return [("from_device", celery.rpc_error(str(uuid.uuid4()), "not yours")),
                ("from_device", {"kind": "sync", "args": {"label": "x"}}),
                ("from_device", celery.rpc_ok(str(uuid.uuid4()))),
                ("from_device", celery.rpc_ok(label))]

    dev = ScriptedDevice(broker, script)
    client = connect(broker)
    try:
        reply = client.request(celery.wait(0))
        assert reply.ok and reply.label == dev.requests[0]["args"]["label"]
    finally:
        client.close()
        dev.close()


def test_rpc_error_becomes_device_error_with_the_explanation(broker):
    dev = ScriptedDevice(broker, lambda r: [("from_device", celery.rpc_error(r["args"]["label"],
                                                                          'Movement failed. "Emergency locked"'))])
    client = connect(broker)
    try:
        with pytest.raises(DeviceError, match='refused move_absolute: Movement failed. "Emergency locked"'):
            client.move_absolute(1, 2, 3)
    finally:
        client.close()
        dev.close()


def test_timeout_on_a_silent_device(broker):
    dev = ScriptedDevice(broker, lambda r: [])
    client = connect(broker)
    try:
        with pytest.raises(DeviceError, match=r"sent no reply to find_home within 1 s \(label "):
            client.find_home(timeout=1.0)
        assert len(dev.requests) == 1          # sent once, not retried
    finally:
        client.close()
        dev.close()


def test_read_pin_takes_the_value_from_the_next_log_not_the_stale_status(broker):
    def script(req):
        label = req["args"]["label"]
        if req["body"][0]["kind"] == "read_pin":
            return [("logs", {"message": "Pin 59 is 700 (analog)", "type": "info", "meta": {}}),
                    ("from_device", celery.rpc_ok(label))]
        return [("status", {"pins": {"59": {"mode": 1, "value": 3.0}}}), ("from_device", celery.rpc_ok(label))]

    dev = ScriptedDevice(broker, script)
    client = connect(broker)
    try:
        client.read_status()
        assert client.pin_value(59) == 3.0                      # the cached, stale value
        assert client.read_pin(59, celery.ANALOG) == 700.0      # the fresh one
    finally:
        client.close()
        dev.close()


def test_not_connected_and_refused_login_are_device_errors():
    with MosquittoBroker(users={"device_7": "s3cret-pass"}) as secured:
        bad = FarmbotClient(BrokerConfig(port=secured.port, device="device_7", username="device_7",
                                         password="wrong-pass"))
        with pytest.raises(DeviceError, match="could not connect") as err:
            bad.connect(timeout=5)
        assert "wrong-pass" not in str(err.value) and "wrong-pass" not in repr(bad)
        good = FarmbotClient(BrokerConfig(port=secured.port, device="device_7", username="device_7",
                                          password="s3cret-pass")).connect(timeout=30)
        assert good.connected
        good.close()
    idle = FarmbotClient(BrokerConfig(port=1, device="device_7"))
    with pytest.raises(DeviceError, match="not connected"):
        idle.submit(celery.wait(0))


# --- the web API (a local HTTP server, never my.farm.bot) ---------------------------------
def _jwt(claims):
    enc = lambda d: base64.urlsafe_b64encode(json.dumps(d).encode()).rstrip(b"=").decode()
    return f"{enc({'alg': 'RS256'})}.{enc(claims)}.signature"


@pytest.fixture
def web_api():
    seen = []
    claims = {"bot": "device_456", "mqtt": "mqtt.example.test", "mqtt_ws": "wss://mqtt.example.test/ws/mqtt",
              "exp": 1900000000}

    class Handler(http.server.BaseHTTPRequestHandler):
        def do_POST(self):
            body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
            seen.append((self.path, body))
            user = body.get("user", {})
            if self.path == "/api/tokens" and user == {"email": "me@example.test", "password": "hunter22"}:
                data = json.dumps({"token": {"unencoded": claims, "encoded": _jwt(claims)}}).encode()
                self.send_response(200)
            else:
                data = json.dumps({"auth": "Bad email or password."}).encode()
                self.send_response(422)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

        def log_message(self, *a):
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}", seen
    server.shutdown()
    server.server_close()


def test_token_login_and_broker_config(web_api):
    url, seen = web_api
    token = fetch_token("me@example.test", "hunter22", server=url)
    assert seen == [("/api/tokens", {"user": {"email": "me@example.test", "password": "hunter22"}})]
    assert (token.bot, token.mqtt, token.expires) == ("device_456", "mqtt.example.test", 1900000000)
    cfg = BrokerConfig.from_token(token)
    assert (cfg.host, cfg.port, cfg.tls, cfg.device, cfg.username) == ("mqtt.example.test", 8883, True,
                                                                       "device_456", "device_456")
    assert cfg.password == token.encoded
    assert token.encoded not in repr(cfg) and token.encoded not in repr(token)
    plain = BrokerConfig.from_token(token_from_jwt(_jwt({"bot": "device_9", "mqtt": "h", "mqtt_ws": "ws://h"})))
    assert (plain.port, plain.tls) == (1883, False)


def test_bad_login_says_so_without_the_password(web_api):
    url, _ = web_api
    with pytest.raises(AccountError, match="HTTP 422") as err:
        fetch_token("me@example.test", "wrong-hunter", server=url)
    assert "wrong-hunter" not in str(err.value)
    with pytest.raises(AccountError, match="cannot reach"):
        fetch_token("me@example.test", "x", server="http://127.0.0.1:1", timeout=5)


def test_credentials_from_the_environment(tmp_path, web_api):
    url, _ = web_api
    env = {"FARMBOT_EMAIL": "me@example.test", "FARMBOT_PASSWORD": "hunter22", "FARMBOT_SERVER": url}
    creds = credentials_from_env(env)
    assert "hunter22" not in repr(creds)
    assert login(creds).bot == "device_456"
    jwt = _jwt({"bot": "device_3", "mqtt": "broker.test"})
    assert login(credentials_from_env({"FARMBOT_TOKEN": jwt})).bot == "device_3"
    f = tmp_path / "farmbot.json"
    f.write_text(json.dumps({"email": "me@example.test", "password": "hunter22", "server": url}))
    assert login(credentials_from_env({"FARMBOT_CREDENTIALS": str(f)})).mqtt == "mqtt.example.test"
    with pytest.raises(AccountError, match="no FarmBot credentials"):
        credentials_from_env({})
    f.write_text("[]")
    with pytest.raises(AccountError, match="expected a JSON object"):
        credentials_from_env({"FARMBOT_CREDENTIALS": str(f)})
    assert isinstance(creds, Credentials)


def test_one_connection_survives_a_broker_restart(tmp_path):
    """paho reconnects with back-off on the same client; pending requests fail
    at once when the connection drops (QoS 0 replies would be lost)."""
    first = MosquittoBroker().start()
    port = first.port
    dev = ScriptedDevice(first, lambda r: [])              # silent: the request stays pending
    client = FarmbotClient(BrokerConfig(port=port, device="device_7"), reconnect_min=1,
                           reconnect_max=2).connect(timeout=30)
    try:
        pending = client.submit(celery.wait(0), timeout=120)
        dev.close()
        first.stop()
        with pytest.raises(DeviceError, match="connection to the broker lost"):
            pending.wait()
        second = MosquittoBroker(port=port).start()
        try:
            answering = ScriptedDevice(second, lambda r: [("from_device", celery.rpc_ok(r["args"]["label"]))])
            deadline = time.monotonic() + 60
            while not client.connected:
                assert time.monotonic() < deadline, "the client did not reconnect"
                time.sleep(0.1)
            time.sleep(0.3)  # let the re-subscription reach the new broker
            assert client.request(celery.wait(0), timeout=30).ok
            answering.close()
        finally:
            second.stop()
    finally:
        client.close()


def test_credentials_file_inside_the_repository_is_refused():
    from farmbot_rosplan.paths import PACKAGE_ROOT
    with pytest.raises(AccountError, match="outside the repository"):
        credentials_from_env({"FARMBOT_CREDENTIALS": str(PACKAGE_ROOT / "farmbot.json")})


# --- malformed device traffic (issue 12, severe 1) -----------------------------------------
#: Shapes that once killed paho's network thread or could: body not a list, items
#: not objects, args not objects, messages not strings, deep nesting, not UTF-8.
MALFORMED_REPLIES = [
    {"kind": "rpc_error", "args": {"label": "x"}, "body": 5},
    {"kind": "rpc_error", "args": {"label": "x"}, "body": [{"args": [1]}]},
    {"kind": "rpc_error", "args": {"label": "x"}, "body": [{"args": {"message": {"a": 1}}}, 7, None, "s"]},
    {"kind": "rpc_error", "args": {"label": "x"}, "body": {"kind": "explanation"}},
    {"kind": "rpc_error", "args": {"label": "x"}, "body": "text"},
    {"kind": "rpc_error", "args": ["label", "x"]},
    {"kind": "rpc_error", "args": "x"},
    {"kind": "rpc_ok", "args": {"label": 5}},
    {"kind": "rpc_ok", "args": {"label": ""}},
    {"kind": "rpc_ok"},
    {"kind": ["rpc_ok"], "args": {"label": "x"}},
    {"kind": {"a": 1}},
    [1, 2, 3], "rpc_ok", 5, None, True, 1e400,
]
MALFORMED_PAYLOADS = [json.dumps(m).encode() for m in MALFORMED_REPLIES] + [
    b"", b"{", b"\xff\xfe\x00garbage", b"[" * 100000 + b"]" * 100000, b"NaN", b"{\"kind\": \"rpc_error\"" + b" " * 10]


@pytest.mark.parametrize("payload", MALFORMED_PAYLOADS, ids=range(len(MALFORMED_PAYLOADS)))
def test_parse_reply_never_raises(payload):
    reply = celery.parse_reply(payload)
    assert reply is None or (isinstance(reply.label, str) and isinstance(reply.message, str))


def test_rpc_error_of_any_body_shape_is_a_refusal_with_a_reason():
    for body in (5, [{"args": [1]}], "text", {"kind": "explanation"}, [None, 7]):
        msg = {"kind": "rpc_error", "args": {"label": "L"}, "body": body}
        assert celery.parse_reply(json.dumps(msg).encode()) == celery.Reply("L", False,
                                                                          "rpc_error without explanation")
    huge = celery.rpc_error("L", "m" * 1_000_000)
    assert len(celery.parse_reply(json.dumps(huge).encode()).message) < 300


def test_a_reply_with_body_5_to_a_request_in_flight_is_a_refusal(broker):
    dev = ScriptedDevice(broker, lambda r: [("from_device", {"kind": "rpc_error",
                                                             "args": {"label": r["args"]["label"]}, "body": 5})])
    client = connect(broker, timeout=10)
    try:
        with pytest.raises(DeviceError, match="refused wait: rpc_error without explanation"):
            client.wait(0)
        with pytest.raises(DeviceError, match="rpc_error without explanation"):
            client.wait(0)        # the client still hears replies
        assert client._client._thread.is_alive()
    finally:
        client.close()
        dev.close()


def test_garbage_on_every_topic_is_dropped_and_the_client_still_moves(broker, caplog):
    """Every malformed shape on every topic the client hears; its paho thread
    lives on, the warnings are rate-limited, and a real move then completes."""
    from farmbot_rosplan.sim.config import SimConfig
    from farmbot_rosplan.sim.device import SimulatedFarmbot
    device = "device_garbage"
    sim = SimulatedFarmbot(SimConfig(device=device, time_scale=float("inf")), port=broker.port)
    sim.start()
    client = FarmbotClient(BrokerConfig(port=broker.port, device=device), request_timeout=30).connect()
    raw = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2)
    raw.connect("127.0.0.1", broker.port)
    raw.loop_start()
    try:
        caplog.clear()
        sent = 0
        for suffix in ("from_device", "status", "logs", "pong/1", "pong/" + "p" * 5000):
            for payload in MALFORMED_PAYLOADS:
                raw.publish(f"bot/{device}/{suffix}", payload, qos=1).wait_for_publish(10)
                sent += 1
        for _ in range(300):      # a flood: 10,000 would be the same, only slower
            raw.publish(f"bot/{device}/from_device", b"{", qos=1)
        raw.publish(f"bot/{device}/from_device", b"[", qos=1).wait_for_publish(10)
        # wait until the client has taken them all: its drop count stops rising (not every bad
        # shape is counted as a drop, so there is no exact total to wait for)
        deadline, last, still = time.monotonic() + 30, -1, 0
        while still < 10 and time.monotonic() < deadline:
            time.sleep(0.05)
            total = client._dropped.total
            still, last = (still + 1, last) if total == last else (0, total)
        assert client._dropped.total >= 300, client._dropped.total
        assert client._client._thread.is_alive(), "paho's network thread died"
        client.move_absolute(300, 400, -20)
        assert sim.position == (300.0, 400.0, -20.0)
        assert client.position() == (300.0, 400.0, -20.0)
        lines = [r for r in caplog.records if "dropped" in r.getMessage()]
        assert 1 <= len(lines) <= 10, f"{len(lines)} warning lines for {sent + 300} bad messages"
        assert all(len(r.getMessage()) < 1000 for r in lines)
    finally:
        raw.loop_stop()
        raw.disconnect()
        client.close()
        sim.stop()


def test_malformed_values_in_logs_and_status_are_not_taken(broker):
    """read_pin log lines without a number (meta a list, NaN), then a good one:
    the good value is read. A status pin value of NaN is no value. A position
    that is not a number is a DeviceError, not a TypeError."""
    def script(req):
        label = req["args"]["label"]
        if req["body"][0]["kind"] == "read_pin":
            return [("logs", {"message": "Pin 59 is ", "meta": ["pin_value"]}),
                    ("logs", {"message": "Pin 59 is many", "meta": "x"}),
                    ("logs", {"message": "Pin 59 is 7", "meta": {"pin_value": float("nan")}}),
                    ("logs", {"message": "Pin 59 is 512 (analog)", "meta": {}}),
                    ("from_device", celery.rpc_ok(label))]
        if req["body"][0]["kind"] == "read_status" and len(dev.requests) == 2:
            return [("status", {"pins": {"59": {"value": float("nan")}}, "sim": "x"}),
                    ("from_device", celery.rpc_ok(label))]
        return [("status", {"location_data": {"position": {"x": "a", "y": 1, "z": 2}}}),
                ("from_device", celery.rpc_ok(label))]

    dev = ScriptedDevice(broker, script)
    client = connect(broker, timeout=10)
    try:
        assert client.read_pin(59, celery.ANALOG) == 512.0
        client.read_status()
        assert client.pin_value(59) is None                     # NaN is no value
        with pytest.raises(DeviceError, match="without a valid location_data.position"):
            client.position()
    finally:
        client.close()
        dev.close()


# --- issue 12, item 14: the broker's hygiene ------------------------------------------------------
def test_the_broker_drops_root_and_no_password_reaches_a_command_line(monkeypatch):
    import os
    import subprocess
    seen = []
    real_run, real_popen = subprocess.run, subprocess.Popen

    def run(argv, *a, **k):
        seen.append(list(argv))
        return real_run(argv, *a, **k)

    class Popen(real_popen):
        def __init__(self, argv, *a, **k):
            seen.append(list(argv))
            super().__init__(argv, *a, **k)

    monkeypatch.setattr(subprocess, "run", run)
    monkeypatch.setattr(subprocess, "Popen", Popen)
    secret = "s3cret-in-argv-marker"
    with MosquittoBroker(users={"device_7": secret}) as secured:
        assert seen and not any(secret in arg for argv in seen for arg in argv), seen
        with open(f"/proc/{secured.pid}/status") as f:
            uid = [line.split()[1] for line in f if line.startswith("Uid:")][0]
        if os.geteuid() == 0:
            assert uid != "0", "mosquitto runs as root"
        with open(f"/proc/{secured.pid}/cmdline", "rb") as f:
            assert secret.encode() not in f.read()
        conf = [a for argv in seen for a in argv if a.endswith("mosquitto.conf")][0]
        passwd = os.path.join(os.path.dirname(conf), "passwd")
        assert secret not in open(passwd).read()                     # hashed, not plain text
        assert os.stat(passwd).st_mode & 0o077 == 0                  # and private
        monkeypatch.undo()
        good = FarmbotClient(BrokerConfig(port=secured.port, device="device_7", username="device_7",
                                          password=secret)).connect(timeout=30)
        assert good.connected
        good.close()
        bad = FarmbotClient(BrokerConfig(port=secured.port, device="device_7", username="device_7",
                                         password="wrong"))
        with pytest.raises(DeviceError, match="could not connect"):
            bad.connect(timeout=5)


# --- issue 12, item 4: credentials handed over outside the environment --------------------------
def test_the_credential_pipe_takes_secrets_out_of_the_environment_into_a_socket():
    import os
    import stat
    from farmbot_rosplan.farmbot.account import CredentialPipe, mqtt_password_from_env
    jwt = _jwt({"bot": "device_3", "mqtt": "broker.test"})
    environ = {"PATH": "/usr/bin", "FARMBOT_TOKEN": jwt, "FARMBOT_PASSWORD": "pw-marker",
               "FARMBOT_EMAIL": "me@example.test", "FARMBOT_MQTT_PASSWORD": "mqtt-marker"}
    with CredentialPipe(environ) as env:
        assert not {"FARMBOT_TOKEN", "FARMBOT_PASSWORD", "FARMBOT_EMAIL", "FARMBOT_MQTT_PASSWORD"} & set(env)
        assert not any("marker" in v or jwt in v for v in env.values())
        sock = env["FARMBOT_CREDENTIALS"]
        assert stat.S_ISSOCK(os.stat(sock).st_mode) and os.stat(os.path.dirname(sock)).st_mode & 0o077 == 0
        for _ in range(3):                  # every reader (a respawned node too) gets them
            assert login(credentials_from_env(env)).bot == "device_3"
        assert mqtt_password_from_env(env) == "mqtt-marker"
    assert not os.path.exists(os.path.dirname(sock))
    with CredentialPipe({"PATH": "/usr/bin"}) as env:     # nothing secret: nothing to hand over
        assert env == {"PATH": "/usr/bin"}
