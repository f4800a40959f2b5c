"""The farm store (store/): header and refusals, the KB state, the program's progress and a
controller resumed from it, the simulated garden and device, and the device sync."""
import json
import sqlite3

import pytest

from farmbot_rosplan.app.controller import AppController, ControllerConfig
from farmbot_rosplan.app.loader import load_program
from farmbot_rosplan.farmbot.device_sync import DeviceView, sync_updates
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.kb.items import ItemKind, KnowledgeItem, UpdateKind
from farmbot_rosplan.sim.config import SimConfig
from farmbot_rosplan.errors import DeviceError
from farmbot_rosplan.sim.device import SimulatedFarmbot, snapshot_of
from farmbot_rosplan.sim.garden_state import GardenState, WeedModel
from farmbot_rosplan.store import FarmStore, StoreError, StoreIdentity, fresh_store, identity_of
from farmbot_rosplan.store.parts import StoreProgress, load_progress, restore_kb, save_kb

from test_app_controller import FARM, World, empty

ID = StoreIdentity("small@1", "farmbot@2", "app@3")


def test_a_fresh_store_opens_with_its_identity_and_keeps_parts(tmp_path):
    db = tmp_path / "farm.db"
    with fresh_store(db, ID) as store:
        store.put("device", {"weeds": {"position1": [[1.0, 2.0, 15.0, 7]]}})
    with FarmStore(db, ID, check=True) as store:
        assert store.identity == ID
        assert store.get("device") == {"weeds": {"position1": [[1.0, 2.0, 15.0, 7]]}}
        assert store.get("kb") is None
    assert sqlite3.connect(db).execute("PRAGMA journal_mode").fetchone()[0] == "wal"


@pytest.mark.parametrize("field", ["garden", "domain", "program"])
def test_a_store_of_another_garden_domain_or_program_is_refused(tmp_path, field):
    db = tmp_path / "farm.db"
    fresh_store(db, ID).close()
    other = StoreIdentity(**{**ID.__dict__, field: "other@9"})
    with pytest.raises(StoreError) as err:
        FarmStore(db, other)
    assert str(err.value).startswith(f"{db}: the stored state is of another {field}: stored ")
    assert "'other@9'" in str(err.value)
    FarmStore(db, StoreIdentity(garden=ID.garden)).close()     # a node checks what it knows


def test_a_store_of_another_device_is_refused_and_one_without_a_device_is_not_checked(tmp_path):
    # several FarmBots, one store each (docs/multi_farmbot.md): bed A's store is not bed B's
    db = tmp_path / "farm.db"
    fresh_store(db, StoreIdentity(**{**ID.__dict__, "device": "device_1"})).close()
    FarmStore(db, StoreIdentity(garden=ID.garden, device="device_1")).close()
    with pytest.raises(StoreError, match="another device: stored 'device_1', this run 'device_2'"):
        FarmStore(db, StoreIdentity(garden=ID.garden, device="device_2"))
    # a header without the device (a real FarmBot's, or one written before the column existed)
    fresh_store(db, ID).close()
    FarmStore(db, StoreIdentity(device="device_2")).close()
    con = sqlite3.connect(db)
    con.executescript("ALTER TABLE header DROP COLUMN device;")
    con.close()
    with FarmStore(db, StoreIdentity(garden=ID.garden, device="device_2")) as store:
        assert store.identity == ID


def test_corrupt_foreign_and_missing_files_are_refused_with_path_and_reason(tmp_path):
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"this is not a database, just bytes " * 200)
    with pytest.raises(StoreError, match=f"^{junk}: not a farm store: file is not a database"):
        FarmStore(junk, ID, check=True)
    foreign = tmp_path / "foreign.db"
    sqlite3.connect(foreign).execute("CREATE TABLE plants (x)").connection.commit()
    with pytest.raises(StoreError, match=r"not a farm store: tables plants \(want header, state, transitions\)"):
        FarmStore(foreign, ID)
    with pytest.raises(StoreError, match="no stored state here"):
        FarmStore(tmp_path / "none.db", ID)
    db = tmp_path / "farm.db"
    fresh_store(db, ID).close()
    con = sqlite3.connect(db)
    con.execute("UPDATE header SET schema = 99")
    con.commit()
    with pytest.raises(StoreError, match="schema version 99"):
        FarmStore(db, ID)


