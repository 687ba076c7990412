"""Fit degree-7 pieces to a figure-8 and write it as a trajectory CSV (docs/trajectories.md).

The curve is a lemniscate of Gerono in the x-y plane, ``width`` × ``height`` metres::

    x = (width / 2) sin θ,   y = height sin θ cos θ

flown once, θ from 0 to 2π, with θ(t) = 2π (u − sin(2πu) / 2π), u = t / period: the vehicle
starts and ends at rest at the origin (zero velocity and acceleration), so the trajectory is
flown relative to wherever each vehicle hovers. z and yaw stay 0.

The fit is a least-squares one over dense samples of the curve, with equality constraints
(solved as one KKT system per axis): position, velocity and acceleration continuous at every
join, and the curve's own position, velocity and acceleration (all zero) at both ends. It
prints how closely the pieces follow the curve, time for time: the maximum and RMS distance
over samples 1 ms apart.

    python tools/figure8.py                      # writes configs/trajectories/figure8.csv
    python tools/figure8.py --pieces 10 --output /tmp/f8.csv
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from swarmctl.flight.trajectory import PolyPiece, Trajectory, format_trajectory_csv
from swarmctl.flight.trajectory_memory import plan_upload

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUTPUT = ROOT / "configs" / "trajectories" / "figure8.csv"
_DEGREE = 7
_FIT_SAMPLES_PER_PIECE = 200
_CHECK_STEP_S = 0.001

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class Figure8:
    """The curve: size (m) and how long one loop takes (s)."""

    width_m: float = 1.0
    height_m: float = 0.5
    period_s: float = 8.0

    def phase(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """θ and its first two time derivatives: a rest-to-rest sweep of 0..2π."""
        u = t / self.period_s
        w = 2.0 * math.pi / self.period_s
        theta = 2.0 * math.pi * u - np.sin(2.0 * math.pi * u)
        return theta, w * (1.0 - np.cos(2.0 * math.pi * u)), w * w * np.sin(2.0 * math.pi * u)

    def derivatives(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(3, n) position, velocity and acceleration of x, then of y."""
        theta, d1, d2 = self.phase(t)
        a, b = self.width_m / 2.0, self.height_m
        s, c = np.sin(theta), np.cos(theta)
        s2, c2 = np.sin(2.0 * theta), np.cos(2.0 * theta)
        x = np.stack([a * s, a * c * d1, a * (c * d2 - s * d1 * d1)])
        # y = (b / 2) sin 2θ
        y = np.stack([b / 2 * s2, b * c2 * d1, b * (c2 * d2 - 2.0 * s2 * d1 * d1)])
        return x, y


def _basis(t: FloatArray, derivative: int) -> FloatArray:
    """Rows of d^k/dt^k [1, t, …, t^7] at the times ``t``."""
    rows = np.zeros((len(t), _DEGREE + 1))
    for power in range(derivative, _DEGREE + 1):
        factor = math.perm(power, derivative)
        rows[:, power] = factor * t ** (power - derivative)
    return rows


def fit_axis(
    samples_t: FloatArray, values: FloatArray, durations: list[float], ends: FloatArray
) -> FloatArray:
    """(pieces, 8) coefficients, least squares on ``values`` under the continuity constraints.

    ``samples_t`` are global times; ``ends`` is (2, 3): position, velocity, acceleration at the
    start and at the end.
    """
    n = len(durations)
    size = n * (_DEGREE + 1)
    starts = np.concatenate([[0.0], np.cumsum(durations)])
    design = np.zeros((len(samples_t), size))
    piece_of = np.clip(np.searchsorted(starts, samples_t, side="right") - 1, 0, n - 1)
    for k in range(n):
        mask = piece_of == k
        block = slice(k * (_DEGREE + 1), (k + 1) * (_DEGREE + 1))
        design[np.ix_(mask, range(block.start, block.stop))] = _basis(
            samples_t[mask] - starts[k], 0
        )
    constraints: list[FloatArray] = []
    targets: list[float] = []

    def row(k: int, t: float, derivative: int) -> FloatArray:
        out = np.zeros(size)
        out[k * (_DEGREE + 1) : (k + 1) * (_DEGREE + 1)] = _basis(np.array([t]), derivative)[0]
        return out

    for derivative in range(3):
        constraints.append(row(0, 0.0, derivative))
        targets.append(float(ends[0, derivative]))
        constraints.append(row(n - 1, durations[-1], derivative))
        targets.append(float(ends[1, derivative]))
        for k in range(n - 1):
            constraints.append(row(k, durations[k], derivative) - row(k + 1, 0.0, derivative))
            targets.append(0.0)
    c = np.array(constraints)
    m = len(targets)
    kkt = np.block([[2.0 * design.T @ design, c.T], [c, np.zeros((m, m))]])
    rhs = np.concatenate([2.0 * design.T @ values, np.array(targets)])
    solution = np.linalg.solve(kkt, rhs)
    coefficients = solution[:size].reshape(n, _DEGREE + 1)
    # what is zero by symmetry comes out of the solve as ~1e-17: write it as 0
    return np.asarray(np.where(np.abs(coefficients) < 1e-12, 0.0, coefficients), dtype=np.float64)


