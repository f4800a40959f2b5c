"""The FarmBot action interface, end to end without ROS: the in-process KB,
the simple dispatcher, FarmbotActionInterface, the client, a real mosquitto
and the simulated FarmBot (event clock unless a move must be in progress)."""
import itertools
import math
import random
import re
import threading
import time

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.dispatch import DispatchAction, SimpleDispatcher, parse_plan
from farmbot_rosplan.dispatch.actions import INFO_DEVICE_SECONDS, INFO_WEEDS_FOUND, INFO_WEEDS_REMOVED
from farmbot_rosplan.dispatch.dispatcher import DispatchStatus
from farmbot_rosplan.farmbot.action_interface import FarmbotActionConfig, FarmbotActionInterface, weeding_order
from farmbot_rosplan.farmbot.client import BrokerConfig, FarmbotClient, WeedPoint
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.kb.knowledge_base import KnowledgeBase
from farmbot_rosplan.pddl.plan import Plan
from farmbot_rosplan.pddl.reader import load_domain, load_problem
from farmbot_rosplan.sim.broker import MosquittoBroker
from farmbot_rosplan.sim.config import SimConfig
from farmbot_rosplan.sim.device import SimulatedFarmbot
from farmbot_rosplan.sim.garden_state import WeedModel
from testdata import plan_text

PLANTS = ("posa", "posb", "posc", "posd")
SCENARIO2_PLAN = plan_text("scenario2")
SOIL_CHECK_PLAN = plan_text("soil-check")


def plan_of(text):
    return Plan.from_steps(tuple(line.strip("()").split()) for line in text.splitlines())


@pytest.fixture(scope="module")
def broker():
    b = MosquittoBroker().start()
    yield b
    b.stop()


@pytest.fixture(scope="module")
def garden():
    return load_garden("scenarios")


@pytest.fixture(scope="module")
def domain():
    return load_domain(paths.domain_path("classical"))


class Rig:
    def __init__(self, broker, garden, domain, scenario, time_scale=math.inf, device="device_1", plants=PLANTS,
                 mounted_tool="Weeder", **sim):
        self.kb = KnowledgeBase(domain)
        self.kb.load_problem(load_problem(paths.PDDL_DIR / "problems" / f"{scenario}.pddl", domain))
        cfg = SimConfig.from_garden(garden, plants=plants, mounted_tool=mounted_tool, time_scale=time_scale,
                                    device=device, **sim)
        self.sim = SimulatedFarmbot(cfg, port=broker.port).start()
        self.client = FarmbotClient(BrokerConfig(port=broker.port, device=device), request_timeout=60).connect()
        self.interface = FarmbotActionInterface(self.client, garden, domain, FarmbotActionConfig())
        self.feedback = []
        self.dispatcher = SimpleDispatcher(self.kb, self._run, self._record, action_timeout=300)

    def _record(self, fb):
        self.feedback.append(fb)
        self.dispatcher.on_feedback(fb)

    def _run(self, action):
        self.interface.handle(action, self.kb, self._record)

    def dispatch(self, text):
        return self.dispatcher.dispatch(parse_plan(plan_of(text), self.kb))

    def close(self):
        self.client.close()
        self.sim.stop()


@pytest.fixture
def rig(broker, garden, domain):
    rigs = []

    def make(scenario, **kw):
        r = Rig(broker, garden, domain, scenario, **kw)
        rigs.append(r)
        return r

    yield make
    for r in rigs:
        r.close()


def test_scenario2_plan_waters_every_plant_and_leaves_the_nozzle_mounted(rig, garden):
    r = rig("scenario2")
    result = r.dispatch(SCENARIO2_PLAN)
    assert result.status == DispatchStatus.COMPLETED, result.message
    assert result.goal_achieved
    assert r.sim.mounted_tool == "Watering Nozzle"
    assert r.client.read_pin(63) == 0.0
    tree = r.sim.state_tree()
    assert tree["sim"]["mounted_tool"] == "Watering Nozzle"       # so the weeder is back in its slot
    moisture = r.sim.plant_moisture()
    t = r.sim.sim_time()
    for name in PLANTS:
        p = garden.location(name).point
        # without watering it would be 20 - 0.02 t
        assert moisture[(p.x, p.y)] == pytest.approx(20.0 - 0.02 * t + 10.0, abs=0.1)
    assert r.sim.pin(8) == 0.0


