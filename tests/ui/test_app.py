"""The terminal app, driven headless: pipe input in, commands out, terminal restored."""

from __future__ import annotations

import asyncio
import io
import logging
import sys
from typing import TYPE_CHECKING

import pytest
from prompt_toolkit.data_structures import Size
from prompt_toolkit.input import PipeInput, create_pipe_input
from prompt_toolkit.output import DummyOutput, Output
from prompt_toolkit.output.vt100 import Vt100_Output

from swarmctl.commands import (
    NUDGE_STEP_M,
    Command,
    EmergencyStop,
    Land,
    Nudge,
    Quit,
    Select,
    Takeoff,
    ToggleFollow,
)
from swarmctl.ui.app import LiveView, run_ui
from tests.ui.snapshots import BUSY, QUITTING

if TYPE_CHECKING:
    from collections.abc import Iterator

    from swarmctl.model import SwarmSnapshot

UP, DOWN, RIGHT, LEFT = "\x1b[A", "\x1b[B", "\x1b[C", "\x1b[D"
PAGE_UP, PAGE_DOWN, CTRL_C = "\x1b[5~", "\x1b[6~", "\x03"


@pytest.fixture
def pipe() -> Iterator[PipeInput]:
    with create_pipe_input() as pipe_input:
        yield pipe_input


async def type_keys(
    pipe: PipeInput,
    keys: str,
    expected: int,
    *,
    maxsize: int = 0,
    output: Output | None = None,
    snapshot: SwarmSnapshot | None = BUSY,
) -> list[Command]:
    """Run the UI, type ``keys``, collect ``expected`` commands, then let the station finish."""
    commands: asyncio.Queue[Command] = asyncio.Queue(maxsize=maxsize)
    done = asyncio.Event()
    ui = asyncio.ensure_future(
        run_ui(
            lambda: snapshot,
            commands,
            done=done,
            terminal_input=pipe,
            terminal_output=output or DummyOutput(),
        )
    )
    pipe.send_text(keys)
    got = [await asyncio.wait_for(commands.get(), 10) for _ in range(expected)]
    done.set()
    await asyncio.wait_for(ui, 10)
    assert commands.empty(), f"unexpected extra commands: {commands.qsize()}"
    return got


async def test_keys_become_commands_in_order(pipe: PipeInput) -> None:
    keys = "t2l q" + UP + DOWN + LEFT + RIGHT + PAGE_UP + PAGE_DOWN
    assert await type_keys(pipe, keys, 11) == [
        Takeoff(),
        Select(2),
        Land(),
        EmergencyStop(),
        Quit(),
        Nudge(dx=NUDGE_STEP_M),
        Nudge(dx=-NUDGE_STEP_M),
        Nudge(dy=NUDGE_STEP_M),
        Nudge(dy=-NUDGE_STEP_M),
        Nudge(dz=NUDGE_STEP_M),
        Nudge(dz=-NUDGE_STEP_M),
    ]


async def test_other_keys_digits_capitals_and_ctrl_c(pipe: PipeInput) -> None:
    keys = "x0z" + "9" + "a" + "f" + "T" + "Q" + CTRL_C + "1"
    assert await type_keys(pipe, keys, 7) == [
        Select(9),
        Select(None),
        ToggleFollow(),
        Takeoff(),
        Quit(),
        Quit(),
        Select(1),
    ]


async def test_ctrl_c_goes_to_on_interrupt_instead_of_the_queue(pipe: PipeInput) -> None:
    """``fly`` hands Ctrl-C to its signal rule, so it acts exactly as a SIGINT from outside."""
    commands: asyncio.Queue[Command] = asyncio.Queue()
    done = asyncio.Event()
    interrupts: list[int] = []

    def interrupted() -> None:
        interrupts.append(1)
        done.set()

    ui = asyncio.ensure_future(
        run_ui(
            lambda: BUSY,
            commands,
            done=done,
            terminal_input=pipe,
            terminal_output=DummyOutput(),
            on_interrupt=interrupted,
        )
    )
    pipe.send_text("t" + CTRL_C)
    assert await asyncio.wait_for(commands.get(), 10) == Takeoff()
    await asyncio.wait_for(ui, 10)
    assert interrupts == [1]
    assert commands.empty()


async def test_a_full_queue_delays_but_never_drops_or_reorders(pipe: PipeInput) -> None:
    got = await type_keys(pipe, "tlf 3a", 6, maxsize=1)
    assert got == [Takeoff(), Land(), ToggleFollow(), EmergencyStop(), Select(3), Select(None)]


async def test_exits_at_once_when_the_station_is_already_done(pipe: PipeInput) -> None:
    done = asyncio.Event()
    done.set()
    commands: asyncio.Queue[Command] = asyncio.Queue()
    await asyncio.wait_for(
        run_ui(
            lambda: None, commands, done=done, terminal_input=pipe, terminal_output=DummyOutput()
        ),
        10,
    )


