"""The redial backoff on numbers: pauses, jitter, the cap, the reset, the drop-at-once repro."""

from __future__ import annotations

import itertools
import random
from typing import TYPE_CHECKING

import pytest

from swarmctl.mocap.backoff import BackoffPolicy, Redial

if TYPE_CHECKING:
    from collections.abc import Callable

POLICY = BackoffPolicy()


def test_pauses_double_from_a_tenth_of_a_second_to_the_two_second_cap() -> None:
    pauses = [POLICY.pause_s(n, 0.0) for n in range(1, 9)]
    assert pauses == pytest.approx([0.1, 0.2, 0.4, 0.8, 1.6, 2.0, 2.0, 2.0])
    assert POLICY.pause_s(10_000, 0.0) == 2.0  # no overflow far into a long outage


@pytest.mark.parametrize("failures", [1, 3, 5, 6, 40])
def test_jitter_shortens_a_pause_by_at_most_half_and_never_passes_the_cap(failures: int) -> None:
    full = POLICY.pause_s(failures, 0.0)
    assert POLICY.pause_s(failures, 0.5) == pytest.approx(0.75 * full)
    assert 0.5 * full < POLICY.pause_s(failures, 0.999_999) < 0.5001 * full
    draws = random.Random(7)
    pauses = [POLICY.pause_s(failures, draws.random()) for _ in range(1000)]
    assert all(0.5 * full < p <= full <= POLICY.cap_s for p in pauses)
    assert len({round(p, 9) for p in pauses}) > 900  # clients that lost one server spread out


def test_a_failed_attempt_pauses_from_its_own_start() -> None:
    redial = Redial(POLICY, lambda: 0.0)
    assert redial.attempt_failed(started=10.0) == pytest.approx(10.1)
    assert redial.attempt_failed(started=10.1) == pytest.approx(10.3)
    # A classic-mode attempt that waited 2 s for a connect-back has waited long enough.
    assert redial.attempt_failed(started=11.0) == pytest.approx(11.4)
    assert redial.failures == 3


@pytest.mark.parametrize(
    ("lived_s", "next_pause_s"),
    [(0.0, 0.4), (4.99, 0.4), (5.0, 0.1), (600.0, 0.1)],
    ids=["at-once", "just-short", "five-seconds", "ten-minutes"],
)
def test_only_a_connection_that_lived_five_seconds_resets_the_sequence(
    lived_s: float, next_pause_s: float
) -> None:
    redial = Redial(POLICY, lambda: 0.0)
    redial.attempt_failed(0.0)
    redial.attempt_failed(0.1)  # two failures so far: the next pause would be 0.4 s
    wake = redial.connection_ended(connected_at=100.0, now=100.0 + lived_s)
    assert wake - (100.0 + lived_s) == pytest.approx(next_pause_s)


def _connections_in(window_s: float, draws: Callable[[], float]) -> list[float]:
    """When a client dials a server that accepts and drops every connection at once."""
    redial = Redial(POLICY, draws)
    now, dialled = 0.0, []
    while now < window_s:
        dialled.append(now)
        now = redial.connection_ended(connected_at=now, now=now)
    return dialled


def test_a_server_that_drops_every_connection_gets_at_most_ten_in_six_seconds() -> None:
    no_jitter = _connections_in(6.0, lambda: 0.0)
    assert no_jitter == pytest.approx([0.0, 0.1, 0.3, 0.7, 1.5, 3.1, 5.1])
    shortest = _connections_in(6.0, lambda: 0.999_999)  # every pause as short as jitter allows
    assert len(shortest) == 10
    for seed in range(50):
        assert 7 <= len(_connections_in(6.0, random.Random(seed).random)) <= 10


def test_a_long_outage_redials_every_one_to_two_seconds() -> None:
    redial = Redial(POLICY, itertools.cycle([0.0, 0.999]).__next__)
    wakes = [redial.attempt_failed(float(t)) - t for t in range(20)]
    assert all(1.0 < w <= 2.0 for w in wakes[6:])


@pytest.mark.parametrize(
    "numbers",
    [
        {"first_s": 0.0},
        {"first_s": 3.0},
        {"factor": 0.5},
        {"jitter": 1.0},
        {"jitter": -0.1},
    ],
)
def test_a_policy_that_cannot_work_is_refused(numbers: dict[str, float]) -> None:
    with pytest.raises(ValueError, match="backoff"):
        BackoffPolicy(**numbers)
