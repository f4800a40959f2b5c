"""The live view's core without ROS: the state model fed with plain values, the APP
state tracker over a real AppController, and the web server (page, /api/state, the
WebSocket push, and clients that are slow, hung or too many)."""
import asyncio
import json
import socket
import threading
import time
import urllib.request

import pytest
import tornado.websocket

from farmbot_rosplan.app.controller import AppController, ControllerConfig
from farmbot_rosplan.app.loader import load_program
from farmbot_rosplan.farmbot.constants import ANALOG_MAX, SOIL_PIN
from farmbot_rosplan.garden import garden_from_dict, garden_to_dict, load_garden
from farmbot_rosplan.garden.crops import DEFAULT_CROP, load_crops
from farmbot_rosplan.view.app_state import AppStateTracker, KnowledgeWatch
from farmbot_rosplan.view.server import ViewServer
from farmbot_rosplan.view.state import FAILED, SUCCEEDED, ViewState

from test_app_controller import FARM, World, empty


@pytest.fixture
def garden():
    return load_garden("small")


def status(x, y, z=0.0, soil=None, tool=None, detected=None):
    s = {"location_data": {"position": {"x": x, "y": y, "z": z}},
         "informational_settings": {"busy": False, "locked": False}, "pins": {},
         "sim": {"clock": 1.0, "mounted_tool": tool}}
    if soil is not None:
        s["pins"][str(SOIL_PIN)] = {"mode": 1, "value": soil}
    if detected is not None:
        s["sim"]["detected_weeds"] = detected
    return s


# ------------------------------------------------------------------ the state model

def test_layout_has_every_position_the_tool_bay_and_the_bed(garden):
    snap = ViewState(garden).snapshot()
    assert [p["name"] for p in snap["garden"]["positions"]] == [p.name for p in garden.positions]
    assert {t["name"] for t in snap["garden"]["tools"]} == {t.name for t in garden.tools}
    assert snap["garden"]["bed"] == {"x": 6000.0, "y": 1800.0}
    assert len(snap["plants"]) == 15 and not any(p["sown"] for p in snap["plants"])
    json.dumps(snap)   # JSON-able as it is


def test_device_status_moves_the_gantry_and_bad_status_is_skipped(garden):
    v = ViewState(garden)
    v.on_status(status(100, 200, -10, tool="Seeder"))
    d = v.snapshot()["device"]
    assert (d["x"], d["y"], d["z"], d["tool"], d["connected"]) == (100, 200, -10, "Seeder", True)
    before = v.version
    for bad in ({}, {"location_data": None}, {"location_data": {"position": {"x": "left"}}}, []):
        v.on_status(bad)
    assert v.errors == 4 and v.version > before
    assert v.snapshot()["device"]["x"] == 100      # the last good position stays


def test_status_payloads_are_parsed_only_when_needed(garden):
    now = [100.0]
    v = ViewState(garden, clock=lambda: now[0])
    v.on_status_payload(json.dumps(status(5, 6)).encode())
    v.on_status_payload(json.dumps(status(7, 8)).encode())     # replaces the first, unparsed
    assert v._raw_status is not None and v._device["x"] is None
    now[0] = 103.0
    d = v.snapshot()["device"]
    assert (d["x"], d["y"], d["updated"]) == (7, 8, 100.0)       # when it arrived, not when parsed
    for bad in (b"{not json", b"[1, 2]", b'{"location_data": 3}'):
        v.on_status_payload(bad)
        v.snapshot()
    assert v.errors == 3 and v.snapshot()["device"]["x"] == 7
    # an action that reads the device parses the last status as it ends, watched or not
    v.on_plan([(1, "check_need_water", ["position2", "plant2"])])
    v.on_dispatch(1, "check_need_water", ["position2", "plant2"])
    v.on_status_payload(json.dumps(status(2000, 300, soil=716.1)).encode())
    v.on_feedback(1, SUCCEEDED)
    assert v._moisture["position2"]["value"] == pytest.approx(70.0, abs=0.01)