def test_a_half_overwritten_store_is_corrupt_not_half_loaded(tmp_path):
    db = tmp_path / "farm.db"
    with fresh_store(db, ID) as store:
        for i in range(300):
            store.put(f"part{i}", {"x": "y" * 200})
    data = bytearray(db.read_bytes())
    data[4096:12288] = b"\xff" * 8192          # pages of the table, not the file header
    db.write_bytes(bytes(data))
    with pytest.raises(StoreError, match=f"^{db}: (corrupt|not a farm store)"):
        FarmStore(db, ID, check=True)


def test_a_new_store_keeps_the_old_one(tmp_path):
    db = tmp_path / "farm.db"
    with fresh_store(db, ID) as store:
        store.put("program", {"state": "p3"})
    fresh_store(db, ID).close()
    assert FarmStore(db, ID).get("program") is None
    assert FarmStore(tmp_path / "farm.db.old", ID).get("program") == {"state": "p3"}


def test_identity_is_of_content(tmp_path):
    small = load_garden("small")
    assert identity_of(small).garden == identity_of(load_garden("small")).garden
    assert identity_of(small).garden != identity_of(load_garden("large")).garden
    p = load_program(FARM)
    changed = json.loads(json.dumps(FARM))
    changed["Transitions"][1]["name"] = "d9"
    assert identity_of(program=p).program != identity_of(program=load_program(changed)).program


def test_kb_state_round_trip(tmp_path):
    pytest.importorskip("tarski")
    from farmbot_rosplan.garden.generator import initial_world_problem
    from farmbot_rosplan.kb import KnowledgeBase
    from farmbot_rosplan.kb.items import fact
    from farmbot_rosplan.paths import domain_path
    from farmbot_rosplan.pddl.reader import load_domain
    domain = load_domain(domain_path("cost"))
    world = initial_world_problem(load_garden("small"), domain)
    kb = KnowledgeBase(domain)
    kb.load_problem(world)
    kb.update_array([UpdateKind.REMOVE_KNOWLEDGE, UpdateKind.ADD_KNOWLEDGE, UpdateKind.ADD_GOAL],
                    [fact("farmbot-at", "home"), fact("farmbot-at", "position3"), fact("weed-at", "position2")])
    with fresh_store(tmp_path / "farm.db", ID) as store:
        save_kb(store, kb)
        again = KnowledgeBase(domain)
        again.load_problem(world)
        assert restore_kb(store, again)
    assert again.to_problem() == kb.to_problem()
    again.reset()                           # reset still goes back to the loaded problem
    assert len(again.propositions("farmbot-at")) == 1 and again.propositions("farmbot-at")[0].values[0][1] == "home"


def test_a_foreign_kb_part_is_refused(tmp_path):
    pytest.importorskip("tarski")
    from farmbot_rosplan.kb import KnowledgeBase
    from farmbot_rosplan.paths import domain_path
    from farmbot_rosplan.pddl.reader import load_domain
    kb = KnowledgeBase(load_domain(domain_path("cost")))
    with fresh_store(tmp_path / "farm.db", ID) as store:
        store.put("kb", {"name": "x", "domain": "d", "objects": [], "init": [["flying-at", "moon"]],
                         "functions": [], "goal": [], "metric": None})
        with pytest.raises(StoreError, match="the stored KB does not fit the domain"):
            restore_kb(store, kb)
        store.put("kb", {"objects": 5})
        with pytest.raises(StoreError, match="part 'kb' is malformed"):
            restore_kb(store, kb)
    assert kb.counts()["facts"] == 0


class Interrupting(World):
    """Stops the controller during the dispatch of its n-th transition (the process dies)."""

    def __init__(self, stop_at, **kw):
        super().__init__(**kw)
        self.stop_at, self.controller, self.dispatches = stop_at, None, 0

    def dispatch(self, after_action):
        self.dispatches += 1
        if self.dispatches == self.stop_at:
            self.controller.request_stop()
            from farmbot_rosplan.app.controller import DispatchOutcome
            return DispatchOutcome(False, False, "shut down during dispatch")
        return super().dispatch(after_action)


