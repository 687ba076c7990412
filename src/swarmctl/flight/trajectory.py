"""Piecewise-polynomial trajectories as the Crazyflie's high-level commander flies them (pure).

A trajectory is a sequence of pieces; each piece has a duration and four degree-7 polynomials
(x, y, z in metres, yaw in **radians**, as the firmware stores them) in the piece's own time,
coefficients in ascending powers. This is the poly4d format of the firmware's pptraj.c and of
the CSV files Crazyswarm2 users write (``Duration,x^0,…,x^7,y^0,…,yaw^7``, one row per piece;
docs/trajectories.md).

:class:`Playback` is one ``start_trajectory``: the firmware's semantics for relative starts,
reversed runs and time scale (pptraj.c ``piecewise_eval`` / ``piecewise_eval_reversed``,
planner.c ``plan_start_trajectory``):

- ``time_scale`` stretches time (2 = half speed): piece ``k`` lasts ``duration × scale`` and
  is evaluated at ``t / scale``, so velocities shrink by the scale;
- ``reversed`` runs from the end: the last piece first, each piece backwards in time;
- a relative start shifts the position (and, when asked, the yaw by the shortest signed angle)
  so the first setpoint is where the vehicle is;
- after the end, the setpoint stays at the end point with zero velocity.

The station logs what the vehicle's planner commands from this module and the simulated
firmware flies the same code, so the two cannot drift. Parsing is plain string splitting: the
``csv`` module has one importer (design.md lesson 2), and this format needs none of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from swarmctl.errors import ConfigError

if TYPE_CHECKING:
    from swarmctl.model import Vec3

__all__ = [
    "CSV_HEADER",
    "DEGREE",
    "Playback",
    "PolyPiece",
    "Trajectory",
    "TrajectoryPoint",
    "format_trajectory_csv",
    "parse_trajectory_csv",
    "shortest_angle_rad",
    "wrap_pi",
]

#: Degree of every polynomial (8 coefficients).
DEGREE = 7
_AXES = ("x", "y", "z", "yaw")
#: The Crazyswarm2 / uav_trajectories header.
CSV_HEADER = ",".join(
    ["Duration", *(f"{axis}^{power}" for axis in _AXES for power in range(DEGREE + 1))]
)
_COLUMNS = CSV_HEADER.split(",")
_ZERO: Vec3 = (0.0, 0.0, 0.0)
#: Gravity the firmware uses for the thrust direction of a setpoint (pptraj.c GRAV).
GRAVITY = 9.81


def wrap_pi(angle: float) -> float:
    """``angle`` in [-π, π) (the firmware's ``normalize_radians``)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def shortest_angle_rad(start: float, goal: float) -> float:
    """The signed turn of at most π from ``start`` to ``goal`` (``shortest_signed_angle``)."""
    return wrap_pi(goal - start)


def _horner(coefficients: tuple[float, ...], t: float) -> float:
    value = 0.0
    for coefficient in reversed(coefficients):
        value = value * t + coefficient
    return value


def _derivative(coefficients: tuple[float, ...]) -> tuple[float, ...]:
    return tuple(k * c for k, c in enumerate(coefficients) if k > 0)


@dataclass(frozen=True, slots=True)
class TrajectoryPoint:
    """Where a trajectory is at one time, with the derivatives a position controller uses."""

    position: Vec3
    velocity: Vec3
    acceleration: Vec3
    yaw_rad: float
    yaw_rate_rad_s: float

    @property
    def yaw_deg(self) -> float:
        """Yaw in degrees, as the firmware's setpoint and the log carry it."""
        return math.degrees(self.yaw_rad)

    def at_rest(self) -> TrajectoryPoint:
        """The same point with every derivative zero (a trajectory's end, held)."""
        return TrajectoryPoint(self.position, _ZERO, _ZERO, self.yaw_rad, 0.0)


@dataclass(frozen=True, slots=True)
class PolyPiece:
    """One piece: its duration (s) and 8 coefficients (ascending powers) per axis."""

    duration_s: float
    x: tuple[float, ...]
    y: tuple[float, ...]
    z: tuple[float, ...]
    yaw: tuple[float, ...]
    _derivatives: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...] = field(
        init=False, repr=False, compare=False
    )
    """Per axis, the first and second derivative's coefficients: worked out once, because an
    onboard flight samples every vehicle's planner each tick (``bench_station.py`` (a))."""

    def __post_init__(self) -> None:
        for axis in _AXES:
            if len(getattr(self, axis)) != DEGREE + 1:
                raise ValueError(f"piece {axis}: expected {DEGREE + 1} coefficients")
        derivatives = []
        for coefficients in self.axes:
            first = _derivative(coefficients)
            derivatives.append((first, _derivative(first)))
        object.__setattr__(self, "_derivatives", tuple(derivatives))

    @property
    def axes(self) -> tuple[tuple[float, ...], ...]:
        """The four polynomials in firmware order: x, y, z, yaw."""
        return (self.x, self.y, self.z, self.yaw)

    def sample(self, t: float, time_scale: float = 1.0, sign: float = 1.0) -> TrajectoryPoint:
        """The point at wall time ``t`` into the piece stretched by ``time_scale``.

        ``sign`` -1 evaluates the piece mirrored in time (its polynomials reflected), as a
        reversed run does: the caller passes a negative ``t`` from the piece's end.
        """
        u = sign * t / time_scale
        values = []
        for axis, (first, second) in zip(self.axes, self._derivatives, strict=True):
            values.append(
                (
                    _horner(axis, u),
                    sign * _horner(first, u) / time_scale,
                    _horner(second, u) / (time_scale * time_scale),
                )
            )
        (px, vx, ax), (py, vy, ay), (pz, vz, az), (yaw, yaw_rate, _) = values
        return TrajectoryPoint((px, py, pz), (vx, vy, vz), (ax, ay, az), yaw, yaw_rate)

    def end(self) -> TrajectoryPoint:
        """The point at the end of the piece."""
        return self.sample(self.duration_s)


