"""The firmware's PID step as lane code (pid.c), and the rows each PID keeps in the state.

Every PID of the onboard chain stores its integral at a state row ``r`` and its previous
measurement at ``r + 1``; :func:`pid_rows` also stores the P, I and D terms it just computed at
``TERMS + 3·(r − ATT_ROLL)/2``, which is what the firmware logs as ``pid_rate.roll_outP`` or
``posCtl.Xi``. Pure: no time, no IO.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from swarmctl.sim.jit import Lanes, jitable, select
from swarmctl.sim.state import ATT_ROLL, TERMS

if TYPE_CHECKING:
    from swarmctl.sim.state import FloatArray

__all__ = ["clamp", "gains", "pid", "pid_rows", "pid_terms", "reset_pid", "term_row", "wrap180"]


@jitable
def wrap180(angle: Lanes) -> Lanes:
    """Wrap degrees into [−180, 180)."""
    return angle - 360.0 * np.floor((angle + 180.0) / 360.0)


@jitable
def clamp(x: Lanes, low: Lanes, high: Lanes) -> Lanes:
    """Clamp every lane into [low, high]."""
    return np.minimum(np.maximum(x, low), high)


@jitable
def term_row(row: int) -> int:
    """Where the PID whose integral is at ``row`` keeps its P term (I and D follow)."""
    return TERMS + 3 * ((row - ATT_ROLL) // 2)


@jitable
def pid_terms(
    error: Lanes,
    delta: Lanes,
    integ: Lanes,
    kp: float,
    ki: float,
    kd: float,
    ilimit: float,
    dt: float,
) -> tuple[Lanes, Lanes, Lanes, Lanes]:
    """(P, I, D, new integral) of one step; ``delta`` is measured − previous measured.

    D acts on the measurement; the integral of the error is clamped to ±ilimit before ki.
    The output is ``(P + D) + I``, summed in that order as pid.c does.
    """
    integ = clamp(integ + error * dt, -ilimit, ilimit)
    return kp * error, ki * integ, -(kd * delta / dt), integ


@jitable
def pid(
    desired: Lanes,
    measured: Lanes,
    prev_measured: Lanes,
    integ: Lanes,
    kp: float,
    ki: float,
    kd: float,
    ilimit: float,
    dt: float,
) -> tuple[Lanes, Lanes]:
    """The firmware's PID step (sim.md §2.3): returns (output, new integral)."""
    p, i, d, integ = pid_terms(
        desired - measured, measured - prev_measured, integ, kp, ki, kd, ilimit, dt
    )
    return p + d + i, integ


@jitable
def pid_rows(
    s: FloatArray,
    ix: Lanes,
    row: int,
    desired: Lanes,
    measured: Lanes,
    terms: tuple[Lanes, Lanes, Lanes, Lanes],
    dt: Lanes,
    run: Lanes,
    angle: bool,
) -> Lanes:
    """The PID stored at ``row`` (integral) and ``row + 1`` (previous measurement), with
    ``terms`` = (kp, ki, kd, iLimit); ``angle`` wraps error and delta to ±180° (yaw). Lanes
    where ``run`` is false keep their state (the loop is off there)."""
    error, delta = desired - measured, measured - s[row + 1, ix]
    if angle:
        error, delta = wrap180(error), wrap180(delta)
    p, i, d, integ = pid_terms(error, delta, s[row, ix], *terms, dt)
    base = term_row(row)
    s[base, ix] = select(run, p, s[base, ix])
    s[base + 1, ix] = select(run, i, s[base + 1, ix])
    s[base + 2, ix] = select(run, d, s[base + 2, ix])
    s[row, ix] = select(run, integ, s[row, ix])
    s[row + 1, ix] = select(run, measured, s[row + 1, ix])
    return p + d + i


@jitable
def gains(p: FloatArray, ix: Lanes, kp_row: int) -> tuple[Lanes, Lanes, Lanes, Lanes]:
    """(kp, ki, kd, iLimit) of a loop whose four parameter rows start at ``kp_row``."""
    return p[kp_row, ix], p[kp_row + 1, ix], p[kp_row + 2, ix], p[kp_row + 3, ix]


@jitable
def reset_pid(s: FloatArray, ix: Lanes, row: int, measured: Lanes, where: Lanes) -> None:
    """pidReset: integral 0 and the previous measurement ``measured`` where ``where`` holds."""
    s[row, ix] = select(where, 0.0, s[row, ix])
    s[row + 1, ix] = select(where, measured, s[row + 1, ix])
