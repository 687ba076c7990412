"""Pure views: golden renders at width 100, plus the colours that carry warnings.

Golden files live in tests/ui/golden/*.txt. After an intended change of the view, regenerate
them with

    SWARMCTL_REGEN_GOLDEN=1 .venv/bin/python -m pytest tests/ui/test_views.py

and review the diff (``git diff tests/ui/golden``) before committing. Lines are compared without
trailing spaces, so editors that strip them do not break the tests.
"""

from __future__ import annotations

import io
import os
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

import pytest
from rich.console import Console, Group, RenderableType

from swarmctl.commands import KEY_HELP
from swarmctl.config.schema import FlightConfig, MocapConfig, StationConfig
from swarmctl.model import SwarmSnapshot
from swarmctl.ui.views import (
    ViewThresholds,
    alerts_panel,
    format_vec,
    key_footer,
    swarm_view,
    vehicle_table,
    waiting_view,
)
from tests.ui.snapshots import BUSY, CONNECTING, HOVERING, LOST, QUITTING, STARTING, WEAK

if TYPE_CHECKING:
    from rich.style import Style

GOLDEN = Path(__file__).parent / "golden"
REGENERATE = os.environ.get("SWARMCTL_REGEN_GOLDEN") == "1"


def render(renderable: RenderableType, width: int = 100) -> str:
    console = Console(file=io.StringIO(), width=width, color_system=None, force_terminal=False)
    console.print(renderable)
    text = console.file.getvalue()  # type: ignore[attr-defined]
    return "\n".join(line.rstrip() for line in text.splitlines()) + "\n"


def check_golden(name: str, text: str) -> None:
    path = GOLDEN / f"{name}.txt"
    if REGENERATE:
        path.write_text(text, encoding="utf-8")
        pytest.skip(f"regenerated {path.name}")
    expected = "\n".join(line.rstrip() for line in path.read_text(encoding="utf-8").splitlines())
    assert text == expected + "\n", f"{path.name} differs; see the module docstring to regenerate"


@pytest.mark.parametrize(
    ("name", "snapshot"), [("busy", BUSY), ("starting", STARTING), ("quitting", QUITTING)]
)
def test_golden_swarm_view(name: str, snapshot: SwarmSnapshot) -> None:
    check_golden(name, render(swarm_view(snapshot)))


def test_golden_waiting_view() -> None:
    check_golden("waiting", render(waiting_view()))


def test_busy_view_fits_100_columns_without_cutting_numbers() -> None:
    text = render(swarm_view(BUSY))
    assert max(len(line) for line in text.splitlines()) <= 100
    for cell in ("-0.48 +0.34 +0.75", "38210", "3.05", "72%", "STALE 250ms", "LOST", "100%"):
        assert cell in text


def styles_of(renderable: RenderableType, needle: str) -> list[Style | None]:
    """Styles of the rendered segments whose text contains ``needle`` (None: unstyled)."""
    console = Console(file=io.StringIO(), width=100, color_system="standard")
    lines = console.render_lines(renderable, console.options)
    found = [segment.style for line in lines for segment in line if needle in segment.text]
    assert found, f"{needle!r} is not rendered"
    return found


def colour(renderable: RenderableType, needle: str) -> set[str | None]:
    """Foreground colour names of the segments showing ``needle``."""
    return {s.color.name if s and s.color else None for s in styles_of(renderable, needle)}


def test_stale_mocap_and_lost_links_are_red_low_battery_yellow() -> None:
    table = vehicle_table(BUSY)
    assert colour(table, "STALE 250ms") == {"red"}
    assert colour(table, "LOST") == {"red"}
    assert colour(table, "cf4-lon") == {"red"}
    assert colour(table, "3.05") == {"yellow"}
    assert colour(table, "72%") == {"yellow"}
    assert colour(table, "3.92") == {None}
    assert colour(table, "6ms 100Hz") == {None}


def test_thresholds_come_from_the_configuration() -> None:
    mocap = MocapConfig(server="h", host="h", port=3883, tcp_only=False, stale_after_s=0.3)
    config = StationConfig(
        source="test.yaml",
        radios=(),
        vehicles=(),
        mocap=mocap,
        profiles={},
        flight=FlightConfig(low_battery_v=3.0),
    )
    thresholds = ViewThresholds.from_config(config)
    assert thresholds == ViewThresholds(low_battery_v=3.0, stale_mocap_ms=300.0)
    table = vehicle_table(BUSY, thresholds)
    assert colour(table, "250ms") == {None}
    assert colour(table, "3.05") == {None}


