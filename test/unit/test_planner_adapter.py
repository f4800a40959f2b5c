"""The shared adapter with stub planners: small Python scripts written to tmp_path.

No real planner runs here. VAL is used where a test needs plan costs (it is
fast, and skipped when absent); the stubs write plans for the tiny detour
problem of data/planner_outputs/inputs/ (direct road cost 100, detour 2).
"""
import os
import signal
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import pytest

from farmbot_rosplan.errors import PlannerError
from farmbot_rosplan.planners import PlanStatus, command_planner, make_planner, PLANNER_NAMES
from farmbot_rosplan.planners import tools
from farmbot_rosplan.planners.base import ExternalPlanner, _PlanFileWatcher

INPUTS = Path(__file__).parent / "data" / "planner_outputs" / "inputs"
DOMAIN, PROBLEM = INPUTS / "detour-domain.pddl", INPUTS / "detour-problem.pddl"
DIRECT = "(drive start goal)\n"
DETOUR = "(drive start hub)\n(drive hub goal)\n"


def have_val() -> bool:
    try:
        tools.val_binary()
        return True
    except PlannerError:
        return False


needs_val = pytest.mark.skipif(not have_val(), reason="VAL not installed (tools/setup.sh)")


class StubPlanner(ExternalPlanner):
    """Runs a Python script with the work directory as its argument; plans go to plan.N."""

    name = "stub"
    anytime = True

    def __init__(self, script: Path):
        self.script = script

    def command(self, domain, problem, workdir, time_limit):
        return [sys.executable, str(self.script), str(workdir)]

    def plan_files(self, workdir):
        return sorted(workdir.glob("plan.*"), key=lambda p: int(p.suffix[1:]))


def stub(tmp_path: Path, body: str) -> StubPlanner:
    script = tmp_path / "stub_planner.py"
    script.write_text("import os, signal, sys, time\nwork = sys.argv[1]\n"
                      "def plan(n, text):\n"
                      "    with open(os.path.join(work, 'plan.%d' % n), 'w') as f:\n"
                      "        f.write(text)\n" + textwrap.dedent(body))
    return StubPlanner(script)


@needs_val
def test_every_anytime_plan_is_kept_and_the_cheapest_wins(tmp_path):
    planner = stub(tmp_path, f"""
        plan(1, {DIRECT!r})
        time.sleep(0.3)
        plan(2, {DETOUR!r})
    """)
    result = planner.solve(DOMAIN, PROBLEM, time_limit=60)
    assert result.status is PlanStatus.SOLVED, result.message
    assert result.exit_code == 0
    assert [p.cost for p in result.plans] == [100.0, 2.0]
    assert all(p.validation.valid for p in result.plans)
    assert result.plans[0].time <= result.plans[1].time <= result.wall_time
    assert result.best is result.plans[1] and result.plan.actions[0].args == ("start", "hub")


@needs_val
def test_a_crash_after_writing_plans_still_solves(tmp_path):
    # LAPKT's Dual-BFWS sometimes aborts ("double free or corruption") after writing plans.
    planner = stub(tmp_path, f"""
        plan(1, {DETOUR!r})
        sys.stderr.write("double free or corruption (out)\\n"); sys.stderr.flush()
        os.abort()
    """)
    result = planner.solve(DOMAIN, PROBLEM, time_limit=60)
    assert result.status is PlanStatus.SOLVED
    assert result.exit_code == -signal.SIGABRT
    assert "SIGABRT" in result.message and "kept" in result.message
    assert result.best.cost == 2.0


def test_a_crash_without_a_plan_is_an_error_that_says_why(tmp_path):
    planner = stub(tmp_path, """
        sys.stderr.write("Segmentation fault while printing the plan\\n"); sys.stderr.flush()
        os.kill(os.getpid(), signal.SIGSEGV)
    """)
    result = planner.solve(DOMAIN, PROBLEM, time_limit=60)
    assert result.status is PlanStatus.ERROR
    assert result.exit_code == -signal.SIGSEGV
    assert "SIGSEGV" in result.message and "Segmentation fault while printing" in result.message
    assert result.plans == () and result.best is None and result.plan is None


def test_exit_without_a_plan_keeps_the_exit_code(tmp_path):
    planner = stub(tmp_path, """
        print("search ended"); sys.exit(3)
    """)
    result = planner.solve(DOMAIN, PROBLEM, time_limit=60)
    assert result.status is PlanStatus.ERROR
    assert result.exit_code == 3
    assert "exited 3 without a plan" in result.message and "search ended" in result.message
    assert "search ended" in result.log


def test_garbage_in_the_plan_file_is_not_a_plan(tmp_path):
    planner = stub(tmp_path, """
        plan(1, "%%% this is not a plan %%%\\n")
    """)
    result = planner.solve(DOMAIN, PROBLEM, time_limit=60, validate=False)
    assert result.status is PlanStatus.ERROR
    assert "exited 0 without a plan" in result.message


