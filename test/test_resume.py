"""Issue 13: state that survives a restart. Real farm.launch runs (each with its own master),
the simulated FarmBot on a real broker, the thesis's program on the small garden.

The whole launch (roslaunch, the master, every node, the broker, any planner) is killed
with SIGKILL during a dispatch, resumed with resume:=true and killed again during
planning, then resumed to the end. The transitions over the three parts must equal an
uninterrupted run's with the same seed in event time, and the final KB must agree with
the device. A corrupt or foreign store is refused before any node starts."""
import json
import time

from farmbot_rosplan.procs import free_port
from farmbot_rosplan.store.db import peek
from launches import Launch, kb_agrees_with_the_device, kb_facts, kill_when, stored_parts

TRANSITIONS = 9
# lama-first rather than FF: its planning phase (translation and search, about a second) is long
# enough for the kill to land inside it on a loaded machine; FF's few milliseconds were not (the
# launch finished the transition while the kill was still looking for its processes)
ARGS = ["garden:=small", "domain:=classical", "planner:=lama-first", "planner_time_limit:=10", "time_scale:=inf",
        "seed:=4", f"transitions:={TRANSITIONS}", "view:=false"]


def _launch(tmp_path, name, work, *extra):
    return Launch(tmp_path, name, work, *ARGS, *extra)


def _program(db):
    return peek(db)


def _kill_when(launch, db, phase, after):
    """SIGKILL the whole launch as soon as a transition after the first ``after`` is in ``phase``."""
    return kill_when(launch, db, lambda program, done: program.get("pending") and program.get("phase") == phase
                     and done >= after, f"{phase} after {after} transitions")


def _report(work):
    return json.loads((work / "report.json").read_text())


def test_killed_twice_and_resumed_the_run_equals_an_uninterrupted_one(tmp_path):
    whole_dir, cut_dir = tmp_path / "whole", tmp_path / "cut"
    # the uninterrupted run goes on beside the interrupted one (its own master and broker): in event
    # time its transitions do not depend on the machine's load
    whole = _launch(tmp_path, "whole", whole_dir)

    try:
        db = cut_dir / "farm.db"
        first = _launch(tmp_path, "part1", cut_dir)
        killed = _kill_when(first, db, "dispatching", after=2)
        stored, done = _program(db)
        assert stored["pending"] == killed["pending"] and stored["phase"] == "dispatching", stored

        second = _launch(tmp_path, "part2", cut_dir, "resume:=true")
        killed = _kill_when(second, db, "planning", after=done + 2)
        assert "resuming in state" in second.text() and "device sync" in second.text(), second.text()[-3000:]
        stored, done2 = _program(db)
        assert stored["phase"] == "planning" and done2 > done, stored

        third = _launch(tmp_path, "part3", cut_dir, "resume:=true")
        assert third.wait() == 0, third.text()[-3000:]
        assert whole.wait() == 0, whole.text()[-3000:]
    finally:
        whole.stop()
    expected = _report(whole_dir)
    assert expected["completed"] and len(expected["sequence"]) == TRANSITIONS, expected["stop_reason"]
    report = _report(cut_dir)
    assert report["completed"], report["stop_reason"]
    assert report["sequence"] == expected["sequence"]
    assert report["history"] == expected["history"]
    assert [t["index"] for t in report["transitions"]] == list(range(TRANSITIONS))

    # the final KB agrees with the device (both as the store keeps them at the end)
    parts = stored_parts(db)
    init = [tuple(a) for a in kb_facts(parts)]
    from farmbot_rosplan.sim.device import snapshot_of
    sim = snapshot_of(parts)        # part sim and its garden's chunks (issue 20)
    from farmbot_rosplan.garden import load_garden
    garden = load_garden("small")
    agree, detail = kb_agrees_with_the_device(parts)
    assert agree, detail
    assert len([a for a in init if a[0] == "farmbot-at"]) == 1
    planted = sorted((garden.location(a[1]).point.x, garden.location(a[1]).point.y) for a in init if a[0] == "plant-at")
    assert planted == sorted((x, y) for _, x, y, _, _ in sim["garden"]["plants"])


