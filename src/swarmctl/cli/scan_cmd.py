"""``swarmctl scan [CONFIG] [--sim]``: list the Crazyradios and the Crazyflies that answer.

Every dongle is listed (index, serial, firmware version, PA or CR2), then scanned on channels
0-125 at 250K, 1M and 2M (CR2: 0-100 at 1M and 2M) for each address — the config's vehicle
addresses, or the factory ``E7E7E7E7E7`` — with a progress bar; the dongles scan side by side.
``--sim`` scans the simulated dongles and vehicles of CONFIG instead of USB (in simulated time:
the scan takes no wall-clock time). No dongle at all is one line on stderr, exit 1; a
permission problem is one line with the udev rule that fixes it.
"""

from __future__ import annotations

import argparse
import asyncio
import sys
from typing import TYPE_CHECKING

from swarmctl.cli import EXIT_OK, add_common_options
from swarmctl.errors import ConfigError, RadioNotFound, RadioPermissionError

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.config.schema import StationConfig
    from swarmctl.radio.crazyradio import CrazyradioInfo
    from swarmctl.radio.scan import ScanHit
    from swarmctl.ui.scan_view import DongleRow, FoundRow, ScanProgressBar

__all__ = ["collect_scan", "register", "run_scan"]

_NO_DONGLE = (
    "no Crazyradio found (USB 1915:7777): plug one in, or scan the simulated hardware with "
    "'swarmctl scan CONFIG --sim'"
)


def _address(text: str) -> int:
    try:
        value = int(text, 16)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a hexadecimal address") from None
    if not 0 <= value < 1 << 40:
        raise argparse.ArgumentTypeError(f"{text!r} does not fit in 40 bits")
    return value


def _addresses(config: StationConfig | None, given: Sequence[int] | None) -> list[int]:
    from swarmctl.model import DEFAULT_ADDRESS

    if given:
        return list(dict.fromkeys(given))
    if config is not None:
        return list(dict.fromkeys(v.uri.address for v in config.vehicles))
    return [DEFAULT_ADDRESS]


async def _scan_all(
    infos: Sequence[CrazyradioInfo],
    backend: object | None,
    addresses: Sequence[int],
    progress: ScanProgressBar,
) -> list[ScanHit]:
    from swarmctl.config.schema import RadioConfig
    from swarmctl.radio.base import open_radio
    from swarmctl.radio.scan import ScanHit, ScanProgress, scan_channels

    hits: list[ScanHit] = []

    async def scan_one(info: CrazyradioInfo) -> None:
        async with open_radio(RadioConfig(info.index), backend=backend) as radio:
            async for event in scan_channels(radio, addresses):
                if isinstance(event, ScanProgress):
                    progress.update(event.dongle, event.done, event.total)
                elif isinstance(event, ScanHit):
                    hits.append(event)

    async with asyncio.TaskGroup() as group:
        for info in infos:
            group.create_task(scan_one(info))
    return hits


def collect_scan(
    backend: object | None,
    config: StationConfig | None,
    addresses: Sequence[int],
    progress: ScanProgressBar,
) -> tuple[list[DongleRow], list[FoundRow]]:
    """Find the dongles behind ``backend`` (None = USB) and scan them all; the table rows.

    Raises:
        RadioNotFound: when there is no dongle.
        RadioPermissionError: when the OS refuses access (the message gives the udev rule).
    """
    from swarmctl.radio.crazyradio import UDEV_RULE, find_crazyradios
    from swarmctl.ui.scan_view import DongleRow, FoundRow

    infos = find_crazyradios(backend)
    if not infos:
        raise RadioNotFound(_NO_DONGLE)
    if any(info.serial is None for info in infos):
        raise RadioPermissionError(
            "cannot read the Crazyradio's descriptors (no permission); add the udev rule "
            f"{UDEV_RULE} to /etc/udev/rules.d/99-crazyradio.rules and replug"
        )
    hits = asyncio.run(_scan_all(infos, backend, addresses, progress))
    vehicles = config.vehicles if config is not None else ()
    names = {(v.uri.channel, v.uri.datarate, v.uri.address): v.name for v in vehicles}
    dongles = [DongleRow(i.index, i.serial, str(i.version), i.model.value) for i in infos]
    found = [
        FoundRow(hit.dongle, hit.channel, hit.datarate.label, hit.address, str(hit.uri),
                 names.get((hit.channel, hit.datarate, hit.address)))
        for hit in hits
    ]  # fmt: skip
    return dongles, found


def run_scan(args: argparse.Namespace) -> int:
    """List dongles, scan them, print the table; return the exit code.

    Raises:
        ConfigError: for an invalid CONFIG, or ``--sim`` without one.
        RadioNotFound: when no dongle is plugged in.
        RadioPermissionError: when the OS refuses access (the message gives the udev rule).
    """
    from swarmctl.config import load
    from swarmctl.ui.scan_view import ScanProgressBar, print_scan

    config = load(args.config) if args.config is not None else None
    backend: object | None = None
    if args.sim:
        if config is None:
            raise ConfigError("scan --sim needs a CONFIG: its sim section builds the hardware")
        from swarmctl.sim.clock import ManualClock
        from swarmctl.sim.radios import simulated_radios

        backend = simulated_radios(config, lockstep=False, clock=ManualClock()).backend
    addresses = _addresses(config, args.address)
    with ScanProgressBar(sys.stderr) as progress:
        dongles, found = collect_scan(backend, config, addresses, progress)
    print_scan(dongles, found, addresses, sys.stdout)
    return EXIT_OK


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``scan`` to the top-level parser."""
    parser = subparsers.add_parser(
        "scan",
        help="list Crazyradios and the Crazyflies that answer on any channel",
        description=(
            "List every Crazyradio (index, serial, firmware, PA/CR2) and scan channels 0-125 at "
            "each data rate for the vehicle addresses of CONFIG (default E7E7E7E7E7)."
        ),
    )
    add_common_options(parser)
    parser.add_argument("config", nargs="?", metavar="CONFIG", help="a station configuration")
    parser.add_argument(
        "--sim", action="store_true", help="scan the simulated dongles and vehicles of CONFIG"
    )
    parser.add_argument(
        "--address",
        action="append",
        type=_address,
        metavar="HEX",
        help="scan this 40-bit address (repeatable; default: the config's, else E7E7E7E7E7)",
    )
    parser.set_defaults(run=run_scan)
