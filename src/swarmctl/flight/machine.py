"""The per-vehicle flight-state machine: one transitions table, actions out, ``now`` in.

After h11 (design.md lesson 5): ``TRANSITIONS`` is the only description of which event moves
which state where; ``FlightMachine`` is the only code that changes a state, and it does so in
one method. ``handle(event, now)`` returns actions instead of doing them. An event the table
does not allow — or whose precondition fails, such as a take-off without a fresh pose — raises
``IllegalTransition`` and changes nothing. ``update(now, pose, …)`` is called every tick: it
feeds the guard reports and progress events through the same table and returns the setpoint
kind for this tick.

The states, events and the reasoning behind each guard are documented in
``docs/flight-states.md``, generated from this table by ``tools/gen_state_diagram.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.control.shaping import LandingDescent, StraightMove, TakeoffRamp
from swarmctl.errors import IllegalTransition
from swarmctl.flight.guards import GuardSet, link_lost, mocap_age_s, outside_geofence
from swarmctl.flight.plans import (
    DescentPlan,
    FollowPlan,
    HoldPlan,
    MovePlan,
    NoPlan,
    Plan,
    RampPlan,
    TrajectoryPlan,
    clamp_into,
    nudged,
)
from swarmctl.flight.states import (
    Action,
    Alert,
    Arrived,
    EmergencyStopRequested,
    FlightEvent,
    FlightState,
    FollowOff,
    FollowOn,
    GeofenceBreach,
    GoToRequested,
    Landed,
    LandRequested,
    LevelDescendSetpoint,
    LinkDropped,
    LowBattery,
    MocapFresh,
    MocapLost,
    MocapResumed,
    MocapStale,
    NudgeRequested,
    OffSetpoint,
    PoseSample,
    PositionLoopSetpoint,
    Reset,
    SendStop,
    Setpoint,
    StateChanged,
    TakeoffDone,
    TakeoffRequested,
    TrackingErrorTooLarge,
    TrajectoryDone,
    TrajectoryRequested,
)
from swarmctl.flight.trajectory import Playback

if TYPE_CHECKING:
    from swarmctl.config.schema import FlightConfig
    from swarmctl.model import Vec3

__all__ = [
    "AIRBORNE",
    "ARRIVE_TOLERANCE_M",
    "FAILSAFE_THRUST_FACTOR",
    "FLOOR_TIMEOUT_S",
    "TRANSITIONS",
    "FlightMachine",
    "MachineTick",
]

S = FlightState

#: States in which the ground position loop is flying the vehicle.
AIRBORNE: tuple[FlightState, ...] = (
    S.TAKEOFF,
    S.HOVER,
    S.GOTO,
    S.FOLLOW,
    S.TRAJECTORY,
    S.LANDING,
)
#: Flying under control, not landing: what a landing, a low battery or a breach can end.
_FLYING = (S.TAKEOFF, S.HOVER, S.GOTO, S.FOLLOW, S.TRAJECTORY)

#: The one transitions table (design.md lesson 5). Missing pairs are illegal.
TRANSITIONS: dict[tuple[FlightState, type[FlightEvent]], FlightState] = {
    # operator (keys, scripts, gestures)
    (S.GROUNDED, TakeoffRequested): S.TAKEOFF,
    (S.LANDING, TakeoffRequested): S.TAKEOFF,
    **{(state, LandRequested): S.LANDING for state in _FLYING},
    **{(state, GoToRequested): S.GOTO for state in (S.HOVER, S.GOTO, S.FOLLOW, S.TRAJECTORY)},
    (S.HOVER, TrajectoryRequested): S.TRAJECTORY,
    **{(state, NudgeRequested): state for state in (S.HOVER, S.GOTO, S.FOLLOW)},
    (S.HOVER, FollowOn): S.FOLLOW,
    (S.GOTO, FollowOn): S.FOLLOW,
    (S.FOLLOW, FollowOff): S.HOVER,
    **{(state, EmergencyStopRequested): S.EMERGENCY for state in FlightState},
    (S.EMERGENCY, Reset): S.GROUNDED,
    # progress
    (S.TAKEOFF, TakeoffDone): S.HOVER,
    (S.GOTO, Arrived): S.HOVER,
    (S.TRAJECTORY, TrajectoryDone): S.HOVER,
    (S.LANDING, Landed): S.GROUNDED,
    # guards
    **{(state, MocapStale): S.FAILSAFE for state in AIRBORNE},
    (S.FAILSAFE, MocapFresh): S.LANDING,
    (S.FAILSAFE, MocapResumed): S.GOTO,
    (S.FAILSAFE, MocapLost): S.EMERGENCY,
    **{(state, LinkDropped): S.EMERGENCY for state in (*AIRBORNE, S.FAILSAFE)},
    **{(state, GeofenceBreach): S.EMERGENCY for state in AIRBORNE},
    **{(state, TrackingErrorTooLarge): S.EMERGENCY for state in AIRBORNE},
    **{(state, LowBattery): S.LANDING for state in _FLYING},
}

#: The event types each state's row of the table accepts, looked up once per state change
#: rather than hashing a ``(state, type)`` pair (an ``Enum`` hashes in Python) for every guard
#: report of every vehicle of every tick.
_ACCEPTS: dict[FlightState, frozenset[type[FlightEvent]]] = {
    state: frozenset(kind for (source, kind) in TRANSITIONS if source is state)
    for state in FlightState
}

#: FAILSAFE thrust as a fraction of the hover base: ≈3 % under hover is ≈0.3 m/s² of descent
#: for a 29 g vehicle (sim.md §1.8 slope), so in the ``mocap_land_after_s`` = 1 s before the
#: motors stop it sinks ≈15 cm instead of dropping.
FAILSAFE_THRUST_FACTOR = 0.97

#: A goto has arrived when its setpoint is at the target and the vehicle within this distance.
ARRIVE_TOLERANCE_M = 0.1

#: Onboard mode: a vehicle that left the geofence lands (its own controller still flies it well);
#: one still outside this long after the landing began is stopped (GeofenceBreach → EMERGENCY).
BREACH_LANDING_S = 1.0

#: Seconds the landing setpoint may sit on the floor before the motors are cut anyway (a vehicle
#: landing on a box never gets below the cut-off height and would otherwise buzz forever).
FLOOR_TIMEOUT_S = 3.0

_OFF = OffSetpoint()
#: What an onboard geofence breach becomes: a landing.
_BREACH_LANDING = LandRequested()
_NOWHERE = (math.nan, math.nan, math.nan)

_EMERGENCY_REASONS: dict[type[FlightEvent], str] = {
    EmergencyStopRequested: "emergency stop",
    MocapLost: "mocap lost for too long",
    LinkDropped: "radio link lost",
    GeofenceBreach: "left the geofence",
    TrackingErrorTooLarge: "not following its setpoint",
}


@dataclass(frozen=True, slots=True)
class MachineTick:
    """What one ``update`` produced: this tick's setpoint kind and the actions to carry out."""

    setpoint: Setpoint
    actions: tuple[Action, ...]


