"""Gestures from scripted hand poses: thresholds, tilt directions, priority, debounce, edge."""

from __future__ import annotations

import math

import pytest

from swarmctl.config.schema import GestureConfig
from swarmctl.flight import (
    EmergencyStopRequested,
    FollowOn,
    Gesture,
    GestureDetector,
    HandPose,
    LandRequested,
    TakeoffRequested,
    classify_gesture,
    gesture_event,
    hand_tilt_deg,
)

CONFIG = GestureConfig(body="hand")
LEVEL = (0.0, 0.0, 0.0, 1.0)


def about(axis: str, degrees: float, yaw_deg: float = 0.0) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of a rotation about world ``axis``, applied after a yaw."""
    half = math.radians(degrees) / 2
    s, c = math.sin(half), math.cos(half)
    tilt = {"x": (s, 0.0, 0.0, c), "y": (0.0, s, 0.0, c)}[axis]
    yh = math.radians(yaw_deg) / 2
    yaw = (0.0, 0.0, math.sin(yh), math.cos(yh))
    # tilt ⊗ yaw: first the hand's heading, then the tilt about the world axis
    x1, y1, z1, w1 = tilt
    x2, y2, z2, w2 = yaw
    return (
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
    )


def hand(z: float = 1.0, quaternion=LEVEL) -> HandPose:
    return HandPose(position=(0.5, 0.0, z), quaternion=quaternion)


def test_tilt_toward_the_operator_is_negative_rotation_about_y() -> None:
    # the operator is at −x: the hand's up axis leaning to −x is a −θ rotation about +y
    toward, sideways = hand_tilt_deg(about("y", -70.0))
    assert toward == pytest.approx(70.0)
    assert sideways == pytest.approx(0.0, abs=1e-9)
    toward, _ = hand_tilt_deg(about("y", 70.0))
    assert toward == pytest.approx(-70.0)
    _, sideways = hand_tilt_deg(about("x", -45.0))  # up axis leans to +y
    assert sideways == pytest.approx(45.0)


def test_tilt_does_not_depend_on_the_hand_heading_or_scale() -> None:
    for yaw in (0.0, 90.0, 180.0, -135.0):
        toward, sideways = hand_tilt_deg(about("y", -80.0, yaw_deg=yaw))
        assert toward == pytest.approx(80.0)
        assert sideways == pytest.approx(0.0, abs=1e-9)
    x, y, z, w = about("y", -80.0)
    assert hand_tilt_deg((3 * x, 3 * y, 3 * z, 3 * w)) == pytest.approx(hand_tilt_deg((x, y, z, w)))
    assert hand_tilt_deg((0.0, 0.0, 0.0, 0.0)) is None


def test_full_tilt_toward_the_operator_is_not_also_sideways() -> None:
    toward, sideways = hand_tilt_deg(about("y", -90.0))
    assert toward == pytest.approx(90.0)
    assert abs(sideways) < 1.0


@pytest.mark.parametrize(
    ("pose", "gesture"),
    [
        (hand(1.0), None),
        (hand(1.7), Gesture.TAKEOFF),
        (hand(0.3), Gesture.LAND),
        (hand(1.0, about("y", -65.0)), Gesture.FOLLOW),
        (hand(1.0, about("y", -55.0)), None),
        (hand(1.0, about("y", 80.0)), None),  # away from the operator: nothing
        (hand(1.0, about("x", 70.0)), Gesture.EMERGENCY_STOP),
        (hand(1.0, about("x", -70.0)), Gesture.EMERGENCY_STOP),
        # priorities: emergency > land > follow > take-off
        (hand(1.7, about("x", 70.0)), Gesture.EMERGENCY_STOP),
        (hand(0.3, about("y", -70.0)), Gesture.LAND),
        (hand(1.7, about("y", -70.0)), Gesture.FOLLOW),
    ],
)
def test_classification(pose: HandPose, gesture: Gesture | None) -> None:
    assert classify_gesture(CONFIG, pose) is gesture


def test_debounce_and_edge_trigger() -> None:
    detector = GestureDetector(CONFIG, hold_ticks=5)
    fired = [detector.update(hand(1.7)) for _ in range(20)]
    assert fired == [None] * 4 + [Gesture.TAKEOFF] + [None] * 15
    assert detector.active is Gesture.TAKEOFF
    # a hand that flicks past a threshold for fewer ticks than the hold does nothing
    flick = [detector.update(hand(1.0, about("x", 80.0))) for _ in range(4)]
    assert flick == [None] * 4
    # released (no gesture held for 5 ticks), then raised again: fires again
    assert [detector.update(hand(1.0)) for _ in range(5)] == [None] * 5
    assert detector.active is None
    again = [detector.update(hand(1.7)) for _ in range(5)]
    assert again[-1] is Gesture.TAKEOFF


def test_a_lost_hand_restarts_the_count_but_keeps_the_latch() -> None:
    detector = GestureDetector(CONFIG, hold_ticks=3)
    assert [detector.update(hand(0.2)) for _ in range(3)][-1] is Gesture.LAND
    assert detector.update(None) is None
    assert [detector.update(hand(0.2)) for _ in range(5)] == [None] * 5  # no second land
    detector.update(hand(1.7))
    detector.update(hand(1.7))
    assert detector.update(None) is None
    assert [detector.update(hand(1.7)) for _ in range(3)] == [None, None, Gesture.TAKEOFF]


def test_the_seed_demo_sequence() -> None:
    """Raise → take off; wave about → nothing; tilt toward you → follow; lower → land."""
    detector = GestureDetector(CONFIG)
    script = (
        [hand(1.0)] * 10
        + [hand(1.8)] * 10
        + [HandPose((0.3 * k / 10, 0.0, 1.2), LEVEL) for k in range(10)]
        + [hand(1.2, about("y", -75.0))] * 10
        + [hand(1.0)] * 10
        + [hand(0.3)] * 10
    )
    fired = [g for g in (detector.update(p) for p in script) if g is not None]
    assert fired == [Gesture.TAKEOFF, Gesture.FOLLOW, Gesture.LAND]


def test_gesture_events() -> None:
    leader = (0.1, 0.2, 1.3)
    assert gesture_event(Gesture.TAKEOFF, leader) == TakeoffRequested()
    assert gesture_event(Gesture.LAND, leader) == LandRequested()
    assert gesture_event(Gesture.FOLLOW, leader) == FollowOn(leader)
    assert gesture_event(Gesture.EMERGENCY_STOP, leader) == EmergencyStopRequested()


def test_hold_ticks_must_be_positive() -> None:
    with pytest.raises(ValueError, match="at least 1"):
        GestureDetector(CONFIG, hold_ticks=0)