def test_watched_only_after_someone_looks(garden):
    v = ViewState(garden)
    assert not v.watched()
    v.mark_watched()
    assert v.watched() and not v.watched(within=-1.0)


def test_plan_dispatch_feedback_mark_current_done_and_failed(garden):
    v = ViewState(garden)
    v.on_plan([(0, "move", ["home", "seederpos"]), (1, "pick_up_tool", ["seederpos", "seeder"]),
               (2, "move", ["seederpos", "position1"]), (3, "move", ["position1", "position2"])])
    plan = v.snapshot()["plan"]
    assert [a["status"] for a in plan["actions"]] == ["pending"] * 4 and plan["current"] is None
    assert [p["name"] for p in plan["route"]] == ["home", "seederpos", "position1", "position2"]
    v.on_dispatch(0, "move", ["home", "seederpos"])
    v.on_feedback(0, 1)                              # ENABLED: not an end
    assert v.snapshot()["plan"]["current"]["text"] == "(move home seederpos)"
    v.on_feedback(0, SUCCEEDED)
    v.on_dispatch(1, "pick_up_tool", ["seederpos", "seeder"])
    v.on_feedback(1, FAILED)
    plan = v.snapshot()["plan"]
    assert [a["status"] for a in plan["actions"]] == ["done", "failed", "pending", "pending"]
    assert plan["done"] == 1 and plan["current"]["id"] == 1
    v.on_plan([(0, "move", ["seederpos", "position9"])])   # a replan starts afresh
    assert v.snapshot()["plan"]["count"] == 2 and v.snapshot()["plan"]["current"] is None


def test_route_before_the_optimiser_drawn_only_when_given(garden):
    v = ViewState(garden)
    assert v.snapshot()["plan"]["route_before"] is None
    v.on_route_before(["home", "position3", "nowhere", "position1"])
    assert [p["name"] for p in v.snapshot()["plan"]["route_before"]] == ["home", "position3", "position1"]
    assert v.snapshot()["plan"]["route_optimiser"] is None
    v.on_route_report(True, True, 1200.0, 900.0, 0.02)
    assert v.snapshot()["plan"]["route_optimiser"] == {"optimized": True, "changed": True, "cost_before": 1200.0,
                                                       "cost_after": 900.0, "seconds": 0.02}
    v.on_route_report(True, False, float("nan"), 900.0)
    assert v.snapshot()["plan"]["route_optimiser"]["cost_before"] is None
    v.on_route_report(False)
    assert v.snapshot()["plan"]["route_optimiser"] is None


def test_soil_reading_is_the_moisture_of_the_plant_being_checked(garden):
    v = ViewState(garden, moisture_threshold=50)
    v.on_plan([(5, "check_need_water", ["position4", "plant4"])])
    v.on_status(status(4000, 300, soil=300))         # before: no action running, not a reading
    assert v.snapshot()["plants"][3]["moisture"] is None
    v.on_dispatch(5, "check_need_water", ["position4", "plant4"])
    v.on_status(status(4000, 300, soil=307))
    assert v.snapshot()["plants"][3]["moisture"] == pytest.approx(307 * 100 / ANALOG_MAX, abs=0.01)
    # the other order: the reply (feedback) before the status reached the view
    v.on_plan([(6, "check_need_water", ["position5", "plant5"])])
    v.on_dispatch(6, "check_need_water", ["position5", "plant5"])
    v.on_feedback(6, SUCCEEDED)
    assert v.snapshot()["plants"][4]["moisture"] == pytest.approx(307 * 100 / ANALOG_MAX, abs=0.01)
    assert v.snapshot()["moisture_threshold"] == 50


