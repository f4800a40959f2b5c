"""Each node's table of ``~`` parameters (one home per parameter, issue 19.3): its names are
its config's fields, its defaults are the config's, unset parameters give the config's
defaults, and a bad value is refused naming the parameter. No master."""
import dataclasses

import pytest

from farmbot_rosplan.params import ParamError, read_config

from farmbot_rosplan.dispatch.node_params import (PLAN_DISPATCHER, SIM_ACTION_INTERFACE, DispatcherConfig,
                                                  SimActionInterfaceConfig)
from farmbot_rosplan.kb.node_params import (KNOWLEDGE_BASE, PROBLEM_INTERFACE, KnowledgeBaseConfig,
                                            ProblemInterfaceConfig)
from farmbot_rosplan.planning import PlannerConfig
from farmbot_rosplan.sim.node_params import MQTT_BROKER, BrokerNodeConfig
from farmbot_rosplan.farmbot.node_params import FARMBOT_ACTION_INTERFACE, ActionInterfaceNodeConfig
from farmbot_rosplan.view.node_params import FARM_VIEW, FarmViewConfig
from farmbot_rosplan.planning.node_params import PARSING_INTERFACE, PLANNER_INTERFACE, ParsingConfig

#: (config class, its table, (a parameter, a value no reader accepts) or None, fields that are no parameter)
NODES = [
    (DispatcherConfig, PLAN_DISPATCHER, ("action_timeout", "soon"), {}),
    (SimActionInterfaceConfig, SIM_ACTION_INTERFACE, ("failure_probability", "2"), {}),
    (KnowledgeBaseConfig, KNOWLEDGE_BASE, ("resume", "maybe"), {}),
    (ProblemInterfaceConfig, PROBLEM_INTERFACE, None, {}),          # text only: nothing to refuse
    (PlannerConfig, PLANNER_INTERFACE, ("planner_commands", ["ff"]), {}),
    (ParsingConfig, PARSING_INTERFACE, None, {}),
    (BrokerNodeConfig, MQTT_BROKER, ("port", "-1"), {}),
    (ActionInterfaceNodeConfig, FARMBOT_ACTION_INTERFACE, ("sim", "maybe"), {}),
    (FarmViewConfig, FARM_VIEW, ("port", "http"), {}),
]


def _ids(node):
    return node[0].__name__


@pytest.mark.parametrize("node", NODES, ids=_ids)
def test_the_table_is_the_configs_fields_with_its_defaults(node):
    cls, specs, _, extra = node
    fields = {f.name: f for f in dataclasses.fields(cls)}
    names = [s.name for s in specs]
    assert len(names) == len(set(names)), "a parameter twice in one table"
    assert set(names) | set(extra) == set(fields)
    for spec in specs:
        field = fields[spec.name]
        if spec.default is not None and field.default is not dataclasses.MISSING:
            assert spec.default == field.default, spec.name


@pytest.mark.parametrize("node", NODES, ids=_ids)
def test_unset_parameters_read_as_the_defaults_and_a_bad_value_names_its_parameter(node):
    cls, specs, bad, extra = node
    required = {s.name: "x" for s in specs if s.default is None}
    config = read_config(cls, specs, lambda name, default: required.get(name, default), **extra)
    for spec in specs:
        if spec.default is not None:
            assert getattr(config, spec.name) == spec.parse(spec.default, spec.name)
    if bad is None:
        return
    bad_name, bad_value = bad
    given = dict(required, **{bad_name: bad_value})
    with pytest.raises(ParamError, match=f"^{bad_name}: "):
        read_config(cls, specs, lambda name, default: given.get(name, default), **extra)


def test_names_read_a_list_or_a_comma_separated_string():
    from farmbot_rosplan.dispatch.node_params import SIM_ACTION_INTERFACE
    given = {"fail_on": "Water_Plant, #3,", "action_names": ["move", " water "]}
    config = read_config(SimActionInterfaceConfig, SIM_ACTION_INTERFACE, lambda n, d: given.get(n, d))
    assert config.fail_on == ("water_plant", "#3") and config.action_names == ("move", "water")


def test_the_planner_interface_reads_its_limit_and_named_commands():
    given = {"planner_time_limit": 2, "planner_commands": {"mine": "mine DOMAIN PROBLEM"}}
    config = read_config(PlannerConfig, PLANNER_INTERFACE, lambda n, d: given.get(n, d))
    assert config.planner_time_limit == 2.0 and config.planner_commands == (("mine", "mine DOMAIN PROBLEM"),)
    given["planner_time_limit"] = "0"
    with pytest.raises(ParamError, match="^planner_time_limit: '0' is not a number > 0"):
        read_config(PlannerConfig, PLANNER_INTERFACE, lambda n, d: given.get(n, d))


def test_the_action_interface_and_the_view_read_the_broker_alike():
    given = {"sim": "false", "mqtt_port": "1884", "device": "bed_b", "watering_ms": 1500, "state_db": "/x/farm.db"}
    node = read_config(ActionInterfaceNodeConfig, FARMBOT_ACTION_INTERFACE, lambda n, d: given.get(n, d))
    view = read_config(FarmViewConfig, FARM_VIEW, lambda n, d: given.get(n, d))
    assert node.mqtt == view.mqtt and (node.mqtt.sim, node.mqtt.mqtt_port, node.mqtt.device) == (False, 1884, "bed_b")
    assert node.interface.watering_ms == 1500 and (node.state_db, node.resume) == ("/x/farm.db", False)


def test_no_node_reads_a_private_parameter_but_through_its_table():
    """One style (issue 19.3): ~parameters are read by ros/params.py alone, from a node's table."""
    import re
    from farmbot_rosplan import paths
    ros = paths.PACKAGE_ROOT / "src" / "farmbot_rosplan" / "ros"
    for module in sorted(ros.glob("*.py")):
        if module.name == "params.py":
            continue
        text = module.read_text()
        assert not re.search(r"get_param\(\s*f?[\"']~", text), f"{module.name} reads a ~parameter by hand"
        assert not re.search(r"\bparam\(\s*[\"']", text), f"{module.name} uses a per-name reader"
