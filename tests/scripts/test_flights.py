"""Every regression flight in configs/flights/ through the real CLI path, in lockstep."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from swarmctl.cli import main

FLIGHTS = sorted((Path(__file__).resolve().parents[2] / "configs" / "flights").glob("*.yaml"))


def test_every_flight_is_listed() -> None:
    assert {f.stem for f in FLIGHTS} >= {
        "step",
        "hover-loss",
        "mocap-dropout",
        "unplug",
        "quit",
        "gesture",
        "gesture-estop",
    }


@pytest.mark.parametrize("flight", FLIGHTS, ids=[f.stem for f in FLIGHTS])
def test_flight_passes_its_expectations(
    flight: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    code = main(["fly", "--sim", "--lockstep", "--script", str(flight), "--log-dir", str(tmp_path)])
    captured = capsys.readouterr()
    out = captured.out
    assert code == 0, out
    # The summary line is there; how fast lockstep runs is for tools/bench/bench_station.py
    # (``lockstep``), since it depends on the machine's load.
    summary = re.search(
        r"lockstep: ([\d.]+) s simulated in [\d.]+ s wall, [\d.]+x real time", captured.err
    )
    assert summary is not None, captured.err
    assert float(summary.group(1)) > 0.0
    verdict = re.search(r"expectations: (\d+)/(\d+) passed", out)
    assert verdict is not None, out
    assert verdict.group(1) == verdict.group(2) != "0"