def test_each_plant_carries_its_crops_threshold_and_its_reading():
    # issue 21: a plant's moisture read against its own crop's threshold, as the soil check does
    data = garden_to_dict(load_garden("small"))
    data["positions"][0]["crop"], data["positions"][2]["crop"] = "lettuce", "tomato"
    v = ViewState(garden_from_dict(data), moisture_threshold=40)
    crops = load_crops()
    plants = v.snapshot()["plants"]
    assert (plants[0]["crop"], plants[0]["threshold"]) == ("lettuce", crops.crop("lettuce").threshold)
    assert (plants[2]["crop"], plants[2]["threshold"]) == ("tomato", crops.crop("tomato").threshold)
    # no crop named: the default crop, at the garden-wide threshold the soil check uses for it
    assert (plants[1]["crop"], plants[1]["threshold"]) == (DEFAULT_CROP, 40)
    assert plants[0]["moisture"] is None and v.snapshot()["moisture_threshold"] == 40
    v.on_plan([(1, "check_need_water", ["position1", "plant1"])])
    v.on_dispatch(1, "check_need_water", ["position1", "plant1"])
    v.on_status(status(1000, 300, soil=563))
    p1 = v.snapshot()["plants"][0]
    assert p1["moisture"] == pytest.approx(563 * 100 / ANALOG_MAX, abs=0.01) and p1["threshold"] == 60
    assert ViewState(load_garden("small")).snapshot()["plants"][0]["threshold"] == 50   # the thesis's


def test_kb_facts_say_sown_needs_water_tools_and_position(garden):
    v = ViewState(garden)
    v.on_facts([("plant-at", ("position1", "plant1")), ("need-water", ("position1", "plant1")),
                ("not-need-water", ("position2", "plant2")), ("farmbot-at", ("position2",)),
                ("carry-tool", ("wateringnozzle",)), ("tool-at", ("seederpos", "seeder")),
                ("Tool-At", ("WEEDERPOS", "weeder"))])
    snap = v.snapshot()
    p1, p2 = snap["plants"][0], snap["plants"][1]
    assert (p1["sown"], p1["plant"], p1["needs_water"]) == (True, "plant1", True)
    assert (p2["sown"], p2["needs_water"]) == (False, False)
    kb = snap["kb"]
    assert kb["position"] == "position2" and kb["tool"] == "wateringnozzle"
    assert kb["tool_display"] == "Watering Nozzle"
    assert kb["tools_in_slots"] == {"seeder": "seederpos", "weeder": "weederpos"}
    v.on_kb_error("no KB")
    assert v.snapshot()["kb"]["error"] == "no KB"


def test_weeds_come_from_the_camera_and_stand_while_the_kb_says_so(garden):
    v = ViewState(garden, weed_match_radius=150)
    near1 = {"x": 1050, "y": 320, "radius": 10, "id": 7, "pointer_type": "Weed"}
    near2 = {"x": 2010, "y": 250, "radius": 10, "id": 8}
    v.on_plan([(0, "detect_weed", ["position1", "plant1"]), (1, "remove_weed", ["position1"])])
    v.on_dispatch(0, "detect_weed", ["position1", "plant1"])
    # the camera sees one weed near position1 and one near position2: only position1's are its
    v.on_log({"message": "plant-detection: 2 weeds", "x": 1000, "y": 300, "meta": {"weeds": [near1, near2]}})
    assert v.snapshot()["plants"][0]["weeds"] == []          # the KB has no (weed-at position1) yet
    v.on_facts([("weed-at", ("position1",))])
    weeds = v.snapshot()["plants"][0]["weeds"]
    assert [(w["x"], w["y"], w["id"]) for w in weeds] == [(1050, 320, 7)]
    assert v.snapshot()["plants"][0]["weeds_standing"] is True
    v.on_feedback(0, SUCCEEDED)
    v.on_dispatch(1, "remove_weed", ["position1"])
    v.on_feedback(1, SUCCEEDED)
    v.on_facts([])
    assert v.snapshot()["plants"][0]["weeds"] == [] and not v.snapshot()["plants"][0]["weeds_standing"]