def test_soil_check_puts_sensed_need_water_in_the_kb(rig, garden):
    r = rig("scenario3")
    for name, moisture in (("posb", 75.0), ("posd", 60.0)):
        p = garden.location(name).point
        r.sim.set_moisture(p.x, p.y, moisture)
    result = r.dispatch(SOIL_CHECK_PLAN)
    assert result.status == DispatchStatus.COMPLETED, result.message
    assert result.goal_achieved
    need = {i.args for i in r.kb.propositions("need-water")}
    dry = {i.args for i in r.kb.propositions("not-need-water")}
    assert need == {("posa", "a"), ("posc", "c")}
    assert dry == {("posb", "b"), ("posd", "d")}
    assert {i.args for i in r.kb.propositions("checked-moisture")} == {(p, p[-1]) for p in PLANTS}


def detect_then_weed(r, position="posa", plant="a"):
    """Detects the weeds around ``position``, then picks up the weeder and goes there."""
    result = r.dispatch(f"""(move home weederpos)
(put_down_tool weederpos weeder weederrack)
(move weederpos {position})
(detect_weed {position} {plant})""")
    assert result.status == DispatchStatus.COMPLETED, result.message
    result = r.dispatch(f"(move {position} weederpos)\n(pick_up_tool weederpos weeder)\n(move weederpos {position})")
    assert result.status == DispatchStatus.COMPLETED, result.message


def sim_weeds(r):
    return {w["id"]: (w["x"], w["y"]) for w in r.sim.state_tree()["sim"]["weeds"]}


def test_detected_weeds_stay_in_the_interface_and_the_weeder_pulls_each(rig, garden):
    r = rig("scenario4", weeds=WeedModel(spawn_probability=1.0, period=20.0), seed=3)
    r.client.wait(60_000)                                   # three spawn rounds: three weeds around each plant
    objects = (set(r.kb.instances("position")), set(r.kb.instances("weed")))
    detect_then_weed(r)
    # the KB only marks the plant's position (Appendix B); the coordinates stay here
    assert {i.args for i in r.kb.propositions("weed-at")} == {("posa",)}
    assert ("posa",) not in {i.args for i in r.kb.propositions("no-weed-at")}
    assert (set(r.kb.instances("position")), set(r.kb.instances("weed"))) == objects
    found = r.interface.weeds_at("posa")
    a = garden.location("posa").point
    standing = sim_weeds(r)
    assert len(found) >= 3 and {w.id for w in found} <= set(standing)
    assert all(math.hypot(w.x - a.x, w.y - a.y) <= 150 for w in found)
    detect_fb = [f for f in r.feedback if f.information and dict(f.information).get(INFO_WEEDS_FOUND)]
    assert int(dict(detect_fb[-1].information)[INFO_WEEDS_FOUND]) == len(found)
    # remove_weed visits each one at working height, plunges, and pulls only that weed
    r.sim.trajectory.clear()
    result = r.dispatch("(remove_weed posa)")
    assert result.status == DispatchStatus.COMPLETED, result.message
    after = sim_weeds(r)
    assert not ({w.id for w in found} & set(after))
    assert set(standing) - {w.id for w in found} <= set(after)          # no other weed was touched
    stops = list(r.sim.trajectory)
    plunges = [p for p in stops if p[2] < a.z]
    assert sorted((round(x), round(y)) for x, y, _ in plunges) == sorted((round(w.x), round(w.y)) for w in found)
    assert all(z <= a.z for _, _, z in stops)                            # never up to safe height in between
    removed_fb = [f for f in r.feedback if f.information and INFO_WEEDS_REMOVED in dict(f.information)]
    assert int(dict(removed_fb[-1].information)[INFO_WEEDS_REMOVED]) == len(found)
    assert float(dict(removed_fb[-1].information)[INFO_DEVICE_SECONDS]) > 0
    assert ("posa",) in {i.args for i in r.kb.propositions("weed-removed")}
    assert not r.kb.propositions("weed-at") and r.interface.weeds_at("posa") == ()
    # a plant with no weed near it: no-weed-at
    r2 = rig("scenario4", device="device_2", weeds=WeedModel(spawn_probability=0.0))
    result = r2.dispatch("(move home weederpos)\n(put_down_tool weederpos weeder weederrack)\n"
                         "(move weederpos posa)\n(detect_weed posa a)")
    assert result.status == DispatchStatus.COMPLETED, result.message
    assert ("posa",) in {i.args for i in r2.kb.propositions("no-weed-at")}
    assert not r2.kb.propositions("weed-at")


