"""The ROS layer's parameter helpers parse with the package's one parser per type (no master:
rospy.get_param is replaced)."""
import math

import pytest

rospy = pytest.importorskip("rospy")

from farmbot_rosplan.params import ParamError  # noqa: E402
from farmbot_rosplan.ros import common, params  # noqa: E402


@pytest.fixture
def given(monkeypatch):
    values = {}
    monkeypatch.setattr(rospy, "get_param", lambda name, default=None: values.get(name, default))
    return values


def test_param_parses_by_the_defaults_type_and_names_a_bad_value(given):
    given.update({"~sim": "False", "~port": 8080.0, "~limit": "inf", "~name": 3, "~flag": 1})
    assert common.param("sim", True) is False and common.param("flag", False) is True
    assert common.param("port", 0) == 8080 and common.param("limit", 1.0) == math.inf
    assert common.param("name", "") == "3" and common.param("unset", 2.5) == 2.5
    given["~sim"] = "maybe"          # used to read as false
    with pytest.raises(ParamError, match="sim: 'maybe' is not a boolean"):
        common.param("sim", True)
    given["~port"] = "eighty"
    with pytest.raises(ValueError, match="port: 'eighty' is not an integer"):
        common.param("port", 0)


def test_read_private_reads_a_nodes_table(given):
    from farmbot_rosplan.app.node_params import APP_CONTROLLER
    given.update({"~app_path": "a.json", "~domain_path": "d.pddl", "~time_scale": "event", "~transitions": 3})
    values = params.read_private(APP_CONTROLLER)
    assert (values["time_scale"], values["transitions"], values["planner_time_limit"]) == (math.inf, 3, 5.0)
