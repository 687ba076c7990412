"""Yaw sync: degrees vs radians, opposite polarity, constant offset, wrap-around, disagreement."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarmctl.control import (
    YawDisagreement,
    mocap_to_vehicle_deg,
    vehicle_to_mocap_rad,
    wrap_degrees,
    yaw_disagreement_deg,
    yaw_offset_deg,
)


@pytest.mark.parametrize(
    ("angle", "wrapped"),
    [
        (0.0, 0.0),
        (180.0, -180.0),
        (-180.0, -180.0),
        (190.0, -170.0),
        (-190.0, 170.0),
        (720.5, 0.5),
        (359.0, -1.0),
    ],
)
def test_wrap_degrees(angle: float, wrapped: float) -> None:
    assert wrap_degrees(angle) == pytest.approx(wrapped)


def test_wrap_degrees_on_arrays() -> None:
    out = wrap_degrees(np.array([190.0, -190.0, 10.0]))
    assert out.tolist() == pytest.approx([-170.0, 170.0, 10.0])


def vehicle_report(true_heading_deg: float, power_on_heading_deg: float) -> float:
    """What a Crazyflie reports: degrees since power-on, with the opposite polarity."""
    return wrap_degrees(-(true_heading_deg - power_on_heading_deg))


def test_offset_found_on_the_ground_holds_for_every_later_heading() -> None:
    power_on = 50.0  # the thesis' Fig. 4.18 offset was about 50°
    ground_heading = 10.0
    offset = yaw_offset_deg(vehicle_report(ground_heading, power_on), math.radians(ground_heading))
    for heading in (-179.0, -90.0, 0.0, 45.0, 170.0, 179.9):
        reported = vehicle_report(heading, power_on)
        mocap = vehicle_to_mocap_rad(reported, offset)
        assert wrap_degrees(math.degrees(mocap) - heading) == pytest.approx(0.0, abs=1e-9)
        assert mocap_to_vehicle_deg(math.radians(heading), offset) == pytest.approx(reported)
        assert yaw_disagreement_deg(reported, math.radians(heading), offset) == pytest.approx(
            0.0, abs=1e-9
        )


def test_opposite_polarity_a_ccw_turn_lowers_the_reported_yaw() -> None:
    offset = yaw_offset_deg(0.0, 0.0)
    assert offset == 0.0
    # the mocap sees +30° (CCW); the vehicle should report −30°
    assert mocap_to_vehicle_deg(math.radians(30.0), offset) == pytest.approx(-30.0)


def test_offset_wraps_around() -> None:
    offset = yaw_offset_deg(170.0, math.radians(170.0))
    assert offset == pytest.approx(-20.0)
    assert vehicle_to_mocap_rad(170.0, offset) == pytest.approx(math.radians(170.0))
    assert -math.pi <= vehicle_to_mocap_rad(-170.0, offset) < math.pi


def test_disagreement_check_is_debounced_and_flags_a_growing_error() -> None:
    offset = yaw_offset_deg(vehicle_report(0.0, 20.0), 0.0)
    check = YawDisagreement(offset_deg=offset, limit_deg=20.0, hold_s=0.5)
    # a correctly assigned body: both agree as the vehicle turns
    for k in range(100):
        heading = k * 2.0
        assert not check.update(k * 0.01, vehicle_report(heading, 20.0), math.radians(heading))
    # a swapped body: the mocap one turns, the vehicle we talk to does not
    flags = []
    for k in range(100):
        now = 1.0 + k * 0.01
        flags.append(check.update(now, vehicle_report(0.0, 20.0), math.radians(k * 1.0)))
    first = flags.index(True)
    assert 0.01 * first >= 0.5 + 0.2  # 20° exceeded at k=21, then held 0.5 s
    assert all(flags[first:])
    # one noisy sample does not flag
    check2 = YawDisagreement(offset_deg=0.0, limit_deg=20.0, hold_s=0.5)
    assert not check2.update(0.0, 0.0, math.radians(90.0))
    assert not check2.update(0.01, 0.0, 0.0)
    assert not check2.update(0.6, 0.0, math.radians(90.0))
