"""The two percentile methods the benchmarks report, told apart on the same samples."""
import math

from farmbot_rosplan.stats import percentile_interpolated, percentile_nearest_rank


def test_interpolated_lies_between_samples_nearest_rank_is_a_sample():
    values = [4.0, 1.0, 3.0, 2.0]
    assert percentile_interpolated(values, 0.5) == 2.5
    assert percentile_nearest_rank(values, 0.5) == 3.0          # rank round(1.5) = 2 (half to even)
    ten = [float(v) for v in range(1, 11)]
    assert math.isclose(percentile_interpolated(ten, 0.95), 9.55)
    assert percentile_nearest_rank(ten, 0.95) == 10.0           # rank round(8.55) = 9


def test_the_ends_and_no_samples():
    values = [5.0, 7.0, 6.0]
    for pick in (percentile_interpolated, percentile_nearest_rank):
        assert pick(values, 0.0) == 5.0 and pick(values, 1.0) == 7.0
        assert math.isnan(pick([], 0.5))
