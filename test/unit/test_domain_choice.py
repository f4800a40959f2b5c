"""Issue 20 item 2: farm.launch's domain:=auto (its default) picks the domain by the garden's size,
says what it picked and why, and writes it where domain_path points; an explicit domain wins."""
import json

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.cli import prepare_world
from farmbot_rosplan.errors import FarmbotRosplanError
from farmbot_rosplan.garden.choice import CHOSEN_DOMAIN_FILE, TASK_ABOVE, choose_domain, resolved_domain
from farmbot_rosplan.pddl.reader import load_domain, load_problem
from farmbot_rosplan.store.lock import RunLock


def grid(tmp_path, n):
    data = json.loads((paths.GARDENS_DIR / "large.json").read_text())
    z = data["positions"][0].get("z", 0)
    data["name"] = f"grid{n}"
    data["positions"] = [{"name": f"position{k + 1}", "x": 200 + (k % 40) * 130, "y": 100 + (k // 40) * 60, "z": z}
                         for k in range(n)]
    path = tmp_path / f"grid{n}.json"
    path.write_text(json.dumps(data))
    return str(path)


def check(capsys, **values):
    code = prepare_world.check([f"{k}:={v}" for k, v in values.items()])
    return code, capsys.readouterr().err


def test_the_thesis_gardens_keep_the_cost_domain_and_a_larger_one_gets_the_task_level():
    assert choose_domain("small").domain == "cost" and choose_domain("small").positions == 15
    assert choose_domain("large").domain == "cost" and choose_domain("large").positions == 50
    assert TASK_ABOVE >= 50


def test_the_threshold_is_between_its_two_sizes(tmp_path):
    assert choose_domain(grid(tmp_path, TASK_ABOVE)).domain == "cost"
    choice = choose_domain(grid(tmp_path, TASK_ABOVE + 1))
    assert choice.domain == "task"
    assert f"{TASK_ABOVE + 1} positions, more than {TASK_ABOVE}" in choice.line()
    assert resolved_domain("classical", grid(tmp_path, 200)) == "classical"     # explicit wins


def test_the_check_says_what_it_picked_and_writes_it_where_domain_path_points(tmp_path, capsys):
    garden, work = grid(tmp_path, 120), tmp_path / "work"
    code, err = check(capsys, garden=garden, domain="auto", planner="lama-first", fallback_planner="lama-first",
                      work_dir=work)
    assert code == 0, err
    assert f"domain:=auto picked domain:=task for garden {garden}: 120 positions" in err
    written = work / CHOSEN_DOMAIN_FILE
    assert written.read_text() == paths.domain_path("task").read_text()
    assert load_domain(written).name == load_domain(paths.domain_path("task")).name

    code, err = check(capsys, garden="large", domain="auto", planner="lama-first", work_dir=work)
    assert code == 0, err
    assert "picked domain:=cost for garden large: 50 positions, at most 50" in err
    assert written.read_text() == paths.domain_path("cost").read_text()


def test_an_explicit_domain_is_not_picked_and_nothing_is_written(tmp_path, capsys):
    work = tmp_path / "work"
    code, err = check(capsys, garden=grid(tmp_path, 120), domain="cost", planner="lama-first", work_dir=work)
    assert code == 0, err
    assert "picked" not in err
    assert not (work / CHOSEN_DOMAIN_FILE).exists()


def test_a_planner_refused_on_the_picked_domain_says_which_was_picked(tmp_path, capsys):
    work = tmp_path / "work"
    code, err = check(capsys, garden="small", domain="auto", planner="ff", work_dir=work)
    assert code == 2
    assert "picked domain:=cost" in err and "planner:=ff cannot read the cost domain" in err
    assert not (work / CHOSEN_DOMAIN_FILE).exists()


def test_a_garden_too_large_is_refused_naming_the_file_and_the_limit(tmp_path, capsys):
    data = json.loads((paths.GARDENS_DIR / "large.json").read_text())
    data["positions"] = [{"name": f"p{k}", "x": k % 1000, "y": k // 1000, "z": 0} for k in range(6000)]
    garden = tmp_path / "huge.json"
    garden.write_text(json.dumps(data))
    work = tmp_path / "work"
    code, err = check(capsys, garden=garden, domain="auto", planner="lama-first", work_dir=work)
    assert code == 2
    assert str(garden) in err and "at most 5000" in err, err
    assert not work.exists()
    with pytest.raises(FarmbotRosplanError):
        choose_domain(str(garden))


def test_a_work_dir_in_use_is_not_written_under_its_run(tmp_path, capsys):
    work = tmp_path / "work"
    work.mkdir()
    lock = RunLock(work, "test").acquire()
    try:
        code, err = check(capsys, garden=grid(tmp_path, 120), domain="auto", planner="lama-first", work_dir=work)
    finally:
        lock.release()
    assert code == 2 and str(work) in err, err
    assert not (work / CHOSEN_DOMAIN_FILE).exists()


def test_the_other_steps_resolve_auto_the_same_way(tmp_path, capsys):
    garden, out = grid(tmp_path, 120), tmp_path / "out" / "initial-world.pddl"
    assert prepare_world.main(["--what", "problem", "--garden", garden, "--domain", "auto", "-o", str(out)]) == 0
    problem = load_problem(out, load_domain(paths.domain_path("task")))
    assert problem.domain_name == load_domain(paths.domain_path("task")).name
