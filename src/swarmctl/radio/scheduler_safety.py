"""The safety path of ``RadioScheduler``: stop requests that jump every queue of the dongle.

A stop has to reach the vehicles whatever else the owner task is doing, and its caller has to
get a report back within a bound even when the dongle hangs or has gone. This module holds that
hand-over — a request waits in one slot that the owner loop checks before anything else, and
the caller waits on it under a timeout — apart from the queueing of everything else in
``radio.scheduler``. What a stop sends is ``radio.stopping``'s business.

A stop may also be for vehicles this dongle does not serve (``stop_adopted``): those of a dongle
that was unplugged, whose vehicles would otherwise keep their last thrust until the firmware's
2 s watchdog (crtp.md §4.3). The owner loop aims at their channel, rate and address like at any
other target, with a safelink state of its own for each (the counters belong to a dongle and an
address, crtp.md §2.5). ``wait_ended`` is how the station learns that a dongle has gone;
``radio.takeover`` picks which remaining dongle adopts its vehicles.
"""

from __future__ import annotations

import asyncio
import logging
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.radio.link import VehicleLink
from swarmctl.radio.stopping import StopProgress, StopReport, pipe_of, send_stop

if TYPE_CHECKING:
    from collections.abc import Callable, Collection, Mapping

    from swarmctl.errors import SwarmctlError
    from swarmctl.radio.base import RadioLink, RadioTarget
    from swarmctl.radio.link.config import LinkConfig
    from swarmctl.radio.stopping import Pipe

__all__ = ["SchedulerSafetyPath", "StopRequest"]

_log = logging.getLogger("swarmctl.radio")


@dataclass(slots=True)
class StopRequest:
    """A stop waiting for the owner loop, and the future its caller waits on."""

    links: tuple[VehicleLink, ...]
    pipes: tuple[Pipe, ...]
    repeats: int
    progress: StopProgress
    done: asyncio.Future[StopReport]
    estop_if_unreached: tuple[Pipe, ...] = ()
    brief: bool = False


class SchedulerSafetyPath:
    """``stop_all`` / ``broadcast_estop`` / ``resume_setpoints`` of ``RadioScheduler``.

    The scheduler sets the attributes below; its ``run()`` takes ``_stop`` ahead of every other
    job and hands it to ``_send_stop``.
    """

    radio: RadioLink
    config: LinkConfig
    error: SwarmctlError | None
    _clock: Callable[[], float]
    _wake_event: asyncio.Event
    _order: list[VehicleLink]
    _stop: StopRequest | None
    _running: bool
    _busy_s: float
    _ended: asyncio.Event

    async def wait_ended(self) -> SwarmctlError | None:
        """Wait until ``run()`` has ended; its error (``RadioUnplugged`` …), None if closed."""
        await self._ended.wait()
        return self.error

    async def stop_all(
        self,
        *,
        repeats: int | None = None,
        timeout: float | None = None,  # noqa: ASYNC109 - a bound that ends in a report
        estop_broadcast: bool = True,
    ) -> StopReport:
        """Stop every vehicle now, bypassing every queue; bounded in time; never raises.

        Each vehicle gets stop setpoints ``repeats`` times, then (``estop_broadcast``) the
        emergency stops are broadcast on every pipe of this dongle's vehicles — see
        ``swarmctl.radio.stopping``. Setpoints submitted afterwards are ignored until
        ``resume_setpoints()``. Gives up after ``timeout`` (``stop_timeout_s``) with what was
        confirmed by then; problems are logged and listed in the report.
        """
        for link in self._order:
            link.engine.halt_setpoints(True)
        pipes = tuple(dict.fromkeys(pipe_of(link.target) for link in self._order))
        return await self._request_stop(
            tuple(self._order), pipes if estop_broadcast else (), repeats, timeout
        )

    async def stop_adopted(
        self,
        targets: Mapping[str, RadioTarget],
        *,
        estop_if_unreached: Collection[Pipe] = (),
        repeats: int | None = None,
        timeout: float | None = None,  # noqa: ASYNC109 - a bound that ends in a report
    ) -> StopReport:
        """Stop vehicles this dongle does not serve (name → target) now; never raises.

        Each gets the stop setpoints on its own channel, rate and address, up to ``repeats``
        rounds but no more once a round was acked whole (this dongle's own vehicles wait
        meanwhile), so its acks confirm the stop vehicle by vehicle; then the e-stops are
        broadcast on each pipe of ``estop_if_unreached`` where one of them did not ack.
        """
        guests = tuple(
            VehicleLink(name, target, config=self.config, clock=self._clock, wake=_no_wake)
            for name, target in targets.items()
        )
        return await self._request_stop(
            guests, (), repeats, timeout, tuple(dict.fromkeys(estop_if_unreached)), brief=True
        )

    async def broadcast_estop(
        self,
        pipes: Collection[Pipe],
        *,
        repeats: int | None = None,
        timeout: float | None = None,  # noqa: ASYNC109 - a bound that ends in a report
    ) -> StopReport:
        """Broadcast the emergency stops on ``pipes`` now, bypassing every queue; never raises.

        Every Crazyflie listening on those channels/rates locks until it is power-cycled, the
        vehicles of other dongles on the same channel included. ``reached`` stays empty (a
        broadcast is never acked); ``broadcast`` says whether every one went out.
        """
        return await self._request_stop((), tuple(dict.fromkeys(pipes)), repeats, timeout)

    async def _request_stop(
        self,
        links: tuple[VehicleLink, ...],
        pipes: tuple[Pipe, ...],
        repeats: int | None,
        timeout: float | None,  # noqa: ASYNC109 - a bound that ends in a report
        estop_if_unreached: tuple[Pipe, ...] = (),
        *,
        brief: bool = False,
    ) -> StopReport:
        repeats = self.config.stop_repeats if repeats is None else repeats
        timeout = self.config.stop_timeout_s if timeout is None else timeout
        progress = StopProgress(tuple(link.name for link in links), self._clock())
        if self.error is not None:
            return progress.report(self._clock(), str(self.error))
        future: asyncio.Future[StopReport] = asyncio.get_running_loop().create_future()
        stop = StopRequest(links, pipes, repeats, progress, future, estop_if_unreached, brief)
        try:
            async with asyncio.timeout(timeout):
                while self._stop is not None:  # one already waiting: let it go first
                    await asyncio.shield(self._stop.done)
                if not self._running:
                    return await self._send_stop(stop)
                self._stop = stop
                self._wake_event.set()
                return await asyncio.shield(future)
        except TimeoutError:
            _log.error("radio %d: stop not finished after %.2f s", self.radio.info.index, timeout)
            return progress.report(self._clock(), f"timed out after {timeout:.2f} s")

    def resume_setpoints(self) -> None:
        """Accept setpoints again after ``stop_all``."""
        for link in self._order:
            link.engine.halt_setpoints(False)

    async def _send_stop(self, stop: StopRequest) -> StopReport:
        start = self._clock()
        try:
            return await send_stop(
                self.radio, stop.links, repeats=stop.repeats, pipes=stop.pipes,
                clock=self._clock, progress=stop.progress,
                estop_if_unreached=stop.estop_if_unreached, brief=stop.brief,
            )  # fmt: skip
        finally:
            self._busy_s += self._clock() - start


def _no_wake() -> None:
    """An adopted vehicle's link has no queue for the owner loop to wake up for."""
