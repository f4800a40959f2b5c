"""``python -m farmbot_rosplan.bench.time_bound`` with a report it cannot use says so in one line that
names the path, exit 2, before it spends time on the bound (issue 25 item 5)."""
import json

import pytest

from farmbot_rosplan.bench import time_bound


def _fails(capsys, argv):
    assert time_bound.main(argv) == 2
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()
    assert captured.out == "" and len(err) == 1, captured
    return err[0]


def test_a_report_that_does_not_exist_is_one_line_naming_it(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(time_bound, "bounds", lambda name: pytest.fail("the bound was computed"))
    missing = tmp_path / "logs" / "report.json"
    assert _fails(capsys, [str(missing)]) == f"time_bound: {missing}: no such report file"


def test_a_file_that_is_not_a_report_names_the_path_and_the_line(tmp_path, capsys):
    bad = tmp_path / "report.json"
    bad.write_text('{"transitions": [\n  oops]}')
    assert _fails(capsys, [str(bad)]).startswith(f"time_bound: {bad}:2: not a run report: invalid JSON")
    bad.write_text(json.dumps({"config": {}}))
    assert _fails(capsys, [str(bad)]) == f"time_bound: {bad}: not a run report: no list of transitions"


def test_an_unknown_garden_is_one_line(capsys):
    assert "no such garden file" in _fails(capsys, ["--garden", "no-such-garden"])


def test_a_report_is_compared_with_the_bound(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(time_bound, "bounds", lambda name: {
        "plants": 2, "z_tray": 1.0, "d0": 10.0, "visit_all": 4.0, "exact": True, "method": "test",
        "program_21": 90.0})
    report = tmp_path / "report.json"
    report.write_text(json.dumps({"transitions": [
        {"name": "d0", "move_device": 20.0, "actions": {}},
        {"name": "d2", "move_device": 5.0, "actions": {"water_plant": 1}},     # not every plant: left out
        {"name": "d1", "move_device": 8.0, "actions": {}}]}))
    empty = tmp_path / "refused.json"
    empty.write_text(json.dumps({"transitions": []}))     # a refused start: no division by zero
    assert time_bound.main(["--garden", "small", str(report), str(empty)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-2] == (f"{report}: 3 transitions, move 33.0 s, bound 14.0 s (2.36x); "
                       f"60 % of its move time is 19.8 s; left out: d2")
    assert out[-1].startswith(f"{empty}: 0 transitions, move 0.0 s, bound 0.0 s (no transition it bounds)")