async def test_cancellation_restores_stdout(pipe: PipeInput) -> None:
    stdout, stderr = sys.stdout, sys.stderr
    commands: asyncio.Queue[Command] = asyncio.Queue()
    ui = asyncio.ensure_future(
        run_ui(lambda: BUSY, commands, terminal_input=pipe, terminal_output=DummyOutput())
    )
    pipe.send_text("t")
    assert await asyncio.wait_for(commands.get(), 10) == Takeoff()
    assert sys.stdout is not stdout  # prints go to the log pane while the UI runs
    ui.cancel()
    with pytest.raises(asyncio.CancelledError):
        await ui
    assert (sys.stdout, sys.stderr) == (stdout, stderr)


def screen() -> tuple[io.StringIO, Vt100_Output]:
    buffer = io.StringIO()
    return buffer, Vt100_Output(buffer, lambda: Size(rows=40, columns=100), term="xterm")


async def test_renders_the_view_with_logs_and_prints_in_its_pane(pipe: PipeInput) -> None:
    buffer, output = screen()
    terminal = sys.stderr
    handler = logging.StreamHandler(terminal)
    root = logging.getLogger()
    root.addHandler(handler)
    root_level = root.level
    root.setLevel(logging.INFO)
    try:
        commands: asyncio.Queue[Command] = asyncio.Queue()
        done = asyncio.Event()
        ui = asyncio.ensure_future(
            run_ui(lambda: BUSY, commands, done=done, terminal_input=pipe, terminal_output=output)
        )
        pipe.send_text("t")
        assert await asyncio.wait_for(commands.get(), 10) == Takeoff()
        assert handler not in root.handlers  # its lines go to the pane while the UI runs
        logging.getLogger("swarmctl.test").info("cf1 took off")
        print("a stray print")
        done.set()
        await asyncio.wait_for(ui, 10)
        assert handler in root.handlers  # given back to the root logger
    finally:
        root.removeHandler(handler)
        root.setLevel(root_level)
    text = buffer.getvalue()
    assert "cf1 took off" in text
    assert "a stray print" in text
    assert "STALE 250ms" in text  # the rich view, rendered to ANSI
    assert "\x1b[" in text
    assert handler.stream is terminal


def test_live_view_renders_only_when_the_snapshot_or_width_changes() -> None:
    current: list[SwarmSnapshot | None] = [None]
    view = LiveView(lambda: current[0])
    assert "waiting for the station" in view.text(100)
    view.text(100)
    assert view.renders == 1
    current[0] = BUSY
    busy = view.text(100)
    assert "cf2" in busy
    assert view.renders == 2
    view.text(100)
    assert view.renders == 2
    view.text(80)
    assert view.renders == 3
    current[0] = QUITTING
    assert "QUITTING" in view.text(80)
    assert view.renders == 4


def test_live_view_newest_wins() -> None:
    published: list[SwarmSnapshot] = [BUSY, QUITTING]
    view = LiveView(lambda: published[-1])
    text = view.text(100)
    assert "QUITTING" in text
    assert view.renders == 1


def big_swarm() -> SwarmSnapshot:
    from dataclasses import replace

    from tests.ui.snapshots import HOVERING

    vehicles = tuple(replace(HOVERING, name=f"cf{i + 1}") for i in range(49))
    return replace(BUSY, vehicles=vehicles, selected=None)


async def test_page_keys_send_no_command(pipe: PipeInput) -> None:
    # "]" twice, then a flight key: only that one reaches the queue (type_keys checks no more
    # came).
    assert await type_keys(pipe, "][t", 1, snapshot=big_swarm()) == [Takeoff()]


def test_page_keys_turn_the_live_view() -> None:
    from types import SimpleNamespace

    from swarmctl.ui.app import _CommandForwarder, _key_bindings

    swarm = big_swarm()
    view = LiveView(lambda: swarm)
    view.text(100, 40)
    assert view.page is not None
    assert view.page.number == 0
    bindings = _key_bindings(_CommandForwarder(asyncio.Queue()), None, view)
    redraws: list[int] = []
    event = SimpleNamespace(app=SimpleNamespace(invalidate=lambda: redraws.append(1)))
    for key, expected in (("]", 1), ("]", 1), ("[", 0)):
        (binding,) = bindings.get_bindings_for_keys((key,))
        binding.handler(event)  # type: ignore[arg-type]
        view.text(100, 40)
        assert view.page.number == expected
    assert len(redraws) == 3


def test_redraws_slow_down_when_a_render_costs_more_than_its_share() -> None:
    from swarmctl.ui.app import redraw_wait

    assert redraw_wait(0.1, 0.0) == 0.1
    assert redraw_wait(0.1, 0.002) == 0.1  # 4 ms a redraw at 10 Hz: 4 % of the loop
    assert redraw_wait(0.1, 0.010) == pytest.approx(0.4)  # a loaded machine: 2.5 Hz