def test_the_time_limit_stops_a_planner_without_a_plan(tmp_path):
    planner = stub(tmp_path, """
        time.sleep(600)
    """)
    result = planner.solve(DOMAIN, PROBLEM, time_limit=1.0)
    assert result.status is PlanStatus.TIMEOUT
    assert result.exit_code == -signal.SIGTERM
    assert result.wall_time >= 1.0
    assert "time limit of 1 s" in result.message


class ShellStub(StubPlanner):
    def command(self, domain, problem, workdir, time_limit):
        return ["/bin/sh", "-c", self.script]


def test_a_planner_that_ignores_sigterm_is_killed():
    # A shell starts in milliseconds, so SIGTERM is ignored long before the limit; `sleep` inherits that.
    planner = ShellStub("trap '' TERM; while :; do sleep 1; done")
    result = planner.solve(DOMAIN, PROBLEM, time_limit=2.0)
    assert result.status is PlanStatus.TIMEOUT
    assert result.exit_code == -signal.SIGKILL


@needs_val
def test_plans_written_before_the_time_limit_are_returned(tmp_path):
    # Fast Downward's anytime search stopped by a limit (exit 23) still wrote good plans.
    planner = stub(tmp_path, f"""
        plan(1, {DIRECT!r})
        plan(2, {DETOUR!r})
        time.sleep(600)
    """)
    result = planner.solve(DOMAIN, PROBLEM, time_limit=8.0)  # generous: the stub only has to start
    assert result.status is PlanStatus.SOLVED
    assert result.exit_code == -signal.SIGTERM
    assert "stopped at the time limit of 8 s" in result.message
    assert [p.cost for p in result.plans] == [100.0, 2.0]


