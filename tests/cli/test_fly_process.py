"""``swarmctl fly --sim`` as a real process: a clean run, Ctrl-C, SIGTERM and SIGKILL.

Every signal test first waits (on the child's own log lines, never a fixed sleep) until the
vehicle hovers, so the signal hits a flying station.
"""

from __future__ import annotations

import csv
import signal
import time
from typing import TYPE_CHECKING

import pytest

from swarmctl.cli import main
from swarmctl.recording.records import EVENT_COLUMNS, TICK_COLUMNS, EventRecord, TickRecord
from tests.cli.fly_process import REPO, Fly, hover_script, station_time
from tests.station.flying import read_csv

if TYPE_CHECKING:
    from pathlib import Path


@pytest.fixture(scope="module")
def cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One TOC cache for every child (the first one downloads the TOCs)."""
    return tmp_path_factory.mktemp("cache")


def logs(directory: Path) -> tuple[Path, Path]:
    ticks = [p for p in directory.glob("flight-*.csv") if not p.name.endswith(".events.csv")]
    events = list(directory.glob("flight-*.events.csv"))
    assert len(ticks) == 1, list(directory.iterdir())
    assert len(events) == 1, list(directory.iterdir())
    return ticks[0], events[0]


def test_lockstep_without_sim_is_one_clear_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["fly", str(REPO / "configs" / "one.yaml"), "--lockstep"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "--lockstep needs --sim" in err[0]


def test_four_vehicles_headless_for_5_s_exit_0(tmp_path: Path, cache: Path) -> None:
    fly = Fly.start(
        ["configs/four.yaml", "--sim", "--headless", "--duration", "5", "--log-dir", str(tmp_path)],
        REPO,
        cache,
    )
    code, _out, err = fly.finish()
    assert code == 0, err
    assert "flight ended after" in err
    ticks, _events = logs(tmp_path)
    header, rows = read_csv(ticks)
    assert tuple(header) == TICK_COLUMNS
    assert {r["vehicle"] for r in rows} == {"cf1", "cf2", "cf3", "cf4"}
    assert float(rows[-1]["t_s"]) >= 5.0


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_while_flying_ends_with_the_safety_stop(
    tmp_path: Path, cache: Path, signum: int, code: int
) -> None:
    script = hover_script(tmp_path)
    fly = Fly.start(
        ["--sim", "--headless", "--script", str(script), "--log-dir", str(tmp_path / "logs")],
        REPO,
        cache,
    )
    fly.wait_for("-> HOVER")
    fly.process.send_signal(signum)
    exit_code, _out, err = fly.finish()
    assert exit_code == code, err
    _ticks, events_path = logs(tmp_path / "logs")
    header, events = read_csv(events_path)
    assert tuple(header) == EVENT_COLUMNS
    notes = [EventRecord.from_row(e).text for e in events if e["kind"] == "note"]
    assert "safety stop: stop setpoints + e-stop to all" in notes
    stopped = [n for n in notes if n.startswith("stopped ")]
    assert stopped == [n for n in stopped if "NOT reached" not in n]
    assert any(n.startswith("stopped cf1 in") for n in stopped)


def test_sigkill_loses_at_most_half_a_second_of_rows(tmp_path: Path, cache: Path) -> None:
    script = hover_script(tmp_path, land_at=13.0)
    fly = Fly.start(
        ["--sim", "--headless", "--script", str(script), "--log-dir", str(tmp_path / "logs")],
        REPO,
        cache,
    )
    line = fly.wait_for("-> LANDING")
    seen = time.monotonic()
    fly.process.kill()
    killed_after_s = time.monotonic() - seen
    exit_code, _out, _err = fly.finish()
    assert exit_code == -signal.SIGKILL
    ticks, _events = logs(tmp_path / "logs")
    text = ticks.read_text()
    lines = text.split("\n")
    complete = lines[:-1]  # the last element is "" or a torn line
    assert tuple(complete[0].split(",")) == TICK_COLUMNS
    records = [
        TickRecord.from_row(dict(zip(TICK_COLUMNS, row, strict=True)))
        for row in csv.reader(complete[1:])
    ]
    assert records, "nothing was flushed"
    lost_s = station_time(line) - records[-1].t_s
    print(
        f"SIGKILL {killed_after_s * 1e3:.1f} ms after the station logged t={station_time(line):.3f}"
        f" s: last row on disk t={records[-1].t_s:.3f} s, {lost_s:.3f} s of rows lost"
    )
    assert lost_s <= 0.55  # the sink flushes every 0.5 s
    assert any(r.state == "HOVER" for r in records)
