"""Paging the vehicle table: pure arithmetic over row counts, the selection always on screen."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from swarmctl.ui.app import KEY_BINDINGS
from swarmctl.ui.pager import PAGE_KEYS, Page, page_holding, page_rows, turn_page


def test_a_swarm_that_fits_is_one_page_in_order() -> None:
    page = page_rows(total=4, room=10, page=0, selected=2)
    assert page == Page(number=0, count=1, rows=(0, 1, 2, 3), pinned=None)
    assert not page.paged


def test_49_vehicles_in_ten_rows_without_a_selection() -> None:
    pages = [page_rows(49, 10, n) for n in range(5)]
    assert [p.rows[0] for p in pages] == [0, 10, 20, 30, 40]
    assert pages[-1].rows == tuple(range(40, 49))
    assert all(p.count == 5 and p.pinned is None for p in pages)


def test_the_selection_is_pinned_above_the_pages_that_do_not_hold_it() -> None:
    # A selection keeps one row free on every page: 9 vehicles a page in a 10-row room.
    own = page_rows(49, 10, 0, selected=1)
    assert own.rows == tuple(range(9))
    assert own.pinned is None
    other = page_rows(49, 10, 3, selected=1)
    assert other.rows == tuple(range(27, 36))
    assert other.pinned == 1
    assert other.lines == 10


def test_pages_are_clamped_not_wrapped() -> None:
    assert page_rows(49, 10, 99).number == 4
    assert page_rows(49, 10, -3).number == 0
    assert turn_page(4, +1, 49, 10) == 4
    assert turn_page(0, -1, 49, 10) == 0
    assert turn_page(2, +1, 49, 10) == 3
    # The terminal grew: page 7 no longer exists, and going back starts from the last one.
    assert turn_page(7, -1, 49, 25) == 0


def test_page_holding_is_the_page_that_shows_the_vehicle_as_a_row() -> None:
    for index in (0, 8, 9, 30, 48):
        page = page_rows(49, 10, page_holding(index, 49, 10, index), selected=index)
        assert index in page.rows
        assert page.pinned is None


def test_a_room_too_small_still_shows_one_row() -> None:
    page = page_rows(49, 0, 0)
    assert page.rows == (0,)
    assert page.count == 49


@given(
    total=st.integers(1, 120),
    room=st.integers(1, 60),
    page=st.integers(-2, 130),
    selected=st.none() | st.integers(0, 119),
)
def test_every_page_fits_and_keeps_the_selection_on_screen(
    total: int, room: int, page: int, selected: int | None
) -> None:
    if selected is not None:
        selected %= total
    shown = page_rows(total, room, page, selected)
    assert shown.lines <= max(room, 1) or room < 2
    assert shown.rows == tuple(sorted(shown.rows))
    if selected is not None:
        assert selected in shown.rows or shown.pinned == selected
    every = [page_rows(total, room, n, selected).rows for n in range(shown.count)]
    assert [row for rows in every for row in rows] == list(range(total))


def test_page_keys_do_not_clash_with_flight_keys() -> None:
    flight_keys = {key for key, _ in KEY_BINDINGS}
    assert set(PAGE_KEYS).isdisjoint(flight_keys)
    assert PAGE_KEYS == {"[": -1, "]": +1}
