"""Trajectories the high-level commander reads from the trajectory memory (FW pptraj).

A poly4d trajectory is ``n`` pieces of 132 bytes (``swarmctl.flight.trajectory_memory``): x,
y, z and yaw each as 8 float32 coefficients of a degree-7 polynomial in the piece's own time,
then the piece's duration. The planner flies it with ``swarmctl.flight.trajectory.Playback``
(relative, reversed, time scale), the same code the station logs setpoints with. Yaw is
stored in radians.

The compressed format (pptraj_compressed.c) starts with x, y, z in mm and yaw in 1/10° as
int16, then pieces of a header byte (two bits per axis x, y, z, yaw: 0, 1, 3 or 7 control
points), a u16 duration in ms (0 ends the trajectory) and the control points as int16; each
axis is a Bézier curve from the end of the previous piece through its control points. The
firmware runs it only at time scale 1 and forwards. Pure.
"""

from __future__ import annotations

import math
import struct

from swarmctl.flight.trajectory import DEGREE, PolyPiece, Trajectory
from swarmctl.flight.trajectory_memory import PIECE_BYTES, decode_poly4d

__all__ = ["PIECE_SIZE", "parse_compressed", "parse_poly4d"]

PIECE_SIZE = PIECE_BYTES


def parse_poly4d(memory: bytes, offset: int, n_pieces: int) -> Trajectory | None:
    """The ``n_pieces`` poly4d pieces at ``offset``; None when they do not fit or are not finite."""
    return decode_poly4d(memory, offset, n_pieces)


_CONTROL_POINTS = (0, 1, 3, 7)
_SCALES = (1000.0, 1000.0, 1000.0, 10.0)  # mm; 1/10 degree


def _bezier_coefficients(points: list[float], duration: float) -> tuple[float, ...]:
    """Power-basis coefficients in piece time of the Bézier curve through ``points``."""
    n = len(points) - 1
    coefficients = []
    for k in range(n + 1):
        total = sum((-1) ** (k - i) * math.comb(k, i) * points[i] for i in range(k + 1))
        coefficients.append(math.comb(n, k) * total / duration**k)
    return tuple((coefficients + [0.0] * (DEGREE + 1))[: DEGREE + 1])


def parse_compressed(memory: bytes, offset: int) -> Trajectory | None:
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
            piece = PolyPiece(duration, *axes)
            pieces.append(piece)
            last = piece.end()
            end = [*last.position, last.yaw_rad]
    except struct.error:
        return None
    return Trajectory(tuple(pieces)) if pieces else None
