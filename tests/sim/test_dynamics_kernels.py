"""The compiled kernel against the NumPy baseline, vehicle independence, and the state layout."""

from __future__ import annotations

import types

import numba
import numpy as np
import numpy.typing as npt
import pytest

from swarmctl.sim import jit, kernel_params, state
from swarmctl.sim.jit_entry import entry_point
from swarmctl.sim.kernels import compiled_runner
from swarmctl.sim.swarm import SimSwarm

from ._swarm_helpers import HOVER, PARAMS, attitude, extpos, fly, hovering


def _scenario(compiled: bool) -> SimSwarm:
    """Four vehicles doing different things, one with sensor noise, for 0.8 s."""
    starts = [[0.0, 0.0, 2.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 0.0, 1.0]]
    swarm = SimSwarm(PARAMS, starts, yaws_deg=[0.0, 30.0, -60.0, 10.0], seed=7, compiled=compiled)
    swarm.spawn_hovering(0)
    swarm.spawn_hovering(3)
    swarm.set_noise(3, 0.1, 0.3)
    swarm.set_wind(0, (0.003, -0.002, 0.0))

    def command(s: SimSwarm, now: float) -> None:
        s.set_attitude_setpoint(0, 8.0, -4.0, 20.0, HOVER + 500, now)
        extpos(s, 1, now)
        s.set_position_setpoint(1, 0.2, 0.1, 0.5, 10.0, now)
        s.set_stop(2, now)
        s.set_attitude_setpoint(3, -3.0, 2.0, -10.0, HOVER, now)

    fly(swarm, 0.8, command)
    return swarm


def _observables(swarm: SimSwarm) -> dict[str, np.ndarray]:
    return {
        "position": swarm.position,
        "velocity": swarm.velocity,
        "quaternion": swarm.quaternion,
        "body_rates": swarm.body_rates,
        "euler": swarm.euler_deg(),
        "motor_pwm": swarm.motor_pwm,
        "motor_forces": swarm.motor_forces,
        "acc": swarm.acc_g,
        "gyro": swarm.gyro_dps,
        "vbat": swarm.vbat,
        "state": swarm.supervisor_state.astype(float),
    }


def test_the_compiled_kernel_agrees_with_the_numpy_baseline() -> None:
    fast, slow = _scenario(compiled=True), _scenario(compiled=False)
    for name, value in _observables(fast).items():
        expected = _observables(slow)[name]
        np.testing.assert_allclose(value, expected, rtol=1e-9, atol=1e-9, err_msg=name)
    assert fast.position[1, 2] > 0.05  # the position-mode vehicle took off: not a trivial run


def test_the_compiled_runner_is_a_numba_dispatcher_with_a_compiled_signature() -> None:
    _scenario(compiled=True)
    assert len(compiled_runner().signatures) == 1  # type: ignore[attr-defined]


def test_vehicles_do_not_influence_each_other() -> None:
    def run(n: int) -> SimSwarm:
        starts = np.column_stack((np.arange(n, dtype=float), np.zeros(n), np.full(n, 2.0)))
        swarm = SimSwarm(PARAMS, starts)
        for i in range(n):
            swarm.spawn_hovering(i)

        def command(s: SimSwarm, now: float) -> None:
            for i in range(s.n):
                s.set_attitude_setpoint(i, 5.0 * i, 0.0, 0.0, HOVER + 100 * i, now)

        fly(swarm, 1.0, command)
        return swarm

    alone, crowd = run(1), run(5)
    assert np.array_equal(alone.quaternion[0], crowd.quaternion[0])
    assert np.array_equal(alone.position[0], crowd.position[0])
    # …and the others really did something different.
    assert not np.allclose(crowd.quaternion[0], crowd.quaternion[3])


def test_setpoint_ages_are_kept_per_vehicle() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 2.0], [1.0, 0.0, 2.0]])
    swarm.spawn_hovering(0)
    swarm.spawn_hovering(1)
    swarm.set_attitude_setpoint(1, 0.0, 0.0, 0.0, HOVER, 0.0)

    def only_the_first(s: SimSwarm, now: float) -> None:
        s.set_attitude_setpoint(0, 0.0, 0.0, 0.0, HOVER, now)

    fly(swarm, 0.6, only_the_first)
    names = [swarm.supervisor_state[i] for i in range(2)]
    assert names == [3, 6]  # Flying, WarningLevelOut