def fit(curve: Figure8, pieces: int) -> Trajectory:
    """The figure-8 as ``pieces`` equal pieces."""
    durations = [curve.period_s / pieces] * pieces
    t = np.linspace(0.0, curve.period_s, pieces * _FIT_SAMPLES_PER_PIECE + 1)
    x, y = curve.derivatives(t)
    edges = np.array([0.0, curve.period_s])
    x_ends, y_ends = curve.derivatives(edges)
    coefficients = [
        fit_axis(t, x[0], durations, x_ends.T),
        fit_axis(t, y[0], durations, y_ends.T),
    ]
    zero = (0.0,) * (_DEGREE + 1)
    return Trajectory(
        tuple(
            PolyPiece(
                durations[k],
                tuple(float(v) for v in coefficients[0][k]),
                tuple(float(v) for v in coefficients[1][k]),
                zero,
                zero,
            )
            for k in range(pieces)
        )
    )


@dataclass(frozen=True, slots=True)
class FitError:
    """How far the pieces are from the curve at the same time (m), and how fast they fly."""

    max_m: float
    rms_m: float
    max_speed_m_s: float
    max_acceleration_m_s2: float


def fit_error(curve: Figure8, trajectory: Trajectory) -> FitError:
    """Max and RMS distance between the pieces and the curve, 1 ms apart."""
    t = np.arange(0.0, curve.period_s + _CHECK_STEP_S / 2, _CHECK_STEP_S)
    x, y = curve.derivatives(t)
    errors, speeds, accelerations = [], [], []
    for k, now in enumerate(t):
        point = trajectory.sample(float(now))
        px, py, pz = point.position
        errors.append(math.hypot(px - x[0, k], py - y[0, k], pz))
        speeds.append(math.hypot(*point.velocity))
        accelerations.append(math.hypot(*point.acceleration))
    values = np.array(errors)
    return FitError(
        float(values.max()),
        float(np.sqrt(np.mean(values * values))),
        max(speeds),
        max(accelerations),
    )


def main(argv: list[str] | None = None) -> int:
    """Fit, report the error, write the CSV."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--pieces", type=int, default=8, help="number of pieces (default 8)")
    parser.add_argument("--width", type=float, default=1.0, help="x extent in m (default 1.0)")
    parser.add_argument("--height", type=float, default=0.5, help="y extent in m (default 0.5)")
    parser.add_argument("--period", type=float, default=8.0, help="loop time in s (default 8)")
    parser.add_argument("--output", type=Path, default=DEFAULT_OUTPUT, help="CSV to write")
    args = parser.parse_args(argv)
    if args.pieces < 1 or not (args.width > 0 and args.height > 0 and args.period > 0):
        parser.error("--pieces must be >= 1 and --width, --height, --period > 0")
    curve = Figure8(args.width, args.height, args.period)
    trajectory = fit(curve, args.pieces)
    error = fit_error(curve, trajectory)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(format_trajectory_csv(trajectory), encoding="utf-8")
    print(
        f"figure-8 {curve.width_m:g} m x {curve.height_m:g} m, {curve.period_s:g} s, "
        f"{args.pieces} pieces of degree 7 -> {args.output}"
    )
    samples = round(curve.period_s / _CHECK_STEP_S) + 1
    print(
        f"fit error over {samples} samples: "
        f"max {error.max_m * 1000:.3f} mm, rms {error.rms_m * 1000:.3f} mm"
    )
    flown = fit_error(curve, plan_upload(trajectory, 0).flown)
    print(
        f"as uploaded (float32): max {flown.max_m * 1000:.3f} mm, rms {flown.rms_m * 1000:.3f} mm; "
        f"peak speed {error.max_speed_m_s:.2f} m/s, "
        f"peak acceleration {error.max_acceleration_m_s2:.2f} m/s^2"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