def test_simulator_status_detections_go_to_the_plant_under_the_camera(garden):
    v = ViewState(garden)
    v.on_facts([("weed-at", ("position7",))])
    weed = {"x": 2040, "y": 930, "radius": 5, "id": 3}
    v.on_status(status(2000, 900, detected=[weed]))
    assert [w["id"] for w in v.snapshot()["plants"][6]["weeds"]] == [3]
    v.on_status(status(2040, 930, detected=[]))            # pulled: the simulator's list shrinks
    assert v.snapshot()["plants"][6]["weeds"] == []
    v.on_log({"meta": {"weeds": [{"x": "a lot"}]}, "x": 2000, "y": 900})   # malformed points are skipped
    v.on_log({"meta": "none"})
    assert v.errors == 1


def test_app_state_passes_through_and_figures_are_extracted(garden):
    v = ViewState(garden)
    v.on_app({"state": "p1", "history": {"d0": 1}, "current": {"name": "d1", "goals": ["(checked pos1)"]},
              "running": True, "records": [{"index": 0, "name": "d0", "succeeded": True, "move_device": 12.5,
                                            "other_wall": 0.04}, "junk"],
              "breakdown": {"total_sim": 20.0}})
    snap = v.snapshot()
    assert snap["program"]["state"] == "p1" and snap["program"]["current"]["name"] == "d1"
    assert snap["figures"]["transitions"] == [{"index": 0, "name": "d0", "succeeded": True, "move": 12.5,
                                               "other": 0.04, "planning": None, "exec": None}]
    v.on_app("not an object")
    assert v.errors == 1 and v.snapshot()["program"]["state"] == "p1"


# ------------------------------------------------------------------ the APP state tracker

def test_tracker_follows_a_real_controller_run():
    program = load_program(FARM)
    world = World(facts=[empty()])
    messages = []
    tracker = AppStateTracker(program, messages.append)
    controller = AppController(program, KnowledgeWatch(world, tracker.on_goals), world, world,
                               ControllerConfig(transitions=4), sleep=lambda s: None,
                               on_transition=tracker.on_transition)
    tracker.attach(controller)
    report = controller.run()
    tracker.finished(report)
    assert report.completed
    first = messages[0]
    assert first["state"] == "p0" and first["current"] is None and first["running"]
    assert [t["name"] for t in first["program"]["transitions"]] == ["d0", "d1", "d2", "d3"] + ["d4"]
    starts = [m["current"]["name"] for m, prev in zip(messages[1:], messages) if m["current"] != prev["current"]]
    assert starts == ["d0", "d1", "d2", "d3"]
    assert messages[1]["current"]["goals"] == ["(planted pos1)"]
    last = messages[-1]
    assert not last["running"] and last["state"] == report.final_state == "p3"
    assert last["history"] == dict(report.history) and last["transition_count"] == 4
    assert [r["name"] for r in last["records"]] == ["d0", "d1", "d2", "d3"]
    assert last["breakdown"]["move_sim"] == pytest.approx(8.0)
    json.dumps(last)


def test_a_failing_watcher_does_not_stop_the_run():
    program = load_program(FARM)
    world = World(facts=[empty()])

    def broken(_msg):
        raise RuntimeError("the view is down")

    tracker = AppStateTracker(program, broken)
    controller = AppController(program, KnowledgeWatch(world, tracker.on_goals), world, world,
                               ControllerConfig(transitions=2), on_transition=tracker.on_transition)
    tracker.attach(controller)
    assert controller.run().completed


# ------------------------------------------------------------------ the server

@pytest.fixture
def served(garden):
    state = ViewState(garden)
    server = ViewServer(state, port=0, push_interval=0.05, stall_timeout=1.0, max_clients=3)
    url = server.start()
    yield state, server, url
    server.stop()


