"""The ROS layer's parameter helpers parse with the package's one parser per type (no master:
rospy.get_param is replaced)."""
import math

import pytest

rospy = pytest.importorskip("rospy")

from farmbot_rosplan.params import ParamError  # noqa: E402
from farmbot_rosplan.ros import params  # noqa: E402


@pytest.fixture
def given(monkeypatch):
    values = {}
    monkeypatch.setattr(rospy, "get_param", lambda name, default=None: values.get(name, default))
    return values


def test_a_nodes_config_is_read_with_its_tables_parsers_and_names_a_bad_value(given):
    # (ros.common.param, the per-default-type reader, is gone: every node reads its table)
    from farmbot_rosplan.farmbot.node_params import FARMBOT_ACTION_INTERFACE, ActionInterfaceNodeConfig
    from farmbot_rosplan.view.node_params import FARM_VIEW, FarmViewConfig
    given.update({"~sim": "False", "~port": 8080.0, "~kb_poll_interval": "2", "~device": 3})
    view = params.read_private_config(FarmViewConfig, FARM_VIEW)
    assert view.sim is False and view.port == 8080 and view.kb_poll_interval == 2.0 and view.device == "3"
    assert view.garden == FarmViewConfig.garden
    given["~sim"] = "maybe"          # used to read as false
    with pytest.raises(ParamError, match="sim: 'maybe' is not a boolean"):
        params.read_private_config(ActionInterfaceNodeConfig, FARMBOT_ACTION_INTERFACE)
    given["~sim"], given["~port"] = "true", "eighty"
    with pytest.raises(ValueError, match="port: 'eighty' is not an integer"):
        params.read_private_config(FarmViewConfig, FARM_VIEW)


def test_node_config_ends_a_node_with_one_fatal_line_naming_the_parameter(given, monkeypatch):
    from farmbot_rosplan.dispatch.node_params import PLAN_DISPATCHER, DispatcherConfig
    lines = []
    monkeypatch.setattr(rospy, "logfatal", lambda fmt, *args: lines.append(fmt % args))
    given["~action_timeout"] = "soon"
    with pytest.raises(SystemExit) as stop:
        params.node_config("rosplan_plan_dispatcher", DispatcherConfig, PLAN_DISPATCHER)
    assert stop.value.code == 1
    assert lines == ["rosplan_plan_dispatcher: bad parameters: ~action_timeout: 'soon' is not a number > 0"]


def test_read_private_reads_a_nodes_table(given):
    from farmbot_rosplan.app.node_params import APP_CONTROLLER
    given.update({"~app_path": "a.json", "~domain_path": "d.pddl", "~time_scale": "event", "~transitions": 3})
    values = params.read_private(APP_CONTROLLER)
    assert (values["time_scale"], values["transitions"], values["planner_time_limit"]) == (math.inf, 3, 5.0)


def test_a_client_waits_for_the_broker_nodes_credentials_not_for_the_port_roslaunch_set(given, monkeypatch):
    """farm.launch given mqtt_port:=N sets /mqtt_broker/port itself, as the node's input: a client
    that took that for the published port read the credentials before the node wrote them and
    logged in anonymously (make test: the simulator 'Not authorized' for 60 s)."""
    from farmbot_rosplan.ros import mqtt_broker
    monkeypatch.setattr(rospy, "has_param", lambda name: name in given)
    monkeypatch.setattr(mqtt_broker.time, "sleep", lambda _: given.setdefault("/mqtt_broker/credentials", "/s"))
    given["/mqtt_broker/port"] = 53567                 # roslaunch's, before the node has run
    assert mqtt_broker.broker_port(0) == 53567 and given["/mqtt_broker/credentials"] == "/s"
    assert mqtt_broker.broker_port(1883) == 1883       # a port given: no broker node to wait for
    del given["/mqtt_broker/credentials"]
    monkeypatch.setattr(mqtt_broker.time, "sleep", lambda _: None)
    with pytest.raises(RuntimeError, match="did not publish /mqtt_broker/port and /mqtt_broker/credentials within 0.01 s"):
        mqtt_broker.broker_port(0, timeout=0.01)
