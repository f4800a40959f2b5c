"""The simulated FarmBot on a real mosquitto (loopback, free port): the device's
rules (FIFO queue, e-stop, lock, silence), bounds, tools, sensors, weeds.

Most tests use the event clock (time scale inf): simulated time advances only
by the device's work, so nothing depends on the machine's speed. The e-stop
test needs a move in progress: it uses real time and a 20-s move, and waits
for the device to report it is busy before locking."""
import json
import math
import threading
import time

import paho.mqtt.client as mqtt
import pytest

from farmbot_rosplan.errors import DeviceError
from farmbot_rosplan.farmbot import celery
from farmbot_rosplan.farmbot.client import BrokerConfig, FarmbotClient
from farmbot_rosplan.sim.broker import MosquittoBroker
from farmbot_rosplan.sim.config import SimConfig
from farmbot_rosplan.sim.device import SimulatedFarmbot
from farmbot_rosplan.farmbot.constants import moisture_to_analog
from farmbot_rosplan.sim.garden_state import WeedModel
from farmbot_rosplan.sim.garden_topic import read_garden


@pytest.fixture(scope="module")
def broker():
    b = MosquittoBroker().start()
    yield b
    b.stop()


@pytest.fixture
def make(broker):
    started = []

    def _make(device="device_1", **config):
        sim = SimulatedFarmbot(SimConfig(device=device, **{"time_scale": math.inf, **config}), port=broker.port)
        sim.start()
        client = FarmbotClient(BrokerConfig(port=broker.port, device=device), request_timeout=30).connect()
        started.append((sim, client))
        return sim, client

    yield _make
    for sim, client in started:
        client.close()
        sim.stop()


def raw_client(broker, device="device_1"):
    got = []
    cond = threading.Condition()
    c = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2)

    def on_message(_c, _u, msg):
        with cond:
            got.append((msg.topic, json.loads(msg.payload)))
            cond.notify_all()

    c.on_message = on_message
    c.connect("127.0.0.1", broker.port)
    c.subscribe(f"bot/{device}/from_device")
    c.loop_start()
    time.sleep(0.2)  # let the subscription settle before publishing
    return c, got, cond


def test_move_absolute_answers_after_arrival_and_publishes_status(make):
    sim, client = make()
    client.move_absolute(1200, 3400, -100)
    assert sim.position == (1200.0, 3400.0, -100.0)
    assert client.position() == (1200.0, 3400.0, -100.0)
    tree = client.read_status()
    assert tree["location_data"]["position"] == {"x": 1200.0, "y": 3400.0, "z": -100.0}
    assert tree["informational_settings"]["locked"] is False
    expected = SimConfig().motion.duration((0, 0, 0), (1200, 3400, -100))
    assert tree["sim"]["clock"] == pytest.approx(expected, abs=0.01)
    assert tree["sim"]["time_scale"] == math.inf


def test_move_outside_the_bed_is_refused(make):
    sim, client = make(bed=(1800.0, 6000.0, 500.0))
    with pytest.raises(DeviceError, match="outside the bed"):
        client.move_absolute(2000, 0, 0)
    with pytest.raises(DeviceError, match="outside the bed"):
        client.move_absolute(0, 0, 50)
    assert sim.position == (0.0, 0.0, 0.0)
    client.move_absolute(1800, 6000, -500)       # the corners are inside


def test_hardware_work_is_fifo_each_with_its_own_reply(make):
    sim, client = make()
    first = client.submit(celery.move_absolute(1000, 0, 0))
    second = client.submit(celery.write_pin(7, 1))
    third = client.submit(celery.move_absolute(0, 2000, 0))
    for p in (first, second, third):
        assert p.wait().ok
    assert sim.position == (0.0, 2000.0, 0.0)
    assert sim.moves == 2
    assert sim.pin(7) == 1.0


def test_relative_move_and_official_move_kind(make):
    sim, client = make()
    client.request(celery.move(x=500, y=700, z=-50))
    client.request(celery.move(dx=100, dz=-10, speed=50))
    assert sim.position == (600.0, 700.0, -60.0)
    client.request(celery.move(x=10, safe_z=True))
    assert sim.position == (10.0, 700.0, -60.0)
    client.find_home()
    assert sim.position == (0.0, 0.0, 0.0)