@dataclass(frozen=True, slots=True)
class Trajectory:
    """A piecewise-polynomial trajectory (at least one piece), in its own time from 0."""

    pieces: tuple[PolyPiece, ...]
    _rests: tuple[TrajectoryPoint, TrajectoryPoint] = field(init=False, repr=False, compare=False)
    """Where a run rests before its start and after its end, forward (the last piece's end)
    and reversed (the first piece's start): a hovering vehicle's planner is sampled there
    every tick."""

    def __post_init__(self) -> None:
        if not self.pieces:
            raise ValueError("a trajectory needs at least one piece")
        rests = (self.pieces[-1].end().at_rest(), self.pieces[0].sample(0.0).at_rest())
        object.__setattr__(self, "_rests", rests)

    @property
    def duration_s(self) -> float:
        """The sum of the pieces' durations."""
        return sum(piece.duration_s for piece in self.pieces)

    def sample(
        self, t: float, time_scale: float = 1.0, *, reversed_: bool = False
    ) -> TrajectoryPoint:
        """The point at wall time ``t`` of a run at ``time_scale`` (FW ``piecewise_eval``).

        A time on a join belongs to the earlier piece; before 0 the run is at its start; after
        the end it stays at the end point, at rest.
        """
        t = max(t, 0.0)
        order = reversed(self.pieces) if reversed_ else iter(self.pieces)
        for piece in order:
            length = piece.duration_s * time_scale
            if t <= length:
                if reversed_:
                    return piece.sample(t - length, time_scale, sign=-1.0)
                return piece.sample(t, time_scale)
            t -= length
        return self._rests[1] if reversed_ else self._rests[0]

    def evaluate(self, t: float) -> tuple[Vec3, float]:
        """Position (m) and yaw (rad) at trajectory time ``t``."""
        point = self.sample(t)
        return point.position, point.yaw_rad

    def velocity(self, t: float) -> Vec3:
        """Velocity (m/s) at trajectory time ``t`` (zero after the end)."""
        return self.sample(t).velocity