def test_a_weed_that_cannot_be_removed_fails_the_action_and_a_replan_removes_the_rest(rig):
    r = rig("scenario4", weeds=WeedModel(spawn_probability=1.0, period=20.0), seed=4)
    r.client.wait(60_000)
    detect_then_weed(r)
    found = r.interface.weeds_at("posa")
    assert len(found) >= 3
    r.sim.inject_fault("stall", after=3)                  # the first weed's three moves pass, the second stalls
    result = r.dispatch("(remove_weed posa)")
    assert result.status == DispatchStatus.ACTION_FAILED
    # the queued requests after the stalled one still run (as on FarmBot OS): only that weed stands
    assert f"removed {len(found) - 1} of the {len(found)} weeds around posa; 1 still standing" in result.message, \
        result.message
    assert "Movement error" in result.message
    # the KB is true to the device: weeds are still there, so weed-at stays and weed-removed is not added
    assert {i.args for i in r.kb.propositions("weed-at")} == {("posa",)}
    assert ("posa",) not in {i.args for i in r.kb.propositions("weed-removed")}
    left = r.interface.weeds_at("posa")
    assert len(left) == 1 and set(left) < set(found)
    standing = sim_weeds(r)
    assert {w.id for w in left} <= set(standing) and not ({w.id for w in found} - {w.id for w in left}) & set(standing)
    # the replan's remove_weed visits only the rest
    result = r.dispatch("(remove_weed posa)")
    assert result.status == DispatchStatus.COMPLETED, result.message
    assert not ({w.id for w in found} & set(sim_weeds(r)))
    removed_fb = [f for f in r.feedback if f.information and INFO_WEEDS_REMOVED in dict(f.information)]
    assert int(dict(removed_fb[-1].information)[INFO_WEEDS_REMOVED]) == 1


def test_weeding_order_is_short():

    def length(start, path):
        pts = [start] + [(w.x, w.y) for w in path]
        return sum(math.hypot(a[0] - b[0], a[1] - b[1]) for a, b in zip(pts, pts[1:]))

    rng = random.Random(7)
    for trial in range(30):
        start = (0.0, 0.0)
        weeds = [WeedPoint(rng.uniform(-100, 100), rng.uniform(-100, 100), 15.0, i) for i in range(7)]
        path = weeding_order(start, weeds)
        assert sorted(w.id for w in path) == list(range(7))
        best = min(length(start, p) for p in itertools.permutations(weeds))
        assert length(start, path) <= best * 1.15, trial
    # nearest neighbour alone zig-zags along this row (10 + 22 + 42 + 70 + 100 = 244 mm); the best
    # open path goes left first (140 mm), right first is 160 mm
    row = [WeedPoint(x, 0.0, 15.0, i) for i, x in enumerate((10.0, -12.0, 30.0, -40.0, 60.0))]
    assert length((0.0, 0.0), weeding_order((0.0, 0.0), row)) <= 160 + 1e-6
    assert weeding_order((0.0, 0.0), []) == ()


def test_unknown_position_fails_without_a_device_command(rig):
    r = rig("scenario2")
    before = r.interface.device_commands
    outcome = r.interface.execute(DispatchAction(0, 0, "move", (("x", "home"), ("y", "nowhere"))), r.kb)
    assert not outcome.success
    assert "unknown position 'nowhere'" in outcome.reason
    assert r.interface.device_commands == before


def test_skip_actions_send_nothing(rig):
    r = rig("scenario2")
    moves = r.sim.moves
    for name, params in (("skip_watering_plant", (("x", "posa"), ("p", "a"))),
                         ("skip_removing_weed", (("x", "posa"),))):
        assert r.interface.execute(DispatchAction(0, 0, name, params), r.kb).success
    assert r.interface.device_commands == 0 and r.sim.moves == moves


