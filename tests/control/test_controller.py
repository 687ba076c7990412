"""CascadeController: output signs (sim.md §2.1), heading rotation, clamps, inactive vehicles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarmctl.config.schema import GainProfile, PidGains
from swarmctl.control import AXES, DEFAULT_TILT_LIMIT_DEG, THRUST_MAX, CascadeController

P_ONLY = GainProfile(
    name="p-only",
    xy=PidGains(kp=10.0, ki=0.0, kd=0.0),
    z=PidGains(kp=10000.0, ki=0.0, kd=0.0),
    yaw=PidGains(kp=2.0, ki=0.0, kd=0.0),
    hover_thrust=38800,
)


def one_step(
    error_world: tuple[float, float, float],
    yaw_deg: float = 0.0,
    yaw_error_deg: float = 0.0,
    profile: GainProfile = P_ONLY,
):
    controller = CascadeController([profile])
    position = np.array([[1.0, 2.0, 0.5]])
    return controller.step(
        position,
        [math.radians(yaw_deg)],
        position + np.array(error_world),
        [yaw_deg + yaw_error_deg],
        [True],
        0.01,
    )


def test_body_forward_error_gives_positive_pitch() -> None:
    out = one_step((0.1, 0.0, 0.0))
    assert out.pitch[0] == pytest.approx(1.0)
    assert out.roll[0] == pytest.approx(0.0)


def test_body_left_error_gives_negative_roll() -> None:
    out = one_step((0.0, 0.1, 0.0))
    assert out.roll[0] == pytest.approx(-1.0)
    assert out.pitch[0] == pytest.approx(0.0)


@pytest.mark.parametrize(
    ("error", "pitch", "roll"),
    [
        # yawed 90° CCW the nose points along world +y and the left side along world −x
        ((0.0, 0.1, 0.0), 1.0, 0.0),
        ((0.0, -0.1, 0.0), -1.0, 0.0),
        ((-0.1, 0.0, 0.0), 0.0, -1.0),
        ((0.1, 0.0, 0.0), 0.0, 1.0),
    ],
)
def test_errors_are_rotated_into_the_heading(error, pitch, roll) -> None:
    out = one_step(error, yaw_deg=90.0)
    assert out.pitch[0] == pytest.approx(pitch, abs=1e-12)
    assert out.roll[0] == pytest.approx(roll, abs=1e-12)


def test_height_error_adds_to_hover_thrust() -> None:
    assert one_step((0.0, 0.0, 0.1)).thrust[0] == 38800 + 1000
    assert one_step((0.0, 0.0, -0.1)).thrust[0] == 38800 - 1000
    assert one_step((0.0, 0.0, 0.0)).thrust.dtype.kind == "i"


def test_thrust_is_clamped_to_zero_and_the_commander_cap() -> None:
    assert one_step((0.0, 0.0, 5.0)).thrust[0] == THRUST_MAX
    assert one_step((0.0, 0.0, -5.0)).thrust[0] == 0


def test_positive_yaw_error_gives_negative_yawrate() -> None:
    """A CCW (mocap-positive) error needs a CCW turn; +yawrate is clockwise (sim.md §2.1)."""
    assert one_step((0, 0, 0), yaw_error_deg=10.0).yawrate[0] == pytest.approx(-20.0)
    assert one_step((0, 0, 0), yaw_error_deg=-10.0).yawrate[0] == pytest.approx(20.0)


def test_yaw_error_wraps_the_short_way_round() -> None:
    # at 170° heading, a setpoint of −170° is 20° further CCW, not 340° CW
    controller = CascadeController([P_ONLY])
    out = controller.step([[0, 0, 1]], [math.radians(170.0)], [[0, 0, 1]], [-170.0], [True], 0.01)
    assert out.yawrate[0] == pytest.approx(-40.0)


def test_tilt_is_clamped_by_out_limit_or_the_default() -> None:
    assert one_step((5.0, 0.0, 0.0)).pitch[0] == DEFAULT_TILT_LIMIT_DEG
    limited = GainProfile("lim", PidGains(10.0, 0, 0, out_limit=8.0), P_ONLY.z, P_ONLY.yaw, 38800)
    out = one_step((5.0, 5.0, 0.0), yaw_deg=45.0, profile=limited)
    assert out.pitch[0] == pytest.approx(8.0)  # 8·√2 along the nose is clamped again to 8
    assert abs(out.roll[0]) < 1e-9


def test_inactive_and_non_finite_vehicles_get_zero_and_are_reset() -> None:
    profile = GainProfile("pi", PidGains(10, 10, 0), PidGains(10000, 1000, 0), P_ONLY.yaw, 38800)
    controller = CascadeController([profile] * 3)
    pos = np.array([[0.0, 0.0, 0.5]] * 3)
    sp = pos + 0.1
    for _ in range(10):
        controller.step(pos, [0, 0, 0], sp, [0, 0, 0], [True, True, True], 0.01)
    assert controller.z_trim[0] > 0
    bad = pos.copy()
    bad[2, 0] = math.nan
    out = controller.step(bad, [0, 0, 0], sp, [0, 0, 0], [True, False, True], 0.01)
    assert out.thrust.tolist()[1:] == [0, 0]
    assert out.roll[1] == out.pitch[1] == out.yawrate[1] == 0.0
    assert np.all(out.terms.p[1:] == 0.0)
    assert out.thrust[0] > 38800
    # back on: the integral starts from zero again
    out = controller.step(pos, [0, 0, 0], sp, [0, 0, 0], [True, True, True], 0.01)
    assert out.terms.i[1, 2] == pytest.approx(1000 * 0.1 * 0.01)
    assert out.terms.i[0, 2] == pytest.approx(1000 * 0.1 * 0.01 * 12)


def test_terms_columns_follow_axes() -> None:
    assert AXES == ("x", "y", "z", "yaw")
    out = one_step((0.1, 0.2, 0.3), yaw_error_deg=4.0)
    assert out.terms.p[0].tolist() == pytest.approx([1.0, 2.0, 3000.0, 8.0])


def test_no_new_sample_repeats_the_last_command() -> None:
    controller = CascadeController([P_ONLY])
    first = controller.step([[0, 0, 1]], [0], [[0.1, 0, 1]], [0], [True], 0.01)
    again = controller.step([[0, 0, 1]], [0], [[0.5, 0, 1]], [0], [True], 0.0)
    assert again.pitch[0] == first.pitch[0]


def test_empty_swarm_is_rejected() -> None:
    with pytest.raises(ValueError, match="at least one"):
        CascadeController([])
