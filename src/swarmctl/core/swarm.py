"""``SwarmCore``: every decision of a flight, as a pure function of events and times.

``handle(event, now)`` takes one event (core/events.py) and returns the outputs to carry out;
``next_deadline()`` says when the fallback ``Tick`` is due if no mocap frame ticks first. The
core holds the flight machines and the PID kernel (``SwarmPilot``), the operator's selection,
follow toggle and two-step quit (``Operator``), the readiness rule and the yaw sync
(``VehicleView``), the gesture detector, the loop timer, the alerts, and the assembly of every
log row and snapshot. It reads no clock but the injected ``stopwatch`` (its own compute time, for
the log), and does no IO: the station shell feeds it and routes what comes out.

One control tick (the seed's Fig. 4.4 main loop, per swarm instead of per vehicle) reads the
newest pose per body — never a backlog —, runs the machines and the vectorised controller,
checks each vehicle's yaw against the mocap, and answers one ``SendSetpoints`` and one tick
record.
"""

from __future__ import annotations

import math
from collections import deque
from typing import TYPE_CHECKING, Any

from swarmctl.alerts import AlertLimiter
from swarmctl.commands import EmergencyStop, ToggleFollow
from swarmctl.core import rows
from swarmctl.core.events import (
    DongleSaturated,
    Finish,
    GestureReading,
    LinkReading,
    LinkStatus,
    Note,
    OperatorCommand,
    PoseFrame,
    PublishSnapshot,
    RaiseAlert,
    RecordingStopped,
    ScriptStep,
    SendSetpoints,
    SnapshotDue,
    TelemetryReading,
    Tick,
    TrajectoryUploaded,
    VehicleProblem,
    WriteRecord,
)
from swarmctl.core.onboard import OnboardCommander
from swarmctl.core.operator import Operator, QuitMode
from swarmctl.core.timing import LoopTimer, fallback_at, tick_due
from swarmctl.core.vehicles import VehicleView
from swarmctl.errors import IllegalTransition
from swarmctl.flight.gestures import GestureDetector, HandPose, gesture_event
from swarmctl.flight.machine import AIRBORNE
from swarmctl.flight.pilot import SwarmPilot
from swarmctl.flight.plans import TrajectoryPlan
from swarmctl.flight.states import (
    EmergencyStopRequested,
    FlightState,
    FollowOff,
    FollowOn,
    GoToRequested,
    LevelDescendSetpoint,
    PoseSample,
    PositionLoopSetpoint,
    StateChanged,
    TakeoffRequested,
    TrajectoryRequested,
)
from swarmctl.model import Alert, SwarmSnapshot
from swarmctl.protocol import Rpyt, rpyt_packet, to_packet
from swarmctl.recording.records import EventKind, EventRecord

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from swarmctl.commands import Command
    from swarmctl.config.schema import StationConfig
    from swarmctl.core.events import Event, Output, Telemetry
    from swarmctl.flight.pilot import PilotTick
    from swarmctl.flight.states import Action, FlightEvent
    from swarmctl.mocap.bodies import BodyPose
    from swarmctl.model import LoopTiming, Vec3

__all__ = ["ALERT_HISTORY", "SwarmCore"]

#: Alerts kept for the UI.
ALERT_HISTORY = 50
_STOP_PACKET = to_packet(Rpyt.from_host(0.0, 0.0, 0.0, 0))
#: Setpoints flown with the controller's RPYT command.
_FLOWN = frozenset((PositionLoopSetpoint, LevelDescendSetpoint))
_SETTLED = frozenset({FlightState.GROUNDED, FlightState.EMERGENCY})
#: States in which a swarm-wide key that a vehicle refuses is worth an alert.
_IN_THE_AIR = frozenset(set(FlightState) - _SETTLED)


