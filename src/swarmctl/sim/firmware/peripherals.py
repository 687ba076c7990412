"""What one simulated Crazyflie has besides its CRTP services: memories, sensors, decks.

:class:`Peripherals` bundles the memory subsystem (``firmware.memory``), the Kalman
covariance model (``firmware.kalman``), the barometer (``firmware.sensors``) and a fitted Flow
deck (``firmware.flowdeck``), so the firmware can ask one object for their log values, their
timers and what a parameter write or a reboot does to them. Pure: ``now`` is an argument.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmctl.sim.firmware.flowdeck import FlowDeck
from swarmctl.sim.firmware.kalman import KalmanCovariance
from swarmctl.sim.firmware.memory import MemoryService
from swarmctl.sim.firmware.sensors import Barometer

if TYPE_CHECKING:
    from collections.abc import Callable

    from swarmctl.sim.firmware.params import ParamStore
    from swarmctl.sim.swarm import SimSwarm

__all__ = ["Peripherals"]


class Peripherals:
    """Memories, covariance model, barometer and decks of vehicle ``index`` (module docstring).

    Args:
        swarm: the physics.
        index: the lane.
        decks: the fitted decks (``deck`` parameter names).
        chip_id: what tells this vehicle's chips apart (serials, noise seeds).
        param: reads a parameter as a float.
        now: the time of construction.
    """

    def __init__(
        self,
        swarm: SimSwarm,
        index: int,
        decks: tuple[str, ...],
        chip_id: int,
        param: Callable[[str], float],
        now: float,
    ) -> None:
        self.memory = MemoryService(decks, chip_id)
        self.kalman = KalmanCovariance(param, now)
        self._baro = Barometer(swarm, index)
        self._flow: FlowDeck | None = None
        if "bcFlow2" in decks:
            seed = chip_id & 0xFFFF_FFFF
            self._flow = FlowDeck(swarm, index, self.kalman, param, seed, now)

    def next_deadline(self) -> float | None:
        """When a deck next measures, or None."""
        return None if self._flow is None else self._flow.next_deadline()

    def on_deadline(self, t: float) -> None:
        """Measure with every deck due at ``t``."""
        if self._flow is not None and self._flow.next_deadline() <= t:
            self._flow.measure(t)

    def read(self, name: str, now: float) -> float | None:
        """Log variable ``name`` if it is one of theirs (``baro``, ``memTst``, deck groups)."""
        group, _, item = name.partition(".")
        if group == "baro":
            return self._baro.read(item)
        if name == "memTst.errCntW":
            return float(self.memory.tester_write_errors)
        if self._flow is not None and group in ("motion", "range"):
            flow = self._flow
            values = {"deltaX": flow.delta[0], "deltaY": flow.delta[1], "squal": flow.squal}
            return flow.zrange_mm if item == "zrange" else values[item]
        return None

    def written(self, store: ParamStore, changed: tuple[int, ...], now: float) -> None:
        """React to parameter writes: the estimator reset, the memory tester's reset."""
        for ident in changed:
            name = store.specs[ident].complete_name
            if name == "kalman.resetEstimation" and store.value(ident):
                self.kalman.reset(now)
                if self._flow is not None:
                    self._flow.reset(now)
            elif name == "memTst.resetW" and store.value(ident):
                self.memory.reset_tester()
                store.set(name, 0)

    def reboot(self, now: float) -> None:
        """The STM32 booted: RAM memories and estimates start over."""
        self.kalman.reset(now)
        self.memory.reset()
        if self._flow is not None:
            self._flow.reset(now)
