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

from swarmctl.control.pid import FloatArray, PidTerms, VectorPid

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

_DEG = 180.0 / np.pi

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
    """

    roll: FloatArray
    pitch: FloatArray
    yawrate: FloatArray
    thrust: npt.NDArray[np.int64]
    terms: PidTerms


class CascadeController:
    """X/Y/Z/yaw ground PIDs for N vehicles, each with the gains of its own ``GainProfile``.

    All four loops of all vehicles live in one ``VectorPid`` of shape (N, 4), so one tick costs
    the same number of numpy operations for 1 vehicle or 49.
    """

    def __init__(self, profiles: Sequence[GainProfile]) -> None:
        if not profiles:
            raise ValueError("a CascadeController needs at least one vehicle")
        self.n = len(profiles)
        self._pid = VectorPid(
            [[p.xy, p.xy, p.z, p.yaw] for p in profiles], wrap=[0.0, 0.0, 0.0, 360.0]
        )
        self._hover = np.array([float(p.hover_thrust) for p in profiles])
        self._tilt_limit = np.array(
            [p.xy.out_limit if p.xy.out_limit > 0 else DEFAULT_TILT_LIMIT_DEG for p in profiles]
        )
        self._yawrate_limit = np.array(
            [
                p.yaw.out_limit if p.yaw.out_limit > 0 else DEFAULT_YAWRATE_LIMIT_DPS
                for p in profiles
            ]
        )
        self._neg_tilt_limit = -self._tilt_limit
        self._neg_yawrate_limit = -self._yawrate_limit
        self._was_active = np.zeros(self.n, dtype=bool)

    @property
    def hover_thrust(self) -> FloatArray:
        """The configured hover base per vehicle (a copy)."""
        return self._hover.copy()

    @property
    def z_trim(self) -> FloatArray:
        """The Z loop's integral term per vehicle: how far the learned hover is from the base."""
        return self._pid.terms.i[:, 2].copy()

    def reset(self, mask: npt.ArrayLike | None = None) -> None:
        """Forget the PID state of the vehicles where ``mask`` is true (all when None)."""
        selected = None if mask is None else np.asarray(mask, dtype=bool)[:, None]
        self._pid.reset(selected)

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
        # Hot path (every tick, whole swarm): few numpy calls, no np.clip / np.broadcast_to.
        yaw = np.asarray(yaws_rad, dtype=np.float64).reshape(n)
        error = np.empty((n, 4))
        error[:, :3] = np.asarray(setpoints, dtype=np.float64).reshape(n, 3)
        error[:, :3] -= np.asarray(positions, dtype=np.float64).reshape(n, 3)
        yaw_error = np.asarray(setpoint_yaws_deg, dtype=np.float64).reshape(n) - yaw * _DEG
        error[:, 3] = (yaw_error + 180.0) % 360.0 - 180.0
        on = np.asarray(active, dtype=bool).reshape(n) & np.isfinite(error.sum(axis=1))
        all_on = bool(on.all())
        step_dt = np.asarray(dt, dtype=np.float64)
        if all_on:
            if step_dt.ndim == 1:
                step_dt = step_dt[:, None]
        else:
            newly_off = self._was_active & ~on
            if newly_off.any():
                self._pid.reset(newly_off[:, None])
            error[~on] = 0.0
            yaw = np.where(on, yaw, 0.0)
            step_dt = np.where(on, step_dt, 0.0)[:, None]
        self._was_active = on
        out = self._pid.step(error, step_dt)

        cos_yaw = np.cos(yaw)
        sin_yaw = np.sin(yaw)
        toward_x, toward_y = out[:, 0], out[:, 1]
        tilt, neg_tilt = self._tilt_limit, self._neg_tilt_limit
        pitch = np.minimum(np.maximum(toward_x * cos_yaw + toward_y * sin_yaw, neg_tilt), tilt)
        roll = np.minimum(np.maximum(toward_x * sin_yaw - toward_y * cos_yaw, neg_tilt), tilt)
        # A CCW (positive) yaw error needs a CCW turn, which is a negative yawrate (sim.md §2.1).
        yawrate = np.minimum(np.maximum(-out[:, 3], self._neg_yawrate_limit), self._yawrate_limit)
        thrust = np.rint(self._hover + out[:, 2])
        thrust = np.minimum(np.maximum(thrust, 0.0), float(THRUST_MAX)).astype(np.int64)

        terms = self._pid.terms
        if not all_on:
            mask = on[:, None]
            terms = PidTerms(
                p=np.where(mask, terms.p, 0.0),
                i=np.where(mask, terms.i, 0.0),
                d=np.where(mask, terms.d, 0.0),
                output=np.where(mask, terms.output, 0.0),
            )
            roll = np.where(on, roll, 0.0)
            pitch = np.where(on, pitch, 0.0)
            yawrate = np.where(on, yawrate, 0.0)
            thrust = np.where(on, thrust, 0)
        return ControlOutput(roll=roll, pitch=pitch, yawrate=yawrate, thrust=thrust, terms=terms)
