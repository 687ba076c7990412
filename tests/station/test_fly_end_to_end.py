"""End to end in lockstep: four vehicles on two dongles take off, hover, land, and it is all logged.

The station flies ``configs/four.yaml`` through the real driver (simulated pyusb dongles) and
the real VRPN client (loopback to the simulated server), on the virtual clock.
"""

from __future__ import annotations

import asyncio
import itertools
import math
from typing import TYPE_CHECKING

import pytest

from swarmctl import commands as cmd
from swarmctl.recording.records import EVENT_COLUMNS, TICK_COLUMNS, EventRecord, TickRecord
from tests.station.flying import Flight, fly, four_config, in_state, now, until, until_ready

if TYPE_CHECKING:
    from swarmctl.sim.world import SimWorld
    from swarmctl.station import StationHandle

NAMES = ("cf1", "cf2", "cf3", "cf4")
#: The take-off ramp winds up the z integrator: the vehicles overshoot by ~11 cm for the first
#: second of HOVER and settle within 5 cm after ~2.5 s, so the 5 s window starts after SETTLE_S.
SETTLE_S = 3.0
HOVER_S = 5.0


async def take_off_hover_land(
    station: StationHandle, _world: SimWorld, marks: dict[str, float]
) -> None:
    """Take off all, hover ``HOVER_S``, land all, quit once grounded."""
    await until_ready(station)
    marks["takeoff"] = now()
    await station.commands.put(cmd.Takeoff())
    await until(station, in_state("HOVER"), "all hovering")
    marks["hover"] = now()
    await asyncio.sleep(SETTLE_S)
    marks["settled"] = now()
    await asyncio.sleep(HOVER_S)
    marks["land"] = now()
    await station.commands.put(cmd.Land())
    await until(station, in_state("GROUNDED"), "all grounded")
    marks["grounded"] = now()
    await station.commands.put(cmd.Quit())


@pytest.fixture(scope="module")
def flight(tmp_path_factory: pytest.TempPathFactory) -> Flight:
    return fly(four_config(), tmp_path_factory.mktemp("e2e"), take_off_hover_land)


def test_every_vehicle_hovers_within_5_cm_then_lands(flight: Flight) -> None:
    assert flight.error is None
    assert flight.result is not None
    start, end = flight.marks["settled"], flight.marks["land"]
    assert end - start == pytest.approx(HOVER_S, abs=0.05)
    for name in NAMES:
        error = flight.hover_error_m(name, start, end)
        print(f"{name}: max hover error {error * 100:.2f} cm over {end - start:.1f} s")
        assert error < 0.05
        assert flight.states(name) == ["GROUNDED", "TAKEOFF", "HOVER", "LANDING", "GROUNDED"]
    assert dict(flight.result.final_states) == dict.fromkeys(NAMES, "GROUNDED")


def test_the_overshoot_after_takeoff_stays_bounded(flight: Flight) -> None:
    for name in NAMES:
        overshoot = flight.hover_error_m(name, flight.marks["hover"], flight.marks["settled"])
        print(f"{name}: overshoot after take-off {overshoot * 100:.1f} cm")
        assert overshoot < 0.03  # the default Z loop ends the take-off ramp within 1 cm


def test_hover_is_at_start_spot_plus_takeoff_height(flight: Flight) -> None:
    for vehicle in flight.config.vehicles:
        row = flight.rows(vehicle.name, flight.marks["hover"] + 1.0)[0]
        target = (float(row["sp_x_m"]), float(row["sp_y_m"]), float(row["sp_z_m"]))
        expected = (vehicle.start[0], vehicle.start[1], vehicle.start[2] + 0.5)
        # Take-off is over the measured spot, which mocap noise puts within a millimetre.
        assert math.dist(target, expected) < 0.002


def test_the_tick_csv_is_complete_and_parses(flight: Flight) -> None:
    assert tuple(flight.header) == TICK_COLUMNS
    parsed = [TickRecord.from_row(row) for row in flight.ticks]
    assert {r.vehicle for r in parsed} == set(NAMES)
    times = sorted({r.t_s for r in parsed})
    # One row per vehicle per tick, 100 Hz, from shortly after start to the end of the flight.
    per_vehicle = {name: sum(1 for r in parsed if r.vehicle == name) for name in NAMES}
    assert len(set(per_vehicle.values())) == 1
    gaps = [b - a for a, b in itertools.pairwise(times)]
    assert max(gaps) < 0.0151, "a control tick went missing from the log"
    assert times[-1] >= flight.marks["grounded"]
    assert len(times) >= 100 * (flight.marks["grounded"] - flight.marks["takeoff"])


def test_the_events_file_has_state_changes_commands_and_the_safety_stop(flight: Flight) -> None:
    assert tuple(flight.event_header) == EVENT_COLUMNS
    for row in flight.events:
        EventRecord.from_row(row)
    for name in NAMES:
        states = flight.event_texts("state", name)
        assert [s.split(" (")[0] for s in states] == [
            "GROUNDED -> TAKEOFF",
            "TAKEOFF -> HOVER",
            "HOVER -> LANDING",
            "LANDING -> GROUNDED",
        ]
    commands = flight.event_texts("command")
    assert commands == ["Takeoff", "Land", "Quit"]
    notes = flight.event_texts("note")
    assert "safety stop: stop setpoints to cf1, cf2, cf3, cf4" in notes
    assert any(
        n.startswith("safety stop: stop setpoints acked by cf1, cf2, cf3, cf4 (4 of 4)")
        for n in notes
    )
    assert any(n.startswith("safety stop: no e-stop broadcast") for n in notes)


def test_the_safety_stop_reached_every_vehicle(flight: Flight) -> None:
    assert flight.result is not None
    assert flight.reached() == set(NAMES)
    for report in flight.result.stop_reports:
        assert report.unreached == ()
        assert not report.broadcast  # every vehicle had landed: no e-stop
    stop = flight.result.safety_stop
    assert stop is not None
    assert stop.confirmed
    assert not stop.plan.needed
    assert flight.result.timing.late_ticks == 0
