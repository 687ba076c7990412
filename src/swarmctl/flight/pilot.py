"""One 100 Hz tick for the whole swarm: flight machines → setpoints → the vectorised controller.

The station runtime calls ``SwarmPilot.tick`` once per control period with the newest mocap
pose of every vehicle and gets back the ``send_setpoint(roll, pitch, yawrate, thrust)`` of each
vehicle, the flight states, the actions to carry out, and the PID terms for the log. Everything
is pure: time is the ``now`` argument.

Per vehicle the controller's ``dt`` is the real time between the two mocap samples it last
used (seed.md "Mocap findings"); a tick without a new sample repeats the vehicle's last command
rather than differentiating a pose it has already seen.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from swarmctl.control.controller import CascadeController, ControlOutput
from swarmctl.flight.machine import FlightMachine
from swarmctl.flight.states import (
    Action,
    FlightEvent,
    FlightState,
    LevelDescendSetpoint,
    PoseSample,
    PositionSetpoint,
    Setpoint,
)

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.config.schema import FlightConfig, GainProfile
    from swarmctl.control.pid import FloatArray
    from swarmctl.model import Vec3

__all__ = ["NOMINAL_DT_S", "PilotTick", "SwarmPilot"]

#: dt for a vehicle's first sample after a (re)start, when there is no previous one: the mocap
#: period. The PID's first step does not differentiate, so this only scales one integral step.
NOMINAL_DT_S = 0.01

_ORIGIN: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True, eq=False)
class PilotTick:
    """The result of one swarm tick.

    ``roll``/``pitch`` (deg), ``yawrate`` (deg/s) and ``thrust`` (counts) are (N,) arrays in the
    order of the vehicles given to ``SwarmPilot`` — exactly what each vehicle's RPYT setpoint
    should carry (sim.md §2.1 convention). ``actions[i]`` are vehicle i's actions of this tick.
    """

    t_s: float
    states: tuple[FlightState, ...]
    setpoints: tuple[Setpoint, ...]
    actions: tuple[tuple[Action, ...], ...]
    roll: FloatArray
    pitch: FloatArray
    yawrate: FloatArray
    thrust: npt.NDArray[np.int64]
    control: ControlOutput
    dt: FloatArray
    """The controller dt used per vehicle (0: no new sample, last command repeated)."""

    def command(self, index: int) -> tuple[float, float, float, int]:
        """Vehicle ``index``'s ``(roll, pitch, yawrate, thrust)`` as plain Python numbers."""
        return (
            float(self.roll[index]),
            float(self.pitch[index]),
            float(self.yawrate[index]),
            int(self.thrust[index]),
        )


