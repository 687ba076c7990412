"""Load (or, on the first run, compile) the flight kernels before the flight, and say so.

Two numba kernels fly with every ``swarmctl fly``: the ground controller's cascade
(``control.kernel``, compiled when it is imported) and, with ``--sim``, the simulator's physics
runner (``sim.kernels``, compiled on its first call). Compiling both takes 20–30 s; loading them
from numba's disk cache (``numba_cache``) well under a second of that. Left to themselves they
compile in the middle of start-up — the simulator's inside the first radio transaction — behind
a screen that says nothing. So the command line does both here, before the event loop starts,
and prints one line when (and only when) numba really compiles, and one when it is done.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Callable
    from pathlib import Path

__all__ = ["compiled_line", "compiling_line", "prepare_flight_kernels"]


def compiling_line(cache: Path) -> str:
    """What the user sees while numba compiles (only on a run with a cold cache)."""
    return (
        "compiling the flight kernels (first run only, about 20-30 s; "
        f"later runs load them from {cache})..."
    )


def compiled_line(seconds: float) -> str:
    """What the user sees when the compile is done."""
    return f"compiled the flight kernels in {seconds:.1f} s"


class _FirstCompile:
    """A numba ``numba:compile`` listener: notes the first compile that really happens.

    numba fires the event only after a cache miss, so a run whose kernels load from the cache
    never calls it. Kernels compile their helpers too (one event each); only the first counts.
    """

    def __init__(self, on_first: Callable[[], None]) -> None:
        self._on_first = on_first
        self.started: float | None = None

    def notify(self, event: Any) -> None:
        if event.is_start:
            self.on_start(event)
        else:
            self.on_end(event)

    def on_start(self, _event: Any) -> None:
        if self.started is None:
            self.started = time.perf_counter()
            self._on_first()

    def on_end(self, _event: Any) -> None:
        pass


def prepare_flight_kernels(*, sim: bool, cache: Path, say: Callable[[str], None]) -> float | None:
    """Load or compile the controller kernel (and the simulator's with ``sim``).

    ``say`` gets :func:`compiling_line` before a compile and :func:`compiled_line` after it.
    Returns how long compiling took, or None when everything came from the cache.
    """
    from numba.core import event

    event.Listener.register(_FirstCompile)  # an ABC: lets numba's isinstance check pass
    listener = _FirstCompile(lambda: say(compiling_line(cache)))
    with event.install_listener("numba:compile", listener):
        import swarmctl.control.kernel  # noqa: F401 - compiled or loaded at import

        if sim:
            from swarmctl.sim import SimSwarm, VehicleParams

            # One physics tick of a one-vehicle swarm runs the runner with the argument types
            # of every swarm (array dtypes and ranks do not depend on the vehicle count).
            swarm = SimSwarm(VehicleParams(), [(0.0, 0.0, 0.0)], compiled=True)
            swarm.advance(1.0 / swarm.params.physics_rate_hz)
    if listener.started is None:
        return None
    seconds = time.perf_counter() - listener.started
    say(compiled_line(seconds))
    return seconds