def test_estop_during_a_move_fails_the_dispatch_cleanly(rig, broker):
    r = rig("scenario2", time_scale=4.0, status_interval=0.2)
    plan = plan_text("long-move")   # 4 m: about 26 s in real time, 6.5 s at time scale 4
    result = {}
    t = threading.Thread(target=lambda: result.update(r=r.dispatch(plan)))
    t.start()
    deadline = time.monotonic() + 60
    while not r.sim.state_tree()["informational_settings"]["busy"] or math.hypot(*r.sim.position[:2]) < 300:
        assert time.monotonic() < deadline, "the move never started"
        time.sleep(0.05)
    sent = r.interface.device_commands
    with FarmbotClient(BrokerConfig(port=broker.port), request_timeout=30) as stop:
        stop.emergency_lock()
    t.join(timeout=120)
    res = result["r"]
    assert res.status == DispatchStatus.ACTION_FAILED
    assert "Emergency locked" in res.message and "e-stop" in res.message
    assert res.failed_action.name == "move" and res.completed == ()
    assert r.interface.device_commands == sent          # nothing more sent for it, nor the next action
    assert r.sim.pin(8) == 0.0
    failed = [f for f in r.feedback if f.status == 10]
    assert len(failed) == 1 and "Emergency locked" in failed[0].reason
    # the KB did not get the move's effects: it records where the gantry really stopped,
    # between positions, as the position stoppos whose coordinates the interface keeps
    stopped = r.sim.position
    assert 1.0 < math.dist(stopped[:2], r.interface.point("home")[:2]) < math.dist(
        r.interface.point("home")[:2], r.interface.point("posd")[:2]) - 1.0
    assert {i.args for i in r.kb.propositions("farmbot-at")} == {("stoppos",)}
    assert "stoppos" in r.kb.instances("position")
    assert r.interface.point("stoppos") == pytest.approx(stopped, abs=0.01)
    assert "at no garden position: farmbot-at stoppos" in failed[0].reason
    assert r.interface.kept_state()["stops"] == {"stoppos": pytest.approx(list(stopped), abs=0.01)}
    # unlocked, a plan from where the KB now says the gantry is goes on
    r.client.emergency_unlock()
    r.sim.trajectory.clear()
    res = r.dispatch("(move stoppos posd)")
    assert res.success, res.message
    assert r.sim.position[:2] == pytest.approx(r.interface.point("posd")[:2])
    assert {i.args for i in r.kb.propositions("farmbot-at")} == {("posd",)}


def test_estop_while_locked_records_the_garden_position_it_stands_at(rig):
    r = rig("scenario2")
    r.client.emergency_lock()
    res = r.dispatch("(move home posd)")
    assert res.status == DispatchStatus.ACTION_FAILED and "e-stop" in res.message and "locked" in res.message
    assert "stopped at home" in res.message
    assert {i.args for i in r.kb.propositions("farmbot-at")} == {("home",)}
    assert "stoppos" not in r.kb.instances("position")


def test_stop_updates_in_the_cost_domain_give_stoppos_its_move_distances(garden):
    from farmbot_rosplan.farmbot.device_sync import stop_updates
    from farmbot_rosplan.kb.items import ItemKind, UpdateKind
    cost = load_domain(paths.domain_path("cost"))
    kb = KnowledgeBase(cost)
    kb.load_problem(load_problem(paths.PDDL_DIR / "problems" / "scenario2-cost.pddl", cost))
    home = garden.location("home").point
    posd = garden.location("posd").point
    mid = ((home.x + posd.x) / 2, (home.y + posd.y) / 2, 0.0)
    sync = stop_updates(mid, garden, ["home"], distances=True)
    funcs = {tuple(v for _, v in i.values): i.function_value for k, i in sync.updates if i.kind == ItemKind.FUNCTION}
    assert len(funcs) == 2 * len(garden.locations)
    assert funcs[("stoppos", "posd")] == funcs[("posd", "stoppos")] == round(math.dist(mid[:2], (posd.x, posd.y)))
    facts = [(k, i.name, tuple(v for _, v in i.values)) for k, i in sync.updates if i.kind == ItemKind.FACT]
    assert facts == [(UpdateKind.REMOVE_KNOWLEDGE, "farmbot-at", ("home",)),
                     (UpdateKind.ADD_KNOWLEDGE, "farmbot-at", ("stoppos",))]
    kb.update_array([k for k, _ in sync.updates], [i for _, i in sync.updates])   # the KB takes them all
    assert kb.function_value("move-distance", ("stoppos", "posd")) == funcs[("stoppos", "posd")]
    problem = kb.to_problem()
    assert ("stoppos", "position") in {(o.name, o.type) for o in problem.objects}
    assert {a.args for a in problem.init if a.predicate == "farmbot-at"} == {("stoppos",)}
    # near a position (within the tolerance) it is that position, and nothing is added
    near = stop_updates((posd.x + 2, posd.y - 2, -100.0), garden, ["home"], distances=True)
    assert [i.kind for _, i in near.updates] == [ItemKind.FACT, ItemKind.FACT]
    assert near.updates[-1][1].values[0][1] == "posd"


