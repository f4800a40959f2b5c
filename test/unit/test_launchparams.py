"""farm.launch's params.yaml (issue 19.3): every argument passed once, to the launch check, which
writes each node's parameters as launchparams.FEEDS makes them; each fed parameter is one its
node reads (its table), each value as that node's parser reads it. No ROS."""
import math

import pytest
import yaml

from farmbot_rosplan import launchcheck as lc
from farmbot_rosplan import launchparams as lp
from farmbot_rosplan.app.node_params import APP_CONTROLLER
from farmbot_rosplan.dispatch.node_params import PLAN_DISPATCHER
from farmbot_rosplan.farmbot.node_params import FARMBOT_ACTION_INTERFACE, MQTT_CLIENT
from farmbot_rosplan.kb.node_params import KNOWLEDGE_BASE, PROBLEM_INTERFACE
from farmbot_rosplan.params import STORE
from farmbot_rosplan.planning.node_params import PARSING_INTERFACE, PLANNER_INTERFACE
from farmbot_rosplan.sim.node_params import FARMBOT_SIM, MQTT_BROKER
from farmbot_rosplan.view.node_params import FARM_VIEW

#: each node's table, as its main reads it
TABLES = {
    lp.BROKER: MQTT_BROKER, lp.KB: KNOWLEDGE_BASE, lp.PI: PROBLEM_INTERFACE, lp.PL: PLANNER_INTERFACE,
    lp.PA: PARSING_INTERFACE, lp.DI: PLAN_DISPATCHER, lp.SIM: FARMBOT_SIM + STORE, lp.ACT: FARMBOT_ACTION_INTERFACE,
    lp.APP: APP_CONTROLLER + MQTT_CLIENT, lp.VIEW: FARM_VIEW,
}
#: arguments that set no node parameter: the namespace, whether the view starts, the log size
STRUCTURAL = {"ns", "view", "log_max_mb"}


def _defaults(**changes):
    """farm.launch's arguments as roslaunch resolves them by default (work_dir given)."""
    import xml.etree.ElementTree as ET
    root = ET.parse(str(lc.FARM_LAUNCH)).getroot()
    values = {a.get("name"): a.get("default") for a in root.findall("arg") if a.get("value") is None}
    values.update(ns="", domain="cost", planner="lama-first", fallback_planner="lama-first", work_dir="/w/farm",
                  report_path="/w/farm/report.json", state_db="/w/farm/farm.db", view_port="8080")
    values.update(changes)
    return values


def test_every_fed_parameter_is_one_its_node_reads_and_every_argument_reaches_a_node():
    fed_args = set()
    for feed in lp.FEEDS:
        names = [spec.name for spec in TABLES[feed.node]]
        assert feed.param in names, f"{feed.node} reads no ~{feed.param}"
        assert set(feed.args) <= set(lc.FARM_ARGS), (feed, set(feed.args) - set(lc.FARM_ARGS))
        fed_args |= set(feed.args)
    for _, sources in lp.PREPARED:
        fed_args |= set(sources)
    assert set(lc.FARM_ARGS) - fed_args == STRUCTURAL
    pairs = [(f.node, f.param) for f in lp.FEEDS]
    assert len(pairs) == len(set(pairs)), "a parameter fed twice"


def test_each_value_is_the_argument_as_the_nodes_parser_reads_it():
    params = lp.node_params(_defaults(transitions="3", planner_time_limit="2", seed="7", route="False"))
    assert params[lp.APP]["transitions"] == 3 and params[lp.SIM]["seed"] == 7
    assert params[lp.APP]["planner_time_limit"] == params[lp.PL]["planner_time_limit"] == 2.0
    assert params[lp.PL]["route_optimizer"] is False and params[lp.KB]["work_dir"] == "/w/farm"
    assert params[lp.PA]["plan_path"] == "/w/farm/plan.pddl" and params[lp.PL]["data_path"] == "/w/farm/"
    assert params[lp.APP]["sync_param"] == lp.SYNC_PARAM
    for node, values in params.items():          # what each node's parser makes of it is the same value
        specs = {s.name: s for s in TABLES[node]}
        for name, value in values.items():
            parsed = specs[name].parse(value, name)
            assert parsed == value or (isinstance(parsed, float) and math.isinf(parsed)), (node, name, value)


def test_an_argument_that_means_the_nodes_default_sets_no_parameter():
    params = lp.node_params(_defaults())          # planner_time_limit "" and the garden model's values ""
    assert "planner_time_limit" not in params[lp.APP] and "planner_time_limit" not in params[lp.PL]
    assert not {"moisture_initial", "weed_period"} & set(params[lp.SIM])
    numeric = lp.node_params(_defaults(domain="numeric", planner="enhsp", fallback_planner=""))   # ENHSP's own
    assert numeric[lp.APP]["planner_time_limit"] == numeric[lp.PL]["planner_time_limit"] == 30.0
    assert lp.node_params(_defaults(domain="numeric", planner_time_limit="9"))[lp.PL]["planner_time_limit"] == 9.0
    assert params[lp.SIM]["time_scale"] == params[lp.APP]["time_scale"] == "inf"     # event time stays text
    assert lp.node_params(_defaults(time_scale="event"))[lp.SIM]["time_scale"] == "event"
    assert lp.node_params(_defaults(time_scale="50"))[lp.SIM]["time_scale"] == 50.0


