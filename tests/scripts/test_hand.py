"""The scripted hand: interpolation, and tilts the gesture detector reads back."""

from __future__ import annotations

import pytest

from swarmctl.config.schema import GestureConfig
from swarmctl.flight.gestures import Gesture, HandPose, classify_gesture, hand_tilt_deg
from swarmctl.scripts import HandTrajectory, HandWaypoint, tilt_quaternion


@pytest.mark.parametrize(("toward", "side"), [(0, 0), (80, 0), (-30, 0), (0, 75), (0, -80)])
def test_tilts_round_trip(toward: float, side: float) -> None:
    tilt = hand_tilt_deg(tilt_quaternion(toward, side))
    assert tilt == pytest.approx((toward, side), abs=1e-6)


def test_piecewise_linear_with_rest_before_and_hold_after() -> None:
    hand = HandTrajectory(
        "hand",
        (0.0, -1.5, 1.0),
        (HandWaypoint(1.0, (0.0, 0.0, 1.0)), HandWaypoint(3.0, (1.0, 0.0, 2.0), 80.0, 0.0)),
    )
    assert hand.at(0.5) == ((0.0, -1.5, 1.0), 0.0, 0.0)
    position, toward, _side = hand.at(2.0)
    assert position == pytest.approx((0.5, 0.0, 1.5))
    assert toward == pytest.approx(40.0)
    assert hand.at(9.0)[0] == (1.0, 0.0, 2.0)
    body, _position, quaternion = hand.pose(9.0)
    gesture = classify_gesture(GestureConfig("hand"), HandPose((1.0, 0.0, 2.0), quaternion))
    assert body == "hand"
    assert gesture is Gesture.FOLLOW
