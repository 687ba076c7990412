"""tools/figure8.py: the shipped figure-8 is what the tool fits, and the fit follows the curve."""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pytest

from swarmctl.flight.trajectory import parse_trajectory_csv
from tests.tool_scripts import TOOLS, load_tool

if TYPE_CHECKING:
    from swarmctl.flight.trajectory import Trajectory

ROOT = Path(__file__).resolve().parents[1]
TOOL = TOOLS / "figure8.py"
SHIPPED = ROOT / "configs" / "trajectories" / "figure8.csv"
#: The fit must follow the curve to well under the tracking error of any real vehicle (cm).
MAX_FIT_ERROR_MM = 1.0


def _values(trajectory: Trajectory) -> list[float]:
    return [
        v for piece in trajectory.pieces for axis in piece.axes for v in (piece.duration_s, *axis)
    ]


def test_the_shipped_figure8_is_what_the_tool_writes_and_its_error_is_small(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    output = tmp_path / "figure8.csv"
    assert load_tool(TOOL).main(["--output", str(output)]) == 0
    fresh = parse_trajectory_csv(output.read_text(encoding="utf-8"), str(output))
    shipped = parse_trajectory_csv(SHIPPED.read_text(encoding="utf-8"), str(SHIPPED))
    assert len(fresh.pieces) == len(shipped.pieces) == 8
    assert _values(fresh) == pytest.approx(_values(shipped), rel=1e-7, abs=1e-12), (
        "configs/trajectories/figure8.csv is out of date: run python tools/figure8.py"
    )
    report = capsys.readouterr().out
    found = re.search(r"fit error over \d+ samples: max ([\d.]+) mm, rms ([\d.]+) mm", report)
    assert found is not None, report
    worst, rms = float(found.group(1)), float(found.group(2))
    assert 0.0 < rms <= worst < MAX_FIT_ERROR_MM


def test_the_figure8_starts_and_ends_at_rest_at_the_origin_and_is_continuous() -> None:
    shipped = parse_trajectory_csv(SHIPPED.read_text(encoding="utf-8"), str(SHIPPED))
    assert shipped.duration_s == pytest.approx(8.0)
    for t in (0.0, shipped.duration_s):
        point = shipped.sample(t if t == 0.0 else t - 1e-9)
        assert point.position == pytest.approx((0.0, 0.0, 0.0), abs=1e-6)
        assert point.velocity == pytest.approx((0.0, 0.0, 0.0), abs=1e-5)
        assert point.acceleration == pytest.approx((0.0, 0.0, 0.0), abs=1e-4)
    joins = np.cumsum([piece.duration_s for piece in shipped.pieces])[:-1]
    for k, join in enumerate(joins):
        end = shipped.pieces[k].end()
        start = shipped.pieces[k + 1].sample(0.0)
        for a, b in ((end.position, start.position), (end.velocity, start.velocity)):
            assert a == pytest.approx(b, abs=1e-6), join
        assert end.acceleration == pytest.approx(start.acceleration, abs=1e-5), join
    xs = [shipped.evaluate(t)[0][0] for t in np.linspace(0.0, 8.0, 801)]
    ys = [shipped.evaluate(t)[0][1] for t in np.linspace(0.0, 8.0, 801)]
    assert max(xs) - min(xs) == pytest.approx(1.0, abs=0.005)
    assert max(ys) - min(ys) == pytest.approx(0.5, abs=0.005)


def test_the_fit_error_grows_when_the_pieces_are_too_few() -> None:
    tool = load_tool(TOOL)
    curve = tool.Figure8()
    coarse = tool.fit_error(curve, tool.fit(curve, 2))
    fine = tool.fit_error(curve, tool.fit(curve, 8))
    assert coarse.max_m > 10 * fine.max_m
