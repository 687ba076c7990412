"""Which vehicle rows the live view shows when the whole swarm does not fit the terminal.

Pure arithmetic over row counts and indices, no rich: the live view (``ui.live_screen``) asks
for a ``Page`` and renders only its rows, so a frame costs the same at 49 vehicles as at 9.

The rules the operator relies on:

- pages cut the vehicle list in configuration order, so a vehicle stays where it was (and
  ``1``-``9`` keep meaning the first nine rows);
- ``[`` / ``]`` turn the page, clamped at the first and last page (no wrap-around: pressing
  ``]`` on the last page leaves it there, it never jumps back to the first);
- the selected vehicle is always on screen: when it is not on the page shown, its row is
  pinned above the page, and a new selection turns to the page that holds it.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

__all__ = ["PAGE_KEYS", "Page", "page_holding", "page_rows", "turn_page"]

#: View keys that turn the page (prompt_toolkit key name → pages to move). They are not flight
#: keys: they never reach the station's command queue, and no flight key uses them
#: (``KEY_BINDINGS`` in ``ui.app``).
PAGE_KEYS = MappingProxyType({"[": -1, "]": +1})


@dataclass(frozen=True, slots=True)
class Page:
    """The rows one frame shows: ``rows`` (indices into the snapshot's vehicles), in order."""

    number: int
    """0-based page shown."""
    count: int
    """Pages in all (1 when every vehicle fits)."""
    rows: tuple[int, ...]
    pinned: int | None = None
    """The selected vehicle's index, shown above ``rows`` because it is not among them."""

    @property
    def paged(self) -> bool:
        """More than one page: the view says which one, and the page keys do something."""
        return self.count > 1

    @property
    def lines(self) -> int:
        """Table rows this page takes on screen (the pinned row included)."""
        return len(self.rows) + (self.pinned is not None)


def _per_page(total: int, room: int, selected: int | None) -> int:
    """Vehicles per page: all of them if they fit, else ``room`` less one for a pinned row."""
    room = max(room, 1)
    if total <= room:
        return max(total, 1)
    # A selection may be pinned above any page but its own: keep its line free on every page.
    return max(room - (selected is not None), 1)


def page_rows(total: int, room: int, page: int, selected: int | None = None) -> Page:
    """Page ``page`` (clamped) of ``total`` vehicles when ``room`` table rows fit on screen.

    ``selected`` is the index of the selected vehicle (None: all are selected, nothing to
    pin). The page never takes more than ``room`` rows, pinned row included (at least one row
    is always shown, even when ``room`` is smaller).
    """
    per_page = _per_page(total, room, selected)
    count = max(1, -(-total // per_page))
    number = min(max(page, 0), count - 1)
    start = number * per_page
    rows = tuple(range(start, min(total, start + per_page)))
    pinned = selected if selected is not None and selected not in rows else None
    return Page(number=number, count=count, rows=rows, pinned=pinned)


def page_holding(index: int, total: int, room: int, selected: int | None = None) -> int:
    """The page number on which vehicle ``index`` is a row (not pinned)."""
    return index // _per_page(total, room, selected)


def turn_page(page: int, step: int, total: int, room: int, selected: int | None = None) -> int:
    """The page after pressing a page key ``step`` times forward (negative: back), clamped."""
    last = page_rows(total, room, 0, selected).count - 1
    return min(max(min(page, last) + step, 0), last)
