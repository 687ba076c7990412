"""The cascaded ground loop of every vehicle as one compiled kernel (numba), in place.

``CascadeController.step`` used to be ~60 NumPy calls; at about a microsecond each, whatever
the swarm size, that was most of a small swarm's tick (``tools/bench/bench_station.py``). This
kernel does the same arithmetic as scalar loops over vehicles and axes in one native call,
reading gains from preallocated arrays and updating the PID state arrays in place. It is the
Appendix A PID of ``pid.py`` (``VectorPid``, the NumPy reference that
``tests/control/test_kernel.py`` cross-checks it against) inside the cascade of
``controller.py``; see those modules for the why of each step.

Everything here is plain arithmetic on arrays, so this module stays as pure as the rest of
``control``; numba compiles it when this module is imported and caches the machine code
(``cache=True``) in ``NUMBA_CACHE_DIR``, which the command line points at the user's cache
(``cli.numba_cache``), keyed by this file's source, which holds the whole kernel.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, cast

import numba
import numpy as np

if TYPE_CHECKING:
    from collections.abc import Callable

__all__ = [
    "GAIN_ROWS",
    "HELD_ROWS",
    "IN_COLS",
    "LIMIT_ROWS",
    "OUT_COLS",
    "STATE_ROWS",
    "cascade_step",
]

#: Rows of the (GAIN_ROWS, N, 4) gain block, per channel.
KP, KI, KD, I_LIMIT, OUT_LIMIT, D_TAU, WRAP_PERIOD, WRAP_INVERSE = range(8)
GAIN_ROWS = 8
#: Rows of the (LIMIT_ROWS, N) per-vehicle block: hover base, tilt clamp, yaw-rate clamp.
HOVER, TILT_LIMIT, YAWRATE_LIMIT = range(3)
LIMIT_ROWS = 3
#: Rows of the (STATE_ROWS, N, 4) PID state block; PRIMED is 1.0 once a channel has a previous
#: error to differentiate against.
INTEG, PREV_ERROR, DERIV, PRIMED = range(4)
STATE_ROWS = 4
#: Rows of the (HELD_ROWS, N, 4) block of the last P, I, D terms and outputs (a channel with no
#: new sample repeats them).
HELD_P, HELD_I, HELD_D, HELD_OUT = range(4)
HELD_ROWS = 4
#: Columns of the (N, IN_COLS) input block, one row per vehicle: measured position (m) and
#: yaw (rad), position setpoint (m) and yaw setpoint (deg), active (1.0 or 0.0) and dt (s).
IN_X, IN_Y, IN_Z, IN_YAW, IN_SP_X, IN_SP_Y, IN_SP_Z, IN_SP_YAW, IN_ACTIVE, IN_DT = range(10)
IN_COLS = 10
#: Columns of the (N, OUT_COLS) output block: roll, pitch, yaw rate and thrust (a whole number
#: of counts), then P, I, D of each channel in ``AXES`` order (x_p, x_i, x_d, y_p, … the flight
#: log's column order), then each channel's clamped output.
OUT_ROLL, OUT_PITCH, OUT_YAWRATE, OUT_THRUST = range(4)
OUT_TERMS = 4
OUT_OUTPUT = OUT_TERMS + 12
OUT_COLS = OUT_OUTPUT + 4

_DEG = 180.0 / math.pi
_THRUST_MAX = 60000.0


def _cascade_step(
    gains: Any,
    limits: Any,
    state: Any,
    held: Any,
    was_active: Any,
    inputs: Any,
    out: Any,
) -> None:
    """One tick of every vehicle, from the rows of ``inputs`` into the rows of ``out`` (all
    zero for inactive vehicles).

    One block in and one out, rather than an array per quantity: the caller builds the input
    from one flat list and reads the output with one ``tolist()``, and each NumPy conversion
    costs about a microsecond whatever the swarm size (``tools/bench/bench_station.py``).
    """
    n = inputs.shape[0]
    error = np.empty(4)
    for v in range(n):
        row = inputs[v]
        yaw = row[IN_YAW]
        for axis in range(3):
            error[axis] = row[IN_SP_X + axis] - row[IN_X + axis]
        yaw_error = row[IN_SP_YAW] - yaw * _DEG
        error[3] = (yaw_error + 180.0) % 360.0 - 180.0
        on = row[IN_ACTIVE] != 0.0 and math.isfinite(error[0] + error[1] + error[2] + error[3])
        result = out[v]
        if not on:
            if was_active[v]:  # restart cleanly when it becomes active again
                for c in range(4):
                    for r in range(STATE_ROWS):
                        state[r, v, c] = 0.0
                    for r in range(HELD_ROWS):
                        held[r, v, c] = 0.0
            was_active[v] = False
            for k in range(OUT_COLS):
                result[k] = 0.0
            continue
        was_active[v] = True
        step_dt = row[IN_DT]
        if step_dt > 0.0:
            for c in range(4):
                e = error[c]
                integ = state[INTEG, v, c] + e * step_dt
                integ = min(max(integ, -gains[I_LIMIT, v, c]), gains[I_LIMIT, v, c])
                delta = e - state[PREV_ERROR, v, c]
                period = gains[WRAP_PERIOD, v, c]
                if period > 0.0:
                    delta = delta - period * np.rint(delta * gains[WRAP_INVERSE, v, c])
                deriv = 0.0
                if state[PRIMED, v, c] != 0.0:
                    alpha = step_dt / (step_dt + gains[D_TAU, v, c])
                    old = state[DERIV, v, c]
                    deriv = old + alpha * (delta / step_dt - old)
                p = gains[KP, v, c] * e
                i = gains[KI, v, c] * integ
                d = gains[KD, v, c] * deriv
                limit = gains[OUT_LIMIT, v, c]
                state[INTEG, v, c] = integ
                state[PREV_ERROR, v, c] = e
                state[DERIV, v, c] = deriv
                state[PRIMED, v, c] = 1.0
                held[HELD_P, v, c] = p
                held[HELD_I, v, c] = i
                held[HELD_D, v, c] = d
                held[HELD_OUT, v, c] = min(max(p + i + d, -limit), limit)
        for c in range(4):
            result[OUT_TERMS + 3 * c] = held[HELD_P, v, c]
            result[OUT_TERMS + 3 * c + 1] = held[HELD_I, v, c]
            result[OUT_TERMS + 3 * c + 2] = held[HELD_D, v, c]
            result[OUT_OUTPUT + c] = held[HELD_OUT, v, c]
        toward_x, toward_y = held[HELD_OUT, v, 0], held[HELD_OUT, v, 1]
        cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
        tilt = limits[TILT_LIMIT, v]
        result[OUT_PITCH] = min(max(toward_x * cos_yaw + toward_y * sin_yaw, -tilt), tilt)
        result[OUT_ROLL] = min(max(toward_x * sin_yaw - toward_y * cos_yaw, -tilt), tilt)
        # A CCW (positive) yaw error needs a CCW turn, a negative yawrate (sim.md §2.1).
        rate = limits[YAWRATE_LIMIT, v]
        result[OUT_YAWRATE] = min(max(-held[HELD_OUT, v, 3], -rate), rate)
        counts = np.rint(limits[HOVER, v] + held[HELD_OUT, v, 2])
        result[OUT_THRUST] = min(max(counts, 0.0), _THRUST_MAX)


#: The one signature: C-contiguous float64 blocks and bool flags (``CascadeController`` makes
#: every argument so). Compiling for it eagerly, at import, keeps numba's first-call compile
#: (about a second with a cold cache) out of the station's first control tick.
_SIGNATURE = (
    "void(f8[:, :, ::1], f8[:, ::1], f8[:, :, ::1], f8[:, :, ::1], b1[::1], f8[:, ::1], f8[:, ::1])"
)

#: ``cascade_step(gains, limits, state, held, was_active, inputs, out)``.
cascade_step = cast("Callable[..., None]", numba.njit(_SIGNATURE, cache=True)(_cascade_step))
