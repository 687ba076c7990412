"""BodyStore: newest sample wins, skipped samples counted, rate/age/staleness driven by ``now``."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import ConfigError
from swarmctl.mocap.bodies import BodyStore
from swarmctl.mocap.frames import IDENTITY_QUAT, yaw_from_quaternion, yaw_quaternion

P = (1.0, 2.0, 3.0)


def _stream(store: BodyStore, name: str, start: float, rate: float, count: int) -> float:
    """Feed ``count`` samples at ``rate`` Hz; return the last arrival time."""
    t = start
    for i in range(count):
        t = start + i / rate
        store.update(name, (float(i), 0.0, 0.0), IDENTITY_QUAT, 1e9 + t, t)
    return t


def test_update_returns_the_world_pose_with_yaw_and_sequence() -> None:
    store = BodyStore(stale_after_s=0.1)
    first = store.update("cf1", P, yaw_quaternion(math.radians(30)), 1797059513.5, 10.0)
    assert first.name == "cf1"
    assert first.position == P
    assert math.degrees(first.yaw_rad) == pytest.approx(30.0)
    assert (first.timestamp, first.received_at, first.sequence) == (1797059513.5, 10.0, 1)
    second = store.update("cf1", P, IDENTITY_QUAT, 1797059513.51, 10.01)
    assert second.sequence == 2
    assert store.peek("cf1") is second
    assert store.peek("nobody") is None


def test_newest_wins_and_unread_samples_are_counted_as_skipped() -> None:
    store = BodyStore(stale_after_s=0.1)
    _stream(store, "cf1", 0.0, 100.0, 5)  # nobody read samples 1..4 before a newer one came
    assert store.statistics("cf1", 0.04).skipped == 4
    pose = store.latest("cf1")
    assert pose is not None
    assert pose.position == (4.0, 0.0, 0.0)
    store.update("cf1", P, IDENTITY_QUAT, 0.0, 0.05)  # the read one is not skipped
    assert store.statistics("cf1", 0.05).skipped == 4
    store.update("cf1", P, IDENTITY_QUAT, 0.0, 0.06)
    assert store.statistics("cf1", 0.06).skipped == 5
    store.mark_read(["cf1"])
    store.update("cf1", P, IDENTITY_QUAT, 0.0, 0.07)
    assert store.statistics("cf1", 0.07).skipped == 5


def test_peek_does_not_mark_read() -> None:
    store = BodyStore(stale_after_s=0.1)
    store.update("cf1", P, IDENTITY_QUAT, 0.0, 0.0)
    store.peek("cf1")
    store.update("cf1", P, IDENTITY_QUAT, 0.0, 0.01)
    assert store.statistics("cf1", 0.01).skipped == 1


def test_rate_age_and_gap_of_a_steady_stream() -> None:
    store = BodyStore(stale_after_s=0.1)
    last = _stream(store, "cf1", 5.0, 100.0, 300)
    stats = store.statistics("cf1", last + 0.004)
    assert stats.frames == 300
    assert stats.rate_hz == pytest.approx(100.0)
    assert stats.mean_rate_hz == pytest.approx(100.0)
    assert stats.age_ms == pytest.approx(4.0)
    assert stats.max_gap_ms == pytest.approx(10.0)
    assert not stats.stale
    assert stats.pose is not None
    assert stats.pose.sequence == 300


def test_staleness_follows_now() -> None:
    store = BodyStore(stale_after_s=0.1)
    store.update("cf1", P, IDENTITY_QUAT, 0.0, 1.0)
    assert not store.is_stale("cf1", 1.099)
    assert store.is_stale("cf1", 1.1001)
    assert store.is_stale("never-seen", 0.0)
    assert store.next_deadline(1.05) == pytest.approx(1.1)
    assert store.next_deadline(1.2) is None


def test_a_gap_shows_in_max_gap_and_the_rate_decays_while_stale() -> None:
    store = BodyStore(stale_after_s=0.1)
    last = _stream(store, "cf1", 0.0, 100.0, 100)
    during = store.statistics("cf1", last + 0.5)
    assert during.stale
    assert during.max_gap_ms == pytest.approx(500.0)
    assert during.rate_hz < 60.0  # 49 intervals over 0.99 s still in the window, measured to now
    assert store.statistics("cf1", last + 1.5).rate_hz == 0.0
    store.update("cf1", P, IDENTITY_QUAT, 0.0, last + 0.7)
    after = store.statistics("cf1", last + 0.7)
    assert not after.stale
    assert after.max_gap_ms == pytest.approx(700.0)


def test_expected_bodies_are_listed_before_their_first_sample() -> None:
    store = BodyStore(stale_after_s=0.1, expected=["cf1", "cf2"])
    store.update("hand", P, IDENTITY_QUAT, 0.0, 0.0)
    assert store.names == ("cf1", "cf2", "hand")
    (cf1, _, hand) = store.snapshot(0.0)
    assert (cf1.frames, cf1.stale, cf1.age_ms, cf1.pose) == (0, True, None, None)
    assert hand.frames == 1
    assert not hand.stale
    with pytest.raises(KeyError):
        store.statistics("nobody", 0.0)


def test_two_samples_in_one_read_do_not_divide_by_zero() -> None:
    store = BodyStore(stale_after_s=0.1)
    store.update("cf1", P, IDENTITY_QUAT, 0.0, 2.0)
    store.update("cf1", P, IDENTITY_QUAT, 0.01, 2.0)
    stats = store.statistics("cf1", 2.0)
    assert (stats.rate_hz, stats.mean_rate_hz, stats.skipped) == (0.0, 0.0, 1)


def test_stale_after_must_be_positive() -> None:
    with pytest.raises(ConfigError, match="stale_after_s"):
        BodyStore(stale_after_s=0.0)


@given(st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 4))
def test_the_stored_yaw_is_the_frames_yaw(quaternion: tuple[float, float, float, float]) -> None:
    pose = BodyStore(stale_after_s=0.1).update("cf1", P, quaternion, 0.0, 0.0)
    assert pose.yaw_rad == yaw_from_quaternion(quaternion)
