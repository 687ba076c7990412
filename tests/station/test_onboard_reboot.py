"""After an onboard flight the station reboots the vehicles it confirmed landed.

Onboard, every vehicle's e-stop watchdog is armed and kicked while the station runs; once it
exits the simulated firmware locks 1 s later, as a real one does, even on the floor. With
``flight.reboot_after_onboard`` (the default) the station reboots, over the radio, each vehicle
the safety stop confirmed landed with its motors stopped, waits for it to answer again, and
says so; the next flight in the same simulated world takes off without a power cycle. A
vehicle e-stopped in flight is not rebooted and stays locked, and the notes say so. All in
lockstep, on the virtual clock.
"""

from __future__ import annotations

import asyncio
from dataclasses import replace
from typing import TYPE_CHECKING

from swarmctl import commands as cmd
from swarmctl.config import load
from swarmctl.sim.supervisor import LOCKED, STATE_NAMES
from swarmctl.station.rebooting import ANSWER_TIMEOUT_S
from tests.station.flying import REPO, in_state, until, until_ready
from tests.station.test_quit_and_fly_again import fly_in_one_world, take_off_land_quit

if TYPE_CHECKING:
    from pathlib import Path

    from swarmctl.config.schema import StationConfig
    from swarmctl.station import StationHandle

NAMES = ("cf1", "cf2", "cf3", "cf4")
#: Virtual time between two flights: past the watchdog's 1 s, as between flights in a lab.
PAUSE_S = 3.0


def onboard_config(*, reboot: bool = True) -> StationConfig:
    """``configs/four-onboard.yaml`` as shipped, with ``flight.reboot_after_onboard``."""
    config = load(REPO / "configs" / "four-onboard.yaml")
    assert config.onboard
    assert config.flight.reboot_after_onboard
    return replace(config, flight=replace(config.flight, reboot_after_onboard=reboot))


def test_two_onboard_flights_the_second_takes_off_without_a_power_cycle(tmp_path: Path) -> None:
    results, notes, supervisor = fly_in_one_world(
        onboard_config(), tmp_path, [take_off_land_quit, take_off_land_quit], pause_s=PAUSE_S
    )
    for flight in (0, 1):
        stop = results[flight].safety_stop
        assert stop is not None
        assert stop.confirmed
        assert not stop.plan.needed, stop.plan
        outcome = results[flight].reboot
        assert outcome is not None
        assert outcome.ready == NAMES, outcome
        assert not outcome.failed
        assert not outcome.plan.kept
        assert all(0.0 < seconds < ANSWER_TIMEOUT_S for _, seconds in outcome.answered)
        ready = [n for n in notes[flight] if "ready for the next flight" in n]
        assert len(ready) == 1, notes[flight]
        assert ready[0].startswith(
            "reboot: cf1, cf2, cf3, cf4: rebooted, ready for the next flight"
        )
        assert all(state != STATE_NAMES[LOCKED] for state in supervisor[flight]), supervisor
    # The second flight took off (take_off_land_quit waits for all four in HOVER), unrefused.
    assert not any("not ready to fly" in n for n in notes[1]), notes[1]
    assert results[1].final_states == dict.fromkeys(NAMES, "GROUNDED")


def test_without_the_reboot_the_watchdog_locks_them_and_the_next_take_off_is_refused(
    tmp_path: Path,
) -> None:
    async def try_to_take_off(station: StationHandle) -> None:
        await until(
            station,
            lambda s: all(v.link == "ready" and "locked" in v.progress for v in s.vehicles),
            "connected, and shown as locked",
        )
        await station.commands.put(cmd.Takeoff())
        await asyncio.sleep(1.0)
        await station.commands.put(cmd.Quit())

    results, notes, supervisor = fly_in_one_world(
        onboard_config(reboot=False),
        tmp_path,
        [take_off_land_quit, try_to_take_off],
        pause_s=PAUSE_S,
    )
    outcome = results[0].reboot
    assert outcome is not None
    assert outcome.ready == ()
    assert outcome.plan.kept == tuple((n, "flight.reboot_after_onboard is false") for n in NAMES)
    assert any("cf1: not rebooted (flight.reboot_after_onboard is false)" in n for n in notes[0])
    refusals = [n for n in notes[1] if "not ready to fly" in n]
    assert len(refusals) == 4, notes[1]
    assert all("supervisor is locked (emergency stop): power-cycle it" in n for n in refusals)
    assert supervisor[1] == ["Locked"] * 4


def test_an_e_stopped_vehicle_is_not_rebooted_and_stays_locked(tmp_path: Path) -> None:
    async def estop_cf1_land_the_rest(station: StationHandle) -> None:
        await until_ready(station)
        await station.commands.put(cmd.Takeoff())
        await until(station, in_state("HOVER"), "all hovering")
        await station.commands.put(cmd.EmergencyStop(vehicle="cf1"))
        await until(station, lambda s: s.vehicles[0].state == "EMERGENCY", "cf1 stopped")
        await station.commands.put(cmd.Land())
        await until(
            station,
            lambda s: all(v.state == "GROUNDED" for v in s.vehicles[1:]),
            "the others grounded",
        )
        await asyncio.sleep(1.0)  # cf1's lock shows in its telemetry
        await station.commands.put(cmd.Quit())

    results, notes, supervisor = fly_in_one_world(
        onboard_config(), tmp_path, [estop_cf1_land_the_rest], pause_s=PAUSE_S
    )
    outcome = results[0].reboot
    assert outcome is not None
    assert outcome.ready == ("cf2", "cf3", "cf4"), outcome
    assert [name for name, _why in outcome.plan.kept] == ["cf1"]
    kept = [n for n in notes[0] if n.startswith("reboot: cf1: not rebooted")]
    assert kept == [
        "reboot: cf1: not rebooted (its motors were stopped in flight (EMERGENCY)): "
        "stays locked: power-cycle it"
    ], notes[0]
    assert supervisor[0][0] == "Locked"
    assert all(state != "Locked" for state in supervisor[0][1:]), supervisor
