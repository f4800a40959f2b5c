"""Issue 21: the planned millilitres become real CeleryScript and real water.

- ``dispense_commands``: ml -> FarmBot OS's dispense (pin 8 on, wait ml / flow, off), refusals;
- ``pddl.model.evaluate``: the numeric domain's amount expression;
- the simulated device meters the valve's open time at the nozzle's flow (runoff above saturation);
- the action interface on the numeric domain, against a real mosquitto and the simulated FarmBot:
  the soil check writes ``(= (moisture plantN) X)`` from pin 59, water_plant opens the valve for the
  plant's deficit (target - moisture) x ml-per-percent, and each action's feedback carries what the
  simulator measured (stress_plant_s, water_ml, runoff_ml)."""
import contextlib
import math

import pytest

from farmbot_rosplan.dispatch import DispatchAction
from farmbot_rosplan.dispatch.actions import INFO_PLANNED_ML, INFO_RUNOFF_ML, INFO_STRESS_PLANT_S, INFO_WATER_ML
from farmbot_rosplan.errors import GardenError, PddlError
from farmbot_rosplan.farmbot import celery
from farmbot_rosplan.farmbot.action_interface import (ActionFailed, FarmbotActionConfig, FarmbotActionInterface,
                                                      dispense_commands)
from farmbot_rosplan.farmbot.client import BrokerConfig, FarmbotClient
from farmbot_rosplan.farmbot.constants import DEFAULT_FLOW_RATE_ML_PER_S, moisture_to_analog, analog_to_moisture
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.garden.loader import garden_from_dict, garden_to_dict
from farmbot_rosplan.garden.numeric import numeric_domain, numeric_watering_problem
from farmbot_rosplan.kb.knowledge_base import KnowledgeBase
from farmbot_rosplan.pddl.model import Expression, FunctionTerm, evaluate
from farmbot_rosplan.sim.broker import MosquittoBroker
from farmbot_rosplan.sim.config import SimConfig
from farmbot_rosplan.sim.device import SimulatedFarmbot
from farmbot_rosplan.sim.garden_state import MoistureModel


# --- ml -> CeleryScript -------------------------------------------------------------------

def test_dispense_is_the_valve_on_a_wait_of_ml_over_flow_and_off():
    commands, seconds = dispense_commands(125.0, 50.0)
    assert seconds == pytest.approx(2.5)
    assert list(commands) == [celery.write_pin(8, 1, celery.DIGITAL), celery.wait(2500),
                              celery.write_pin(8, 0, celery.DIGITAL)]
    assert commands[0]["args"] == {"pin_number": 8, "pin_value": 1, "pin_mode": 0}
    assert commands[1] == {"kind": "wait", "args": {"milliseconds": 2500}}
    # rounding to the millisecond the device waits, and the seconds are those it waits
    commands, seconds = dispense_commands(10.0, 3.0)
    assert commands[1]["args"]["milliseconds"] == 3333 and seconds == pytest.approx(3.333)


@pytest.mark.parametrize("ml, flow, said", [
    (-1.0, 50.0, "not a finite amount"), (math.nan, 50.0, "not a finite amount"),
    (math.inf, 50.0, "not a finite amount"), (True, 50.0, "not a finite amount"),
    (10_001.0, 50.0, "at most 10000 ml"), (10.0, 0.0, "not a flow > 0"), (10.0, math.nan, "not a flow > 0"),
])
def test_dispense_refuses_what_farmbot_would_not_pour(ml, flow, said):
    with pytest.raises(ActionFailed, match=said):
        dispense_commands(ml, flow)


def test_the_deficit_expression_evaluates_over_function_values():
    deficit = Expression("*", (Expression("-", (FunctionTerm("target", ("p1",)), FunctionTerm("moisture", ("p1",)))),
                               FunctionTerm("ml-per-percent", ("p1",))))
    values = {"target": 60.0, "moisture": 37.5, "ml-per-percent": 10.0}
    assert evaluate(deficit, lambda t: values[t.name]) == pytest.approx(225.0)
    assert evaluate(Expression("-", (3.0,)), lambda t: 0) == -3.0
    with pytest.raises(PddlError, match="division by zero"):
        evaluate(Expression("/", (1.0, FunctionTerm("moisture", ("p1",)))), lambda t: 0.0)


