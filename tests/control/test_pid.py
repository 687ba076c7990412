"""VectorPid: Appendix A arithmetic, anti-windup, derivative filter, clamps, independence."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarmctl.config.schema import PidGains
from swarmctl.control import VectorPid


def test_one_step_is_the_appendix_a_formula() -> None:
    pid = VectorPid([PidGains(kp=2.0, ki=3.0, kd=0.5, i_limit=10.0)])
    pid.step([1.0], 0.01)  # first step: no derivative
    out = pid.step([1.5], 0.02)
    integ = 1.0 * 0.01 + 1.5 * 0.02
    deriv = (1.5 - 1.0) / 0.02
    expected = 2.0 * 1.5 + 3.0 * integ + 0.5 * deriv
    assert out[0] == pytest.approx(expected)
    terms = pid.terms
    assert terms.p[0] == pytest.approx(3.0)
    assert terms.i[0] == pytest.approx(3.0 * integ)
    assert terms.d[0] == pytest.approx(0.5 * deriv)
    assert terms.output[0] == pytest.approx(expected)


def test_first_step_does_not_kick_the_derivative() -> None:
    pid = VectorPid([PidGains(kp=1.0, ki=0.0, kd=100.0)])
    out = pid.step([0.5], 0.01)
    assert out[0] == pytest.approx(0.5)
    assert pid.terms.d[0] == 0.0
    # the second step differentiates against the first error, not against zero
    pid.step([0.5], 0.01)
    assert pid.terms.d[0] == 0.0


def test_reset_makes_the_next_step_a_first_step_again() -> None:
    pid = VectorPid([PidGains(kp=1.0, ki=1.0, kd=10.0)] * 2)
    pid.step([1.0, 1.0], 0.01)
    pid.step([2.0, 2.0], 0.01)
    pid.reset([True, False])
    assert pid.integral[0] == 0.0
    assert pid.integral[1] > 0.0
    pid.step([3.0, 3.0], 0.01)
    assert pid.terms.d[0] == 0.0  # reset channel: no kick from 0 → 3
    assert pid.terms.d[1] == pytest.approx(10.0 * 1.0 / 0.01)


def test_integral_is_clamped_and_recovers_at_once_anti_windup() -> None:
    pid = VectorPid([PidGains(kp=0.0, ki=1.0, kd=0.0, i_limit=0.2)])
    for _ in range(1000):  # 10 s of a 1 m error would be 10 m·s without the clamp
        pid.step([1.0], 0.01)
    assert pid.integral[0] == pytest.approx(0.2)
    assert pid.terms.i[0] == pytest.approx(0.2)
    for _ in range(5):
        pid.step([-1.0], 0.01)
    assert pid.integral[0] == pytest.approx(0.15)  # unwinds from the clamp, not from 10
    for _ in range(1000):
        pid.step([-1.0], 0.01)
    assert pid.integral[0] == pytest.approx(-0.2)


def test_output_clamp_and_zero_means_none() -> None:
    pid = VectorPid([PidGains(kp=100.0, ki=0.0, kd=0.0, out_limit=15.0), PidGains(100.0, 0, 0)])
    out = pid.step([1.0, 1.0], 0.01)
    assert out[0] == 15.0
    assert out[1] == 100.0
    out = pid.step([-1.0, -1.0], 0.01)
    assert out[0] == -15.0
    assert pid.terms.p[0] == -100.0  # the terms are logged unclamped, the output is clamped


def test_different_gains_in_one_vector_stay_independent() -> None:
    gains = [PidGains(kp=1.0, ki=0.0, kd=0.0), PidGains(kp=10.0, ki=5.0, kd=0.1, i_limit=9.0)]
    both = VectorPid(gains)
    alone = [VectorPid([g]) for g in gains]
    rng = np.random.default_rng(1)
    for _ in range(50):
        errors = rng.normal(size=2)
        dts = rng.uniform(0.005, 0.03, size=2)
        out = both.step(errors, dts)
        for index in range(2):
            single = alone[index].step([errors[index]], dts[index])
            assert out[index] == pytest.approx(single[0], rel=1e-12, abs=1e-12)


def test_two_dimensional_channels_per_vehicle() -> None:
    a, b = PidGains(1.0, 0.0, 0.0), PidGains(2.0, 0.0, 0.0)
    pid = VectorPid([[a, b], [b, a]])
    assert pid.shape == (2, 2)
    out = pid.step(np.ones((2, 2)), 0.01)
    assert out.tolist() == [[1.0, 2.0], [2.0, 1.0]]


def test_dt_is_the_real_time_between_samples() -> None:
    pid = VectorPid([PidGains(kp=0.0, ki=1.0, kd=1.0, i_limit=10.0)] * 2)
    pid.step([0.0, 0.0], [0.01, 0.01])
    pid.step([0.3, 0.3], [0.01, 0.03])  # the second vehicle's sample came 30 ms later
    assert pid.integral.tolist() == pytest.approx([0.003, 0.009])
    assert pid.terms.d.tolist() == pytest.approx([30.0, 10.0])


def test_no_new_sample_holds_state_and_output() -> None:
    pid = VectorPid([PidGains(kp=1.0, ki=1.0, kd=1.0)] * 2)
    pid.step([1.0, 1.0], 0.01)
    first = pid.step([2.0, 2.0], 0.01)
    held = pid.step([5.0, 5.0], [0.0, 0.01])
    assert held[0] == first[0]
    assert held[1] != first[1]
    # the held channel's next real step differentiates against its last *used* error (2.0)
    pid.step([3.0, 3.0], [0.01, 0.01])
    assert pid.terms.d[0] == pytest.approx((3.0 - 2.0) / 0.01)


def test_derivative_low_pass_matches_first_order_response() -> None:
    cutoff = 5.0
    dt = 0.01
    pid = VectorPid([PidGains(kp=0.0, ki=0.0, kd=1.0, d_filter_hz=cutoff)])
    pid.step([0.0], dt)
    ramp_slope = 2.0  # a ramp error has a constant raw derivative of 2.0
    values = [float(pid.step([ramp_slope * dt * k], dt)[0]) for k in range(1, 200)]
    tau = 1.0 / (2.0 * math.pi * cutoff)
    alpha = dt / (dt + tau)
    assert values[0] == pytest.approx(alpha * ramp_slope)
    assert values[1] == pytest.approx(alpha * ramp_slope * (1 + (1 - alpha)))
    assert values[-1] == pytest.approx(ramp_slope, rel=1e-6)


def test_derivative_filter_cuts_mocap_noise() -> None:
    """sim.md §4: kd 22 on raw 100 Hz differences turns 0.5 mm noise into ≈1.7° RMS."""
    rng = np.random.default_rng(7)
    noise = rng.normal(0.0, 0.0005, size=(3000, 1))
    raw = VectorPid([PidGains(kp=0.0, ki=0.0, kd=22.0)])
    filtered = VectorPid([PidGains(kp=0.0, ki=0.0, kd=22.0, d_filter_hz=5.0)])
    raw_out = np.array([raw.step(-n, 0.01)[0] for n in noise])
    filtered_out = np.array([filtered.step(-n, 0.01)[0] for n in noise])
    raw_rms = float(np.sqrt(np.mean(raw_out**2)))
    assert raw_rms == pytest.approx(22 * 0.0005 * math.sqrt(2) / 0.01, rel=0.05)
    assert float(np.sqrt(np.mean(filtered_out**2))) < raw_rms / 3


def test_wrapped_channel_differentiates_across_180() -> None:
    pid = VectorPid([PidGains(kp=0.0, ki=0.0, kd=1.0)], wrap=360.0)
    pid.step([179.0], 0.01)
    pid.step([-179.0], 0.01)  # a 2° change, not −358°
    assert pid.terms.d[0] == pytest.approx(2.0 / 0.01)


def test_bad_gain_grids_are_rejected() -> None:
    with pytest.raises(ValueError, match="at least one channel"):
        VectorPid([])
    with pytest.raises(ValueError, match="same length"):
        VectorPid([[PidGains(1, 0, 0)], [PidGains(1, 0, 0), PidGains(1, 0, 0)]])
    with pytest.raises(ValueError, match="negative"):
        VectorPid([PidGains(1, 0, 0, i_limit=-1.0)])


def test_terms_are_not_overwritten_by_later_steps() -> None:
    pid = VectorPid([PidGains(kp=1.0, ki=0.0, kd=0.0)])
    pid.step([1.0], 0.01)
    kept = pid.terms
    pid.step([2.0], 0.01)
    assert kept.p[0] == 1.0
    assert pid.terms.p[0] == 2.0
