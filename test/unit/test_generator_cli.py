"""The generate_problem command line (main() in-process and the scripts/ shim)."""
import json
import os
import subprocess
import sys

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.cli.generate_problem import main
from farmbot_rosplan.pddl.model import Atom
from farmbot_rosplan.pddl.reader import load_domain, load_problem

pytest.importorskip("tarski")


def test_initial_state_to_file(tmp_path, capsys):
    out = tmp_path / "s0.pddl"
    assert main(["--garden", "small", "--task", "initial", "--domain", "classical", "-o", str(out)]) == 0
    assert capsys.readouterr().out == ""
    problem = load_problem(out, load_domain(paths.domain_path("classical")))
    assert problem.name == "initial-world-state" and problem.goal == ()
    assert Atom("no-plant-at", ("position15",)) in problem.init


def test_watering_layout_to_stdout(tmp_path, capsys):
    assert main(["--layout", "row", "--size", "12", "--task", "watering", "--domain", "cost", "--name", "W12"]) == 0
    text = capsys.readouterr().out
    path = tmp_path / "w.pddl"
    path.write_text(text)
    problem = load_problem(path, load_domain(paths.domain_path("cost")))
    assert problem.name == "w12" and len(problem.goal) == 12 and problem.metric is not None


def test_garden_file_and_layout_initial(tmp_path, capsys):
    assert main(["--garden", str(paths.GARDENS_DIR / "large.json"), "--task", "watering", "--domain", "classical"]) == 0
    assert "(watered position50 plant50)" in capsys.readouterr().out
    assert main(["--layout", "block", "--size", "3", "--task", "initial"]) == 0
    assert "(no-plant-at position3)" in capsys.readouterr().out


@pytest.mark.parametrize("argv,message", [
    (["--layout", "row"], "--layout needs --size"),
    (["--garden", "small", "--size", "3"], "--size goes with --layout"),
    (["--layout", "block", "--size", "0"], "--size must be at least 1"),
    (["--garden", "nowhere"], "no such garden file"),
    (["--garden", "small", "--task", "dance"], "invalid choice"),
    ([], "one of the arguments --garden --layout is required"),
])
def test_bad_input_is_one_line(argv, message, capsys):
    with pytest.raises(SystemExit) as exit_:
        code = main(argv)
        raise SystemExit(code)
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_bad_garden_file_and_unwritable_output(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"name": "x", "positions": [], "tools": []}))
    assert main(["--garden", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err == f"generate_problem: {bad}: bed: missing\n"
    assert main(["--garden", "small", "-o", str(tmp_path / "no" / "such" / "dir.pddl")]) == 2
    assert "cannot write" in capsys.readouterr().err


def test_script_shim(tmp_path):
    script = paths.PACKAGE_ROOT / "scripts" / "generate_problem"
    assert len(script.read_text().splitlines()) <= 12
    env = dict(os.environ, PYTHONPATH=str(paths.PACKAGE_ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    run = subprocess.run([sys.executable, str(script), "--garden", "nowhere"], capture_output=True, text=True,
                         env=env, timeout=120)
    assert run.returncode == 2 and "Traceback" not in run.stderr and "no such garden file" in run.stderr
