"""Saturation alerts on numbers: who falls short, by how much, and whether dongle or station."""

from __future__ import annotations

import pytest

from swarmctl.radio.link.stats import LinkCounters
from swarmctl.radio.saturation import (
    SaturationWatch,
    WatchedLink,
    airtime_fraction,
    saturation_cause,
)


def feed(
    counters: LinkCounters, start: float, end: float, *, sent_hz: float, busy_s: float
) -> None:
    """100 setpoints/s submitted from ``start`` to ``end``; ``sent_hz`` of them delivered, each
    transaction holding the dongle ``busy_s``; the rest superseded."""
    ticks = round((end - start) * 100)
    delivered = 0.0
    for k in range(ticks):
        now = start + k / 100
        delivered += sent_hz / 100
        superseded = delivered < 1.0
        counters.setpoint_submitted(now, superseded)
        if not superseded:
            delivered -= 1.0
            counters.transaction(now, busy_s, acked=True, retries=0)
            counters.setpoint_sent(now)


def test_airtime_is_the_share_of_the_window_spent_in_transactions() -> None:
    counters = LinkCounters()
    feed(counters, 0.0, 2.0, sent_hz=100, busy_s=0.004)
    assert airtime_fraction(counters, 1.995) == pytest.approx(0.4, abs=0.01)
    assert airtime_fraction(counters, 10.0) == 0.0


def test_the_cause_is_the_station_when_its_ticks_are_late() -> None:
    behind = saturation_cause(0.95, late_ticks=37, ticks=100, window_s=1.0, budget=0.64)
    assert behind == (
        "cause: this process, not the dongle (37 of 100 control ticks late in the last 1 s: "
        "CPU load?)"
    )


def test_a_dongle_over_its_budget_is_full_even_with_late_ticks() -> None:
    assert saturation_cause(0.97, late_ticks=2, ticks=100, window_s=1.0, budget=1.92) == (
        "cause: the dongle is full (its vehicles need 192% of its time by the budget, on the "
        "air 97%)"
    )
    assert saturation_cause(0.97, late_ticks=6, ticks=99, window_s=1.0, budget=1.92) == (
        "cause: the dongle is full (its vehicles need 192% of its time by the budget, on the "
        "air 97%; 6 of 99 control ticks late in the last 1 s too)"
    )
    assert saturation_cause(0.97, 0, 100, 1.0, budget=0.95) == (
        "cause: the dongle is full (on the air 97% of the time; its vehicles need 95% by the "
        "budget)"
    )
    unbudgeted = saturation_cause(0.97, 0, 100, 1.0)
    assert unbudgeted == "cause: the dongle is full (on the air 97% of the time)"


def test_a_full_dongle_within_its_budget_is_retries_or_a_slow_host() -> None:
    retrying = saturation_cause(0.95, 0, 100, 1.0, budget=0.64, retries_per_packet=1.5)
    assert retrying == (
        "cause: the radio link retries (1.5 per packet; on the air 95% of the time, 64% by the "
        "budget): a noisy channel?"
    )
    slow = saturation_cause(0.95, 0, 100, 1.0, budget=0.64, retries_per_packet=0.1)
    assert slow == (
        "cause: this machine serves the dongle slowly (on the air 95% of the time, 64% by the "
        "budget): CPU load?"
    )


def test_a_dongle_with_air_to_spare_points_at_lost_packets() -> None:
    assert "lost packets" in saturation_cause(0.5, late_ticks=0, ticks=100, window_s=1.0)


def _watch(
    sent_hz: float, busy_s: float, budget: float | None = None
) -> tuple[SaturationWatch, list[LinkCounters]]:
    counters = [LinkCounters(), LinkCounters()]
    links = [WatchedLink("radio 0", f"cf{i + 1}", c) for i, c in enumerate(counters)]
    watch = SaturationWatch(links, budgets={} if budget is None else {"radio 0": budget})
    assert watch.check(0.0, 0, 0) == []  # the first check only starts the window
    for c in counters:
        feed(c, 0.0, 2.0, sent_hz=100, busy_s=busy_s)
    assert watch.check(1.995, 199, 0) == []  # everything delivered: nothing to say
    feed(counters[0], 2.0, 4.0, sent_hz=100, busy_s=busy_s)
    feed(counters[1], 2.0, 4.0, sent_hz=sent_hz, busy_s=busy_s)
    return watch, counters


