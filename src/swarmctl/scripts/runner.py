"""Play a script's timed steps against a running station (an ``extras`` task of ``Station``).

A flight script is a list of timed events for the same swarm core the keys go to: each command
step becomes a ``ScriptStep`` on the station's queue at its time (design.md lesson 13: the core
cannot tell a script from an operator). Mocap faults are set off live on the simulated VRPN
server, whose own clock counts from its start. At ``duration_s`` the script quits as ``q``
would (land everything, then exit); the station stops the motors of whatever has not landed
after ``flight.quit_timeout_s``. Times are script times: loop time minus ``origin``. The runner
gets a ``StationHandle`` (queues, readiness, notes), never the station.
"""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING

from swarmctl.commands import Quit
from swarmctl.core.events import ScriptStep
from swarmctl.scripts.schema import CommandStep, MocapFaultStep

if TYPE_CHECKING:
    from swarmctl.scripts.schema import Script
    from swarmctl.sim.world import SimWorld
    from swarmctl.station import StationHandle

__all__ = ["play_script"]

#: How long the first command waits for every vehicle to be connected and ready.
READY_TIMEOUT_S = 10.0


async def _sleep_until(deadline: float) -> None:
    loop = asyncio.get_running_loop()
    delay = deadline - loop.time()
    if delay > 0:
        await asyncio.sleep(delay)


async def play_script(
    station: StationHandle, script: Script, *, origin: float, world: SimWorld | None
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
                held = await station.wait_ready(READY_TIMEOUT_S)
                if held > 0:
                    station.note(f"first command held {held:.2f} s until every vehicle was ready")
            await station.give(ScriptStep(step.command, step.follow))
        elif isinstance(step, MocapFaultStep):
            if world is None:
                continue
            if step.body is None:
                station.note(f"mocap server stops for {step.duration_s:g} s")
                world.vrpn.stop_for(step.duration_s)
            else:
                station.note(f"mocap body {step.body} hidden for {step.duration_s:g} s")
                world.vrpn.dropout(step.body, world.vrpn.now, step.duration_s)
        else:
            fault = step.fault
            target = fault.vehicle or ("all" if fault.radio is None else f"radio {fault.radio}")
            station.note(f"fault {fault.kind} on {target} (scheduled in the simulator)")
    await _sleep_until(origin + script.duration_s)
    station.note("end of script: quit")
    await station.give(ScriptStep(Quit()))  # the station bounds the landing (quit_timeout_s)
