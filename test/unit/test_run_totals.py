"""A run without end in bounded memory: Table IV's running sums (app.totals.RunTotals) agree
with the sums over every record, the controller and the view's tracker keep only their last
records, and a resume reads the store's records a batch at a time, keeping the last ones."""
import json

import pytest

import farmbot_rosplan.app.controller as controller_mod
from farmbot_rosplan.app.controller import AppController, ControllerConfig, Progress
from farmbot_rosplan.app.loader import load_program
from farmbot_rosplan.app.report import breakdown, from_json, table, to_json
from farmbot_rosplan.app.totals import RunTotals
from farmbot_rosplan.store import fresh_store, identity_of
from farmbot_rosplan.store.parts import StoreProgress, load_progress, stored_records
from farmbot_rosplan.view import app_state
from farmbot_rosplan.view.app_state import AppStateTracker

from test_app_controller import FARM, World, empty


def _run(transitions, stop_after=None, **kw):
    program = load_program(FARM)
    world = World(facts=[empty()])
    ctl = None

    def on_transition(rec):
        if stop_after is not None and rec.index + 1 >= stop_after:
            ctl.request_stop()
    ctl = AppController(program, world, world, world, ControllerConfig(transitions=transitions),
                        on_transition=on_transition, **kw)
    return ctl.run()


def test_running_totals_give_the_breakdown_of_every_record():
    report = _run(9)
    summed = RunTotals.of(report.transitions)
    assert report.totals == summed and summed.count == 9
    assert breakdown(report) == summed.breakdown(report.total_wall)
    b = breakdown(report)
    records = report.transitions
    assert b["dispatch_exec_sim"] > 0 and b["move_sim"] > 0
    assert b["dispatch_exec_sim"] == pytest.approx(sum(r.exec_device for r in records))
    assert b["move_sim"] == pytest.approx(sum(r.move_device for r in records))
    assert b["planner_limit"] == pytest.approx(sum(r.planner_limit for r in records))
    assert b["other_per_transition"] == pytest.approx(b["other_wall"] / 9)
    assert RunTotals.from_json(json.loads(json.dumps(summed.to_json()))) == summed


def test_a_run_without_end_keeps_its_last_records_and_the_sums_of_all(monkeypatch):
    monkeypatch.setattr(controller_mod, "KEPT_RECORDS", 5)
    report = _run(0, stop_after=12)
    assert report.totals.count == 12
    assert [r.index for r in report.transitions] == list(range(7, 12))
    b = breakdown(report)
    whole = _run(12)      # the same run, every record kept
    assert b["dispatch_exec_sim"] == pytest.approx(breakdown(whole)["dispatch_exec_sim"])
    assert b["dispatch_exec_sim"] > sum(r.exec_device for r in report.transitions)
    assert b["other_per_transition"] == pytest.approx(b["other_wall"] / 12)
    assert "12 transition(s) (the last 5 listed)" in table(report)
    data = json.loads(to_json(report))
    assert data["transition_count"] == 12 and len(data["transitions"]) == 5
    again = from_json(to_json(report))
    assert again.totals == report.totals and breakdown(again)["dispatch_exec_sim"] == b["dispatch_exec_sim"]


def test_a_run_with_a_count_keeps_every_record():
    report = _run(30)
    assert len(report.transitions) == 30 == report.totals.count


def test_the_view_tracker_keeps_its_last_records_and_sums_all(monkeypatch):
    monkeypatch.setattr(app_state, "MAX_RECORDS", 4)
    program = load_program(FARM)
    sent = []
    tracker = AppStateTracker(program, sent.append)
    report = _run(10)
    for r in report.transitions:
        tracker.on_transition(r)
    msg = sent[-1]
    assert msg["transition_count"] == 10
    assert [r["index"] for r in msg["records"]] == [6, 7, 8, 9]
    assert msg["breakdown"]["dispatch_exec_sim"] == pytest.approx(breakdown(report)["dispatch_exec_sim"])
    assert msg["breakdown"]["move_sim"] == pytest.approx(breakdown(report)["move_sim"])


def test_a_resume_reads_every_stored_record_and_keeps_the_last(tmp_path):
    program = load_program(FARM)
    world = World(facts=[empty()])
    with fresh_store(tmp_path / "farm.db", identity_of(program=program)) as store:
        first = AppController(program, world, world, world, ControllerConfig(transitions=8),
                              progress=StoreProgress(store)).run()
        stored = load_progress(store, keep=3)
        assert stored.totals == first.totals and stored.totals.count == 8
        assert [r.index for r in stored.records] == [5, 6, 7]
        assert [r.index for r in stored_records(store)] == list(range(8))
        assert load_progress(store).records == first.transitions
        # the resumed run counts on from 8 and its sums cover both parts
        second = AppController(program, world, world, world, ControllerConfig(transitions=11),
                               progress=StoreProgress(store), resume=stored).run()
    assert second.completed and second.totals.count == 11
    assert [r.index for r in second.transitions] == [5, 6, 7, 8, 9, 10]
    assert second.totals == first.totals.plus(second.transitions[3]).plus(second.transitions[4]).plus(
        second.transitions[5])


def test_resume_progress_without_totals_sums_its_records():
    program = load_program(FARM)
    world = World(facts=[empty()])
    first = _run(4)
    resume = Progress(first.final_state, first.history, records=first.transitions)
    report = AppController(program, world, world, world, ControllerConfig(transitions=6), resume=resume).run()
    assert report.totals.count == 6 and len(report.transitions) == 6