def _fmt(point: Vec3) -> str:
    return f"({point[0]:.2f}, {point[1]:.2f}, {point[2]:.2f})"


class FlightMachine:
    """The flight state of one vehicle and the setpoint it should be flying.

    Args:
        name: the vehicle's name (used in alerts and messages).
        flight: thresholds and speeds shared by every vehicle.
        hover_thrust: the vehicle's hover base, for the FAILSAFE descent thrust.
    """

    def __init__(
        self, name: str, flight: FlightConfig, hover_thrust: int, *, onboard: bool = False
    ) -> None:
        self.name = name
        self.onboard = onboard
        """Onboard mode: a geofence breach lands first (``BREACH_LANDING_S``)."""
        self._breach_landing_t: float | None = None
        self.flight = flight
        self.failsafe_thrust = round(hover_thrust * FAILSAFE_THRUST_FACTOR)
        self._state = FlightState.GROUNDED
        self._accepts = _ACCEPTS[self._state]
        self._plan: Plan = NoPlan()
        self._yaw_deg = 0.0
        self._guards = GuardSet(flight)
        self._pose: PoseSample | None = None
        self._misses = 0
        self._battery_low = False
        # Where a vehicle that went FAILSAFE while flying (not landing) returns to once poses
        # are fresh again; None while not in FAILSAFE or when it was landing.
        self._resume_target: Vec3 | None = None
        # The last position setpoint, handed out again while target and yaw stay the same (a
        # hover): setpoints are frozen values, and one less object per vehicle per tick counts.
        self._last_setpoint = PositionLoopSetpoint(_NOWHERE, math.nan)

    @property
    def state(self) -> FlightState:
        """The current flight state (read-only: only the table changes it)."""
        return self._state

    @property
    def plan(self) -> Plan:
        """The current plan (a new object on every change; onboard mode turns each new plan
        into a high-level command, ``swarmctl.core.onboard``)."""
        return self._plan

    @property
    def yaw_deg(self) -> float:
        """The yaw setpoint (degrees, CCW positive, like the mocap)."""
        return self._yaw_deg

    @property
    def pose(self) -> PoseSample | None:
        """The newest pose seen by ``update``."""
        return self._pose

    @property
    def battery_low(self) -> bool:
        """True once the low-battery guard fired; take-off is refused until a new session."""
        return self._battery_low

    def target_at(self, now: float) -> Vec3 | None:
        """The position setpoint at ``now``, or None in states without one."""
        return self._plan.target_at(now)

    # --- events ------------------------------------------------------------------------

    def can_handle(self, event: FlightEvent, now: float) -> bool:
        """True when ``handle(event, now)`` would succeed."""
        return self._refusal(event, now) is None

    def refusal(self, event: FlightEvent, now: float) -> str | None:
        """Why ``handle(event, now)`` would raise (the message, without the name), or None."""
        reason = self._refusal(event, now)
        return None if reason is None else reason.removeprefix(f"{self.name}: ")

    def handle(self, event: FlightEvent, now: float) -> list[Action]:
        """Apply one event at ``now`` and return what must be done about it.

        Raises:
            IllegalTransition: when the table has no entry for the current state and this event
                type, or the event's precondition fails; nothing is changed then.
        """
        refusal = self._refusal(event, now)
        if refusal is not None:
            raise IllegalTransition(refusal)
        return self._fire(event, now)

    def _refusal(self, event: FlightEvent, now: float) -> str | None:
        """Why ``event`` cannot be handled now, or None if it can."""
        kind = type(event).__name__
        if (self._state, type(event)) not in TRANSITIONS:
            return f"{self.name}: {kind} is not allowed in {self._state.name}"
        if isinstance(event, TakeoffRequested):
            pose = self._pose
            if pose is None or mocap_age_s(now, pose) > self.flight.mocap_hold_after_s:
                return f"{self.name}: cannot take off without a fresh mocap pose"
            if link_lost(self._misses, self.flight.link_lost_after):
                return f"{self.name}: cannot take off, the radio link is lost"
            if self._battery_low:
                return f"{self.name}: cannot take off, the battery is low"
            if outside_geofence(self.flight.geofence, pose.position):
                return f"{self.name}: cannot take off outside the geofence at {_fmt(pose.position)}"
        return None

    def _fire(self, event: FlightEvent, now: float) -> list[Action]:
        """Enter the table's state for ``event`` (assumed legal) with its new plan."""
        old = self._state
        new = TRANSITIONS[(old, type(event))]
        plan, yaw_deg, actions = self._entry(new, event, now)
        if new is not S.LANDING:
            self._breach_landing_t = None
        self._state = new  # the only assignment of a flight state in the code base
        self._accepts = _ACCEPTS[new]
        self._plan = plan
        self._yaw_deg = yaw_deg
        if new is not old:
            actions.insert(0, StateChanged(old, new, type(event).__name__))
        return actions

    def _alert(self, now: float, level: str, text: str) -> Alert:
        return Alert(t_s=now, level=level, text=text, vehicle=self.name)

    def _entry(
        self, new: FlightState, event: FlightEvent, now: float
    ) -> tuple[Plan, float, list[Action]]:
        """The plan, yaw setpoint and actions of entering ``new`` because of ``event``."""
        flight = self.flight
        here = self._plan.target_at(now)
        yaw = self._yaw_deg
        pose = self._pose
        if new is S.EMERGENCY:
            reason = _EMERGENCY_REASONS.get(type(event), type(event).__name__)
            if self._state is S.EMERGENCY:
                return NoPlan(), yaw, [SendStop(reason)]
            return NoPlan(), yaw, [SendStop(reason), self._alert(now, "error", reason)]
        if new is S.GROUNDED:
            if isinstance(event, Reset):
                return NoPlan(), yaw, [self._alert(now, "info", "emergency lock released")]
            return NoPlan(), yaw, [SendStop("landed")]
        if new is S.FAILSAFE:
            self._resume_target = self._resume_point(now)
            text = (
                "mocap stale: landing on its own estimate"
                if self.onboard
                else "mocap stale: holding level and descending"
            )
            return NoPlan(), yaw, [self._alert(now, "warning", text)]
        if isinstance(event, MocapResumed):
            assert pose is not None
            self._resume_target = None
            target = clamp_into(flight.geofence, event.target)
            move = StraightMove(pose.position, target, now, flight.goto_max_speed_mps)
            text = f"mocap back: flying back to {_fmt(target)}"
            return MovePlan(move), yaw, [self._alert(now, "info", text)]
        if new is S.TAKEOFF:
            assert isinstance(event, TakeoffRequested)
            assert pose is not None
            start = here if here is not None else pose.position
            if here is None:
                yaw = math.degrees(pose.yaw_rad)
            height = flight.takeoff_height_m if event.height_m is None else event.height_m
            top = clamp_into(flight.geofence, (start[0], start[1], height))[2]
            ramp = TakeoffRamp(start[2], top, now, flight.takeoff_duration_s)
            return RampPlan(start[0], start[1], ramp), yaw, []
        if new is S.LANDING:
            self._resume_target = None
            actions: list[Action] = []
            if isinstance(event, MocapFresh) or here is None:
                assert pose is not None
                here = pose.position
                actions.append(self._alert(now, "info", "mocap back: landing"))
            elif isinstance(event, LowBattery):
                text = f"battery low ({event.voltage_v:.2f} V): landing"
                actions.append(self._alert(now, "warning", text))
            descent = LandingDescent(here[2], now, flight.landing_speed_mps)
            return DescentPlan(here[0], here[1], descent), yaw, actions
        assert here is not None, f"{new.name} entered from a state without a setpoint"
        if isinstance(event, GoToRequested):
            target = clamp_into(flight.geofence, event.target)
            actions = []
            if target != event.target:
                text = f"goto {_fmt(event.target)} clamped into the geofence at {_fmt(target)}"
                actions.append(self._alert(now, "warning", text))
            yaw = yaw if event.yaw_deg is None else event.yaw_deg
            return (
                MovePlan(StraightMove(here, target, now, flight.goto_max_speed_mps)),
                yaw,
                actions,
            )
        if isinstance(event, TrajectoryRequested):
            run = Playback.start(
                event.trajectory,
                now,
                time_scale=event.time_scale,
                reversed_=event.reversed,
                relative_to=here if event.relative else None,
            )
            return TrajectoryPlan(run, event.relative, event.name), yaw, []
        if isinstance(event, TrajectoryDone) and isinstance(self._plan, TrajectoryPlan):
            return HoldPlan(self._plan.run.setpoint(now)[0]), yaw, []
        if isinstance(event, NudgeRequested):
            shift = (event.dx, event.dy, event.dz)
            speed = flight.goto_max_speed_mps
            return nudged(self._plan, here, shift, now, flight.geofence, speed), yaw, []
        if isinstance(event, FollowOn):
            lx, ly, lz = event.leader
            offset = (here[0] - lx, here[1] - ly, here[2] - lz)
            return FollowPlan(offset, here, now), yaw, []
        if isinstance(event, Arrived) and isinstance(self._plan, MovePlan):
            return HoldPlan(self._plan.move.target), yaw, []
        if isinstance(event, TakeoffDone) and isinstance(self._plan, RampPlan):
            ramp_plan = self._plan
            return HoldPlan((ramp_plan.x, ramp_plan.y, ramp_plan.ramp.target_z)), yaw, []
        return HoldPlan(here), yaw, []

    def _resume_point(self, now: float) -> Vec3 | None:
        """Where the vehicle was going when mocap went stale: a take-off's top, a goto's end.

        None when it was landing: then fresh poses finish the landing instead.
        """
        plan = self._plan
        if self._state is S.LANDING:
            return None
        if isinstance(plan, RampPlan):
            return (plan.x, plan.y, plan.ramp.target_z)
        if isinstance(plan, MovePlan):
            return plan.move.target
        if isinstance(plan, TrajectoryPlan):
            return plan.run.setpoint(plan.run.end_s)[0]
        return plan.target_at(now)

    # --- ticks -------------------------------------------------------------------------

    def update(
        self,
        now: float,
        pose: PoseSample | None,
        *,
        consecutive_misses: int = 0,
        vbat_v: float | None = None,
        leader: Vec3 | None = None,
    ) -> MachineTick:
        """Run the guards and the progress checks for this tick and return its setpoint.

        Args:
            now: the tick time (monotonic seconds).
            pose: the vehicle's newest pose, or None when no new one arrived (the previous one
                is kept; its age is what the staleness guards judge).
            consecutive_misses: unacknowledged packets in a row on the vehicle's link.
            vbat_v: the newest battery voltage, if known.
            leader: the leader body's position this tick (FOLLOW only), None if not tracked.
        """
        return MachineTick(*self.tick(now, pose, consecutive_misses, vbat_v, leader))

    def tick(
        self,
        now: float,
        pose: PoseSample | None,
        consecutive_misses: int,
        vbat_v: float | None,
        leader: Vec3 | None,
    ) -> tuple[Setpoint, tuple[Action, ...]]:
        """``update`` as a plain ``(setpoint, actions)`` pair: what ``SwarmPilot`` calls.

        The same steps, minus one record per vehicle per tick, and the plan's target is
        computed once when neither an event nor the follow plan replaced the plan.
        """
        if pose is not None and (self._pose is None or pose.t_s >= self._pose.t_s):
            self._pose = pose
        self._misses = consecutive_misses
        actions: list[Action] = []
        plan = self._plan
        target = plan.target_at(now)
        for guard_event in self._guards.evaluate(
            now, self._pose, target, consecutive_misses, vbat_v
        ):
            event = guard_event
            kind = type(event)
            if kind is MocapFresh and self._state is S.FAILSAFE:
                resume = self._resume_target
                if resume is not None:
                    event = MocapResumed(resume)
                    kind = MocapResumed
            elif kind is LowBattery:
                self._battery_low = True
            elif kind is GeofenceBreach and self.onboard:
                replaced = self._onboard_breach(now, event)
                if replaced is None:
                    continue  # landing already; not yet long enough outside to stop
                if replaced is not event and kind in self._accepts:
                    text = "left the geofence: landing"
                    actions.append(self._alert(now, "warning", text))
                event, kind = replaced, type(replaced)
            if kind in self._accepts:
                actions.extend(self._fire(event, now))
        progress = self._progress(now)
        if progress is not None:
            actions.extend(self._fire(progress, now))
        if isinstance(self._plan, FollowPlan):
            speed = self.flight.goto_max_speed_mps
            self._plan = self._plan.advanced(now, leader, speed, self.flight.geofence)
        if self._plan is not plan:
            target = self._plan.target_at(now)
        return self._setpoint(target), tuple(actions)

    def _onboard_breach(self, now: float, breach: FlightEvent) -> FlightEvent | None:
        """Onboard mode: land on a geofence breach; stop only if it goes on while landing.

        None: the vehicle is landing and has been outside for less than ``BREACH_LANDING_S``.
        """
        if self._state in _FLYING:
            self._breach_landing_t = now
            return _BREACH_LANDING
        started = self._breach_landing_t
        if self._state is S.LANDING and (started is None or now - started < BREACH_LANDING_S):
            if started is None:
                self._breach_landing_t = now
            return None
        return breach

    def _progress(self, now: float) -> FlightEvent | None:
        """The progress event due at ``now``, if any (none in HOVER: the common case first)."""
        plan, pose, state = self._plan, self._pose, self._state
        if state is S.HOVER:
            return None
        fresh = pose is not None and mocap_age_s(now, pose) <= self.flight.mocap_hold_after_s
        if state is S.TAKEOFF and isinstance(plan, RampPlan) and plan.ramp.done(now):
            return TakeoffDone()
        if state is S.LANDING and isinstance(plan, DescentPlan):
            if fresh and pose is not None and pose.position[2] < self.flight.cutoff_height_m:
                return Landed()
            if now >= plan.descent.floor_t + FLOOR_TIMEOUT_S:
                return Landed()
        if state is S.TRAJECTORY and isinstance(plan, TrajectoryPlan) and plan.run.finished(now):
            return TrajectoryDone()
        if state is S.GOTO and isinstance(plan, MovePlan) and plan.move.done(now) and fresh:
            assert pose is not None
            if math.dist(pose.position, plan.move.target) <= ARRIVE_TOLERANCE_M:
                return Arrived()
        return None

    def setpoint(self, now: float) -> Setpoint:
        """The setpoint kind the vehicle should get at ``now``."""
        return self._setpoint(self._plan.target_at(now))

    def _setpoint(self, target: Vec3 | None) -> Setpoint:
        """The setpoint kind for the current plan's ``target`` at this tick."""
        if self._state is S.FAILSAFE:
            return LevelDescendSetpoint(self.failsafe_thrust)
        if target is None:
            return _OFF
        last = self._last_setpoint
        if last.target == target and last.yaw_deg == self._yaw_deg:
            return last
        self._last_setpoint = last = PositionLoopSetpoint(target, self._yaw_deg)
        return last

    def next_deadline(self) -> float | None:
        """The earliest time at which ``update`` would act without new input, or None.

        Ramp end, goto end, the floor timeout, and the mocap staleness thresholds; the station
        ticks at 100 Hz anyway, this is for event-driven callers and tests (design.md lesson 4).
        """
        deadlines: list[float] = []
        plan = self._plan
        if isinstance(plan, RampPlan):
            deadlines.append(plan.ramp.end_t)
        elif isinstance(plan, MovePlan):
            deadlines.append(plan.move.end_t)
        elif isinstance(plan, TrajectoryPlan):
            deadlines.append(plan.run.end_s)
        elif isinstance(plan, DescentPlan):
            deadlines.append(plan.descent.floor_t + FLOOR_TIMEOUT_S)
        if self._pose is not None and self._state in AIRBORNE:
            deadlines.append(self._pose.t_s + self.flight.mocap_hold_after_s)
        if self._pose is not None and self._state is S.FAILSAFE:
            deadlines.append(self._pose.t_s + self.flight.mocap_land_after_s)
        finite = [t for t in deadlines if math.isfinite(t)]
        return min(finite) if finite else None
