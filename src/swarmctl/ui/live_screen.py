"""The live view fitted to the terminal: today's view while it fits, a paged one when it does not.

Up to nine vehicles on a terminal tall enough, the screen is ``views.swarm_view`` unchanged. A
bigger swarm (or a small terminal) gets the paged view instead: the status line, one line per
dongle and the attention line (``ui.swarm_summary``, the whole swarm at a glance), the page of
the vehicle table that fits (``ui.pager``: only those rows are built), the timing line, the
newest three alerts (one line each), and the key map with the page keys.

``LiveView`` renders it once per new snapshot, size or page into rich's lines of segments,
handed to prompt_toolkit as fragments (``ui.fragments``) or printed as ANSI text, and keeps
what seldom changes rendered (the alerts panel and the key map, until the alerts or the width
change; the key map's height per width). So a frame's work is bounded by the terminal's
height, not by the swarm's size; ``tools/bench/bench_ui.py`` measures it.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from typing import TYPE_CHECKING

from rich.console import Console, Group
from rich.segment import Segment, Segments
from rich.text import Text

from swarmctl.commands import KEY_HELP
from swarmctl.ui.fragments import StyleCache, fragments_of_lines
from swarmctl.ui.pager import Page, page_holding, page_rows, turn_page
from swarmctl.ui.swarm_summary import SwarmLayout, attention_text, dongle_summaries, summary_lines
from swarmctl.ui.views import (
    TABLE_WIDTH,
    ViewThresholds,
    alerts_panel,
    key_footer,
    status_line,
    swarm_view,
    timing_line,
    vehicle_table,
    waiting_view,
)

if TYPE_CHECKING:
    from prompt_toolkit.formatted_text import StyleAndTextTuples
    from rich.console import RenderableType

    from swarmctl.model import SwarmSnapshot
    from swarmctl.ui.views import SnapshotSource

__all__ = ["PAGED_ALERT_LIMIT", "PAGE_HELP", "SUMMARY_FROM", "LiveView", "paged_view", "table_room"]

#: From this many vehicles on (more than the number keys reach), the per-dongle lines are shown
#: even when every row fits.
SUMMARY_FROM = 10
#: Alerts in the paged view, one line each: the vehicle rows are worth more than old alerts.
PAGED_ALERT_LIMIT = 3
#: The page keys as the key map shows them (``ui.pager.PAGE_KEYS``).
PAGE_HELP: tuple[tuple[str, str], ...] = (("[ ]", "page"),)
#: Narrowest width the view is rendered at (the table is cropped to the terminal; panels and
#: the key map would be unreadable below this).
MIN_WIDTH = 40


def _selected_index(snapshot: SwarmSnapshot) -> int | None:
    if snapshot.selected is None:
        return None
    for index, vehicle in enumerate(snapshot.vehicles):
        if vehicle.name == snapshot.selected:
            return index
    return None


def table_room(height: int, dongle_lines: int, alerts: int, footer_lines: int) -> int:
    """Vehicle rows that fit a ``height``-line screen around the paged view's other lines.

    Those are: the status line, the dongle lines, the page/attention line, the table's two
    header lines, the timing line, the alerts panel (``alerts`` lines and its two borders) and
    the key map (``footer_lines``).
    """
    return height - (1 + dongle_lines + 1 + 2 + 1 + max(alerts, 1) + 2 + footer_lines)


def _page_line(snapshot: SwarmSnapshot, page: Page, thresholds: ViewThresholds) -> Text:
    attention = attention_text(snapshot, thresholds)
    if not page.paged:
        return attention
    first, last = page.rows[0] + 1, page.rows[-1] + 1
    text = Text(no_wrap=True, overflow="ellipsis")
    text.append(f"page {page.number + 1}/{page.count}", style="bold reverse")
    text.append(f" rows {first}-{last} of {len(snapshot.vehicles)}  ")
    text.append_text(attention)
    return text


def _frame_parts(
    snapshot: SwarmSnapshot,
    page: Page,
    layout: SwarmLayout,
    thresholds: ViewThresholds,
    *,
    narrow: bool = False,
) -> list[RenderableType]:
    """What changes from one snapshot to the next: status, summaries, rows, timing."""
    # One line each, whatever the width: the page's row count depends on it.
    status, timing = status_line(snapshot), timing_line(snapshot.timing)
    for line in (status, timing):
        line.no_wrap, line.overflow = True, "ellipsis"
    summaries = dongle_summaries(snapshot, layout, thresholds)
    return [
        status,
        summary_lines(summaries, thresholds),
        _page_line(snapshot, page, thresholds),
        vehicle_table(snapshot, thresholds, rows=page.rows, pinned=page.pinned, narrow=narrow),
        timing,
    ]


def _steady_parts(snapshot: SwarmSnapshot, footer: Text) -> list[RenderableType]:
    """What seldom changes: the newest alerts (one line each) and the key map."""
    return [alerts_panel(snapshot.alerts, limit=PAGED_ALERT_LIMIT, wrap=False), footer]


def paged_view(
    snapshot: SwarmSnapshot,
    page: Page,
    *,
    layout: SwarmLayout | None = None,
    thresholds: ViewThresholds | None = None,
    narrow: bool = False,
) -> Group:
    """The screen for a swarm that does not fit: summaries, one page of rows, three alerts.

    ``narrow``: the table without setpoint and thrust (``views.NARROW_LEAVES_OUT``), for a
    terminal narrower than the whole table.
    """
    thresholds = thresholds or ViewThresholds()
    footer = key_footer((*KEY_HELP, *PAGE_HELP))
    frame = _frame_parts(snapshot, page, layout or SwarmLayout(), thresholds, narrow=narrow)
    return Group(*frame, *_steady_parts(snapshot, footer))


@dataclass(slots=True)
class _Fit:
    """What the last paged frame was laid out for: the page keys turn pages of this size."""

    total: int = 0
    room: int = 1
    selected: int | None = None


class LiveView:
    """Renders the newest snapshot to ANSI text, again only when it, the size or the page changed.

    ``text(width, height)`` fits the screen to ``height`` lines; without a height (the last view
    printed to the terminal on exit) every row is shown. ``turn(step)`` is what ``[`` / ``]``
    do; a new selection turns to its vehicle's page by itself.
    """

    def __init__(
        self,
        snapshots: SnapshotSource,
        thresholds: ViewThresholds | None = None,
        layout: SwarmLayout | None = None,
    ) -> None:
        self._snapshots = snapshots
        self._thresholds = thresholds or ViewThresholds()
        self._layout = layout or SwarmLayout()
        self._rendered_for: tuple[object, ...] | None = None
        self._frame: list[list[Segment]] = []
        self._text: str | None = None
        self._fragments: StyleAndTextTuples | None = None
        self._styles = StyleCache()
        self._page = 0
        self._followed: str | None = None
        self._fit = _Fit()
        self._footer = key_footer((*KEY_HELP, *PAGE_HELP))
        self._footer_lines: dict[int, int] = {}
        self._steady: tuple[tuple[object, ...], list[list[Segment]]] | None = None
        self._console = Console(
            file=io.StringIO(),
            width=100,
            color_system="standard",
            force_terminal=True,
            legacy_windows=False,
            highlight=False,
        )
        self.renders = 0
        """How many times the view was rendered (a redraw with nothing new costs nothing)."""
        self.page: Page | None = None
        """The page of the last paged frame (None while today's view fits)."""

    def text(self, width: int, height: int | None = None) -> str:
        """The view of the newest snapshot as ANSI text, ``width`` columns wide."""
        lines = self._lines(width, height)
        if self._text is None:
            flat = [segment for line in lines for segment in (*line, Segment.line())]
            self._console.width = max(width, MIN_WIDTH)
            with self._console.capture() as capture:
                self._console.print(Segments(flat), end="")
            self._text = capture.get().rstrip("\n")
        return self._text

    def fragments(self, width: int, height: int | None = None) -> StyleAndTextTuples:
        """The same view as prompt_toolkit fragments, one per run of a style (``ui.fragments``)."""
        lines = self._lines(width, height)
        if self._fragments is None:
            self._fragments = fragments_of_lines(lines, self._styles)
        return self._fragments

    def turn(self, step: int) -> None:
        """Turn ``step`` pages (negative: back) in the layout of the last frame."""
        fit = self._fit
        self._page = turn_page(self._page, step, fit.total, fit.room, fit.selected)

    def _lines(self, width: int, height: int | None) -> list[list[Segment]]:
        """The newest frame's lines, rendered again only for a new snapshot, size or page."""
        snapshot = self._snapshots()
        width = max(width, MIN_WIDTH)
        cached = self._rendered_for
        if cached is None or cached[0] is not snapshot or cached[1:] != (width, height, self._page):
            self._frame = self._render(snapshot, width, height)
            self._text = self._fragments = None
            # After the render: following a new selection may have turned the page.
            self._rendered_for = (snapshot, width, height, self._page)
            self.renders += 1
        return self._frame

    def _render_lines(self, view: RenderableType, width: int) -> list[list[Segment]]:
        # One console for all renders: building a Console costs about a third of a render.
        self._console.width = width
        return self._console.render_lines(view, self._console.options, pad=False)

    def _render(
        self, snapshot: SwarmSnapshot | None, width: int, height: int | None
    ) -> list[list[Segment]]:
        if snapshot is None:
            return self._render_lines(waiting_view(), width)
        if len(snapshot.vehicles) < SUMMARY_FROM:
            lines = self._render_lines(swarm_view(snapshot, self._thresholds), width)
            if height is None or len(lines) <= height:
                self.page = None
                return lines
        page = self._page_for(snapshot, width, height)
        narrow = width < TABLE_WIDTH
        parts = _frame_parts(snapshot, page, self._layout, self._thresholds, narrow=narrow)
        frame = self._render_lines(Group(*parts), width)
        return frame + self._steady_lines(snapshot, width)

    def _steady_lines(self, snapshot: SwarmSnapshot, width: int) -> list[list[Segment]]:
        """The alerts panel and the key map, rendered again only when the alerts change."""
        key = (snapshot.alerts, width)
        if self._steady is None or self._steady[0] != key:
            steady = self._render_lines(Group(*_steady_parts(snapshot, self._footer)), width)
            self._steady = (key, steady)
        return self._steady[1]

    def _page_for(self, snapshot: SwarmSnapshot, width: int, height: int | None) -> Page:
        total = len(snapshot.vehicles)
        dongles = len(dongle_summaries(snapshot, self._layout, self._thresholds))
        if height is None:
            room = total
        else:
            alerts = min(len(snapshot.alerts), PAGED_ALERT_LIMIT)
            room = table_room(height, dongles, alerts, self._footer_height(width))
        selected = _selected_index(snapshot)
        self._fit = _Fit(total, room, selected)
        if snapshot.selected != self._followed:
            self._followed = snapshot.selected
            if selected is not None:
                self._page = page_holding(selected, total, room, selected)
        page = page_rows(total, room, self._page, selected)
        self._page = page.number
        self.page = page
        return page

    def _footer_height(self, width: int) -> int:
        lines = self._footer_lines.get(width)
        if lines is None:
            options = self._console.options.update_width(width)
            lines = len(self._console.render_lines(self._footer, options, pad=False))
            self._footer_lines[width] = lines
        return lines