def test_no_reply_to_unknown_kind_invalid_json_or_missing_label(make, broker):
    sim, client = make()
    raw, got, cond = raw_client(broker)
    try:
        topic = "bot/device_1/from_clients"
        raw.publish(topic, "{not json")
        raw.publish(topic, json.dumps({"kind": "rpc_request", "args": {"priority": 600},
                                       "body": [celery.read_status()]}))
        raw.publish(topic, json.dumps(celery.rpc_request({"kind": "dance", "args": {}}, label="dance")))
        # the device still works, and its next reply is the only one
        raw.publish(topic, json.dumps(celery.rpc_request(celery.wait(0), label="marker")))
        with cond:
            assert cond.wait_for(lambda: got, timeout=30)
        assert [m["args"]["label"] for _, m in got] == ["marker"]
    finally:
        raw.loop_stop()
        raw.disconnect()
    # the client turns the silence into a DeviceError after its timeout
    with pytest.raises(DeviceError, match="no reply to dance within"):
        client.request({"kind": "dance", "args": {}}, timeout=1.0)


def test_emergency_lock_fails_the_running_move_then_locks(make):
    sim, client = make(time_scale=1.0, status_interval=0.2)
    long_move = client.submit(celery.move_absolute(0, 3000, 0), timeout=120)   # about 20 s
    queued = client.submit(celery.move_absolute(100, 100, 0), timeout=120)
    deadline = time.monotonic() + 60
    while not ((client.status() or {}).get("informational_settings", {}).get("busy")):
        assert time.monotonic() < deadline, "the device never reported the move in progress"
        time.sleep(0.05)
    client.emergency_lock()                 # answered at once, ahead of the queue
    with pytest.raises(DeviceError, match='Movement failed. "Emergency locked"'):
        long_move.wait()
    with pytest.raises(DeviceError, match="Device is locked"):
        queued.wait()
    assert sim.locked
    stopped_at = sim.position
    assert 0 < stopped_at[1] < 3000
    # while locked: moves and pin writes fail at once; reading still works
    with pytest.raises(DeviceError, match="Device is locked"):
        client.move_absolute(0, 0, 0)
    with pytest.raises(DeviceError, match="Device is locked"):
        client.write_pin(8, 1)
    assert client.read_pin(63) == 1.0
    assert client.read_status()["informational_settings"]["locked"] is True
    client.emergency_unlock()
    assert not sim.locked
    client.move_absolute(stopped_at[0], stopped_at[1] + 10, 0, timeout=60)


def test_emergency_lock_turns_water_and_vacuum_off(make):
    sim, client = make()
    client.write_pin(8, 1)
    client.write_pin(9, 1)
    client.emergency_lock()
    assert sim.pin(8) == 0 and sim.pin(9) == 0
    client.emergency_unlock()


def test_tools_mount_through_pin_63(make):
    sim, client = make()
    assert client.read_pin(63) == 1.0
    client.mount_tool("Watering Nozzle")
    assert sim.mounted_tool == "Watering Nozzle"
    assert client.read_pin(63) == 0.0
    # pulled out of its slot (x 6 -> 106) at y 600
    assert sim.position == (106.0, 600.0, -340.0)
    # a second mount fails the Lua way: rpc_ok, an error log, pin 63 unchanged
    seq = client.log_seq
    client.mount_tool("Weeder")
    assert sim.mounted_tool == "Watering Nozzle"
    assert any("already mounted" in e["message"] for e in client.logs_since(seq))
    client.dismount_tool()
    assert sim.mounted_tool is None
    assert client.read_pin(63) == 1.0
    client.mount_tool("no such tool")
    assert client.read_pin(63) == 1.0
    with pytest.raises(DeviceError, match="Lua error"):
        client.request(celery.lua("os.exit()"))


def test_soil_sensor_reads_the_plant_below_and_watering_raises_it(make):
    sim, client = make(plants=((1000.0, 1000.0), (1500.0, 1000.0)))
    client.move_absolute(1000, 1000, -300)
    assert client.read_pin(59, celery.ANALOG) == 0          # no sensor mounted
    client.mount_tool("Soil Sensor")
    client.move_absolute(1000, 1000, -300)
    t = sim.sim_time()
    reading = client.read_pin(59, celery.ANALOG)
    moisture = 20.0 - 0.02 * t
    assert reading == moisture_to_analog(moisture)
    client.move_absolute(1250, 1000, -300)                   # between plants: not in soil near one
    assert client.read_pin(59, celery.ANALOG) == 0
    client.dismount_tool()
    client.mount_tool("Watering Nozzle")
    client.move_absolute(1500, 1000, -200)
    before = sim.state_tree()["sim"]["plants"][1]["moisture"]
    client.request(celery.write_pin(8, 1), celery.wait(2000), celery.write_pin(8, 0))
    after = sim.state_tree()["sim"]["plants"][1]
    assert after["moisture"] == pytest.approx(before + 10.0 - 0.02 * 2.0, abs=0.05)


