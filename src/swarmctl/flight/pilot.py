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
from swarmctl.control.kernel import (
    IN_COLS,
    IN_DT,
    OUT_COLS,
    OUT_PITCH,
    OUT_ROLL,
    OUT_THRUST,
    OUT_YAWRATE,
)
from swarmctl.flight.machine import FlightMachine
from swarmctl.flight.states import (
    Action,
    FlightEvent,
    FlightState,
    LevelDescendSetpoint,
    PoseSample,
    PositionLoopSetpoint,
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
#: The input row of a vehicle the controller does not fly this tick (inactive, dt 0).
_IDLE_ROW = (0.0,) * IN_COLS


@dataclass(frozen=True, slots=True, eq=False)
class PilotTick:
    """The result of one swarm tick.

    ``roll``/``pitch`` (deg), ``yawrate`` (deg/s) and ``thrust`` (counts) are (N,) arrays in the
    order of the vehicles given to ``SwarmPilot`` — exactly what each vehicle's RPYT setpoint
    should carry (sim.md §2.1 convention). ``actions[i]`` are vehicle i's actions of this tick.

    ``packed`` is the controller's output block (``ControlOutput.packed``) with the FAILSAFE
    overrides applied: its first four columns are those commands, the next twelve the PID
    terms in flight-log order. The station reads it with one ``tolist()``; the arrays above are
    views of it, built when asked for.
    """

    t_s: float
    states: tuple[FlightState, ...]
    setpoints: tuple[Setpoint, ...]
    actions: tuple[tuple[Action, ...], ...]
    packed: FloatArray
    control: ControlOutput | None
    """None in onboard mode: the vehicles run their own controllers (``tick_machines``)."""
    dt: FloatArray
    """The controller dt used per vehicle (0: no new sample, last command repeated)."""

    @property
    def roll(self) -> FloatArray:
        """Roll command per vehicle, degrees."""
        return self.packed[:, OUT_ROLL]

    @property
    def pitch(self) -> FloatArray:
        """Pitch command per vehicle, degrees."""
        return self.packed[:, OUT_PITCH]

    @property
    def yawrate(self) -> FloatArray:
        """Yaw-rate command per vehicle, deg/s."""
        return self.packed[:, OUT_YAWRATE]

    @property
    def thrust(self) -> npt.NDArray[np.int64]:
        """Thrust command per vehicle, integer counts."""
        return self.packed[:, OUT_THRUST].astype(np.int64)

    def command(self, index: int) -> tuple[float, float, float, int]:
        """Vehicle ``index``'s ``(roll, pitch, yawrate, thrust)`` as plain Python numbers."""
        roll, pitch, yawrate, thrust = self.packed[index, :4].tolist()
        return (roll, pitch, yawrate, int(thrust))


class SwarmPilot:
    """N flight machines and one ``CascadeController``, ticked together.

    Args:
        names: vehicle names, in the order used by every per-vehicle sequence and array.
        profiles: each vehicle's gain profile (same order).
        flight: the shared flight configuration.
    """

    def __init__(
        self,
        names: Sequence[str],
        profiles: Sequence[GainProfile],
        flight: FlightConfig,
        *,
        onboard: bool = False,
    ) -> None:
        if len(names) != len(profiles):
            raise ValueError(f"{len(names)} names but {len(profiles)} gain profiles")
        self.names = tuple(names)
        self.machines = tuple(
            FlightMachine(name, flight, profile.hover_thrust, onboard=onboard)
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

    def tick_machines(
        self,
        now: float,
        poses: Sequence[PoseSample | None],
        *,
        consecutive_misses: Sequence[int] | None = None,
        vbat_v: Sequence[float | None] | None = None,
        leader: Vec3 | None = None,
    ) -> PilotTick:
        """``tick`` without the controller: onboard mode, where each vehicle flies its own.

        The machines run their guards and progress checks as in ``tick``; the commands are
        all zero (none is sent) and there are no PID terms.
        """
        n = self.n
        if len(poses) != n:
            raise ValueError(f"expected {n} poses, got {len(poses)}")
        misses = consecutive_misses if consecutive_misses is not None else (0,) * n
        volts = vbat_v if vbat_v is not None else (None,) * n
        ticks = [
            machine.tick(now, poses[i], misses[i], volts[i], leader)
            for i, machine in enumerate(self.machines)
        ]
        return PilotTick(
            t_s=now,
            states=tuple(machine.state for machine in self.machines),
            setpoints=tuple(setpoint for setpoint, _ in ticks),
            actions=tuple(actions for _, actions in ticks),
            packed=np.zeros((n, OUT_COLS)),
            control=None,
            dt=np.zeros(n),
        )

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
        # The controller's input rows as one flat list (kernel.IN_* order), turned into one
        # array: a NumPy conversion costs ~1 µs per call, whatever its size.
        inputs: list[float] = []
        level: list[int] = []
        last_sample_t = self._last_sample_t
        positions, yaws = self._positions, self._yaws
        for i, machine in enumerate(self.machines):
            setpoint, tick_actions = machine.tick(
                now, poses[i], misses[i], volts[i], leader
            )  # fmt: skip
            setpoints.append(setpoint)
            actions.append(tick_actions)
            states.append(machine.state)
            pose = machine.pose
            if pose is None or type(setpoint) is not PositionLoopSetpoint:
                last_sample_t[i] = math.nan
                inputs += _IDLE_ROW
                if type(setpoint) is LevelDescendSetpoint:
                    level.append(i)
                continue
            last = last_sample_t[i]
            if math.isnan(last):
                dt = NOMINAL_DT_S
            elif pose.t_s > last:
                dt = pose.t_s - last
            else:
                dt = 0.0  # no new sample: dt 0 repeats the last command
            if dt:
                last_sample_t[i] = pose.t_s
                positions[i] = pose.position
                yaws[i] = pose.yaw_rad
            inputs += positions[i]
            inputs.append(yaws[i])
            inputs += setpoint.target
            inputs += (setpoint.yaw_deg, 1.0, dt)
        block = np.fromiter(inputs, np.float64, len(inputs)).reshape(n, IN_COLS)
        control = self.controller.step_packed(block)
        packed = control.packed
        if level:
            packed = packed.copy()
            for i in level:
                descend = setpoints[i]
                assert isinstance(descend, LevelDescendSetpoint)
                packed[i, OUT_ROLL : OUT_THRUST + 1] = (0.0, 0.0, 0.0, descend.thrust)
        return PilotTick(
            t_s=now,
            states=tuple(states),
            setpoints=tuple(setpoints),
            actions=tuple(actions),
            packed=packed,
            control=control,
            dt=block[:, IN_DT],
        )