def test_move_with_a_tool_goes_up_first_and_waits_in_front_of_tool_slots(rig, garden):
    r = rig("scenario2")
    r.client.move_absolute(500, 500, -300)       # the weeder is mounted, low in the bed
    r.sim.trajectory.clear()
    assert r.interface.execute(DispatchAction(0, 0, "move", (("x", "home"), ("y", "posa"))), r.kb).success
    assert list(r.sim.trajectory) == [(500.0, 500.0, 0.0), (1000.0, 450.0, 0.0)]
    r.sim.trajectory.clear()
    assert r.interface.execute(DispatchAction(1, 0, "move", (("x", "posa"), ("y", "weederpos"))), r.kb).success
    slot = garden.location("weederpos").point
    assert r.sim.position == (slot.x + 100.0, slot.y, 0.0)
    assert r.interface.execute(DispatchAction(2, 0, "put_down_tool", (("x", "weederpos"), ("t", "weeder"),
                                                                      ("tr", "weederrack"))), r.kb).success
    assert r.sim.mounted_tool is None
    r.sim.trajectory.clear()
    r.client.move_absolute(700, 700, -200)
    r.sim.trajectory.clear()
    # no tool: straight there
    assert r.interface.execute(DispatchAction(3, 0, "move", (("x", "weederpos"), ("y", "posb"))), r.kb).success
    assert list(r.sim.trajectory) == [(2000.0, 450.0, 0.0)]


def test_seeding_plants_where_seeds_are_placed_and_drops_one_in_the_bin(rig, garden):
    r = rig("scenario1", plants=(), mounted_tool=None)
    lines = ["(move home seederpos)", "(pick_up_tool seederpos seeder)"]
    here = "seederpos"
    for seed, pos, plant in (("seed1", "posa", "a"), ("seed2", "posb", "b"), ("seed3", "posd", "d")):
        lines += [f"(move {here} posseedtray)", f"(pick_up_seed posseedtray {seed} seedtray)",
                  f"(move posseedtray {pos})", f"(place_seed {pos} {seed} {plant})"]
        here = pos
    lines += [f"(move {here} posseedtray)", "(pick_up_seed posseedtray seed4 seedtray)",
              "(move posseedtray posseedbin)", "(drop_seed posseedbin seed4)"]
    result = r.dispatch("\n".join(lines))
    assert result.status == DispatchStatus.COMPLETED, result.message
    assert not result.goal_achieved                      # posc was left empty on purpose
    tree = r.sim.state_tree()["sim"]
    planted = {(p["x"], p["y"]) for p in tree["plants"]}
    expected = {(garden.location(n).point.x, garden.location(n).point.y) for n in ("posa", "posb", "posd")}
    assert planted == expected
    assert tree["seeds_in_bin"] == 1 and not tree["holding_seed"]
    assert {i.args for i in r.kb.propositions("plant-at")} == {("posa", "a"), ("posb", "b"), ("posd", "d")}