def test_weeds_are_detected_as_points_and_pulled_by_the_weeder(make):
    sim, client = make(plants=((1000.0, 2000.0),), weeds=WeedModel(spawn_probability=1.0), seed=5,
                       soil_z=-300.0)
    client.wait(61_000)                          # three spawn rounds
    assert client.detect_weeds() == ()           # the camera is at home, far away
    client.move_absolute(1000, 2000, 0)
    weeds = client.detect_weeds()
    assert len(weeds) == 3
    assert all(math.hypot(w.x - 1000, w.y - 2000) <= 100 for w in weeds)
    tree = client.read_status()
    assert [p["x"] for p in tree["sim"]["detected_weeds"]] == [w.x for w in weeds]
    assert all(p["pointer_type"] == "Weed" for p in tree["sim"]["detected_weeds"])
    client.mount_tool("Weeder")
    target = weeds[0]
    client.move_absolute(target.x, target.y, -300)                 # at working height: pulls nothing
    before = {w["id"] for w in sim.state_tree()["sim"]["weeds"]}   # more grew while mounting
    assert target.id in before
    client.move_absolute(target.x, target.y, -320)                 # into the soil
    left = {w["id"] for w in sim.state_tree()["sim"]["weeds"]}
    assert target.id in before and left == before - {target.id}


def test_seeder_plants_a_seed_where_the_vacuum_is_released(make):
    sim, client = make()
    client.mount_tool("Seeder")
    client.move_absolute(6, 400, -340)          # the seed tray
    client.write_pin(9, 1)
    client.move_absolute(900, 1300, -300)
    client.write_pin(9, 0)
    plants = sim.state_tree()["sim"]["plants"]
    assert [(p["x"], p["y"]) for p in plants] == [(900.0, 1300.0)]
    # a seed released over the bin is thrown away
    client.move_absolute(6, 400, -340)
    client.write_pin(9, 1)
    client.move_absolute(6, 300, -340)
    client.write_pin(9, 0)
    tree = sim.state_tree()["sim"]
    assert len(tree["plants"]) == 1 and tree["seeds_in_bin"] == 1


def test_the_status_carries_the_gardens_counts_and_sim_garden_its_plants(make, broker):
    # issue 20: a status listing every plant (74 KB at 1,000) went out several times a request
    sim, client = make(plants=((1000.0, 1000.0), (1500.0, 1000.0)), weeds=WeedModel(spawn_probability=1.0))
    client.wait(21_000)                                   # one spawn round: a weed by each plant
    status = client.read_status()["sim"]
    assert "plants" not in status and "weeds" not in status
    assert (status["plants_count"], status["weeds_count"]) == (2, 2)
    garden = read_garden(BrokerConfig(port=broker.port, device="device_1"))
    assert [(p["x"], p["y"], p["weeds_count"]) for p in garden["plants"]] == [(1000.0, 1000.0, 1),
                                                                              (1500.0, 1000.0, 1)]
    assert garden["plants"] == sim.garden_view()["plants"]            # the clock stood still since
    assert garden["plants"][0]["moisture"] == pytest.approx(20.0 - 0.02 * garden["clock"], abs=1e-3)
    assert (garden["plants_count"], garden["weeds_count"]) == (2, 2)
    with pytest.raises(DeviceError, match="no answer"):
        read_garden(BrokerConfig(port=broker.port, device="device_nobody"), timeout=1.0)


def test_ping_pong_and_send_message(make):
    sim, client = make()
    assert client.ping(timeout=30) >= 0
    seq = client.log_seq
    client.send_message("hello from a test", "warn")
    deadline = time.monotonic() + 30
    while not any(e["message"] == "hello from a test" for e in client.logs_since(seq)):
        assert time.monotonic() < deadline
        time.sleep(0.05)


