"""The multi-tick simulator loop, once as NumPy array code and once compiled by numba.

:func:`tick` is the whole firmware + physics step in the order the firmware runs it (sim.md
§2.2, §5): IMU filters every tick; attitude estimate and the vertical speed when
``k % 4 == 0``; extpos fold-in; barometer and altitude estimate when ``k % 10 == 0``;
supervisor when ``k % 40 == 0``; position controller when ``k % 10 == 0``; attitude and rate
PID when ``k % 2 == 0`` — or, on a vehicle flying the Mellinger controller, that controller
when ``k % 2 == 0`` in their place; mixer, motors, rigid body and battery every tick (the
divisors come from :class:`~swarmctl.sim.state.Schedule`).

- :func:`run_lanes` calls it with ``ix = slice(None)``: array code over all (N,) lanes, the
  pure-NumPy baseline (about a microsecond per NumPy call, whatever N);
- :func:`run_vehicles` calls it per vehicle with an integer ``ix``; compiled by
  :func:`compiled_runner` it runs all ticks of an ``advance`` in one native call. Vehicles are
  independent, so visiting vehicle by vehicle gives the same numbers as tick by tick.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable

import numpy as np

from swarmctl.sim import (
    dynamics,
    estimator,
    jit,
    kernel_params,
    mellinger,
    onboard,
    pid,
    state,
    supervisor,
)
from swarmctl.sim import kernel_params as kp
from swarmctl.sim.dynamics import integrate_body, sense, update_battery, update_motors
from swarmctl.sim.estimator import (
    estimate_altitude,
    estimate_attitude,
    estimate_position,
    integrate_vertical_speed,
)
from swarmctl.sim.jit import Lanes, any_lane, compile_kernel, jitable, lanes_where
from swarmctl.sim.mellinger import mellinger_control
from swarmctl.sim.onboard import attitude_control, mix, position_control, reset_controllers
from swarmctl.sim.state import MEL_ON, RESET, SUP_STATE, FloatArray, Schedule, Tables
from swarmctl.sim.supervisor import mark_impacts, motors_allowed, supervise

__all__ = ["Runner", "compiled_runner", "run_lanes", "run_vehicles", "tick"]

#: ``runner(params, schedule, tables, state, noise, first_tick, ticks)``; params and state are
#: the (ROWS, N) and (FIELDS, N) matrices of ``kernel_params`` and ``state``.
Runner = Callable[[FloatArray, Schedule, Tables, FloatArray, FloatArray, int, int], None]


@jitable
def tick(
    p: FloatArray,
    sched: Schedule,
    tables: Tables,
    s: FloatArray,
    noise: FloatArray,
    k: int,
    j: int,
    ix: Lanes,
) -> None:
    """Advance the lanes ``ix`` by physics tick ``k`` (time k·dt); ``j`` indexes ``noise``."""
    t = k * p[kp.DT, ix]
    sense(p, s, noise, j, ix)
    if k % sched.estimator_every == 0:
        estimate_attitude(p, s, noise, j, ix)
        integrate_vertical_speed(p, s, ix)
    estimate_position(p, s, ix)
    if k % sched.position_every == 0:
        estimate_altitude(p, s, noise, j, ix)
    if k % sched.supervisor_every == 0:
        supervise(p, s, t, ix)
    motors_on = motors_allowed(s[SUP_STATE, ix])
    reset = s[RESET, ix] != 0.0
    if any_lane(reset):
        reset_controllers(s, ix, reset)
        s[RESET, ix] = 0.0
    mellinger = s[MEL_ON, ix] != 0.0
    if any_lane(mellinger):
        _two_controllers(p, sched, s, k, ix, mellinger)
    else:
        if k % sched.position_every == 0:
            position_control(p, s, ix)
        if k % sched.attitude_every == 0:
            attitude_control(p, s, ix, motors_on)
    mix(p, s, ix, motors_on)
    update_motors(p, s, ix)
    impact = integrate_body(p, s, ix)
    mark_impacts(s, ix, impact)
    update_battery(p, tables, s, t, ix)


@jitable
def _two_controllers(
    p: FloatArray, sched: Schedule, s: FloatArray, k: int, ix: Lanes, mellinger: Lanes
) -> None:
    """Controller step when some lanes fly the Mellinger controller (stabilizer.controller 2).

    It runs at the attitude rate; the other lanes (only under NumPy, where a step covers the
    whole swarm) run the PID cascade on their own lanes, so neither touches the other's state.
    """
    pid_lanes = np.logical_not(mellinger)
    if any_lane(pid_lanes):
        pid_ix = lanes_where(ix, pid_lanes)
        if k % sched.position_every == 0:
            position_control(p, s, pid_ix)
        if k % sched.attitude_every == 0:
            attitude_control(p, s, pid_ix, motors_allowed(s[SUP_STATE, pid_ix]))
    if k % sched.attitude_every == 0:
        mel_ix = lanes_where(ix, mellinger)
        mellinger_control(p, s, mel_ix, motors_allowed(s[SUP_STATE, mel_ix]))


def run_lanes(
    p: FloatArray,
    sched: Schedule,
    tables: Tables,
    s: FloatArray,
    noise: FloatArray,
    first_tick: int,
    ticks: int,
) -> None:
    """Run ``ticks`` ticks from ``first_tick`` with NumPy, all vehicles per call."""
    every_vehicle = slice(None)
    for j in range(ticks):
        tick(p, sched, tables, s, noise, first_tick + j, j, every_vehicle)


def run_vehicles(
    p: FloatArray,
    sched: Schedule,
    tables: Tables,
    s: FloatArray,
    noise: FloatArray,
    first_tick: int,
    ticks: int,
) -> None:
    """Run ``ticks`` ticks from ``first_tick`` one vehicle at a time (the compiled form)."""
    for i in range(s.shape[1]):
        for j in range(ticks):
            tick(p, sched, tables, s, noise, first_tick + j, j, i)


@functools.cache
def compiled_runner() -> Runner:
    """:func:`run_vehicles` compiled by numba (cached on disk; first compile takes a while)."""
    modules = (dynamics, estimator, mellinger, onboard, pid, supervisor, jit, kernel_params, state)
    return compile_kernel(run_vehicles, (*modules, sys.modules[__name__]))
