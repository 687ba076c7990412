"""Loop timing statistics from explicit times."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmctl.core.timing import LoopTimer, percentile_rows


def test_regular_ticks_give_the_period_and_no_late_ticks() -> None:
    timer = LoopTimer(0.01, window=100)
    for k in range(50):
        t = k * 0.01
        timer.record(t, t, t + 0.0002)
    snap = timer.snapshot()
    assert snap.ticks == 50
    assert snap.period_mean_ms == pytest.approx(10.0)
    assert snap.period_p99_ms == pytest.approx(10.0)
    assert snap.compute_mean_us == pytest.approx(200.0)
    assert snap.late_ticks == 0


def test_a_late_tick_is_counted_and_shows_in_p99() -> None:
    timer = LoopTimer(0.01, window=100)
    t = 0.0
    for k in range(100):
        deadline = k * 0.01
        t = deadline + (0.03 if k == 60 else 0.0)
        timer.record(t, deadline, t + 0.0001)
    snap = timer.snapshot()
    assert snap.late_ticks == 1
    assert snap.period_p99_ms > 10.5  # one 40 ms gap among 99 periods lifts the p99


def test_first_tick_has_no_period() -> None:
    timer = LoopTimer(0.01)
    assert math.isnan(timer.record(1.0, 1.0, 1.0))
    assert timer.snapshot().ticks == 1
    assert timer.snapshot().period_mean_ms == 0.0


def test_window_keeps_only_recent_samples() -> None:
    timer = LoopTimer(0.01, window=10)
    t = 0.0
    for _ in range(20):
        t += 0.05
        timer.record(t, t, t)
    for _ in range(20):
        t += 0.01
        timer.record(t, t, t)
    assert timer.snapshot().period_mean_ms == pytest.approx(10.0)


def test_rejects_nonsense() -> None:
    with pytest.raises(ValueError, match="period_s"):
        LoopTimer(0.0)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.floats(0.0, 1e3, allow_nan=False, allow_subnormal=False), min_size=2, max_size=60
    ).filter(lambda v: len(v) % 2 == 0),
    st.sampled_from([0.0, 1.0, 50.0, 95.0, 99.0, 100.0]),
)
def test_percentile_rows_is_numpys_linear_percentile(values: list[float], q: float) -> None:
    samples = np.array(values).reshape(2, -1)
    assert percentile_rows(samples, q) == np.percentile(samples, q, axis=1).tolist()
