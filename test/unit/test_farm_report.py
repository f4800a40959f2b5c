"""``farm_report REPORT.json``'s last line says how the run ended (issue 25 item 4): completed N of N,
stopped after N of M (why, and the transition the stop interrupted), or failed (why), from reports
built as the app_controller node builds them (app.report.to_json with the node's config)."""
import json
from dataclasses import replace

from farmbot_rosplan.app.controller import ActionRecord, AppController, ControllerConfig, DispatchOutcome
from farmbot_rosplan.app.loader import load_program
from farmbot_rosplan.cli import farm_report

from test_app_controller import FARM, World, empty

SIGINT = "stopped by a shutdown (SIGINT) before the run ended"   # as ros/app_controller.py rewrites it


class StopInDispatch(World):
    """The stop (Ctrl-C) comes during the dispatch of transition number ``at`` (0-based): its move
    finished, the dispatcher sent no further action."""

    def __init__(self, at, **kw):
        super().__init__(facts=[empty()], **kw)
        self.at, self.dispatches, self.ctl = at, 0, None

    def dispatch(self, after_action):
        self.dispatches += 1
        if self.dispatches <= self.at:
            return super().dispatch(after_action)
        self.ctl.request_stop()
        move = ActionRecord(0, "move", ("a", "b"), wall=3.0, device=3.0, succeeded=True)
        return DispatchOutcome(False, False, "cancelled before action [1] (water_plant a)", (move,))


def _report_file(tmp_path, report, transitions):
    path = tmp_path / "report.json"
    config = {"app_path": "farm.json", "planner": "lama", "planner_time_limit": 5.0,
              "transitions": transitions, "time_scale": float("inf")}
    path.write_text(farm_report_json(report, config))
    return path


def farm_report_json(report, config):
    from farmbot_rosplan.app.report import to_json
    return to_json(report, config)


def _run_farm_report(path, capsys):
    code = farm_report.main([str(path)])
    out = capsys.readouterr().out.rstrip("\n").splitlines()
    return code, out


def test_a_completed_run_ends_with_completed_n_of_n(tmp_path, capsys):
    world = World(facts=[empty()])
    report = AppController(load_program(FARM), world, world, world, ControllerConfig(transitions=21)).run()
    code, out = _run_farm_report(_report_file(tmp_path, report, 21), capsys)
    assert code == 0
    assert out[-1] == "completed 21 of 21 transition(s)"
    assert sum(line.startswith("[") for line in out) == 21


def test_a_run_stopped_by_ctrl_c_says_so_and_names_the_interrupted_transition(tmp_path, capsys):
    world = StopInDispatch(at=2)
    world.ctl = AppController(load_program(FARM), world, world, world, ControllerConfig(transitions=21))
    report = world.ctl.run()
    report = replace(report, stop_reason=SIGINT)       # what the node writes after a SIGINT
    code, out = _run_farm_report(_report_file(tmp_path, report, 21), capsys)
    assert code == 2
    assert out[-1] == (f"stopped after 2 of 21 transition(s): {SIGINT}; interrupted: d2 (p2 -> p1) after "
                       f"1 action(s) (move 1): cancelled before action [1] (water_plant a); "
                       f"it stays pending, and a resume replans it")
    assert "completed" not in out[-1]


def test_a_run_without_end_stopped_by_ctrl_c_is_not_called_completed(tmp_path, capsys):
    # the case the issue saw: transitions:=0 ends only by a stop, and the report's "completed" is true
    world = StopInDispatch(at=3)         # (goals that already hold need no dispatch: the first cycle)
    world.ctl = AppController(load_program(FARM), world, world, world, ControllerConfig(transitions=0))
    report = replace(world.ctl.run(), stop_reason=SIGINT)
    assert report.completed
    code, out = _run_farm_report(_report_file(tmp_path, report, 0), capsys)
    assert code == 0
    assert out[-1].startswith(f"stopped after 3 transition(s) (a run without end): {SIGINT}; interrupted: d3 ")
    assert "completed" not in out[-1]


def test_a_stop_between_transitions_has_nothing_interrupted(tmp_path, capsys):
    world = World(facts=[empty()])
    ctl = None

    def on_transition(rec):
        if rec.index == 2:
            ctl.request_stop()
    ctl = AppController(load_program(FARM), world, world, world, ControllerConfig(transitions=21),
                        on_transition=on_transition)
    report = ctl.run()
    code, out = _run_farm_report(_report_file(tmp_path, report, 21), capsys)
    assert code == 2 and out[-1] == "stopped after 3 of 21 transition(s): stop requested"


def test_a_failed_run_says_failed_and_why(tmp_path, capsys):
    world = World(facts=[empty()], plan_fails={"lama", "lama-first"})
    report = AppController(load_program(FARM), world, world, world, ControllerConfig(transitions=21)).run()
    code, out = _run_farm_report(_report_file(tmp_path, report, 21), capsys)
    assert code == 2
    assert out[-1].startswith("failed in transition 1 of 21: transition d0 (p0 -> p1) failed: "), out[-1]
    assert "unsolvable" in out[-1]


def test_a_report_without_its_config_still_counts(tmp_path, capsys):
    world = World(facts=[empty()])
    report = AppController(load_program(FARM), world, world, world, ControllerConfig(transitions=4)).run()
    path = tmp_path / "report.json"
    data = json.loads(farm_report_json(report, {}))
    del data["config"]
    path.write_text(json.dumps(data))
    code, out = _run_farm_report(path, capsys)
    assert code == 0 and out[-1] == "completed 4 transition(s)"


def test_a_missing_report_is_one_line_naming_it(tmp_path, capsys):
    missing = tmp_path / "nowhere" / "report.json"
    assert farm_report.main([str(missing)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(missing) in err[0]


REPORTS = __import__("pathlib").Path(__file__).parent / "data" / "reports"


def test_real_reports_of_farm_launch(capsys):
    # written by `roslaunch farmbot_rosplan farm.launch domain:=classical planner:=ff transitions:=8`,
    # SIGINT to its process group after 3 transitions, and by the same with transitions:=3 to its end
    code, out = _run_farm_report(REPORTS / "stopped_by_sigint.json", capsys)
    assert code == 2
    assert out[-1] == ("stopped after 3 of 8 transition(s): stopped by a shutdown (SIGINT) before the run ended; "
                       "interrupted: d3 (p1 -> p3) after 28 action(s) (detect_weed 13, move 14, put_down_tool 1): "
                       "cancelled before action [28] (move position5 position10); "
                       "it stays pending, and a resume replans it")
    code, out = _run_farm_report(REPORTS / "completed_3.json", capsys)
    assert code == 0 and out[-1] == "completed 3 of 3 transition(s)"
