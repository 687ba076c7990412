"""``CrazyradioLink``: the driver of ``radio.crazyradio`` as a ``RadioLink`` for the scheduler.

Each ``send`` is one hop to the dongle's executor (or one inline call) that does three things
in order: drain stale IN data when the previous transaction may have left some
(``Crazyradio.drain_if_needed``: after a lost ack or an IN timeout), aim at the target (only the
control transfers that change something, none at all in CR2 inline mode), and send. Draining
*before aiming* is the seed's packet-swap fix (seed.md "Radio findings"): a late ack can never
be read as the next vehicle's reply. ``drain_stale=False`` turns the fix off; it exists only to
demonstrate the failure in tests and benchmarks.

On open the ``RadioConfig`` settings are applied (power, ARC, ARD), and a Crazyradio 2.0 is put
in inline mode, which removes the ≈1 ms control transfer per vehicle switch (crtp.md §1.9, §12).
This module imports the driver, never ``usb`` itself; ``radio.base`` imports it by name only
when a ``"crazyradio"`` radio is opened.
"""

from __future__ import annotations

import asyncio
from contextlib import asynccontextmanager
from typing import TYPE_CHECKING

from swarmctl.protocol.crazyradio import InlineMode, RadioModel, RadioPower
from swarmctl.radio.base import RadioInfo, RadioStatistics
from swarmctl.radio.crazyradio import AsyncCrazyradio, Crazyradio
from swarmctl.radio.executors import InlineExecutor

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Sequence

    from swarmctl.config.schema import RadioConfig
    from swarmctl.model import DataRate
    from swarmctl.radio.base import Ack, RadioTarget
    from swarmctl.radio.executors import RadioExecutor

__all__ = ["CrazyradioLink", "open_crazyradio_link"]


class CrazyradioLink:
    """A ``RadioLink`` over an open ``AsyncCrazyradio`` (see the module docstring)."""

    def __init__(
        self, radio: AsyncCrazyradio, *, kind: str = "crazyradio", drain_stale: bool = True
    ) -> None:
        """Wrap an open dongle; ``drain_stale=False`` disables the packet-swap fix (tests only)."""
        self.radio = radio
        self._drain_stale = drain_stale
        driver = radio.radio
        self._info = RadioInfo(
            kind,
            driver.info.index,
            driver.info.serial,
            driver.model.value,
            str(driver.info.version),
            inline=driver.inline_mode is not InlineMode.OFF,
        )

    @property
    def info(self) -> RadioInfo:
        """Which dongle this is (index, serial, PA/CR2, firmware, inline mode)."""
        return self._info

    async def send(self, target: RadioTarget, payload: bytes) -> Ack:
        """Drain if needed, aim, send: one transaction in one executor hop.

        Raises:
            RadioUnplugged: the dongle left the bus.
            RadioTimeout: the dongle did not answer within its USB timeout.
            RadioError: any other USB failure.
        """
        drain = self._drain_stale
        channel, datarate, address = target.channel, target.datarate, target.address

        def exchange(radio: Crazyradio) -> Ack:
            if drain:
                radio.drain_if_needed()
            radio.configure(channel, datarate, address)
            return radio.send(payload)

        return await self.radio.run(exchange)

    async def send_no_ack(self, target: RadioTarget, payload: bytes, *, repeat: int = 1) -> None:
        """Drain if needed, aim, then write ``payload`` ``repeat`` times with the ack off.

        Raises:
            RadioUnplugged: the dongle left the bus.
            RadioError: any other USB failure.
        """
        drain = self._drain_stale
        channel, datarate, address = target.channel, target.datarate, target.address

        def fire(radio: Crazyradio) -> None:
            if drain:
                radio.drain_if_needed()
            radio.configure(channel, datarate, address)
            for _ in range(repeat):
                radio.send_no_ack(payload)

        await self.radio.run(fire)

    async def drain(self) -> int:
        """Throw away stale IN data now.

        Raises:
            RadioUnplugged: the dongle left the bus.
        """
        return await self.radio.drain()

    async def scan(
        self, first: int, last: int, datarates: Sequence[DataRate], address: int
    ) -> list[tuple[int, DataRate]]:
        """cflib's software scan over ``first..last`` (crtp.md §1.6), in one executor hop.

        Raises:
            RadioUnplugged: the dongle left the bus.
        """
        rates = tuple(datarates)
        return await self.radio.run(
            lambda radio: radio.scan_channels(first, last, datarates=rates, address=address)
        )

    def statistics(self) -> RadioStatistics:
        """The driver's counters in the backend-neutral form."""
        stats = self.radio.statistics()
        return RadioStatistics(
            transactions=stats.acks + stats.no_acks + stats.timeouts,
            acks=stats.acks,
            no_acks=stats.no_acks,
            timeouts=stats.timeouts,
            drained_frames=stats.drained_frames,
            control_transfers=stats.control_transfers,
        )

    async def aclose(self) -> None:
        """Close the dongle (and its worker thread)."""
        await self.radio.aclose()


def _apply_settings(radio: Crazyradio, config: RadioConfig) -> None:
    """Power, ARC, ARD from the config; inline mode on a Crazyradio 2.0."""
    radio.set_power(RadioPower(config.power))
    radio.set_arc(config.arc)
    if config.ard_us is not None:
        radio.set_ard_us(config.ard_us)
    if radio.model is RadioModel.CR2:
        radio.set_inline_mode(InlineMode.ON)


async def _open_driver(
    config: RadioConfig, backend: object | None, executor: RadioExecutor | None
) -> AsyncCrazyradio:
    index = None if config.serial is not None else config.index
    if isinstance(executor, InlineExecutor):
        return await AsyncCrazyradio.open(
            index, config.serial, backend, inline=True, device_time=executor.device_time
        )
    if executor is None:
        return await AsyncCrazyradio.open(index, config.serial, backend)
    driver = await asyncio.get_running_loop().run_in_executor(
        executor, lambda: Crazyradio.open(index, config.serial, backend)
    )
    return AsyncCrazyradio(driver, executor=executor)


@asynccontextmanager
async def open_crazyradio_link(
    config: RadioConfig,
    *,
    backend: object | None = None,
    executor: RadioExecutor | None = None,
    drain_stale: bool = True,
) -> AsyncIterator[CrazyradioLink]:
    """Open the Crazyradio a ``RadioConfig`` names (serial first, else index) and configure it.

    Raises:
        RadioNotFound: no such dongle.
        RadioPermissionError: the OS refused access (the message gives the udev rule).
        RadioBusy: another program holds it.
        RadioError: any other USB failure.
    """
    radio = await _open_driver(config, backend, executor)
    try:
        await radio.run(lambda driver: _apply_settings(driver, config))
        yield CrazyradioLink(radio, kind=config.kind, drain_stale=drain_stale)
    finally:
        await radio.aclose()
