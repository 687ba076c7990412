"""``swarmctl report`` on logs a crash, a full disk or a stray file left: read what is sound,
warn about the rest, never a silent wrong figure and never ``internal error``."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import pytest

from swarmctl.cli import main
from swarmctl.report import analyze_vehicle, load_flight_log
from tests.report.test_report_cli import _write_log

if TYPE_CHECKING:
    from pathlib import Path

HEADER_LINES = 1


def _lines(path: Path) -> list[str]:
    return path.read_text(encoding="utf-8").splitlines(keepends=True)


def _replace_cell(path: Path, row: int, column: str, value: str) -> None:
    """Set one cell (``row`` as the file numbers it, the header is row 1)."""
    lines = _lines(path)
    names = lines[0].rstrip("\r\n").split(",")
    cells = lines[row - 1].rstrip("\r\n").split(",")
    cells[names.index(column)] = value
    lines[row - 1] = ",".join(cells) + "\r\n"
    path.write_text("".join(lines), encoding="utf-8")


def _report(path: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(["report", str(path)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_a_log_cut_mid_line_reads_every_complete_row(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _write_log(tmp_path)
    whole = path.read_bytes()
    cut = whole.rindex(b"\r\n", 0, len(whole) // 2) + 25  # 25 bytes into a row
    path.write_bytes(whole[:cut])
    complete_rows = whole[:cut].count(b"\r\n") - HEADER_LINES

    log = load_flight_log(path)
    assert len(log.ticks) == complete_rows
    torn_row = complete_rows + HEADER_LINES + 1
    assert log.warnings == (
        f"{path}:{torn_row}: the last line is cut short (no line end, the flight was killed "
        "or the disk filled): skipped it, read every complete row",
    )
    code, out, err = _report(path, capsys)
    assert code == 0
    assert "cf1" in out
    assert f"swarmctl: warning: {path}:{torn_row}: the last line is cut short" in err


@pytest.mark.parametrize(
    ("content", "problem"),
    [
        (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "not a flight log: a binary file (NUL bytes)"),
        ("t_s,vehicle\nd\xe9j\xe0 vu\n".encode("latin-1"), "not a flight log: not UTF-8 text"),
        (b"\xff\xfe\xfd", "not a flight log: not UTF-8 text"),
        (b"name,age\nada,36\n", "not a flight log: the header lacks t_s, vehicle, state, x_m"),
        (b"", "not a flight log: empty file"),
    ],
)
def test_a_file_that_is_not_a_log_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes, problem: str
) -> None:
    path = tmp_path / "flight.csv"
    path.write_bytes(content)
    code, _out, err = _report(path, capsys)
    assert code == 1
    assert err.startswith(f"swarmctl: error: {path}: {problem}")
    assert err.count("\n") == 1
    assert "internal error" not in err


def test_a_directory_or_fifo_is_refused_before_reading(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)
    for path in (tmp_path, fifo):
        code, _out, err = _report(path, capsys)
        assert code == 1
        assert err == f"swarmctl: error: {path}: not a flight log: not a regular file\n"


@pytest.mark.parametrize("value", ["inf", "-inf", "nan"])
def test_non_finite_positions_are_missing_with_a_warning_never_an_inf_overshoot(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], value: str
) -> None:
    path = _write_log(tmp_path)
    for row in (260, 261, 262):  # during the step (t = 2.58 s …)
        _replace_cell(path, row, "z_m", value)
    log = load_flight_log(path)
    assert log.warnings == (
        f"{path}:260: column z_m is not a finite number (and 2 more rows); read as missing",
    )
    (z,) = analyze_vehicle("cf1", log.ticks_of("cf1")).steps[0].axes
    assert z.overshoot_m is not None
    assert z.overshoot_m == pytest.approx(0.0, abs=1e-3)
    code, out, err = _report(path, capsys)
    assert code == 0
    assert "inf" not in out
    assert "nan" not in out
    assert f"{path}:260: column z_m is not a finite number" in err


def test_a_non_finite_time_skips_the_row(tmp_path: Path) -> None:
    path = _write_log(tmp_path)
    _replace_cell(path, 100, "t_s", "nan")
    log = load_flight_log(path)
    assert len(log.ticks) == 599
    assert log.warnings == (f"{path}:100: column t_s is not a finite number; skipped the row",)


def test_rows_out_of_time_order_are_sorted_with_a_warning_naming_the_row(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _write_log(tmp_path)
    lines = _lines(path)
    # Rows 201..601 (t 1.99 … 5.99) moved before rows 2..200: time jumps back at row 403.
    lines = [lines[0], *lines[200:], *lines[1:200]]
    path.write_text("".join(lines), encoding="utf-8")
    log = load_flight_log(path)
    times = [tick.t_s for tick in log.ticks]
    assert times == sorted(times)
    assert log.warnings == (
        f"{path}:403: cf1's t_s 0 goes back in time (after 5.99) (199 rows out of order); "
        "sorted the rows by t_s",
    )
    (z,) = analyze_vehicle("cf1", log.ticks_of("cf1")).steps[0].axes
    assert z.settling_time_s is not None
    assert z.settling_time_s > 0.5, "never a 'settle 0.00' from a reversed clock"
    code, _out, err = _report(path, capsys)
    assert code == 0
    assert f"swarmctl: warning: {path}:403: cf1's t_s 0 goes back in time" in err


def test_the_readme_glob_reports_every_log_and_skips_the_events_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    first, second = _write_log(tmp_path / "a"), _write_log(tmp_path / "b")
    second = second.rename(second.with_name("flight-2.csv"))
    (tmp_path / "b" / "flight-1.events.csv").rename(tmp_path / "b" / "flight-2.events.csv")
    events = [p.with_name(p.stem + ".events.csv") for p in (first, second)]
    png = tmp_path / "step.png"
    argv = [str(p) for p in (first, events[0], second, events[1])]
    assert main(["report", *argv, "--plot", str(png)]) == 0
    captured = capsys.readouterr()
    assert captured.out.count("flight report") == 2
    assert f"swarmctl: note: skipping {events[0]}: read with {first}\n" in captured.err
    assert f"swarmctl: note: skipping {events[1]}: read with {second}\n" in captured.err
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_an_events_file_alone_stands_for_its_tick_log(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    tick = _write_log(tmp_path)
    events = tick.with_name("flight-1.events.csv")
    assert main(["report", str(events)]) == 0
    captured = capsys.readouterr()
    assert captured.err == f"swarmctl: note: {events} is an events file: reporting {tick}\n"
    assert "cf1" in captured.out
    tick.unlink()
    assert main(["report", str(events)]) == 1
    assert "an events file without its tick log" in capsys.readouterr().err
