"""The ``swarmctl scan`` output: dongles and the vehicles that answered, and a progress bar.

``scan_view`` is a pure function from rows to rich renderables (design.md lesson 13), so tests
render it into a ``StringIO`` console. The rows are plain records built by the CLI: ``ui``
imports nothing from ``radio``. ``ScanProgressBar`` is the one stateful piece — a transient rich
progress bar that the CLI advances as scan events arrive.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Self

from rich import box
from rich.console import Console, Group
from rich.progress import (
    BarColumn,
    Progress,
    TaskID,
    TaskProgressColumn,
    TextColumn,
    TimeElapsedColumn,
)
from rich.table import Table
from rich.text import Text

if TYPE_CHECKING:
    from collections.abc import Sequence
    from types import TracebackType
    from typing import TextIO

    from rich.console import RenderableType

__all__ = ["DongleRow", "FoundRow", "ScanProgressBar", "print_scan", "scan_view"]


@dataclass(frozen=True, slots=True)
class DongleRow:
    """One Crazyradio as the scan lists it."""

    index: int
    serial: str | None
    firmware: str
    model: str


@dataclass(frozen=True, slots=True)
class FoundRow:
    """One vehicle that acked."""

    dongle: int
    channel: int
    datarate: str
    address: int
    uri: str
    name: str | None = None
    """The configured vehicle with this URI, if any."""


def _table(title: str) -> Table:
    return Table(
        title=title,
        title_justify="left",
        title_style="bold",
        box=box.SIMPLE_HEAD,
        padding=(0, 1),
        pad_edge=False,
        show_edge=False,
    )


def scan_view(
    dongles: Sequence[DongleRow], found: Sequence[FoundRow], addresses: Sequence[int]
) -> RenderableType:
    """The dongles table, then the vehicles table (or a line saying nobody answered)."""
    radios = _table("Crazyradios")
    for column in ("#", "serial", "firmware", "model"):
        radios.add_column(column)
    for dongle in dongles:
        serial = dongle.serial if dongle.serial is not None else "? (no permission)"
        radios.add_row(str(dongle.index), serial, dongle.firmware, dongle.model)
    parts: list[RenderableType] = [radios]
    searched = ", ".join(f"{address:010X}" for address in addresses)
    if not found:
        parts.append(Text(f"No vehicle answered on any channel (addresses {searched})."))
        return Group(*parts)
    vehicles = _table(f"Vehicles (addresses {searched})")
    for column in ("dongle", "channel", "rate", "address", "URI", "config"):
        vehicles.add_column(column)
    for row in sorted(found, key=lambda r: (r.dongle, r.address, r.channel, r.datarate)):
        vehicles.add_row(
            str(row.dongle), str(row.channel), row.datarate, f"{row.address:010X}", row.uri,
            row.name or "",
        )  # fmt: skip
    parts.append(vehicles)
    return Group(*parts)


def print_scan(
    dongles: Sequence[DongleRow],
    found: Sequence[FoundRow],
    addresses: Sequence[int],
    stream: TextIO,
) -> None:
    """Render the scan result to ``stream`` (colour only on a terminal)."""
    Console(file=stream, width=100).print(scan_view(dongles, found, addresses))


class ScanProgressBar:
    """A transient progress bar, one line per dongle; silent when ``stream`` is no terminal."""

    def __init__(self, stream: TextIO) -> None:
        """Draw on ``stream``."""
        console = Console(file=stream)
        self._progress = Progress(
            TextColumn("scanning dongle {task.fields[dongle]}"),
            BarColumn(),
            TaskProgressColumn(),
            TimeElapsedColumn(),
            console=console,
            transient=True,
            disable=not console.is_terminal,
        )
        self._tasks: dict[int, TaskID] = {}

    def update(self, dongle: int, done: int, total: int) -> None:
        """Show ``done`` of ``total`` probes for ``dongle``."""
        task = self._tasks.get(dongle)
        if task is None:
            task = self._tasks[dongle] = self._progress.add_task("", total=total, dongle=dongle)
        self._progress.update(task, completed=done, total=total)

    def __enter__(self) -> Self:
        self._progress.start()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self._progress.stop()
