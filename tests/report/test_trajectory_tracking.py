"""Trajectory tracking in ``swarmctl report``: per vehicle and formation, inside the run only."""

from __future__ import annotations

import csv
import math
from typing import TYPE_CHECKING

import pytest

from swarmctl.cli import main
from swarmctl.recording.records import (
    EVENT_COLUMNS,
    TICK_COLUMNS,
    EventKind,
    EventRecord,
    TickRecord,
)
from swarmctl.report import (
    TRAJECTORY_FINISHED,
    TRAJECTORY_STARTED,
    formation_tracking,
    load_flight_log,
    trajectory_windows,
)

if TYPE_CHECKING:
    from pathlib import Path


def _circle(t: float, centre_x: float) -> tuple[float, float, float]:
    return (centre_x + 0.5 * math.cos(t), 0.5 * math.sin(t), 1.0)


def _error_m(vehicle: str, t: float, inside: bool) -> float:
    """cf1 is 1 cm off throughout the run, cf2 off by 1 cm plus 1 cm per second of the run;
    outside the run both are 0.5 m off (take-off, landing: not part of the figures)."""
    if not inside:
        return 0.5
    return 0.01 if vehicle == "cf1" else 0.01 + 0.01 * (t - 2.0)


RUNS = {"cf1": (2.0, 6.0), "cf2": (2.0, 7.0)}


def _write(folder: Path, events: list[EventRecord], state_of: dict[str, str] | None = None) -> Path:
    ticks = []
    for i in range(900):
        t = round(i * 0.01, 2)
        for vehicle, centre in (("cf1", 0.0), ("cf2", 2.0)):
            start, end = RUNS[vehicle]
            inside = start <= t <= end
            sx, sy, sz = _circle(t, centre)
            error = _error_m(vehicle, t, inside)
            state = (state_of or {}).get(vehicle, "HOVER") if inside else "HOVER"
            ticks.append(TickRecord(t, vehicle, state, sx, sy, sz + error, 0.0, sx, sy, sz, 0.0))
    path = folder / "flight-2.csv"
    for target, columns, rows in [
        (path, TICK_COLUMNS, ticks),
        (folder / "flight-2.events.csv", EVENT_COLUMNS, events),
    ]:
        with target.open("w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle)
            writer.writerow(columns)
            writer.writerows(row.to_row() for row in rows)
    return path


EVENTS = [
    EventRecord(2.0, None, EventKind.COMMAND, f"{TRAJECTORY_STARTED} figure8 (id 1, scale 1)"),
    EventRecord(6.0, "cf1", EventKind.COMMAND, TRAJECTORY_FINISHED),
    EventRecord(7.0, "cf2", EventKind.COMMAND, f"{TRAJECTORY_FINISHED} figure8"),
]


def _expected(vehicle: str) -> list[float]:
    start, end = RUNS[vehicle]
    times = [round(i * 0.01, 2) for i in range(900)]
    return [_error_m(vehicle, t, True) for t in times if start <= t <= end]


def _p95(values: list[float]) -> float:
    ordered = sorted(values)
    return ordered[math.ceil(0.95 * len(ordered)) - 1]


def test_tracking_is_measured_inside_the_trajectory_events_only(tmp_path: Path) -> None:
    tracking = formation_tracking(load_flight_log(_write(tmp_path, EVENTS)))
    assert tracking is not None
    assert tracking.source == "events"
    cf1, cf2 = tracking.vehicles
    assert (cf1.name, cf1.samples) == ("cf1", 401)
    assert cf1.max_m == pytest.approx(0.01, abs=2e-6)  # 1 µm log resolution
    assert cf1.p95_m == pytest.approx(0.01, abs=2e-6)
    assert cf1.rms_m == pytest.approx(0.01, abs=2e-6)
    assert (cf2.name, cf2.samples) == ("cf2", 501)
    assert cf2.max_m == pytest.approx(0.06, abs=2e-6)
    assert cf2.p95_m == pytest.approx(_p95(_expected("cf2")), abs=2e-6)
    pooled = _expected("cf1") + _expected("cf2")
    formation = tracking.formation
    assert (formation.name, formation.samples) == ("formation", len(pooled))
    assert formation.max_m == pytest.approx(0.06, abs=2e-6)
    assert formation.p95_m == pytest.approx(_p95(pooled), abs=2e-6)
    assert formation.rms_m == pytest.approx(
        math.sqrt(sum(e * e for e in pooled) / len(pooled)), abs=2e-6
    )


def test_an_open_run_ends_with_the_vehicles_last_row_and_a_restart_splits_it() -> None:
    events = [
        EventRecord(1.0, "cf1", EventKind.COMMAND, TRAJECTORY_STARTED),
        EventRecord(3.0, "cf1", EventKind.COMMAND, TRAJECTORY_STARTED),
        EventRecord(4.0, "cf2", EventKind.NOTE, "something else"),
    ]
    windows = trajectory_windows(events, ["cf1", "cf2"], {"cf1": 9.0, "cf2": 9.5})
    assert windows == {"cf1": [(1.0, 3.0), (3.0, 9.0)], "cf2": []}


def test_without_events_the_trajectory_state_marks_the_run(tmp_path: Path) -> None:
    path = _write(tmp_path, [], state_of={"cf1": "TRAJECTORY", "cf2": "TRAJECTORY"})
    tracking = formation_tracking(load_flight_log(path))
    assert tracking is not None
    assert tracking.source == "states"
    assert [v.samples for v in tracking.vehicles] == [401, 501]
    assert tracking.formation.max_m == pytest.approx(0.06, abs=2e-6)


def test_a_log_without_a_trajectory_has_no_tracking_section(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _write(tmp_path, [])
    assert formation_tracking(load_flight_log(path)) is None
    assert main(["report", str(path)]) == 0
    assert "trajectory tracking" not in capsys.readouterr().out


def test_the_report_prints_the_tracking_table(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["report", str(_write(tmp_path, EVENTS))]) == 0
    out = capsys.readouterr().out
    assert "trajectory tracking (trajectory events)" in out
    rows = {line.split("│")[1].strip(): line for line in out.splitlines() if line.count("│") > 4}
    assert [cell.strip() for cell in rows["cf1"].split("│")[2:6]] == ["401", "1.00", "1.00", "1.00"]
    assert rows["formation"].split("│")[5].strip() == "6.00"
