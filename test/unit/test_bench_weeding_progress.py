"""``bench_weeding`` says what it does before its slow parts (the staging through the simulated
FarmBot, then the solves) and shows a progress bar over the solves on stderr (issue 25 item 6:
on its defaults it ran about 10 minutes without a word)."""
import pytest

from farmbot_rosplan.cli import bench_weeding

pytestmark = [pytest.mark.planners, pytest.mark.broker]


def test_progress_over_the_solves(capsys):
    args = ["--garden", "small", "--rounds", "1", "--planners", "ff", "--repeats", "2"]
    assert bench_weeding.main(args) == 0
    out, err = capsys.readouterr()
    assert out.splitlines()[0] == ("small: growing 1 weed(s) around each of 15 plants and detecting them "
                                   "through the simulated FarmBot, then 4 solves (time limit 60 s)")
    assert "bench_weeding: 100%" in err and "4/4" in err and "ff classical d4 #2" in err
    assert bench_weeding.main(args + ["--no-progress"]) == 0
    assert "bench_weeding:" not in capsys.readouterr().err
