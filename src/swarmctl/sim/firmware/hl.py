"""The simulated firmware's high-level commander, port 8: takeoff, land, go to, stop (§6).

The planner is ``swarmctl.flight.hl_planner.HlPlanner``, the code the station replays the same
commands through to log what the vehicle commands: **disabled** at boot (no setpoints),
**flying** a segment, **stopped** (it wants the motors off and sends null setpoints). A segment
is the firmware's degree-7 piece from the planner's current setpoint — or the state estimate
when it was not flying — to the target, held once reached; a landing segment stops the planner
when it ends. :meth:`HighLevelCommander.tick` runs at 100 Hz (RATE_HL_COMMANDER)
and hands position setpoints — with the plan's velocity, acceleration and yaw rate (omega.z),
which the firmware's PID controller logs but does not fly and its Mellinger controller flies
(docs/sim.md) — to the swarm at the high-level priority, so a streamed CRTP setpoint overrides
it and stops the planner, and notify-setpoint-stop hands control back. The planner's roll and
pitch rates (omega.x, omega.y, from the jerk) are not computed: the setpoint carries 0.

Replies are the firmware's: ``[cmd, byte1, byte2, errno]`` for every command — 0, EBUSY while
the supervisor is locked or crashed, ENOEXEC for a command the firmware does not know. A
command whose group mask excludes this vehicle (``hlCommander.groupmask``) is answered 0 and
ignored. ``define_trajectory`` (ids below 10) names a trajectory in the trajectory memory;
``start_trajectory`` (v1 and v2) flies a poly4d one (``flight.trajectory.Playback``: relative,
reversed, time scale) or a compressed one (relative position only; time scale 1 and forwards
only, as the firmware). The estimate a segment starts from when not flying is the extpos-fed
position and the reported yaw, at rest (the firmware also takes the estimated velocity; a
vehicle on the floor or just stopped has none to speak of). ``go_to``'s ``linear`` flag is not
read. Not simulated, answered ENOEXEC and documented in docs/sim.md: ``spiral``.
``commander.enHighLevel`` is answered but, as in the firmware since the push-based HL
commander (2021), not read. Pure.
"""

from __future__ import annotations

import math
import struct
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError
from swarmctl.flight.hl_planner import Estimate, HlPlanner, PlannerState, yaw_rate_about_thrust
from swarmctl.protocol import (
    ALL_GROUPS,
    Errno,
    HighLevelCommand,
    HighLevelReply,
    HlDefineTrajectory,
    HlStartTrajectory,
    decode_high_level_command,
)
from swarmctl.sim.firmware.commander import PRIORITY_HIGH_LEVEL
from swarmctl.sim.firmware.stats import IgnoreReason, Outcome
from swarmctl.sim.firmware.trajectory import parse_compressed, parse_poly4d

if TYPE_CHECKING:
    from collections.abc import Callable

    from swarmctl.protocol import ParamValue
    from swarmctl.sim.firmware.commander import Commander
    from swarmctl.sim.swarm import SimSwarm

__all__ = ["HL_RATE_HZ", "HighLevelCommander", "PlannerState"]

#: The planner's setpoint rate (FW RATE_HL_COMMANDER).
HL_RATE_HZ = 100.0
#: Trajectory definitions the firmware keeps (NUM_TRAJECTORY_DEFINITIONS).
_TRAJECTORY_SLOTS = 10
# Deprecated forms the firmware still parses (crtp.md §6): set group mask, go_to v1, and
# takeoff/land with a velocity instead of a duration.
_SET_GROUP_MASK = struct.Struct("<BB")
_GO_TO_V1 = struct.Struct("<BBBfffff")
_WITH_VELOCITY = struct.Struct("<BBfBfBf")
_START_TRAJECTORY_V1 = struct.Struct("<BBBBBf")
_NOT_SIMULATED = frozenset({HighLevelCommand.SPIRAL})
_MOTION = frozenset(
    {
        HighLevelCommand.TAKEOFF_2,
        HighLevelCommand.LAND_2,
        HighLevelCommand.TAKEOFF_WITH_VELOCITY,
        HighLevelCommand.LAND_WITH_VELOCITY,
        HighLevelCommand.GO_TO,
        HighLevelCommand.GO_TO_2,
        HighLevelCommand.START_TRAJECTORY,
        HighLevelCommand.START_TRAJECTORY_2,
    }
)