def test_selected_vehicle_is_marked_and_all_when_none_selected() -> None:
    marked = [line for line in render(vehicle_table(BUSY)).splitlines() if line.startswith(">")]
    assert len(marked) == 1
    assert "cf2" in marked[0]
    everyone = render(vehicle_table(replace(BUSY, selected=None))).splitlines()
    assert sum(line.startswith(">") for line in everyone) == 4


def test_connecting_vehicle_shows_progress_instead_of_numbers() -> None:
    snapshot = SwarmSnapshot(t_s=0.0, vehicles=(CONNECTING,))
    (row,) = [line for line in render(vehicle_table(snapshot)).splitlines() if "cf3" in line]
    assert "connecting" in row
    assert "TOC 40/112" in row
    assert "GROUNDED" not in row
    assert colour(vehicle_table(snapshot), "TOC 40/112") == {"yellow"}


def test_a_grounded_vehicle_that_can_take_off_says_ready_in_green() -> None:
    ready = replace(HOVERING, state="GROUNDED", ready=True, setpoint=None)
    waiting = replace(WEAK, name="cf2", state="GROUNDED", progress="mocap body 'cf2' is stale")
    table = vehicle_table(SwarmSnapshot(t_s=0.0, vehicles=(ready, waiting)))
    rows = {line.split()[1]: line.split() for line in render(table).splitlines()[2:]}
    assert rows["cf1"][2] == "ready"
    assert rows["cf2"][2] == "GROUNDED"
    assert colour(table, "ready") == {"green"}


def test_the_readme_words_match_the_screen() -> None:
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    assert "every row of the live table says `ready`" in " ".join(readme.split())
    ready = replace(HOVERING, state="GROUNDED", ready=True)
    connecting = replace(CONNECTING, progress="TOC 40/152")
    text = render(vehicle_table(SwarmSnapshot(t_s=0.0, vehicles=(ready, connecting))))
    assert " ready " in text
    assert "connecting TOC 40/152" in " ".join(text.split())


def test_unknown_values_render_as_a_dash() -> None:
    bare = replace(HOVERING, position=None, vbat_v=None, ack_rate=None, latency_p95_ms=None)
    text = render(vehicle_table(SwarmSnapshot(t_s=0.0, vehicles=(bare,))))
    (row,) = [line for line in text.splitlines() if "cf1" in line]
    assert row.count(" - ") >= 3
    assert "None" not in text


def test_alerts_newest_first_and_limited() -> None:
    text = render(alerts_panel(QUITTING.alerts, limit=3))
    lines = [line for line in text.splitlines() if "note" in line]
    assert [line.split("note ")[1][0] for line in lines] == ["7", "6", "5"]
    assert "+5 older" in text
    assert "no alerts" in render(alerts_panel(()))


def test_alert_levels_are_coloured() -> None:
    panel = alerts_panel(BUSY.alerts)
    assert colour(panel, "error") == {"red"}
    assert colour(panel, "warning") == {"yellow"}


def test_footer_lists_every_key_of_the_key_map() -> None:
    text = render(key_footer())
    for key, action in KEY_HELP:
        assert key in text
        assert action.split()[0] in text


def test_format_vec() -> None:
    assert format_vec((-0.4751, 0.0, 1.5)) == "-0.48 +0.00 +1.50"
    assert format_vec(None) == "-"


def test_views_are_pure_functions_of_the_snapshot() -> None:
    assert render(swarm_view(BUSY)) == render(swarm_view(BUSY))
    assert render(swarm_view(BUSY)) != render(swarm_view(replace(BUSY, vehicles=(WEAK, LOST))))


def test_narrow_terminal_crops_the_table_instead_of_wrapping() -> None:
    # In a Group as swarm_view puts it: console.print(text) alone would re-join the Text and
    # drop its no_wrap.
    wide = render(Group(vehicle_table(BUSY))).splitlines()
    narrow = render(Group(vehicle_table(BUSY)), width=60).splitlines()
    assert len(narrow) == len(wide)
    assert max(len(line) for line in narrow) <= 60
    assert narrow[2].startswith(" 1 cf1      HOVER")
