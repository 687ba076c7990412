"""cflib's MotionCommander pattern on the simulated Flow deck v2, through the driver.

``MotionCommander.forward(0.5)`` sends hover setpoints (body vx 0.2 m/s at a fixed height)
every 0.2 s for 2.5 s, then vx 0. With only the deck's range and flow feeding the estimate,
the vehicle must cover about the asked distance: what is left short is the firmware's
velocity loop (kp 25, ki 1, no feed-forward) holding a little under 0.2 m/s against drag.
Lockstep virtual time, so the run is exact.
"""

from __future__ import annotations

import asyncio
from pathlib import Path

import pytest

from swarmctl import protocol as p
from swarmctl.config import load
from swarmctl.radio.setup import open_schedulers
from swarmctl.runtime import run_lockstep
from swarmctl.sim.radios import simulated_radios

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "one-flow.yaml"
PERIOD = 0.2  # MotionCommander's setpoint thread
HEIGHT = 0.4


def test_motion_commander_forward_half_a_metre_moves_half_a_metre() -> None:
    async def main() -> tuple[float, float, float]:
        config = load(CONFIG)
        sim = simulated_radios(config, lockstep=True, compiled=False)
        async with open_schedulers(config, backend=sim.backend, executor=sim.executor) as radios:
            link = radios[0].links[0]
            await link.wait_ready()
            swarm = sim.fleet.swarm

            async def hover(vx: float, z: float, seconds: float) -> None:
                for _ in range(round(seconds / PERIOD)):
                    link.set_setpoint(p.to_packet(p.HoverSetpoint(vx, 0.0, 0.0, z)))
                    await asyncio.sleep(PERIOD)

            await hover(0.0, 0.0, PERIOD)  # clears the thrust lock
            for step in range(1, 11):  # take_off: 0.2 m/s up to the height
                await hover(0.0, HEIGHT * step / 10, PERIOD)
            await hover(0.0, HEIGHT, 1.5)
            x0, y0 = (float(v) for v in swarm.position[0, :2])
            await hover(0.2, HEIGHT, 2.5)
            await hover(0.0, HEIGHT, 1.0)
            x1, y1, z1 = (float(v) for v in swarm.position[0])
        return x1 - x0, y1 - y0, z1

    dx, dy, z = run_lockstep(main())
    assert dx == pytest.approx(0.5, rel=0.12)
    assert abs(dy) < 0.05
    assert z == pytest.approx(HEIGHT, abs=0.05)
