"""Small builders shared by the radio tests: a simulated bus with peers on a virtual clock."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import usb.core

from swarmctl.protocol.crazyradio import CRAZYRADIO_PRODUCT_ID, CRAZYRADIO_VENDOR_ID, RadioModel
from swarmctl.radio.crazyradio import Crazyradio
from swarmctl.sim.air import Air
from swarmctl.sim.clock import ManualClock
from swarmctl.sim.usb.backend import SimDongleSpec, SimUsbBackend
from tests.radio.peers import LinkPeer

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.sim.usb.dongle import SimDongle


@dataclass
class SimBus:
    """A simulated USB bus: backend, clock, air and the peers on it."""

    backend: SimUsbBackend
    clock: ManualClock
    air: Air
    peers: list[LinkPeer]

    @property
    def dongle(self) -> SimDongle:
        """The first dongle's firmware."""
        return self.backend.dongles[0]

    def open(self, index: int = 0, **kwargs: int) -> Crazyradio:
        """Open dongle ``index`` with our driver."""
        return Crazyradio.open(index=index, backend=self.backend, **kwargs)

    def raw_device(self, index: int = 0) -> usb.core.Device:
        """The pyusb device, configured, for byte-level tests below the driver."""
        devices = list(
            usb.core.find(
                find_all=True,
                idVendor=CRAZYRADIO_VENDOR_ID,
                idProduct=CRAZYRADIO_PRODUCT_ID,
                backend=self.backend,
            )
        )
        device = devices[index]
        device.set_configuration(1)
        return device


def sim_bus(
    *specs: SimDongleSpec | RadioModel,
    peers: Sequence[LinkPeer] | None = None,
    seed: int = 0,
) -> SimBus:
    """A bus with the given dongles (default one PA) and peers (default one on 80/2M/E7…E7)."""
    air = Air()
    chosen = list(peers) if peers is not None else [LinkPeer()]
    for peer in chosen:
        air.add(peer)
    clock = ManualClock()
    dongles = [s if isinstance(s, SimDongleSpec) else SimDongleSpec(model=s) for s in specs]
    backend = SimUsbBackend(air, clock, dongles or [SimDongleSpec()], seed=seed)
    return SimBus(backend, clock, air, chosen)
