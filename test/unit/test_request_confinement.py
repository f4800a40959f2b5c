"""Issue 12, severe 2: a ROS client may name a registered planner and files
under the node's data_path, nothing else (no command lines, no other paths)."""
import os

import pytest

from farmbot_rosplan.errors import RequestError
from farmbot_rosplan.paths import confine


def test_paths_under_the_root_are_accepted(tmp_path):
    assert confine(str(tmp_path / "a" / "p.pddl"), tmp_path, "f") == tmp_path.resolve() / "a" / "p.pddl"
    assert confine("p.pddl", tmp_path, "f") == tmp_path.resolve() / "p.pddl"     # relative to the root
    assert confine(str(tmp_path) + "/", tmp_path, "f") == tmp_path.resolve()


@pytest.mark.parametrize("bad", ["/etc/passwd", "/tmp", "../x.pddl", "a/../../x", "/", "//etc/shadow"])
def test_paths_outside_the_root_are_refused_with_the_field(tmp_path, bad):
    root = tmp_path / "data"
    root.mkdir()
    with pytest.raises(RequestError, match="outside the node's data_path") as err:
        confine(bad, root, "planning request problem_path")
    assert err.value.source == "planning request problem_path"


def test_a_symbolic_link_out_of_the_root_is_refused(tmp_path):
    root = tmp_path / "data"
    root.mkdir()
    (root / "out").symlink_to("/etc")
    with pytest.raises(RequestError, match="outside"):
        confine(str(root / "out" / "passwd"), root, "f")
    (root / "plan.pddl").symlink_to("/etc/passwd")
    with pytest.raises(RequestError, match="outside"):
        confine(str(root / "plan.pddl"), root, "f")


def test_the_nodes_own_files_are_allowed_and_no_root_refuses_everything(tmp_path):
    own = tmp_path / "pddl" / "domain.pddl"
    assert confine(str(own), tmp_path / "data", "f", also=(own,)) == own.resolve()
    with pytest.raises(RequestError, match="no data_path"):
        confine(str(tmp_path / "x"), "", "f")


def test_a_huge_path_is_clipped_in_the_reason(tmp_path):
    with pytest.raises(RequestError) as err:
        confine("/" + "x" * 1_000_000, tmp_path, "f")
    assert len(str(err.value)) < 600


from farmbot_rosplan.planning import PlannerConfig, read_plan_file, request_config  # noqa: E402  (no ROS needed)


@pytest.fixture
def node_config(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    return PlannerConfig(planner="lama-first", domain_path=str(tmp_path / "domain.pddl"),
                         problem_path=str(data / "problem.pddl"), data_path=str(data) + "/",
                         planner_commands=(("sleeper", "sleep 600 DOMAIN PROBLEM"),))


@pytest.mark.parametrize("command", [
    "/bin/sh -c 'id > FILE' DOMAIN PROBLEM",
    "python3 -c 'import os' DOMAIN PROBLEM",
    "lama-first DOMAIN PROBLEM",
    "warp",
    "sleeper DOMAIN PROBLEM",
])
def test_a_request_cannot_give_a_command_line(node_config, command):
    with pytest.raises(RequestError, match="is not a planner of this node: a request may name one of .*ff.*sleeper"):
        request_config(node_config, "", "", "", command, False)


def test_a_request_may_name_an_adapter_a_registered_command_or_repeat_the_nodes(node_config):
    assert request_config(node_config, "", "", "", "ff", False).planner == "ff"
    named = request_config(node_config, "", "", "", " sleeper ", False)
    assert (named.planner, named.planner_command) == ("sleeper", "sleep 600 DOMAIN PROBLEM")
    default = request_config(node_config, "", "", "", "", True)
    assert (default.planner, default.planner_command, default.use_problem_topic) == ("lama-first", "", True)
    from dataclasses import replace
    own = replace(node_config, planner_command="fd DOMAIN PROBLEM")
    assert request_config(own, "", "", "", "fd DOMAIN PROBLEM", False).planner_command == "fd DOMAIN PROBLEM"


def test_request_paths_are_confined_to_data_path(node_config, tmp_path):
    data = tmp_path / "data"
    ok = request_config(node_config, node_config.domain_path, str(data / "p2.pddl"), str(data / "run1"), "", False)
    assert (ok.domain_path, ok.problem_path, ok.data_path) == (
        str(tmp_path.resolve() / "domain.pddl"), str(data.resolve() / "p2.pddl"), str(data.resolve() / "run1"))
    for field, args in (("domain_path", ("/etc/passwd", "", "")), ("problem_path", ("", "/root/.bashrc", "")),
                        ("data_path", ("", "", "/etc/cron.d/"))):
        with pytest.raises(RequestError, match=f"planning request {field}: .*outside the node's data_path"):
            request_config(node_config, *args, "", False)


def test_plan_file_errors_name_the_file_never_its_content(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET-LINE\n")
    (tmp_path / "bin.plan").write_bytes(b"\xff\xfe\x00")
    for path in (tmp_path / "missing.plan", tmp_path, tmp_path / "bin.plan"):
        with pytest.raises(RequestError) as err:
            read_plan_file(path)
        assert str(path) in str(err.value)
    assert read_plan_file(secret) == "TOP-SECRET-LINE\n"   # confine() decides what may be read


def test_a_guarded_handler_answers_a_short_reason_for_a_huge_failure():
    from farmbot_rosplan.ros.common import guarded
    handler = guarded(lambda reason: reason)(lambda req: {}["k" * 1_000_000])
    assert len(handler(None)) < 1000
