"""Onboard flight mode: what the core sends when every Crazyflie flies its own controller.

In offboard mode the core answers each tick with one attitude setpoint per vehicle. In
onboard mode (``control.mode: onboard``) the same flight machines keep their states and
plans — GROUNDED, TAKEOFF, HOVER, GOTO, FOLLOW, TRAJECTORY, LANDING, FAILSAFE, EMERGENCY
mean what they mean offboard, for the UI, the log and the scripts — but what goes out is
different:

- each mocap frame becomes a broadcast of its poses, packed (crtp.md §5: four positions or two
  poses per packet), per dongle and channel; the item id is the lowest byte of the vehicle's
  radio address, as the firmware's locSrv expects; a stale pose is not sent;
- each new plan of a machine becomes one high-level command (crtp.md §6): take-off, land,
  go-to, start a trajectory (uploaded first: ``request_trajectory``), stop. When every
  vehicle on a channel gets the same command at once (a swarm-wide take-off), it goes out
  once, broadcast with the all-groups mask; otherwise each vehicle gets its own, acked. A
  follow plan, which moves every tick, is streamed as go-tos at ``STREAM_PERIOD_S``;
- the emergency stop (``space``) is broadcast (supervisor and legacy forms), or sent to the
  one selected vehicle.

``OnboardCommander`` decides all of that from the machines' plans, pure and without a clock.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from swarmctl.config.schema import BroadcastPayload
from swarmctl.core.events import BroadcastCommand, BroadcastFrame, SendCommands, UploadTrajectory
from swarmctl.core.routes import routes
from swarmctl.errors import ConfigError
from swarmctl.flight.hl_planner import Estimate, HlPlanner
from swarmctl.flight.plans import (
    DescentPlan,
    FollowPlan,
    HoldPlan,
    MovePlan,
    RampPlan,
    TrajectoryPlan,
)
from swarmctl.flight.states import FlightState, TrajectoryRequested
from swarmctl.flight.trajectory_memory import plan_upload
from swarmctl.protocol import (
    ALL_GROUPS,
    CrtpPacket,
    EmergencyStopRequest,
    HlGoTo,
    HlLand,
    HlStartTrajectory,
    HlStop,
    HlTakeoff,
    LegacyEmergencyStop,
    PackedExternalPose,
    PackedExternalPosition,
    packed_pose_payloads,
    packed_position_payloads,
    to_packet,
)

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping, Sequence

    from swarmctl.config.schema import StationConfig
    from swarmctl.core.events import Output
    from swarmctl.flight.machine import FlightMachine
    from swarmctl.flight.trajectory import Trajectory
    from swarmctl.flight.trajectory_memory import TrajectoryUpload
    from swarmctl.mocap.bodies import BodyPose
    from swarmctl.model import DataRate, Vec3
    from swarmctl.protocol import HighLevelMessage

__all__ = ["MIN_MOVE_S", "STREAM_PERIOD_S", "OnboardCommander"]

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
#: The trajectory-memory slot (``define_trajectory`` id) every upload uses, at offset 0.
TRAJECTORY_ID = 1
#: Unacknowledged packets in a row after which a vehicle is reported as not answering. Onboard
#: a vehicle hears a unicast only every ``ONBOARD_KEEPALIVE_S`` (0.5 s) when idle, so the
#: link's own loss rule (``flight.link_lost_after``, 20) would take some 10 s to speak.
SILENT_AFTER_MISSES = 3
#: Moves shorter than this are not worth a command (a follow target that did not move).
_STILL_M = 1e-3


def _emergency_packets() -> tuple[CrtpPacket, ...]:
    """Both forms of the e-stop: the supervisor's (protocol ≥ 12) and the legacy one (§4.4)."""
    return (to_packet(EmergencyStopRequest()), to_packet(LegacyEmergencyStop()))