def test_a_corrupt_or_foreign_store_is_refused_before_any_node_starts(tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    (work / "farm.db").write_bytes(b"not a database " * 500)
    bad = _launch(tmp_path, "corrupt", work, "resume:=true")
    assert bad.wait(120) != 0
    assert f"{work / 'farm.db'}: not a farm store: file is not a database" in bad.text(), bad.text()[-3000:]
    assert "process[" not in bad.text(), "a node was started"
    # a store of the large garden, resumed with the small one
    from farmbot_rosplan.store import StoreIdentity, fresh_store
    fresh_store(work / "farm.db", StoreIdentity("large@0123456789abcdef", "x@1", "app@2")).close()
    foreign = _launch(tmp_path, "foreign", work, "resume:=true")
    assert foreign.wait(120) != 0
    assert "the stored state is of another garden: stored 'large@0123456789abcdef', this run 'small@" in \
        foreign.text(), foreign.text()[-3000:]
    assert "process[" not in foreign.text(), "a node was started"


def test_an_estop_mid_run_stops_it_at_once_and_a_resume_after_the_unlock_finishes_it(tmp_path):
    """Issue 12 item 11: at time_scale 5, emergency_lock during a dispatch ends the run with that
    reason (no replan against the locked device), the KB records where the gantry stopped, and
    after emergency_unlock a resume realizes the pending transition and finishes the run."""
    from farmbot_rosplan.farmbot.client import FarmbotClient
    from farmbot_rosplan.garden import load_garden
    work, port = tmp_path / "estop", free_port()
    db = work / "farm.db"
    args = ["time_scale:=5", "transitions:=1", f"mqtt_port:={port}"]
    first = _launch(tmp_path, "estop1", work, *args, "shutdown_on_finish:=false")
    deadline = time.monotonic() + 240
    while True:
        assert first.proc.poll() is None, first.text()[-3000:]
        assert time.monotonic() < deadline, f"no dispatch began:\n{first.text()[-3000:]}"
        program, _ = _program(db)
        if program and program.get("phase") == "dispatching":
            break
        time.sleep(0.05)
    from farm_broker import client_config     # the farm's broker admits only its parties
    with FarmbotClient(client_config(first.master, port), request_timeout=30).connect(timeout=30) as client:
        while not (client.status() or {}).get("informational_settings", {}).get("busy"):
            assert time.monotonic() < deadline, "the device never moved"
            time.sleep(0.02)
        time.sleep(0.3)                              # well into the move
        client.emergency_lock()
        while not (work / "report.json").exists():      # the controller stops at once and writes its report
            assert first.proc.poll() is None and time.monotonic() < deadline, first.text()[-3000:]
            time.sleep(0.1)
        client.emergency_unlock()
        time.sleep(1.0)                                  # the simulator's store part saved unlocked
        first.stop()
        report = _report(work)
        assert not report["completed"] and "emergency-stopped" in report["stop_reason"], report["stop_reason"]
        assert first.text().count("replanning") == 0, "replanned against the locked device"
        parts = stored_parts(db)
        assert parts["program"]["pending"], parts["program"]
        at = [a[1] for a in kb_facts(parts) if a[0] == "farmbot-at"]
        stopped = parts["sim"]["position"]
        assert len(at) == 1
        if at[0] == "stoppos":
            point = parts["device"]["stops"]["stoppos"]
        else:
            p = load_garden("small").location(at[0]).point
            point = (p.x, p.y)
        assert abs(point[0] - stopped[0]) < 5 and abs(point[1] - stopped[1]) < 5, (at, point, stopped)
    # unlocked, a resume replans the pending transition from where the KB says the gantry is
    (work / "report.json").unlink()
    # in event time: the rest of the sowing at time scale 5 took four minutes, and the resume does
    # not depend on the device's speed
    second = _launch(tmp_path, "estop2", work, "time_scale:=inf", "transitions:=1", f"mqtt_port:={port}",
                    "resume:=true")
    assert second.wait(600) == 0, second.text()[-3000:]
    assert "resuming transition" in second.text() or "to be replanned" in second.text(), second.text()[-3000:]
    report = _report(work)
    assert report["completed"], report["stop_reason"]
    assert len(report["sequence"]) == 1
