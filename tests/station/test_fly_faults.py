"""Every safety rule of ``swarmctl fly`` against an injected fault (config ``sim.faults``).

Two vehicles, one per dongle (``cf1`` on radio 0, ``cf2`` on radio 1), fly in lockstep through
the real driver and VRPN client. They are ready ~0.5 s after start and hover from ~2.7 s; the
faults start at ``FAULT_AT_S`` = 7 s, once the hover has settled.
"""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING

import pytest

from tests.station.flying import Flight, Truth, fly, standard_script, truth, two_config

if TYPE_CHECKING:
    from pathlib import Path

    from swarmctl.radio.link.stats import LinkStatistics
    from swarmctl.sim.world import SimWorld
    from swarmctl.station import StationHandle

FAULT_AT_S = 7.0
HOVER_S = 8.0


def watched_flight(
    tmp_path: Path, faults: str, indices: tuple[int, ...] = (0, 1)
) -> tuple[Flight, dict[int, list[Truth]]]:
    """Fly two_config(faults) with the standard script, sampling the true state every 20 ms."""
    samples: dict[int, list[Truth]] = {i: [] for i in indices}

    def watch(world: SimWorld, _marks: dict[str, float]) -> None:
        for i in indices:
            samples[i].append(truth(world, i))

    flight = fly(two_config(faults), tmp_path, standard_script(HOVER_S, watch=watch))
    assert flight.error is None, flight.error
    assert flight.marks["hover"] < FAULT_AT_S - 3.0, "the fault must hit a settled hover"
    return flight, samples


def state_change_at(flight: Flight, vehicle: str, change: str) -> float:
    """Time of the first event ``change`` (e.g. ``"HOVER -> FAILSAFE"``) of ``vehicle``."""
    for event in flight.events:
        if event["vehicle"] == vehicle and event["text"].startswith(change):
            return float(event["t_s"])
    raise AssertionError(f"{vehicle}: no {change!r} in {flight.event_texts('state', vehicle)}")


def first_motors_off(samples: list[Truth], after: float) -> float:
    """When the simulated vehicle's motors were first seen off after ``after``."""
    return next(s.t_s for s in samples if s.t_s >= after and not s.motors_on)


def test_mocap_dropout_of_one_body_fails_that_vehicle_safe_and_the_other_keeps_hovering(
    tmp_path: Path,
) -> None:
    flight, samples = watched_flight(
        tmp_path, f"[{{kind: mocap_dropout, body: cf1, at_s: {FAULT_AT_S}, duration_s: 2}}]"
    )
    failsafe = state_change_at(flight, "cf1", "HOVER -> FAILSAFE")
    stopped = state_change_at(flight, "cf1", "FAILSAFE -> EMERGENCY")
    print(f"cf1 failsafe {failsafe - FAULT_AT_S:.3f} s after the dropout, stop {stopped:.2f} s")
    assert FAULT_AT_S < failsafe <= FAULT_AT_S + 0.2  # mocap_hold_after_s = 0.1 + one tick
    assert stopped - failsafe == pytest.approx(0.9, abs=0.05)  # mocap_land_after_s = 1.0
    # Blind, it descended (level, thrust under hover) and then its motors were stopped.
    at_fault = next(s for s in samples[0] if s.t_s >= FAULT_AT_S)
    before_stop = [s for s in samples[0] if failsafe <= s.t_s < stopped]
    assert min(s.z_m for s in before_stop) < at_fault.z_m - 0.03
    assert first_motors_off(samples[0], stopped) - stopped < 0.1
    assert flight.states("cf1")[-2:] == ["FAILSAFE", "EMERGENCY"]
    # cf2 never noticed.
    assert flight.states("cf2") == ["GROUNDED", "TAKEOFF", "HOVER", "LANDING", "GROUNDED"]
    error = flight.hover_error_m("cf2", FAULT_AT_S - 1.0, flight.marks["land"])
    print(f"cf2 hover error through cf1's dropout: {error * 100:.2f} cm")
    assert error < 0.05
    assert flight.reached() == {"cf1", "cf2"}


