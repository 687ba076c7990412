"""What the link layer needs from a dongle, and the registry that opens one by name.

``RadioLink`` is the ``typing.Protocol`` every radio backend satisfies (design.md lesson 6): the
scheduler only ever calls ``send``/``send_no_ack``/``drain``/``scan``/``aclose`` on it, so a
Crazyradio over real USB, the same driver over the simulated USB backend, or a future backend
all look alike. ``send(target, payload)`` is one whole transaction *including* the stale-ack
protection: the backend drains whatever a previous lost or timed-out transaction may have left
in the dongle before it aims at ``target`` (seed.md "Radio findings", packet swap; crtp.md §2.5).

Backends are found by the config's ``kind`` string in ``RADIO_BACKENDS``, python-can style, and
imported lazily with ``importlib``: only a run that selects ``"crazyradio"`` loads pyusb
(design.md lesson 2). Installed packages may add kinds through the ``swarmctl.radio`` entry-point
group. Nothing is registered at import time (design.md lesson 12).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from importlib.metadata import entry_points
from types import MappingProxyType
from typing import TYPE_CHECKING, Protocol, TypeAlias, cast

from swarmctl.errors import ConfigError
from swarmctl.model import BROADCAST_ADDRESS, DataRate
from swarmctl.protocol.crazyradio import RadioAck

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence
    from contextlib import AbstractAsyncContextManager

    from swarmctl.config.schema import RadioConfig
    from swarmctl.model import RadioUri
    from swarmctl.radio.executors import RadioExecutor

__all__ = [
    "ENTRY_POINT_GROUP",
    "RADIO_BACKENDS",
    "Ack",
    "RadioInfo",
    "RadioLink",
    "RadioOpener",
    "RadioStatistics",
    "RadioTarget",
    "open_radio",
    "radio_backend",
]

#: The answer to one radio transaction: ack flag, retries used, ack payload (crtp.md §1.3).
Ack: TypeAlias = RadioAck

#: Entry-point group through which installed packages add radio kinds (design.md lesson 6).
ENTRY_POINT_GROUP = "swarmctl.radio"

#: Built-in radio kinds → ``"module:attribute"`` of their opener, imported on first use.
RADIO_BACKENDS: Mapping[str, str] = MappingProxyType(
    {"crazyradio": "swarmctl.radio.crazyradio_link:open_crazyradio_link"}
)


@dataclass(frozen=True, slots=True)
class RadioTarget:
    """Where one radio packet goes: channel 0-125, data rate and 40-bit address (crtp.md §1.2).

    A vehicle's target is its unicast pipe; ``broadcast`` gives the pipe every Crazyflie on a
    channel also listens on, never acked (crtp.md §1.7).
    """

    channel: int
    datarate: DataRate
    address: int

    @classmethod
    def from_uri(cls, uri: RadioUri) -> RadioTarget:
        """The target a cflib-style radio URI names (the dongle part is not a target's)."""
        return cls(uri.channel, uri.datarate, uri.address)

    @classmethod
    def broadcast(cls, channel: int, datarate: DataRate) -> RadioTarget:
        """The broadcast pipe ``0xFFE7E7E7E7`` on a channel and rate (crtp.md §1.7)."""
        return cls(channel, DataRate(datarate), BROADCAST_ADDRESS)

    @property
    def is_broadcast(self) -> bool:
        """True for the never-acked broadcast address."""
        return self.address == BROADCAST_ADDRESS

    def __str__(self) -> str:
        return f"{self.channel}/{DataRate(self.datarate).label}/{self.address:010X}"


@dataclass(frozen=True, slots=True)
class RadioInfo:
    """Identity of an open dongle, for tables and messages."""

    kind: str
    index: int
    serial: str | None
    model: str
    """``"PA"`` or ``"CR2"`` for a Crazyradio."""
    firmware: str
    """Firmware version as cflib prints it (``99.55``, ``5.4``)."""
    inline: bool = False
    """True when the target travels inside every OUT frame (CR2 inline mode, crtp.md §1.9)."""


@dataclass(frozen=True, slots=True)
class RadioStatistics:
    """Counters of one open dongle (design.md lesson 10)."""

    transactions: int
    acks: int
    no_acks: int
    timeouts: int
    drained_frames: int
    """Stale IN frames thrown away before a transaction (each one a packet swap avoided)."""
    control_transfers: int


class RadioLink(Protocol):
    """One open dongle as the scheduler sees it; one caller at a time (design.md lesson 8).

    Every method may raise ``RadioUnplugged`` (the dongle is gone: the scheduler ends) or
    another ``RadioError`` (this transaction failed: the scheduler counts it for the vehicle).
    """

    @property
    def info(self) -> RadioInfo:
        """Which dongle this is."""
        ...

    async def send(self, target: RadioTarget, payload: bytes) -> Ack:
        """Drain stale replies if needed, aim at ``target``, send ``payload``, return the ack."""
        ...

    async def send_no_ack(self, target: RadioTarget, payload: bytes, *, repeat: int = 1) -> None:
        """Send ``payload`` ``repeat`` times without waiting for acks (broadcasts)."""
        ...

    async def drain(self) -> int:
        """Throw away whatever waits in the dongle's IN endpoint; returns the frames dropped."""
        ...

    async def scan(
        self, first: int, last: int, datarates: Sequence[DataRate], address: int
    ) -> list[tuple[int, DataRate]]:
        """Probe channels ``first..last`` at each rate on ``address``; the pairs that ack."""
        ...

    def statistics(self) -> RadioStatistics:
        """Counters so far (never blocks)."""
        ...

    async def aclose(self) -> None:
        """Release the dongle; safe after an unplug."""
        ...


class RadioOpener(Protocol):
    """A backend's ``open_*`` function: ``async with opener(config, ...) as radio``."""

    def __call__(
        self,
        config: RadioConfig,
        *,
        backend: object | None = None,
        executor: RadioExecutor | None = None,
    ) -> AbstractAsyncContextManager[RadioLink]:
        """Open the dongle ``config`` names."""
        ...


def _load(reference: str) -> RadioOpener:
    module_name, _, attribute = reference.partition(":")
    return cast("RadioOpener", getattr(importlib.import_module(module_name), attribute))


def radio_backend(kind: str) -> RadioOpener:
    """The opener registered for a radio ``kind`` (built in, or from the entry-point group).

    Raises:
        ConfigError: when no backend of that kind is known.
    """
    if kind in RADIO_BACKENDS:
        return _load(RADIO_BACKENDS[kind])
    for entry in entry_points(group=ENTRY_POINT_GROUP):
        if entry.name == kind:
            return cast("RadioOpener", entry.load())
    known = ", ".join(sorted(RADIO_BACKENDS))
    raise ConfigError(f"radio kind {kind!r} is not known (built in: {known})")


def open_radio(
    config: RadioConfig,
    *,
    backend: object | None = None,
    executor: RadioExecutor | None = None,
) -> AbstractAsyncContextManager[RadioLink]:
    """``async with open_radio(config) as radio``: open the dongle a ``RadioConfig`` names.

    Args:
        config: the radio entry (its ``kind`` picks the backend).
        backend: handed to the backend; for a Crazyradio, a pyusb backend object such as the
            simulator's ``SimUsbBackend`` (None = libusb).
        executor: None = one single-worker thread per dongle (real runs); an
            ``InlineExecutor`` = blocking calls inline on the loop thread, for lockstep runs on
            the virtual-time loop (``swarmctl.radio.executors``).

    Raises:
        ConfigError: for an unknown kind.
        RadioError: from the backend when the dongle cannot be opened.
    """
    return radio_backend(config.kind)(config, backend=backend, executor=executor)
