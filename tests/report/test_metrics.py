"""Step-response metrics and setpoint-step detection on synthetic samples."""

from __future__ import annotations

import math

import pytest

from swarmctl.report.metrics import find_steps, percentile, rms, step_response, summarize

DT = 0.01


def _first_order(tau: float, n: int, start: int) -> tuple[list[float], list[float | None]]:
    times = [i * DT for i in range(n)]
    values: list[float | None] = [
        0.0 if i < start else 1.0 - math.exp(-(i - start) * DT / tau) for i in range(n)
    ]
    return times, values


def test_first_order_rise_and_settling_match_theory() -> None:
    times, values = _first_order(tau=0.5, n=800, start=100)
    r = step_response(
        times, values, axis="x", start_s=1.0, end_s=8.0, initial=0.0, target=1.0, band_m=0.05
    )
    assert r.rise_time_s == pytest.approx(0.5 * math.log(9), abs=0.02)  # 10 %→90 % = τ ln 9
    assert r.settling_time_s == pytest.approx(0.5 * math.log(20), abs=0.02)  # within 5 %
    assert r.overshoot_m == 0.0
    assert r.steady_state_error_m == pytest.approx(0.0, abs=1e-3)


def test_overshoot_and_negative_steps() -> None:
    times = [i * DT for i in range(300)]
    values: list[float | None] = [-(1.0 + 0.2 * math.exp(-t) * math.sin(5 * t)) for t in times]
    r = step_response(
        times, values, axis="z", start_s=0.0, end_s=3.0, initial=0.0, target=-1.0, band_m=0.01
    )
    assert r.overshoot_m == pytest.approx(max(0.0, -min(v + 1.0 for v in values if v)), abs=1e-9)
    assert r.overshoot_m > 0.1
    assert r.overshoot_pct == pytest.approx(100 * r.overshoot_m)


def test_never_settling_is_none() -> None:
    times = [i * DT for i in range(100)]
    values: list[float | None] = [0.0] * 100
    r = step_response(
        times, values, axis="y", start_s=0.0, end_s=1.0, initial=0.0, target=1.0, band_m=0.05
    )
    assert r.settling_time_s is None
    assert r.rise_time_s is None


def test_find_steps_sees_a_ramp_and_ignores_noise() -> None:
    times = [i * DT for i in range(600)]
    setpoints = []
    for i, _t in enumerate(times):
        noise = 0.0002 * math.sin(i * 1.7)
        x = 0.0 if i < 200 else min(0.5, (i - 200) * 0.005)
        setpoints.append((x + noise, noise, 0.5))
    steps = find_steps(times, setpoints, min_size_m=0.1)
    assert len(steps) == 1
    assert steps[0].start_s == pytest.approx(2.0, abs=0.02)
    assert steps[0].end_s == pytest.approx(3.0, abs=0.03)
    assert steps[0].target[0] == pytest.approx(0.5, abs=0.002)
    assert steps[0].window_end_s == times[-1]


def test_find_steps_ends_at_a_missing_setpoint() -> None:
    times = [i * DT for i in range(100)]
    setpoints = [None if i > 60 else (0.0, 0.0, 0.0 if i < 30 else 1.0) for i in range(100)]
    steps = find_steps(times, setpoints)
    assert len(steps) == 1
    assert steps[0].start_s == pytest.approx(0.29)
    assert steps[0].window_end_s == pytest.approx(0.60)


def test_summaries() -> None:
    assert rms([]) is None
    assert rms([3.0, 4.0]) == pytest.approx(math.sqrt(12.5))
    assert percentile(list(range(1, 101)), 0.99) == 99
    summary = summarize([1.0, None, 3.0, float("nan")])
    assert (summary.mean, summary.max) == (2.0, 3.0)
    assert summarize([]).mean is None
