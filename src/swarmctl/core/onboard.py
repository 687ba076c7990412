"""Onboard flight mode: what the core sends when every Crazyflie flies its own controller.

In offboard mode the core answers each tick with one attitude setpoint per vehicle. In
onboard mode (``control.mode: onboard``) the same flight machines keep their states and
plans — GROUNDED, TAKEOFF, HOVER, GOTO, FOLLOW, LANDING, FAILSAFE, EMERGENCY mean what they
mean offboard, for the UI, the log and the scripts — but what goes out is different:

- each mocap frame becomes a broadcast of its poses, packed (crtp.md §5: four positions or two
  poses per packet), per dongle and channel; the item id is the lowest byte of the vehicle's
  radio address, as the firmware's locSrv expects; a stale pose is not sent;
- each new plan of a machine becomes one high-level command (crtp.md §6): take-off, land,
  go-to, stop. When every vehicle on a channel gets the same command at once (a swarm-wide
  take-off), it goes out once, broadcast with the all-groups mask; otherwise each vehicle gets
  its own, acked. A follow plan, which moves every tick, is streamed as go-tos at
  ``STREAM_PERIOD_S``;
- the emergency stop (``space``) is broadcast (supervisor and legacy forms), or sent to the
  one selected vehicle.

``OnboardCommander`` decides all of that from the machines' plans, pure and without a clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.config.schema import BroadcastPayload
from swarmctl.core.events import BroadcastCommand, BroadcastFrame, SendCommands
from swarmctl.flight.plans import DescentPlan, FollowPlan, HoldPlan, MovePlan, RampPlan
from swarmctl.flight.states import FlightState
from swarmctl.protocol import (
    ALL_GROUPS,
    EmergencyStopRequest,
    HlGoTo,
    HlLand,
    HlStop,
    HlTakeoff,
    LegacyEmergencyStop,
    PackedPoseItem,
    PackedPositionItem,
    pack_external_poses,
    pack_external_positions,
    to_packet,
)

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping, Sequence

    from swarmctl.config.schema import StationConfig
    from swarmctl.core.events import Output
    from swarmctl.flight.machine import FlightMachine
    from swarmctl.mocap.bodies import BodyPose
    from swarmctl.model import DataRate, Vec3
    from swarmctl.protocol import CrtpPacket

__all__ = ["MIN_MOVE_S", "STREAM_PERIOD_S", "OnboardCommander", "Route", "routes"]

#: Follow targets are streamed as go-tos this often (10 Hz: 49 vehicles fit the radio budget).
STREAM_PERIOD_S = 0.1
#: Each streamed go-to is planned over this long: the vehicle reaches a moving target about
#: this much later, with no jerk at the joins.
STREAM_LEAD_S = 0.1
#: A streamed follow target leads the follow setpoint by its velocity times this: a
#: Crazyflie's position loop without velocity feed-forward lags a moving setpoint by about
#: this much (measured on the simulated firmware at 0.2 m/s: 0.38 s behind ``ctrltarget``).
FOLLOW_LEAD_S = 0.4
#: The shortest go-to the station plans (a small nudge must not be a jump).
MIN_MOVE_S = 0.5
#: Moves shorter than this are not worth a command (a follow target that did not move).
_STILL_M = 1e-3


@dataclass(frozen=True, slots=True)
class Route:
    """Where one vehicle's radio traffic goes: its dongle, channel and rate, and the id its
    firmware reads packed poses by (the lowest byte of its address, crtp.md §5)."""

    radio: int
    channel: int
    datarate: DataRate
    item_id: int


def routes(config: StationConfig) -> tuple[Route, ...]:
    """Each configured vehicle's ``Route``, in configuration order."""
    found = []
    for vehicle in config.vehicles:
        uri = vehicle.uri
        radio = next(
            (r.index for r in config.radios if uri.dongle in (r.index, r.serial)), uri.dongle
        )
        assert isinstance(radio, int), f"{vehicle.name}: no radio for {uri}"
        found.append(Route(radio, uri.channel, uri.datarate, uri.address & 0xFF))
    return tuple(found)


def _emergency_packets() -> tuple[CrtpPacket, ...]:
    """Both forms of the e-stop: the supervisor's (protocol ≥ 12) and the legacy one (§4.4)."""
    return (to_packet(EmergencyStopRequest()), to_packet(LegacyEmergencyStop()))


