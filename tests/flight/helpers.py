"""Shared builders for the flight tests: poses, machines driven into each state, sample events."""

from __future__ import annotations

from swarmctl.config.schema import FlightConfig
from swarmctl.flight import (
    Arrived,
    EmergencyStopRequested,
    FlightEvent,
    FlightMachine,
    FlightState,
    FollowOff,
    FollowOn,
    GeofenceBreach,
    GoToRequested,
    Landed,
    LandRequested,
    LinkDropped,
    LowBattery,
    MocapFresh,
    MocapLost,
    MocapResumed,
    MocapStale,
    NudgeRequested,
    PoseSample,
    Reset,
    TakeoffDone,
    TakeoffRequested,
    TrackingErrorTooLarge,
)
from swarmctl.flight.states import TrajectoryDone, TrajectoryRequested
from swarmctl.flight.trajectory import PolyPiece, Trajectory

FLIGHT = FlightConfig()
GROUND = (0.2, -0.3, 0.03)
HOVER_THRUST = 38800

#: One instance of every event type the machine knows.
_ZEROS = (0.0,) * 8
#: A one-piece trajectory: 0.2 m along x in 2 s (degree-7 coefficients, from the start).
_FIGURE = TrajectoryRequested(
    Trajectory((PolyPiece(2.0, (0.0, 0.1, *_ZEROS[2:]), _ZEROS, _ZEROS, _ZEROS),)), name="line"
)

SAMPLE_EVENTS: dict[type[FlightEvent], FlightEvent] = {
    TakeoffRequested: TakeoffRequested(),
    LandRequested: LandRequested(),
    GoToRequested: GoToRequested((1.0, 0.5, 1.0)),
    NudgeRequested: NudgeRequested(dz=0.1),
    FollowOn: FollowOn((0.0, 0.0, 1.2)),
    FollowOff: FollowOff(),
    EmergencyStopRequested: EmergencyStopRequested(),
    Reset: Reset(),
    TakeoffDone: TakeoffDone(),
    Landed: Landed(),
    Arrived: Arrived(),
    MocapStale: MocapStale(0.2),
    MocapFresh: MocapFresh(),
    MocapResumed: MocapResumed((0.0, 0.0, 0.8)),
    MocapLost: MocapLost(1.5),
    LinkDropped: LinkDropped(20),
    GeofenceBreach: GeofenceBreach((4.0, 0.0, 1.0)),
    LowBattery: LowBattery(3.0),
    TrackingErrorTooLarge: TrackingErrorTooLarge(0.8),
    TrajectoryRequested: _FIGURE,
    TrajectoryDone: TrajectoryDone(),
}

PATHS: dict[FlightState, tuple[FlightEvent, ...]] = {
    FlightState.GROUNDED: (),
    FlightState.TAKEOFF: (TakeoffRequested(),),
    FlightState.HOVER: (TakeoffRequested(), TakeoffDone()),
    FlightState.GOTO: (TakeoffRequested(), TakeoffDone(), GoToRequested((0.8, 0.0, 0.6))),
    FlightState.FOLLOW: (TakeoffRequested(), TakeoffDone(), FollowOn((0.0, 0.0, 1.0))),
    FlightState.TRAJECTORY: (TakeoffRequested(), TakeoffDone(), _FIGURE),
    FlightState.LANDING: (TakeoffRequested(), TakeoffDone(), LandRequested()),
    FlightState.FAILSAFE: (TakeoffRequested(), TakeoffDone(), MocapStale(0.2)),
    FlightState.EMERGENCY: (EmergencyStopRequested(),),
}


def pose(t: float, position: tuple[float, float, float] = GROUND, yaw: float = 0.0) -> PoseSample:
    return PoseSample(position=position, yaw_rad=yaw, t_s=t)


def machine_in(state: FlightState, now: float = 10.0, flight: FlightConfig = FLIGHT):
    """A machine that has seen a fresh pose at ``now`` and was driven into ``state``."""
    machine = FlightMachine("cf1", flight, HOVER_THRUST)
    machine.update(now, pose(now))
    for event in PATHS[state]:
        machine.handle(event, now)
    assert machine.state is state
    return machine