def test_the_store_the_broker_and_the_clients_port():
    params = lp.node_params(_defaults(mqtt_port="1884"))
    assert params[lp.BROKER] == {"port": 1884, "host": "127.0.0.1"}
    assert {params[n]["mqtt_port"] for n in (lp.SIM, lp.ACT, lp.APP, lp.VIEW)} == {0}   # the broker node's port
    joined = lp.node_params(_defaults(mqtt_port="1884", broker="false"))
    assert lp.BROKER not in joined                # another launch's broker: its parameters are left alone
    assert {joined[n]["mqtt_port"] for n in (lp.SIM, lp.ACT, lp.APP, lp.VIEW)} == {1884}
    none = lp.node_params(_defaults(state_db="none"))
    assert {none[n]["state_db"] for n in (lp.KB, lp.SIM, lp.ACT, lp.APP)} == {""}


def test_the_check_writes_the_yaml_only_when_the_arguments_pass(tmp_path, capsys):
    from farmbot_rosplan.cli import prepare_world
    out = tmp_path / "work" / "params.yaml"
    here = dict(work_dir=str(tmp_path / "work"), state_db=str(tmp_path / "work" / "farm.db"),
                report_path=str(tmp_path / "work" / "report.json"))
    args = [f"{k}:={v}" for k, v in _defaults(**here).items()]
    assert prepare_world.main(["-o", str(out), "--what", "check", *args]) == 0
    loaded = yaml.safe_load(out.read_text())
    assert loaded == lp.node_params(_defaults(**here))
    # and what the nodes start from, in the same call (farm.launch's one prepare_world)
    work = tmp_path / "work"
    assert (work / lp.WORLD_FILE).read_text().startswith("(define (problem")
    assert (work / lp.APP_FILE).exists() and loaded[lp.APP]["app_path"] == str(work / lp.APP_FILE)
    from farmbot_rosplan.store import FarmStore
    FarmStore(str(work / "farm.db")).close()         # a store was made
    out.unlink()
    bad = [a for a in args if not a.startswith("transitions:=")] + ["transitions:=-1"]
    assert prepare_world.main(["-o", str(out), "--what", "check", *bad]) == 2
    assert not out.exists()
    assert capsys.readouterr().err.strip().splitlines()[-1] == "farm.launch: transitions:=-1 is not an integer >= 0"


def test_resume_needs_a_store_and_a_foreign_store_is_refused(tmp_path, capsys):
    from farmbot_rosplan.cli import prepare_world
    work, out = tmp_path / "work", tmp_path / "work" / "params.yaml"

    def run(**changes):
        here = dict(work_dir=str(work), state_db=str(work / "farm.db"), report_path=str(work / "report.json"))
        args = [f"{k}:={v}" for k, v in _defaults(**{**here, **changes}).items()]
        return prepare_world.main(["-o", str(out), "--what", "check", *args])
    assert run(state_db="none", resume="true") == 2
    assert capsys.readouterr().err.strip() == "farm.launch: resume:=true needs a store (state_db is empty)"
    assert run() == 0 and run(resume="true") == 0          # the same garden, domain and program: resumed
    assert run(garden="large", resume="true") == 2
    assert "farm.db" in capsys.readouterr().err


def test_farm_launch_passes_each_argument_once_and_its_includes_none_but_required():
    import xml.etree.ElementTree as ET
    text = lc.FARM_LAUNCH.read_text()
    root = ET.parse(str(lc.FARM_LAUNCH)).getroot()
    for include in root.iter("include"):
        assert [a.get("name") for a in include.findall("arg")] in ([], ["required"]), include.get("file")
    assert '<rosparam command="load" file="$(arg work_dir)/params.yaml" />' in text
    for name in lc.FARM_ARGS:
        assert text.count(f"{name}:='$(arg {name})'") == 1, name


def test_the_garden_has_one_default():
    """A launch file cannot import paths.DEFAULT_GARDEN: farm.launch states it for its users and
    farmbot_sim.launch (where "" means the Genesis defaults) repeats it, checked here; every other
    include leaves it to the node's table."""
    import xml.etree.ElementTree as ET
    from farmbot_rosplan.paths import DEFAULT_GARDEN
    for launch in sorted(lc.LAUNCH_DIR.rglob("*.launch")):
        for arg in ET.parse(str(launch)).getroot().findall("arg"):
            if arg.get("name") in ("garden", "route_garden") and arg.get("default"):
                assert launch.name in ("farm.launch", "farmbot_sim.launch"), launch
                assert arg.get("default") == DEFAULT_GARDEN, launch


@pytest.mark.parametrize("domain", ["auto", "cost"])
def test_the_launch_check_loads_the_garden_once(tmp_path, monkeypatch, domain):
    """farm.launch's one prepare_world call: the domain choice, the initial world, app.json and the
    store share one load (they were four processes, each loading it)."""
    from farmbot_rosplan.cli import generate_app, prepare_world
    from farmbot_rosplan.garden import choice, loader
    loads = []

    def counting(*args, **kwargs):
        loads.append(args)
        return loader.load_garden(*args, **kwargs)
    for module in (prepare_world, generate_app, choice):
        monkeypatch.setattr(module, "load_garden", counting)
    work = tmp_path / "work"
    here = dict(work_dir=str(work), state_db=str(work / "farm.db"), report_path=str(work / "report.json"),
                domain=domain)
    args = [f"{k}:={v}" for k, v in _defaults(**here).items()]
    assert prepare_world.main(["-o", str(work / lp.PARAMS_FILE), "--what", "check", *args]) == 0
    assert len(loads) == 1 and (work / lp.WORLD_FILE).exists() and (work / lp.APP_FILE).exists()