def test_a_nozzle_names_its_flow_in_the_garden_and_a_bad_one_is_refused():
    data = garden_to_dict(load_garden("small"))
    assert all("flow_rate_ml_per_s" not in t for t in data["tools"])         # the shipped gardens: the default
    nozzle = next(t for t in data["tools"] if t["name"] == "wateringnozzle")
    nozzle["flow_rate_ml_per_s"] = 12.5
    garden = garden_from_dict(data)
    assert garden_to_dict(garden) == data
    assert SimConfig.from_garden(garden).flow_rate == 12.5
    nozzle["flow_rate_ml_per_s"] = 0
    with pytest.raises(GardenError, match="flow_rate_ml_per_s must be a finite number > 0"):
        garden_from_dict(data)
    # no flow named: the thesis's watering, 100 ml in 2 s, for the device and the action interface alike
    assert SimConfig.from_garden(load_garden("small")).flow_rate == DEFAULT_FLOW_RATE_ML_PER_S == 50.0
    assert SimConfig(moisture=MoistureModel(per_watering=20.0)).flow_rate == 100.0


# --- the device and the action interface --------------------------------------------------

@pytest.fixture(scope="module")
def broker():
    b = MosquittoBroker().start()
    yield b
    b.stop()


@contextlib.contextmanager
def _rig(broker, domain, mounted_tool, device):
    """The small garden at 20 % in a KB of ``domain``, the simulated FarmBot on ``broker`` with
    ``mounted_tool``, and the action interface synced with it: (garden, kb, sim, client, interface)."""
    garden = load_garden("small")
    kb = KnowledgeBase(domain)
    kb.load_problem(numeric_watering_problem(garden, {p: 20.0 for p in garden.position_names}, domain=domain))
    cfg = SimConfig.from_garden(garden, plants=garden.position_names, mounted_tool=mounted_tool,
                                time_scale=math.inf, device=device)
    sim = SimulatedFarmbot(cfg, port=broker.port).start()
    client = FarmbotClient(BrokerConfig(port=broker.port, device=device), request_timeout=60).connect()
    try:
        interface = FarmbotActionInterface(client, garden, domain, FarmbotActionConfig())
        interface.sync_with_device(kb)
        yield garden, kb, sim, client, interface
    finally:
        client.close()
        sim.stop()


@pytest.fixture
def rig(broker):
    with _rig(broker, numeric_domain(), "Soil Sensor", "device_7") as parts:
        yield parts


def _at(client, garden, position, z=0.0):
    p = garden.location(position).point
    client.move_absolute(p.x, p.y, z)
    return p


def test_the_valve_meters_its_open_time_at_the_nozzle_flow_and_runs_off_above_saturation(rig):
    garden, kb, sim, client, interface = rig
    client.dismount_tool()
    client.mount_tool("Watering Nozzle")
    p = _at(client, garden, "position1")
    sim.set_moisture(p.x, p.y, 90.0)
    before = sim.state_tree()["sim"]["measures"]
    client.request(celery.write_pin(8, 1), celery.wait(3000), celery.write_pin(8, 0))   # 150 ml at 50 ml/s
    after = sim.state_tree()["sim"]
    assert after["measures"]["water_ml"] - before["water_ml"] == pytest.approx(150.0)
    # the default soil holds 100 %: 10 % of 10 ml per % fit (less the 3 s of drying), the rest runs off
    plant = next(q for q in after["plants"] if (q["x"], q["y"]) == (p.x, p.y))
    assert plant["moisture"] == pytest.approx(100.0)
    assert after["measures"]["runoff_ml"] - before["runoff_ml"] == pytest.approx(150.0 - (100.0 - 89.94) * 10, abs=1)
    # opened without a wait: nothing flows
    client.request(celery.write_pin(8, 1), celery.write_pin(8, 0))
    assert sim.state_tree()["sim"]["measures"]["water_ml"] == pytest.approx(after["measures"]["water_ml"])


