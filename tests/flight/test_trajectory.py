"""Poly4d trajectories: evaluation, the firmware's playback rules and the Crazyswarm2 CSV."""

from __future__ import annotations

import math

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from swarmctl.errors import ConfigError
from swarmctl.flight.trajectory import (
    CSV_HEADER,
    Playback,
    PolyPiece,
    Trajectory,
    format_trajectory_csv,
    parse_trajectory_csv,
    shortest_angle_rad,
)

ZERO8 = (0.0,) * 8


def _poly(*coefficients: float) -> tuple[float, ...]:
    return (*coefficients, *([0.0] * (8 - len(coefficients))))


# 0.5 m up in 2 s (z = 0.25 t), then 0.5 m along x in 2 s with the yaw turning 1 rad
UP = PolyPiece(2.0, ZERO8, ZERO8, _poly(0.0, 0.25), ZERO8)
ALONG = PolyPiece(2.0, _poly(0.0, 0.25), ZERO8, _poly(0.5), _poly(0.0, 0.5))
TWO = Trajectory((UP, ALONG))


def test_a_trajectory_is_evaluated_piece_by_piece_and_holds_its_end_at_rest() -> None:
    assert TWO.duration_s == 4.0
    assert TWO.evaluate(1.0) == ((0.0, 0.0, 0.25), 0.0)
    assert TWO.evaluate(3.0) == ((0.25, 0.0, 0.5), 0.5)
    assert TWO.velocity(1.0) == (0.0, 0.0, 0.25)
    assert TWO.velocity(3.0) == (0.25, 0.0, 0.0)
    assert TWO.sample(3.0).yaw_rate_rad_s == 0.5
    # a join belongs to the earlier piece (FW piecewise_eval: t <= duration)
    assert TWO.velocity(2.0) == (0.0, 0.0, 0.25)
    end = TWO.sample(10.0)
    assert end.position == (0.5, 0.0, 0.5)
    assert end.yaw_rad == 1.0
    assert end.velocity == (0.0, 0.0, 0.0)
    assert TWO.evaluate(-1.0) == ((0.0, 0.0, 0.0), 0.0)


def test_time_scale_stretches_time_and_shrinks_the_velocity() -> None:
    run = Playback.start(TWO, 10.0, time_scale=2.0)
    assert run.duration_s == 8.0
    assert run.end_s == 18.0
    assert run.setpoint(12.0) == ((0.0, 0.0, 0.25), 0.0)
    assert run.sample(12.0).velocity == (0.0, 0.0, 0.125)
    assert run.sample(16.0).acceleration == (0.0, 0.0, 0.0)
    assert not run.finished(17.99)
    assert run.finished(18.0)


def test_reversed_runs_from_the_end_backwards() -> None:
    run = Playback.start(TWO, 0.0, reversed_=True)
    assert run.setpoint(0.0) == ((0.5, 0.0, 0.5), 1.0)
    assert run.setpoint(1.0) == ((0.25, 0.0, 0.5), 0.5)
    assert run.sample(1.0).velocity == (-0.25, 0.0, 0.0)
    assert run.sample(1.0).yaw_rate_rad_s == -0.5
    assert run.setpoint(3.0) == ((0.0, 0.0, 0.25), 0.0)
    assert run.setpoint(9.0) == ((0.0, 0.0, 0.0), 0.0)
    assert run.sample(9.0).velocity == (0.0, 0.0, 0.0)


def test_a_relative_start_shifts_the_first_point_onto_the_vehicle() -> None:
    run = Playback.start(TWO, 0.0, relative_to=(1.0, 2.0, 0.5))
    assert run.setpoint(0.0) == ((1.0, 2.0, 0.5), 0.0)
    assert run.setpoint(4.0) == ((1.5, 2.0, 1.0), 1.0)
    back = Playback.start(TWO, 0.0, reversed_=True, relative_to=(1.0, 2.0, 0.5))
    assert back.setpoint(0.0)[0] == (1.0, 2.0, 0.5)
    assert back.setpoint(4.0)[0] == (0.5, 2.0, 0.0)


def test_a_relative_yaw_turns_the_shortest_way_and_needs_a_relative_position() -> None:
    run = Playback.start(TWO, 0.0, relative_to=(0.0, 0.0, 0.0), relative_yaw_to=-3.0)
    assert run.setpoint(0.0)[1] == pytest.approx(-3.0)
    assert run.setpoint(4.0)[1] == pytest.approx(-2.0)
    # from the end yaw 1 rad to 3 rad reversed: +2 rad, not -4.28
    back = Playback.start(TWO, 0.0, reversed_=True, relative_to=(0, 0, 0), relative_yaw_to=3.0)
    assert back.yaw_shift_rad == pytest.approx(2.0)
    assert shortest_angle_rad(3.0, -3.0) == pytest.approx(2.0 * math.pi - 6.0)


