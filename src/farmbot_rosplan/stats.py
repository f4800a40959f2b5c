"""Percentiles of benchmark samples, by two named methods.

Both take ``q`` as a fraction (0.5 is the median, 0.95 the 95th percentile) and
answer NaN for no samples. They differ between ranks:

- ``percentile_interpolated``: linear interpolation between the two closest
  ranks (NumPy's default, ``method="linear"``; Hyndman and Fan's type 7).
  The FarmBot latency benchmark (``bench/farmbot.py``) reports these.
- ``percentile_nearest_rank``: the sample at rank ``round(q * (n - 1))``
  (Python's round, half to even), always one of the samples. The ROSPlan
  benchmark (``ros/bench_rosplan.py``) reports these.
"""
from __future__ import annotations

import math
from typing import Sequence


def percentile_interpolated(values: Sequence[float], q: float) -> float:
    """The ``q`` quantile (0 <= q <= 1), linearly interpolated between the closest ranks."""
    s = sorted(values)
    if not s:
        return math.nan
    k = (len(s) - 1) * q
    lo, hi = math.floor(k), math.ceil(k)
    return s[lo] + (s[hi] - s[lo]) * (k - lo)


def percentile_nearest_rank(values: Sequence[float], q: float) -> float:
    """The sample at rank ``round(q * (n - 1))`` of the sorted values (0 <= q <= 1), clamped to the ends."""
    ordered = sorted(values)
    if not ordered:
        return math.nan
    index = min(len(ordered) - 1, max(0, int(round(q * (len(ordered) - 1)))))
    return ordered[index]
