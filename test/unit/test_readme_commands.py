"""The README's cheap commands still work (issue 25): read from README.md's ```sh blocks, the ones
that need no ROS master and run in seconds (``plan``, ``generate_problem``, ``farm_report``), run
as written from the repository's root. Their /tmp files go to a temporary directory instead;
``farm_report`` reads a report of a real farm.launch run (test/unit/data/reports/completed_3.json)
where the README's run would have written one."""
import json
import os
import re
import shlex
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
README = REPO / "README.md"
SAMPLE_REPORT = Path(__file__).parent / "data" / "reports" / "completed_3.json"
#: commands that need no master and take seconds; the others (roslaunch, rosservice, make) are the
#: launch-level tests' and the rostests'
CHEAP = ("plan", "generate_problem", "farm_report")


def readme_commands():
    """(line number, argv) of every cheap command in README.md's ```sh blocks, comments cut."""
    found, block = [], False
    for number, line in enumerate(README.read_text(encoding="utf-8").splitlines(), 1):
        if line.startswith("```"):
            block = line.strip() == "```sh" if not block else False
            continue
        if not block:
            continue
        argv = shlex.split(line.replace("$PWD", str(REPO)), comments=True)
        if argv and argv[0] in CHEAP:
            found.append((number, argv))
    return found


COMMANDS = readme_commands()


def test_the_readme_shows_each_cheap_command():
    # a README that lost them (or a parser that stopped finding them) must not pass by running nothing
    assert {argv[0] for _, argv in COMMANDS} == set(CHEAP), COMMANDS


def _local(argv, tmp_path):
    """The command with its /tmp paths in tmp_path; farm_report's report is the sample."""
    out = []
    for arg in argv:
        if arg.startswith("/tmp/"):
            path = tmp_path / Path(arg).name
            if argv[0] == "farm_report":
                shutil.copy(SAMPLE_REPORT, path)
            arg = str(path)
        out.append(arg)
    tool = shutil.which(out[0]) or str(REPO / "scripts" / out[0])
    return [tool] + out[1:]


@pytest.mark.planners
@pytest.mark.parametrize("number,argv", COMMANDS, ids=[f"README.md:{n} {a[0]}" for n, a in COMMANDS])
def test_a_readme_command_works(number, argv, tmp_path):
    cmd = _local(argv, tmp_path)
    env = dict(os.environ, ROS_HOME=str(tmp_path / "ros_home"))
    proc = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=180)
    where = f"README.md:{number}: {shlex.join(argv)} exited {proc.returncode}\n{proc.stdout[-2000:]}{proc.stderr[-2000:]}"
    assert proc.returncode == 0, where
    assert "Traceback" not in proc.stderr, where
    if argv[0] == "plan" and "--json" in argv:
        result = json.loads(proc.stdout)
        assert result["status"] == "solved" and result["plans"][-1]["valid"], where
    elif argv[0] == "plan":
        assert re.search(r"status: solved", proc.stdout) and "VAL: valid" in proc.stdout, where
    elif argv[0] == "generate_problem":
        written = tmp_path / Path(argv[argv.index("-o") + 1]).name
        assert "(define (problem" in written.read_text(), where
    elif argv[0] == "farm_report":
        assert proc.stdout.rstrip().splitlines()[-1] == "completed 3 of 3 transition(s)", where