def test_a_time_scale_that_is_not_positive_is_refused() -> None:
    with pytest.raises(ValueError, match="time scale"):
        Playback(TWO, 0.0, time_scale=0.0)


_finite = st.floats(-10.0, 10.0, allow_nan=False)
_pieces = st.builds(
    PolyPiece,
    st.floats(0.05, 5.0),
    *(st.tuples(*([_finite] * 8)) for _ in range(4)),
)
_trajectories = st.lists(_pieces, min_size=1, max_size=5).map(lambda p: Trajectory(tuple(p)))


@settings(max_examples=60, deadline=None)
@given(_trajectories, st.floats(0.25, 4.0), st.floats(0.0, 1.0))
def test_reversed_at_t_is_forward_at_the_mirror_time(
    trajectory: Trajectory, scale: float, fraction: float
) -> None:
    forward = Playback.start(trajectory, 0.0, time_scale=scale)
    back = Playback.start(trajectory, 0.0, time_scale=scale, reversed_=True)
    t = fraction * forward.duration_s
    joins, elapsed = [0.0], 0.0
    for piece in trajectory.pieces:
        elapsed += piece.duration_s * scale
        joins.append(elapsed)
    # random pieces do not meet at the joins, and a join belongs to the piece flown first
    assume(all(abs(t - j) > 1e-6 and abs(forward.duration_s - t - j) > 1e-6 for j in joins))
    there, here = back.sample(t), forward.sample(forward.duration_s - t)
    assert there.position == pytest.approx(here.position, rel=1e-6, abs=1e-6)
    assert there.yaw_rad == pytest.approx(here.yaw_rad, rel=1e-6, abs=1e-6)
    assert there.velocity == pytest.approx([-v for v in here.velocity], rel=1e-6, abs=1e-5)
    assert there.acceleration == pytest.approx(here.acceleration, rel=1e-6, abs=1e-4)


@settings(max_examples=60, deadline=None)
@given(_trajectories)
def test_the_csv_round_trips_to_nine_significant_digits(trajectory: Trajectory) -> None:
    text = format_trajectory_csv(trajectory)
    assert text.startswith(CSV_HEADER + "\n")
    back = parse_trajectory_csv(text, "t.csv")
    assert len(back.pieces) == len(trajectory.pieces)
    for got, want in zip(back.pieces, trajectory.pieces, strict=True):
        assert got.duration_s == pytest.approx(want.duration_s, rel=1e-8)
        for a, b in zip(got.axes, want.axes, strict=True):
            assert a == pytest.approx(b, rel=1e-8, abs=1e-300)


def test_a_csv_without_a_header_and_with_blank_lines_reads_the_same() -> None:
    text = format_trajectory_csv(TWO)
    bare = "\n" + text.split("\n", 1)[1].replace("\n", "\r\n") + "\n\n"
    assert parse_trajectory_csv(bare, "bare.csv") == parse_trajectory_csv(text, "t.csv")
    assert parse_trajectory_csv(text, "t.csv") == TWO


_ROW = "2," + ",".join(["0"] * 32)


def _cell(column: int, text: str) -> str:
    """``_ROW`` with cell ``column`` (0 = Duration) replaced."""
    cells = _ROW.split(",")
    cells[column] = text
    return ",".join(cells)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "f.csv: no trajectory pieces"),
        (CSV_HEADER + "\n", "f.csv: no trajectory pieces"),
        ("Duration,x^0\n" + _ROW, "f.csv:1: the header has 2 columns, expected 33"),
        (CSV_HEADER.replace("y^3", "q^3") + "\n" + _ROW, "f.csv:1: column y^3: the header says"),
        (CSV_HEADER + "\n" + _ROW + "\n2,0,0\n", "f.csv:3: expected 33 cells"),
        (_ROW + "\n" + _cell(8, "abc"), "f.csv:2: column x^7: 'abc' is not a number"),
        (_cell(12, "nan"), "f.csv:1: column y^3: 'nan' is not finite"),
        ("0" + _ROW[1:], "f.csv:1: column Duration: must be > 0, got 0"),
        ("-1" + _ROW[1:], "f.csv:1: column Duration: must be > 0"),
        (_ROW + "\n" + "Duration" + _ROW[1:], "f.csv:2: column Duration: 'Duration' is not a"),
    ],
)
def test_bad_csv_is_one_line_naming_file_line_and_column(text: str, message: str) -> None:
    with pytest.raises(ConfigError) as caught:
        parse_trajectory_csv(text, "f.csv")
    assert str(caught.value).startswith(message)
    assert "\n" not in str(caught.value)
