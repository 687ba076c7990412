"""When the VRPN client dials again: exponential backoff with jitter, sans-IO.

A server that accepts and then drops every connection at once (a crashing server, a port
forwarder with nothing behind it, a firewall that resets) must not be redialled in a tight
loop: that is thousands of connections a second, against the very machine that is struggling.
So every attempt that fails, and every connection that ends before it has lived
``reset_after_s``, makes the next pause longer: ``first_s``, then ``factor`` times that, up to
``cap_s``. A connection that lived at least ``reset_after_s`` was a working one; its loss starts
the sequence again from ``first_s``. Each pause is shortened by a random fraction of up to
``jitter``, so many clients that lost the same server do not redial in step, and no pause is
ever longer than ``cap_s``.

Values, ``now`` and the random draws are arguments: the client passes its loop's clock and a
``random.Random().random``; a test passes numbers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Callable

__all__ = ["BackoffPolicy", "Redial"]


@dataclass(frozen=True, slots=True)
class BackoffPolicy:
    """The numbers of the backoff (defaults: 0.1 s doubling to 2 s, reset after 5 s)."""

    first_s: float = 0.1
    """The pause after the first failure of a run."""
    factor: float = 2.0
    """Each further failure multiplies the pause by this."""
    cap_s: float = 2.0
    """No pause is longer (VRPN's own client retries every ~2 s, vrpn.md §11)."""
    jitter: float = 0.5
    """Each pause is shortened by a random fraction in [0, jitter) of it."""
    reset_after_s: float = 5.0
    """A connection that lived this long resets the sequence."""

    def __post_init__(self) -> None:
        if not (0.0 < self.first_s <= self.cap_s and self.factor >= 1.0):
            raise ValueError(f"backoff needs 0 < first_s <= cap_s and factor >= 1: {self}")
        if not 0.0 <= self.jitter < 1.0:
            raise ValueError(f"backoff jitter must be in [0, 1): {self.jitter}")

    def pause_s(self, failures: int, draw: float) -> float:
        """The pause after ``failures`` (≥ 1) failures in a row, for a draw in [0, 1)."""
        exponent = min(max(failures, 1) - 1, 64)  # 2**64 × 0.1 s is past any cap
        base = min(self.cap_s, self.first_s * self.factor**exponent)
        return base * (1.0 - self.jitter * draw)


class Redial:
    """The failures in a row of one client, and when it may dial next.

    Args:
        policy: the backoff numbers.
        draw: a source of uniform draws in [0, 1), e.g. ``random.Random().random``.
    """

    def __init__(self, policy: BackoffPolicy, draw: Callable[[], float]) -> None:
        self.policy = policy
        self.failures = 0
        self._draw = draw

    def attempt_failed(self, started: float) -> float:
        """An attempt that began at ``started`` got no connection; when to try again.

        The pause counts from the attempt's start, so the time it spent waiting (a TCP
        connect, a connect-back after the lob) is part of it.
        """
        self.failures += 1
        return started + self.policy.pause_s(self.failures, self._draw())

    def connection_ended(self, connected_at: float, now: float) -> float:
        """A connection that came up at ``connected_at`` ended at ``now``; when to redial.

        A short-lived connection counts as one more failure; one that lived at least
        ``reset_after_s`` starts the sequence again. The pause counts from ``now``.
        """
        if now - connected_at >= self.policy.reset_after_s:
            self.failures = 0
        self.failures += 1
        return now + self.policy.pause_s(self.failures, self._draw())
