"""Hotkeys through the real terminal UI (``ui.run_ui``) as the station's UI, in lockstep.

Keys go in through a prompt_toolkit pipe input (``DummyOutput`` renders nothing); the UI turns
them into commands on the station's queue exactly as on a terminal.
"""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING

from prompt_toolkit.input import create_pipe_input
from prompt_toolkit.output import DummyOutput

from swarmctl.ui import run_ui
from tests.station.flying import fly, in_state, now, two_config, until, until_ready

if TYPE_CHECKING:
    from pathlib import Path

    from prompt_toolkit.input import PipeInput

    from swarmctl.sim.world import SimWorld
    from swarmctl.station import StationHandle, UiRunner


def terminal(pipe: PipeInput) -> UiRunner:
    return lambda snapshots, commands, done: run_ui(
        snapshots, commands, done=done, terminal_input=pipe, terminal_output=DummyOutput()
    )


def test_select_then_t_l_and_q_exits_once_grounded(tmp_path: Path) -> None:
    with create_pipe_input() as pipe:

        async def keys(station: StationHandle, _world: SimWorld, marks: dict[str, float]) -> None:
            await until_ready(station)
            pipe.send_text("1t")  # select cf1, take it off
            await until(station, in_state("HOVER", vehicles=["cf1"]), "cf1 hovering")
            assert in_state("GROUNDED", vehicles=["cf2"])(station.snapshot())  # type: ignore[arg-type]
            pipe.send_text("at")  # keys act on all again: take off the rest
            await until(station, in_state("HOVER"), "all hovering")
            pipe.send_text("l")
            await until(station, in_state("LANDING", "GROUNDED"), "all landing")
            marks["q"] = now()
            pipe.send_text("q")
            await asyncio.sleep(60)  # the station ends this task once everything is grounded

        flight = fly(two_config(), tmp_path, keys, ui=terminal(pipe))
    assert flight.error is None
    assert flight.states("cf1") == ["GROUNDED", "TAKEOFF", "HOVER", "LANDING", "GROUNDED"]
    assert flight.states("cf2") == ["GROUNDED", "TAKEOFF", "HOVER", "LANDING", "GROUNDED"]
    cf1_up = float(
        flight.rows("cf1")[[r["state"] for r in flight.rows("cf1")].index("TAKEOFF")]["t_s"]
    )
    cf2_up = float(
        flight.rows("cf2")[[r["state"] for r in flight.rows("cf2")].index("TAKEOFF")]["t_s"]
    )
    assert cf2_up - cf1_up > 2.0  # only cf1 took off on "1t"
    commands = flight.event_texts("command")
    assert commands == ["Select", "Takeoff", "Select", "Takeoff", "Land", "Quit"]
    assert flight.result is not None
    assert dict(flight.result.final_states) == {"cf1": "GROUNDED", "cf2": "GROUNDED"}
    last = float(flight.ticks[-1]["t_s"])
    assert last - flight.marks["q"] < 3.0  # it exited once grounded, not after the 60 s
    assert flight.reached() == {"cf1", "cf2"}


def test_second_q_while_flying_stops_at_once(tmp_path: Path) -> None:
    with create_pipe_input() as pipe:

        async def keys(station: StationHandle, _world: SimWorld, marks: dict[str, float]) -> None:
            await until_ready(station)
            pipe.send_text("t")
            await until(station, in_state("HOVER"), "all hovering")
            pipe.send_text("q")
            await until(station, in_state("LANDING"), "all landing")
            marks["qq"] = now()
            pipe.send_text("q")
            await asyncio.sleep(60)

        flight = fly(two_config(), tmp_path, keys, ui=terminal(pipe))
    assert flight.error is None
    assert flight.event_texts("command") == ["Takeoff", "Quit", "Quit"]
    stop = next(float(e["t_s"]) for e in flight.events if e["text"].startswith("safety stop"))
    print(f"second q: safety stop {stop - flight.marks['qq']:.3f} s after the key")
    assert stop - flight.marks["qq"] < 0.1
    assert flight.result is not None
    for name in ("cf1", "cf2"):
        last = flight.rows(name)[-1]
        assert last["state"] == "LANDING"  # still in the air: stopped, not landed
        assert float(last["z_m"]) > 0.2
    assert flight.reached() == {"cf1", "cf2"}