def _gone(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ", 1)[1].startswith("Z")  # a zombie is dead
    except FileNotFoundError:
        return True


def test_children_left_running_are_killed_with_the_group(tmp_path):
    # Killing Fast Downward's driver leaves `downward` running: the whole group must go.
    pid_file = tmp_path / "child.pid"
    planner = stub(tmp_path, f"""
        import subprocess
        child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])
        open({str(pid_file)!r}, "w").write(str(child.pid))
        plan(1, {DETOUR!r})
    """)
    result = planner.solve(DOMAIN, PROBLEM, time_limit=60, validate=False)
    assert result.status is PlanStatus.SOLVED
    child = int(pid_file.read_text())
    deadline = time.monotonic() + 30
    while not _gone(child) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _gone(child)


def test_missing_input_files_say_which(tmp_path):
    planner = stub(tmp_path, "pass\n")
    result = planner.solve(tmp_path / "nope.pddl", PROBLEM, time_limit=5)
    assert result.status is PlanStatus.ERROR
    assert result.message == f"{tmp_path / 'nope.pddl'}: no such file"


def test_a_planner_that_is_not_installed(tmp_path, monkeypatch):
    monkeypatch.setenv("FARMBOT_ROSPLAN_CACHE", str(tmp_path / "empty-cache"))
    result = make_planner("lama").solve(DOMAIN, PROBLEM, time_limit=5)
    assert result.status is PlanStatus.NOT_INSTALLED
    assert "Fast Downward 20.6.4 is not built" in result.message and "setup.sh" in result.message


def test_make_planner_knows_the_thesis_planners():
    assert set(PLANNER_NAMES) >= {"lama", "lama-first", "ff", "bfws", "dual-bfws"}
    for name in PLANNER_NAMES:
        assert make_planner(name).name == name
    assert make_planner("lama").anytime and make_planner("dual-bfws").anytime
    assert not make_planner("ff").anytime and not make_planner("ff").supports("cost")
    assert make_planner("dual-bfws").supports("cost") and not make_planner("dual-bfws").supports("classical")
    with pytest.raises(PlannerError, match="unknown planner 'popf'"):
        make_planner("popf")


def test_command_planner_reads_the_plan_from_stdout(tmp_path):
    script = tmp_path / "rosplan_style.py"
    script.write_text(textwrap.dedent("""
        import sys
        assert sys.argv[1].endswith("detour-domain.pddl") and sys.argv[2].endswith("detour-problem.pddl")
        print("; a planner's chatter")
        print("0.000: (drive start hub)  [0.001]")
        print("0.001: (drive hub goal)  [0.001]")
    """))
    planner = command_planner(f"{sys.executable} {script} DOMAIN PROBLEM")
    result = planner.solve(DOMAIN, PROBLEM, time_limit=60, validate=have_val())
    assert result.status is PlanStatus.SOLVED, result.message
    assert [a.args for a in result.plan.actions] == [("start", "hub"), ("hub", "goal")]
    if have_val():
        assert result.best.cost == 2.0


def test_command_planner_errors(tmp_path):
    with pytest.raises(PlannerError, match="no PROBLEM placeholder"):
        command_planner("ff -o DOMAIN")
    with pytest.raises(PlannerError, match="No closing quotation"):
        command_planner("ff 'DOMAIN PROBLEM")
    result = command_planner("no-such-planner-xyz DOMAIN PROBLEM").solve(DOMAIN, PROBLEM, time_limit=5)
    assert result.status is PlanStatus.NOT_INSTALLED and "no-such-planner-xyz" in result.message
    silent = command_planner(f"{sys.executable} -c pass DOMAIN PROBLEM").solve(DOMAIN, PROBLEM, time_limit=60)
    assert silent.status is PlanStatus.ERROR and "printed no plan" in silent.message
    # No shell: a ';' is an argument of echo, not a second command.
    marker = tmp_path / "second-command-ran"
    echo = command_planner(f"echo '(drive start goal)' ; touch {marker} DOMAIN PROBLEM").solve(
        DOMAIN, PROBLEM, time_limit=60, validate=False)
    assert not marker.exists()
    assert echo.status is PlanStatus.SOLVED  # what follows ';' on the line is a PDDL comment


def test_the_watcher_keeps_each_overwritten_plan_and_completes_partial_reads(tmp_path):
    # LAPKT overwrites <plan_file>.1 with each improvement.
    first, improved = tmp_path / "plan.ipc", tmp_path / "plan.ipc.1"
    watcher = _PlanFileWatcher(lambda: [first, improved])
    watcher.start(time.time())
    first.write_text(DIRECT)
    improved.write_text("(drive start hub)\n(drive hub")  # still being written
    watcher.poll(0.1)
    assert [s.text for s in watcher.snapshots] == [DIRECT]
    improved.write_text("(drive start hub)\n")
    watcher.poll(0.2)
    improved.write_text(DETOUR)  # the same plan, now complete
    watcher.poll(0.3)
    improved.write_text("(drive start hub)\n(drive hub start)\n(drive start hub)\n(drive hub goal)\n")
    watcher.poll(0.4)
    assert [s.text for s in watcher.snapshots] == [
        DIRECT, DETOUR, "(drive start hub)\n(drive hub start)\n(drive start hub)\n(drive hub goal)\n"]
    assert [s.time for s in watcher.snapshots][1] <= 0.2


# --- issue 12, item 5: the planner does not outlive its caller ---------------------------------
CALLER = """
import sys, time
sys.path[:0] = {paths!r}
from pathlib import Path
from test_planner_adapter import stub, DOMAIN, PROBLEM
planner = stub(Path({tmp!r}), '''
    import subprocess
    search = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])
    open(os.path.join(work, "..", "pids"), "w").write("%d %d %s" % (os.getpid(), search.pid, work))
    time.sleep(600)
''')
planner.solve(DOMAIN, PROBLEM, time_limit=600, validate=False)
"""


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_a_killed_caller_takes_the_planner_and_its_temp_dir_with_it(tmp_path, sig):
    """Like Fast Downward (a driver and its search) under a planner interface that dies mid-plan."""
    import subprocess
    pids = Path(tempfile.gettempdir()) / "pids"       # the stub writes next to its workdir
    pids.unlink(missing_ok=True)
    here = str(Path(__file__).parent)
    caller = subprocess.Popen([sys.executable, "-c", CALLER.format(paths=[here] + sys.path, tmp=str(tmp_path))])
    try:
        deadline = time.monotonic() + 60
        while not (pids.exists() and len(pids.read_text().split()) == 3):
            assert time.monotonic() < deadline and caller.poll() is None, "the stub planner never started"
            time.sleep(0.1)
        driver, search, work = pids.read_text().split()
        assert Path(work).is_dir()
        caller.send_signal(sig)
        caller.wait(30)
        deadline = time.monotonic() + 15
        while not (_gone(int(driver)) and _gone(int(search)) and not Path(work).exists()):
            assert time.monotonic() < deadline, "the planner outlived its caller (or its temp dir stayed)"
            time.sleep(0.1)
    finally:
        if caller.poll() is None:
            caller.kill()
        pids.unlink(missing_ok=True)


def test_the_planners_own_limit_stops_it_when_nobody_else_does(tmp_path):
    import subprocess
    from farmbot_rosplan.planners.base import WATCHDOG
    start = time.monotonic()
    proc = subprocess.run([sys.executable, "-S", str(WATCHDOG), str(os.getpid()), "1.0", "1.0", str(tmp_path), "--",
                           "/bin/sh", "-c", "trap '' TERM; sleep 600 & wait"], timeout=60)
    assert time.monotonic() - start < 10
    assert proc.returncode == -signal.SIGKILL         # it ignored SIGTERM, so the grace period ended it
    assert tmp_path.exists()                           # the caller lives: its workdir is its own to remove


def test_the_watchdog_passes_the_exit_status_through(tmp_path):
    import subprocess
    from farmbot_rosplan.planners.base import WATCHDOG
    run = lambda *argv: subprocess.run([sys.executable, "-S", str(WATCHDOG), str(os.getpid()), "60", "1",
                                        str(tmp_path), "--", *argv], timeout=60).returncode
    assert run("/bin/sh", "-c", "exit 23") == 23
    assert run("/bin/sh", "-c", "kill -SEGV $$") == -signal.SIGSEGV
    assert run("/nonexistent/planner") == 127