def test_the_soil_check_writes_moisture_and_water_plant_pours_the_deficit(rig):
    garden, kb, sim, client, interface = rig
    p = _at(client, garden, "position3")
    sim.set_moisture(p.x, p.y, 37.5)
    checked_at = sim.sim_time()
    check = interface.execute(DispatchAction(0, 0, "check_need_water", (("x", "position3"), ("p", "plant3"))), kb)
    assert check.success, check.reason
    kb.update_array([k for k, _ in check.updates], [i for _, i in check.updates])
    reading = analog_to_moisture(moisture_to_analog(37.5))
    assert kb.function_value("moisture", ("plant3",)) == pytest.approx(reading, abs=0.01)
    assert {i.args for i in kb.propositions("need-water")} >= {("position3", "plant3")}
    info = dict(check.info)
    assert set(info) >= {INFO_STRESS_PLANT_S, INFO_WATER_ML, INFO_RUNOFF_ML}
    assert float(info[INFO_WATER_ML]) == 0.0

    client.dismount_tool()
    client.mount_tool("Watering Nozzle")
    _at(client, garden, "position3")
    water = interface.execute(DispatchAction(1, 0, "water_plant", (("x", "position3"), ("p", "plant3"))), kb)
    assert water.success, water.reason
    planned = (60.0 - kb.function_value("moisture", ("plant3",))) * 10.0      # the default crop: target 60
    info = dict(water.info)
    assert float(info[INFO_PLANNED_ML]) == pytest.approx(planned, abs=0.01)
    assert float(info[INFO_WATER_ML]) == pytest.approx(planned, abs=0.1)       # metered by the device
    assert float(info[INFO_RUNOFF_ML]) == pytest.approx(0.0, abs=1e-6)
    # every plant stood at 20 % (< 50) through the tool changes: the stress of 15 plants accrued
    assert float(info[INFO_STRESS_PLANT_S]) > 0
    plant = next(q for q in sim.state_tree()["sim"]["plants"] if (q["x"], q["y"]) == (p.x, p.y))
    # the target, less the drying between the check and the watering the KB's reading cannot know of
    assert plant["moisture"] == pytest.approx(60.0 - 0.02 * (sim.sim_time() - checked_at), abs=0.1)


def test_water_plant_without_a_moisture_value_fails_naming_it(rig):
    garden, kb, sim, client, interface = rig
    kb.update_array([2], [next(i for i in kb.functions("moisture") if i.args == ("plant5",))])
    client.dismount_tool()
    client.mount_tool("Watering Nozzle")
    _at(client, garden, "position5")
    before = sim.state_tree()["sim"]["measures"]["water_ml"]
    out = interface.execute(DispatchAction(0, 0, "water_plant", (("x", "position5"), ("p", "plant5"))), kb)
    assert not out.success and "(moisture plant5)" in out.reason and "amount to water is unknown" in out.reason
    assert sim.state_tree()["sim"]["measures"]["water_ml"] == before


# --- the measures in records, totals and the report -----------------------------------------

def test_a_transition_sums_its_actions_measures_and_the_report_prints_them():
    from dataclasses import replace

    from farmbot_rosplan.app.controller import RunReport, TransitionRecord
    from farmbot_rosplan.app.report import from_json, progress_line, table, to_json
    from farmbot_rosplan.app.totals import RunTotals, measured
    from farmbot_rosplan.dispatch.actions import INFO_MEASURES

    class Action:
        def __init__(self, **info):
            self.info = tuple((k, str(v)) for k, v in info.items())

    actions = [Action(stress_plant_s=10.5, water_ml=0, runoff_ml=0), Action(),
               Action(stress_plant_s=1.5, water_ml=225.0, runoff_ml=25.0)]
    assert measured(actions) == {"stress_plant_s": 12.0, "water_ml": 225.0, "runoff_ml": 25.0}
    assert measured([Action()]) == dict.fromkeys(INFO_MEASURES)       # a real FarmBot says nothing
    base = TransitionRecord(index=0, name="d2", start="p2", end="p1", succeeded=True, planner="enhsp",
                            planning_time=1.0, planner_limit=5.0, last_plan_time=1.0, plan_length=3, plan_cost=9.0,
                            exec_wall=1.0, exec_device=10.0, move_device=5.0, move_wall=0.5, total_wall=2.0,
                            replans=0, action_counts=(("water_plant", 1),), weeds_found=0, **measured(actions))
    second = replace(base, index=1, stress_plant_s=3.0, water_ml=100.0, runoff_ml=0.0)
    totals = RunTotals.of([base, second])
    assert (totals.stress_plant_s, totals.water_ml, totals.runoff_ml) == (15.0, 325.0, 25.0)
    assert RunTotals.from_json(totals.to_json()) == totals
    assert "water 225 ml (runoff 25) stress 12 plant-s" in progress_line(base)
    report = RunReport((base, second), True, "", "p1", 4.0, (("d2", 2),), totals=totals)
    back = from_json(to_json(report))
    assert back.transitions[0].water_ml == 225.0 and back.totals.runoff_ml == 25.0
    assert ("water stress: 15 plant-s below threshold; water: 325 ml dispensed, 25 ml of it ran off"
            in table(back))
    # a record without measures (an older report, a real FarmBot) prints none
    assert " ml (runoff" not in progress_line(replace(base, stress_plant_s=None, water_ml=None, runoff_ml=None))