@dataclass(frozen=True, slots=True)
class Playback:
    """One run of a trajectory: when it began and how (see the module docstring).

    ``shift`` is added to every position and ``yaw_shift_rad`` to every yaw; :meth:`start`
    computes them from the vehicle's position and yaw for a relative start.
    """

    trajectory: Trajectory
    start_s: float
    time_scale: float = 1.0
    reversed: bool = False
    shift: Vec3 = _ZERO
    yaw_shift_rad: float = 0.0
    landing: bool = False
    """True for a landing segment: the planner stops once it is finished (``hl_planner``)."""
    _rest: tuple[float, TrajectoryPoint] = field(init=False, repr=False, compare=False)
    """A time into the run safely past its end, and the point it rests at from then on: a
    hovering vehicle's planner is sampled there every tick (``bench_station.py`` (a))."""

    def __post_init__(self) -> None:
        if not self.time_scale > 0.0:
            raise ValueError(f"time scale must be > 0, got {self.time_scale}")
        # Past the end by more than rounding, so that sampling there cannot land on the
        # last piece (``Trajectory.sample`` walks the pieces one subtraction at a time).
        after = self.duration_s * (1.0 + 1e-9) + 1e-9
        rest = self.trajectory.sample(after, self.time_scale, reversed_=self.reversed)
        object.__setattr__(self, "_rest", (after, self._shifted(rest)))

    @classmethod
    def start(
        cls,
        trajectory: Trajectory,
        now: float,
        *,
        time_scale: float = 1.0,
        reversed_: bool = False,
        relative_to: Vec3 | None = None,
        relative_yaw_to: float | None = None,
    ) -> Playback:
        """Begin at ``now``; ``relative_to`` (and ``relative_yaw_to``, rad) make it relative.

        As the firmware: the shift moves the run's first point (the last piece's end when
        reversed) onto ``relative_to``; the yaw shift is the shortest turn from the first
        point's yaw to ``relative_yaw_to``, and applies only with a relative position.
        """
        run = cls(trajectory, now, time_scale, reversed_)
        if relative_to is None:
            return run
        first = trajectory.sample(0.0, time_scale, reversed_=reversed_)
        shift = (
            relative_to[0] - first.position[0],
            relative_to[1] - first.position[1],
            relative_to[2] - first.position[2],
        )
        yaw_shift = 0.0
        if relative_yaw_to is not None:
            yaw_shift = shortest_angle_rad(wrap_pi(first.yaw_rad), wrap_pi(relative_yaw_to))
        return cls(trajectory, now, time_scale, reversed_, shift, yaw_shift)

    @property
    def duration_s(self) -> float:
        """Wall duration: the trajectory's duration times the time scale."""
        return self.trajectory.duration_s * self.time_scale

    @property
    def end_s(self) -> float:
        """When the run is finished."""
        return self.start_s + self.duration_s

    def sample(self, now: float) -> TrajectoryPoint:
        """The commanded point at ``now`` (shifted; at rest after the end)."""
        t = now - self.start_s
        after, rest = self._rest
        if t > after:
            return rest
        return self._shifted(self.trajectory.sample(t, self.time_scale, reversed_=self.reversed))

    def _shifted(self, point: TrajectoryPoint) -> TrajectoryPoint:
        dx, dy, dz = self.shift
        x, y, z = point.position
        return TrajectoryPoint(
            (x + dx, y + dy, z + dz),
            point.velocity,
            point.acceleration,
            point.yaw_rad + self.yaw_shift_rad,
            point.yaw_rate_rad_s,
        )

    def setpoint(self, now: float) -> tuple[Vec3, float]:
        """Position (m) and yaw (rad) commanded at ``now``."""
        point = self.sample(now)
        return point.position, point.yaw_rad

    def finished(self, now: float) -> bool:
        """True from the end on (FW ``piecewise_is_finished``)."""
        return now - self.start_s >= self.duration_s


# ------------------------------------------------------------------------------------- CSV


def parse_trajectory_csv(text: str, source: str) -> Trajectory:
    """The trajectory of a Crazyswarm2-style CSV (header optional; blank lines skipped).

    Raises:
        ConfigError: one line naming ``source:line`` (and the column) for a wrong header, a row
            with the wrong number of cells, a cell that is not a finite number, a duration that
            is not positive, or a file without pieces.
    """
    pieces: list[PolyPiece] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        cells = [cell.strip() for cell in line.split(",")]
        if not pieces and not _is_number(cells[0]):
            _check_header(cells, source, number)
            continue
        if len(cells) != len(_COLUMNS):
            raise ConfigError(
                f"{source}:{number}: expected {len(_COLUMNS)} cells (Duration and 8 "
                f"coefficients for each of x, y, z, yaw), got {len(cells)}"
            )
        values = [
            _number(cell, source, number, column)
            for cell, column in zip(cells, _COLUMNS, strict=True)
        ]
        if not values[0] > 0.0:
            raise ConfigError(f"{source}:{number}: column Duration: must be > 0, got {cells[0]}")
        axes = [tuple(values[1 + 8 * a : 9 + 8 * a]) for a in range(4)]
        pieces.append(PolyPiece(values[0], *axes))
    if not pieces:
        raise ConfigError(f"{source}: no trajectory pieces (expected one row per piece)")
    return Trajectory(tuple(pieces))


def format_trajectory_csv(trajectory: Trajectory, digits: int = 9) -> str:
    """The CSV text of ``trajectory``, header first, ``\\n`` line ends; ``digits`` significant."""
    lines = [CSV_HEADER]
    for piece in trajectory.pieces:
        values = [piece.duration_s, *(c for axis in piece.axes for c in axis)]
        lines.append(",".join(_format(value, digits) for value in values))
    return "\n".join(lines) + "\n"


def _format(value: float, digits: int) -> str:
    text = f"{value:.{digits}g}"
    return "0" if float(text) == 0.0 else text


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _check_header(cells: list[str], source: str, number: int) -> None:
    if len(cells) != len(_COLUMNS):
        raise ConfigError(
            f"{source}:{number}: the header has {len(cells)} columns, expected {len(_COLUMNS)} "
            f"({_COLUMNS[0]},{_COLUMNS[1]},…,{_COLUMNS[-1]})"
        )
    for found, expected in zip(cells, _COLUMNS, strict=True):
        if found.lower() != expected.lower():
            raise ConfigError(
                f"{source}:{number}: column {expected}: the header says {found!r}, "
                f"expected {expected!r}"
            )


def _number(cell: str, source: str, number: int, column: str) -> float:
    try:
        value = float(cell)
    except ValueError:
        raise ConfigError(f"{source}:{number}: column {column}: {cell!r} is not a number") from None
    if not math.isfinite(value):
        raise ConfigError(f"{source}:{number}: column {column}: {cell!r} is not finite")
    return value
