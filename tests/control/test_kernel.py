"""The compiled cascade (``kernel.cascade_step``) against the NumPy reference, step by step.

The reference is the cascade written with ``VectorPid`` as array code — how
``CascadeController`` computed before the kernel — so any slip in the kernel's per-channel
arithmetic (anti-windup, filtered derivative, yaw wrap, holds on ``dt <= 0``, resets of
inactive vehicles, clamps, the heading rotation) shows up as a difference over random inputs.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmctl.config.schema import GainProfile, PidGains
from swarmctl.control import (
    DEFAULT_TILT_LIMIT_DEG,
    DEFAULT_YAWRATE_LIMIT_DPS,
    THRUST_MAX,
    CascadeController,
    PidTerms,
    VectorPid,
)


class ReferenceCascade:
    """The cascade as NumPy array code over a (N, 4) ``VectorPid``."""

    def __init__(self, profiles: list[GainProfile]) -> None:
        self.pid = VectorPid([[p.xy, p.xy, p.z, p.yaw] for p in profiles], wrap=[0, 0, 0, 360.0])
        self.hover = np.array([float(p.hover_thrust) for p in profiles])
        self.tilt = np.array([p.xy.out_limit or DEFAULT_TILT_LIMIT_DEG for p in profiles])
        self.rate = np.array([p.yaw.out_limit or DEFAULT_YAWRATE_LIMIT_DPS for p in profiles])
        self.was_active = np.zeros(len(profiles), dtype=bool)

    def step(
        self,
        positions: npt.NDArray[np.float64],
        yaws: npt.NDArray[np.float64],
        setpoints: npt.NDArray[np.float64],
        setpoint_yaws: npt.NDArray[np.float64],
        active: npt.NDArray[np.bool_],
        dt: npt.NDArray[np.float64],
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], PidTerms]:
        error = np.empty((len(yaws), 4))
        error[:, :3] = setpoints - positions
        error[:, 3] = (setpoint_yaws - np.degrees(yaws) + 180.0) % 360.0 - 180.0
        on = active & np.isfinite(error.sum(axis=1))
        newly_off = self.was_active & ~on
        if newly_off.any():
            self.pid.reset(newly_off[:, None])
        self.was_active = on
        error[~on] = 0.0
        yaw = np.where(on, yaws, 0.0)
        out = self.pid.step(error, np.where(on, dt, 0.0)[:, None])
        tx, ty = out[:, 0], out[:, 1]
        pitch = np.clip(tx * np.cos(yaw) + ty * np.sin(yaw), -self.tilt, self.tilt)
        roll = np.clip(tx * np.sin(yaw) - ty * np.cos(yaw), -self.tilt, self.tilt)
        yawrate = np.clip(-out[:, 3], -self.rate, self.rate)
        thrust = np.clip(np.rint(self.hover + out[:, 2]), 0, THRUST_MAX).astype(np.int64)
        t = self.pid.terms
        mask = on[:, None]
        terms = PidTerms(*(np.where(mask, a, 0.0) for a in (t.p, t.i, t.d, t.output)))
        commands = np.where(on, np.stack((roll, pitch, yawrate)), 0.0)
        return commands, np.where(on, thrust, 0), terms


gains = st.builds(
    PidGains,
    kp=st.floats(0, 50),
    ki=st.floats(0, 20),
    kd=st.floats(0, 30),
    i_limit=st.floats(0, 2),
    out_limit=st.sampled_from([0.0, 5.0, 30.0]),
    d_filter_hz=st.sampled_from([0.0, 2.0, 10.0]),
)
profiles = st.builds(
    GainProfile,
    name=st.just("p"),
    xy=gains,
    z=st.builds(PidGains, kp=st.floats(0, 2e4), ki=st.floats(0, 5e3), kd=st.floats(0, 8e3)),
    yaw=gains,
    hover_thrust=st.integers(30000, 45000),
)
coordinate = st.floats(-3.0, 3.0)
vehicle_tick = st.tuples(
    st.tuples(coordinate, coordinate, coordinate),  # position
    st.floats(-4.0, 4.0),  # yaw, rad (beyond ±π too)
    st.tuples(coordinate, coordinate, coordinate),  # setpoint
    st.floats(-400.0, 400.0),  # setpoint yaw, deg
    st.booleans() | st.just(True),  # active
    st.sampled_from([0.01, 0.01, 0.012, 0.0, -0.01]),  # dt (0 and below: hold)
    st.booleans() | st.just(False),  # a NaN position (the vehicle counts as inactive)
)


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_kernel_matches_the_numpy_reference(data: st.DataObject) -> None:
    n = data.draw(st.integers(1, 5))
    fleet = data.draw(st.lists(profiles, min_size=n, max_size=n))
    kernel, reference = CascadeController(fleet), ReferenceCascade(fleet)
    for _ in range(data.draw(st.integers(1, 12))):
        rows = data.draw(st.lists(vehicle_tick, min_size=n, max_size=n))
        positions = np.array([r[0] for r in rows])
        positions[[r[6] for r in rows], 0] = math.nan
        args = (
            positions,
            np.array([r[1] for r in rows]),
            np.array([r[2] for r in rows]),
            np.array([r[3] for r in rows]),
            np.array([r[4] for r in rows]),
            np.array([r[5] for r in rows]),
        )
        got = kernel.step(*args)
        commands, thrust, terms = reference.step(*args)
        np.testing.assert_allclose(
            np.stack((got.roll, got.pitch, got.yawrate)), commands, rtol=1e-12, atol=1e-9
        )
        assert np.abs(got.thrust - thrust).max() <= 1  # rint of a sum that may differ by 1 ulp
        for name in ("p", "i", "d", "output"):
            np.testing.assert_allclose(
                getattr(got.terms, name), getattr(terms, name), rtol=1e-12, atol=1e-9
            )
        np.testing.assert_allclose(kernel.z_trim, reference.pid.terms.i[:, 2], atol=1e-9)


def test_scalar_dt_and_list_inputs_are_accepted() -> None:
    profile = GainProfile(
        name="p", xy=PidGains(10.0, 0, 0), z=PidGains(1e4, 0, 0), yaw=PidGains(2.0, 0, 0),
        hover_thrust=38800,
    )  # fmt: skip
    out = CascadeController([profile] * 2).step(
        [[0, 0, 0], [0, 0, 0]], [0.0, 0.0], [[0.1, 0, 0.1], [0, 0, 0]], [0, 0], [True, False], 0.01
    )
    assert out.pitch.tolist() == [1.0, 0.0]
    assert out.thrust.tolist() == [39800, 0]