def test_the_route_optimiser_may_reorder_waterings_whose_only_shared_fluent_is_increased():
    """Every watering increases (water-used): increases commute, so the waterings of different plants
    form one block the optimiser may reorder (it used to cut a block per watering, leaving ENHSP's
    order and some 23 m of extra travel per watering transition); a visit that reads a fluent
    another changes still ends a block."""
    from farmbot_rosplan.pddl.plan import Plan, PlanAction
    from farmbot_rosplan.routes.visits import blocks, cut_plan

    garden = load_garden("small")
    domain = numeric_domain()
    problem = numeric_watering_problem(garden, {p: 30.0 for p in garden.position_names}, domain=domain)
    steps = [("move", "home", "wateringnozzlepos"), ("pick_up_tool", "wateringnozzlepos", "wateringnozzle")]
    here = "wateringnozzlepos"
    for i in (3, 1, 2):
        steps += [("move", here, f"position{i}"), ("water_plant", f"position{i}", f"plant{i}")]
        here = f"position{i}"
    plan = Plan(tuple(PlanAction(s[0], s[1:]) for s in steps))
    cut = cut_plan(domain, problem, plan)
    runs = blocks(cut.visits)
    assert [[v.position for v in run] for run in runs] == [["wateringnozzlepos"],
                                                            ["position3", "position1", "position2"]]
    # watering one plant twice: the second reads the moisture the first assigned
    twice = Plan(plan.actions + (PlanAction("move", ("position2", "position3")),
                                 PlanAction("water_plant", ("position3", "plant3"))))
    runs = blocks(cut_plan(domain, problem, twice).visits)
    assert [v.position for v in runs[-1]] == ["position3"] and len(runs) == 3


def test_a_numeric_planner_that_cannot_start_is_refused_by_the_launch_check(monkeypatch, tmp_path):
    """No java on PATH: farm.launch's check names Java 17 and tools/setup.sh before any node starts,
    and never offers another domain in its place."""
    import shutil

    from farmbot_rosplan.launchcheck import check_farm_args

    assert shutil.which("java"), "this test needs a java to take away"
    monkeypatch.setenv("PATH", str(tmp_path))          # an empty directory: no java
    lines = check_farm_args({"domain": "numeric", "planner": "enhsp", "fallback_planner": ""})
    assert len(lines) == 1, lines
    assert lines[0].startswith("farm.launch: planner:=enhsp cannot start: Java is not installed")
    assert "tools/setup.sh" in lines[0] and "default-jre-headless" in lines[0] and "domain:=" not in lines[0]


# --- the processes domain (pddl/domain-processes.pddl): what lasts until the next visit -------

def test_on_the_processes_domain_water_and_fill_pour_what_lasts_and_the_wait_sends_nothing(broker):
    from farmbot_rosplan import paths
    from farmbot_rosplan.kb.items import UpdateKind, function
    from farmbot_rosplan.pddl.reader import load_domain

    with _rig(broker, load_domain(paths.domain_path("processes")), "Watering Nozzle", "device_8") as parts:
        garden, kb, sim, client, interface = parts
        assert {"fill_plant", "wait_for_next_visit", "next_visit", "confirm_watered"} <= interface.action_names
        kb.update(UpdateKind.ADD_KNOWLEDGE, function("horizon", value=1000.0))
        _at(client, garden, "position2")
        water = interface.execute(DispatchAction(0, 0, "water_plant", (("x", "position2"), ("p", "plant2"))), kb)
        assert water.success, water.reason
        # the default crop: threshold 50 %, 0.02 %/s, 10 ml a %: 50 + 20 - 20 = 50 % of soil, 500 ml
        assert float(dict(water.info)[INFO_PLANNED_ML]) == pytest.approx(500.0)
        kb.update(UpdateKind.ADD_KNOWLEDGE, function("horizon", value=3000.0))   # 50 + 60 > the maximum 100
        _at(client, garden, "position3")
        fill = interface.execute(DispatchAction(1, 0, "fill_plant", (("x", "position3"), ("p", "plant3"))), kb)
        assert fill.success, fill.reason
        assert float(dict(fill.info)[INFO_PLANNED_ML]) == pytest.approx(800.0)     # 20 -> 100 %
        before = sim.state_tree()["sim"]["measures"]["water_ml"]
        for i, name in enumerate(("wait_for_next_visit", "next_visit"), start=2):
            out = interface.execute(DispatchAction(i, 0, name, ()), kb)
            assert out.success and out.updates == (), out.reason
        assert sim.state_tree()["sim"]["measures"]["water_ml"] == before     # nothing was sent
