"""A PID controller vectorised over many vehicles (and axes), in the seed's Appendix A form.

Every channel (one vehicle's one axis) has its own gains and its own state arrays, so the seed's
first multi-radio bug — two controllers sharing one ``PidObject`` struct (seed.md, §4.5.2) — is
impossible by construction: there is no shared struct, only rows of arrays.

``CascadeController`` runs this same arithmetic compiled, channel by channel (``kernel.py``): at
about a microsecond per NumPy call the array form cost most of a small swarm's tick. This class
stays the plain statement of the PID, and ``tests/control/test_kernel.py`` checks the kernel
against it.

Per channel and step (seed.md "PID form"):

- ``e = desired − measured`` (the caller forms the error, so yaw can wrap it first);
- ``integ += e·dt``, clamped to ``±i_limit`` (anti-windup);
- the derivative is taken on the error, ``(e − e_prev)/dt``, then passed through a first-order
  low-pass with cut-off ``d_filter_hz``. ``0`` keeps the raw difference, as the seed did; raw
  100 Hz differences turn 0.5 mm of mocap noise into ≈1.7° of tilt (sim.md §4), which is why
  profiles should set a cut-off;
- ``out = kp·e + ki·integ + kd·deriv``, clamped to ``±out_limit`` (0 = no clamp).

``dt`` is the real time between the two mocap samples, per channel — the seed's lesson from the
VRPN backlog (seed.md "Mocap findings"): a late sample must not be differentiated as if 10 ms had
passed. A channel whose ``dt`` is not positive (no new sample this tick) keeps its state and
repeats its last output. The first step after a reset has no previous error, so its derivative
is zero instead of a kick of ``kd·e/dt``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TypeAlias

import numpy as np
import numpy.typing as npt

from swarmctl.config.schema import PidGains

__all__ = ["FloatArray", "PidTerms", "VectorPid"]

FloatArray: TypeAlias = npt.NDArray[np.float64]

GainsGrid: TypeAlias = Sequence[PidGains] | Sequence[Sequence[PidGains]]


@dataclass(frozen=True, slots=True, eq=False)
class PidTerms:
    """The P, I and D contributions and the clamped output of one step, for logging.

    Arrays have the controller's channel shape; they are fresh arrays that the PID never writes
    to again, so a recorder may keep them.
    """

    p: FloatArray
    i: FloatArray
    d: FloatArray
    output: FloatArray


def _gain_array(grid: npt.NDArray[np.object_], name: str) -> FloatArray:
    """One field of every ``PidGains`` in an object grid, as a float array of the same shape."""
    flat = [float(getattr(gains, name)) for gains in grid.ravel()]
    return np.asarray(flat, dtype=np.float64).reshape(grid.shape)


def _object_grid(gains: GainsGrid) -> npt.NDArray[np.object_]:
    """Arrange ``PidGains`` (flat, or nested one level) into an object array of that shape."""
    items: list[PidGains | Sequence[PidGains]] = list(gains)
    if all(isinstance(item, PidGains) for item in items):
        flat = np.empty(len(items), dtype=object)
        for index, item in enumerate(items):
            flat[index] = item
        return flat
    rows = [list(item) for item in items if not isinstance(item, PidGains)]
    if len(rows) != len(items):
        raise ValueError("gains must be all PidGains or all sequences of PidGains")
    widths = sorted({len(row) for row in rows})
    if len(widths) != 1:
        raise ValueError(f"every row of gains must have the same length, got {widths}")
    grid = np.empty((len(rows), widths[0]), dtype=object)
    for index, row in enumerate(rows):
        for column, item in enumerate(row):
            if not isinstance(item, PidGains):
                raise ValueError(f"gains[{index}][{column}] is {type(item).__name__}, not PidGains")
            grid[index, column] = item
    return grid


class VectorPid:
    """Appendix A PIDs for a whole array of channels, each with its own gains and state.

    Args:
        gains: one ``PidGains`` per channel — a sequence (shape ``(N,)``) or a sequence of
            equal-length sequences (shape ``(N, K)``, e.g. K axes per vehicle).
        wrap: optional period per channel (broadcast to the channel shape) for errors that live
            on a circle, e.g. 360 for yaw in degrees: the error difference is wrapped into
            ``±period/2`` so crossing ±180° does not look like a 360° jump. 0 = no wrap.

    Raises:
        ValueError: for an empty or ragged gain grid or negative limits.
    """

    def __init__(self, gains: GainsGrid, *, wrap: float | Sequence[float] = 0.0) -> None:
        grid = _object_grid(gains)
        if grid.size == 0:
            raise ValueError("a VectorPid needs at least one channel")
        self.shape: tuple[int, ...] = grid.shape
        self._kp = _gain_array(grid, "kp")
        self._ki = _gain_array(grid, "ki")
        self._kd = _gain_array(grid, "kd")
        i_limit = _gain_array(grid, "i_limit")
        out_limit = _gain_array(grid, "out_limit")
        cutoff_hz = _gain_array(grid, "d_filter_hz")
        if (i_limit < 0).any() or (out_limit < 0).any() or (cutoff_hz < 0).any():
            raise ValueError("i_limit, out_limit and d_filter_hz must not be negative")
        self._i_limit = i_limit
        self._neg_i_limit = -i_limit
        # 0 means "no clamp": an infinite limit lets one min/max pair serve every channel.
        self._out_limit = np.where(out_limit > 0, out_limit, np.inf)
        self._neg_out_limit = -self._out_limit
        # RC time constant of the derivative filter; 0 makes the filter a pass-through.
        safe_cutoff = np.where(cutoff_hz > 0, cutoff_hz, 1.0)
        self._d_tau = np.where(cutoff_hz > 0, 1.0 / (2.0 * np.pi * safe_cutoff), 0.0)
        period = np.broadcast_to(np.asarray(wrap, dtype=np.float64), self.shape).copy()
        self._wraps = bool((period > 0).any())
        # delta − period·round(delta/period) wraps; a zero period (and inverse) leaves it alone.
        self._wrap_period = np.where(period > 0, period, 0.0)
        self._wrap_inverse = np.where(period > 0, 1.0 / np.where(period > 0, period, 1.0), 0.0)
        self._integ = np.zeros(self.shape)
        self._prev_error = np.zeros(self.shape)
        self._deriv = np.zeros(self.shape)
        self._primed = np.zeros(self.shape, dtype=bool)
        self._all_primed = False
        zeros = np.zeros(self.shape)
        self._terms = PidTerms(p=zeros, i=zeros.copy(), d=zeros.copy(), output=zeros.copy())

    @property
    def terms(self) -> PidTerms:
        """The P, I, D terms and output of the last step (zeros before the first)."""
        return self._terms

    @property
    def integral(self) -> FloatArray:
        """A copy of the clamped integral of the error (error·s) per channel."""
        return self._integ.copy()

    def reset(self, mask: npt.ArrayLike | None = None) -> None:
        """Forget the state of the channels where ``mask`` is true (all channels when None).

        A reset channel starts again with a zero integral and a zero derivative, and its next
        step does not differentiate against the error from before the reset.
        """
        if mask is None:
            selected = np.ones(self.shape, dtype=bool)
        else:
            selected = np.broadcast_to(np.asarray(mask, dtype=bool), self.shape)
        if not selected.any():
            return
        self._integ = np.where(selected, 0.0, self._integ)
        self._prev_error = np.where(selected, 0.0, self._prev_error)
        self._deriv = np.where(selected, 0.0, self._deriv)
        self._primed = np.where(selected, False, self._primed)
        self._all_primed = False
        old = self._terms
        self._terms = PidTerms(
            p=np.where(selected, 0.0, old.p),
            i=np.where(selected, 0.0, old.i),
            d=np.where(selected, 0.0, old.d),
            output=np.where(selected, 0.0, old.output),
        )

    def step(self, error: npt.ArrayLike, dt: npt.ArrayLike) -> FloatArray:
        """Advance every channel by one sample and return the clamped outputs.

        Args:
            error: ``desired − measured`` per channel (broadcast to the channel shape).
            dt: seconds since each channel's previous sample (scalar or broadcastable);
                channels with ``dt <= 0`` hold their state and repeat their last output.

        Returns:
            A new array of outputs; the terms are available as ``terms`` until the next step.
        """
        # Hot path: called every tick for the whole swarm, so every numpy call counts
        # (ufuncs broadcast by themselves; np.clip and np.broadcast_to are slow wrappers).
        e = np.asarray(error, dtype=np.float64)
        if e.shape != self.shape:
            e = np.broadcast_to(e, self.shape)
        step_dt = np.asarray(dt, dtype=np.float64)
        fresh = step_dt > 0
        all_fresh = bool(fresh.all())
        if not all_fresh:
            fresh = np.broadcast_to(fresh, self.shape)
            step_dt = np.where(fresh, step_dt, 1.0)

        integ = np.minimum(np.maximum(self._integ + e * step_dt, self._neg_i_limit), self._i_limit)
        delta = e - self._prev_error
        if self._wraps:
            delta = delta - self._wrap_period * np.round(delta * self._wrap_inverse)
        alpha = step_dt / (step_dt + self._d_tau)
        deriv = self._deriv + alpha * (delta / step_dt - self._deriv)
        if not self._all_primed:
            deriv = np.where(self._primed, deriv, 0.0)

        p = self._kp * e
        i = self._ki * integ
        d = self._kd * deriv
        output = np.minimum(np.maximum(p + i + d, self._neg_out_limit), self._out_limit)

        if not all_fresh:
            old = self._terms
            integ = np.where(fresh, integ, self._integ)
            deriv = np.where(fresh, deriv, self._deriv)
            e = np.where(fresh, e, self._prev_error)
            p = np.where(fresh, p, old.p)
            i = np.where(fresh, i, old.i)
            d = np.where(fresh, d, old.d)
            output = np.where(fresh, output, old.output)
            self._primed = self._primed | fresh
            self._all_primed = bool(self._primed.all())
        elif not self._all_primed:
            self._primed = np.ones(self.shape, dtype=bool)
            self._all_primed = True
        self._integ = integ
        self._deriv = deriv
        self._prev_error = e if e.flags.writeable and e is not error else np.array(e)
        self._terms = PidTerms(p=p, i=i, d=d, output=output)
        return output.copy()