def test_a_full_dongle_is_named_with_its_worst_vehicle() -> None:
    watch, _ = _watch(sent_hz=82, busy_s=0.0055)
    ((dongle, text),) = watch.check(3.995, 399, 1)
    assert dongle == "radio 0"
    assert text.startswith(
        "radio 0 saturated: cf2 gets 82 of 100 setpoints/s; cause: the dongle is full"
    )


def test_a_dongle_within_budget_but_full_blames_the_host_without_retries() -> None:
    watch, _ = _watch(sent_hz=82, busy_s=0.0055, budget=0.64)
    ((_, text),) = watch.check(3.995, 399, 1)
    assert "cause: this machine serves the dongle slowly" in text


def test_the_budget_comes_from_the_configuration() -> None:
    from swarmctl.config import load
    from swarmctl.radio.budget import estimate_budget
    from swarmctl.radio.saturation import watch_dongles
    from tests.station.flying import FOUR

    config = load(FOUR)
    counters = {v.name: LinkCounters() for v in config.vehicles}
    watch = watch_dongles(estimate_budget(config), counters)
    assert [(link.dongle, link.vehicle) for link in watch.links] == [
        ("radio 0", "cf1"),
        ("radio 0", "cf2"),
        ("radio 1", "cf3"),
        ("radio 1", "cf4"),
    ]
    assert watch.budgets["radio 0"] == pytest.approx(0.64, abs=0.01)


def test_a_late_station_is_blamed_instead_of_the_dongle() -> None:
    watch, _ = _watch(sent_hz=82, busy_s=0.0055)
    ((_, text),) = watch.check(3.995, 399, 60)
    assert "cause: this process, not the dongle (60 of 200 control ticks late" in text


def test_checks_are_at_most_once_a_second() -> None:
    watch, counters = _watch(sent_hz=50, busy_s=0.001)
    assert watch.check(3.995, 399, 0) != []
    feed(counters[1], 4.0, 4.5, sent_hz=50, busy_s=0.001)
    assert watch.check(4.495, 449, 0) == []


def test_no_alert_while_nothing_is_superseded() -> None:
    counters = LinkCounters()
    watch = SaturationWatch([WatchedLink("radio 1", "cf3", counters)])
    watch.check(0.0, 0, 0)
    for k in range(300):  # 100 Hz submitted, but only 50 acked: lost packets, not queueing
        counters.setpoint_submitted(k / 100, superseded=False)
        if k % 2 == 0:
            counters.setpoint_sent(k / 100)
    assert watch.check(2.995, 299, 0) == []


def _connecting(counters: LinkCounters, start: float, end: float, requests_hz: float) -> None:
    """Acked request transactions (a TOC download's requests and polls) at ``requests_hz``."""
    for k in range(round((end - start) * requests_hz)):
        counters.transaction(start + k / requests_hz, 0.0005, acked=True, retries=0)


def test_setpoints_superseded_while_a_vehicle_connects_are_no_saturation() -> None:
    counters = LinkCounters()
    watch = SaturationWatch([WatchedLink("radio 3", "cf16", counters)])
    watch.check(0.0, 0, 0)
    feed(counters, 0.0, 3.0, sent_hz=40, busy_s=0.0005)  # 40 of 100 delivered...
    _connecting(counters, 0.0, 3.0, requests_hz=150)  # ...beside its TOC download
    assert counters.setpoints_sent >= 100  # past the warm-up
    assert watch.check(2.995, 299, 0) == []
    # Connected, the same shortfall on a link carrying only setpoints is an alert.
    feed(counters, 3.0, 5.0, sent_hz=40, busy_s=0.0005)
    ((dongle, text),) = watch.check(4.995, 499, 0)
    assert dongle == "radio 3"
    assert text.startswith("radio 3 saturated: cf16 gets 40 of 100 setpoints/s")