class HighLevelCommander:
    """Port 8 of one simulated firmware (see the module docstring)."""

    def __init__(
        self,
        swarm: SimSwarm,
        index: int,
        commander: Commander,
        param: Callable[[str], ParamValue],
        set_group_mask: Callable[[int], None],
        trajectory_memory: Callable[[], bytes] = bytes,
    ) -> None:
        self._swarm = swarm
        self._memory = trajectory_memory
        self._definitions: dict[int, HlDefineTrajectory] = {}
        self._index = index
        self._commander = commander
        self._param = param
        self._set_group_mask = set_group_mask
        self._planner = HlPlanner()
        self._next_tick: float | None = None

    def reset(self) -> None:
        """Boot: planner disabled, no trajectories defined."""
        self._planner.reset()
        self._definitions.clear()
        self._next_tick = None

    @property
    def state(self) -> PlannerState:
        """The planner's state (the supervisor reports it)."""
        return self._planner.state

    @property
    def finished(self) -> bool:
        """True once the current segment reached its goal (supervisor bit 9)."""
        return self._planner.finished(self._swarm.t)

    def next_deadline(self) -> float | None:
        """When the planner next produces a setpoint; None while it has nothing to say."""
        if self.state is PlannerState.STOPPED and self._commander.priority > PRIORITY_HIGH_LEVEL:
            return None  # a streamed setpoint holds the commander; see :meth:`wake`
        return self._next_tick

    def wake(self, now: float) -> None:
        """Notify-setpoint-stop arrived: a stopped planner takes the motors again (off)."""
        if self.state is not PlannerState.DISABLED:
            self.tick(now)

    # --------------------------------------------------------------- commands

    def handle(self, data: bytes, now: float) -> Outcome:
        """Answer one port 8 command (crtp.md §6).

        Raises:
            DecodeError: for a known command with a body of the wrong length.
        """
        if not data:
            return Outcome.ignore(IgnoreReason.MALFORMED)
        try:
            command = HighLevelCommand(data[0])
        except ValueError:
            return Outcome.answer(HighLevelReply.for_request(data, Errno.ENOEXEC))
        blocked = bool(self._swarm.locked[self._index] or self._swarm.crashed[self._index])
        if command in _MOTION and blocked:
            errno: int = Errno.EBUSY
        elif command in _NOT_SIMULATED:
            errno = Errno.ENOEXEC
        else:
            errno = self._run(command, data, now)
        return Outcome.answer(HighLevelReply.for_request(data, errno))

    def _run(self, command: HighLevelCommand, data: bytes, now: float) -> int:
        if command is HighLevelCommand.SET_GROUP_MASK:
            _, mask = _unpack(_SET_GROUP_MASK, data, "HL set group mask")
            self._set_group_mask(int(mask))
            return Errno.OK
        if command is HighLevelCommand.TAKEOFF_WITH_VELOCITY:
            return self._vertical_with_velocity(data, now, landing=False)
        if command is HighLevelCommand.LAND_WITH_VELOCITY:
            return self._vertical_with_velocity(data, now, landing=True)
        if command is HighLevelCommand.START_TRAJECTORY:
            _, mask, relative, reverse, ident, scale = _unpack(
                _START_TRAJECTORY_V1, data, "HL start trajectory v1"
            )
            if not self._in_group(int(mask)):
                return Errno.OK
            run = HlStartTrajectory(int(ident), float(scale), bool(relative), False, bool(reverse))
            return self._start_trajectory(run, now)
        if command is HighLevelCommand.GO_TO:
            _, mask, relative, x, y, z, yaw, duration = _unpack(_GO_TO_V1, data, "HL go to v1")
            if self._in_group(int(mask)):
                target = (float(x), float(y), float(z))
                self._planner.go_to(
                    target,
                    float(yaw),
                    float(duration),
                    now,
                    self._estimate(),
                    relative=bool(relative),
                )
            return Errno.OK
        message = decode_high_level_command(data)
        if isinstance(message, HlDefineTrajectory):
            if message.trajectory_id >= _TRAJECTORY_SLOTS:
                return Errno.ENOEXEC
            self._definitions[message.trajectory_id] = message
            return Errno.OK
        if not self._in_group(message.group_mask):
            return Errno.OK
        if isinstance(message, HlStartTrajectory):
            return self._start_trajectory(message, now)
        # stop, takeoff_2, land_2, go_to_2: read as the ground replica reads them
        if self._planner.apply(message, now, self._estimate()):
            self.tick(now)
        return Errno.OK

    def _in_group(self, mask: int) -> bool:
        return mask == ALL_GROUPS or bool(mask & int(self._param("hlCommander.groupmask")))

    def _vertical_with_velocity(self, data: bytes, now: float, *, landing: bool) -> int:
        what = "HL land with velocity" if landing else "HL takeoff with velocity"
        _, mask, height, relative, yaw, current_yaw, velocity = _unpack(_WITH_VELOCITY, data, what)
        if not self._in_group(int(mask)):
            return Errno.OK
        (_, _, z) = self._planner.origin(now, self._estimate()).position
        if relative:
            height = z - height if landing else z + height
        if not velocity > 0.0:
            velocity = float(self._param("hlCommander.vland" if landing else "hlCommander.vtoff"))
        duration = abs(height - z) / velocity if velocity > 0.0 else 0.0
        self._vertical(height, None if current_yaw else yaw, duration, landing, now)
        return Errno.OK

    # ---------------------------------------------------------------- planning

    def _estimate(self) -> Estimate:
        """Where the vehicle believes it is: the segment's origin while the planner is idle."""
        x, y, z = (float(v) for v in self._swarm.position_estimate[self._index])
        return Estimate((x, y, z), math.radians(float(self._swarm.euler_deg()[self._index][2])))

    def _vertical(
        self, height: float, yaw_rad: float | None, duration: float, landing: bool, now: float
    ) -> None:
        planner, estimate = self._planner, self._estimate()
        if landing:
            planned = planner.land(height, duration, now, estimate, yaw_rad)
        else:
            planned = planner.takeoff(height, duration, now, estimate, yaw_rad)
        if planned:
            self.tick(now)

    def _start_trajectory(self, request: HlStartTrajectory, now: float) -> int:
        """Fly a defined trajectory from the trajectory memory (``firmware.trajectory``)."""
        definition = self._definitions.get(request.trajectory_id)
        if definition is None or definition.trajectory_type not in (0, 1):
            return Errno.ENOEXEC
        compressed = definition.trajectory_type == 1
        if compressed:  # time scale 1 and forwards only; the yaw is never shifted
            if request.time_scale != 1.0 or request.reversed:
                return Errno.ENOEXEC
            trajectory = parse_compressed(self._memory(), definition.offset)
        else:
            trajectory = parse_poly4d(self._memory(), definition.offset, definition.n_pieces)
        if trajectory is None or not self._planner.start_trajectory(
            trajectory,
            now,
            self._estimate(),
            time_scale=request.time_scale,
            reversed_=request.reversed,
            relative_position=request.relative_position,
            relative_yaw=request.relative_yaw and not compressed,
        ):
            return Errno.ENOEXEC
        self.tick(now)
        return Errno.OK

    # -------------------------------------------------------------------- tick

    def tick(self, t: float) -> None:
        """One 100 Hz planner step at ``t``: hand the current setpoint to the swarm."""
        planner = self._planner
        disabled = planner.state is PlannerState.DISABLED
        self._next_tick = None if disabled else t + 1.0 / HL_RATE_HZ
        if disabled:
            return
        if self._commander.priority > PRIORITY_HIGH_LEVEL:
            # A streamed setpoint took over: the firmware stops the planner (commander.c).
            planner.stop()
            return
        if not self._commander.accept(PRIORITY_HIGH_LEVEL):
            return
        point = planner.setpoint(t)
        if point is None:
            self._swarm.set_stop(self._index, t)
            return
        x, y, z = point.position
        self._swarm.set_position_setpoint(
            self._index,
            x,
            y,
            z,
            point.yaw_deg,
            t,
            velocity=point.velocity,
            acceleration=point.acceleration,
            yawrate_dps=math.degrees(yaw_rate_about_thrust(point)),
        )


def _unpack(layout: struct.Struct, data: bytes, what: str) -> tuple[int | float, ...]:
    if len(data) != layout.size:
        raise DecodeError(f"{what}: expected {layout.size} bytes, got {len(data)}")
    values: tuple[int | float, ...] = layout.unpack(data)
    return values
