"""tools/trilateration.py as students run it: a subprocess that prints the error, and --plot."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

TOOL = Path(__file__).resolve().parents[2] / "tools" / "trilateration.py"


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(TOOL), *args], capture_output=True, text=True, timeout=50, check=False
    )


def test_seed_seven_prints_the_estimate_and_its_error() -> None:
    done = _run("--seed", "7")
    assert done.returncode == 0, done.stderr
    assert "estimate        [-0.7064, -0.7034, 2.4419] m" in done.stdout
    assert "error           0.4348 m (worst axis ±0.3701 m)" in done.stdout
    assert "thesis          estimate [-0.7264, -0.1060, 2.7190] m" in done.stdout


def test_default_seed_reproduces_the_thesis_numbers() -> None:
    done = _run()
    assert done.returncode == 0, done.stderr
    assert "seed 14524" in done.stdout
    assert "error           0.2380 m (worst axis ±0.2243 m)" in done.stdout


def test_sweep_prints_the_error_distribution() -> None:
    done = _run("--sweep", "50", "--seed", "0")
    assert done.returncode == 0, done.stderr
    match = re.search(r"error mean ([\d.]+) m, median ([\d.]+) m", done.stdout)
    assert match is not None, done.stdout
    assert 0.1 < float(match[2]) < 2.0


def test_plot_writes_a_png(tmp_path: Path) -> None:
    target = tmp_path / "lab.png"
    done = _run("--seed", "7", "--plot", str(target))
    assert done.returncode == 0, done.stderr
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"wrote {target}" in done.stdout


def test_four_radios_and_bad_input() -> None:
    radios = ["--radio=0,-3,2", "--radio=1,1,5", "--radio=-3,1,1", "--radio=2,-1,-1"]
    done = _run(*radios, "--samples", "400", "--walk-std", "0")
    assert done.returncode == 0, done.stderr
    assert "4 radios" in done.stdout
    assert "thesis" not in done.stdout
    collinear = _run("--radio=0,0,0", "--radio=1,1,1", "--radio=2,2,2")
    assert collinear.returncode == 2
    assert "collinear" in collinear.stderr