def test_a_run_stopped_mid_transition_resumes_with_the_same_sequence(tmp_path):
    program = load_program(FARM)
    whole = AppController(program, *[World(facts=[empty()])] * 3, ControllerConfig(transitions=11)).run()
    db = tmp_path / "farm.db"
    world = Interrupting(4, facts=[empty()])
    with fresh_store(db, ID) as store:
        ctl = AppController(program, world, world, world, ControllerConfig(transitions=11),
                            progress=StoreProgress(store))
        world.controller = ctl
        first = ctl.run()
    assert first.sequence == ("d0", "d1", "d2") and first.stop_reason == "stop requested"
    with FarmStore(db, ID) as store:
        stored = load_progress(store)
        assert (stored.state, stored.pending, stored.phase) == ("p1", "d3", "dispatching")
        assert dict(stored.history)["d3"] == 1 and len(stored.records) == 3
        world.controller = None
        world.stop_at = 0
        second = AppController(program, world, world, world, ControllerConfig(transitions=11),
                               progress=StoreProgress(store), resume=stored).run()
    assert second.completed, second.stop_reason
    assert second.sequence == whole.sequence
    assert dict(second.history) == dict(whole.history)
    assert [r.index for r in second.transitions] == list(range(11))
    with FarmStore(db, ID) as store:
        done = load_progress(store)
    assert done.pending is None and len(done.records) == 11 and done.state == whole.final_state
    # a resume of a finished run has nothing left to do
    again = AppController(program, world, world, world, ControllerConfig(transitions=11), resume=done).run()
    assert again.completed and again.sequence == whole.sequence


def test_the_simulated_garden_goes_on_as_if_never_stopped():
    a = GardenState(weeds=WeedModel(spawn_probability=0.3), seed=5)
    for x in (100, 500, 900):
        a.add_plant(x, 300)
    a.advance_to(130.0)
    b = GardenState(weeds=WeedModel(spawn_probability=0.3), seed=99)
    b.restore(json.loads(json.dumps(a.to_json())))
    a.advance_to(900.0)
    b.advance_to(900.0)
    assert a.to_json() == b.to_json() and len(a.weeds) > 3


def test_the_simulated_device_snapshot_restores_position_tool_clock_and_garden():
    garden = load_garden("small")
    cfg = SimConfig.from_garden(garden, plants=("position1", "position2"), time_scale=float("inf"), seed=3)
    a = SimulatedFarmbot(cfg)
    a._position, a._mounted = (1000.0, 300.0, -20.0), cfg.tool("Weeder")
    a.clock.set(345.5)
    a.garden.spawn_rounds(2, 1.0)
    snap = json.loads(json.dumps(a.snapshot()))
    b = SimulatedFarmbot(cfg)
    b.restore(snap)
    assert (b.position, b.mounted_tool, b.sim_time()) == ((1000.0, 300.0, -20.0), "Weeder", 345.5)
    assert b.snapshot() == snap
    with pytest.raises(Exception, match="malformed simulated device state"):
        b.restore({"position": [1, 2]})
    assert b.snapshot() == snap


def _saved(store, sim, everything=False):
    parts = sim.saved_parts(everything)
    store.put_many(parts)
    return parts


def _stored_sim(store):
    return snapshot_of({"sim": store.get("sim"), **store.parts_under("sim/garden/")})