def get(url):
    with urllib.request.urlopen(url, timeout=5) as r:
        return r.status, r.headers.get("Content-Type"), r.read()


def test_page_static_files_and_state_endpoint(served):
    state, server, url = served
    assert url == f"http://127.0.0.1:{server.port}/" and server.port > 0
    code, ctype, body = get(url)
    assert code == 200 and "text/html" in ctype and b"/static/view.js" in body
    for name in ("view.js", "view.css"):
        assert get(url + "static/" + name)[0] == 200
    state.on_status(status(10, 20))
    assert not state.watched()
    code, ctype, body = get(url + "api/state")
    assert state.watched()                              # a request is a look: the node reads the KB
    data = json.loads(body)
    assert "application/json" in ctype and data["version"] == state.version
    assert data["device"]["x"] == 10 and len(data["garden"]["positions"]) == 15
    with pytest.raises(urllib.error.HTTPError):
        get(url + "static/../state.py")
    # a version sent before can be asked for by number, as long as it is recent
    old = data["version"]
    state.on_status(status(11, 21))
    assert json.loads(get(url + "api/state")[2])["device"]["x"] == 11
    assert json.loads(get(url + f"api/state?version={old}")[2])["device"]["x"] == 10
    for bad in ("nine", str(old + 1000)):
        with pytest.raises(urllib.error.HTTPError) as err:
            get(url + f"api/state?version={bad}")
        assert err.value.code == 404


def test_busy_port_fails_in_the_caller(served):
    _, server, _ = served
    with pytest.raises(OSError):
        ViewServer(served[0], port=server.port).start()


