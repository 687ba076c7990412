"""Test peers for the link-layer tests: a Crazyflie nRF with safelink, and rigs to drive it.

``SafelinkPeer`` answers like a Crazyflie at the link level (crtp.md §2.3-§2.5): the safelink
handshake and counters come from the protocol core's ``VehicleSafelink`` (vehicle role), port 15
channel 0 (echo) is queued back and so arrives in the ack of a *later* packet, and everything the
STM32 would receive is recorded with its arrival time. Tests that need TOCs, params and log
blocks use the simulated firmware (``swarmctl.sim``) instead.
"""

from __future__ import annotations

import asyncio
from contextlib import AsyncExitStack, asynccontextmanager
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from swarmctl.config.schema import RadioConfig
from swarmctl.model import DataRate
from swarmctl.protocol import CrtpPacket, VehicleSafelink
from swarmctl.protocol.packet import HEADER_MASK, NULL_HEADER
from swarmctl.radio.base import RadioTarget, open_radio
from swarmctl.radio.executors import InlineExecutor, LoopClock
from swarmctl.radio.scheduler import RadioScheduler, open_scheduler
from swarmctl.sim.air import Air, AirPeer, RadioPipe
from swarmctl.sim.usb.backend import SimDongleSpec, SimUsbBackend

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Mapping, Sequence

    from swarmctl.radio.link.config import LinkConfig

ECHO = 0xF0  # port 15, channel 0 (link bits masked)


@dataclass
class SafelinkPeer:
    """A fake Crazyflie radio on one pipe (see the module docstring)."""

    channel: int = 80
    datarate: DataRate = DataRate.RATE_2M
    address: int = 0xE7E7E7E7E7
    silent: bool = False
    ignore_echoes: int = 0
    """Leave this many echo requests unanswered (a firmware that dropped the reply)."""
    nrf: VehicleSafelink = field(default_factory=VehicleSafelink)
    delivered: list[tuple[float, bytes]] = field(default_factory=list)
    broadcasts: list[tuple[float, bytes]] = field(default_factory=list)
    arrivals: list[float] = field(default_factory=list)
    """Arrival time of every unicast packet heard, polls included."""

    @property
    def pipe(self) -> RadioPipe:
        """Where the peer listens."""
        return RadioPipe(self.channel, self.datarate, self.address)

    @property
    def target(self) -> RadioTarget:
        """The same pipe, as the host names it."""
        return RadioTarget(self.channel, self.datarate, self.address)

    def on_unicast(self, packet: bytes, now: float) -> bytes | None:
        """Safelink first; a delivered echo is queued for a later ack."""
        if self.silent:
            return None
        self.arrivals.append(now)
        reception = self.nrf.on_unicast(packet)
        data = reception.delivered
        if data is not None and data[0] & HEADER_MASK != NULL_HEADER:
            self.delivered.append((now, data))
            if data[0] & HEADER_MASK == ECHO:
                if self.ignore_echoes > 0:
                    self.ignore_echoes -= 1
                else:
                    self.nrf.queue_downlink(bytes((ECHO,)) + data[1:])
        return reception.ack

    def on_broadcast(self, packet: bytes, now: float) -> None:
        """Record a broadcast."""
        self.broadcasts.append((now, bytes(packet)))

    def packets(self, port: int | None = None) -> list[CrtpPacket]:
        """What reached the STM32, decoded (optionally only one port)."""
        decoded = [CrtpPacket.decode(raw) for _, raw in self.delivered]
        return [p for p in decoded if port is None or p.port == port]


def echo(tag: bytes) -> CrtpPacket:
    """A link echo request (port 15 channel 0) carrying ``tag``."""
    return CrtpPacket.decode(bytes((ECHO,)) + tag)


@dataclass
class Rig:
    """Simulated dongles with peers, on the virtual-time loop (``LoopClock``)."""

    backend: SimUsbBackend
    clock: LoopClock
    peers: dict[str, SafelinkPeer]

    def targets(self, names: Sequence[str]) -> dict[str, RadioTarget]:
        """name → target for these peers."""
        return {name: self.peers[name].target for name in names}


def make_rig(
    peers: Mapping[str, SafelinkPeer],
    dongles: Sequence[SimDongleSpec] = (SimDongleSpec(),),
    *,
    seed: int = 0,
) -> Rig:
    """A backend with ``dongles`` and ``peers`` on the air; must run inside the loop."""
    air = Air()
    for peer in peers.values():
        air.add(peer)
    clock = LoopClock(asyncio.get_running_loop().time)
    backend = SimUsbBackend(air, clock, list(dongles), seed=seed)
    return Rig(backend, clock, dict(peers))


@asynccontextmanager
async def schedulers(
    rig: Rig,
    layout: Sequence[Sequence[str]],
    *,
    config: LinkConfig | None = None,
    radio_config: RadioConfig | None = None,
) -> AsyncIterator[list[RadioScheduler]]:
    """One running scheduler per dongle, dongle ``i`` serving the peers named in ``layout[i]``."""
    async with AsyncExitStack() as stack:
        result = []
        for index, names in enumerate(layout):
            base = radio_config or RadioConfig(index=0)
            radio_cfg = RadioConfig(index, None, base.kind, base.power, base.arc, base.ard_us)
            radio = await stack.enter_async_context(
                open_radio(radio_cfg, backend=rig.backend, executor=InlineExecutor(rig.clock.now))
            )
            sched = await stack.enter_async_context(
                open_scheduler(radio, rig.targets(names), config=config)
            )
            result.append(sched)
        yield result


@dataclass
class Tap:
    """An ``AirPeer`` in front of another that records every unicast packet it hears."""

    peer: AirPeer
    heard: list[bytes] = field(default_factory=list)

    @property
    def pipe(self) -> RadioPipe:
        """The wrapped peer's pipe."""
        return self.peer.pipe

    def on_unicast(self, packet: bytes, now: float) -> bytes | None:
        """Record, then pass on."""
        self.heard.append(bytes(packet))
        return self.peer.on_unicast(packet, now)

    def on_broadcast(self, packet: bytes, now: float) -> None:
        """Pass on."""
        self.peer.on_broadcast(packet, now)

    def count(self, port: int, channel: int) -> int:
        """Packets heard on ``port``/``channel`` (null and side-channel packets excluded)."""
        return sum(
            1
            for raw in self.heard
            if raw[0] & HEADER_MASK != NULL_HEADER
            and raw[0] >> 4 == port
            and raw[0] & 0x03 == channel
        )


def station_yaml(
    vehicles: int = 2, *, model: str = "PA", channel: int = 80, extra: str = ""
) -> str:
    """A configuration with one dongle and ``vehicles`` Crazyflies on one channel."""
    lines = [
        "radios:",
        "  - index: 0",
        "mocap:",
        "  server: tcp://127.0.0.1:3883",
        "vehicles:",
    ]
    for i in range(vehicles):
        lines += [
            f"  - name: cf{i + 1}",
            f"    uri: radio://0/{channel}/2M/E7E7E7E7{i + 1:02X}",
            f"    start: [{i * 0.5}, 0.0, 0.0]",
        ]
    lines += ["sim:", "  seed: 4", f"  dongle_model: {model}"]
    return "\n".join(lines) + "\n" + extra