def test_a_stalled_move_and_a_silent_device_fail_the_action_with_the_reason(rig):
    r = rig("scenario2")
    r.sim.inject_fault("stall")
    result = r.dispatch("(move home posa)")
    assert result.status == DispatchStatus.ACTION_FAILED
    assert "Movement error. See logs for details." in result.message
    assert ("home",) in {i.args for i in r.kb.propositions("farmbot-at")}
    # a short client timeout only where nothing will ever answer
    r.interface = FarmbotActionInterface(r.client, r.interface.garden, r.interface.domain,
                                         FarmbotActionConfig(move_timeout=2.0, command_timeout=2.0))
    r.sim.inject_fault("silent")
    result = r.dispatch("(move home posa)\n(water_plant posa a)")
    assert result.status == DispatchStatus.ACTION_FAILED
    # the first request of a fresh interface (it asks pin 63 whether a tool is mounted) gets no answer
    assert re.search(r"sent no reply to [\w/]+ within 2 s \(label ", result.message), result.message
    assert result.completed == ()
    # the device did move (it only kept quiet); the next plan starts from the KB's belief
    r.interface = FarmbotActionInterface(r.client, r.interface.garden, r.interface.domain)
    result = r.dispatch("(move home posa)")
    assert result.status == DispatchStatus.COMPLETED, result.message


def test_a_failed_lua_mount_is_an_action_failure_despite_rpc_ok(rig):
    r = rig("scenario2")                       # the KB and the device: the weeder is mounted
    outcome = r.interface.execute(DispatchAction(0, 0, "pick_up_tool", (("x", "wateringnozzlepos"),
                                                                          ("t", "wateringnozzle"))), r.kb)
    assert not outcome.success
    assert 'mount_tool("Watering Nozzle") failed' in outcome.reason and "already mounted" in outcome.reason
    assert r.sim.mounted_tool == "Weeder"


# --- issue 12 item 16: the KB brought into line with the device at start ------------------------
START_WITH_NOZZLE = plan_text("scenario2", first=4)   # the weeder for the nozzle


def test_a_tool_mounted_at_start_is_synced_into_the_kb_before_the_first_plan(rig):
    # scenario1's KB says the mount is free; the device carries the weeder
    unsynced = rig("scenario1", mounted_tool="Weeder")
    assert {i.args for i in unsynced.kb.propositions("tool-mount-free")} == {()}
    # the plan a planner makes from that KB: the device refuses the pick-up (a tool is mounted)
    res = unsynced.dispatch("(move home wateringnozzlepos)\n(pick_up_tool wateringnozzlepos wateringnozzle)")
    assert not res.success and res.failed_action.name == "pick_up_tool", res.message
    r = rig("scenario1", mounted_tool="Weeder", device="device_2")
    result = r.interface.sync_with_device(r.kb)
    assert "tool weeder mounted (the KB said none)" in result.notes
    assert {i.args for i in r.kb.propositions("carry-tool")} == {("weeder",)}
    assert not r.kb.propositions("tool-mount-free")
    assert ("weederpos", "weeder") not in {i.args for i in r.kb.propositions("tool-at")}
    res = r.dispatch(START_WITH_NOZZLE)
    assert res.success, res.message
    assert r.sim.mounted_tool == "Watering Nozzle"
    assert r.interface.sync_with_device(r.kb).updates == ()                 # now it agrees


def test_a_gantry_off_every_position_at_start_is_at_stoppos(rig):
    r = rig("scenario1", mounted_tool=None)
    r.client.move_absolute(640.0, 410.0, 0.0)
    result = r.interface.sync_with_device(r.kb)
    assert "at no garden position: farmbot-at stoppos" in "; ".join(result.notes)
    assert {i.args for i in r.kb.propositions("farmbot-at")} == {("stoppos",)}
    assert r.interface.point("stoppos")[:2] == pytest.approx((640.0, 410.0), abs=0.01)
    assert r.dispatch("(move stoppos posa)").success


def test_an_estop_during_remove_weed_is_an_estop_and_the_weeds_stay_kept(rig):
    r = rig("scenario4", weeds=WeedModel(spawn_probability=1.0, period=20.0), seed=4)
    r.client.wait(60_000)
    detect_then_weed(r)
    found = r.interface.weeds_at("posa")
    assert found
    r.client.emergency_lock()
    result = r.dispatch("(remove_weed posa)")
    assert result.status == DispatchStatus.ACTION_FAILED
    assert "e-stop:" in result.message and "Device is locked" in result.message, result.message
    assert f"removed 0 of the {len(found)} weeds" in result.message
    assert r.interface.weeds_at("posa") == found
    assert {i.args for i in r.kb.propositions("weed-at")} == {("posa",)}
