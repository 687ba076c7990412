"""The Kalman filter's covariance, as the firmware's ``kalman.var*`` logs show it.

The simulated position estimate itself comes from ``sim.estimator``; this model gives what a
client watches to know the estimate has converged (cflib's ``reset_estimator`` waits until
``kalman.varPX/PY/PZ`` each spread by less than 0.001 over ten samples). It follows
kalman_core.c's bookkeeping per axis, for position and velocity, plus the three attitude
errors:

- reset (``kalman.resetEstimation``, boot): position σ 100 m in x/y and 1 m in z, velocity
  σ 0.01 m/s, attitude σ 0.01 rad; covariances are held within [1e-6, 100];
- prediction at 100 Hz: the position variance takes the velocity's through ``p += v·dt``,
  and the process noise is added as the firmware does: velocity (pNAcc·dt + pNVel)², position
  (pNAcc·dt² + pNVel·dt + pNPos)², attitude (mNGyro·dt + pNAtt)²;
- an extpos sample is a scalar update of each position axis with σ = ``locSrv.extPosStdDev``;
  an extpose also updates the attitude errors with σ = ``locSrv.extQuatStdDev``.

A Flow deck adds velocity updates of x and y and height updates of z. So the variances fall
while measurements arrive and grow when they stop. Pure: ``now`` is an
argument.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Callable

__all__ = ["KalmanCovariance"]

PREDICT_DT = 0.01
MAX_COVARIANCE = 100.0
MIN_COVARIANCE = 1e-6


def _bound(value: float) -> float:
    return min(max(value, MIN_COVARIANCE), MAX_COVARIANCE)


class _Axis:
    """Position/velocity covariance [[pp, pv], [pv, vv]] of one axis."""

    __slots__ = ("pp", "pv", "vv")

    def __init__(self, position_sigma: float) -> None:
        self.pp = _bound(position_sigma**2)
        self.pv = 0.0
        self.vv = _bound(0.01**2)

    def predict(self, acc_noise: float, vel_noise: float, pos_noise: float) -> None:
        dt = PREDICT_DT
        pp = self.pp + 2.0 * dt * self.pv + dt * dt * self.vv
        pv = self.pv + dt * self.vv
        pp += (acc_noise * dt * dt + vel_noise * dt + pos_noise) ** 2
        vv = self.vv + (acc_noise * dt + vel_noise) ** 2
        self.pp, self.pv, self.vv = _bound(pp), pv, _bound(vv)

    def velocity_update(self, sigma: float) -> None:
        gain_den = self.vv + sigma * sigma
        pp = self.pp - self.pv * self.pv / gain_den
        pv = self.pv - self.pv * self.vv / gain_den
        vv = self.vv - self.vv * self.vv / gain_den
        self.pp, self.pv, self.vv = _bound(pp), pv, _bound(vv)

    def update(self, sigma: float) -> None:
        gain_den = self.pp + sigma * sigma
        k_p, k_v = self.pp / gain_den, self.pv / gain_den
        pp = (1.0 - k_p) * self.pp
        pv = (1.0 - k_p) * self.pv
        vv = self.vv - k_v * self.pv
        self.pp, self.pv, self.vv = _bound(pp), pv, _bound(vv)


class KalmanCovariance:
    """One vehicle's Kalman covariance (module docstring); ``param`` reads a parameter."""

    def __init__(self, param: Callable[[str], float], now: float) -> None:
        self._param = param
        self._axes = (_Axis(100.0), _Axis(100.0), _Axis(1.0))
        self._attitude = [0.01**2] * 3
        self._next = now

    def reset(self, now: float) -> None:
        """kalman.resetEstimation: back to the initial uncertainty."""
        self._axes = (_Axis(100.0), _Axis(100.0), _Axis(1.0))
        self._attitude = [0.01**2] * 3
        self._next = now

    def advance(self, now: float) -> None:
        """Run the 100 Hz predictions due up to ``now``."""
        if self._next > now:
            return
        steps = math.floor((now - self._next) / PREDICT_DT + 1e-9) + 1
        acc_xy, acc_z = self._param("kalman.pNAcc_xy"), self._param("kalman.pNAcc_z")
        vel, pos, att = (self._param(f"kalman.{n}") for n in ("pNVel", "pNPos", "pNAtt"))
        gyro_rp, gyro_yaw = self._param("kalman.mNGyro_rollpitch"), self._param("kalman.mNGyro_yaw")
        for _ in range(steps):
            for axis, acc in zip(self._axes, (acc_xy, acc_xy, acc_z), strict=True):
                axis.predict(acc, vel, pos)
            for k, gyro in enumerate((gyro_rp, gyro_rp, gyro_yaw)):
                self._attitude[k] = _bound(self._attitude[k] + (gyro * PREDICT_DT + att) ** 2)
        self._next += steps * PREDICT_DT

    def external_position(self, now: float) -> None:
        """An extpos sample arrived at ``now``."""
        self.advance(now)
        sigma = self._param("locSrv.extPosStdDev")
        for axis in self._axes:
            axis.update(sigma)

    def velocity_update(self, sigma: float, now: float) -> None:
        """A flow measurement of the horizontal velocity (σ m/s) at ``now``."""
        self.advance(now)
        for axis in self._axes[:2]:
            axis.velocity_update(sigma)

    def height_update(self, sigma: float, now: float) -> None:
        """A range measurement of the height (σ m) at ``now``."""
        self.advance(now)
        self._axes[2].update(sigma)

    def external_pose(self, now: float) -> None:
        """An extpose sample (position and attitude) arrived at ``now``."""
        self.external_position(now)
        r = self._param("locSrv.extQuatStdDev") ** 2
        self._attitude = [_bound(v * r / (v + r)) for v in self._attitude]

    def variance(self, name: str, now: float) -> float:
        """``varX`` … ``varZ``, ``varPX`` … ``varPZ``, ``varD0`` … ``varD2`` at ``now``."""
        self.advance(now)
        if name.startswith("varD"):
            return self._attitude[int(name[-1])]
        axis = self._axes["XYZ".index(name[-1])]
        return axis.vv if name.startswith("varP") else axis.pp