class SwarmCore:
    """The swarm's decisions (see the module docstring).

    Args:
        config: the station configuration.
        started_at: when the flight started (the first frame ticks only half a period later).
        stopwatch: a monotonic clock in seconds, read only to time the core's own tick work.
    """

    def __init__(
        self, config: StationConfig, started_at: float, stopwatch: Callable[[], float]
    ) -> None:
        self.config = config
        self.period_s = 1.0 / config.mocap.rate_hz
        self.vehicles = tuple(VehicleView(v) for v in config.vehicles)
        self.pilot = SwarmPilot(
            [v.name for v in config.vehicles],
            [v.gains for v in config.vehicles],
            config.flight,
            onboard=config.onboard,
        )
        self.operator = Operator([v.name for v in config.vehicles])
        self.timer = LoopTimer(self.period_s)
        self.onboard = OnboardCommander(config) if config.onboard else None
        """Onboard mode's broadcasts and high-level commands (None: offboard, ``core.onboard``)."""
        self.alerts: deque[Alert] = deque(maxlen=ALERT_HISTORY)
        """What the operator is shown: repeats coalesced (``swarmctl.alerts``); the log gets all."""
        self.shown = AlertLimiter()
        gesture = config.flight.gesture
        self.leader_body = gesture.body if gesture is not None else None
        self.gestures = GestureDetector(gesture) if gesture is not None else None
        self.last_tick: PilotTick | None = None
        self.finished = False
        self.flew: set[int] = set()
        """Indices of the vehicles that left GROUNDED during this flight (``at_stop``)."""
        self._stopwatch = stopwatch
        self._last_tick_t = started_at
        self._logged_tick_t = math.nan
        self._poses: dict[str, BodyPose] = {}
        self._bodies = tuple(v.body for v in self.vehicles)
        self._last_seq = [-1] * len(self.vehicles)
        self._ready = False
        self._out: list[Output] = []
        # One look-up per event rather than an isinstance chain: frames come 100+ times a second.
        self._handlers: dict[type, Callable[[Any, float], None]] = {
            PoseFrame: self._on_frame,
            Tick: self._on_timer,
            TelemetryReading: self._on_telemetry,
            OperatorCommand: self._on_command,
            ScriptStep: self._on_script_step,
            LinkStatus: self._on_link_status,
            LinkReading: self._on_link_reading,
            GestureReading: self._on_gesture,
            VehicleProblem: self._on_problem,
            DongleSaturated: self._on_saturated,
            RecordingStopped: self._on_recording_stopped,
            Note: self._on_note,
            SnapshotDue: self._on_snapshot,
            TrajectoryUploaded: self._on_uploaded,
        }

    # -- the interface ----------------------------------------------------------------------

    def handle(self, event: Event, now: float) -> list[Output]:
        """Apply one event at ``now``; return what must be done about it, in order."""
        self._handlers[type(event)](event, now)
        if self.onboard is not None:
            self._out.extend(
                self.onboard.commands(
                    now,
                    self.pilot.machines,
                    self._yaw_offset_deg,
                    self._position,
                )
            )
        out, self._out = self._out, []
        return out

    def next_deadline(self) -> float | None:
        """When the fallback tick is due (``Tick``), unless a mocap frame ticks before."""
        return fallback_at(self._last_tick_t, self.period_s)

    @property
    def ready(self) -> bool:
        """True once every vehicle is connected, with telemetry and its yaw synced."""
        return self._ready

    def final_states(self) -> dict[str, str]:
        """Each vehicle's flight state at the last tick (empty before the first one)."""
        tick = self.last_tick
        if tick is None:
            return {}
        return {v.name: tick.states[i].name for i, v in enumerate(self.vehicles)}

    def flight_states(self) -> dict[str, str]:
        """Each vehicle's flight state now, after the last event (empty before the first tick).

        ``final_states`` is what the last tick saw; a command after it (a second quit's
        emergency stop, a landing) has already moved the machines.
        """
        if self.last_tick is None:
            return {}
        return {
            v.name: m.state.name for v, m in zip(self.vehicles, self.pilot.machines, strict=True)
        }

    def at_stop(self) -> tuple[tuple[FlightState, bool], ...]:
        """Per vehicle: its flight state now and whether it left the ground in this flight.

        What the safety stop decides from (``station.stop_plan``): which vehicle is confirmed
        on the floor with its motors off, and which one may still be in the air.
        """
        flew = self.flew
        return tuple((m.state, i in flew) for i, m in enumerate(self.pilot.machines))

    @property
    def quitting(self) -> bool:
        """A graceful quit's landing is under way (its time limit is the station's)."""
        return self.operator.quit is QuitMode.LANDING and not self.finished

    def timing(self) -> LoopTiming:
        """The control loop's timing statistics."""
        return self.timer.snapshot()

    # -- records and alerts -----------------------------------------------------------------

    def _alert(self, now: float, level: str, text: str, vehicle: str | None = None) -> None:
        self._raise(Alert(t_s=now, level=level, text=text, vehicle=vehicle))

    def _raise(self, alert: Alert, key: str | None = None) -> None:
        """Log ``alert``; show it unless it repeats one shown lately (``AlertLimiter``)."""
        self._out.append(RaiseAlert(alert))
        shown = self.shown.offer(alert, key)
        if shown is not None:
            self.alerts.append(shown)

    def _event(self, now: float, kind: EventKind, text: str, vehicle: str | None = None) -> None:
        self._out.append(WriteRecord(EventRecord(t_s=now, vehicle=vehicle, kind=kind, text=text)))

    def _carry_out(self, now: float, index: int, actions: Sequence[Action]) -> None:
        """Record what a machine decided (state changes, alerts); stops go out as setpoints."""
        name = self.vehicles[index].name
        for action in actions:
            if isinstance(action, StateChanged):
                if action.new is not FlightState.GROUNDED:
                    self.flew.add(index)
                text = f"{action.old.name} -> {action.new.name} ({action.cause})"
                self._event(now, EventKind.STATE, text, name)
                self._trajectory_event(now, index, action)
            elif isinstance(action, Alert):
                self._raise(action)

    def _on_uploaded(self, event: TrajectoryUploaded, now: float) -> None:
        assert self.onboard is not None
        name = self.vehicles[event.vehicle].name
        if event.error is not None:
            text = f"trajectory upload failed, not flying it: {event.error}"
            self._alert(now, "warning", text, name)
        else:
            self._event(now, EventKind.NOTE, "trajectory uploaded", name)
        for index, start in self.onboard.uploaded(event.vehicle, event.error is None):
            self._give(index, start, now, quiet=False, uploaded=True)

    def _trajectory_event(self, now: float, index: int, change: StateChanged) -> None:
        """``trajectory started: NAME`` / ``trajectory finished`` (report.tracking's window)."""
        name = self.vehicles[index].name
        plan = self.pilot.machines[index].plan
        if change.new is FlightState.TRAJECTORY and isinstance(plan, TrajectoryPlan):
            self._event(now, EventKind.NOTE, f"trajectory started: {plan.name}", name)
        elif change.old is FlightState.TRAJECTORY:
            self._event(now, EventKind.NOTE, f"trajectory finished ({change.cause})", name)

    def _on_note(self, event: Note, now: float) -> None:
        self._event(now, EventKind.NOTE, event.text)

    def _on_problem(self, event: VehicleProblem, now: float) -> None:
        self._alert(now, "warning", event.text, self.vehicles[event.vehicle].name)

    def _on_saturated(self, event: DongleSaturated, now: float) -> None:
        self._raise(Alert(now, "warning", event.text), key=f"saturated {event.dongle}")

    def _on_recording_stopped(self, event: RecordingStopped, now: float) -> None:
        text = f"{event.error}: recording stopped, flying on; the events go to stderr at exit"
        self._alert(now, "error", text)

    # -- what the shell reports -------------------------------------------------------------

    def _on_telemetry(self, event: TelemetryReading, now: float) -> None:
        vehicle = self.vehicles[event.vehicle]
        vehicle.telemetry = event.values
        vehicle.supervisor_info = None if event.values is None else event.supervisor_info
        vehicle.estimate, vehicle.target = event.estimate, event.target
        self._refresh_ready()

    def _on_link_status(self, event: LinkStatus, now: float) -> None:
        vehicle = self.vehicles[event.vehicle]
        if event.link != vehicle.link:
            self._event(now, EventKind.LINK, event.link, vehicle.name)
        vehicle.link, vehicle.waiting = event.link, event.waiting
        self._refresh_ready()

    def _on_link_reading(self, event: LinkReading, now: float) -> None:
        vehicle = self.vehicles[event.vehicle]
        vehicle.ack_rate, vehicle.latency_p95_ms = event.ack_rate, event.latency_p95_ms
        vehicle.misses = event.misses
        text = None if self.onboard is None else self.onboard.silence(event.vehicle, event.misses)
        if text is not None:
            self._alert(now, "warning", text, vehicle.name)

    def _refresh_ready(self) -> None:
        self._ready = all(not v.progress for v in self.vehicles)

    def _yaw_offset_deg(self, index: int) -> float | None:
        return self.vehicles[index].yaw_offset_deg

    def _position(self, index: int) -> Vec3 | None:
        pose = self._poses.get(self._bodies[index])
        return None if pose is None else pose.position

    def _leader(self) -> Vec3 | None:
        """The leader body's position, if one is configured and tracked."""
        pose = None if self.leader_body is None else self._poses.get(self.leader_body)
        return None if pose is None else pose.position

    def _mocap_fresh(self, index: int, now: float) -> bool:
        pose = self._poses.get(self._bodies[index])
        return pose is not None and now - pose.received_at <= self.config.flight.mocap_hold_after_s

    # -- operator commands and script steps -------------------------------------------------

    def _on_script_step(self, event: ScriptStep, now: float) -> None:
        if event.follow is False and not self.operator.follow:
            # A follow *gesture* does not set the follow toggle, so the first toggle would only
            # (quietly) ask for follow again: toggle on, then off.
            self._command(ToggleFollow(), now)
        elif event.follow is True and self.operator.follow:
            return
        self._command(event.command, now)

    def _on_command(self, event: OperatorCommand, now: float) -> None:
        self._command(event.command, now)

    def _command(self, command: Command, now: float) -> None:
        self._event(now, EventKind.COMMAND, type(command).__name__)
        decision = self.operator.apply(command, self._leader())
        for note in decision.notes:
            self._alert(now, "info", note)
        if self.onboard is not None and isinstance(command, EmergencyStop):
            every = decision.broadcast is not None
            for index in [None] if every else [i for i, _ in decision.events]:
                self._out.extend(self.onboard.emergency(index))
        if decision.broadcast is not None:
            self._swarm_event(decision.broadcast, now)
        for index, flight_event in decision.events:
            self._give(index, flight_event, now, quiet=False)
        if self.operator.quit is QuitMode.NOW:
            self._finish()

    def _swarm_event(self, event: FlightEvent, now: float) -> None:
        """An event for every vehicle that can take it (a swarm-wide key or a gesture).

        Take-off and goto go vehicle by vehicle: take-off through the readiness rule, and a
        vehicle in the air that cannot take a goto (still taking off, landing) says so, as it
        would for a goto of its own. Follow on/off also sets the operator's follow state, so
        ``f`` afterwards toggles from what is really flying.
        """
        if isinstance(event, FollowOn | FollowOff):
            self.operator.follow = isinstance(event, FollowOn)
        if isinstance(event, TakeoffRequested | GoToRequested | TrajectoryRequested):
            for index in range(len(self.vehicles)):
                self._give(index, event, now, quiet=True)
            return
        for index, actions in self.pilot.broadcast(event, now).items():
            self._carry_out(now, index, actions)

    def _give(
        self, index: int, event: FlightEvent, now: float, quiet: bool, uploaded: bool = False
    ) -> None:
        vehicle = self.vehicles[index]
        if isinstance(event, TakeoffRequested):
            reason = vehicle.not_ready_reason(self._mocap_fresh(index, now))
            if reason is not None:
                self._alert(now, "warning", f"not ready to fly: {reason}", vehicle.name)
                return
        state = self.pilot.machines[index].state
        # A swarm-wide key skips the vehicles it does not concern (take off: those already in
        # the air; goto: those on the floor) without an alert each; one that refuses says why.
        if isinstance(event, TakeoffRequested):
            concerned = state is FlightState.GROUNDED
        elif isinstance(event, GoToRequested | TrajectoryRequested):
            concerned = state in _IN_THE_AIR
        else:
            concerned = True
        if quiet and not concerned:
            return
        if self.onboard is not None and isinstance(event, TrajectoryRequested) and not uploaded:
            refusal = self.pilot.machines[index].refusal(event, now)
            if refusal is None:  # upload first; ``_on_uploaded`` starts it
                self._out.extend(self.onboard.request_trajectory(index, event))
                return
        try:
            self._carry_out(now, index, self.pilot.handle(index, event, now))
        except IllegalTransition as exc:
            text = str(exc).removeprefix(f"{vehicle.name}: ")
            self._alert(now, "warning", text, vehicle.name)

    def _settled(self) -> bool:
        tick = self.last_tick
        return tick is not None and all(state in _SETTLED for state in tick.states)

    def _finish(self) -> None:
        if not self.finished:
            self.finished = True
            self._out.append(Finish())

    # -- gestures ---------------------------------------------------------------------------

    def _on_gesture(self, event: GestureReading, now: float) -> None:
        wanted = self._read_hand(now, event.hand)
        if wanted is not None:
            self._swarm_event(wanted, now)

    def _read_hand(self, now: float, hand: HandPose | None) -> FlightEvent | None:
        """The swarm-wide event the leader's hand asks for now, if any (and its record).

        It is applied like a swarm-wide key: the readiness rule, the follow toggle and the
        quit's refusals (``Operator.allows``: no take-off or follow during a quit's landing)
        see it.
        """
        if self.gestures is None:
            return None
        gesture = self.gestures.update(hand)
        if gesture is None or hand is None:
            return None
        self._event(now, EventKind.COMMAND, f"gesture {gesture.name}")
        wanted = gesture_event(gesture, hand.position)
        if not self.operator.allows(wanted):
            self._alert(now, "info", f"quitting: gesture {gesture.name} refused")
            return None
        return wanted

    # -- the tick ---------------------------------------------------------------------------

    def _on_frame(self, event: PoseFrame, now: float) -> None:
        self._poses.update(event.poses)
        if self.onboard is not None:
            connected = [v.link == "ready" for v in self.vehicles]
            self._out.extend(self.onboard.frame(event.poses, now, connected))
        if tick_due(now, self._last_tick_t, self.period_s):
            self._tick(now)

    def _on_timer(self, event: Tick, now: float) -> None:
        # The timer only wakes the frames' rule, as a frame would (it is due by then).
        if tick_due(now, self._last_tick_t, self.period_s):
            self._tick(now)

    def _tick(self, now: float) -> None:
        """Run one control tick at ``now`` (aimed at one period after the previous one).

        Each body's newest pose, each vehicle's telemetry and the controller's arrays are read
        once per tick and reused for the setpoint, the yaw check and the record: the tick runs
        100 times a second for the whole swarm, and ``tools/bench/bench_station.py`` measured
        repeated look-ups and numpy scalar reads as most of its cost.
        """
        started = self._stopwatch()
        deadline = self._last_tick_t + self.period_s
        self._last_tick_t = now
        latest = self._poses.get
        leader_pose = None if self.leader_body is None else latest(self.leader_body)
        wanted = None  # what the leader's gesture asks for, applied once the setpoints are out
        if self.gestures is not None:
            hand = (
                None
                if leader_pose is None
                else HandPose(leader_pose.position, leader_pose.quaternion)
            )
            wanted = self._read_hand(now, hand)
        poses = [latest(body) for body in self._bodies]
        vehicles = self.vehicles
        telemetry = [v.telemetry for v in vehicles]
        onboard = self.onboard
        result = (self.pilot.tick if onboard is None else self.pilot.tick_machines)(
            now,
            self._fresh_samples(poses),
            consecutive_misses=[v.misses for v in vehicles],
            vbat_v=[None if values is None else values[0] for values in telemetry],
            leader=None if leader_pose is None else leader_pose.position,
        )
        # The controller's whole output block as plain floats in one conversion: commands
        # first, then the PID terms in flight-log order (``PilotTick.packed``).
        outputs = result.packed.tolist()
        commands = [(o[0], o[1], o[2], int(o[3])) for o in outputs]
        actions, states, setpoints = result.actions, result.states, result.setpoints
        airborne = AIRBORNE
        packets = []
        for i in range(len(vehicles)):
            if actions[i]:
                self._carry_out(now, i, actions[i])
            pose, readings = poses[i], telemetry[i]
            if pose is not None and readings is not None:
                self._yaw_check(now, i, states[i] in airborne, pose.yaw_rad, readings)
            if onboard is None:
                flown = type(setpoints[i]) in _FLOWN
                packets.append(rpyt_packet(*commands[i]) if flown else _STOP_PACKET)
        if onboard is None:
            self._out.append(SendSetpoints(tuple(packets)))
        compute_s = self._stopwatch() - started
        self.timer.record(now, deadline, now + compute_s)
        period = now - self._logged_tick_t
        goals = (
            None if onboard is None else [onboard.setpoint(i, now) for i in range(len(vehicles))]
        )
        record = rows.tick_rows(
            now, self.vehicles, result, period, compute_s, poses, commands, outputs, goals
        )
        self._out.append(WriteRecord(record))
        self.last_tick, self._logged_tick_t = result, now
        if wanted is not None:
            self._swarm_event(wanted, now)
        quit_mode = self.operator.quit
        if quit_mode is QuitMode.NOW or (quit_mode is QuitMode.LANDING and self._settled()):
            self._finish()
        if not self._ready:
            self._refresh_ready()

    def _fresh_samples(self, poses: Sequence[BodyPose | None]) -> list[PoseSample | None]:
        """Poses not seen by an earlier tick, as the pilot's samples (None: nothing new)."""
        samples: list[PoseSample | None] = []
        last_seq = self._last_seq
        for i, pose in enumerate(poses):
            if pose is None or pose.sequence == last_seq[i]:
                samples.append(None)
                continue
            last_seq[i] = pose.sequence
            samples.append(PoseSample(pose.position, pose.yaw_rad, pose.received_at))
        return samples

    def _yaw_check(
        self, now: float, index: int, airborne: bool, mocap_yaw_rad: float, readings: Telemetry
    ) -> None:
        vehicle = self.vehicles[index]
        if vehicle.sync_yaw(now, mocap_yaw_rad, airborne, readings[3]):
            self._alert(
                now,
                "error",
                "its own yaw and the mocap yaw disagree: wrong rigid body? emergency stop",
                vehicle.name,
            )
            self._carry_out(now, index, self.pilot.handle(index, EmergencyStopRequested(), now))

    # -- snapshots --------------------------------------------------------------------------

    def _on_snapshot(self, event: SnapshotDue, now: float) -> None:
        self.alerts.extend(self.shown.due(now, final=event.final))
        operator = self.operator
        fresh = [self._mocap_fresh(i, now) for i in range(len(self.vehicles))]
        machines = self.pilot.machines
        snapshot = SwarmSnapshot(
            t_s=now,
            vehicles=rows.vehicle_snapshots(
                self.vehicles, machines, self.last_tick, event.bodies, fresh, now
            ),
            alerts=tuple(self.alerts)[-8:],
            timing=self.timer.snapshot(),
            selected=operator.selected_name,
            follow=operator.follow,
            quitting=operator.quit is not QuitMode.RUNNING or self.finished,
        )
        self._out.append(PublishSnapshot(snapshot))
