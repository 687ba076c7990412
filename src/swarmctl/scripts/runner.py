"""Play a script's timed steps against a running station (an ``extras`` task of ``Station``).

Commands go through ``station.commands`` exactly as keys do (design.md lesson 13: the station
cannot tell a script from an operator); mocap faults are set off live on the simulated VRPN
server, whose own clock counts from its start. At ``duration_s`` the script quits as ``q``
would (land everything, then exit) and, if the vehicles have not settled after the station's
landing timeout, quits at once. Times are script times: loop time minus ``origin``.
"""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING

from swarmctl import commands as cmd
from swarmctl.recording.records import EventKind
from swarmctl.scripts.schema import CommandStep, MocapFaultStep

if TYPE_CHECKING:
    from swarmctl.scripts.schema import Script
    from swarmctl.sim.world import SimWorld
    from swarmctl.station import Station

__all__ = ["play_script"]


async def _sleep_until(deadline: float) -> None:
    loop = asyncio.get_running_loop()
    delay = deadline - loop.time()
    if delay > 0:
        await asyncio.sleep(delay)


def _note(station: Station, text: str) -> None:
    if station.control is not None:
        now = asyncio.get_running_loop().time()
        station.control.event(now, EventKind.NOTE, f"script: {text}")


#: How long the first command waits for every vehicle to be connected and ready.
READY_TIMEOUT_S = 10.0
_READY_POLL_S = 0.02


async def _wait_until_ready(station: Station) -> float:
    """Wait (at most READY_TIMEOUT_S) until every vehicle is ready to fly; return the wait."""
    loop = asyncio.get_running_loop()
    started = loop.time()
    while loop.time() - started < READY_TIMEOUT_S:
        control = station.control
        if control is not None and all(not v.progress for v in control.vehicles):
            break
        await asyncio.sleep(_READY_POLL_S)
    return loop.time() - started


async def play_script(
    station: Station, script: Script, *, origin: float, world: SimWorld | None
) -> None:
    """Give every step at its time, then quit at ``duration_s`` (see the module docstring).

    The first command waits until every vehicle is connected and ready (a fresh TOC cache
    makes connecting take ~2 s); a note on the timeline says how long it was held.
    """
    waited_for_ready = False
    for step in script.steps:
        await _sleep_until(origin + step.at)
        if isinstance(step, CommandStep):
            if not waited_for_ready:
                waited_for_ready = True
                held = await _wait_until_ready(station)
                if held > 0:
                    _note(station, f"first command held {held:.2f} s until every vehicle was ready")
            if step.follow is False and not station.operator.follow:
                # A follow *gesture* does not set the station's follow toggle, so the first
                # toggle would only (quietly) ask for follow again: toggle on, then off.
                await station.commands.put(cmd.ToggleFollow())
            elif step.follow is True and station.operator.follow:
                continue
            await station.commands.put(step.command)
        elif isinstance(step, MocapFaultStep):
            if world is None:
                continue
            if step.body is None:
                _note(station, f"mocap server stops for {step.duration_s:g} s")
                world.vrpn.stop_for(step.duration_s)
            else:
                _note(station, f"mocap body {step.body} hidden for {step.duration_s:g} s")
                world.vrpn.dropout(step.body, world.vrpn.now, step.duration_s)
        else:
            fault = step.fault
            target = fault.vehicle or ("all" if fault.radio is None else f"radio {fault.radio}")
            _note(station, f"fault {fault.kind} on {target} (scheduled in the simulator)")
    await _sleep_until(origin + script.duration_s)
    _note(station, "end of script: quit")
    await station.commands.put(cmd.Quit())  # the station bounds the landing (quit_timeout_s)