class OnboardCommander:
    """The onboard mode's outputs (see the module docstring).

    ``goal(i)`` is the position vehicle ``i`` was last commanded to (None: none, or stopped):
    the ``sp_*`` columns until the ground replica of the firmware's planner computes its path.
    """

    def __init__(self, config: StationConfig) -> None:
        self.flight = config.flight
        self.routes = routes(config)
        self._poses = config.control.broadcast is BroadcastPayload.POSES
        self._stale_s = config.mocap.stale_after_s
        self._index_of_body = {v.body: i for i, v in enumerate(config.vehicles)}
        # The vehicles each dongle serves per channel/rate: one frame broadcast each.
        self._frame_pipes: dict[tuple[int, int, DataRate], list[int]] = {}
        # Every vehicle listening on a channel/rate, whichever dongle serves it, and the dongle
        # that broadcasts commands there (the first): a broadcast reaches them all.
        self._command_pipes: dict[tuple[int, DataRate], tuple[int, list[int]]] = {}
        for i, route in enumerate(self.routes):
            self._frame_pipes.setdefault((route.radio, route.channel, route.datarate), []).append(i)
            pipe = (route.channel, route.datarate)
            self._command_pipes.setdefault(pipe, (route.radio, []))[1].append(i)
        self._frames = 0
        n = len(self.routes)
        self._plans: list[object] = [None] * n
        self._goals: list[Vec3 | None] = [None] * n
        self._goal_yaw_deg: list[float | None] = [None] * n
        self._flown = [False] * n
        self._streamed_at = [-math.inf] * n
        self._followed: list[tuple[float, Vec3] | None] = [None] * n
        """Per vehicle: the follow setpoint at the last stream, for its velocity."""

    def goal(self, index: int) -> tuple[Vec3, float | None] | None:
        """The position (and yaw, degrees) vehicle ``index`` was last commanded to."""
        goal = self._goals[index]
        return None if goal is None else (goal, self._goal_yaw_deg[index])

    # -- mocap -------------------------------------------------------------------------------

    def frame(
        self, poses: Mapping[str, BodyPose], now: float, connected: Sequence[bool]
    ) -> list[Output]:
        """The broadcasts of one mocap frame: its fresh vehicle poses, per dongle and channel.

        Only the poses of ``connected`` vehicles go out: until a vehicle is connected nothing
        flies on them, and the air time is the connect's (a TOC download shares the dongle).
        """
        fresh: dict[int, BodyPose] = {}
        index_of = self._index_of_body
        for name, pose in poses.items():
            index = index_of.get(name)
            if index is not None and connected[index] and now - pose.received_at <= self._stale_s:
                fresh[index] = pose
        if not fresh:
            return []
        self._frames += 1
        out: list[Output] = []
        for (radio, channel, datarate), members in self._frame_pipes.items():
            ours = [(i, fresh[i]) for i in members if i in fresh]
            if not ours:
                continue
            # The packing starts one vehicle further each frame: when a dongle cannot send a
            # whole frame before the next one replaces it, the packets cut off are not always
            # the same vehicles' (each then misses some frames, none misses all).
            turn = self._frames % len(ours)
            ours = ours[turn:] + ours[:turn]
            packets: list[CrtpPacket]
            if self._poses:
                items = [
                    PackedPoseItem.from_host(self.routes[i].item_id, p.position, p.quaternion)
                    for i, p in ours
                ]
                packets = [to_packet(packet) for packet in pack_external_poses(items)]
            else:
                positions = [
                    PackedPositionItem.from_host(self.routes[i].item_id, p.position)
                    for i, p in ours
                ]
                packets = [to_packet(packet) for packet in pack_external_positions(positions)]
            out.append(BroadcastFrame(radio, channel, datarate, tuple(packets), now))
        return out

    # -- the emergency stop ------------------------------------------------------------------

    def emergency(self, index: int | None) -> list[Output]:
        """The e-stop for vehicle ``index`` (acked), or broadcast to all (None)."""
        if index is not None:
            return [SendCommands(tuple((index, p) for p in _emergency_packets()), emergency=True)]
        return [
            BroadcastCommand(radio, channel, datarate, packet, emergency=True)
            for (channel, datarate), (radio, _members) in self._command_pipes.items()
            for packet in _emergency_packets()
        ]

    # -- high-level commands -----------------------------------------------------------------

    def commands(
        self,
        now: float,
        machines: Sequence[FlightMachine],
        yaw_offsets_deg: Sequence[float | None],
        height: Callable[[int], float | None],
    ) -> list[Output]:
        """The high-level commands for every plan that changed since the last call.

        ``yaw_offsets_deg[i]`` is vehicle ``i``'s mocap yaw minus its own (the yaw sync): the
        vehicle's planner flies its own yaw. ``height(i)`` is its newest mocap height, for a
        landing from where it is.
        """
        wanted: dict[int, CrtpPacket] = {}
        for i, machine in enumerate(machines):
            plan = machine.plan
            if plan is self._plans[i] and not isinstance(plan, FollowPlan):
                continue
            self._plans[i] = plan
            record = self._command(i, machine, now, yaw_offsets_deg[i], height)
            if record is not None:
                wanted[i] = to_packet(record)
        if not wanted:
            return []
        out: list[Output] = []
        for (channel, datarate), (radio, members) in self._command_pipes.items():
            first = wanted.get(members[0])
            if len(members) < 2 or first is None:
                continue
            if all(wanted.get(i) == first for i in members):
                out.append(BroadcastCommand(radio, channel, datarate, first))
                for i in members:
                    del wanted[i]
        if wanted:
            out.append(SendCommands(tuple(wanted.items())))
        return out

    def _command(
        self,
        i: int,
        machine: FlightMachine,
        now: float,
        offset_deg: float | None,
        height: Callable[[int], float | None],
    ) -> HlStop | HlTakeoff | HlLand | HlGoTo | None:
        """The command that flies vehicle ``i``'s new plan (None: nothing to say)."""
        plan, state, flight = machine.plan, machine.state, self.flight
        goal = self._goals[i]
        if isinstance(plan, RampPlan):
            top = plan.ramp.target_z
            self._aim(i, (plan.x, plan.y, top), None)
            duration = max(plan.ramp.end_t - now, STREAM_PERIOD_S)
            return HlTakeoff(top, duration, use_current_yaw=True, group_mask=ALL_GROUPS)
        if isinstance(plan, DescentPlan) or state is FlightState.FAILSAFE:
            # Landing, or flying blind (its pose is not broadcast any more): land from here.
            if isinstance(plan, DescentPlan):
                x, y, z = plan.x, plan.y, plan.descent.height(now)
            elif goal is not None:
                z_now = height(i)
                x, y, z = goal[0], goal[1], goal[2] if z_now is None else z_now
            else:
                return None
            self._aim(i, (x, y, 0.0), None)
            duration = max(z, 0.0) / flight.landing_speed_mps
            return HlLand(0.0, max(duration, MIN_MOVE_S), use_current_yaw=True)
        if isinstance(plan, MovePlan):
            target = plan.move.target
            return self._go_to(i, machine, target, plan.move.end_t - now, offset_deg)
        if isinstance(plan, HoldPlan):
            if goal is not None and math.dist(goal, plan.target) < _STILL_M:
                return None  # where the last command ends (a take-off's top, a go-to's end)
            here = goal if goal is not None else plan.target
            duration = math.dist(here, plan.target) / flight.goto_max_speed_mps
            return self._go_to(i, machine, plan.target, duration, offset_deg)
        if isinstance(plan, FollowPlan):
            return self._stream(i, machine, plan.current, now, offset_deg)
        # No plan: on the floor or stopped. Stop the motors of a vehicle that flew.
        self._goals[i] = None
        if not self._flown[i]:
            return None
        self._flown[i] = False
        return HlStop(ALL_GROUPS)

    def _stream(
        self, i: int, machine: FlightMachine, current: Vec3, now: float, offset_deg: float | None
    ) -> HlGoTo | None:
        """A follow setpoint, streamed as go-tos to where it will be ``FOLLOW_LEAD_S`` on."""
        if now - self._streamed_at[i] < STREAM_PERIOD_S - 1e-9:
            return None
        before, self._followed[i] = self._followed[i], (now, current)
        self._streamed_at[i] = now
        lead = current
        if before is not None and now > before[0] and self._goals[i] is not None:
            scale = FOLLOW_LEAD_S / (now - before[0])
            (x, y, z), (bx, by, bz) = current, before[1]
            lead = (x + (x - bx) * scale, y + (y - by) * scale, z + (z - bz) * scale)
        goal = self._goals[i]
        if goal is not None and math.dist(goal, lead) < _STILL_M:
            return None
        command = self._go_to(i, machine, lead, STREAM_LEAD_S, offset_deg)
        self._goals[i] = current  # the setpoint the vehicle should be at now (``sp_*``)
        return command

    def _aim(self, i: int, goal: Vec3, yaw_deg: float | None) -> None:
        self._goals[i], self._goal_yaw_deg[i] = goal, yaw_deg
        self._flown[i] = True

    def _go_to(
        self,
        i: int,
        machine: FlightMachine,
        target: Vec3,
        duration: float,
        offset_deg: float | None,
    ) -> HlGoTo:
        yaw_deg = machine.yaw_deg
        self._aim(i, target, yaw_deg)
        own_yaw = math.radians(yaw_deg - (offset_deg or 0.0))
        x, y, z = target
        minimum = STREAM_LEAD_S if isinstance(machine.plan, FollowPlan) else MIN_MOVE_S
        return HlGoTo(x, y, z, own_yaw, max(duration, minimum))