class SwarmPilot:
    """N flight machines and one ``CascadeController``, ticked together.

    Args:
        names: vehicle names, in the order used by every per-vehicle sequence and array.
        profiles: each vehicle's gain profile (same order).
        flight: the shared flight configuration.
    """

    def __init__(
        self, names: Sequence[str], profiles: Sequence[GainProfile], flight: FlightConfig
    ) -> None:
        if len(names) != len(profiles):
            raise ValueError(f"{len(names)} names but {len(profiles)} gain profiles")
        self.names = tuple(names)
        self.machines = tuple(
            FlightMachine(name, flight, profile.hover_thrust)
            for name, profile in zip(names, profiles, strict=True)
        )
        self.controller = CascadeController(profiles)
        self.n = len(self.machines)
        self._last_sample_t = [math.nan] * self.n
        self._positions: list[Vec3] = [_ORIGIN] * self.n
        self._yaws = [0.0] * self.n

    def handle(self, index: int, event: FlightEvent, now: float) -> list[Action]:
        """Give one event to vehicle ``index``'s machine (see ``FlightMachine.handle``).

        Raises:
            IllegalTransition: when that machine rejects the event.
        """
        return self.machines[index].handle(event, now)

    def broadcast(self, event: FlightEvent, now: float) -> dict[int, list[Action]]:
        """Give one event to every machine that accepts it now (a swarm-wide key or gesture).

        Machines that would reject it are skipped, not raised for: "land all" must land the
        flying vehicles even though the grounded ones cannot land.
        """
        return {
            index: machine.handle(event, now)
            for index, machine in enumerate(self.machines)
            if machine.can_handle(event, now)
        }

    def tick(
        self,
        now: float,
        poses: Sequence[PoseSample | None],
        *,
        consecutive_misses: Sequence[int] | None = None,
        vbat_v: Sequence[float | None] | None = None,
        leader: Vec3 | None = None,
    ) -> PilotTick:
        """Advance every vehicle by one control tick.

        Args:
            now: tick time, monotonic seconds.
            poses: per vehicle its newest pose, or None if none arrived since the last tick.
            consecutive_misses: per vehicle, unacknowledged packets in a row (default 0).
            vbat_v: per vehicle, the newest battery voltage if known.
            leader: the leader body's position for FOLLOW, or None if it is not tracked.
        """
        n = self.n
        if len(poses) != n:
            raise ValueError(f"expected {n} poses, got {len(poses)}")
        misses = consecutive_misses if consecutive_misses is not None else (0,) * n
        volts = vbat_v if vbat_v is not None else (None,) * n
        setpoints: list[Setpoint] = []
        actions: list[tuple[Action, ...]] = []
        states: list[FlightState] = []
        # Plain lists, turned into arrays once: numpy row assignment costs ~1 µs per call.
        targets: list[Vec3] = []
        target_yaws: list[float] = []
        active: list[bool] = []
        dt: list[float] = []
        last_sample_t = self._last_sample_t
        for i, machine in enumerate(self.machines):
            result = machine.update(
                now, poses[i], consecutive_misses=misses[i], vbat_v=volts[i], leader=leader
            )
            setpoint = result.setpoint
            setpoints.append(setpoint)
            actions.append(result.actions)
            states.append(machine.state)
            pose = machine.pose
            if pose is None or not isinstance(setpoint, PositionSetpoint):
                last_sample_t[i] = math.nan
                targets.append(_ORIGIN)
                target_yaws.append(0.0)
                active.append(False)
                dt.append(0.0)
                continue
            targets.append(setpoint.target)
            target_yaws.append(setpoint.yaw_deg)
            active.append(True)
            last = last_sample_t[i]
            if math.isnan(last):
                dt.append(NOMINAL_DT_S)
            elif pose.t_s > last:
                dt.append(pose.t_s - last)
            else:
                dt.append(0.0)  # no new sample: dt 0 repeats the last command
                continue
            last_sample_t[i] = pose.t_s
            self._positions[i] = pose.position
            self._yaws[i] = pose.yaw_rad
        step_dt = np.array(dt)
        control = self.controller.step(
            np.array(self._positions),
            np.array(self._yaws),
            np.array(targets),
            np.array(target_yaws),
            np.array(active),
            step_dt,
        )
        roll, pitch, yawrate, thrust = control.roll, control.pitch, control.yawrate, control.thrust
        level = [i for i, sp in enumerate(setpoints) if isinstance(sp, LevelDescendSetpoint)]
        if level:
            roll, pitch, yawrate, thrust = roll.copy(), pitch.copy(), yawrate.copy(), thrust.copy()
            for i in level:
                descend = setpoints[i]
                assert isinstance(descend, LevelDescendSetpoint)
                roll[i] = pitch[i] = yawrate[i] = 0.0
                thrust[i] = descend.thrust
        return PilotTick(
            t_s=now,
            states=tuple(states),
            setpoints=tuple(setpoints),
            actions=tuple(actions),
            roll=roll,
            pitch=pitch,
            yawrate=yawrate,
            thrust=thrust,
            control=control,
            dt=step_dt,
        )
