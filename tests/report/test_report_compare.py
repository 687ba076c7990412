"""``swarmctl report A.csv --compare B.csv``: two flights in one report and one plot."""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmctl.cli import main
from swarmctl.recording.records import TICK_COLUMNS
from tests.report.test_report_cli import _write_log

if TYPE_CHECKING:
    from pathlib import Path

    import pytest

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_compare_reports_both_logs_and_plots_them_together(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    first, second = _write_log(tmp_path / "a"), _write_log(tmp_path / "b")
    png = tmp_path / "both.png"
    code = main(["report", str(first), "--compare", str(second), "--plot", str(png)])
    out = capsys.readouterr().out
    assert code == 0
    assert str(first) in out
    assert str(second) in out
    assert out.count("flight report") == 2
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_a_single_log_prints_no_file_header(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = _write_log(tmp_path)
    assert main(["report", str(log)]) == 0
    out = capsys.readouterr().out
    assert out.count("flight report") == 1
    assert str(log) not in out


def test_an_empty_compared_log_is_an_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    empty = tmp_path / "empty.csv"
    empty.write_text(",".join(TICK_COLUMNS) + "\n", encoding="utf-8")
    assert main(["report", str(_write_log(tmp_path)), "--compare", str(empty)]) == 1
    assert "no tick rows" in capsys.readouterr().err
