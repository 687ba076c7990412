"""The safety stop after a failing station task, in lockstep and through the CLI.

The readiness rule itself is tested on the pure core (tests/core/test_rules.py).
"""

from __future__ import annotations

import asyncio
import functools
from typing import TYPE_CHECKING

from swarmctl import commands as cmd
from swarmctl.cli import build_parser, run_command
from swarmctl.cli.fly_cmd import run_fly
from swarmctl.errors import SwarmctlError
from tests.station.flying import (
    ONE,
    fly,
    in_state,
    now,
    two_config,
    until,
    until_ready,
)

if TYPE_CHECKING:
    from pathlib import Path

    import pytest

    from swarmctl.sim.world import SimWorld
    from swarmctl.station import StationHandle


class InjectedError(SwarmctlError):
    """The fault this test puts into a station task."""


def test_a_failing_station_task_still_stops_every_vehicle(tmp_path: Path) -> None:
    async def fail_while_hovering(
        station: StationHandle, _world: SimWorld, marks: dict[str, float]
    ) -> None:
        await until_ready(station)
        await station.commands.put(cmd.Takeoff())
        await until(station, in_state("HOVER"), "all hovering")
        marks["raised"] = now()
        raise InjectedError("injected fault in a station task")

    flight = fly(two_config(), tmp_path, fail_while_hovering)
    assert isinstance(flight.error, InjectedError)
    notes = flight.event_texts("note")
    assert "safety stop: stop setpoints to cf1, cf2" in notes
    assert any(
        n.startswith("safety stop: stop setpoints acked by cf1, cf2 (2 of 2)") for n in notes
    )
    assert not any("NOT confirmed" in n for n in notes)
    # Both were in the air: the e-stop goes out on both channels.
    assert any(n.startswith("safety stop: e-stop broadcast on 80/2M, 90/2M") for n in notes)
    assert any(r["state"] == "HOVER" for r in flight.ticks)


def test_a_failing_station_task_is_one_line_from_the_cli(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    async def fail_soon(_station: StationHandle) -> None:
        await asyncio.sleep(1.0)
        raise InjectedError("injected fault\nwith a second line")

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    args = build_parser().parse_args(
        ["fly", str(ONE), "--sim", "--lockstep", "--log-dir", str(tmp_path)]
    )
    args.run = functools.partial(run_fly, extras=[fail_soon])
    code = run_command(args)
    assert code == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == "swarmctl: error: injected fault"
    events = next(tmp_path.glob("*.events.csv")).read_text()
    assert "safety stop: stop setpoints to cf1" in events
    assert "safety stop: stop setpoints acked by cf1 (1 of 1)" in events