def test_vrpn_server_stop_fails_every_vehicle_safe(tmp_path: Path) -> None:
    flight, samples = watched_flight(
        tmp_path, f"[{{kind: mocap_server_stop, at_s: {FAULT_AT_S}, duration_s: 2}}]"
    )
    for index, name in enumerate(("cf1", "cf2")):
        failsafe = state_change_at(flight, name, "HOVER -> FAILSAFE")
        stopped = state_change_at(flight, name, "FAILSAFE -> EMERGENCY")
        assert FAULT_AT_S < failsafe <= FAULT_AT_S + 0.2
        assert stopped - failsafe == pytest.approx(0.9, abs=0.05)
        assert first_motors_off(samples[index], stopped) - stopped < 0.1
    assert any("mocap stale" in text for text in flight.event_texts("alert"))
    assert dict(flight.result.final_states) == {"cf1": "EMERGENCY", "cf2": "EMERGENCY"}  # type: ignore[union-attr]
    assert flight.reached() == {"cf1", "cf2"}


def test_30_percent_radio_loss_still_hovers_within_10_cm(tmp_path: Path) -> None:
    faults = (
        "[{kind: uplink_loss, vehicle: cf1, percent: 30},"
        " {kind: uplink_loss, vehicle: cf2, percent: 30}]"
    )
    stats: dict[str, LinkStatistics] = {}

    async def keep_link_statistics(station: StationHandle) -> None:
        while True:
            stats.update(station.link_statistics())
            await asyncio.sleep(0.5)

    flight = fly(
        two_config(faults), tmp_path, standard_script(HOVER_S), extras=[keep_link_statistics]
    )
    assert flight.error is None, flight.error
    for name in ("cf1", "cf2"):
        assert flight.states(name) == ["GROUNDED", "TAKEOFF", "HOVER", "LANDING", "GROUNDED"]
        error = flight.hover_error_m(name, flight.marks["hover"] + 3.0, flight.marks["land"])
        link = stats[name]
        retries = link.radio_retries / link.acks
        print(
            f"{name} with 30 % uplink loss: hover error {error * 100:.2f} cm, "
            f"ack rate {link.ack_rate}, {retries:.2f} retransmissions per ack"
        )
        assert error < 0.10
        # 30 % loss per attempt costs 0.3/0.7 = 0.43 retransmissions per acked packet.
        assert 0.3 < retries < 0.6, "the injected loss did not reach the radio"
    assert flight.reached() == {"cf1", "cf2"}


def test_unplugged_dongle_stops_its_vehicle_and_the_other_flies_on(tmp_path: Path) -> None:
    flight, samples = watched_flight(tmp_path, f"[{{kind: unplug, radio: 1, at_s: {FAULT_AT_S}}}]")
    lost = state_change_at(flight, "cf2", "HOVER -> EMERGENCY")
    assert "lost" in flight.event_texts("link", "cf2")
    # Dongle 0 switches to cf2's channel and address and stops it (acked), long before the
    # firmware's 2 s commander watchdog would have.
    assert "radio 1 gone: cf2: stopped by radio 0 (acked)" in flight.event_texts("note")
    motors_off = first_motors_off(samples[1], FAULT_AT_S)
    on_floor = next(s.t_s for s in samples[1] if s.t_s > FAULT_AT_S and s.z_m < 0.05)
    print(
        f"unplug: cf2 link lost after {lost - FAULT_AT_S:.3f} s, motors off after "
        f"{motors_off - FAULT_AT_S:.2f} s, on the floor after {on_floor - FAULT_AT_S:.2f} s"
    )
    assert lost - FAULT_AT_S < 0.5
    assert motors_off - FAULT_AT_S < 0.5
    # cf1, on the other dongle, kept hovering and landed on command.
    assert flight.states("cf1") == ["GROUNDED", "TAKEOFF", "HOVER", "LANDING", "GROUNDED"]
    assert flight.hover_error_m("cf1", FAULT_AT_S - 1.0, flight.marks["land"]) < 0.05
    # The safety stop reaches cf2 through dongle 0 as well: no e-stop, nothing to power-cycle.
    assert flight.reached() == {"cf1", "cf2"}
    assert all(not r.unreached for r in flight.result.stop_reports)  # type: ignore[union-attr]
