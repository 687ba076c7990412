"""The ``swarmctl mocap`` table: per-body mocap statistics in, a rich ``Table`` out, no IO.

A pure view (design.md lesson 13). The rows come from ``swarmctl.mocap.bodies``, but ``ui``
never imports ``mocap``: anything with the attributes of :class:`BodyRow` will do. Stale
bodies are red *and* say ``STALE``, because colour is lost in logs and pipes.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Protocol

from rich import box
from rich.console import Console
from rich.live import Live
from rich.table import Table
from rich.text import Text

if TYPE_CHECKING:
    from collections.abc import Sequence
    from types import TracebackType
    from typing import TextIO

    from swarmctl.model import Vec3

__all__ = ["BodyRow", "MocapLive", "PoseRow", "mocap_table", "print_mocap_table"]


class PoseRow(Protocol):
    """What the view needs from a pose (``mocap.bodies.BodyPose``)."""

    @property
    def position(self) -> Vec3: ...
    @property
    def yaw_rad(self) -> float: ...


class BodyRow(Protocol):
    """What the view needs from one body's statistics (``mocap.bodies.BodyStatistics``)."""

    @property
    def name(self) -> str: ...
    @property
    def frames(self) -> int: ...
    @property
    def rate_hz(self) -> float: ...
    @property
    def age_ms(self) -> float | None: ...
    @property
    def skipped(self) -> int: ...
    @property
    def stale(self) -> bool: ...
    @property
    def pose(self) -> PoseRow | None: ...


def _age(row: BodyRow) -> str:
    if row.age_ms is None:
        return "never"
    if row.age_ms >= 10_000:
        return f"{row.age_ms / 1000:.0f} s"
    return f"{row.age_ms:.0f}"


def mocap_table(rows: Sequence[BodyRow], *, title: str = "Mocap", caption: str = "") -> Table:
    """One row per body: name, position (m), yaw (deg), rate (Hz), age (ms), skipped, frames.

    Fits 80 columns for bodies named up to about 12 characters.

    Args:
        rows: the bodies, in display order.
        title: shown above the table (e.g. the server address).
        caption: shown below it (e.g. connection state and round-trip time).
    """
    table = Table(
        title=title,
        title_justify="left",
        title_style="bold",
        caption=caption or None,
        caption_justify="left",
        box=box.SIMPLE_HEAD,
        padding=(0, 1),
        pad_edge=False,
        show_edge=False,
    )
    table.add_column("body")
    for header in ("x m", "y m", "z m", "yaw°", "Hz", "age ms", "skip", "frames"):
        table.add_column(header, justify="right")
    table.add_column("state")
    for row in rows:
        pose = row.pose
        if pose is None:
            position = ["-", "-", "-"]
            yaw = "-"
        else:
            position = [f"{value:+.3f}" for value in pose.position]
            yaw = f"{math.degrees(pose.yaw_rad):+.1f}"
        style = "red" if row.stale else ""
        table.add_row(
            Text(row.name, style="bold red" if row.stale else "bold"),
            *position,
            yaw,
            f"{row.rate_hz:.1f}",
            _age(row),
            str(row.skipped),
            str(row.frames),
            Text("STALE" if row.stale else "ok", style="bold red" if row.stale else "green"),
            style=style,
        )
    if not rows:
        table.add_row("(no bodies yet)", *[""] * 9)
    return table


def print_mocap_table(table: Table, file: TextIO) -> None:
    """Print a table once (the final table of a run whose output is not a terminal)."""
    Console(file=file).print(table)


class MocapLive:
    """Owns the terminal while ``swarmctl mocap`` redraws its table (about 10 times a second).

    Redraws happen only when :meth:`show` is called (``auto_refresh=False``), so the caller's
    asyncio loop sets the pace and no refresh thread is started.
    """

    def __init__(self, file: TextIO | None = None) -> None:
        self._live = Live(console=Console(file=file), auto_refresh=False)

    def __enter__(self) -> MocapLive:
        self._live.start()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self._live.stop()

    def show(self, table: Table) -> None:
        """Replace what is on screen with ``table``."""
        self._live.update(table, refresh=True)
