"""The live view fitted to the terminal: as before for a small swarm, paged for 49 vehicles."""

from __future__ import annotations

import re
from dataclasses import replace

import pytest

from swarmctl.model import SwarmSnapshot, VehicleSnapshot
from swarmctl.ui.live_screen import LiveView, paged_view, table_room
from swarmctl.ui.pager import page_rows
from swarmctl.ui.swarm_summary import DongleGroup, SwarmLayout
from swarmctl.ui.views import swarm_view
from tests.ui.snapshots import BUSY, HOVERING, LOST, QUITTING, WEAK
from tests.ui.test_views import render

_ESCAPE = re.compile(r"\x1b\[[0-9;]*m")


def plain(text: str) -> list[str]:
    """The lines of an ANSI frame as the terminal shows them."""
    return _ESCAPE.sub("", text).split("\n")


def swarm(n: int, *, selected: str | None = None) -> SwarmSnapshot:
    """``n`` vehicles: most hovering, every 11th stale (cf1, cf12 …), cf31 with a lost link."""
    vehicles = []
    for i in range(n):
        base = LOST if i == 30 else (WEAK if i % 11 == 0 else HOVERING)
        vehicles.append(replace(base, name=f"cf{i + 1}"))
    return replace(BUSY, vehicles=tuple(vehicles), selected=selected)


def layout(n: int, dongles: int = 3) -> SwarmLayout:
    per = -(-n // dongles)
    names = [f"cf{i + 1}" for i in range(n)]
    return SwarmLayout(
        tuple(
            DongleGroup(f"radio {d}", tuple(names[d * per : (d + 1) * per]), 0.5)
            for d in range(dongles)
        )
    )


def names_on(lines: list[str]) -> set[str]:
    return {line.split()[1] for line in lines if re.match(r"^[ >][0-9 ] cf\d+ ", line)}


def test_four_vehicles_look_as_before() -> None:
    for snapshot in (BUSY, QUITTING):
        view = LiveView(lambda snapshot=snapshot: snapshot)
        frame = "\n".join(line.rstrip() for line in plain(view.text(100, 40)))
        assert frame + "\n" == render(swarm_view(snapshot))
        assert view.page is None


@pytest.mark.parametrize(("width", "height"), [(80, 24), (120, 40)])
@pytest.mark.parametrize("selected", [None, "cf2"])
def test_49_vehicles_fit_the_terminal(width: int, height: int, selected: str | None) -> None:
    snapshot = swarm(49, selected=selected)
    view = LiveView(lambda: snapshot, layout=layout(49))
    lines = plain(view.text(width, height))
    assert len(lines) <= height
    assert max(len(line) for line in lines) <= width
    assert view.page is not None
    assert view.page.paged
    assert sum(line.startswith("radio ") for line in lines) == 3
    assert any("attention 6:" in line for line in lines)
    assert any(line.startswith(f"page 1/{view.page.count} rows 1-") for line in lines)
    assert "[ ] page" in " ".join(lines)


def test_only_the_page_is_rendered_and_every_vehicle_is_on_some_page() -> None:
    snapshot = swarm(49)
    view = LiveView(lambda: snapshot, layout=layout(49))
    seen: list[str] = []
    view.text(120, 40)
    assert view.page is not None
    for _ in range(view.page.count):
        shown = names_on(plain(view.text(120, 40)))
        assert len(shown) == len(view.page.rows) < 49
        seen.extend(sorted(shown))
        view.turn(+1)
    assert sorted(seen) == sorted(v.name for v in snapshot.vehicles)


def test_the_selected_vehicle_stays_on_screen_on_every_page() -> None:
    snapshot = swarm(49, selected="cf2")
    view = LiveView(lambda: snapshot, layout=layout(49))
    view.text(80, 24)
    assert view.page is not None
    for _ in range(view.page.count + 1):  # one more than there are: the last page stays
        lines = plain(view.text(80, 24))
        marked = [line for line in lines if line.startswith(">2 cf2 ")]
        assert len(marked) == 1
        view.turn(+1)
    assert view.page.number == view.page.count - 1


def test_a_new_selection_turns_to_its_page() -> None:
    current = [swarm(49)]
    view = LiveView(lambda: current[0], layout=layout(49))
    view.text(120, 40)
    view.turn(+1)
    view.text(120, 40)
    assert view.page is not None
    assert view.page.number == 1
    current[0] = swarm(49, selected="cf3")
    view.text(120, 40)
    assert view.page.number == 0
    assert view.page.pinned is None
    view.turn(+1)  # the operator may still look at the other pages; cf3 stays pinned
    lines = plain(view.text(120, 40))
    assert view.page.pinned == 2
    assert any(line.startswith(">3 cf3 ") for line in lines)


def test_a_frame_is_rendered_once_per_snapshot_size_and_page() -> None:
    snapshot = swarm(49)
    view = LiveView(lambda: snapshot, layout=layout(49))
    first = view.text(120, 40)
    assert view.text(120, 40) is first
    assert view.renders == 1
    view.turn(+1)
    view.text(120, 40)
    view.text(80, 24)
    assert view.renders == 3


def test_without_a_height_every_row_is_shown() -> None:
    """The last frame, printed to the terminal after the UI closed."""
    snapshot = swarm(49)
    lines = plain(LiveView(lambda: snapshot, layout=layout(49)).text(120))
    assert len(names_on(lines)) == 49
    assert not any(line.startswith("page ") for line in lines)


def test_a_small_swarm_on_a_small_terminal_is_paged_too() -> None:
    view = LiveView(lambda: BUSY)
    lines = plain(view.text(80, 16))
    assert len(lines) <= 16
    assert view.page is not None
    assert view.page.paged


def test_sixteen_vehicles_fit_a_tall_terminal_with_their_dongle_lines() -> None:
    snapshot = swarm(16)
    view = LiveView(lambda: snapshot, layout=layout(16, dongles=4))
    lines = plain(view.text(120, 40))
    assert view.page is not None
    assert not view.page.paged
    assert len(names_on(lines)) == 16
    assert sum(line.startswith("radio ") for line in lines) == 4


def test_table_room_counts_every_other_line() -> None:
    snapshot = swarm(49)
    page = page_rows(49, table_room(40, 3, 3, 2), 0)
    lines = render(paged_view(snapshot, page, layout=layout(49)), width=120).splitlines()
    assert len(lines) == 40
    assert len(names_on(lines)) == table_room(40, 3, 3, 2) == 25


def test_connecting_vehicles_count_as_connecting_not_as_a_state() -> None:
    connecting = tuple(
        VehicleSnapshot(f"cf{i + 1}", "GROUNDED", "connecting", progress="TOC 4/152")
        for i in range(12)
    )
    snapshot = SwarmSnapshot(t_s=1.0, vehicles=connecting)
    lines = plain(LiveView(lambda: snapshot, layout=layout(12)).text(120, 40))
    assert "4 connecting" in " ".join(lines)
    assert "attention: none" in " ".join(lines)


def test_at_80_columns_the_paged_table_keeps_link_and_mocap_and_drops_setpoint() -> None:
    snapshot = swarm(49)
    lines = plain(LiveView(lambda: snapshot, layout=layout(49)).text(80, 24))
    header = next(line for line in lines if line.startswith("#  vehicle"))
    assert " ".join(header.split()) == "# vehicle state position m err m V ack p95ms mocap"
    row = next(line for line in lines if line.startswith(">1 cf1 "))
    assert row.endswith("72%   3.5 STALE 250ms")
    wide = plain(LiveView(lambda: snapshot, layout=layout(49)).text(120, 40))
    assert any("setpoint m" in line for line in wide)
