"""The seed's cascaded ground loop for N vehicles at once: position → roll, pitch, yaw rate, thrust.

Per vehicle the station runs four PIDs at the mocap rate (seed.md "Architecture", Table 4.1):
X and Y position → tilt in degrees, Z → thrust counts added to ``hover_thrust``, yaw angle →
yaw-rate command. The firmware closes the attitude and rate loops (sim.md §2).

The output follows the argument convention of cflib's ``send_setpoint(roll, pitch, yawrate,
thrust)`` (sim.md §2.1): **+pitch accelerates +x (body forward), +roll accelerates −y, +yawrate
turns clockwise seen from above**. The wire encoder's pitch negation is not done here.

Heading: the X and Y PIDs run on *world-frame* errors and their outputs ("tilt toward world +x /
+y") are rotated into the vehicle's heading (its mocap yaw). For P and D at constant heading this
is the same as rotating the errors, but the integral — which learns a world-fixed bias such as a
draught from the air conditioning — and the derivative stay right while the vehicle yaws; a
rotated error would smear the integral across axes and differentiate the rotation itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from swarmctl.control import kernel
from swarmctl.control.pid import FloatArray, PidTerms

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.config.schema import GainProfile

__all__ = [
    "AXES",
    "DEFAULT_TILT_LIMIT_DEG",
    "DEFAULT_YAWRATE_LIMIT_DPS",
    "THRUST_MAX",
    "CascadeController",
    "ControlOutput",
]

#: PID channel order per vehicle in ``ControlOutput.terms`` (columns of the (N, 4) arrays).
AXES: tuple[str, str, str, str] = ("x", "y", "z", "yaw")

#: The RPYT commander caps thrust at 60000 (sim.md §2.1); more would only be thrown away.
THRUST_MAX = 60000

#: Tilt clamp when a profile's X/Y ``out_limit`` is 0: the onboard position controller's own
#: roll/pitch clamp (sim.md §2.6) — an unclamped ground loop could command a flip.
DEFAULT_TILT_LIMIT_DEG = 20.0

#: Yaw-rate clamp when the yaw ``out_limit`` is 0, so a large yaw step cannot spin the vehicle.
DEFAULT_YAWRATE_LIMIT_DPS = 180.0


@dataclass(frozen=True, slots=True, eq=False)
class ControlOutput:
    """One tick of commands for every vehicle, plus the PID terms for the flight log.

    ``roll``/``pitch`` are degrees, ``yawrate`` deg/s, ``thrust`` integer counts 0..60000, all of
    shape (N,). ``terms`` holds (N, 4) arrays in ``AXES`` order; X/Y terms are in world axes
    (tilt toward world +x / +y, before the heading rotation), Z terms in thrust counts (without
    the hover base), yaw terms in deg/s with the mocap sign (CCW positive, before the negation).

    All of them are views of ``packed``, the kernel's (N, ``kernel.OUT_COLS``) output: row
    ``i`` is vehicle ``i``'s roll, pitch, yaw rate, thrust (as a float), its P, I, D terms in
    flight-log order (x_p, x_i, x_d, y_p …) and its four channel outputs. The station reads
    that block with one ``tolist()``; the named views are built only when asked for.
    """

    packed: FloatArray

    @property
    def roll(self) -> FloatArray:
        """Roll command per vehicle, degrees."""
        return self.packed[:, kernel.OUT_ROLL]

    @property
    def pitch(self) -> FloatArray:
        """Pitch command per vehicle, degrees (+pitch accelerates +x)."""
        return self.packed[:, kernel.OUT_PITCH]

    @property
    def yawrate(self) -> FloatArray:
        """Yaw-rate command per vehicle, deg/s."""
        return self.packed[:, kernel.OUT_YAWRATE]

    @property
    def thrust(self) -> npt.NDArray[np.int64]:
        """Thrust command per vehicle, integer counts."""
        return self.packed[:, kernel.OUT_THRUST].astype(np.int64)

    @property
    def terms(self) -> PidTerms:
        """The P, I, D terms and clamped outputs, each (N, 4) in ``AXES`` order."""
        packed, start, end = self.packed, kernel.OUT_TERMS, kernel.OUT_OUTPUT
        return PidTerms(
            p=packed[:, start:end:3],
            i=packed[:, start + 1 : end : 3],
            d=packed[:, start + 2 : end : 3],
            output=packed[:, end : end + 4],
        )


class CascadeController:
    """X/Y/Z/yaw ground PIDs for N vehicles, each with the gains of its own ``GainProfile``.

    All four loops of all vehicles run in one compiled call (``kernel.cascade_step``) on
    arrays built here once, so a tick costs a few microseconds of call overhead plus well under
    a microsecond per vehicle. The PID arithmetic is ``VectorPid``'s (``pid.py``), channel by
    channel.
    """

    def __init__(self, profiles: Sequence[GainProfile]) -> None:
        if not profiles:
            raise ValueError("a CascadeController needs at least one vehicle")
        self.n = n = len(profiles)
        grid = [[p.xy, p.xy, p.z, p.yaw] for p in profiles]
        gains = np.zeros((kernel.GAIN_ROWS, n, 4))
        for v, row in enumerate(grid):
            for c, g in enumerate(row):
                if g.i_limit < 0 or g.out_limit < 0 or g.d_filter_hz < 0:
                    raise ValueError("i_limit, out_limit and d_filter_hz must not be negative")
                gains[kernel.KP, v, c] = g.kp
                gains[kernel.KI, v, c] = g.ki
                gains[kernel.KD, v, c] = g.kd
                gains[kernel.I_LIMIT, v, c] = g.i_limit
                # 0 means "no clamp".
                gains[kernel.OUT_LIMIT, v, c] = g.out_limit if g.out_limit > 0 else np.inf
                # RC time constant of the derivative filter; 0 makes the filter a pass-through.
                cutoff = g.d_filter_hz
                gains[kernel.D_TAU, v, c] = 1.0 / (2.0 * np.pi * cutoff) if cutoff > 0 else 0.0
            gains[kernel.WRAP_PERIOD, v, 3] = 360.0  # yaw errors live on a circle
            gains[kernel.WRAP_INVERSE, v, 3] = 1.0 / 360.0
        self._gains = gains
        limits = np.zeros((kernel.LIMIT_ROWS, n))
        for v, p in enumerate(profiles):
            limits[kernel.HOVER, v] = float(p.hover_thrust)
            tilt = p.xy.out_limit if p.xy.out_limit > 0 else DEFAULT_TILT_LIMIT_DEG
            rate = p.yaw.out_limit if p.yaw.out_limit > 0 else DEFAULT_YAWRATE_LIMIT_DPS
            limits[kernel.TILT_LIMIT, v] = tilt
            limits[kernel.YAWRATE_LIMIT, v] = rate
        self._limits = limits
        self._state = np.zeros((kernel.STATE_ROWS, n, 4))
        self._held = np.zeros((kernel.HELD_ROWS, n, 4))
        self._was_active = np.zeros(n, dtype=np.bool_)

    @property
    def hover_thrust(self) -> FloatArray:
        """The configured hover base per vehicle (a copy)."""
        hover: FloatArray = self._limits[kernel.HOVER].copy()
        return hover

    @property
    def z_trim(self) -> FloatArray:
        """The Z loop's integral term per vehicle: how far the learned hover is from the base."""
        return self._held[kernel.HELD_I, :, 2].copy()

    def reset(self, mask: npt.ArrayLike | None = None) -> None:
        """Forget the PID state of the vehicles where ``mask`` is true (all when None).

        A reset vehicle starts again with zero integrals and derivatives, and its next step
        does not differentiate against the errors from before the reset.
        """
        if mask is None:
            self._state[:] = 0.0
            self._held[:] = 0.0
            return
        selected = np.asarray(mask, dtype=bool).reshape(self.n)
        self._state[:, selected] = 0.0
        self._held[:, selected] = 0.0

    def step(
        self,
        positions: npt.ArrayLike,
        yaws_rad: npt.ArrayLike,
        setpoints: npt.ArrayLike,
        setpoint_yaws_deg: npt.ArrayLike,
        active: npt.ArrayLike,
        dt: npt.ArrayLike,
    ) -> ControlOutput:
        """Run one tick for every vehicle.

        Args:
            positions: (N, 3) measured positions, metres, world frame (z up).
            yaws_rad: (N,) mocap yaw, radians, counter-clockwise positive.
            setpoints: (N, 3) position setpoints, metres.
            setpoint_yaws_deg: (N,) yaw setpoints, degrees, counter-clockwise positive.
            active: (N,) bool; inactive vehicles (and any with a non-finite input) get an all-zero
                command and their PID state is reset, so they restart cleanly.
            dt: seconds since each vehicle's previous mocap sample, scalar or (N,); ``<= 0``
                means "no new sample" and repeats the vehicle's last command.

        Returns:
            The commands and PID terms of this tick.
        """
        n = self.n
        step_dt = np.asarray(dt, dtype=np.float64)
        step_dt = np.full(n, float(step_dt)) if step_dt.ndim == 0 else _vector(step_dt, n)
        inputs = np.empty((n, kernel.IN_COLS))
        inputs[:, kernel.IN_X : kernel.IN_Z + 1] = np.asarray(positions, dtype=np.float64).reshape(
            n, 3
        )
        inputs[:, kernel.IN_YAW] = _vector(yaws_rad, n)
        inputs[:, kernel.IN_SP_X : kernel.IN_SP_Z + 1] = np.asarray(
            setpoints, dtype=np.float64
        ).reshape(n, 3)
        inputs[:, kernel.IN_SP_YAW] = _vector(setpoint_yaws_deg, n)
        inputs[:, kernel.IN_ACTIVE] = np.asarray(active, dtype=np.bool_).reshape(n)
        inputs[:, kernel.IN_DT] = step_dt
        return self.step_packed(inputs)

    def step_packed(self, inputs: npt.ArrayLike) -> ControlOutput:
        """``step`` with every input in one block: what the station's tick calls.

        Args:
            inputs: (N, ``kernel.IN_COLS``) rows (or N × IN_COLS values, flat) of position,
                yaw (rad), position setpoint, yaw setpoint (deg), active (1.0/0.0) and dt,
                in the ``kernel.IN_*`` column order, meaning what ``step``'s arguments mean.

        Returns:
            The commands and PID terms of this tick.
        """
        n = self.n
        # One dtype and layout, so numba compiles (and caches) one version.
        block = np.asarray(inputs, dtype=np.float64).reshape(n, kernel.IN_COLS)
        if not block.flags.c_contiguous:
            block = np.ascontiguousarray(block)
        out = np.empty((n, kernel.OUT_COLS))
        kernel.cascade_step(self._gains, self._limits, self._state, self._held, self._was_active,
                            block, out)  # fmt: skip
        return ControlOutput(out)


def _vector(values: npt.ArrayLike, n: int) -> FloatArray:
    """``values`` as a contiguous float64 (N,) array (no copy when it already is one)."""
    return np.ascontiguousarray(values, dtype=np.float64).reshape(n)
