"""``swarmctl report`` and the expectation checks on a synthetic flight log."""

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
from swarmctl.report import analyze_vehicle, load_flight_log
from swarmctl.scripts import Expectation, check_expectation

if TYPE_CHECKING:
    from pathlib import Path


def _write_log(folder: Path) -> Path:
    """cf1 hovers at 0.5 m and steps to z = 1.0 at t = 2 s (first order, τ = 0.4 s); its motors
    stop at 5 s, and another dongle acks a stop at 5.5 s (its own dongle gone)."""
    ticks = []
    for i in range(600):
        t = i * 0.01
        sp_z = 0.5 if t < 2.0 else 1.0
        z = 0.5 if t < 2.0 else 1.0 - 0.5 * math.exp(-(t - 2.0) / 0.4)
        state = "HOVER" if t < 5.0 else "GROUNDED"
        ticks.append(
            TickRecord(
                t, "cf1", state, 0.0, 0.0, z, 0.0, 0.0, 0.0, sp_z, 0.0,
                thrust_cmd=0 if state == "GROUNDED" else 40000,
                tick_period_ms=10.0, link_acked=i % 4 != 0, mocap_age_ms=5.0,
            )
        )  # fmt: skip
    events = [
        EventRecord(0.5, "cf1", EventKind.STATE, "TAKEOFF -> HOVER (done)"),
        EventRecord(5.0, "cf1", EventKind.STATE, "LANDING -> GROUNDED (landed)"),
        EventRecord(5.5, None, EventKind.NOTE, "radio 1 gone: cf1: stopped by radio 0 (acked)"),
        EventRecord(5.7, None, EventKind.NOTE, "radio 1 gone: cf2: stopped by radio 0 (acked)"),
        EventRecord(6.0, None, EventKind.NOTE, "stopped cf1 in 0.002 s"),
    ]
    tick_path = folder / "flight-1.csv"
    for path, columns, rows in [
        (tick_path, TICK_COLUMNS, ticks),
        (folder / "flight-1.events.csv", EVENT_COLUMNS, events),
    ]:
        with path.open("w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle)
            writer.writerow(columns)
            writer.writerows(row.to_row() for row in rows)
    return tick_path


def test_analysis_of_a_first_order_step(tmp_path: Path) -> None:
    log = load_flight_log(_write_log(tmp_path))
    report = analyze_vehicle("cf1", log.ticks_of("cf1"))
    assert len(report.steps) == 1
    (z,) = report.steps[0].axes
    assert z.axis == "z"
    assert z.rise_time_s == pytest.approx(0.4 * math.log(9), abs=0.02)
    assert report.ack_rate == pytest.approx(0.75)
    assert report.tick_period_ms.mean == pytest.approx(10.0)


@pytest.mark.parametrize(
    ("expectation", "passed"),
    [
        (Expectation("rise_time_below", 1.0, after=2.0), True),
        (Expectation("rise_time_below", 0.5, after=2.0), False),
        (Expectation("settling_time_below", 1.3, after=2.0), True),
        (Expectation("overshoot_below", 0.01, after=2.0), True),
        (Expectation("rise_time_below", 1.0, after=3.0), False),
        (Expectation("max_tracking_error_below", 0.02, window=(3.5, 5.0)), True),
        (Expectation("max_tracking_error_below", 0.1, window=(1.0, 5.0)), False),
        (Expectation("all_landed", True), True),
        (Expectation("final_state", "EMERGENCY"), False),
        (Expectation("no_crash", True), True),
        (Expectation("state_change", "GROUNDED", window=(4.9, 5.1)), True),
        (Expectation("state_change", "GROUNDED", window=(1.0, 2.0)), False),
        (Expectation("no_stale_data", 6.0), True),
        (Expectation("no_stale_data", 4.0), False),
        (Expectation("stopped_before_exit", True), True),
        (Expectation("stop_confirmed", True, window=(5.4, 5.6)), True),
        (Expectation("stop_confirmed", True, window=(5.6, 5.8)), False),  # that one is cf2's
        (Expectation("stop_confirmed", True, window=(5.9, 6.1)), True),  # the safety stop's
        (Expectation("stop_confirmed", True, window=(1.0, 2.0)), False),
    ],
)
def test_expectations(tmp_path: Path, expectation: Expectation, passed: bool) -> None:
    result = check_expectation(expectation, load_flight_log(_write_log(tmp_path)))
    assert result.passed is passed, result.measured


def test_report_command_prints_and_plots(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    png = tmp_path / "plot.png"
    assert main(["report", str(_write_log(tmp_path)), "--plot", str(png), "--band", "0.02"]) == 0
    out = capsys.readouterr().out
    assert "cf1" in out
    assert "settling band 2 cm" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_report_command_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["report", str(tmp_path / "none.csv")]) == 1
    assert "cannot read" in capsys.readouterr().err
    for band in ("0", "-1", "nan", "inf"):
        with pytest.raises(SystemExit) as exit_info:
            main(["report", str(_write_log(tmp_path)), "--band", band])
        assert exit_info.value.code == 2
        assert "argument --band: expected a" in capsys.readouterr().err


def test_ack_rate_falls_back_to_the_station_ack_rate_column() -> None:
    from swarmctl.recording.records import TickRecord

    ticks = [
        TickRecord(t_s=k * 0.01, vehicle="cf1", state="HOVER", ack_rate=rate)
        for k, rate in enumerate([1.0, 0.5, None, 0.75])
    ]
    assert analyze_vehicle("cf1", ticks).ack_rate == pytest.approx(0.75)