class OnboardCommander:
    """The onboard mode's outputs (see the module docstring).

    Every command sent is replayed through a ground replica of the vehicle's planner
    (``flight.hl_planner``): ``setpoint(i, now)`` is what vehicle ``i``'s planner commands at
    ``now``, the ``sp_*`` columns.
    """

    def __init__(self, config: StationConfig) -> None:
        self.flight = config.flight
        self.routes = routes(config)
        self._item_ids = [route.item_id for route in self.routes]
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
        self._planners = [HlPlanner() for _ in range(n)]
        self._stored: list[dict[int, Trajectory]] = [{} for _ in range(n)]
        """Per vehicle, the trajectories stored in its memory as it flies them (float32)."""
        self._uploads: dict[int, tuple[TrajectoryRequested, TrajectoryUpload]] = {}
        """Uploads under way, by vehicle: the request and what is being written."""
        self._waiting: dict[int, set[int]] = {}
        """Per request (``id`` of its event), the vehicles whose upload has not ended yet."""
        self._ready: dict[int, list[tuple[int, TrajectoryRequested]]] = {}
        self._followed: list[tuple[float, Vec3] | None] = [None] * n
        self._silent = [False] * n
        """Per vehicle: the follow setpoint at the last stream, for its velocity."""

    def silence(self, index: int, misses: int) -> str | None:
        """An alert the first time vehicle ``index`` misses ``SILENT_AFTER_MISSES`` acks in a
        row (until it answers again); None otherwise."""
        silent = misses >= SILENT_AFTER_MISSES
        was, self._silent[index] = self._silent[index], silent
        if silent and not was:
            return (
                f"not answering unicast polls ({misses} in a row): it flies on by itself; "
                "it stops by its e-stop watchdog if the broadcasts do not reach it either"
            )
        return None

    def command_pipes(self) -> list[tuple[int, int, DataRate]]:
        """(dongle, channel, rate) of each channel's broadcasts: one dongle per channel."""
        return [(radio, ch, rate) for (ch, rate), (radio, _) in self._command_pipes.items()]

    def setpoint(self, index: int, now: float) -> tuple[Vec3, float] | None:
        """Position and yaw (degrees) vehicle ``index``'s planner commands at ``now``."""
        point = self._planners[index].setpoint(now)
        return None if point is None else (point.position, point.yaw_deg)

    # -- trajectories ------------------------------------------------------------------------

    def request_trajectory(self, index: int, event: TrajectoryRequested) -> list[Output]:
        """Upload ``event``'s trajectory to vehicle ``index``; it starts once every vehicle
        of the same request has its upload ended (``uploaded``), together."""
        try:
            upload = plan_upload(event.trajectory, TRAJECTORY_ID)
        except ConfigError:
            return []  # the operator already parsed it; a trajectory too big is caught there
        self._uploads[index] = (event, upload)
        self._waiting.setdefault(id(event), set()).add(index)
        return [UploadTrajectory(index, upload)]

    def uploaded(self, index: int, ok: bool) -> list[tuple[int, TrajectoryRequested]]:
        """Vehicle ``index``'s upload ended; the starts due now that its request is complete.

        Each start carries the trajectory as the vehicle stores it (float32).
        """
        entry = self._uploads.pop(index, None)
        if entry is None:
            return []
        event, upload = entry
        key = id(event)
        if ok:
            flown = upload.flown
            self._stored[index] = {TRAJECTORY_ID: flown}
            start = TrajectoryRequested(
                flown, event.relative, event.reversed, event.time_scale, event.name
            )
            self._ready.setdefault(key, []).append((index, start))
        waiting = self._waiting.get(key, set())
        waiting.discard(index)
        if waiting:
            return []
        self._waiting.pop(key, None)
        return self._ready.pop(key, [])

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
            item_ids = self._item_ids
            if self._poses:
                payloads = packed_pose_payloads(
                    [(item_ids[i], p.position, p.quaternion) for i, p in ours]
                )
                port, ch = PackedExternalPose.PORT, PackedExternalPose.CHANNEL
            else:
                payloads = packed_position_payloads([(item_ids[i], p.position) for i, p in ours])
                port, ch = PackedExternalPosition.PORT, PackedExternalPosition.CHANNEL
            packets = tuple(CrtpPacket(port, ch, payload) for payload in payloads)
            out.append(BroadcastFrame(radio, channel, datarate, packets, now))
        return out

    # -- the emergency stop ------------------------------------------------------------------

    def _replay(
        self, i: int, record: HighLevelMessage, now: float, position: Callable[[int], Vec3 | None]
    ) -> None:
        """Fly ``record`` on vehicle ``i``'s ground planner, as the vehicle will (from its
        mocap position when the planner is not flying: what its estimator is fed)."""
        here = position(i)
        goal = self._goals[i]
        origin = here if here is not None else (goal if goal is not None else (0.0, 0.0, 0.0))
        self._planners[i].apply(record, now, Estimate(origin, 0.0), self._stored[i])

    def emergency(self, index: int | None) -> list[Output]:
        """The e-stop for vehicle ``index`` (acked), or broadcast to all (None)."""
        for i in range(len(self._planners)) if index is None else (index,):
            self._planners[i].stop()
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
        yaw_offset_deg: Callable[[int], float | None],
        position: Callable[[int], Vec3 | None],
    ) -> list[Output]:
        """The high-level commands for every plan that changed since the last call.

        ``yaw_offset_deg(i)`` is vehicle ``i``'s mocap yaw minus its own (the yaw sync): the
        vehicle's planner flies its own yaw. ``position(i)`` is its newest mocap position, for a
        landing from where it is. Asked after every event, so a swarm whose plans did not
        change costs one identity check per vehicle.
        """
        wanted: dict[int, CrtpPacket] = {}
        plans = self._plans
        for i, machine in enumerate(machines):
            plan = machine.plan
            if plan is plans[i] and not isinstance(plan, FollowPlan):
                continue
            plans[i] = plan
            record = self._command(i, machine, now, yaw_offset_deg(i), position)
            if record is not None:
                wanted[i] = to_packet(record)
                self._replay(i, record, now, position)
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
        position: Callable[[int], Vec3 | None],
    ) -> HlStop | HlTakeoff | HlLand | HlGoTo | HlStartTrajectory | None:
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
                here = position(i)
                x, y, z = goal[0], goal[1], goal[2] if here is None else here[2]
            else:
                return None
            self._aim(i, (x, y, 0.0), None)
            duration = max(z, 0.0) / flight.landing_speed_mps
            return HlLand(0.0, max(duration, MIN_MOVE_S), use_current_yaw=True)
        if isinstance(plan, TrajectoryPlan):
            self._aim(i, plan.run.setpoint(plan.run.end_s)[0], None)
            return HlStartTrajectory(
                TRAJECTORY_ID,
                plan.run.time_scale,
                relative_position=plan.relative,
                reversed=plan.run.reversed,
            )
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