def test_replies_to_other_clients_are_ignored(make, broker):
    """Two clients share from_device; each gets only its own replies."""
    sim, client = make()
    other = FarmbotClient(BrokerConfig(port=broker.port), request_timeout=30).connect()
    try:
        ps = [c.submit(celery.move_absolute(100 * i, 0, 0)) for i in range(1, 6) for c in (client, other)]
        assert all(p.wait().ok for p in ps)
        assert sim.moves == 10
    finally:
        other.close()


def test_toggle_pin_home_and_take_photo(make):
    sim, client = make()
    client.request(celery.toggle_pin(7))
    assert sim.pin(7) == 1.0
    client.request(celery.toggle_pin(7))
    assert sim.pin(7) == 0.0
    client.move_absolute(500, 500, -100)
    client.request(celery.home())
    assert sim.position == (0.0, 0.0, 0.0)
    client.move_absolute(500, 500, -100)
    client.find_home(axis="z")
    assert sim.position == (500.0, 500.0, 0.0)
    t = sim.sim_time()
    client.take_photo()
    assert sim.sim_time() == pytest.approx(t + 2.0)


def test_simulated_clock_is_published(broker):
    got = []
    ready = threading.Event()
    c = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2)
    c.on_message = lambda _c, _u, msg: (got.append(json.loads(msg.payload)), ready.set())
    c.connect("127.0.0.1", broker.port)
    c.subscribe("bot/device_9/sim_clock")
    c.loop_start()
    sim = SimulatedFarmbot(SimConfig(device="device_9", time_scale=100.0, clock_interval=0.2), port=broker.port)
    sim.start()
    try:
        assert ready.wait(30)
        assert got[0]["time_scale"] == 100.0 and got[0]["sim_time"] >= 0
    finally:
        sim.stop()
        c.loop_stop()
        c.disconnect()


def test_cli_config_from_a_garden():
    from farmbot_rosplan.cli.farmbot_sim import build_config, parser
    cfg = build_config("scenarios", "posa,posb", mounted_tool="Weeder", time_scale=math.inf, seed=4)
    assert cfg.plants == ((1000.0, 450.0), (2000.0, 450.0))
    assert cfg.bed[:2] == (6000.0, 1800.0)
    assert cfg.tool("wateringnozzle").slot == (6.0, 600.0, -340.0)
    assert cfg.mounted_tool == "Weeder" and cfg.seed == 4
    assert len(build_config("small", "all").plants) == 15
    args = parser().parse_args(["--port", "1884", "--time-scale", "inf", "--device", "device_3"])
    assert (args.port, args.time_scale, args.device) == (1884, math.inf, "device_3")


def test_the_snapshot_shows_the_water_valve_open_and_the_ml_it_let_out_so_far(make):
    # issue 21: the valve's water reaches the soil only when it closes; the snapshot shows it meanwhile
    sim, client = make(plants=((1500.0, 1000.0),))
    assert sim.snapshot()["valve"] == {"open": False, "opened_at": None, "at": None, "ml_so_far": 0.0,
                                       "ml_total": 0.0}
    client.mount_tool("Watering Nozzle")
    client.move_absolute(1500, 1000, -200)
    client.write_pin(8, 1)
    opened = sim.sim_time()
    client.request(celery.wait(2000))
    valve = sim.snapshot()["valve"]
    assert valve["open"] is True and valve["opened_at"] == pytest.approx(opened) and valve["at"] == [1500, 1000]
    assert valve["ml_so_far"] == pytest.approx(2.0 * sim.config.flow_rate, abs=0.01) == valve["ml_total"]
    again = SimulatedFarmbot(sim.config)                   # a restored device closes it where it opened
    again.restore(json.loads(json.dumps(sim.snapshot())))
    assert again.snapshot()["valve"] == sim.snapshot()["valve"]
    client.write_pin(8, 0)
    valve = sim.snapshot()["valve"]
    assert (valve["open"], valve["opened_at"], valve["ml_so_far"]) == (False, None, 0.0)
    assert valve["ml_total"] == pytest.approx(2.0 * sim.config.flow_rate, abs=0.01)
    assert valve["ml_total"] == pytest.approx(sim.snapshot()["garden"]["water_ml"], abs=0.001)
    client.dismount_tool()
    client.write_pin(8, 1)                                 # pin 8 on without the nozzle lets nothing out
    assert sim.snapshot()["valve"]["open"] is False and sim.pin(8) == 1