async def _receive(ws, want, timeout=5.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        msg = await asyncio.wait_for(ws.read_message(), deadline - time.monotonic())
        assert msg is not None, "the server closed the WebSocket"
        data = json.loads(msg)
        if want(data):
            return data
    raise AssertionError("no matching state pushed")


def test_websocket_pushes_the_state_on_change(served):
    state, server, url = served
    ws_url = url.replace("http", "ws") + "ws"

    async def run():
        ws = await tornado.websocket.websocket_connect(ws_url)
        first = await _receive(ws, lambda d: True)
        assert first["device"]["x"] is None
        state.on_status(status(1234, 567))
        moved = await _receive(ws, lambda d: d["device"]["x"] == 1234)
        assert moved["version"] > first["version"]
        ws.close()

    asyncio.run(run())


def _restore(kept, msg):
    """view.js's withParts, in Python: a lite state with the kept parts put back."""
    if not msg.get("lite"):
        kept.update(garden=msg["garden"], program=msg["program"]["program"], actions=msg["plan"]["actions"])
        return msg
    out = dict(msg, garden=kept["garden"])
    out["program"] = dict(msg["program"], program=kept["program"])
    statuses = [s for s, n in msg["plan"]["statuses"] for _ in range(n)]
    plan = {k: v for k, v in msg["plan"].items() if k != "statuses"}
    plan["actions"] = [dict(a, status=st) for a, st in zip(kept["actions"], statuses)]
    out["plan"] = plan
    del out["lite"]
    return out


def test_the_large_parts_go_once_and_each_state_is_the_whole_one_again_on_the_page(served):
    # at 1,000 plants the layout, the program and the plan's texts were 0.7 of 1 MB a push
    state, server, url = served
    ws_url = url.replace("http", "ws") + "ws"
    state.on_app({"program": {"states": ["p0", "p1"], "transitions": [{"name": "d0"}]}, "state": "p0"})
    state.on_plan([(i, "move", ["position1", "position2"]) for i in range(50)])

    async def run():
        ws = await tornado.websocket.websocket_connect(ws_url)
        kept = {}
        first = json.loads(await ws.read_message())
        assert not first.get("lite") and len(first["plan"]["actions"]) == 50
        _restore(kept, first)
        state.on_dispatch(0, "move", ["position1", "position2"])
        state.on_feedback(0, 2)                                    # ACTION_SUCCEEDED_TO_GOAL_STATE
        state.on_dispatch(1, "move", ["position1", "position2"])
        lite = await _receive(ws, lambda d: d.get("lite") and d["plan"]["done"] == 1)
        assert "garden" not in lite and "program" not in lite["program"] and "actions" not in lite["plan"]
        assert lite["plan"]["statuses"][0] == ["done", 1] and sum(n for _, n in lite["plan"]["statuses"]) == 50
        assert len(json.dumps(lite)) < len(json.dumps(first)) / 2
        whole = json.loads(get(url + f"api/state?version={lite['version']}")[2])
        assert _restore(kept, lite) == whole                       # what the page renders: the whole state
        state.on_plan([(i, "water_plant", ["position3", "plant3"]) for i in range(7)])   # a new plan: sent whole
        again = await _receive(ws, lambda d: d["plan"]["count"] != first["plan"]["count"])
        assert not again.get("lite") and len(again["plan"]["actions"]) == 7
        ws.close()

    asyncio.run(run())


def _hung_client(ws_url_port):
    """A WebSocket client that completes the handshake and then never reads."""
    s = socket.create_connection(("127.0.0.1", ws_url_port))
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    s.sendall(b"GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
              b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n")
    return s


def test_a_hung_client_neither_slows_the_feeder_nor_starves_others_and_is_dropped(served):
    state, server, url = served
    hung = _hung_client(server.port)
    ws_url = url.replace("http", "ws") + "ws"
    # Big states (a long plan) fill the hung client's socket quickly.
    state.on_plan([(i, "move", ["position1", "position2"]) for i in range(2000)])
    worst = 0.0
    try:
        async def run():
            nonlocal worst
            ws = await tornado.websocket.websocket_connect(ws_url)
            seen = []

            async def read():   # a good viewer reads all the time
                while True:
                    msg = await ws.read_message()
                    if msg is None:
                        return
                    seen.append(json.loads(msg)["device"]["x"])

            reader = asyncio.ensure_future(read())
            for i in range(60):
                t0 = time.perf_counter()
                state.on_status(status(i, i))
                worst = max(worst, time.perf_counter() - t0)
                await asyncio.sleep(0.03)
            deadline = time.monotonic() + 5
            while 59 not in seen and time.monotonic() < deadline:
                await asyncio.sleep(0.05)
            assert 59 in seen, f"the good viewer saw only {seen[-5:]}"
            ws.close()
            await reader

        asyncio.run(run())
        # Blocked by the hung client it would wait for the stall timeout (1 s); what is left is
        # the lock shared with the snapshot of a 2000-action plan, on a machine others load too.
        assert worst < 0.25, f"a state update took {worst * 1000:.1f} ms with a hung client"
        deadline = time.monotonic() + 5
        while server.hub.dropped == 0 and time.monotonic() < deadline:
            state.on_status(status(1, 2))
            time.sleep(0.1)
        assert server.hub.dropped >= 1 and server.hub.skipped >= 1
    finally:
        hung.close()


def test_too_many_viewers_are_turned_away(served):
    state, server, url = served
    ws_url = url.replace("http", "ws") + "ws"

    async def run():
        clients = [await tornado.websocket.websocket_connect(ws_url) for _ in range(3)]
        for c in clients:
            await _receive(c, lambda d: True)
        extra = await tornado.websocket.websocket_connect(ws_url)
        assert await asyncio.wait_for(extra.read_message(), 5) is None    # closed at once
        assert extra.close_code == 1013
        for c in clients:
            c.close()

    asyncio.run(run())


def test_stop_closes_the_port(garden):
    server = ViewServer(ViewState(garden), port=0)
    server.start()
    port = server.port
    server.stop()
    with pytest.raises(OSError):
        socket.create_connection(("127.0.0.1", port), timeout=1).close()