def test_advance_runs_whole_ticks_and_never_goes_back() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0]])
    assert swarm.advance(0.0105) == 10
    assert swarm.t == pytest.approx(0.010)
    assert swarm.advance(0.005) == 0
    assert swarm.advance(2.5) == 2490  # longer than one compiled chunk
    assert swarm.t == pytest.approx(2.5)


def test_noise_is_repeatable_for_a_seed_and_differs_between_seeds() -> None:
    def noisy(seed: int) -> np.ndarray:
        swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0]], seed=seed)
        swarm.set_noise(0, 0.5, 0.0)
        rolls = fly(swarm, 2.0, record=lambda s: s.euler_deg()[0, 0])
        return np.array(rolls)

    first, again, other = noisy(1), noisy(1), noisy(2)
    assert np.array_equal(first, again)
    assert not np.array_equal(first, other)
    assert np.std(first) == pytest.approx(0.5, rel=0.2)


def test_state_rows_are_a_contiguous_enumeration() -> None:
    rows = {
        name: value
        for name, value in vars(state).items()
        if name.isupper() and type(value) is int and name != "FIELDS"
    }
    pids = (
        *(state.ATT_ROLL, state.ATT_PITCH, state.ATT_YAW),
        *(state.RATE_ROLL, state.RATE_PITCH, state.RATE_YAW),
        *(state.POS_X, state.POS_Y, state.POS_Z, state.VEL_X, state.VEL_Y, state.VEL_Z),
    )
    assert len(set(rows.values())) == len(rows), "two names share a row"
    terms = [state.TERMS + k for k in range(1, 3 * len(pids))]  # TERMS names the first
    used = sorted([*rows.values(), *(row + 1 for row in pids), *terms])
    assert used == list(range(state.FIELDS))


def test_the_cache_fingerprint_follows_the_code_of_every_kernel_module() -> None:
    module = types.ModuleType("fake_kernel_module")
    exec("def f(x):\n    return x + 1\nLIMIT = 3\n", module.__dict__)
    before = jit._fingerprint([module])
    exec("LIMIT = 4\n", module.__dict__)
    assert jit._fingerprint([module]) != before


def test_states_settling_on_the_floor_never_become_subnormal_floats() -> None:
    # Subnormals are ~100× slower on the CPU; decaying states are flushed to 0 instead.
    swarm = hovering(z=0.3, n=2)
    fly(swarm, 0.5, attitude(roll=3.0))
    fly(swarm, 1.0, attitude(thrust=0))
    swarm.advance(45.0)
    readings = np.concatenate(
        [
            swarm.motor_forces.ravel(),
            swarm.body_rates.ravel(),
            swarm.quaternion.ravel(),
            swarm.velocity.ravel(),
            swarm.acc_g.ravel(),
            swarm.gyro_dps.ravel(),
            swarm.euler_deg().ravel(),
        ]
    )
    tiny = readings[(readings != 0.0) & (np.abs(readings) < np.finfo(float).tiny)]
    assert tiny.size == 0
    assert swarm.position[0, 2] == 0.0  # it did land and rest


def test_parameter_rows_are_a_contiguous_enumeration_and_all_filled() -> None:
    rows = [
        value
        for name, value in vars(kernel_params).items()
        if name.isupper() and type(value) is int and name != "ROWS"
    ]
    assert sorted(rows) == list(range(kernel_params.ROWS))
    column = kernel_params.pack_column(PARAMS)
    assert not np.any(np.isnan(column))
    assert column[kernel_params.MOTOR_ALPHA] == pytest.approx(1 - np.exp(-0.001 / 0.05))


def test_entry_point_calls_the_compiled_version_for_exactly_those_types() -> None:
    @numba.njit
    def add_and_sum(values: npt.NDArray[np.float64], k: int) -> float:
        values += k
        return float(values.sum())

    assert add_and_sum(np.zeros(3), 1) == 3.0  # compiles the (float64[:], int64) version
    fast = entry_point(add_and_sum, np.zeros(3), 1)
    assert fast is not add_and_sum
    values = np.ones(4)
    assert fast(values, 2) == 12.0
    assert values.tolist() == [3.0] * 4  # the same machine code: the array is changed in place
    assert entry_point(add_and_sum, np.zeros(3), 1.5) is add_and_sum  # no float64 version yet

    def plain(values: npt.NDArray[np.float64], k: int) -> float:
        return float(values.sum()) + k

    assert entry_point(plain, np.zeros(3), 1) is plain
