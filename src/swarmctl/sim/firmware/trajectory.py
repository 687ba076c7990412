"""Trajectories the high-level commander flies from the trajectory memory (FW planner, pptraj).

A poly4d trajectory is ``n`` pieces of 132 bytes: x, y, z and yaw each as 8 float32
coefficients of a degree-7 polynomial in the piece's own time, then the piece's duration
(float32, s). The planner evaluates the piece the time falls in; ``time_scale`` stretches the
trajectory (> 1 slower), ``reversed`` runs it from the end, and a relative start shifts it so
that it begins where the vehicle is (position; yaw too when asked). After the last piece the
setpoint stays at the end. Yaw is stored in radians.

The compressed format (pptraj_compressed.c) starts with x, y, z in mm and yaw in 1/10° as
int16, then pieces of a header byte (two bits per axis x, y, z, yaw: 0, 1, 3 or 7 control
points), a u16 duration in ms (0 ends the trajectory) and the control points as int16; each
axis is a Bézier curve from the end of the previous piece through its control points. The
firmware runs it only at time scale 1 and forwards. Pure.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

__all__ = ["PIECE_SIZE", "Piece", "TrajectoryRun", "parse_compressed", "parse_poly4d"]

PIECE_SIZE = 132
_PIECE = struct.Struct("<32ff")


@dataclass(frozen=True, slots=True)
class Piece:
    """One polynomial piece: coefficients per axis (x, y, z, yaw) and its duration."""

    coefficients: tuple[tuple[float, ...], ...]
    duration: float

    def at(self, t: float) -> tuple[float, float, float, float]:
        """x, y, z (m) and yaw (rad) at piece time ``t``."""
        values = []
        for axis in self.coefficients:
            value = 0.0
            for coefficient in reversed(axis):
                value = value * t + coefficient
            values.append(value)
        return values[0], values[1], values[2], values[3]


def parse_poly4d(memory: bytes, offset: int, n_pieces: int) -> tuple[Piece, ...] | None:
    """The ``n_pieces`` poly4d pieces at ``offset``; None when they do not fit or are not finite."""
    end = offset + n_pieces * PIECE_SIZE
    if n_pieces <= 0 or offset < 0 or end > len(memory):
        return None
    pieces = []
    for k in range(n_pieces):
        *coefficients, duration = _PIECE.unpack_from(memory, offset + k * PIECE_SIZE)
        if not all(math.isfinite(v) for v in (*coefficients, duration)) or duration < 0.0:
            return None
        axes = tuple(tuple(coefficients[8 * a : 8 * a + 8]) for a in range(4))
        pieces.append(Piece(axes, duration))
    return tuple(pieces)


_CONTROL_POINTS = (0, 1, 3, 7)
_SCALES = (1000.0, 1000.0, 1000.0, 10.0)  # mm; 1/10 degree


def _bezier_coefficients(points: list[float], duration: float) -> tuple[float, ...]:
    """Power-basis coefficients in piece time of the Bézier curve through ``points``."""
    n = len(points) - 1
    coefficients = []
    for k in range(n + 1):
        total = sum((-1) ** (k - i) * math.comb(k, i) * points[i] for i in range(k + 1))
        coefficients.append(math.comb(n, k) * total / duration**k)
    return tuple((coefficients + [0.0] * 8)[:8])


def parse_compressed(memory: bytes, offset: int) -> tuple[Piece, ...] | None:
    """The pieces of the compressed trajectory at ``offset``; None when it is malformed."""
    try:
        start = list(struct.unpack_from("<4h", memory, offset))
        end = [start[a] / _SCALES[a] for a in range(4)]
        end[3] = math.radians(end[3])
        cursor = offset + 8
        pieces = []
        while True:
            header, duration_ms = struct.unpack_from("<BH", memory, cursor)
            cursor += 3
            if duration_ms == 0:
                break
            duration = duration_ms / 1000.0
            axes = []
            for a in range(4):
                count = _CONTROL_POINTS[(header >> (2 * a)) & 0x03]
                raw = struct.unpack_from(f"<{count}h", memory, cursor)
                cursor += 2 * count
                scaled = [v / _SCALES[a] for v in raw]
                if a == 3:
                    scaled = [math.radians(v) for v in scaled]
                axes.append(_bezier_coefficients([end[a], *scaled], duration))
            piece = Piece(tuple(axes), duration)
            pieces.append(piece)
            end = list(piece.at(duration))
    except struct.error:
        return None
    return tuple(pieces) or None


def _evaluate(pieces: tuple[Piece, ...], t: float) -> tuple[float, float, float, float]:
    for piece in pieces:
        if t <= piece.duration:
            return piece.at(max(t, 0.0))
        t -= piece.duration
    last = pieces[-1]
    return last.at(last.duration)


@dataclass(frozen=True, slots=True)
class TrajectoryRun:
    """One start_trajectory: the pieces, when it began and how it is run."""

    pieces: tuple[Piece, ...]
    t0: float
    time_scale: float
    reversed: bool
    shift: tuple[float, float, float, float]
    landing: bool = False

    @classmethod
    def start(
        cls,
        pieces: tuple[Piece, ...],
        now: float,
        time_scale: float,
        *,
        reversed_: bool,
        origin: tuple[float, float, float, float] | None,
        relative_yaw: bool,
    ) -> TrajectoryRun:
        """Begin at ``now``; ``origin`` (x, y, z, yaw rad) makes the start relative to it."""
        run = cls(pieces, now, time_scale, reversed_, (0.0, 0.0, 0.0, 0.0))
        if origin is None:
            return run
        x, y, z, yaw = run.raw(0.0)
        dyaw = origin[3] - yaw if relative_yaw else 0.0
        return cls(
            pieces, now, time_scale, reversed_, (origin[0] - x, origin[1] - y, origin[2] - z, dyaw)
        )

    @property
    def duration(self) -> float:
        """Wall duration (s): the pieces' durations times the time scale."""
        return sum(piece.duration for piece in self.pieces) * self.time_scale

    def raw(self, elapsed: float) -> tuple[float, float, float, float]:
        """The unshifted point ``elapsed`` seconds after the start."""
        scale = self.time_scale if self.time_scale > 0.0 else 1.0
        t = min(max(elapsed, 0.0), self.duration) / scale
        total = sum(piece.duration for piece in self.pieces)
        return _evaluate(self.pieces, total - t if self.reversed else t)

    def at(self, t: float) -> tuple[tuple[float, float, float], float, bool]:
        """Position, yaw (deg) and whether the trajectory is over, at time ``t``."""
        x, y, z, yaw = self.raw(t - self.t0)
        dx, dy, dz, dyaw = self.shift
        return (x + dx, y + dy, z + dz), math.degrees(yaw + dyaw), t - self.t0 >= self.duration
