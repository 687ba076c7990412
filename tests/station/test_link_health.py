"""What the station reads of a link ~10 Hz is what the link's full statistics say."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from swarmctl.radio.link.stats import LinkCounters
from swarmctl.station.vehicles import link_health

transactions = st.lists(
    st.tuples(st.floats(0.0, 0.05), st.booleans(), st.integers(0, 3)), max_size=700
)


@given(transactions, st.sampled_from([1, 2, 20, 500]))
def test_link_health_is_the_ack_rate_and_p95_of_the_statistics(
    outcomes: list[tuple[float, bool, int]], window: int
) -> None:
    counters = LinkCounters(window=window)
    for k, (duration, acked, retries) in enumerate(outcomes):
        counters.transaction(k * 0.01, duration, acked, retries)
    stats = counters.snapshot(len(outcomes) * 0.01, "ready", None)
    health = link_health(counters)
    assert (health.ack_rate, health.latency_p95_ms) == (stats.ack_rate, stats.latency_p95_ms)