def test_the_simulated_device_is_saved_in_parts_and_only_the_changed_chunks_are_rewritten(tmp_path):
    # issue 20: the whole garden as one part (52 KB at 1,000 plants) after every request
    plants = tuple((100.0 + (k % 40) * 140.0, 100.0 + (k // 40) * 60.0) for k in range(250))
    cfg = SimConfig(plants=plants, time_scale=float("inf"), seed=4, weeds=WeedModel(spawn_probability=0.0))
    a = SimulatedFarmbot(cfg)
    a.garden.spawn_rounds(3, 0.5)
    with fresh_store(tmp_path / "farm.db", ID) as store:
        first = _saved(store, a, everything=True)
        assert sorted(first) == ["sim"] + [f"sim/garden/plants/{k}" for k in range(3)] + ["sim/garden/rng"] + \
            [f"sim/garden/weeds/{k}" for k in range((len(a.garden.weeds) - 1) // 100 + 1)]
        assert len(json.dumps(first["sim"])) < 10_000      # moisture and stress: 2 x 250 float64, packed
        a.clock.set(10.0)                                  # everything dries; no plant or weed changes
        assert list(_saved(store, a)) == ["sim"]
        a.clock.set(45.0)                                  # two spawn rounds drew from the generator
        assert sorted(_saved(store, a)) == ["sim", "sim/garden/rng"]
        assert _stored_sim(store) == json.loads(json.dumps(a.snapshot()))
        weed = a.garden.weeds[150]                         # pulled: its chunk and its plant's
        a.garden.remove_weed_near(weed.x, weed.y, 0.0)
        a.garden.add_plant(10.0, 20.0)                     # plant 251, in chunk 2
        assert sorted(_saved(store, a)) == sorted({"sim", "sim/garden/weeds/1", "sim/garden/plants/2",
                                                   f"sim/garden/plants/{weed.plant_id // 100}"})
        snap = _stored_sim(store)
        assert snap == json.loads(json.dumps(a.snapshot()))
    b = SimulatedFarmbot(cfg)                              # resumed from the parts: bit for bit the same
    b.restore(snap)
    assert b.snapshot() == a.snapshot()
    for sim in (a, b):
        sim.garden.advance_to(2000.0)
        sim.garden.spawn_rounds(2, 0.3)                    # the random generator goes on alike
    assert b.garden.to_json() == a.garden.to_json()


def test_a_simulated_device_stored_whole_still_resumes_and_parts_that_do_not_fit_are_refused():
    a = SimulatedFarmbot(SimConfig(plants=((1000.0, 450.0),), time_scale=float("inf")))
    whole = json.loads(json.dumps(a.snapshot()))
    assert snapshot_of({"sim": whole}) == whole and snapshot_of({}) is None
    parts = a.saved_parts(everything=True)
    del parts["sim/garden/plants/0"]
    with pytest.raises(DeviceError, match="malformed simulated device state.*parts"):
        snapshot_of(parts)


def _facts(*atoms):
    return [KnowledgeItem(ItemKind.FACT, name=a[0], values=tuple(("", v) for v in a[1:])) for a in atoms]


def _show(result):
    return [("+" if k == UpdateKind.ADD_KNOWLEDGE else "-", i.name, *[v for _, v in i.values]) for k, i in result.updates]


def test_device_sync_moves_the_kb_to_the_gantry_and_its_tool():
    garden = load_garden("small")
    kb = _facts(("farmbot-at", "home"), ("tool-mount-free",), ("tool-at", "weederpos", "weeder"))
    # killed after the device mounted the weeder (it stands in front of the slot), before the KB heard
    view = DeviceView((106.0, 800.0, -340.0), True, "Weeder")
    assert _show(sync_updates(view, garden, kb)) == [
        ("-", "farmbot-at", "home"), ("+", "farmbot-at", "weederpos"),
        ("-", "tool-at", "weederpos", "weeder"), ("+", "carry-tool", "weeder"), ("-", "tool-mount-free")]
    # killed after a put-down on the device: the KB still carries the nozzle
    kb = _facts(("farmbot-at", "wateringnozzlepos"), ("carry-tool", "wateringnozzle"))
    view = DeviceView((6.0, 600.0, 0.0), False)
    assert _show(sync_updates(view, garden, kb)) == [
        ("-", "carry-tool", "wateringnozzle"), ("+", "tool-at", "wateringnozzlepos", "wateringnozzle"),
        ("+", "tool-mount-free")]
    # agreeing: nothing to do
    kb = _facts(("farmbot-at", "position4"), ("carry-tool", "soilsensor"))
    result = sync_updates(DeviceView((4000.0, 300.0, 0.0), True, None), garden, kb)
    assert result.updates == () and result.notes == ()
    # between positions: the KB keeps its position, and says so
    result = sync_updates(DeviceView((2500.0, 300.0, 0.0), True, None), garden, kb)
    assert result.updates == () and "at no position of the garden" in result.notes[0]
    # at the last weed pulled around the KB's plant: that is the plant's position
    result = sync_updates(DeviceView((4090.0, 240.0, 0.0), True, None), garden, kb)
    assert result.updates == () and result.notes == ()
    # a tool nobody can name is reported, not guessed
    result = sync_updates(DeviceView((4000.0, 300.0, 0.0), True, None), garden,
                          _facts(("farmbot-at", "position4"), ("tool-mount-free",)))
    assert result.updates == () and "does not say which" in result.notes[0]


def test_prepare_world_makes_or_checks_the_store_before_any_node(tmp_path, capsys):
    pytest.importorskip("tarski")
    from farmbot_rosplan.cli.prepare_world import main as prepare_world
    app = tmp_path / "app.json"
    assert prepare_world(["--what", "app", "--garden", "small", "--domain", "cost", "-o", str(app)]) == 0
    db = tmp_path / "farm.db"
    store = ["--what", "store", f"--db={db}", "--domain", "cost", "--app-json", str(app)]
    assert prepare_world(store + ["--garden", "small"]) == 0
    assert prepare_world(store + ["--garden", "small", "--resume", "true"]) == 0
    capsys.readouterr()
    assert prepare_world(store + ["--garden", "large", "--resume", "true"]) == 1
    err = capsys.readouterr().err
    assert f"{db}: the stored state is of another garden: stored 'small@" in err and "this run 'large@" in err
    assert prepare_world(["--what", "store", "--db=", "--garden", "small", "--app-json", str(app)]) == 0
    assert prepare_world(["--what", "store", "--db=", "--resume", "true", "--app-json", str(app)]) == 1
    assert "resume:=true needs a store" in capsys.readouterr().err


def test_a_port_that_fails_at_shutdown_leaves_the_transition_pending_and_a_report(tmp_path):
    program = load_program(FARM)

    class Gone(World):
        def __init__(self):
            super().__init__(facts=[empty()])
            self.controller, self.plans = None, 0

        def plan(self, planner, time_limit):
            self.plans += 1
            if self.plans == 3:
                self.controller.request_stop()
                raise RuntimeError("node shutdown interrupted service call")
            return super().plan(planner, time_limit)

    world = Gone()
    with fresh_store(tmp_path / "farm.db", ID) as store:
        ctl = AppController(program, world, world, world, ControllerConfig(transitions=0),
                            progress=StoreProgress(store))
        world.controller = ctl
        report = ctl.run()
        stored = load_progress(store)
    assert report.sequence == ("d0", "d1") and report.stop_reason == "stop requested" and report.completed
    assert (stored.pending, stored.phase, len(stored.records)) == ("d2", "planning", 2)
    # not stopping: the same failure ends the run with the reason, not a traceback
    world = Gone()
    world.controller = type("C", (), {"request_stop": lambda self: None})()
    report = AppController(program, world, world, world, ControllerConfig(transitions=0)).run()
    assert not report.completed and "d2 (p2 -> p1): RuntimeError: node shutdown" in report.stop_reason


def test_the_kb_saver_rewrites_only_the_functions_that_changed(tmp_path):
    pytest.importorskip("tarski")
    from farmbot_rosplan.garden.generator import initial_world_problem
    from farmbot_rosplan.kb import KnowledgeBase
    from farmbot_rosplan.kb.items import fact, function
    from farmbot_rosplan.paths import domain_path
    from farmbot_rosplan.pddl.reader import load_domain
    from farmbot_rosplan.store.parts import KbSaver
    domain = load_domain(domain_path("cost"))
    world = initial_world_problem(load_garden("small"), domain)
    kb = KnowledgeBase(domain)
    kb.load_problem(world)
    with fresh_store(tmp_path / "farm.db", ID) as store:
        written = []
        put_many = store.put_many
        store.put_many = lambda parts: (written.append(sorted(parts)), put_many(parts))
        saver = KbSaver(store)
        saver.save(kb)
        kb.update(UpdateKind.ADD_KNOWLEDGE, function("total-cost", value=42.0))
        saver.save(kb)
        first = [p for p in written[0] if not p.startswith("kb/facts/")]
        assert first == ["kb", "kb/functions/move-distance", "kb/functions/total-cost", "kb/goals", "kb/objects"]
        assert "kb/facts/farmbot-at" in written[0]
        assert written[1] == ["kb", "kb/functions/total-cost"]
        kb.update_array([UpdateKind.REMOVE_KNOWLEDGE, UpdateKind.ADD_KNOWLEDGE],
                        [fact("farmbot-at", "home"), fact("farmbot-at", "position3")])
        saver.save(kb)              # a move: the gantry's position only, not every fact and object
        assert written[2] == ["kb", "kb/facts/farmbot-at"]
        again = KnowledgeBase(domain)
        again.load_problem(world)
        assert restore_kb(store, again) and again.to_problem() == kb.to_problem()
        assert again.function_value("total-cost") == 42.0


def test_a_store_that_goes_bad_under_a_node_raises_a_store_error_with_its_path(tmp_path):
    db = tmp_path / "farm.db"
    with fresh_store(db, ID) as store:
        for i in range(200):
            store.put(f"part{i}", {"x": "y" * 300})
    store = FarmStore(db, ID)
    try:
        data = bytearray(db.read_bytes())
        data[4096:] = b"\xa5" * (len(data) - 4096)
        db.write_bytes(bytes(data))
        with pytest.raises(StoreError, match=f"^{db}: cannot read part 'part150': "):
            store.get("part150")
    finally:
        store.close()


def test_peek_reads_a_running_farms_progress_from_outside(tmp_path):
    """store.db.peek: what tools/long_run.py and the launch-level tests watch (read-only, no identity)."""
    from farmbot_rosplan.store.db import peek
    db = tmp_path / "farm.db"
    assert peek(db) == (None, 0)                       # nothing there yet
    with fresh_store(db, ID) as store:
        assert peek(db) == (None, 0)                   # a store, no program part yet
        store.finish_transition(0, {"index": 0}, {"state": "p1", "pending": None})
        store.finish_transition(1, {"index": 1}, {"state": "p2", "pending": "d2"})
        assert peek(db) == ({"state": "p2", "pending": "d2"}, 2)
    (tmp_path / "junk.db").write_bytes(b"not a database at all" * 100)
    assert peek(tmp_path / "junk.db") == (None, 0)


def test_the_kb_saved_in_parts_comes_back_whole_after_a_predicate_empties(tmp_path):
    pytest.importorskip("tarski")
    from farmbot_rosplan.garden.generator import initial_world_problem
    from farmbot_rosplan.kb import KnowledgeBase
    from farmbot_rosplan.kb.items import fact
    from farmbot_rosplan.paths import domain_path
    from farmbot_rosplan.pddl.reader import load_domain
    from farmbot_rosplan.store.parts import KbSaver
    domain = load_domain(domain_path("task"))
    world = initial_world_problem(load_garden("small"), domain)
    kb = KnowledgeBase(domain)
    kb.load_problem(world)
    with fresh_store(tmp_path / "farm.db", ID) as store:
        saver = KbSaver(store)
        saver.save(kb)
        kb.update_array([UpdateKind.ADD_KNOWLEDGE, UpdateKind.ADD_GOAL],
                        [fact("weed-at", "position2"), fact("weed-at", "position2")])
        saver.save(kb)
        kb.update(UpdateKind.REMOVE_KNOWLEDGE, fact("weed-at", "position2"))
        saver.save(kb)
        again = KnowledgeBase(domain)
        again.load_problem(world)
        assert restore_kb(store, again)
    assert again.to_problem() == kb.to_problem()
    assert not again.propositions("weed-at") and len(again.goals()) == 1
