"""Find the Crazyflies that answer: cflib's software scan over every channel and data rate.

For each address and data rate, every channel is probed with the 1-byte ``FF`` ping at ARC 1
and the channels that ack are kept (crtp.md §1.6; the dongle's own firmware scan is avoided, as
cflib does, because of crazyradio-firmware ticket #9, and because a PA at 2 Mbps probes only
every second channel). A Crazyradio 2.0 has no 250 kbps and no channel above 100
(crtp.md §1.9), so those are skipped on it. The scan is an async iterator of progress and hit
events, so a progress bar and a table can follow it; several dongles scan side by side.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.model import DEFAULT_ADDRESS, DataRate, RadioUri
from swarmctl.protocol.crazyradio import CR2_MAX_CHANNEL, MAX_CHANNEL

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Sequence

    from swarmctl.radio.base import RadioLink

__all__ = ["ALL_DATARATES", "ScanHit", "ScanProgress", "scan_channels", "scan_plan"]

ALL_DATARATES = (DataRate.RATE_250K, DataRate.RATE_1M, DataRate.RATE_2M)
#: Channels probed between two progress events.
_CHUNK = 21


@dataclass(frozen=True, slots=True)
class ScanHit:
    """A vehicle that acked: where, and the URI to reach it."""

    dongle: int
    channel: int
    datarate: DataRate
    address: int

    @property
    def uri(self) -> RadioUri:
        """``radio://<dongle>/<channel>/<rate>/<address>``."""
        return RadioUri(self.dongle, self.channel, self.datarate, self.address)


@dataclass(frozen=True, slots=True)
class ScanProgress:
    """Probes done so far on one dongle, out of its total."""

    dongle: int
    done: int
    total: int


def scan_plan(
    model: str, datarates: Sequence[DataRate] = ALL_DATARATES
) -> tuple[int, tuple[DataRate, ...]]:
    """The highest channel and the data rates worth probing on a dongle model (PA or CR2)."""
    if model == "CR2":
        return CR2_MAX_CHANNEL, tuple(r for r in datarates if r is not DataRate.RATE_250K)
    return MAX_CHANNEL, tuple(datarates)


async def scan_channels(
    radio: RadioLink,
    addresses: Sequence[int] = (DEFAULT_ADDRESS,),
    datarates: Sequence[DataRate] = ALL_DATARATES,
) -> AsyncIterator[ScanProgress | ScanHit]:
    """Probe every channel at every rate for every address; yield progress and hits.

    Raises:
        RadioUnplugged, RadioError: from the dongle.
    """
    top, rates = scan_plan(radio.info.model, datarates)
    index = radio.info.index
    total = len(addresses) * len(rates) * (top + 1)
    done = 0
    yield ScanProgress(index, done, total)
    for address in addresses:
        for rate in rates:
            for first in range(0, top + 1, _CHUNK):
                last = min(top, first + _CHUNK - 1)
                for channel, found_rate in await radio.scan(first, last, (rate,), address):
                    yield ScanHit(index, channel, found_rate, address)
                done += last - first + 1
                yield ScanProgress(index, done, total)
